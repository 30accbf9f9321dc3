"""Workflow configurations drawn from the JSON schema, and the rules they feed run in-process.

Used by ``tests/test_config_properties.py`` (the property: every drawn
configuration is either rejected by :func:`~reducedbasis_studies.config.validate_config`
with a message naming one of its keys, or every rule it feeds runs and writes
complete outputs) and by ``benchmarks/config_robustness.py`` (the tally the
README quotes).

Why not hypothesis-jsonschema: its 0.23.1 release calls
``hypothesis.internal.conjecture.utils.many``, which the pinned Hypothesis
(6.173) no longer has, so every object schema fails to draw.  The schema uses
few keywords (object, array with ``items``/``prefixItems``, number, integer,
string enums, ``const``, ``oneOf``); :func:`schema_strategy` covers exactly
those and raises on any other, so a schema change cannot be skipped silently.

Half the configurations draw their numbers only near the values of
``config/test.yaml`` (scaled by powers of two and ten, or whole multiples of
the grid step), so that many pass and run; the other half ("wild") draw them
so most of the time, over the schema's range otherwise (floats up to 1e3,
integers up to 50 above their minimum), and now and then as NaN or infinity
(which YAML writes as ``.nan``/``.inf`` and the schema's ranges let pass).
Uniform draws over the ranges would almost all be rejected by the grid
rule, and the runs would be too long for a test.
"""

from __future__ import annotations

import json
import math
import os
import re
import runpy
import shutil
import sys
import tempfile
import warnings
from collections.abc import Callable, Mapping
from contextlib import contextmanager, redirect_stdout
from dataclasses import dataclass
from io import StringIO
from pathlib import Path
from typing import Any

import jsonschema
import jupytext
import numpy as np
import pandas as pd
import yaml
from hypothesis import strategies as st

REPO = Path(__file__).resolve().parents[1]
#: The sections that feed the chain's rules, and every section.
CHAIN_SECTIONS = ("grid", "taylor", "spring_mass", "summary", "sweep", "adaptive")
ALL_SECTIONS = (*CHAIN_SECTIONS, "crane", "scaling")
SCHEMA_PATH = REPO / "workflow" / "schemas" / "config.schema.yaml"
TEST_CONFIG_PATH = REPO / "config" / "test.yaml"
_HANDLED = {"type", "description", "properties", "required", "additionalProperties", "items", "prefixItems",
            "minItems", "maxItems", "uniqueItems", "minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum",
            "enum", "const",
            "oneOf", "$schema"}


@dataclass(frozen=True)
class Scale:
    """How numbers are drawn: near the hints on the grid of ``step`` (s) only, or ``wild`` (anywhere, non-finite)."""

    step: float = 0.005
    wild: bool = False


def load_schema() -> dict:
    with open(SCHEMA_PATH, encoding="utf-8") as handle:
        return yaml.safe_load(handle)


def load_test_config() -> dict:
    with open(TEST_CONFIG_PATH, encoding="utf-8") as handle:
        return yaml.safe_load(handle)


def _near(hint: Any, step: float) -> list[float]:
    """Plausible numbers near ``hint``: it, its scalings by 2 and 10, and a few grid multiples."""
    values = [step * k for k in (1, 2, 3, 8, 20, 80)]
    if isinstance(hint, (int, float)) and not isinstance(hint, bool):
        values += [hint * factor for factor in (1, 1, 1, 0.5, 2, 0.1, 10)]
    return values


