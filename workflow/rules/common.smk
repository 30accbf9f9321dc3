# Helpers shared by the study rules. Included first by the Snakefile; rule
# files hold rules only, their helpers live here.
#
# The study rules share one pattern (taylor.smk is the template to copy).
#   input:   the source notebook, plus notebook_sources(...): the package
#            modules the notebook imports, directly or through other modules,
#            so that a change to one study's code reruns only that study;
#   output:  the executed notebook and its HTML under results/notebooks/, the
#            data files under results/data/, figures (wrapped in report()) under
#            results/figures/; each named after the notebook parameter that
#            receives its path (a list for a list), the one place it is named,
#            except the PDFs (names with "pdf") the notebook writes beside its PNGs;
#   params:  config values, so that changing one reruns the rule, and
#            outputs=output_options (the outputs as papermill options);
#   log:     results/logs/<notebook>.log (papermill and nbconvert output);
#   shell:   notebook_shell(...) with one papermill parameter option per
#            config value or input.

import functools
import json
import re
import shlex
from pathlib import Path

import yaml

# Only modules without scipy: this runs at every Snakemake start-up (reducedbasis.choices).
from reducedbasis_studies.import_scan import import_statements
from reducedbasis_studies.settings import ErrorControlSettings
from reducedbasis_studies.settings.models import model_file_paths

# Threads of the timing rules: every core given with --cores, so that nothing
# runs beside them; 1 where no core count is given (--report, --lint, -n).
ALL_CORES = workflow.resource_settings.cores or 1

# Top-level packages whose modules are tracked as rule inputs (under src/).
PACKAGES = ("reducedbasis", "reducedbasis_studies")

# The repository: sources (notebooks, scripts, src/) are read from here, so the
# workflow runs from any directory (snakemake -s <repo>/Snakefile); outputs go
# under results/ of the working directory.
# (this file's directory is workflow/rules/ of the repository, also when the
# workflow is used as a Snakemake module from another one).
REPO = Path(workflow.current_basedir).parents[1]


def source(path):
    """Absolute path of a repository file given relative to the repository root."""
    return str(REPO / path)


def _module_file(module):
    """The source file of a module of PACKAGES (``None`` if it is not a module there)."""
    base = REPO.joinpath("src", *module.split("."))
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    return None


def _imported_modules(source, module=None):
    """Absolute names of the PACKAGES modules that Python ``source`` imports.

    ``module`` is the importing module's own name, for relative imports.
    ``from package import name`` counts ``package.name`` when it is a module.
    """
    found = set()
    for statement in import_statements(source):
        if statement.kind == "import":
            candidates = list(statement.names)
        elif statement.level and module is None:
            continue  # (a script has no package: a string that reads as a relative import)
        else:
            base = statement.module
            if statement.level:
                package = module.split(".")
                if _module_file(module).name != "__init__.py":
                    package = package[:-1]
                package = package[: len(package) - (statement.level - 1)]
                base = ".".join(
                    package + ([statement.module] if statement.module else [])
                )
            candidates = [base] + [f"{base}.{name}" for name in statement.names]
        for name in candidates:
            parts = name.split(".")
            if parts[0] not in PACKAGES:
                continue
            # importing a.b.c runs a/__init__.py and a/b/__init__.py too
            found.update(".".join(parts[:k]) for k in range(1, len(parts) + 1))
    return {name for name in found if _module_file(name) is not None}


def _closure(modules):
    """Source files of ``modules`` and of everything they import, sorted."""
    seen, queue = set(), list(modules)
    while queue:
        name = queue.pop()
        if name in seen:
            continue
        seen.add(name)
        queue.extend(_module_imports(name) - seen)
    return sorted(str(_module_file(name)) for name in seen)


@functools.cache
def _module_imports(name):
    """:func:`_imported_modules` of the PACKAGES module ``name``, scanned once per Snakemake run."""
    return frozenset(_imported_modules(_module_file(name).read_text(), name))


def notebook_sources(notebook):
    """Package sources a notebook's code imports (directly or not).

    ``notebook`` is relative to the repository root. The notebook sources are
    jupytext percent scripts: Python files whose Markdown cells are comments,
    so their imports scan as a script's (reducedbasis_studies.import_scan).
    """
    return script_sources(notebook)


def script_sources(script):
    """Package sources a Python script (relative to the repository root) imports, directly or not."""
    return _closure(_imported_modules((REPO / script).read_text()))


# Where the benchmarks target (snakemake -c2 benchmarks) writes: the same
# layout as results/ (notebooks/, tables/, figures/, logs/, error_control/).
BENCHMARKS = "results/benchmarks"


def notebook_outputs(name, root="results"):
    """Paths of the executed notebook and its HTML rendering for `name` (under `root`)."""
    return {
        "nb": f"{root}/notebooks/{name}.ipynb",
        "html": f"{root}/notebooks/{name}.html",
    }


def log_path(name, root="results"):
    return f"{root}/logs/{name}.log"


