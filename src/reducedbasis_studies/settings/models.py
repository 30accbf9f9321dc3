"""The settings of a structure a user brings as matrix files (``models.<name>:``, notebook 08)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from reducedbasis.time_functions import time_function

from .core import Settings
from .paper import GridSettings

__all__ = ["RESERVED_NAMES", "ModelSettings", "check_model_name", "model_file_paths"]

#: Study names a model may not take: the paper's studies.
RESERVED_NAMES = ("spring_mass", "crane")
_NAME = re.compile(r"[a-z][a-z0-9_]*\Z")


def check_model_name(name: Any) -> str:
    """``name`` if it can be a model's study name (lower-case identifier, not a paper study's).

    Raises
    ------
    ValueError
        ``models.<name>: ...`` saying why.
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"models.{name}: a model's name must be a lower-case identifier "
                         "(letters, digits, '_', starting with a letter)")
    if name in RESERVED_NAMES:
        raise ValueError(f"models.{name}: the name of a paper study; choose another")
    return name


def _file_spec(value: Any, key: str) -> tuple[str, str | None]:
    """``(path, key)`` of a file setting: a path, or ``{file: path, key: name}``."""
    if isinstance(value, str) and value:
        return value, None
    if isinstance(value, Mapping) and isinstance(value.get("file"), str) and value["file"]:
        unknown = sorted(set(value) - {"file", "key"})
        if unknown:
            raise ValueError(f"{key}: unknown key(s) {unknown}; known: ['file', 'key']")
        array_key = value.get("key")
        if array_key is not None and not isinstance(array_key, str):
            raise ValueError(f"{key}.key = {array_key!r}: must be a string")
        return value["file"], array_key
    raise ValueError(f"{key} = {value!r}: must be a file path or {{file: <path>, key: <array name>}}")


def _damping_spec(value: Any) -> tuple[float, float] | tuple[str, str | None]:
    """``(alpha, beta)`` of ``{rayleigh: [alpha, beta]}``, else the file's ``(path, key)``."""
    if isinstance(value, Mapping) and "rayleigh" in value:
        if set(value) != {"rayleigh"}:
            raise ValueError(f"damping = {value!r}: {{rayleigh: [alpha, beta]}} takes no other key")
        pair = value["rayleigh"]
        if not (isinstance(pair, (list, tuple)) and len(pair) == 2):
            raise ValueError(f"damping.rayleigh = {pair!r}: must be [alpha (1/s), beta (s)]")
        for name, number in zip(("alpha", "beta"), pair):
            if (isinstance(number, bool) or not isinstance(number, (int, float)) or not np.isfinite(number)
                    or number < 0):
                raise ValueError(f"damping.rayleigh = {pair!r}: {name} must be a finite number >= 0")
        return float(pair[0]), float(pair[1])
    try:
        return _file_spec(value, "damping")
    except ValueError:
        raise ValueError(f"damping = {value!r}: must be a file path, {{file: <path>, key: <array name>}} "
                         "or {rayleigh: [alpha, beta]}") from None


