"""Every documented value of the configuration, one at a time (``tests/test_options.py``, issue 32).

A *case* is the quick configuration (``config/test.yaml`` with the example
model of ``config/examples/cantilever.yaml`` on a shorter grid) with one key set to one of its
documented values. The values are read from the schema wherever it lists
them -- an enumeration, a boolean, the alternatives of a ``oneOf`` that are
constants or pairs of enumerations (``reading``), a list whose items are an
enumeration (each value alone: ``methods: [ritz]``, or beside the value
the schema requires the list to contain) -- so that a value added
to the schema is a new case without a change here. :data:`DOCUMENTED` adds
the alternatives the comments of ``config/config.yaml`` name for keys the
schema gives as numbers or files (a backtrack time, ``t_grow``, a model's
damping and loads).

The ``benchmarks`` section is left out: its keys are those of the sections
it is merged over (the same values), for a target the default run does not
build.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from config_draws import REPO, load_schema, load_test_config
from reducedbasis_studies.error_control_systems import HELD_OUT

#: The example model every case carries (its paths are relative to the repository, where cases run).
EXAMPLE_MODEL = "cantilever"
#: Sections of the schema whose values are not enumerated (why: the module's docstring).
NOT_ENUMERATED = ("benchmarks",)
#: The files the model alternatives name, in this directory of the one the jobs run in: a damping
#: matrix, a tip load and an output vector.
MODEL_DIRECTORY = "option_files"
MODEL_FILES = {"damping": "damping.npy", "load": "tip_load.npy", "output": "tip_output.npy"}


def _model_file(kind: str) -> str:
    return f"{MODEL_DIRECTORY}/{MODEL_FILES[kind]}"


def _model_alternatives() -> dict[str, list]:
    """The documented alternatives of a model section (docs/models.md, "Models from files"), by key."""
    load = {"vector": _model_file("load")}
    return {
        "damping": [{"rayleigh": [0.383, 4.95e-4]}, _model_file("damping")],
        "loads": [[{**load, "time": {"kind": "constant", "amplitude": 1.0}}],
                  [{**load, "time": {"kind": "ramp", "amplitude": 1.0, "duration": 0.5}}],
                  [{**load, "time": {"kind": "sine", "amplitude": 1.0, "omega": 10.0, "phase": 0.5}}]],
        "output": [{"vector": _model_file("output")}],
        "v0": [_model_file("load")],
    }


#: Alternatives the comments of config/config.yaml document for keys the schema gives as numbers.
DOCUMENTED: dict[tuple[str, ...], list] = {
    ("spring_mass", "backtrack"): [0.01],          # "a whole multiple of grid.step, < T"
    ("error_control", "t_grow"): [0.1],            # "null: 3 t_min"
    ("error_control", "t_shrink"): [0.4],          # "null: never"
    ("summary", "targets"): [[]],                  # the schema: "Empty: no twins"
    ("space_crane", "control_targets"): [[]],      # likewise
}


@dataclass(frozen=True)
class Case:
    """``config``: the base with ``key`` (dotted) set to ``value``."""

    key: str
    value: Any
    config: dict

    @property
    def section(self) -> str:
        return self.key.split(".")[0]

    @property
    def label(self) -> str:
        return f"{self.key} = {value_text(self.value)}"

    @property
    def benchmark_scale(self) -> bool:
        """Whether the case's jobs belong to the benchmarks target (:data:`BENCHMARK_SCALE`)."""
        return self.value in BENCHMARK_SCALE.get(self.key, [])


def value_text(value: Any) -> str:
    """A short text of ``value`` for a case's label."""
    if isinstance(value, list) and value and isinstance(value[0], Mapping) and "time" in value[0]:
        return f"[a {value[0]['time']['kind']} load]"
    return str(value)


