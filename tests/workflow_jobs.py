"""The workflow's jobs for a configuration, run in this process; and the same jobs read from a Snakemake dry run.

:func:`workflow_jobs` lists what ``snakemake -c2`` runs for a configuration
(the default target: every rule but ``index``, which reads the executed
notebooks papermill writes), each :class:`Job` with the parameters or the
command line its rule passes and the files it reads and writes, in an order
in which every job comes after the jobs whose files it reads. It mirrors
``workflow/rules/*.smk`` by hand so that many configurations can be run
without a Snakemake start-up and a kernel per notebook each;
:func:`dry_run_jobs` reads the same jobs from ``snakemake -n -p --forceall``,
and ``tests/test_pipeline.py`` requires the two to agree on
``config/config.yaml``, ``config/test.yaml``, the example model's file and
the option cases' base (same jobs, parameters, inputs and outputs), so the
mirror cannot drift from the rules on those (a branch none of them takes
is checked by hand only).

:func:`run_jobs` runs jobs in-process (the notebooks' cells as papermill runs
them, the scripts through ``runpy``), each only if what it reads -- its
parameters and the bytes of its input files -- differs from a previous run
(:func:`signature`): what Snakemake would rerun on a change of parameters or
inputs, decided on content (the code is the same within one process).
"""

from __future__ import annotations

import hashlib
import json
import shlex
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

#: The results directory of the jobs, relative to the directory they run in.
RESULTS = "results"
#: Rules of a dry run that workflow_jobs does not mirror (besides the benchmarks target's *_benchmark).
_NOT_MIRRORED = ("index", "all", "benchmarks", "end")
#: Where the code a job reads lies (the mirror's inputs are the data files only).
_CODE = ("notebooks/", "src/", "workflow/")
#: Papermill options of the notebook calls that are not notebook parameters.
_PAPERMILL_FLAGS = {"-k": 1, "--no-progress-bar": 0, "--log-output": 0, "--no-report-mode": 0,
                    "--report-mode": 0, "--cwd": 1, "--request-save-on-cell-execute": 0}


@dataclass(frozen=True)
class Job:
    """One job: ``rule`` with ``wildcards``, running ``program`` (a notebook source or a script).

    A notebook's ``parameters`` are what papermill injects (``-y``/``-r``/``-p``),
    a script's ``arguments`` its command line after the script's path.
    ``inputs`` and ``outputs`` are result files (paths under ``results/``);
    ``outputs`` are those the rule declares, but the executed notebook and
    its HTML.
    """

    rule: str
    wildcards: tuple[tuple[str, str], ...]
    program: str
    parameters: Mapping[str, Any] = field(default_factory=dict)
    arguments: tuple[str, ...] = ()
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """``rule`` or ``rule[key=value,...]``: the job's identity in a run."""
        if not self.wildcards:
            return self.rule
        return f"{self.rule}[{','.join(f'{key}={value}' for key, value in self.wildcards)}]"

    def call(self) -> str:
        """The parameters or command line, as one JSON text (what the job's outputs follow from)."""
        return json.dumps({"program": self.program, "parameters": self.parameters,
                           "arguments": list(self.arguments)}, sort_keys=True)


# --- the rules of workflow/rules/*.smk ----------------------------------------------------------------


def _results(*parts: str) -> str:
    return "/".join((RESULTS, *parts))


def _notebook(rule: str, name: str, parameters: Mapping[str, Any], outputs: Mapping[str, Any],
              inputs: Iterable[str] = (), pdfs: Iterable[str] = (), wildcards=()) -> Job:
    """A notebook job: its outputs are parameters too (``output_options`` of common.smk), but the PDFs."""
    files = [path for value in outputs.values() for path in ([value] if isinstance(value, str) else value)]
    return Job(rule, tuple(wildcards), f"notebooks/{name}.py", {**parameters, **outputs},
               inputs=tuple(inputs), outputs=tuple([*files, *pdfs]))


