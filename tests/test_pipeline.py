"""Tests of the Snakemake + papermill workflow.

(a) Static: every papermill parameter a rule passes (``-p``, ``-r``, ``-y``)
    is in the parameters cell of that rule's notebook, and every parameter of
    the notebook is passed (so a pipeline run never falls back to a
    notebook's hand-run defaults). The shell commands are taken from a
    Snakemake dry run, i.e. exactly as Snakemake would run them.
(b) Integration: the workflow on ``config/test.yaml``, with the README's
    example model stacked on it, in a temporary copy of the repository:
    outputs, columns and row counts; a second run has nothing
    to do; data files are byte-identical after a forced rerun; bad
    configurations stop the run before any job with the key named.
"""

from __future__ import annotations

import base64
import fnmatch
import functools
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import jupytext
import numpy as np
import pandas as pd
import papermill
import pytest
import scipy.io
import yaml
from PIL import Image  # (matplotlib's own dependency, which writes the GIFs)

from browser import chromium, raw_tex, reader_report, unset_math
from option_cases import EXAMPLE_MODEL

REPO = Path(__file__).resolve().parents[1]
CONFIGS = ["config/config.yaml", "config/test.yaml"]
SKIP_DIRS = {".git", "results", ".snakemake", ".pytest_cache", ".hypothesis", "__pycache__"}


def snakemake_executable() -> str:
    beside = Path(sys.executable).parent / "snakemake"
    if beside.exists():
        return str(beside)
    found = shutil.which("snakemake")
    if found is None:  # never skip: CI must run this file
        pytest.fail("snakemake is not installed (pip install -r environment.txt)")
    return found


def run_snakemake(workdir: Path, *args: str, timeout: float = 600,
                  cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Snakemake on the workflow copy ``workdir``, run in ``cwd`` (``workdir`` by default)."""
    env = dict(os.environ)
    # Use the copy's own package sources, ahead of the editable install.
    env["PYTHONPATH"] = os.pathsep.join(
        [str(workdir / "src"), *filter(None, [env.get("PYTHONPATH")])]
    )
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    return subprocess.run(
        [snakemake_executable(), *args],
        cwd=workdir if cwd is None else cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@functools.cache
def forced_dry_run(workdir: Path, configfile: str, *targets: str) -> str:
    """The output of ``snakemake -n -p --forceall`` (of the default target, or of ``targets``), once per process."""
    result = run_snakemake(workdir, *targets, "-n", "-p", "--forceall", "--configfile", configfile)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout + result.stderr


def papermill_calls(workdir: Path, configfile: str, *targets: str) -> list[dict]:
    """Parse every papermill call of a forced dry run (of the default target, or of ``targets``)."""
    calls = []
    for line in forced_dry_run(workdir, configfile, *targets).splitlines():
        if not line.startswith("Shell command:") or "run_notebook.py" not in line:
            continue
        words = shlex.split(line.removeprefix("Shell command:"))
        # python .../run_notebook.py <source> <output> <papermill options> > <log> 2>&1
        start = next(i for i, word in enumerate(words) if word.endswith("run_notebook.py"))
        call = {"notebook": words[start + 1], "p": {}, "r": {}, "y": {}}
        index = start + 3
        while index < len(words) and words[index] not in {">", "&&", ";", "|"}:
            option = words[index]
            if option in {"-p", "-r"}:
                call[option[1]][words[index + 1]] = words[index + 2]
                index += 3
            elif option == "-y":
                mapping = yaml.safe_load(words[index + 1])
                assert isinstance(mapping, dict), f"-y needs a YAML mapping: {words[index + 1]!r}"
                call["y"].update(mapping)
                index += 2
            else:
                index += 1
        calls.append(call)
    return calls


def repository_files() -> list[Path]:
    """Tracked and untracked-but-not-ignored files (falls back to a tree walk)."""
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=REPO, capture_output=True, check=True,
        ).stdout.decode().split("\0")
        return [Path(name) for name in listed if name and (REPO / name).is_file()]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for root, dirs, names in os.walk(REPO):
            dirs[:] = [d for d in dirs if d not in SKIP_DIRS and not d.endswith(".egg-info")]
            files += [Path(root, name).relative_to(REPO) for name in names]
        return files


def copy_repository(target: Path) -> Path:
    """The repository's files (tracked and untracked-but-not-ignored) copied into ``target``."""
    for relative in repository_files():
        destination = target / relative
        destination.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / relative, destination)
    return target


@pytest.fixture(scope="module")
def workflow_copy(tmp_path_factory) -> Path:
    return copy_repository(tmp_path_factory.mktemp("workflow"))


def results_snapshot(workdir: Path) -> dict[str, int]:
    results = workdir / "results"
    if not results.exists():
        return {}
    return {str(p.relative_to(results)): p.stat().st_mtime_ns for p in results.rglob("*")}


def load_config(workdir: Path, *configfiles: str) -> dict:
    """The configuration as Snakemake merges it: config.yaml, then each of ``configfiles`` in order."""
    def merge(base, extra):
        for key, value in extra.items():
            if isinstance(value, dict) and isinstance(base.get(key), dict):
                merge(base[key], value)
            else:
                base[key] = value
        return base

    base = yaml.safe_load((workdir / "config/config.yaml").read_text())
    for configfile in configfiles:
        base = merge(base, yaml.safe_load((workdir / configfile).read_text()))
    return base


