"""Every command the README and the user documents show is run by a test, as written or as a dry run.

``README_COMMANDS`` says how each command is exercised; a command added to
the README or to :data:`USER_DOCUMENTS` without an entry here fails
:func:`test_every_readme_command_is_covered`.
The runs themselves are in ``tests/test_pipeline.py`` (they need the workflow
copy and, for the report, a finished run).
"""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COMMAND_WORDS = ("snakemake", "pytest", "pip", "python", "bash", "ruff", "snakefmt")
#: The documents a user follows commands from: the README and what it points to for running things.
USER_DOCUMENTS = ("README.md", "docs/usage.md", "docs/results.md", "docs/benchmarks.md", "docs/code.md")

#: README command -> how the tests exercise it.
README_COMMANDS = {
    "pip install -r environment.txt && snakemake -c2": "install: .ci/run; snakemake -c2: dry run",
    "pytest": "this run (the suite itself)",
    "snakemake -c2": "dry run (the full run takes about 3 minutes)",
    "snakemake -c2 --configfile config/test.yaml": "run (test_workflow_runs_on_test_config)",
    "snakemake -n": "run",
    "snakemake --report results/report.html": "run with --configfile config/test.yaml after the quick run",
    "snakemake --report results/report.html --configfile config/test.yaml": "run after the quick run",
    "snakemake --profile profiles/slurm --default-resources slurm_account=<acct>":
        "dry run with the profile (test_the_slurm_profile_plans_every_job_with_the_slurm_executor)",
    'pytest -m "not slow"': "collected (pytest --collect-only -n0): the slow tests deselected",
    "bash .ci/run": "syntax-checked (bash -n); CI runs it",
    "snakemake --lint": "run by .ci/run",
    "ruff check .": "run by .ci/run",
    "snakefmt --check workflow Snakefile": "run by .ci/run",
    "snakemake -c2 scaling": "dry run",
    "snakemake -c2 benchmarks": "dry run (its rules' parameters: test_rule_parameters_exist_in_notebooks)",
    "python benchmarks/newmark_scaling.py [out.csv] [repeats] [largest_n]": "run with an output path",
    "python benchmarks/crane_runs.py [out.csv] [repeats] [samples]":
        "run with an output path, 1 repeat and 100 samples (0.5 s)",
    "python benchmarks/collocation.py [out.csv] [repeats] [samples]":
        "run with an output path, 1 repeat and 100 samples (0.5 s)",
    "python benchmarks/peer_pymor.py [out.csv]":
        "not run: needs the optional pyMOR; its closed-form reference is tested (tests/test_peer_benchmark.py)",
    "pip install pymor==2026.1.1": "not run: optional, benchmark-only dependency",
    "python benchmarks/space_crane.py [prefix] [repeats]":
        "its main() on the default crane over 8 s (tests/test_space_crane_benchmark.py)",
    "python benchmarks/space_crane_tuning.py [out.csv]":
        "its main() on two small cranes over 8 s (tests/test_space_crane_benchmark.py)",
    "python benchmarks/large_model.py [out.csv] [repeats] [elements]":
        "its main() on an 8-element bar (tests/test_large_model_benchmark.py)",
    "python benchmarks/config_robustness.py [out.csv] [examples]":
        "not run: the same draws and checks run in tests/test_config_properties.py",
    "pytest --long": "not run: the long tests (tests/test_config_properties.py, tests/test_options.py)",
    "python benchmarks/error_control.py [out.csv]":
        "not run: its controller is tested (tests/test_controlled.py); about 4 minutes",
    "python benchmarks/error_control.py tune": "not run: the same evaluation on the tuning set",
    "python benchmarks/error_control.py size": "not run: the same evaluation, grow_limit n (tests/test_controlled.py)",
    "python benchmarks/error_bound_effectivity.py [out.csv]":
        "not run: the bound it measures is tested (tests/test_error_estimate.py)",
    "python benchmarks/error_bound_cost.py [out.csv] [sections ...]":
        "not run: the estimators it times are tested (tests/test_projected_residual.py)",
    "snakemake -s <repo>/Snakefile -c2": "run from another directory (test_the_workflow_runs_from_another_directory)",
    "snakemake -c2 --configfile config/examples/cantilever.yaml":
        "dry run (test_the_in_process_jobs_are_the_workflows_with_a_model); its model's jobs run stacked on "
        "config/test.yaml (test_workflow_runs_on_test_config)",
    "python config/examples/write_cantilever.py":
        "its write() into a temporary directory (test_the_example_files_are_what_the_script_writes)",
}


def readme_commands(text: str) -> set[str]:
    """Commands in inline code spans and ``bash`` blocks of the README."""
    commands = set()
    for block in re.findall(r"```bash\n(.*?)```", text, flags=re.S):
        for line in block.splitlines():
            line = line.split("#")[0].strip()
            if line:
                commands.add(line)
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    for span in re.findall(r"`([^`\n]+)`", text.replace("\n", " ")):
        if span.split()[0] in COMMAND_WORDS:
            commands.add(span.strip())
    return commands


def test_every_readme_command_is_covered():
    found = set().union(*(readme_commands((REPO / name).read_text()) for name in USER_DOCUMENTS))
    assert found, "no command found in the README"
    assert found == set(README_COMMANDS), (
        f"commands of {USER_DOCUMENTS} without a test: {sorted(found - set(README_COMMANDS))}; "
        f"listed but gone from the README: {sorted(set(README_COMMANDS) - found)}"
    )


def test_the_readme_python_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", (REPO / "README.md").read_text(), flags=re.S)
    assert blocks, "the README has no Python example"
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