def reported(path, root, caption, category):
    """``path`` in the Snakemake report (under ``results/``); a plain path under another root."""
    if root != "results":
        return path
    return report(path, caption=caption, category=category)


def yaml_param(name, value):
    """One papermill `-y` argument: `name: value` as a one-line YAML mapping.

    Use for lists (papermill's `-p` would pass them as strings). Quote it in
    the shell command with `:q`, e.g. `-y {params.k:q}`.
    """
    return yaml.safe_dump({name: value}, default_flow_style=True, width=10**6).strip()


def paper_figures(stem, sizes, offset, extension):
    """Paths of the paper's numbered figures: ``fig{m + offset:02d}_{stem}_m{m}.{extension}``.

    The paper numbers Figs. 4-8 for the chain's m = 2-6 (offset 2) and
    Figs. 11-14 for the crane's m = 4-7 (offset 7).
    """
    return [
        f"results/figures/fig{m + offset:02d}_{stem}_m{m}.{extension}" for m in sizes
    ]


READINGS_VERDICTS = "results/tables/readings_verdicts.csv"

# The paper's studies run unless paper_studies: false; the structures a user
# brings as matrix files, by name (models.smk; the files a model reads,
# model_file_paths(section), are inputs of its rules, so a changed file reruns them).
PAPER = config.get("paper_studies", True)
MODELS = config.get("models") or {}


def reading_inputs(section):
    """The readings study's verdicts when a study's figures take the paper's reading.

    ``reading: paper`` (the default) draws the figures under the reading the
    readings rule selects, so the study rule waits for its verdicts; an
    explicit ``[start, source]`` needs nothing.
    """
    return (
        {"verdicts": READINGS_VERDICTS}
        if section.get("reading", "paper") == "paper"
        else {}
    )


def without_reading(section):
    """A study section without its figures' ``reading``, which the readings study does not use.

    (Changing a figure's reading then does not rerun the readings study.)
    """
    return {key: value for key, value in section.items() if key != "reading"}


def reading_option(section):
    """The papermill option naming the verdicts file (``-r verdicts ...``), or none."""
    return ["-r verdicts {input.verdicts:q}"] if reading_inputs(section) else []


def data_runs(config, studies):
    """Per study the form and backtrack time of the runs its data file holds."""
    settings = {"crane": {"form": "standard", "b": 0.0}}
    settings.update({name: {"form": "standard", "b": 0.0} for name in MODELS})
    if "spring_mass" in config:
        spring = config["spring_mass"]
        settings["spring_mass"] = {
            "form": spring["form"],
            "b": float(spring["backtrack"]),
        }
    return {study: settings[study] for study in studies}


def study_settings(config, study, with_summary=False):
    """The config sections a script needs, as one JSON argument (a model's under "model")."""
    if study in MODELS:
        settings = {"grid": config["grid"], "model": MODELS[study]}
    else:
        settings = {"grid": config["grid"], "study": config[study]}
    if with_summary:
        settings["summary"] = config["summary"]
        # The controller's settings only, defaults filled in: the held-out study's other keys
        # do not change the summary.
        control = ErrorControlSettings.from_config(
            config.get("error_control", {}), "error_control"
        )
        settings["error_control"] = {"t_min": control.t_min, "rule": control.rule}
    return json.dumps(settings, sort_keys=True)


def held_out_settings(config):
    """The settings of one held-out system's job (rule error_control_system), as one JSON argument.

    Without the list of systems: adding or dropping one does not rerun the others.
    """
    control = config.get("error_control", {})
    return json.dumps(
        {
            "grid": config["grid"],
            "error_control": {
                key: value for key, value in control.items() if key != "systems"
            },
        },
        sort_keys=True,
    )


def held_out_systems(config):
    """The held-out systems of the error-control evaluation of ``config`` (defaults filled in)."""
    control = config.get("error_control", {})
    return list(ErrorControlSettings.from_config(control, "error_control").systems)


def output_options(wildcards, output):
    """The papermill options passing a study rule's outputs to its notebook's parameters of the same names.

    ``-r name path`` for a file, ``-y "name: [paths]"`` for a list; not the
    executed notebook and its HTML (``nb``, ``html``) nor the PDFs (names
    with ``pdf``), which the notebook writes beside its PNGs. A rule gives it
    as ``params: outputs=output_options``; :func:`notebook_shell` passes it.
    """
    options = []
    for name, value in output.items():
        if name in ("nb", "html") or "pdf" in name:
            continue
        if isinstance(value, list):
            options += ["-y", yaml_param(name, [str(path) for path in value])]
        else:
            options += ["-r", name, str(value)]
    return " ".join(shlex.quote(option) for option in options)