# -- (a) rules and notebooks agree ------------------------------------------


# The default target on config.yaml; on test.yaml the default target and the benchmarks target
# (its own rules' calls) in one DAG.
TARGETS = [("config/config.yaml", ()), ("config/test.yaml", ("all", "benchmarks"))]


@pytest.mark.slow  # Snakemake dry runs (about 3 s each)
@pytest.mark.parametrize(("configfile", "targets"), TARGETS, ids=["config", "test-all-benchmarks"])
def test_rule_parameters_exist_in_notebooks(workflow_copy, configfile, targets, tmp_path):
    calls = papermill_calls(workflow_copy, configfile, *targets)
    assert calls, "the dry run shows no papermill call"
    if "benchmarks" in targets:  # the benchmarks target's own notebook calls are among them
        assert any(value.startswith("results/benchmarks/") for call in calls for value in call["r"].values())
    for call in calls:
        declared = set(notebook_parameters(workflow_copy / call["notebook"], tmp_path))
        passed = set(call["p"]) | set(call["r"]) | set(call["y"])
        assert passed <= declared, (
            f"{call['notebook']}: passed but not in its parameters cell: "
            f"{sorted(passed - declared)}"
        )
        assert declared <= passed, (
            f"{call['notebook']}: parameters the rule does not pass: "
            f"{sorted(declared - passed)}"
        )
        for name, value in call["p"].items():  # -p is for numbers (and booleans)
            if value not in {"True", "False"}:
                float(value)  # raises on a string passed with -p
        for name, value in call["r"].items():
            assert value, f"{call['notebook']}: empty -r {name}"


@pytest.mark.slow  # (the dry runs of the test above, in the same process)
@pytest.mark.parametrize(("configfile", "targets"), TARGETS, ids=["config", "test-all-benchmarks"])
def test_the_in_process_jobs_are_the_workflows(workflow_copy, configfile, targets):
    """tests/workflow_jobs.py (the option cases' jobs) lists the dry run's jobs, parameters, inputs and outputs."""
    rules = mirrored_dry_run(workflow_copy, configfile, *targets)
    assert rules >= {"crane", "summary", "error_control_system", "space_crane"}


def mirrored_dry_run(workdir: Path, configfile: str, *targets: str) -> set[str]:
    """The rules of the forced dry run, once tests/workflow_jobs.py's mirror is checked equal to its jobs."""
    from workflow_jobs import dry_run_jobs, job_differences, workflow_jobs

    dry_run = dry_run_jobs(forced_dry_run(workdir, configfile, *targets), workdir)
    mirrored = workflow_jobs(load_config(workdir, configfile))
    assert not job_differences(mirrored, dry_run), "\n".join(job_differences(mirrored, dry_run))
    return {job.rule for job in dry_run}


@pytest.mark.slow  # two more dry runs (about 3 s each)
@pytest.mark.parametrize("case", ["example model", "option base"])
def test_the_in_process_jobs_are_the_workflows_with_a_model(workflow_copy, case, tmp_path):
    """The mirror's model jobs too: the README's example (paper_studies: false) and the option cases' base."""
    from option_cases import base_config

    configfile = EXAMPLE_CONFIG
    if case == "option base":
        configfile = str(tmp_path / "base.yaml")
        Path(configfile).write_text(yaml.safe_dump(base_config()), encoding="utf-8")
    rules = mirrored_dry_run(workflow_copy, configfile)
    assert "model" in rules
    if case == "example model":  # paper_studies: false: the model's jobs and a summary of it alone (EXAMPLE_CONFIG)
        assert rules == {"model", "summary_runs", "summary_twins", "summary"}, rules
        planned = forced_dry_run(workflow_copy, configfile)
        assert f"results/data/{EXAMPLE_MODEL}.csv" in planned and "summary_runs_spring_mass" not in planned


def notebook_parameters(source: Path, scratch: Path) -> dict:
    """The parameters papermill finds in a jupytext notebook source."""
    converted = scratch / (source.stem + ".ipynb")
    jupytext.write(jupytext.read(source), converted)
    return papermill.inspect_notebook(str(converted))


def test_every_notebook_source_has_one_tagged_parameters_cell():
    sources = sorted((REPO / "notebooks").glob("*.py"))
    assert sources, "no notebook sources"
    assert not list((REPO / "notebooks").glob("*.ipynb")), "notebooks are kept as jupytext sources"
    for path in sources:
        notebook = jupytext.read(path)
        tagged = [c for c in notebook.cells if "parameters" in c.metadata.get("tags", [])]
        assert len(tagged) == 1, f"{path.name}: needs exactly one cell tagged 'parameters'"


# -- (b) the workflow runs ---------------------------------------------------

# Data files of the test run: path -> (columns, expected row count from config).
def data_runs(methods):
    """Runs per basis size in a data file: four readings for the paper's two methods, one for the others."""
    return sum(4 if method in ("path_derivatives", "snapshots") else 1 for method in methods)