def _paper_figures(stem: str, sizes: list[int], offset: int, suffix: str) -> list[str]:
    """``paper_figures`` of common.smk: the paper's numbered figure of each size."""
    return [_results("figures", f"fig{m + offset:02d}_{stem}_m{m}.{suffix}") for m in sizes]


def _without_reading(section: Mapping[str, Any]) -> dict:
    return {key: value for key, value in section.items() if key != "reading"}


def _verdicts(section: Mapping[str, Any]) -> dict:
    """The verdicts parameter of a study notebook whose figures take the paper's reading."""
    paper = section.get("reading", "paper") == "paper"
    return {"verdicts": _results("tables", "readings_verdicts.csv")} if paper else {}


def _error_control(config: Mapping[str, Any]):
    from reducedbasis_studies.settings import ErrorControlSettings

    return ErrorControlSettings.from_config(config.get("error_control", {}), "error_control")


def _study_settings(config: Mapping[str, Any], study: str, models: Mapping[str, Any], with_summary=False) -> str:
    """``study_settings`` of common.smk."""
    settings = ({"grid": config["grid"], "model": models[study]} if study in models
                else {"grid": config["grid"], "study": config[study]})
    if with_summary:
        control = _error_control(config)
        settings |= {"summary": config["summary"], "error_control": {"t_min": control.t_min, "rule": control.rule}}
    return json.dumps(settings, sort_keys=True)


def _model_files(section: Mapping[str, Any]) -> list[str]:
    from reducedbasis_studies.settings.models import model_file_paths

    return model_file_paths(section)


def _taylor_job(config) -> Job:
    return _notebook("taylor_coefficients", "01_taylor_coefficients", {"taylor": config["taylor"]},
                     {"out_csv": _results("data", "taylor_coefficients.csv"),
                      "out_fig": _results("figures", "fig02_taylor.png")},
                     pdfs=[_results("figures", "fig02_taylor.pdf")])


def _readings_job(config) -> Job:
    return _notebook("readings", "07_readings",
                     {"grid": config["grid"], "spring_mass": _without_reading(config["spring_mass"]),
                      "crane": _without_reading(config["crane"])},
                     {"out_csv": _results("tables", "readings.csv"),
                      "out_verdicts": _results("tables", "readings_verdicts.csv"),
                      "figs": [_results("figures", f"readings_err_max_{study}.png")
                               for study in ("spring_mass", "crane")]})


def _spring_mass_job(config) -> Job:
    section = config["spring_mass"]
    verdicts = _verdicts(section)
    return _notebook("spring_mass", "02_spring_mass", {"grid": config["grid"], "spring_mass": section, **verdicts},
                     {"out_csv": _results("data", "spring_mass.csv"),
                      "out_errors": _results("tables", "spring_mass_errors.csv"),
                      "figs": _paper_figures("spring_mass", section["m"], 2, "png"),
                      "fig_readings": _results("figures", "spring_mass_readings.png")},
                     inputs=verdicts.values(),
                     pdfs=[*_paper_figures("spring_mass", section["m"], 2, "pdf"),
                           _results("figures", "spring_mass_readings.pdf")])


#: The crane notebook's figures besides Figs. 11-14 (CRANE_EXTRA_FIGURES of crane.smk), PNG and PDF each.
CRANE_EXTRA_FIGURES = ("readings", "lab_forces", "truss", "frames", "jumps")


def _crane_job(config) -> Job:
    section = config["crane"]
    verdicts = _verdicts(section)
    tables = {f"out_{name}": _results("tables", f"crane_{name}.csv")
              for name in ("errors", "jumps", "forms", "cost", "tolerance", "integration", "exact")}
    figures = {f"fig_{name}": _results("figures", f"crane_{name}.png") for name in CRANE_EXTRA_FIGURES}
    return _notebook("crane", "03_crane", {"grid": config["grid"], "crane": section, **verdicts},
                     {**tables, "out_csv": _results("data", "crane.csv"),
                      "figs": _paper_figures("crane", section["m"], 7, "png"), **figures,
                      "fig_motion": _results("figures", "crane_motion.gif")},
                     inputs=verdicts.values(),
                     pdfs=[*_paper_figures("crane", section["m"], 7, "pdf"),
                           *(_results("figures", f"crane_{name}.pdf") for name in CRANE_EXTRA_FIGURES)])