def example_model_section() -> dict:
    """The example model's section (``config/examples/cantilever.yaml``), paths relative to the repository."""
    import yaml

    text = (REPO / "config" / "examples" / f"{EXAMPLE_MODEL}.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)["models"][EXAMPLE_MODEL]


#: The example model's settings in the cases: a tenth of a second of its motion at one size, so that a
#: case with a load, which an explicit integrator takes through the beam's stiffest modes (5 s for the
#: unreduced second of config/test.yaml's grid, 7 s per reduced run), stays within seconds.
EXAMPLE_SETTINGS = {"grid": {"samples": 20}, "m": [2], "T": 0.05}


def base_config() -> dict:
    """``config/test.yaml`` with the example model (:data:`EXAMPLE_SETTINGS`)."""
    return load_test_config() | {"models": {EXAMPLE_MODEL: example_model_section() | EXAMPLE_SETTINGS}}


def write_model_files(workdir: Path) -> None:
    """The files the model alternatives name, in ``workdir``.

    A mass-proportional damping matrix, a unit tip load and the tip deflection as an output vector.
    """
    import scipy.io

    mass = scipy.io.mmread(REPO / example_model_section()["mass"]).toarray()
    directory = workdir / MODEL_DIRECTORY
    directory.mkdir(parents=True, exist_ok=True)
    np.save(directory / MODEL_FILES["damping"], 0.383 * mass)
    tip = np.zeros(mass.shape[0])
    tip[example_model_section()["output"]["dofs"][0]] = 1.0
    np.save(directory / MODEL_FILES["load"], tip)
    np.save(directory / MODEL_FILES["output"], tip)


def schema_values(node: Mapping[str, Any]) -> list | None:
    """The documented values of a schema ``node``, or None if they are not a finite set."""
    if "enum" in node:
        return list(node["enum"])
    if "const" in node:
        return [node["const"]]
    if node.get("type") == "boolean":
        return [True, False]
    if "oneOf" in node:
        options = [schema_values(option) for option in node["oneOf"]]
        return None if any(values is None for values in options) else [v for values in options for v in values]
    if node.get("type") == "array" and "prefixItems" in node:
        items = [schema_values(item) for item in node["prefixItems"]]
        return None if any(values is None for values in items) else [list(pair) for pair in itertools.product(*items)]
    if node.get("type") == "array" and isinstance(node.get("items"), Mapping) and "enum" in node["items"]:
        if "contains" in node:  # each value beside the one the list must hold
            required = node["contains"]["const"]
            return [[required]] + [[required, value] for value in node["items"]["enum"] if value != required]
        return [[value] for value in node["items"]["enum"]]  # each value alone
    return None


def enumerated_keys(schema: Mapping[str, Any], path: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], list]]:
    """``(path, values)`` of every key of ``schema`` with a finite set of documented values (depth first)."""
    for name, node in schema.get("properties", {}).items():
        if not path and name in NOT_ENUMERATED:
            continue
        values = schema_values(node)
        if values is not None:
            yield (*path, name), values
        elif node.get("type") == "object" and "properties" in node:
            yield from enumerated_keys(node, (*path, name))
        elif node.get("type") == "object" and isinstance(node.get("additionalProperties"), Mapping):
            # models: <name>: the keys of the example model's section
            yield from enumerated_keys(node["additionalProperties"], (*path, name, EXAMPLE_MODEL))


def _get(config: Mapping, path: tuple[str, ...], default: Any) -> Any:
    node: Any = config
    for part in path:
        if not isinstance(node, Mapping) or part not in node:
            return default
        node = node[part]
    return node


def _with(config: dict, path: tuple[str, ...], value: Any) -> dict:
    changed = copy.deepcopy(config)
    node = changed
    for part in path[:-1]:
        node = node.setdefault(part, {})
    node[path[-1]] = copy.deepcopy(value)
    return changed


#: Values of benchmark scale: checked against the schema and the workflow's parameters with every
#: other case, but their jobs run in the benchmarks target (the planar cranes of n = 1000 and 4000 of
#: the error-control evaluation take minutes each), not in the option runs.
BENCHMARK_SCALE = {"error_control.systems": [[name] for name, (_, case) in HELD_OUT.items() if case.benchmark_scale]}


#: What a key left out of a section means, where it is not the schema's first value (the defaults of
#: reducedbasis_studies.settings): the case of that value is the base itself.
DEFAULTS = {("paper_studies",): True, ("models", EXAMPLE_MODEL, "symmetric"): True}


def documented_cases() -> list[Case]:
    """Every case: each documented value of each key that differs from the base's value, in schema order.

    The model alternatives name files :func:`write_model_files` writes in
    the directory a case runs in.
    """
    base = base_config()
    cases = []
    keys = [*enumerated_keys(load_schema()), *DOCUMENTED.items()]
    keys += [(("models", EXAMPLE_MODEL, key), values) for key, values in _model_alternatives().items()]
    for path, values in keys:
        current = _get(base, path, DEFAULTS.get(path))
        for value in values:
            if value != current:
                cases.append(Case(".".join(path), value, _with(base, path, value)))
    return cases