EXPECTED_DATA = {
    "results/data/spring_mass.csv": (
        ["method", "m", "start", "source", "t", "norm_u"],
        lambda c: (1 + data_runs(c["spring_mass"]["methods"]) * len(c["spring_mass"]["m"]))
        * (c["grid"]["samples"] + 1),
    ),
    "results/data/taylor_coefficients.csv": (
        ["m", "k", "derivative", "percent"],
        lambda c: len(c["taylor"]["k"]) * (c["taylor"]["max_derivative"] + 1),
    ),
    "results/data/crane.csv": (
        ["method", "m", "start", "source", "t", "tip", "tau_1", "tau_2"],
        lambda c: (1 + data_runs(c["crane"]["methods"]) * len(c["crane"]["m"])) * (c["grid"]["samples"] + 1),
    ),
    "results/data/space_crane.csv": (
        ["method", "points", "m", "t", "tip_x", "tip_y", "tip_z", "tau_1"],
        lambda c: (1 + (len(c["space_crane"]["methods"]) + ("modal" in c["space_crane"]["methods"]))
                   * len(c["space_crane"]["m"]))
        * (round(c["space_crane"]["duration"] / c["space_crane"]["output_step"]) + 1),
    ),
}
#: The README's example model from files. The workflow test stacks its ``models`` section on
#: config/test.yaml and checks the model's outputs; the file's own plan (``paper_studies: false``) is
#: checked by test_the_in_process_jobs_are_the_workflows_with_a_model; rendering the summary of a model
#: alone is left to the long option test (tests/test_options.py, paper_studies = False).
EXAMPLE_CONFIG = "config/examples/cantilever.yaml"
# The data files rerun for byte-identity here; the space crane's is checked the same way, without the
# workflow, by tests/test_space_crane.py (test_the_study_writes_the_same_bytes_twice).
RERUN_DATA = [*(name for name in EXPECTED_DATA if name != "results/data/space_crane.csv"),
              f"results/data/{EXAMPLE_MODEL}.csv"]
# Tables that hold wall times: checked for layout, exempt from byte-identity.
SUMMARY_COLUMNS = ["study", "method", "form", "m", "T", "dt", "b", "source", "start", "err_max", "err_rms",
                   "traj_err_rel", "basis_flops", "solve_flops", "full_flops", "wall_s", "wall_s_full",
                   "updates", "tolerance", "growing_windows", "a_posteriori", "unreduced_charged",
                   "basis_eval_flops", "solve_eval_flops", "full_eval_flops", "wall_spread", "wall_repeats",
                   "status", "detail", "target_rel", "target", "err_bound", "bound_flops"]
SUMMARY_STUDIES = ("spring_mass", "crane")


def summary_rows(config):
    summary = config["summary"]
    restarted = [method for method in summary["methods"] if method in ("path_derivatives", "snapshots")]
    twins = len(restarted) * len(summary["targets"])  # error-controlled, per target
    paper = sum((len(summary["methods"]) + twins + len(restarted)) * len(summary["forms"]) * len(config[study]["m"])
                for study in SUMMARY_STUDIES if study in config)  # fixed, controlled; the paper's reading
    return paper + space_crane_rows(config["space_crane"])


def space_crane_rows(crane):
    """The space crane's rows of summary.csv: every run of its runs table but the unreduced one."""
    variants = sum(2 if method == "modal" and crane["points"] > 1 else 1 for method in crane["methods"])
    twins = sum(method in ("path_derivatives", "snapshots") for method in crane["methods"])
    return len(crane["m"]) * (variants * len(crane["forms"]) + twins * len(crane["control_targets"]))


EXPECTED_FILES = [
    "results/figures/fig02_taylor.png",
    "results/figures/fig02_taylor.pdf",
    "results/notebooks/01_taylor_coefficients.ipynb",
    "results/notebooks/01_taylor_coefficients.html",
    "results/logs/01_taylor_coefficients.log",
    "results/figures/fig04_spring_mass_m2.png",
    "results/figures/fig06_spring_mass_m4.png",
    "results/figures/spring_mass_readings.png",
    "results/figures/crane_readings.png",
    "results/tables/spring_mass_errors.csv",
    "results/notebooks/02_spring_mass.html",
    "results/tables/summary.md",
    "results/tables/summary_twins_crane.csv",
    "results/figures/summary_error_vs_cost.png",
    "results/figures/sweep_T_dt_spring_mass.png",
    "results/notebooks/04_summary.html",
    "results/notebooks/03_crane.html",
    "results/figures/fig11_crane_m4.png",
    "results/figures/fig14_crane_m7.png",
    "results/figures/crane_lab_forces.png",
    "results/figures/crane_truss.png",
    "results/figures/crane_frames.png",
    "results/figures/crane_jumps.png",
    "results/tables/crane_errors.csv",
    "results/tables/crane_jumps.csv",
    "results/tables/crane_forms.csv",
    "results/tables/crane_cost.csv",
    "results/tables/crane_tolerance.csv",
    "results/tables/crane_integration.csv",
    "results/tables/crane_exact.csv",
    "results/tables/scaling_targets.csv",
    "results/figures/scaling.png",
    "results/figures/scaling.pdf",
    "results/notebooks/05_scaling.html",
    "results/tables/readings.csv",
    "results/tables/readings_verdicts.csv",
    "results/figures/readings_err_max_spring_mass.png",
    "results/figures/readings_err_max_crane.png",
    "results/notebooks/07_readings.html",
    "results/error_control/chain7_graded_masses.csv",
    "results/tables/error_control.csv",
    "results/tables/error_control_scores.csv",
    "results/figures/error_control.png",
    "results/notebooks/09_error_control.html",
    "results/notebooks/10_space_crane.html",
    "results/tables/space_crane_runs.csv",
    "results/tables/space_crane_summary.csv",
    "results/index.html",
    "results/figures/space_crane_truss.png",
    "results/figures/space_crane_tip.png",
    "results/figures/space_crane_lab_forces.png",
    "results/figures/space_crane_error_vs_cost.png",
    "results/figures/space_crane_motion.gif",
    "results/figures/crane_motion.gif",
    f"results/notebooks/08_model_{EXAMPLE_MODEL}.html",
    f"results/data/{EXAMPLE_MODEL}.csv",
    f"results/figures/model_{EXAMPLE_MODEL}_output.png",
    f"results/figures/model_{EXAMPLE_MODEL}_error_vs_cost.png",
]
# The notebooks that open with their findings table (issue 30, item 2).
FINDINGS_FIRST = ["01_taylor_coefficients", "02_spring_mass", "03_crane", "04_summary", "05_scaling",
                  "06_adaptive", "07_readings", f"08_model_{EXAMPLE_MODEL}", "09_error_control", "10_space_crane"]