def notebook_shell(*parameter_options):
    """Shell command: run the notebook source ``{input.nb}`` with papermill, render HTML.

    The source is a jupytext percent-format script (``notebooks/*.py``, a
    diff that reads as code); ``workflow/scripts/run_notebook.py`` turns it
    into a notebook, executes it with papermill and renders the HTML, in one
    process (the three tools' start-ups would cost seconds per notebook).
    ``parameter_options`` are papermill options with Snakemake placeholders,
    one per notebook parameter that is not an output: ``-y {params.section:q}``
    for a config section or a list (see ``yaml_param``), ``-r name {input.x:q}``
    for strings and paths, ``-p name {params.x}`` for numbers; the outputs
    follow from ``params.outputs`` (:func:`output_options`). The rule must
    define input.nb, output.nb, params.outputs, log and threads. The executed
    notebook is written to {output.nb}, the HTML beside it with the same name
    ({output.html}), once at the end (papermill would rewrite it after every
    cell: 0.9 s of the crane notebook's 15 s; a failed job's outputs are
    removed anyway, and its log holds every cell's output).
    """
    threads = (
        "export OMP_NUM_THREADS={threads} OPENBLAS_NUM_THREADS={threads}"
        " MKL_NUM_THREADS={threads}; "
    )
    options = " ".join([*parameter_options, "{params.outputs}"])
    runner = shlex.quote(source("workflow/scripts/run_notebook.py"))
    return (
        f"{threads}python {runner} {{input.nb:q}} {{output.nb:q}} -k python3 --no-progress-bar "
        f"--log-output --no-request-save-on-cell-execute {options} > {{log:q}} 2>&1"
    )


# The inputs and outputs of the rules that the benchmarks target copies,
# under results/ or BENCHMARKS: one list for both. Each names the notebook constant of its
# rule file (SCALING_NB, ...), defined there before the rule.
def scaling_outputs(root):
    """The scaling rule's outputs under ``root`` (``results`` or BENCHMARKS)."""
    return {
        **notebook_outputs(SCALING_NB, root),
        "out_csv": f"{root}/tables/scaling.csv",
        "out_targets": f"{root}/tables/scaling_targets.csv",
        "out_fig": reported(
            f"{root}/figures/scaling.png",
            root,
            "../report/scaling.rst",
            "Large cranes (scaling)",
        ),
        "pdf": f"{root}/figures/scaling.pdf",
    }


def error_control_inputs(root, systems):
    """The error_control rule's inputs: its notebook and the per-system tables under ``root``."""
    return {
        "nb": source(f"notebooks/{ERROR_CONTROL_NB}.py"),
        "src": notebook_sources(f"notebooks/{ERROR_CONTROL_NB}.py"),
        "parts": expand(f"{root}/error_control/{{system}}.csv", system=systems),
    }


def error_control_outputs(root):
    """The error_control rule's outputs under ``root`` (``results`` or BENCHMARKS)."""
    return {
        **notebook_outputs(ERROR_CONTROL_NB, root),
        "table": f"{root}/tables/error_control.csv",
        "scores_table": f"{root}/tables/error_control_scores.csv",
        "figure": reported(
            f"{root}/figures/error_control.png",
            root,
            "../report/error_control.rst",
            "Error-controlled updates",
        ),
        "pdf": f"{root}/figures/error_control.pdf",
    }


def summary_inputs(root):
    """The summary rule's inputs: its timed runs under ``root``, the everyday data files and sweeps."""
    return {
        "nb": source(f"notebooks/{SUMMARY_NB}.py"),
        "src": notebook_sources(f"notebooks/{SUMMARY_NB}.py"),
        "runs": expand(
            f"{root}/tables/summary_{{kind}}_{{study}}.csv",
            kind=("runs", "twins"),
            study=SUMMARY_STUDIES,
        )
        # the space crane's rows, from its everyday notebook (single timed runs)
        + (
            ["results/tables/space_crane_summary.csv"]
            if "space_crane" in SUMMARY_TABLE_STUDIES
            else []
        ),
        "data": [f"results/data/{study}.csv" for study in SUMMARY_STUDIES],
        "sweeps": SWEEP_FILES,
    }


def summary_outputs(root):
    """The summary rule's outputs under ``root`` (``results`` or BENCHMARKS)."""
    return {
        **notebook_outputs(SUMMARY_NB, root),
        "out_csv": f"{root}/tables/summary.csv",
        "out_md": f"{root}/tables/summary.md",
        "out_fig": reported(
            f"{root}/figures/summary_error_vs_cost.png",
            root,
            "../report/summary.rst",
            "Error versus cost",
        ),
        "sweep_figs": reported(
            expand(f"{root}/figures/sweep_T_dt_{{study}}.png", study=PAPER_STUDIES),
            root,
            "../report/sweep.rst",
            "Error versus cost",
        ),
    }


def _flat(items):
    """The paths of a rule's output list, nested lists flattened, as strings."""
    for item in items:
        if isinstance(item, (list, tuple)):
            yield from _flat(item)
        else:
            yield str(item)


def notebook_entry(outputs):
    """[executed notebook, [the rule's other outputs]] of one notebook rule's output list."""
    paths = list(_flat(outputs))
    notebook = next(path for path in paths if path.endswith(".ipynb"))
    return [notebook, [path for path in paths if path != notebook]]