def _number(node: Mapping[str, Any], hint: Any, scale: Scale, integer: bool) -> st.SearchStrategy:
    low = node.get("minimum", node.get("exclusiveMinimum"))
    high = node.get("maximum", node.get("exclusiveMaximum"))

    def inside(value: float) -> bool:
        return ((low is None or value >= low) and ("exclusiveMinimum" not in node or value > low)
                and (high is None or value <= high) and ("exclusiveMaximum" not in node or value < high))

    if integer:  # near the hint, or (wild) up to 50 above the minimum: larger sizes make runs too long to test
        start = int(low if low is not None else 0) + ("exclusiveMinimum" in node)
        hints = [v for v in [hint, start, start + 1] if isinstance(v, int) and not isinstance(v, bool)]
        top = min(high - ("exclusiveMaximum" in node), start + 50) if high is not None else start + 50
        return st.one_of(st.sampled_from(hints), st.sampled_from(hints),
                         st.integers(start, top if scale.wild else min(top, start + 9)))
    near = [v for v in _near(hint, scale.step) if inside(v)]
    wide = st.floats(min_value=low, max_value=high if high is not None else 1e3, allow_nan=False,
                     exclude_min="exclusiveMinimum" in node, exclude_max="exclusiveMaximum" in node)
    if not scale.wild and near:
        return st.sampled_from(near)
    # weights 12 : 2 : 1 (near : anywhere in range : non-finite), by repeating branches of one_of
    choices = [st.sampled_from(near)] * 12 if near else []
    return st.one_of(*choices, wide, wide, st.sampled_from([math.nan, math.inf]))


def schema_strategy(node: Mapping[str, Any], hint: Any = None, scale: Scale | None = None) -> st.SearchStrategy:
    """A strategy for the values of the schema ``node``, near ``hint`` (the test config's value).

    Optional object keys are drawn or left out; required ones always drawn.
    Lists are short (their minimum length plus up to two), their items near
    the hint's first item. Raises ``ValueError`` for a keyword it does not handle.
    """
    unknown = set(node) - _HANDLED
    if unknown:
        raise ValueError(f"schema_strategy does not handle the keyword(s) {sorted(unknown)}")
    scale = scale or Scale()
    if "const" in node:
        return st.just(node["const"])
    if "enum" in node:
        return st.sampled_from(node["enum"])
    if "oneOf" in node:
        return st.one_of(*(schema_strategy(option, hint, scale) for option in node["oneOf"]))
    kind = node.get("type")
    if kind == "object":
        return _object(node, hint if isinstance(hint, Mapping) else {}, scale)
    if kind == "array":
        return _array(node, hint, scale)
    if kind in ("number", "integer"):
        return _number(node, hint, scale, integer=kind == "integer")
    if kind == "boolean":
        return st.booleans()
    raise ValueError(f"schema_strategy does not handle the node {dict(node)!r}")


def _object(node: Mapping[str, Any], hint: Mapping[str, Any], scale: Scale) -> st.SearchStrategy:
    properties = node.get("properties", {})
    required = set(node.get("required", []))
    fields = {name: schema_strategy(sub, hint.get(name), scale) for name, sub in properties.items()}
    optional = [name for name in properties if name not in required]

    @st.composite
    def draw(data):
        kept = [name for name in optional if data(st.booleans())]
        return {name: data(fields[name]) for name in properties if name in required or name in kept}

    return draw()


def _array(node: Mapping[str, Any], hint: Any, scale: Scale) -> st.SearchStrategy:
    first = hint[0] if isinstance(hint, list) and hint else None
    if "prefixItems" in node:
        parts = [schema_strategy(item, None, scale) for item in node["prefixItems"]]
        return st.tuples(*parts).map(list)
    item = schema_strategy(node.get("items", {}), first, scale)
    low = node.get("minItems", 0)
    high = min(node.get("maxItems", low + 2), low + 2)
    return st.lists(item, min_size=low, max_size=high, unique=bool(node.get("uniqueItems")))


def drawn_configs(sections: tuple[str, ...], base: Mapping[str, Any] | None = None) -> st.SearchStrategy:
    """Configurations: ``base`` (``config/test.yaml``) with some of ``sections`` drawn from the schema.

    One or two of ``sections`` are drawn whole (near their base values), the
    others kept; the result always passes the schema (draws that do not,
    e.g. two NaNs in a unique list, are filtered out).
    """
    schema = load_schema()
    base = dict(base if base is not None else load_test_config())
    step = float(base["grid"]["step"])
    validator = jsonschema.validators.validator_for(schema)(schema)
    drawn = {(name, wild): schema_strategy(schema["properties"][name], base[name], Scale(step, wild))
             for name in sections for wild in (False, True)}

    @st.composite
    def draw(data):
        chosen = data(st.lists(st.sampled_from(sections), min_size=1, max_size=2, unique=True))
        wild = data(st.booleans())
        return {name: (data(drawn[name, wild]) if name in chosen else value) for name, value in base.items()}

    return draw().filter(validator.is_valid)