# The scaling table holds wall times: layout checked, exempt from byte-identity.
SCALING_COLUMNS = ["solver", "N", "n", "m", "steps", "wall_s", "wall_per_step_s", "flops", "tip_err_rel"]
SCALING_SOLVERS = {"reference", "roundoff_floor", "full", "full_solve_ivp", "full_solve_ivp_radau",
                   "reduced_snapshots", "reduced_global", "reduced_global_offline"}


def check_the_example_model(workdir: Path, summary: pd.DataFrame, config: dict) -> None:
    """The example model's rows of the summary and its data file, from the workflow test's run.

    (Its summary rows run test.yaml's ``summary.methods``; every method's summary row on this model
    is tested in-process: tests/test_user_models.py.)
    """
    model = summary[summary.study == EXAMPLE_MODEL]  # the model's runs: each ends in a status it names
    assert set(model.status) <= {"ok", "unstable", "failed", "rank_deficient"}
    assert set(model[model.status == "ok"].method) >= set(config["summary"]["methods"])
    data = pd.read_csv(workdir / f"results/data/{EXAMPLE_MODEL}.csv")  # the model's page: every basis
    assert list(data.columns) == ["method", "m", "start", "source", "t", "output"]
    assert set(data.method) == {"full", "path_derivatives", "snapshots", "ritz", "modal", "guyan", "pod"}


def example_model_file(workdir: Path, directory: Path) -> str:
    """A config file of the example's ``models`` section alone (written in ``directory``), to stack on another."""
    path = directory / "example_model.yaml"
    models = yaml.safe_load((workdir / EXAMPLE_CONFIG).read_text())["models"]
    path.write_text(yaml.safe_dump({"models": models}), encoding="utf-8")
    return str(path)


@pytest.mark.slow
def test_workflow_runs_on_test_config(workflow_copy, tmp_path):
    configfiles = ("config/test.yaml", example_model_file(workflow_copy, tmp_path))
    result = run_snakemake(workflow_copy, "-c2", "--configfile", *configfiles)
    assert result.returncode == 0, result.stdout + result.stderr
    config = load_config(workflow_copy, *configfiles)
    for relative in EXPECTED_FILES:
        path = workflow_copy / relative
        assert path.is_file() and path.stat().st_size > 0, f"missing {relative}"
    check_pages(workflow_copy)
    check_tables(workflow_copy, config)

    # A second run has nothing to do.
    again = run_snakemake(workflow_copy, "-n", "--configfile", *configfiles)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "Nothing to be done" in again.stdout + again.stderr, again.stdout + again.stderr

    # The README's report command as written, after the quick run.
    report = run_snakemake(workflow_copy, "--report", "results/report.html", "--configfile", "config/test.yaml")
    assert report.returncode == 0, report.stdout + report.stderr
    assert (workflow_copy / "results/report.html").stat().st_size > 100_000

    # Editing one study's module reruns only the rules whose notebooks import it.
    scaling = workflow_copy / "src/reducedbasis_studies/scaling.py"
    original = scaling.read_text()
    scaling.write_text(original + "\n# an edit\n")
    try:
        planned = planned_rules(workflow_copy, *configfiles)
    finally:
        scaling.write_text(original)
    assert "scaling" in planned, planned
    assert not {"spring_mass", "crane", "taylor_coefficients"} & planned, planned

    check_rerun_is_byte_identical(workflow_copy, config, tmp_path / "rerun")


