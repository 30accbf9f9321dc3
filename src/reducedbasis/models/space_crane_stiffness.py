"""The space crane's ``K(q(t))`` as affine terms, whose projections cost nothing of ``n`` online.

A boom's bars turn with the boom: bar ``b`` of boom ``k`` has the direction
``g_b = R_k(t) g_b^ref``, so its block ``k_b g_b g_b^T`` is
``R_k (k_b G_b^ref) R_k^T``, and the boom's whole stiffness is, entry by entry,

    K_k(t) = sum_{alpha <= beta} theta_{k, alpha beta}(t) K_{k, alpha beta},
    theta_{k, alpha beta} = r_alpha r_beta,   r = vec R_k   (alpha = 3 a + e, beta = 3 c + f),

where ``K_{k, alpha beta}`` holds, for every bar of boom ``k`` and every pair
``(p, q)`` of its ends, ``+-k_b G_b^ref[e, f]`` at (end ``p``, component
``a``), (end ``q``, component ``c``), plus its transpose for ``alpha < beta``
(``K_{k, beta alpha} = K_{k, alpha beta}^T``): 45 symmetric sparse matrices per
boom, with ``theta`` and its Taylor series from the boom's rotation. A LAB's
ends are on two bodies; its direction is not a rotated constant, so it stays a
rank-one term ``k_LAB (A_j g_j)(A_j g_j)^T`` on its six DOF. The bending
springs are isotropic: constant. So

    K(q(t)) = K_springs + sum_k K_k(t) + sum_LABs k_LAB (A_j g_j)(A_j g_j)^T

with ``45 N`` matrix terms and ``N`` rank-one terms
(:class:`~reducedbasis.affine_terms.AffineStiffness`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..affine_matrices import MatrixTerms
from ..affine_terms import AffineStiffness
from . import series

__all__ = ["affine_stiffness", "PAIRS"]

#: The index pairs (alpha, beta), alpha <= beta, of the entries of vec R (x) vec R.
PAIRS = np.array([(alpha, beta) for alpha in range(9) for beta in range(alpha, 9)])


def _boom_matrices(crane, body: int) -> list[sp.csr_matrix]:
    """The 45 symmetric ``K_{k, alpha beta}`` of the boom of ``body`` (N/m per unit theta)."""
    geometry, n = crane.geometry, crane.n
    bars = np.flatnonzero(geometry.bar_owner == body)
    dofs = geometry.element_dofs(geometry.bars[bars])                     # (bars, 2 ends, 3)
    g = crane.reference_directions[bars]                                  # g_b^ref
    outer = geometry.bar_stiffness[bars, None, None] * g[:, :, None] * g[:, None, :]   # k_b G_b^ref
    matrices = []
    for alpha, beta in PAIRS:
        (a, e), (c, f) = divmod(alpha, 3), divmod(beta, 3)
        rows, cols, values = [], [], []
        for p in range(2):
            for q in range(2):
                keep = (dofs[:, p, a] >= 0) & (dofs[:, q, c] >= 0)
                rows.append(dofs[keep, p, a])
                cols.append(dofs[keep, q, c])
                values.append((1.0 if p == q else -1.0) * outer[keep, e, f])
        rows, cols, values = (np.concatenate(x) for x in (rows, cols, values))
        matrix = sp.csr_matrix((values, (rows, cols)), shape=(n, n))
        matrices.append(matrix if alpha == beta else (matrix + matrix.T).tocsr())
    return matrices


def _lab_vectors(crane) -> np.ndarray:
    """``A`` (n, 3 N): LAB j's columns ``3 j .. 3 j + 2`` are ``+I`` at its end node's DOF, ``-I`` at its start's."""
    geometry = crane.geometry
    dofs = geometry.element_dofs(geometry.bars[geometry.labs])            # (N, 2 ends, 3)
    vectors = np.zeros((crane.n, 3 * crane.n_booms))
    for j in range(crane.n_booms):
        for end, sign in ((0, -1.0), (1, 1.0)):
            for a in range(3):
                if dofs[j, end, a] >= 0:
                    vectors[dofs[j, end, a], 3 * j + a] = sign
    return vectors


def affine_stiffness(crane) -> AffineStiffness:
    """``K(q(t))`` (N/m) of a :class:`~reducedbasis.models.space_crane.SpaceCrane` as affine terms (module docstring).

    Equal to ``crane.stiffness(t)`` to round-off, with the exact derivatives of
    ``crane.stiffness_derivative``; sparse, of order ``crane.n``.
    """
    geometry = crane.geometry
    booms = np.arange(1, crane.n_booms + 1)
    matrices = [matrix for body in booms for matrix in _boom_matrices(crane, body)]

    def theta_series(t, order: int) -> np.ndarray:
        """Normalised Taylor coefficients of every ``r_alpha r_beta``: (order + 1, 45 N)."""
        rotations, _, _ = crane.body_numbers_series(t, order)
        r = rotations[:, booms].reshape(order + 1, booms.size, 9)
        return series.mul(r[:, :, PAIRS[:, 0]], r[:, :, PAIRS[:, 1]]).reshape(order + 1, -1)

    def theta(t) -> np.ndarray:
        rotations, _, _ = crane.body_numbers_series(t, 0)
        r = rotations[0, booms].reshape(booms.size, 9)
        return (r[:, PAIRS[:, 0]] * r[:, PAIRS[:, 1]]).ravel()

    def directions(t) -> np.ndarray:
        return crane.lab_direction_series(t, 0)[0]

    def outer_series(t, order: int) -> np.ndarray:
        g = crane.lab_direction_series(t, order)
        return series.mul(g[:, :, :, None], g[:, :, None, :])

    terms = MatrixTerms(matrices, theta, coefficient_series=theta_series)
    return AffineStiffness(crane.spring_stiffness(), _lab_vectors(crane), geometry.bar_stiffness[geometry.labs],
                           directions, outer_series=outer_series, matrix_terms=terms)