# --- the rules, in-process -------------------------------------------------------------------------


def _yaml_round_trip(value: Any) -> Any:
    """The value as a notebook receives it from papermill's ``-y`` option (``yaml_param``)."""
    return yaml.safe_load(yaml.safe_dump(value, default_flow_style=True, width=10**6))


@contextmanager
def _working_directory(path: Path):
    old = Path.cwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def run_notebook(name: str, parameters: Mapping[str, Any], workdir: Path) -> None:
    """Execute ``notebooks/<name>.py`` in this process, with ``parameters`` injected after its parameters cell.

    The same cells papermill runs, in the same order, in a fresh namespace and
    with ``workdir`` as the working directory (where the notebooks' relative
    defaults would point).
    """
    import matplotlib
    import matplotlib.pyplot as plt

    matplotlib.use("Agg")
    path = REPO / "notebooks" / f"{name}.py"
    notebook = jupytext.read(path)
    namespace: dict[str, Any] = {"__name__": "__notebook__"}
    with _working_directory(workdir):
        try:
            for cell in notebook.cells:
                if cell.cell_type != "code":
                    continue
                exec(compile(cell.source, str(path), "exec"), namespace)  # noqa: S102 - our own notebooks
                if "parameters" in cell.metadata.get("tags", []):
                    namespace.update({key: _yaml_round_trip(value) for key, value in parameters.items()})
        finally:
            plt.close("all")


def run_script(name: str, arguments: list[str]) -> None:
    """Run ``workflow/scripts/<name>.py`` with ``arguments`` as its command line, in this process."""
    saved = sys.argv
    sys.argv = [name, *arguments]
    try:
        runpy.run_path(str(REPO / "workflow" / "scripts" / f"{name}.py"), run_name="__main__")
    finally:
        sys.argv = saved


def _json(value: Any) -> str:
    return json.dumps(value, sort_keys=True)


def _figures(directory: Path, stem: str, sizes: list[int], offset: int) -> list[str]:
    """The paper's numbered figures of ``sizes`` (``paper_figures`` of workflow/rules/common.smk)."""
    return [str(directory / f"fig{m + offset:02d}_{stem}_m{m}.png") for m in sizes]


def rule_sections(studies: tuple[str, ...]) -> dict[str, set[str]]:
    """The config sections each rule of :func:`run_chain_rules` reads, through its params or its inputs.

    As the rules' params in ``workflow/rules/*.smk``: a drawn section reruns
    the rules that read it, as Snakemake reruns a job whose parameters changed.
    The study notebooks read the readings study's verdicts when it runs here
    (``crane`` in ``studies``); otherwise the verdicts are those of
    ``config/test.yaml``, whatever was drawn.
    """
    reads = {"taylor_coefficients": {"taylor"}}
    verdicts = {"grid", "spring_mass", "crane"} if "crane" in studies else set()
    if verdicts:
        reads["readings"] = verdicts
    for study in studies:
        reads[study] = {"grid", study} | verdicts
        reads[f"summary_runs_{study}"] = {"grid", study, "summary", "error_control"}
        reads[f"sweep_{study}"] = {"grid", study, "sweep"}
    reads["adaptive"] = {"grid", "adaptive", *studies}
    # The summary notebook reads the study data files, the summary runs and the sweeps.
    reads["summary"] = set().union(*(reads[name] for name in reads if name not in ("taylor_coefficients", "adaptive")))
    return reads