def check_pages(workdir: Path) -> None:
    """The rendered pages of a run in ``workdir``: no raw warning, formulas as MathML, every figure shown."""
    for page in (workdir / "results/notebooks").glob("*.html"):  # no path of the build machine
        assert str(workdir) not in page.read_text(encoding="utf-8"), page.name  # (a raw warning's file)
    for executed in (workdir / "results/notebooks").glob("*.ipynb"):  # no raw warning box in any page
        cells = json.loads(executed.read_text(encoding="utf-8"))["cells"]
        stderr = [output for cell in cells for output in cell.get("outputs", []) if output.get("name") == "stderr"]
        assert not stderr, (executed.name, stderr[:1])
        outputs = [output for cell in cells for output in cell.get("outputs", [])]
        # each image shown by show_figure (its size given), none drawn again by an inline backend
        assert all("width" in output.get("metadata", {}).get("image/png", {}) for output in outputs
                   if "image/png" in output.get("data", {})), executed.name
    from reducedbasis_studies.mathml import MATH

    for page in (workdir / "results/notebooks").glob("*.html"):  # formulas typeset offline: MathML, no TeX
        html = " ".join(page.read_text(encoding="utf-8").split())
        stem = page.stem if (REPO / "notebooks" / f"{page.stem}.py").is_file() else "08_model"  # 08_model_<name>
        source = (REPO / "notebooks" / f"{stem}.py").read_text()
        markdown = "\n".join(line[2:] for line in source.splitlines() if line.startswith("# "))
        formulas = [match.group("display") or match.group("inline") for match in MATH.finditer(markdown)
                    if match.group("code") is None]
        assert html.count("<math") >= len(formulas), page.name
        for formula in formulas:
            assert " ".join(f"${formula}$".split()) not in html, (page.name, formula)
        executed = page.with_suffix(".ipynb")  # every figure the notebook writes is shown: the file's own bytes
        packed = "".join(html.split())
        for figure in figure_files(executed):
            encoded = base64.b64encode((workdir / figure).read_bytes()).decode()
            assert f'src="data:image/png;base64,{encoded}"' in packed, (page.name, figure)
    if chromium() is not None:  # (without one, tests/test_browser.py says so as a skip)
        pages_read_offline(workdir, chromium())
    for stem in FINDINGS_FIRST:  # what a notebook found is its first section, before any figure
        page = (workdir / "results/notebooks" / f"{stem}.html").read_text(encoding="utf-8")
        first = page.index("<h2")
        assert "What this notebook found" in page[first:page.index("</h2>", first)], stem
    index = (workdir / "results/index.html").read_text(encoding="utf-8")  # the front page links every page
    pages = sorted(page.relative_to(workdir / "results").as_posix()
                   for page in (workdir / "results/notebooks").glob("*.html"))
    assert pages and all(f'href="{page}"' in index for page in pages), pages
    assert "no statement printed" not in index  # every notebook's first finding is on the front page
    assert all(f'href="{relative.removeprefix("results/")}"' in index for relative in EXPECTED_FILES
               if relative.endswith((".png", ".gif")) and "/benchmarks/" not in relative)
    for stem, gif in (("03_crane", "crane_motion.gif"), ("10_space_crane", "space_crane_motion.gif")):
        with Image.open(workdir / "results/figures" / gif) as image:  # an animation, embedded in its page
            frames = image.n_frames
        page = (workdir / "results/notebooks" / f"{stem}.html").read_text(encoding="utf-8")
        assert frames >= 10 and 'src="data:image/gif;base64,' in page, (gif, frames)


def check_tables(workdir: Path, config: dict) -> None:
    """The data files and tables of a run in ``workdir`` on ``config``: columns, rows and what they must agree on."""
    for relative, (columns, rows) in EXPECTED_DATA.items():
        frame = pd.read_csv(workdir / relative)
        assert list(frame.columns[: len(columns)]) == columns, relative
        assert len(frame) == rows(config), relative
    summary = pd.read_csv(workdir / "results/tables/summary.csv")
    assert list(summary.columns) == SUMMARY_COLUMNS
    assert len(summary[summary.study != EXAMPLE_MODEL]) == summary_rows(config)
    paper = summary[summary.study.isin(SUMMARY_STUDIES)]
    assert (paper.status == "ok").all()  # every run of the paper studies completes and stays bounded
    check_the_example_model(workdir, summary, config)
    # err_max of the summary's rows, recomputed from the data file, matches the table
    # (the carried rows and those of the paper's reading, start = unreduced).
    springs = pd.read_csv(workdir / "results/data/spring_mass.csv")
    full = springs[springs.method == "full"].norm_u.to_numpy()
    standard = summary[(summary.study == "spring_mass") & (summary.form == "standard")
                       & summary.method.isin(config["spring_mass"]["methods"])]  # fixed schedules of the data file
    needs_unreduced = (summary.start == "unreduced") | (summary.source == "reference") | (summary.method == "pod")
    assert (summary.a_posteriori == needs_unreduced).all()
    assert set(standard.start) == {"reduced", "unreduced"}
    for row in standard.itertuples():
        reduced = springs[(springs.method == row.method) & (springs.m == row.m) & (springs.start == row.start)
                          & (springs.source == row.source)].norm_u.to_numpy()
        assert row.err_max == pytest.approx(abs(reduced - full).max(), rel=1e-12, abs=0)
    scaling = pd.read_csv(workdir / "results/tables/scaling.csv")
    assert list(scaling.columns[: len(SCALING_COLUMNS)]) == SCALING_COLUMNS
    assert set(scaling.solver) == SCALING_SOLVERS
    assert len(scaling) == len(SCALING_SOLVERS) * len(config["scaling"]["sizes"])
    assert (scaling.wall_s > 0).all() and scaling.tip_err_rel.notna().all()
    readings = pd.read_csv(workdir / "results/tables/readings.csv")
    per_reading = 2 * (len(config["spring_mass"]["m"]) + len(config["crane"]["m"]) * len(config["crane"]["backtracks"]))
    assert len(readings) == 4 * per_reading
    assert readings.groupby(["start", "source"]).paper_reading.all().sum() == 1  # exactly one reading marked
    # Both studies draw their figures under the reading the readings rule marked, and say so.
    marked = readings[readings.paper_reading].iloc[0]
    for notebook in ("02_spring_mass", "03_crane"):
        text = (workdir / f"results/notebooks/{notebook}.ipynb").read_text()
        assert f"drawn under the reading **({marked.start}, {marked.source})**" in text, notebook
    control = pd.read_csv(workdir / "results/tables/error_control.csv")
    section = config["error_control"]
    from reducedbasis_studies.error_control import COLUMNS, HELD_OUT

    assert list(control.columns) == COLUMNS
    cases = sum(len({m, min(HELD_OUT[name][0]().n, 2 * m)}) for name in section["systems"]
                for m in HELD_OUT[name][1].sizes)  # starting sizes, each kept and grown
    assert len(control) == cases * len(section["methods"]) * len(section["targets"])
    assert (control.m_final >= control.m).all() and (control.m_final <= control.m_max).all()
    taylor = pd.read_csv(workdir / "results/data/taylor_coefficients.csv")
    assert taylor["m"].dtype.kind == "i" and taylor["derivative"].dtype.kind == "i"
    below_m = taylor[taylor["derivative"] < taylor["m"]]
    assert (below_m["percent"] == 100.0).all()


