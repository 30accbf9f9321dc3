"""The result type of every integrator (:class:`Trajectory`), the check of output times and of a finite response."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Trajectory", "check_times", "check_finite"]


@dataclass(frozen=True)
class Trajectory:
    """A computed response.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times (s).
    u, v : ndarray, shape (n, n_t), or None
        Displacements (m) and velocities (m/s), one column per time; None
        where a fixed-step integrator was not asked to keep them (``keep`` of
        :func:`~reducedbasis.fixed_step.newmark`).
    a : ndarray, shape (n, n_t), or None
        Accelerations (m/s^2), where the integrator provides them and was asked to keep them.
    method : str
        Integrator name.
    flops : float
        Floating-point operations spent (flop model of :mod:`reducedbasis.flops`).
    nfev : int
        Right-hand-side evaluations (adaptive integrators), else 0.
    """

    t: np.ndarray
    u: np.ndarray | None
    v: np.ndarray | None
    a: np.ndarray | None
    method: str
    flops: float
    nfev: int = 0


def check_times(times, t0: float, name: str = "times") -> np.ndarray:
    """Validate output times: finite, 1-D, non-decreasing, none before ``t0``."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if times.ndim != 1 or times.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {times.shape}")
    if not np.all(np.isfinite(times)):
        raise ValueError(f"{name} must be finite")
    if np.any(np.diff(times) < 0):
        raise ValueError(f"{name} must be non-decreasing")
    if times[0] < t0 - 1e-12 * max(1.0, abs(t0)):
        raise ValueError(f"{name} must not start before t0 = {t0}, got {times[0]}")
    return times


def check_finite(u: np.ndarray, v: np.ndarray, name: str) -> None:
    """``FloatingPointError`` naming the integrator ``name`` unless ``u`` and ``v`` are finite (the run blew up)."""
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
        raise FloatingPointError(f"{name}: the response is not finite (the run blew up)")
