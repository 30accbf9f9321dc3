"""The geometrically exact crane, for validating the linear model.

Absolute nodal coordinates ``x`` (free DOF, m), the same consistent mass
matrix ``M`` as the linear model, and bar forces ``k_b (l_b(x) - L_b)``
(tension positive) with ``L_b`` the reference length of a section bar and
``L_k(t) = l_k(x_r(q(t)))`` the commanded (unstressed) length of LAB k:

    M x'' = -sum_b k_b (l_b(x) - L_b(t)) dl_b/dx,
    x(0) = x_r(q(0)),  x'(0) = x_r'(0).

``x(t) - x_r(q(t))`` agrees with the linear deflection ``u`` to first order in
the angle amplitudes (``docs/models.md``, "Geometrically exact validation model").

Examples
--------
>>> import numpy as np
>>> from reducedbasis.models.crane import Crane
>>> response = simulate_exact(Crane(), np.linspace(0.0, 0.1, 3))
>>> response.deflection.shape, response.lab_forces.shape
((8, 3), (2, 3))
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..linalg import factorize
from ..tolerances import EXACT_MODEL_RTOL
from .crane import Crane

__all__ = ["ExactResponse", "exact_internal_force", "simulate_exact"]


@dataclass(frozen=True)
class ExactResponse:
    """Result of :func:`simulate_exact`.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times (s).
    deflection : ndarray, shape (n, n_t)
        ``x(t) - x_r(q(t))`` (m).
    velocity : ndarray, shape (n, n_t)
        ``x'(t) - x_r'(t)`` (m/s).
    lab_forces : ndarray, shape (N, n_t)
        Exact LAB forces ``k_b (l_k(x) - l_k(x_r))`` (N, tension positive).
    nfev : int
        Right-hand-side evaluations of the integrator.
    """

    t: np.ndarray
    deflection: np.ndarray
    velocity: np.ndarray
    lab_forces: np.ndarray
    nfev: int


def _rest_lengths(crane: Crane, t) -> np.ndarray:
    """Unstressed bar lengths ``L_b(t)`` (m), shape (n_bars,) or (n_bars, n_t)."""
    t = np.asarray(t, dtype=float)
    lengths = np.broadcast_to(
        crane.reference_lengths.reshape((-1,) + (1,) * t.ndim),
        (crane.n_bars,) + t.shape,
    ).copy()
    lengths[crane.lab_bars] = crane.rigid_lab_lengths(t)
    return lengths


def exact_internal_force(crane: Crane, t: float, positions) -> np.ndarray:
    """Nodal forces of the bars on the free nodes, ``-sum_b k_b (l_b - L_b) dl_b/dx`` (N).

    Parameters
    ----------
    crane : Crane
    t : float
        Time (s), which sets the LABs' unstressed lengths.
    positions : array_like, shape (n,)
        Absolute free nodal coordinates ``x`` (m).

    Returns
    -------
    ndarray, shape (n,)
    """
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (crane.n,):
        raise ValueError(f"positions must have shape ({crane.n},), got {positions.shape}")
    bars = crane.bar_vectors(positions)
    lengths = np.abs(bars)
    tension = crane.parameters.bar_stiffness * (lengths - _rest_lengths(crane, t))
    along = tension * bars / lengths
    return -(crane.incidence @ np.stack([along.real, along.imag], axis=1).reshape(-1))


def simulate_exact(
    crane: Crane,
    t_eval,
    *,
    rtol: float = EXACT_MODEL_RTOL,
    atol: float | None = None,
    method: str = "DOP853",
) -> ExactResponse:
    """Integrate the geometrically exact crane and return ``x(t) - x_r(q(t))``.

    The motion starts from rest in the rigid configuration at t = 0.

    Parameters
    ----------
    crane : Crane
        Model (geometry, mass, stiffness, prescribed angles).
    t_eval : array_like, shape (n_t,)
        Increasing output times >= 0 (s).
    rtol : float
        Relative tolerance of :func:`scipy.integrate.solve_ivp`.
    atol : float, optional
        Absolute tolerance (m for positions, m/s for velocities); by default
        ``1e-12`` times the crane's length ``N a``.
    method : str
        :func:`~scipy.integrate.solve_ivp` method (an explicit one: the
        system is not stiff at these tolerances).

    Returns
    -------
    ExactResponse

    Raises
    ------
    ValueError
        Naming the argument, for bad times or tolerances.
    RuntimeError
        If the integrator fails.
    """
    if not isinstance(crane, Crane):
        raise ValueError(f"crane must be a Crane, got {type(crane).__name__}")
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size == 0:
        raise ValueError(f"t_eval must be a non-empty 1-D array, got shape {t_eval.shape}")
    if not np.all(np.isfinite(t_eval)) or t_eval[0] < 0.0 or np.any(np.diff(t_eval) <= 0):
        raise ValueError("t_eval must be finite, >= 0 and strictly increasing")
    if not (np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol must be positive, got {rtol!r}")
    if atol is None:
        atol = 1e-12 * crane.n_sections * crane.parameters.bay_length
    if not (np.isfinite(atol) and atol > 0):
        raise ValueError(f"atol must be positive, got {atol!r}")

    n = crane.n
    mass_factor = factorize(crane.mass)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[n:], mass_factor.solve(exact_internal_force(crane, t, y[:n]))])

    y0 = np.concatenate([crane.rigid_positions(0.0), crane.rigid_velocities(0.0)])
    t_end = float(t_eval[-1])
    if t_end == 0.0:
        states = y0[:, None]
        nfev = 0
    else:
        solution = solve_ivp(
            rhs, (0.0, t_end), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol
        )
        if not solution.success:
            raise RuntimeError(f"exact crane integration failed: {solution.message}")
        states = solution.y
        nfev = int(solution.nfev)

    positions = states[:n]
    deflection = positions - crane.rigid_positions(t_eval)
    velocity = states[n:] - crane.rigid_velocities(t_eval)
    lab_lengths = np.abs(crane.bar_vectors(positions)[crane.lab_bars])
    lab_forces = crane.parameters.bar_stiffness * (lab_lengths - crane.rigid_lab_lengths(t_eval))
    return ExactResponse(
        t=t_eval.copy(),
        deflection=deflection,
        velocity=velocity,
        lab_forces=lab_forces,
        nfev=nfev,
    )