def check_rerun_is_byte_identical(workdir: Path, config: dict, rerun: Path) -> None:
    """The data jobs of ``config`` rerun in-process into ``rerun``: their data files equal those of ``workdir``."""
    # Data files are byte-identical when the jobs that write them run again by another route: not in
    # Snakemake's papermill kernels but as their notebooks' cells in this test's process
    # (tests/workflow_jobs.py), into a fresh directory holding copies of their inputs only. Of the
    # tables they write, those that differ are among those the README and docs/outputs.md list as
    # holding wall times.
    from config_draws import as_workflow_jobs
    from workflow_jobs import run_jobs, workflow_jobs

    jobs = [job for job in workflow_jobs(config) if set(job.outputs) & set(RERUN_DATA)]
    for path in {path for job in jobs for path in job.inputs}:
        (rerun / path).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(workdir / path, rerun / path)
    with as_workflow_jobs():
        run_jobs(jobs, rerun)
    for name in RERUN_DATA:
        assert (rerun / name).read_bytes() == (workdir / name).read_bytes(), f"{name} changed between runs"
    tables = {Path(path).name: path for job in jobs for path in job.outputs if path.startswith("results/tables/")}
    assert {"crane_errors.csv", "spring_mass_errors.csv"} <= set(tables)
    changed = {name for name, path in tables.items()
               if (rerun / path).read_bytes() != (workdir / path).read_bytes()}
    listed = wall_time_tables()
    assert all(any(fnmatch.fnmatch(name, pattern) for pattern in listed) for name in changed), (changed, listed)


def figure_files(executed: Path) -> list[str]:
    """The PNG figures an executed notebook was asked to write (its papermill parameters)."""
    parameters = json.loads(executed.read_text(encoding="utf-8"))["metadata"]["papermill"]["parameters"]
    values = [item for value in parameters.values() for item in (value if isinstance(value, list) else [value])]
    return [value for value in values if isinstance(value, str) and value.endswith(".png")]


def pages_read_offline(workdir: Path, executable: str) -> None:
    """Every rendered page and the front page, opened in headless Chromium with no network.

    No formula is left as TeX in the visible text, each is laid out as MathML,
    every image loads, and each notebook shows at least the figures it writes.
    """
    from concurrent.futures import ThreadPoolExecutor

    pages = sorted((workdir / "results/notebooks").glob("*.html")) + [workdir / "results/index.html"]
    scratch = workdir / "browser"
    with ThreadPoolExecutor(2) as pool:  # (one browser per core)
        reports = dict(zip(pages, pool.map(lambda page: reader_report(page, scratch, executable), pages)))
    for page, report in reports.items():
        assert not raw_tex(report), (page.name, raw_tex(report)[:3])
        assert not unset_math(report), (page.name, unset_math(report)[:3])
        assert all(width > 0 for width in report["images"]), (page.name, report["images"])
        executed = page.with_suffix(".ipynb")
        if executed.is_file():
            assert len(report["images"]) >= len(figure_files(executed)), (page.name, figure_files(executed))


def wall_time_tables() -> list[str]:
    """The tables docs/usage.md says hold wall times (file-name patterns); docs/outputs.md lists the same."""
    readme = " ".join((REPO / "docs/usage.md").read_text().split())
    listed = re.search(r"tables with wall times \((.*?)\) are not", readme).group(1)
    patterns = sorted(re.findall(r"`([^`]+)`", listed))
    outputs = " ".join((REPO / "docs/outputs.md").read_text().split())
    bullet = re.search(r"\*\*Files that hold wall times differ from run to run\*\*:(.*?)- The other tables", outputs)
    documented = sorted(name.removeprefix("tables/").replace("<study>", "*")
                        for name in re.findall(r"`(tables/[^`]+)`", bullet.group(1)))
    assert patterns == documented, (patterns, documented)
    return patterns


def planned_outputs(workdir: Path, *configfiles: str, separate_flags: bool = False) -> str:
    """The text of ``snakemake -n`` with the config files after one ``--configfile`` flag, or one flag each."""
    options = [part for name in configfiles for part in ("--configfile", name)] if separate_flags \
        else ["--configfile", *configfiles]
    result = run_snakemake(workdir, "-n", *options)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout + result.stderr


