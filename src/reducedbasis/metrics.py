"""Error measures of a reduced run against the unreduced one (``docs/methods.md``, "Errors")."""

from __future__ import annotations

import numpy as np

__all__ = ["err_max", "err_rms", "traj_err_rel", "norm_over_time"]


def _pair(reduced, full, name: str) -> tuple[np.ndarray, np.ndarray]:
    reduced = np.asarray(reduced, dtype=float)
    full = np.asarray(full, dtype=float)
    if reduced.shape != full.shape or reduced.size == 0:
        raise ValueError(f"{name}: reduced and full must have the same non-empty shape, "
                         f"got {reduced.shape} and {full.shape}")
    if not (np.all(np.isfinite(reduced)) and np.all(np.isfinite(full))):
        raise ValueError(f"{name}: values must be finite")
    return reduced, full


def norm_over_time(u: np.ndarray) -> np.ndarray:
    """Euclidean norm of each column (time on the last axis)."""
    return np.linalg.norm(np.asarray(u, dtype=float), axis=0)


def err_max(reduced, full) -> float:
    """Maximum over the grid of ``|q_red(t) - q_full(t)|`` for a plotted quantity ``q``."""
    reduced, full = _pair(reduced, full, "err_max")
    return float(np.max(np.abs(reduced - full)))


def err_rms(reduced, full) -> float:
    """Root-mean-square over the grid of ``q_red(t) - q_full(t)``."""
    reduced, full = _pair(reduced, full, "err_rms")
    return float(np.sqrt(np.mean((reduced - full) ** 2)))


def traj_err_rel(u_reduced, u_full) -> float:
    """``max_t ||u_red(t) - u_full(t)|| / max_t ||u_full(t)||`` (full vectors, n x n_t)."""
    u_reduced, u_full = _pair(u_reduced, u_full, "traj_err_rel")
    if u_full.ndim != 2:
        raise ValueError(f"traj_err_rel: arrays must be (n, n_t), got shape {u_full.shape}")
    scale = np.max(norm_over_time(u_full))
    if scale == 0:
        raise ValueError("traj_err_rel: the full response is identically zero")
    return float(np.max(norm_over_time(u_reduced - u_full)) / scale)