def run_chain_rules(config: Mapping[str, Any], workdir: Path, verdicts: Callable[[], Path],
                    studies: tuple[str, ...] = ("spring_mass",), changed: set[str] | None = None) -> list[Path]:
    """Run what the workflow runs on ``config`` for ``studies``, in-process; return the declared outputs.

    The taylor rule, and per study its study rule (``spring_mass``: notebook
    02, ``crane``: notebook 03), ``summary_runs``, the ``sweep`` of each study, then
    the adaptive and summary notebooks over ``studies``, with the parameters
    the rules pass (``workflow/rules/*.smk``). With ``crane`` in ``studies``
    the readings notebook runs too and gives the verdicts; otherwise
    ``verdicts()`` is called for the path of a verdicts table when a study's
    figures take the paper's reading.

    With ``changed`` (config sections), only the rules that read one of them
    run (:func:`rule_sections`), on the other rules' outputs already in
    ``workdir``; the outputs returned are those of the rules that ran, each
    removed before its rule runs.
    """
    data, tables, figures, sweeps = (workdir / name for name in ("data", "tables", "figures", "sweeps"))
    for directory in (data, tables, figures, sweeps):
        directory.mkdir(parents=True, exist_ok=True)
    reads = rule_sections(studies)
    outputs: list[Path] = []

    def runs(rule: str) -> bool:
        return changed is None or bool(reads[rule] & changed)

    def declare(*paths) -> list[str]:
        declared = [Path(p) for p in paths]
        declared += [path.with_suffix(".pdf") for path in declared if path.suffix == ".png"]
        for path in declared:
            path.unlink(missing_ok=True)
        outputs.extend(declared)
        return [str(p) for p in paths]

    grid, sweep, adaptive = config["grid"], config["sweep"], config["adaptive"]
    if runs("taylor_coefficients"):
        run_notebook("01_taylor_coefficients", {
            "taylor": config["taylor"], "out_csv": declare(data / "taylor_coefficients.csv")[0],
            "out_fig": declare(figures / "fig02_taylor.png")[0]}, workdir)
    if "crane" in studies and runs("readings"):
        run_notebook("07_readings", {
            "grid": grid, "spring_mass": without_reading(config["spring_mass"]),
            "crane": without_reading(config["crane"]),
            "out_csv": declare(tables / "readings.csv")[0],
            "out_verdicts": declare(tables / "readings_verdicts.csv")[0],
            "figs": declare(figures / "readings_err_max_spring_mass.png", figures / "readings_err_max_crane.png")},
            workdir)
    verdicts_path = (lambda: tables / "readings_verdicts.csv") if "crane" in studies else verdicts
    for study in studies:
        _run_study_rules(config, study, workdir, declare, verdicts_path, runs)
    if runs("adaptive"):
        run_notebook("06_adaptive", {
            "studies": list(studies), "grid": grid, "adaptive": adaptive,
            **{study: config[study] for study in studies},
            "tables": declare(*(tables / f"adaptive_{study}.csv" for study in studies)),
            "indicator_figs": declare(*(figures / f"indicator_vs_error_{study}.png" for study in studies)),
            "comparison_figs": declare(*(figures / f"adaptive_vs_fixed_{study}.png" for study in studies))},
            workdir)
    if runs("summary"):
        run_notebook("04_summary", {
            "studies": list(studies),
            "data_studies": list(studies),
            "sweep_studies": list(studies),
            "runs": [str(tables / f"summary_runs_{study}.csv") for study in studies],
            "data": [str(data / f"{study}.csv") for study in studies],
            "data_runs": _data_runs(config, studies),
            "sweeps": [str(sweeps / study / f"T{period}_dt{spacing}.csv") for study in studies
                       for period in sweep["T"] for spacing in sweep["dt"]],
            "sweep_figs": declare(*(figures / f"sweep_T_dt_{study}.png" for study in studies)),
            "out_csv": declare(tables / "summary.csv")[0], "out_md": declare(tables / "summary.md")[0],
            "out_fig": declare(figures / "summary_error_vs_cost.png")[0]}, workdir)
    return outputs


