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

from collections.abc import Mapping

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp

from reducedbasis.choices import SYMMETRIC_METHODS
from reducedbasis.eigen import DENSE_EIGEN_MAX_N, lowest_modes, uses_shift_invert
from reducedbasis.grid import TimeGrid
from reducedbasis.linalg import symmetry_defect
from reducedbasis.model_files import file_vector, read_array, structure_system
from reducedbasis.time_functions import time_function
from reducedbasis.tolerances import SYMMETRY_TOL

from .runs import RunSpec, StudyResult, run_study
from .settings import BASIS_METHOD_NAMES, GridSettings, method_readings
from .settings.models import RESERVED_NAMES, ModelSettings, _damping_spec, _file_spec, check_model_name
from .setups import StudySetup

__all__ = ["MAX_WORKFLOW_N", "ModelSettings", "model_settings", "model_setup", "model_grid",
           "model_study", "refused_methods", "lowest_frequencies", "check_model_name", "RESERVED_NAMES"]

#: Largest model the workflow's model study runs (DOF): its integrators are dense or explicit.
MAX_WORKFLOW_N = DENSE_EIGEN_MAX_N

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
                              else "damping", rayleigh=rayleigh, symmetric=settings.symmetric)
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
        The runs that did not (a rank-deficient basis, a breakdown), with the
        reason, and those not made (:func:`refused_methods`).
    """
    specs = [RunSpec(method, int(m), T=settings.T, dt=settings.dt, source=source, start=start)
             for method in BASIS_METHOD_NAMES for m in settings.m for start, source in method_readings(method)]
    refused = refused_methods(settings)
    failures: list[tuple[RunSpec, str]] = [(spec, refused[spec.method]) for spec in specs if spec.method in refused]
    specs = [spec for spec in specs if spec.method not in refused]
    result = run_study(setup.study, setup.system, grid, specs, failures=failures, **setup.options)
    return result, failures


def refused_methods(settings: ModelSettings) -> dict[str, str]:
    """The basis methods not run on the model, and why: those of ``SYMMETRIC_METHODS`` for ``symmetric: false``."""
    if settings.symmetric:
        return {}
    return {method: f"not run: {method} needs a symmetric K, and the model is symmetric: false"
            for method in SYMMETRIC_METHODS}


def lowest_frequencies(system, count: int = 6) -> np.ndarray:
    """The ``count`` lowest natural frequencies ``omega_i`` (rad/s) of ``K phi = omega^2 M phi``.

    By :func:`reducedbasis.eigen.lowest_modes`: dense ``eigh`` up to
    :data:`~reducedbasis.eigen.DENSE_EIGEN_MAX_N` DOF, else ``eigsh`` in
    shift-invert mode about a small negative shift (``K`` may be singular).
    For a ``K`` that is not symmetric (a model with ``symmetric: false``) the
    eigenvalues ``lambda`` of ``(K, M)`` are complex: the magnitudes
    ``|sqrt(lambda)|`` of the lowest, by the dense ``eig``.
    """
    stiffness, mass = system.stiffness_at(system.t0), system.mass
    count = min(int(count), system.n)
    if symmetry_defect(stiffness) > SYMMETRY_TOL:
        dense = [m.toarray() if sp.issparse(m) else np.asarray(m) for m in (stiffness, mass)]
        return np.sort(np.abs(np.sqrt(la.eigvals(*dense).astype(complex))))[:count]
    if not uses_shift_invert(stiffness, mass):
        stiffness, mass = (m.toarray() if sp.issparse(m) else np.asarray(m) for m in (stiffness, mass))
    values = lowest_modes(stiffness, mass, count, vectors=False)
    return np.sqrt(np.clip(values, 0.0, None))
