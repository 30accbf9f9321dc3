"""Norms of combinations of a few fixed columns in a weighted inner product, without squaring.

The projected error bound (:mod:`reducedbasis.projected_residual`) reads norms
``||X z||_W = sqrt(z^T X^T W X z)`` of combinations of a few fixed columns
``X`` (``W``: ``M^-1``, ``M``, ``K_II^-1``). The Gram form
``z^T (X^T W X) z`` squares the cancellation where a small norm is the
difference of large parts, the common case of an accurate run: its absolute
error is about ``(n + r) eps`` times ``(sum_i |z_i| ||X_i||_W)^2``, so a norm
below ``sqrt(eps)`` times that scale loses its digits
(``tests/test_projected_residual.py`` measures it). Here the columns come
transformed, ``X~ = F X`` with ``W = F^T F`` (the Cholesky factor,
:class:`~reducedbasis.linalg.HalfCholesky`), and ``||X z||_W = ||X~ z|| =
||R z||`` with the triangle ``R`` of a QR of ``X~`` (Householder, backward
stable whatever the rank of ``X``): the error is that of forming ``X z``
itself, ``eps`` times the scale. So no sample needs the direct form.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from . import flops

__all__ = ["TransformedColumns"]


class TransformedColumns:
    """Columns ``X~ = F X`` appended block by block, and the triangle ``R`` of their QR (:meth:`factor`).

    (A window's columns beside the run's ``f`` fixed ones are factored whole,
    ``2 n (f + b)^2`` flops for ``b`` of them: orthogonalising them against
    the fixed ones' ``Q_F`` instead costs ``8 n f b + 2 n b^2``, more unless
    ``f > 2 b``.)

    Parameters
    ----------
    n : int
        Length of the columns.
    """

    def __init__(self, n: int) -> None:
        self.columns = np.zeros((n, 0))
        self.triangle = np.zeros((0, 0))

    def copy(self) -> "TransformedColumns":
        """Columns that grow on their own (arrays are replaced, never changed in place)."""
        other = TransformedColumns.__new__(TransformedColumns)
        other.columns, other.triangle = self.columns, self.triangle
        return other

    def extend(self, transformed: np.ndarray) -> None:
        """Append the transformed columns ``transformed`` (n, b)."""
        self.columns = np.column_stack([self.columns, transformed])

    def factor(self) -> float:
        """``R`` of ``X~ = Q R`` (Householder, ``min(n, r)`` rows); returns its flops."""
        n, r = self.columns.shape
        self.triangle = la.qr(self.columns, mode="r", check_finite=False)[0][:min(n, r)]
        return flops.dense_matmat(n, min(n, r), r)  # (2 n r^2 for a tall X~)

    def norms(self, z: np.ndarray) -> np.ndarray:
        """``||X z_j||_W = ||R z_j||`` for each column ``z_j`` of ``z`` (r, k)."""
        return np.linalg.norm(self.triangle @ z, axis=0)

    def norm_flops(self, count: int) -> float:
        """Flops of :meth:`norms` for ``count`` columns (the triangle: half its rectangle)."""
        rows, columns = self.triangle.shape
        return count * (flops.dense_matvec(rows, columns) / 2 + flops.vector_op(rows))