def _run_study_rules(config: Mapping[str, Any], study: str, workdir: Path, declare: Callable,
                     verdicts_path: Callable[[], Path], runs: Callable[[str], bool]) -> None:
    """The rules of one study in :func:`run_chain_rules`: its notebook, ``summary_runs`` and ``sweep``."""
    data, tables, figures, sweeps = (workdir / name for name in ("data", "tables", "figures", "sweeps"))
    grid, section, sweep = config["grid"], config[study], config["sweep"]
    if runs(study):
        notebook, offset = {"spring_mass": ("02_spring_mass", 2), "crane": ("03_crane", 7)}[study]
        parameters = {"grid": grid, study: section, "figs": declare(*_figures(figures, study, section["m"], offset)),
                      "out_csv": declare(data / f"{study}.csv")[0]}
        if study == "spring_mass":
            parameters |= {"out_errors": declare(tables / "spring_mass_errors.csv")[0],
                           "fig_readings": declare(figures / "spring_mass_readings.png")[0]}
        else:
            parameters |= _crane_outputs(tables, figures, declare)
        if section.get("reading", "paper") == "paper":
            parameters["verdicts"] = str(verdicts_path())
        run_notebook(notebook, parameters, workdir)
    settings = {"grid": grid, "study": section}
    if runs(f"summary_runs_{study}"):
        # The controller's settings, as the workflow passes them to the summary's controlled twins.
        from reducedbasis_studies.error_control import ErrorControlSettings

        control = ErrorControlSettings.from_config(config.get("error_control", {}), "error_control")
        controller = {"t_min": control.t_min, "rule": control.rule}
        run_script("summary_runs", [study, _json(settings | {"summary": config["summary"],
                                                             "error_control": controller}),
                                    declare(tables / f"summary_runs_{study}.csv")[0]])
    if runs(f"sweep_{study}"):
        points = [[period, spacing, declare(sweeps / study / f"T{period}_dt{spacing}.csv")[0]]
                  for period in sweep["T"] for spacing in sweep["dt"]]
        run_script("sweep", [study, _json(settings), str(sweep["m"][study]), json.dumps(points)])


def without_reading(section: Mapping[str, Any]) -> dict:
    """A study section without its figures' reading (``without_reading`` of workflow/rules/common.smk)."""
    return {key: value for key, value in section.items() if key != "reading"}


def _data_runs(config: Mapping[str, Any], studies: tuple[str, ...]) -> dict:
    runs = {"crane": {"form": "standard", "b": 0.0},
            "spring_mass": {"form": config["spring_mass"]["form"], "b": float(config["spring_mass"]["backtrack"])}}
    return {study: runs[study] for study in studies}


def _crane_outputs(tables: Path, figures: Path, declare) -> dict:
    names = ("crane_frames", "crane_truss", "crane_lab_forces", "crane_jumps", "crane_readings")
    parameters = {f"fig_{name.removeprefix('crane_')}": declare(figures / f"{name}.png")[0] for name in names}
    for name in ("errors", "forms", "cost", "tolerance", "integration", "jumps", "exact"):
        parameters[f"out_{name}"] = declare(tables / f"crane_{name}.csv")[0]
    return parameters


def incomplete_outputs(paths: list[Path]) -> list[str]:
    """What is wrong with the outputs: missing or empty files, CSVs without rows, non-finite data values."""
    problems = []
    for path in paths:
        if not path.is_file() or path.stat().st_size == 0:
            problems.append(f"{path.name}: missing or empty")
            continue
        if path.suffix == ".csv":
            frame = pd.read_csv(path)
            if frame.empty:
                problems.append(f"{path.name}: no rows")
            elif path.parent.name == "data":
                values = frame.select_dtypes("number").to_numpy(dtype=float)
                if not np.isfinite(values).all():
                    problems.append(f"{path.name}: non-finite values")
    return problems


CONFIG_KEY = re.compile(r"config key ([A-Za-z_][\w.]*) = ")