def _summary_runs_jobs(config, study: str, models) -> list[Job]:
    """``summary_runs`` (the fixed schedules) and ``summary_twins`` (their controlled twins) of one study."""
    settings = _study_settings(config, study, models, with_summary=True)
    files = _model_files(models[study]) if study in models else []
    return [Job(rule, (("study", study),), "workflow/scripts/summary_runs.py",
                arguments=(study, settings, _results("tables", f"summary_{kind}_{study}.csv"), rows),
                inputs=tuple(files), outputs=(_results("tables", f"summary_{kind}_{study}.csv"),))
            for rule, kind, rows in (("summary_runs", "runs", "fixed"), ("summary_twins", "twins", "controlled"))]


def _sweep_points(config, study: str) -> list[list]:
    """``[T, dt, path]`` of each sweep point, in the order of ``SWEEP_POINTS`` (summary.smk)."""
    sweep = config["sweep"]
    return [[period, spacing, _results("sweeps", study, f"T{period}_dt{spacing}.csv")]
            for period in sweep["T"] for spacing in sweep["dt"]]


def _sweep_job(config, study: str, models) -> Job:
    points = _sweep_points(config, study)
    return Job("sweep", (("study", study),), "workflow/scripts/sweep.py",
               arguments=(study, _study_settings(config, study, models), str(config["sweep"]["m"][study]),
                          json.dumps(points)),
               outputs=tuple(path for *_, path in points))


def _adaptive_job(config, studies: list[str]) -> Job:
    return _notebook("adaptive", "06_adaptive",
                     {"studies": studies, "grid": config["grid"], "spring_mass": config.get("spring_mass", {}),
                      "crane": config.get("crane", {}), "adaptive": config["adaptive"]},
                     {"tables": [_results("tables", f"adaptive_{study}.csv") for study in studies],
                      "indicator_figs": [_results("figures", f"indicator_vs_error_{study}.png") for study in studies],
                      "comparison_figs": [_results("figures", f"adaptive_vs_fixed_{study}.png") for study in studies]})


def _error_control_jobs(config) -> list[Job]:
    """One ``error_control_system`` job per held-out system (``held_out_settings``), then the notebook."""
    control = config.get("error_control", {})
    settings = json.dumps({"grid": config["grid"],
                           "error_control": {key: value for key, value in control.items() if key != "systems"}},
                          sort_keys=True)
    systems = _error_control(config).systems
    parts = [_results("error_control", f"{system}.csv") for system in systems]
    jobs = [Job("error_control_system", (("system", system),), "workflow/scripts/error_control_system.py",
                arguments=(system, settings, part), outputs=(part,))
            for system, part in zip(systems, parts)]
    return [*jobs, _notebook("error_control", "09_error_control", {"error_control": control, "parts": parts},
                             {"table": _results("tables", "error_control.csv"),
                              "scores_table": _results("tables", "error_control_scores.csv"),
                              "figure": _results("figures", "error_control.png")},
                             inputs=parts, pdfs=[_results("figures", "error_control.pdf")])]


def _scaling_job(config) -> Job:
    return _notebook("scaling", "05_scaling", {"grid": config["grid"], "scaling": config["scaling"]},
                     {"out_csv": _results("tables", "scaling.csv"),
                      "out_targets": _results("tables", "scaling_targets.csv"),
                      "out_fig": _results("figures", "scaling.png")}, pdfs=[_results("figures", "scaling.pdf")])