@pytest.mark.slow
def test_the_readme_override_example_stacks_config_files(workflow_copy, tmp_path):
    # README: several files after one --configfile are merged in order; a second flag replaces the first.
    mine = tmp_path / "my.yaml"
    mine.write_text(yaml.safe_dump({"spring_mass": {"m": [2, 3]}}))
    stacked = planned_outputs(workflow_copy, "config/test.yaml", str(mine))
    assert "fig05_spring_mass_m3.png" in stacked and "fig06_spring_mass_m4.png" not in stacked  # my.yaml's m
    assert "fig12_crane_m5.png" not in stacked  # test.yaml's crane.m = [4, 7] is kept
    replaced = planned_outputs(workflow_copy, "config/test.yaml", str(mine), separate_flags=True)
    assert "fig05_spring_mass_m3.png" in replaced and "fig12_crane_m5.png" in replaced  # config.yaml's crane.m


def planned_rules(workdir: Path, *configfiles: str) -> set[str]:
    """Rules a dry run would run (from the job-stats table of ``snakemake -n``)."""
    result = run_snakemake(workdir, "-n", "--configfile", *configfiles)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = (result.stdout + result.stderr).splitlines()
    start = lines.index("Job stats:") + 3  # header, rule, ruler
    rules = set()
    for line in lines[start:]:
        words = line.split()
        if len(words) != 2 or words[0] == "total":
            break
        rules.add(words[0])
    return rules


@pytest.mark.slow
def test_the_workflow_runs_from_another_directory(workflow_copy, tmp_path):
    # Sources (config, notebooks, scripts, src/) are read beside the Snakefile;
    # outputs go under results/ of the working directory. (The whole DAG planned from another
    # directory: test_the_workflow_runs_as_a_module_of_another_workflow.)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    options = ["-s", str(workflow_copy / "Snakefile"), "--configfile", str(workflow_copy / "config/test.yaml")]
    run = run_snakemake(workflow_copy, "results/data/taylor_coefficients.csv", "-c1", *options, cwd=elsewhere)
    assert run.returncode == 0, run.stdout + run.stderr
    assert (elsewhere / "results/data/taylor_coefficients.csv").is_file()
    assert (elsewhere / "results/notebooks/01_taylor_coefficients.html").is_file()


# One case per check the Snakefile calls before the DAG (the schema, then validate_config);
# tests/test_config.py covers every rule of both quickly, in-process.
BAD_CONFIGS = [
    ("m = 0", {"taylor": {"m": 0}}, "config key taylor.m = 0: 0 is less than the minimum of 1"),
    ("m > n", {"spring_mass": {"m": [2, 8]}}, "spring_mass.m = 8"),
]


@pytest.mark.slow
@pytest.mark.parametrize(("case", "override", "named"), BAD_CONFIGS, ids=[c[0] for c in BAD_CONFIGS])
def test_bad_config_fails_before_any_job(workflow_copy, tmp_path, case, override, named):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(override))
    before = results_snapshot(workflow_copy)
    result = run_snakemake(workflow_copy, "-c2", "--configfile", str(bad))
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    assert named in output, output
    assert "Building DAG" not in output, output
    assert results_snapshot(workflow_copy) == before, "a job ran despite the bad config"


@pytest.mark.slow
def test_readme_commands_run(workflow_copy, tmp_path):
    """The README's commands that tests/test_readme.py says are run here."""
    # Dry runs: `snakemake -n`, and `snakemake -c2` with each of its targets (one DAG for the three).
    for command in (["-n"], ["-c2", "-n", "all", "scaling", "benchmarks"]):
        result = run_snakemake(workflow_copy, *command)
        assert result.returncode == 0, (command, result.stdout + result.stderr)
    env = dict(os.environ, PYTHONPATH=str(workflow_copy / "src"))
    # `pytest` is this run; `pytest -m "not slow"` must select all but the workflow tests (this file's,
    # collected in one process: the two workers would collect it twice more, the whole suite 3 s more).
    collected = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-n0", "-m", "not slow",
                                "tests/test_pipeline.py"],
                               cwd=workflow_copy, env=env, capture_output=True, text=True, timeout=300)
    counts = re.search(r"(\d+)/(\d+) tests collected \((\d+) deselected\)", collected.stdout)
    assert collected.returncode == 0 and counts, collected.stdout
    assert int(counts.group(1)) > 0 and int(counts.group(3)) > 0, collected.stdout
    assert "test_workflow_runs_on_test_config" not in collected.stdout, collected.stdout  # slow: deselected
    assert "test_every_notebook_source_has_one_tagged_parameters_cell" in collected.stdout, collected.stdout
    syntax = subprocess.run(["bash", "-n", ".ci/run"], cwd=workflow_copy, capture_output=True, text=True)
    assert syntax.returncode == 0, syntax.stderr
    # The three benchmark commands, each as `python benchmarks/<script> <out.csv> <repeats> <last>`: their
    # __main__ blocks with those arguments, in one interpreter (three would import the package three times).
    commands = [["benchmarks/newmark_scaling.py", str(tmp_path / "newmark.csv"), "1", "3000"],
                # DOP853 runs over 0.5 s of the paper's 2 s (the third argument): what is checked holds on any span.
                ["benchmarks/crane_runs.py", str(tmp_path / "crane_runs.csv"), "1", "100"],
                ["benchmarks/collocation.py", str(tmp_path / "collocation.csv"), "1", "100"]]
    runner = "import runpy, sys\nfor sys.argv in {!r}:\n    runpy.run_path(sys.argv[0], run_name='__main__')"
    benchmark = subprocess.run([sys.executable, "-c", runner.format(commands)], cwd=workflow_copy, env=env,
                               capture_output=True, text=True, timeout=600)
    assert benchmark.returncode == 0, benchmark.stdout + benchmark.stderr
    assert list(pd.read_csv(tmp_path / "newmark.csv").n) == [1000, 3000]  # the sizes up to largest_n
    runs = pd.read_csv(tmp_path / "crane_runs.csv")
    assert set(runs.run) == {"full", "floor", "reduced"} and "machine_cpu" in runs
    timings = pd.read_csv(tmp_path / "collocation.csv")
    assert set(timings.integrator) == {"dop853", "gauss4"} and (timings.u_difference < 1e-9).all()
    assert runs.tip_difference_m[runs.evaluation == "bar_by_bar"].iloc[0] < 1e-10