def named_key(message: str, config: Mapping[str, Any]) -> str | None:
    """The dotted config key a rejection message names, if the config has that key (else None)."""
    match = CONFIG_KEY.search(message)
    if not match:
        return None
    node: Any = config
    for part in match.group(1).split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return match.group(1)


def readings_verdicts(directory: Path) -> Path:
    """Run the readings notebook on ``config/test.yaml`` in ``directory``; the path of its verdicts table."""
    config = load_test_config()
    directory.mkdir(parents=True, exist_ok=True)
    verdicts = directory / "readings_verdicts.csv"
    with redirect_stdout(StringIO()):
        run_notebook("07_readings", {  # without the figures' reading, as the readings rule passes them
            "grid": config["grid"], "spring_mass": without_reading(config["spring_mass"]),
            "crane": without_reading(config["crane"]), "out_csv": str(directory / "readings.csv"),
            "out_verdicts": str(verdicts), "figs": [str(directory / "a.png"), str(directory / "b.png")]},
            directory)
    return verdicts


@dataclass(frozen=True)
class BaseRun:
    """The outputs of every rule of :func:`run_chain_rules` for ``studies`` on ``config/test.yaml``."""

    directory: Path
    studies: tuple[str, ...]
    outputs: tuple[Path, ...]


def base_run(directory: Path, verdicts: Callable[[], Path], studies: tuple[str, ...]) -> BaseRun:
    """Run every rule on ``config/test.yaml`` into ``directory``; raises if an output is incomplete."""
    directory.mkdir(parents=True, exist_ok=True)
    with redirect_stdout(StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        outputs = run_chain_rules(load_test_config(), directory, verdicts, studies)
    problems = incomplete_outputs(outputs)
    if problems:
        raise AssertionError(f"config/test.yaml: {'; '.join(problems)}")
    return BaseRun(directory, tuple(studies), tuple(outputs))


def changed_sections(config: Mapping[str, Any], base: Mapping[str, Any]) -> set[str]:
    """The sections in which ``config`` and ``base`` differ, compared as the JSON the rules pass."""
    return {name for name in config.keys() | base.keys() if _json(config.get(name)) != _json(base.get(name))}


def judge(config: Mapping[str, Any], verdicts: Callable[[], Path],
          studies: tuple[str, ...], base: BaseRun | None = None) -> tuple[str, str, str]:
    """What becomes of ``config``: ``(outcome, key, message)``.

    ``rejected`` (validate_config named ``key``), ``unnamed`` (a rejection
    naming no key of the configuration), ``ran`` (every rule of
    :func:`run_chain_rules` wrote complete outputs) or ``incomplete``
    (``message`` lists what is missing). Any other exception propagates. As
    in the workflow, the rules' warnings are not errors.

    With ``base`` (the outputs of ``config/test.yaml`` for the same
    ``studies``), only the rules that read a section in which ``config``
    differs from ``config/test.yaml`` run, on a copy of the others' outputs
    (what Snakemake would rerun); where none does, ``config`` is judged by
    the base's own outputs.
    """
    from reducedbasis_studies.config import validate_config

    try:
        validate_config(config)
    except ValueError as error:
        key = named_key(str(error), config)
        return ("rejected", key, str(error)) if key else ("unnamed", "", str(error))
    workdir = Path(tempfile.mkdtemp(prefix="drawn-config-"))
    try:
        changed = None
        if base is not None:
            if base.studies != tuple(studies):
                raise ValueError(f"base: made for the studies {base.studies}, not {tuple(studies)}")
            shutil.copytree(base.directory, workdir, dirs_exist_ok=True)
            changed = changed_sections(config, load_test_config())
        with redirect_stdout(StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            outputs = run_chain_rules(config, workdir, verdicts, studies, changed)
        if base is not None and not outputs:  # no rule reads a changed section: the base's outputs stand
            outputs = [workdir / path.relative_to(base.directory) for path in base.outputs]
        problems = incomplete_outputs(outputs)
    finally:
        shutil.rmtree(workdir)
    return ("incomplete", "", "; ".join(problems)) if problems else ("ran", "", "")
