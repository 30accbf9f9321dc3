"""The space crane's rigid motion: each body's rotation and translation, as Taylor series.

Body 0 is the base (fixed); boom k turns by ``theta_k(t)`` about joint k's
axis, which boom k - 1 carries:

    R_k = R_{k-1} Rot(a_k, theta_k),   c_k = c_{k-1} + (R_{k-1} - R_k) H_k,
    Rot(a, theta) = I + sin(theta) [a]_x + (1 - cos(theta)) [a]_x^2,

so that a node at ``X`` in the straight configuration is at ``c_k + R_k X``
(``a_k``, ``H_k`` the axis and a point on it, reference configuration; the
hinge nodes, on the axis, are at the same place for bodies k - 1 and k).
Every quantity is a truncated Taylor series in time
(:mod:`reducedbasis.models.series`), so positions, velocities,
accelerations and derivatives of any order are exact.

The positions of all free nodes are linear in the ``12 N`` body numbers
``phi = [c_1, vec R_1, ..., c_N, vec R_N]``: ``x_r = Phi phi`` with a fixed
sparse ``Phi`` (:func:`body_shapes`), and so is every time derivative,
``x_r^(j) = Phi phi^(j)``: the inertial load ``-M x_r''`` is affine in the
``12 N`` numbers ``phi''(t)``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from . import series
from .space_crane_geometry import SpaceCraneGeometry
from .space_crane_parameters import joint_angle_series

__all__ = ["body_series", "body_numbers", "body_shapes", "joint_rates"]


def _skew(axis: np.ndarray) -> np.ndarray:
    """``[a]_x``: the matrix of ``v -> a x v``."""
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def body_series(geometry: SpaceCraneGeometry, t0, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Taylor coefficients of every body's rotation and translation about each time of ``t0``.

    Returns
    -------
    rotations : ndarray, shape (order + 1, n_t, N + 1, 3, 3)
        ``R_k^(j)(t0) / j!`` (1/s^j), body 0 (the base) first.
    translations : ndarray, shape (order + 1, n_t, N + 1, 3)
        ``c_k^(j)(t0) / j!`` (m/s^j).
    """
    theta = joint_angle_series(geometry.parameters, t0, order)          # (J + 1, n_t, N)
    turn = series.exp(1j * theta)
    sine, one_minus_cosine = turn.imag, -turn.real
    one_minus_cosine[0] += 1.0
    terms, n_t, n_booms = theta.shape
    identity = np.zeros((terms, n_t, 3, 3))
    identity[0] = np.eye(3)
    rotations = np.empty((terms, n_t, n_booms + 1, 3, 3))
    translations = np.zeros((terms, n_t, n_booms + 1, 3))
    rotations[:, :, 0] = identity
    for k in range(n_booms):
        skew = _skew(geometry.hinge_axes[k])
        rotation = (identity + sine[:, :, k, None, None] * skew
                    + one_minus_cosine[:, :, k, None, None] * (skew @ skew))
        rotations[:, :, k + 1] = series.matmul(rotations[:, :, k], rotation)
        translations[:, :, k + 1] = translations[:, :, k] + (
            (rotations[:, :, k] - rotations[:, :, k + 1]) @ geometry.hinge_points[k])
    return rotations, translations


def body_numbers(rotations: np.ndarray, translations: np.ndarray) -> np.ndarray:
    """``phi = [c_1, vec R_1, ..., c_N, vec R_N]`` from body arrays (..., N + 1, 3, 3), (..., N + 1, 3).

    Returns an array of shape (..., 12 N) (row-major ``vec``).
    """
    lead = translations.shape[:-2]
    parts = np.concatenate([translations[..., 1:, :], rotations[..., 1:, :, :].reshape(lead + (-1, 9))], axis=-1)
    return parts.reshape(lead + (-1,))


def body_shapes(geometry: SpaceCraneGeometry) -> sp.csr_matrix:
    """``Phi`` (n, 12 N), sparse: the free nodes' positions ``x_r = Phi phi`` (module docstring)."""
    nodes = geometry.free
    owner = geometry.owner[nodes] - 1                       # boom 1 .. N -> column block 0 .. N-1
    dofs = geometry.node_dof[nodes][:, None] + np.arange(3)  # (n_free, 3)
    rows, cols, values = [], [], []
    for a in range(3):
        rows.append(dofs[:, a])                               # c_k component a
        cols.append(12 * owner + a)
        values.append(np.ones(nodes.size))
        for b in range(3):                                    # (R_k X)_a = sum_b R_k[a, b] X_b
            rows.append(dofs[:, a])
            cols.append(12 * owner + 3 + 3 * a + b)
            values.append(geometry.reference[nodes, b])
    n_booms = geometry.parameters.n_booms
    return sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(geometry.n, 12 * n_booms))


def joint_rates(geometry: SpaceCraneGeometry, rotations: np.ndarray, translations: np.ndarray) -> np.ndarray:
    """``d phi / d theta_k`` at one configuration, or at each of several: shape (..., 12 N, N).

    Turning joint k by ``d theta`` turns bodies k .. N about the current axis
    ``w_k = R_{k-1} a_k`` through the current hinge point ``h_k``:
    ``d c_i = w_k x (c_i - h_k) d theta``, ``d R_i = [w_k]_x R_i d theta``.

    Parameters
    ----------
    rotations, translations : ndarray, shapes (..., N + 1, 3, 3), (..., N + 1, 3)
        The bodies at the configuration(s).
    """
    n_booms = geometry.parameters.n_booms
    lead = translations.shape[:-2]
    rate_translations = np.zeros(lead + (n_booms, n_booms + 1, 3))   # per joint k, per body
    rate_rotations = np.zeros(lead + (n_booms, n_booms + 1, 3, 3))
    for k in range(n_booms):
        axis = rotations[..., k, :, :] @ geometry.hinge_axes[k]                           # (..., 3)
        point = translations[..., k, :] + rotations[..., k, :, :] @ geometry.hinge_points[k]
        bodies = slice(k + 1, n_booms + 1)
        rate_translations[..., k, bodies, :] = np.cross(axis[..., None, :],
                                                        translations[..., bodies, :] - point[..., None, :])
        # [w]_x R = w x (each column of R)
        rate_rotations[..., k, bodies, :, :] = np.cross(axis[..., None, :, None], rotations[..., bodies, :, :],
                                                        axis=-2)
    return np.swapaxes(body_numbers(rate_rotations, rate_translations), -1, -2)