def _space_crane_job(config) -> Job:
    figures = {"out_truss": "truss", "out_tip": "tip", "out_forces": "lab_forces", "out_cost": "error_vs_cost"}
    return _notebook("space_crane", "10_space_crane", {"space_crane": config.get("space_crane", {})},
                     {"out_csv": _results("data", "space_crane.csv"),
                      "out_runs": _results("tables", "space_crane_runs.csv"),
                      "out_summary": _results("tables", "space_crane_summary.csv"),
                      **{name: _results("figures", f"space_crane_{stem}.png") for name, stem in figures.items()},
                      "out_motion": _results("figures", "space_crane_motion.gif")},
                     pdfs=[_results("figures", f"space_crane_{stem}.pdf") for stem in figures.values()])


def _model_job(config, name: str, section: Mapping[str, Any]) -> Job:
    runs, twins = (_results("tables", f"summary_{kind}_{name}.csv") for kind in ("runs", "twins"))
    return _notebook("model", "08_model", {"name": name, "grid": config["grid"], "model": section,
                                           "runs": runs, "twins": twins},
                     {"out_csv": _results("data", f"{name}.csv"),
                      "fig_output": _results("figures", f"model_{name}_output.png"),
                      "fig_cost": _results("figures", f"model_{name}_error_vs_cost.png")},
                     inputs=[runs, twins, *_model_files(section)],
                     pdfs=[_results("figures", f"model_{name}_{kind}.pdf") for kind in ("output", "error_vs_cost")],
                     wildcards=(("model", name),))


def _summary_job(config, paper: list[str], models: Mapping[str, Any], space_crane: bool) -> Job:
    studies = paper + list(models)
    table_studies = studies + (["space_crane"] if space_crane else [])
    runs = [_results("tables", f"summary_{kind}_{study}.csv") for kind in ("runs", "twins") for study in studies]
    runs += [_results("tables", "space_crane_summary.csv")] if "space_crane" in table_studies else []
    data = [_results("data", f"{study}.csv") for study in studies]
    sweeps = [path for study in paper for *_, path in _sweep_points(config, study)]
    data_runs = {study: {"form": "standard", "b": 0.0} for study in studies}
    if "spring_mass" in studies:
        spring = config["spring_mass"]
        data_runs["spring_mass"] = {"form": spring["form"], "b": float(spring["backtrack"])}
    return _notebook("summary", "04_summary",
                     {"studies": table_studies, "data_studies": studies, "sweep_studies": paper,
                      "runs": runs, "data": data, "data_runs": data_runs, "sweeps": sweeps},
                     {"out_csv": _results("tables", "summary.csv"), "out_md": _results("tables", "summary.md"),
                      "out_fig": _results("figures", "summary_error_vs_cost.png"),
                      "sweep_figs": [_results("figures", f"sweep_T_dt_{study}.png") for study in paper]},
                     inputs=[*runs, *data, *sweeps])


def workflow_jobs(config: Mapping[str, Any]) -> list[Job]:
    """The jobs of ``snakemake -c2`` on ``config`` (the Snakefile's ``all`` target), producers first."""
    paper_run = config.get("paper_studies", True)
    paper = [study for study in ("spring_mass", "crane") if paper_run and study in config]
    models = config.get("models") or {}
    jobs: list[Job] = []
    if paper_run:
        jobs += [_taylor_job(config), _readings_job(config), _spring_mass_job(config), _crane_job(config)]
    for study in [*paper, *models]:
        jobs += _summary_runs_jobs(config, study, models)
    jobs += [_sweep_job(config, study, models) for study in paper]
    if paper_run:
        jobs += [_adaptive_job(config, [study for study in ("spring_mass", "crane") if study in config]),
                 *_error_control_jobs(config), _scaling_job(config), _space_crane_job(config)]
    jobs += [_model_job(config, name, section) for name, section in models.items()]
    return [*jobs, _summary_job(config, paper, models, space_crane=paper_run and "space_crane" in config)]