@dataclass(frozen=True)
class ModelSettings(Settings):
    """One structure from files (``models.<name>:``) and the runs made on it.

    Attributes
    ----------
    mass, stiffness : str or mapping
        Files of ``M`` (kg) and ``K`` (N/m): a path, or ``{file: <path>, key: <name>}``
        for an ``.npz`` or ``.mat`` file holding several arrays.
    damping : str or mapping, optional
        ``C`` (N s/m): a file like ``mass``, or ``{rayleigh: [alpha, beta]}`` for
        ``C = alpha M + beta K`` (alpha in 1/s, beta in s); undamped if left out.
    loads : tuple of mapping
        Each ``{vector: <file>, time: {kind: constant | ramp | sine, ...}}``:
        ``p(t) = sum_j P_j f_j(t)`` (N); empty for free vibration.
    u0, v0 : str or mapping, optional
        Files of the initial displacement (m) and velocity (m/s); zero if left out.
    output : mapping
        What the errors are measured on: ``{dofs: [i, ...]}`` (0-based; one DOF
        gives its displacement, several the Euclidean norm over them, m) or
        ``{vector: <file>}`` (``c^T u``).
    m : tuple of int
        Basis sizes.
    T : float
        Update interval (s), a whole multiple of the grid step.
    dt : float
        Snapshot spacing (s).
    grid : mapping
        Overrides of the ``grid`` section for this model (``step`` in s, ``samples``).
    symmetric : bool
        False accepts a ``K`` and ``C`` that are not symmetric; the methods of
        ``reducedbasis.choices.SYMMETRIC_METHODS`` are then not run, nor the
        error-controlled twins where ``K`` is not symmetric (their rows say why).
    """

    mass: Any = None
    stiffness: Any = None
    damping: Any = None
    loads: tuple = ()
    u0: Any = None
    v0: Any = None
    output: Any = None
    m: tuple[int, ...] = (2, 4, 6)
    T: float = 0.4
    dt: float = 0.01
    grid: dict = field(default_factory=dict)
    symmetric: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.symmetric, bool):
            raise ValueError(f"symmetric = {self.symmetric!r}: must be true or false")
        for key in ("mass", "stiffness"):
            _file_spec(getattr(self, key), key)
        for key in ("u0", "v0"):
            if getattr(self, key) is not None:
                _file_spec(getattr(self, key), key)
        if self.damping is not None:
            _damping_spec(self.damping)
        for j, load in enumerate(self.loads):
            if not isinstance(load, Mapping) or set(load) != {"vector", "time"}:
                raise ValueError(f"loads[{j}] = {load!r}: must be {{vector: <file>, time: {{kind: ...}}}}")
            _file_spec(load["vector"], f"loads[{j}].vector")
            time_function(load["time"], f"loads[{j}].time")
        output = self.output
        if not (isinstance(output, Mapping) and len(output) == 1 and set(output) <= {"dofs", "vector"}):
            raise ValueError(f"output = {output!r}: must be {{dofs: [i, ...]}} or {{vector: <file>}}")
        if "dofs" in output:
            dofs = output["dofs"]
            if (not isinstance(dofs, (list, tuple)) or not dofs
                    or not all(isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in dofs)):
                raise ValueError(f"output.dofs = {dofs!r}: must be a non-empty list of DOF indices >= 0")
        else:
            _file_spec(output["vector"], "output.vector")
        if not self.m or not all(isinstance(m, int) and not isinstance(m, bool) and m >= 1 for m in self.m):
            raise ValueError(f"m = {list(self.m)!r}: must be a non-empty list of integers >= 1")
        for key in ("T", "dt"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{key} = {value!r}: must be a positive number")
        try:
            GridSettings.from_config(self.grid, "grid").grid
        except ValueError as error:  # TimeGrid's messages start with the field's name
            message = str(error)
            raise ValueError(message if message.startswith("grid") else f"grid.{message}") from None


def model_file_paths(section: Mapping) -> list[str]:
    """Every file path a model section names (mass, stiffness, loads, states, output), sorted.

    Examples
    --------
    >>> model_file_paths({"mass": "M.mtx", "stiffness": {"file": "K.npz", "key": "K"},
    ...                   "output": {"dofs": [0]}})
    ['K.npz', 'M.mtx']
    """
    specs = [section.get(key) for key in ("mass", "stiffness", "u0", "v0")]
    damping = section.get("damping")
    if not (isinstance(damping, Mapping) and "rayleigh" in damping):
        specs.append(damping)
    specs += [load.get("vector") for load in section.get("loads") or [] if isinstance(load, Mapping)]
    output = section.get("output")
    if isinstance(output, Mapping):
        specs.append(output.get("vector"))
    paths = {spec if isinstance(spec, str) else spec.get("file") if isinstance(spec, Mapping) else None
             for spec in specs}
    return sorted(path for path in paths if isinstance(path, str) and path)
