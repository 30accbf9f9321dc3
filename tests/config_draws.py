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
def working_directory(path: Path):
    old = Path.cwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


@contextmanager
def as_workflow_jobs():
    """The conditions of a workflow job, for jobs run in this process.

    One BLAS thread (the rules' ``threads: 1``, so that products reduce in the
    same order and give the same bits), warnings not errors (the test suite
    makes them errors; a job's go to its log), and what the jobs print not
    shown.
    """
    from threadpoolctl import threadpool_limits

    with redirect_stdout(StringIO()), warnings.catch_warnings(), threadpool_limits(limits=1, user_api="blas"):
        warnings.simplefilter("ignore")
        yield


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
    with working_directory(workdir):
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


def place_verdicts(verdicts: Callable[[], Path], workdir: Path, jobs) -> None:
    """Copy the verdicts table ``verdicts()`` where the jobs read it, if no job of ``jobs`` writes it."""
    from workflow_jobs import RESULTS

    target = f"{RESULTS}/tables/readings_verdicts.csv"
    read = any(target in job.inputs for job in jobs)
    if read and not any(target in job.outputs for job in jobs):
        (workdir / target).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(verdicts(), workdir / target)


def run_chain_rules(config: Mapping[str, Any], workdir: Path, verdicts: Callable[[], Path],
                    studies: tuple[str, ...] = ("spring_mass",), previous=None) -> tuple[list[Path], Any]:
    """Run the jobs of ``studies`` on ``config`` in ``workdir`` (``workflow_jobs.study_jobs``); their outputs.

    With ``crane`` in ``studies`` the readings job gives the verdicts;
    otherwise ``verdicts()`` is copied where the study jobs read it. With
    ``previous`` (the ``workflow_jobs.Signatures`` of an earlier run
    whose outputs are in ``workdir``), only the jobs whose parameters or
    input files differ from that run's run -- what Snakemake would rerun --
    and the outputs returned are theirs. Returns the outputs and what every
    job read.
    """
    from workflow_jobs import run_jobs, study_jobs

    jobs = study_jobs(config, studies)
    place_verdicts(verdicts, workdir, jobs)
    ran, signatures = run_jobs(jobs, workdir, previous)
    return [workdir / path for job in ran for path in job.outputs], signatures


def rightly_empty(config: Mapping[str, Any]) -> set[str]:
    """Tables ``config`` asks no row of: the controlled twins (summary_twins_*) without targets or a method to twin."""
    from reducedbasis_studies.summary import CONTROLLED_METHODS

    summary = config.get("summary", {})
    if summary.get("targets") and set(summary.get("methods", [])) & set(CONTROLLED_METHODS):
        return set()
    return {"summary_twins_"}


def incomplete_outputs(paths: list[Path], empty: set[str] = frozenset()) -> list[str]:
    """What is wrong with the outputs: missing or empty files, CSVs without rows, non-finite data values.

    A table whose name starts with one of ``empty`` (:func:`rightly_empty`)
    may hold its header alone.
    """
    problems = []
    for path in paths:
        if not path.is_file() or path.stat().st_size == 0:
            problems.append(f"{path.name}: missing or empty")
            continue
        if path.suffix == ".csv":
            frame = pd.read_csv(path)
            if frame.empty and not path.name.startswith(tuple(empty)):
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
    """Run the readings job on ``config/test.yaml`` in ``directory``; the path of its verdicts table."""
    from workflow_jobs import run_jobs, study_jobs

    directory.mkdir(parents=True, exist_ok=True)
    jobs = [job for job in study_jobs(load_test_config(), ("spring_mass", "crane")) if job.rule == "readings"]
    with as_workflow_jobs():
        run_jobs(jobs, directory)
    return directory / jobs[0].parameters["out_verdicts"]


@dataclass(frozen=True)
class BaseRun:
    """The outputs of every job of :func:`run_chain_rules` for ``studies`` on ``config/test.yaml``; what each read."""

    directory: Path
    studies: tuple[str, ...]
    outputs: tuple[Path, ...]
    signatures: Any


def base_run(directory: Path, verdicts: Callable[[], Path], studies: tuple[str, ...]) -> BaseRun:
    """Run every job on ``config/test.yaml`` into ``directory``; raises if an output is incomplete."""
    directory.mkdir(parents=True, exist_ok=True)
    with as_workflow_jobs():
        outputs, signatures = run_chain_rules(load_test_config(), directory, verdicts, studies)
    problems = incomplete_outputs(outputs)
    if problems:
        raise AssertionError(f"config/test.yaml: {'; '.join(problems)}")
    return BaseRun(directory, tuple(studies), tuple(outputs), signatures)


def judge(config: Mapping[str, Any], verdicts: Callable[[], Path],
          studies: tuple[str, ...], base: BaseRun | None = None) -> tuple[str, str, str]:
    """What becomes of ``config``: ``(outcome, key, message)``.

    ``rejected`` (validate_config named ``key``), ``unnamed`` (a rejection
    naming no key of the configuration), ``ran`` (every job of
    :func:`run_chain_rules` wrote complete outputs) or ``incomplete``
    (``message`` lists what is missing). Any other exception propagates. As
    in the workflow, the jobs' warnings are not errors.

    With ``base`` (the outputs of ``config/test.yaml`` for the same
    ``studies``), only the jobs whose parameters or inputs differ from the
    base's run, on a copy of its outputs (what Snakemake would rerun); where
    none does, ``config`` is judged by the base's own outputs.
    """
    from reducedbasis_studies.config import validate_config

    try:
        validate_config(config)
    except ValueError as error:
        key = named_key(str(error), config)
        return ("rejected", key, str(error)) if key else ("unnamed", "", str(error))
    workdir = Path(tempfile.mkdtemp(prefix="drawn-config-"))
    try:
        previous = None
        if base is not None:
            if base.studies != tuple(studies):
                raise ValueError(f"base: made for the studies {base.studies}, not {tuple(studies)}")
            shutil.copytree(base.directory, workdir, dirs_exist_ok=True)
            previous = base.signatures
        with as_workflow_jobs():
            outputs, _ = run_chain_rules(config, workdir, verdicts, studies, previous)
        if base is not None and not outputs:  # no job reads what changed: the base's outputs stand
            outputs = [workdir / path.relative_to(base.directory) for path in base.outputs]
        problems = incomplete_outputs(outputs, rightly_empty(config))
    finally:
        shutil.rmtree(workdir)
    return ("incomplete", "", "; ".join(problems)) if problems else ("ran", "", "")