def study_jobs(config: Mapping[str, Any], studies: tuple[str, ...]) -> list[Job]:
    """The jobs of the paper's ``studies`` alone (``("spring_mass",)``, or with ``"crane"``), producers first.

    A smaller workflow for the drawn configurations of
    ``tests/config_draws.py``: the taylor job, the readings job if the crane
    is among ``studies`` (else the study jobs read verdicts placed in
    ``results/tables``), each study's job, summary runs and sweep, and the
    adaptive and summary notebooks over ``studies`` only (the workflow runs
    them over both, and the summary with the models and the space crane).
    """
    studies = [study for study in ("spring_mass", "crane") if study in studies]
    jobs = [_taylor_job(config), *([_readings_job(config)] if "crane" in studies else [])]
    jobs += [{"spring_mass": _spring_mass_job, "crane": _crane_job}[study](config) for study in studies]
    for study in studies:
        jobs += _summary_runs_jobs(config, study, {})
    jobs += [_sweep_job(config, study, {}) for study in studies]
    return [*jobs, _adaptive_job(config, studies), _summary_job(config, studies, {}, space_crane=False)]


# --- the same jobs from a Snakemake dry run ----------------------------------------------------------


def dry_run_jobs(text: str, workdir: Path) -> list[Job]:
    """The jobs of a ``snakemake -n -p --forceall`` output ``text`` (run in ``workdir``) that workflow_jobs mirrors.

    Every rule's but ``index`` and the targets' (``all``, ``benchmarks``)
    and the benchmarks target's (``*_benchmark``).

    Absolute paths under ``workdir`` are made relative to it; a notebook
    call's papermill options become its parameters (``-y`` mappings, ``-r``
    strings, ``-p`` numbers), a script call's words after the script its
    arguments (up to the log redirection).
    """
    jobs, block = [], None
    for line in [*text.splitlines(), "rule end:"]:
        stripped = line.strip()
        if line.startswith(("rule ", "localrule ")) and stripped.endswith(":"):
            if block and block["rule"] not in _NOT_MIRRORED and not block["rule"].endswith("_benchmark"):
                jobs.append(_dry_run_job(block, workdir))
            block = {"rule": stripped.split()[1].rstrip(":"), "wildcards": (), "outputs": (), "inputs": ()}
        elif block is None:
            continue
        elif stripped.startswith("input: "):
            block["inputs"] = tuple(path.strip() for path in stripped.removeprefix("input: ").split(", "))
        elif stripped.startswith("output: "):
            block["outputs"] = tuple(path.strip() for path in stripped.removeprefix("output: ").split(", "))
        elif stripped.startswith("wildcards: "):
            pairs = stripped.removeprefix("wildcards: ").split(", ")
            block["wildcards"] = tuple(tuple(pair.split("=", 1)) for pair in pairs)
        elif stripped.startswith("Shell command: "):
            block["shell"] = stripped.removeprefix("Shell command: ")
    return jobs


def _dry_run_job(block: dict, workdir: Path) -> Job:
    prefix = f"{workdir}/"
    words = [word.removeprefix(prefix) for word in shlex.split(block["shell"])]
    start = next(i for i, word in enumerate(words) if word.startswith("workflow/scripts/"))
    end = next((i for i, word in enumerate(words) if word in {">", "&&", ";", "|"} and i > start), len(words))
    outputs = tuple(path for path in block["outputs"] if not path.startswith(f"{RESULTS}/notebooks/"))
    inputs = tuple(path for path in (path.removeprefix(prefix) for path in block["inputs"])
                   if not path.startswith(_CODE))
    if not words[start].endswith("run_notebook.py"):
        return Job(block["rule"], block["wildcards"], words[start], arguments=tuple(words[start + 1:end]),
                   inputs=inputs, outputs=outputs)
    parameters: dict[str, Any] = {}
    index = start + 3  # the script, the source, then the executed notebook's path
    while index < end:
        option = words[index]
        if option in ("-r", "-p"):
            value = words[index + 2]
            parameters[words[index + 1]] = value if option == "-r" else yaml.safe_load(value)
            index += 3
        elif option == "-y":
            parameters.update(yaml.safe_load(words[index + 1]))
            index += 2
        else:
            index += 1 + _PAPERMILL_FLAGS.get(option, 0)
    return Job(block["rule"], block["wildcards"], words[start + 1], parameters, inputs=inputs, outputs=outputs)


