"""Every documented value of the configuration runs, one at a time (issue 32, item 1).

Each case of ``tests/option_cases.py`` -- the quick configuration with one
key set to one of its documented values -- must pass the configuration check
and then every job that reads the changed value must run and write complete
outputs with finite data (``config_draws.incomplete_outputs``). The jobs are
the workflow's (``tests/workflow_jobs.py``, checked against Snakemake's dry
run in ``tests/test_pipeline.py``), run in this process; every job runs once
on the base configuration, and a case reruns only the jobs whose parameters
or input files differ from the base's -- what Snakemake would rerun -- on a
copy of the base's outputs.

Running the jobs of 78 of the 80 cases took 613 s of one core besides the
base runs (346 s on two workers, 2026-12-24), beyond the test budget: it is
marked ``long`` (``pytest --long``); the normal suite checks that every
value passes the schema and the configuration check and reaches the
parameters of a job.
The random property test (``tests/test_config_properties.py``) stays: it
draws values this test does not list (numbers, lengths of lists, several
sections at once).
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import pytest

from config_draws import REPO, as_workflow_jobs, incomplete_outputs, rightly_empty, working_directory
from option_cases import Case, base_config, documented_cases, write_model_files
from workflow_jobs import RESULTS, Signatures, run_jobs, workflow_jobs


def _workdir(directory: Path) -> Path:
    """A directory to run jobs in: the repository's config (the example model's files), the alternatives' files."""
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "config").symlink_to(REPO / "config")
    write_model_files(directory)
    return directory


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> tuple[Path, Signatures]:
    """Every job of the base configuration run once, and what each read."""
    directory = _workdir(tmp_path_factory.mktemp("options") / "base")
    jobs = workflow_jobs(base_config())
    with as_workflow_jobs():
        ran, signatures = run_jobs(jobs, directory)
    problems = incomplete_outputs([directory / path for job in ran for path in job.outputs])
    assert not problems, f"the base configuration: {problems}"
    return directory, signatures


CASES = documented_cases()
SECTIONS = sorted({case.section for case in CASES})


def test_the_cases_cover_every_enumerated_key_and_the_documented_alternatives():
    keys = {case.key for case in CASES}
    assert {"spring_mass.backtrack", "spring_mass.form", "spring_mass.reading", "crane.methods",
            "error_control.companion", "error_control.grow", "error_control.estimator", "paper_studies",
            "models.cantilever.symmetric", "models.cantilever.loads", "space_crane.forms"} <= keys
    assert not any(key.startswith("benchmarks") for key in keys)
    labels = [case.label for case in CASES]
    assert len(labels) == len(set(labels))  # no value twice, none equal to the base's
    assert "crane.methods = ['pod']" in labels and "space_crane.forms = ['mass_normalized']" not in labels


def check(case: Case, directory: Path) -> None:
    """The checks the Snakefile makes before any job: the schema, then ``validate_config`` (in ``directory``)."""
    from config_draws import SCHEMA_PATH
    from reducedbasis_studies.config import check_schema, validate_config

    check_schema(case.config, str(SCHEMA_PATH))
    with working_directory(directory):  # the model's files are named relative to it
        validate_config(case.config)


def test_every_documented_value_passes_the_schema_and_the_check_before_any_job(tmp_path):
    """The normal suite's part: each value passes the schema and ``validate_config``, and reaches a job.

    (Running the jobs of every case is the long test below: see the closing
    note of issue 32 for its cost against the test budget.)
    """
    directory = _workdir(tmp_path)
    calls = {job.name: job.call() for job in workflow_jobs(base_config())}
    failures = []
    for case in CASES:
        try:
            check(case, directory)
            jobs = workflow_jobs(case.config)
        except ValueError as error:
            failures.append(f"{case.label}: {error}")
            continue
        if all(calls.get(job.name) == job.call() for job in jobs):
            failures.append(f"{case.label}: no job's parameters change")
    assert not failures, "\n".join(failures)


def run_case(case: Case, base_dir: Path, signatures: Signatures, directory: Path) -> tuple[list[str], list[str]]:
    """The jobs ``case`` reran and what is wrong with their outputs."""
    shutil.copytree(base_dir / RESULTS, _workdir(directory) / RESULTS)
    check(case, directory)
    with as_workflow_jobs():
        ran, _ = run_jobs(workflow_jobs(case.config), directory, signatures)
    outputs = [directory / path for job in ran for path in job.outputs]
    return [job.name for job in ran], incomplete_outputs(outputs, rightly_empty(case.config))


@pytest.mark.long
@pytest.mark.parametrize("section", SECTIONS)
def test_every_documented_value_runs_the_jobs_that_read_it(section, base, tmp_path):
    base_dir, signatures = base
    failures, times = [], []
    for number, case in enumerate(case for case in CASES if case.section == section):
        if case.benchmark_scale:
            times.append(f"  -    {case.label}: benchmark scale, run by the benchmarks target")
            continue
        start = time.perf_counter()
        try:
            ran, problems = run_case(case, base_dir, signatures, tmp_path / str(number))
        except Exception as error:  # noqa: BLE001 - every case is reported, then the test fails
            failures.append(f"{case.label}: {type(error).__name__}: {error}")
            continue
        times.append(f"{time.perf_counter() - start:5.1f} s  {case.label}: {', '.join(ran)}")
        if not ran:
            failures.append(f"{case.label}: no job reads it")
        failures += [f"{case.label}: {problem}" for problem in problems]
    print("\n".join(times))
    assert not failures, "\n".join(failures)
