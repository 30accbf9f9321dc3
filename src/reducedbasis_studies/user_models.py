"""Structures a user brings as matrix files (``models:`` in the config): settings, system, output.

Each entry ``models.<name>`` describes one structure by files (read by
:func:`reducedbasis.model_files.read_array`): mass, stiffness, optional damping
(a file or Rayleigh coefficients), load vectors
with their time functions (:mod:`reducedbasis.time_functions`), initial
displacement and velocity, and the output whose history the errors are
measured on. :func:`model_setup` reads and checks the files and gives the
:class:`~reducedbasis_studies.setups.StudySetup` the summary's run loop
takes, so every method, form, basis size and reading runs on it as on the
paper's two studies. Relative paths are relative to the directory the
workflow runs in.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from reducedbasis.eigen import DENSE_EIGEN_MAX_N, lowest_modes, uses_shift_invert
from reducedbasis.grid import TimeGrid
from reducedbasis.model_files import file_vector, read_array, structure_system
from reducedbasis.time_functions import time_function

from .runs import RunSpec, StudyResult, run_study
from .settings import BASIS_METHOD_NAMES, GridSettings, Settings, method_readings
from .setups import StudySetup

__all__ = ["MAX_WORKFLOW_N", "ModelSettings", "model_settings", "model_file_paths", "model_setup", "model_grid",
           "model_study", "lowest_frequencies", "check_model_name", "RESERVED_NAMES"]

#: Largest model the workflow's model study runs (DOF): its integrators are dense or explicit.
MAX_WORKFLOW_N = DENSE_EIGEN_MAX_N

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

    def __post_init__(self) -> None:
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


def model_settings(name: str, section: Mapping | None) -> ModelSettings:
    """The settings of ``models.<name>``, every message starting ``models.<name>.``.

    Raises
    ------
    ValueError
        For a bad name, an unknown key or a bad value, naming it.
    """
    check_model_name(name)
    prefix = f"models.{name}"
    try:
        return ModelSettings.from_config(section, prefix)
    except ValueError as error:
        message = str(error)
        raise ValueError(message if message.startswith(prefix) else f"{prefix}.{message}") from None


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


def model_grid(settings: ModelSettings, grid: Mapping | None = None) -> TimeGrid:
    """The model's output grid: the ``grid`` section with the model's own overrides."""
    return GridSettings.from_config({**(grid or {}), **settings.grid}, "grid").grid


def _label(spec, name: str) -> str:
    """How messages name a file setting: ``"<name> file '<path>'"`` (just ``name`` when unset)."""
    return name if spec is None else f"{name} file {_file_spec(spec, name)[0]!r}"


def _read(spec, name: str):
    path, key = _file_spec(spec, name)
    return read_array(path, key, name)


def _output(settings: ModelSettings, n: int):
    """The measured output as ``(function of (n, n_t) deflections, its rows Y)``, checked against ``n``.

    The output is ``Y u`` for one row, ``||Y u||`` for several (``StudySetup.output_rows``).
    """
    if "dofs" in settings.output:
        dofs = np.array(settings.output["dofs"])
        if dofs.max() >= n:
            raise ValueError(f"output.dofs = {settings.output['dofs']!r}: a DOF index >= n = {n}")
        rows = np.eye(n)[dofs]
        if dofs.size == 1:
            return (lambda u: np.asarray(u)[dofs[0]]), rows
        return (lambda u: np.linalg.norm(np.asarray(u)[dofs], axis=0)), rows
    vector = file_vector(_read(settings.output["vector"], "output.vector"), n,
                         _label(settings.output["vector"], "output.vector"))
    return (lambda u: vector @ np.asarray(u)), vector[np.newaxis, :]


def model_setup(name: str, settings: ModelSettings) -> StudySetup:
    """Read and check the model's files: its system and measured output, as a study setup.

    Raises
    ------
    ValueError
        Naming the file, the matrix and the defect (:mod:`reducedbasis.model_files`),
        or the setting (an output DOF beyond n, m > n).
    """
    check_model_name(name)
    mass = _read(settings.mass, "mass")
    stiffness = _read(settings.stiffness, "stiffness")
    loads = [(_read(load["vector"], f"loads[{j}].vector"), time_function(load["time"], f"loads[{j}].time"),
              _label(load["vector"], f"loads[{j}].vector")) for j, load in enumerate(settings.loads)]
    u0 = None if settings.u0 is None else _read(settings.u0, "u0")
    v0 = None if settings.v0 is None else _read(settings.v0, "v0")
    labels = [_label(getattr(settings, key), key) for key in ("mass", "stiffness", "u0", "v0")]
    damping = rayleigh = None
    if settings.damping is not None:
        spec = _damping_spec(settings.damping)
        if isinstance(spec[0], float):
            rayleigh = spec
        else:
            damping = _read(settings.damping, "damping")
    system = structure_system(mass, stiffness, loads, u0, v0, labels=labels, damping=damping,
                              damping_label=_label(settings.damping, "damping") if damping is not None
                              else "damping", rayleigh=rayleigh)
    if max(settings.m) > system.n:
        raise ValueError(f"m = {list(settings.m)!r}: a basis size above n = {system.n}")
    if system.n > MAX_WORKFLOW_N:
        raise ValueError(
            f"n = {system.n} DOF: above the {MAX_WORKFLOW_N} DOF the model study integrates (its unreduced "
            "runs and snapshot segments use exact propagation, a dense eigendecomposition, or DOP853, explicit); "
            "run a large model through the library with fixed-step integrators (reducedbasis.fixed_step_windows; "
            "benchmarks/large_model.py, docs/models.md 'Large sparse models')")
    if system.load_free and not (np.any(system.u0) or np.any(system.v0)):
        raise ValueError("the model has no load and a zero initial state: nothing moves (give loads, u0 or v0)")
    output, rows = _output(settings, system.n)
    return StudySetup(name, system, output, output_rows=rows)


def model_study(setup: StudySetup, settings: ModelSettings,
                grid: TimeGrid) -> tuple[StudyResult, list[tuple[RunSpec, str]]]:
    """Every basis method at every ``m`` in the standard form, under each method's readings.

    Path derivatives and snapshots under each of the four readings, the other
    methods under ``(reduced, restart)``, as the paper studies' data files.

    Returns
    -------
    StudyResult
        The unreduced run and every reduced run that reached the end of the grid.
    list of (RunSpec, str)
        The runs that did not (a rank-deficient basis, a breakdown), with the reason.
    """
    specs = [RunSpec(method, int(m), T=settings.T, dt=settings.dt, source=source, start=start)
             for method in BASIS_METHOD_NAMES for m in settings.m for start, source in method_readings(method)]
    failures: list[tuple[RunSpec, str]] = []
    result = run_study(setup.study, setup.system, grid, specs, failures=failures, **setup.options)
    return result, failures


def lowest_frequencies(system, count: int = 6) -> np.ndarray:
    """The ``count`` lowest natural frequencies ``omega_i`` (rad/s) of ``K phi = omega^2 M phi``.

    By :func:`reducedbasis.eigen.lowest_modes`: dense ``eigh`` up to
    :data:`~reducedbasis.eigen.DENSE_EIGEN_MAX_N` DOF, else ``eigsh`` in
    shift-invert mode about a small negative shift (``K`` may be singular).
    """
    stiffness, mass = system.stiffness_at(system.t0), system.mass
    count = min(int(count), system.n)
    if not uses_shift_invert(stiffness, mass):
        stiffness, mass = (m.toarray() if sp.issparse(m) else np.asarray(m) for m in (stiffness, mass))
    values = lowest_modes(stiffness, mass, count, vectors=False)
    return np.sqrt(np.clip(values, 0.0, None))