def job_differences(mirrored: list[Job], dry_run: list[Job]) -> list[str]:
    """What the mirror and the dry run disagree on: jobs, programs, parameters, arguments, outputs."""
    ours, theirs = ({job.name: job for job in jobs} for jobs in (mirrored, dry_run))
    problems = [f"{name}: only in the dry run" for name in sorted(theirs.keys() - ours.keys())]
    problems += [f"{name}: only in workflow_jobs" for name in sorted(ours.keys() - theirs.keys())]
    for name in sorted(ours.keys() & theirs.keys()):
        mine, real = ours[name], theirs[name]
        for attribute in ("program", "arguments"):
            if getattr(mine, attribute) != getattr(real, attribute):
                problems.append(f"{name}: {attribute} {getattr(mine, attribute)!r} != {getattr(real, attribute)!r}")
        if _plain(mine.parameters) != _plain(real.parameters):
            keys = sorted(set(mine.parameters) | set(real.parameters))
            unequal = [key for key in keys if _plain(mine.parameters.get(key)) != _plain(real.parameters.get(key))]
            problems.append(f"{name}: parameters differ in {unequal}")
        for attribute in ("inputs", "outputs"):
            ours_, theirs_ = set(getattr(mine, attribute)), set(getattr(real, attribute))
            if ours_ != theirs_:
                problems.append(f"{name}: {attribute} {sorted(ours_ ^ theirs_)} in one only")
    return problems


def _plain(value: Any) -> Any:
    """``value`` as papermill's ``-y`` passes it (a YAML round trip)."""
    return yaml.safe_load(yaml.safe_dump(value, default_flow_style=True, width=10**6))


# --- running them ----------------------------------------------------------------------------------


#: What each job read when it last ran, by job name: the digest of :func:`signature`.
Signatures = dict[str, str]


def signature(job: Job, workdir: Path) -> str:
    """The digest of ``job``'s call and of its input files as they are in ``workdir`` now."""
    digest = hashlib.sha256(job.call().encode())
    for path in job.inputs:
        file = workdir / path
        content = file.read_bytes() if file.is_file() else b"<missing>"
        digest.update(f"{path}\0{len(content)}\0".encode() + content)
    return digest.hexdigest()


def run_jobs(jobs: list[Job], workdir: Path, previous: Signatures | None = None) -> tuple[list[Job], Signatures]:
    """Run ``jobs`` in ``workdir``, but those that read what they read in ``previous``; the jobs run, and what all read.

    A job that runs first loses its outputs, so that what it does not write
    is missing afterwards rather than left over.
    """
    from config_draws import run_notebook, run_script, working_directory

    ran, signatures = [], {}
    (workdir / RESULTS).mkdir(parents=True, exist_ok=True)
    for job in jobs:
        signatures[job.name] = signature(job, workdir)
        if previous is not None and previous.get(job.name) == signatures[job.name]:
            continue
        for path in job.outputs:
            (workdir / path).unlink(missing_ok=True)
            (workdir / path).parent.mkdir(parents=True, exist_ok=True)
        if job.program.startswith("notebooks/"):
            run_notebook(Path(job.program).stem, job.parameters, workdir)
        else:
            with working_directory(workdir):
                run_script(Path(job.program).stem, list(job.arguments))
        ran.append(job)
    return ran, signatures