# -- (d) a structure from files ------------------------------------------------


@pytest.mark.slow
def test_a_bad_model_file_fails_before_any_job(workflow_copy, tmp_path):
    stiffness = scipy.io.mmread(workflow_copy / "config/examples/cantilever/stiffness.mtx").toarray()
    stiffness[0, 5] += 1.0
    np.save(tmp_path / "K.npy", stiffness)
    bad = tmp_path / "bad.yaml"
    example = yaml.safe_load((workflow_copy / EXAMPLE_CONFIG).read_text())
    example["models"]["cantilever"]["stiffness"] = str(tmp_path / "K.npy")
    bad.write_text(yaml.safe_dump(example))
    before = results_snapshot(workflow_copy)
    result = run_snakemake(workflow_copy, "-c2", "--configfile", str(bad))
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    assert f"config key models.cantilever: stiffness file '{tmp_path / 'K.npy'}': not symmetric" in output, output
    assert "Building DAG" not in output, output
    assert results_snapshot(workflow_copy) == before, "a job ran despite the bad model file"


# -- (e) reuse: a cluster profile, the workflow as a module ------------------------


@pytest.mark.slow
def test_the_slurm_profile_plans_every_job_with_the_slurm_executor(workflow_copy):
    # A dry run through the Slurm executor plugin (pinned in environment.txt): without it,
    # "--executor slurm" is an invalid choice.
    result = run_snakemake(workflow_copy, "--profile", "profiles/slurm", "-n", "--forceall",
                           "--configfile", "config/test.yaml")  # every job, also after an earlier run
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "Using profile profiles/slurm" in output
    assert "slurm_account=none" in output and "runtime=30" in output
    assert "Job stats:" in output


@pytest.mark.slow
def test_the_workflow_runs_as_a_module_of_another_workflow(workflow_copy, tmp_path):
    host = tmp_path / "host"
    host.mkdir()
    (host / "Snakefile").write_text(f'''import yaml

with open({str(workflow_copy / "config/test.yaml")!r}) as handle:
    settings = yaml.safe_load(handle)


module reducedbasis:
    snakefile:
        {str(workflow_copy / "Snakefile")!r}
    config:
        settings


use rule * from reducedbasis as rb_*
''')
    dry = run_snakemake(workflow_copy, "-n", cwd=host)
    assert dry.returncode == 0 and "rb_summary" in dry.stdout + dry.stderr, dry.stdout + dry.stderr
    # A script rule's job (the test from another directory runs a notebook rule's): its script and
    # the package sources are found beside the module's Snakefile, its output lands under the host.
    run = run_snakemake(workflow_copy, "-c1", "results/error_control/chain7_graded_masses.csv", cwd=host)
    assert run.returncode == 0, run.stdout + run.stderr
    assert (host / "results/error_control/chain7_graded_masses.csv").is_file()


@pytest.mark.slow
def test_pip_install_gives_a_working_package(workflow_copy, tmp_path):
    # A non-editable install of the copy (its dependencies are this environment's): both packages and
    # their data are installed, and the version is the one pyproject.toml sets.
    target = tmp_path / "site"
    install = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps",
                              "--target", str(target), str(workflow_copy)], capture_output=True, text=True)
    assert install.returncode == 0, install.stdout + install.stderr
    version = re.search(r'^version = "(.+)"$', (workflow_copy / "pyproject.toml").read_text(), re.M).group(1)
    probe = ("import reducedbasis, reducedbasis_studies, pathlib; "
             "from reducedbasis.models.spring_mass import spring_mass_system; "
             "from reducedbasis.windows import TimeGrid, simulate_full; "
             "typed = pathlib.Path(reducedbasis.__file__).parent.joinpath('py.typed').is_file(); "
             "print(reducedbasis.__version__, typed, simulate_full(spring_mass_system(), TimeGrid(0.005, 4)).u.shape)")
    env = {**os.environ, "PYTHONPATH": str(target)}
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == [version, "True", "(7,", "5)"], run.stdout
    assert str(target) in subprocess.run([sys.executable, "-c", "import reducedbasis; print(reducedbasis.__file__)"],
                                         capture_output=True, text=True, cwd=tmp_path, env=env).stdout
