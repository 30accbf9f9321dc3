"""Factorisations of dense or sparse matrices, with their flop costs.

One small wrapper so that the integrators and bases can solve with ``M``,
``K`` or an effective stiffness without caring whether it is dense or sparse,
and charge the flop model of :mod:`reducedbasis.flops` for it.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import flops

__all__ = ["Factorization", "factorize", "symmetry_defect", "as_dense"]


class Factorization:
    """A factorised square matrix: ``solve(b)`` returns ``A^{-1} b``.

    Parameters
    ----------
    matrix : ndarray or scipy.sparse matrix, shape (n, n)
        The matrix to factorise.
    spd : bool
        Whether ``matrix`` is known symmetric positive definite (dense:
        Cholesky instead of LU).

    Attributes
    ----------
    n : int
        Order of the matrix.
    factor_flops : float
        Flops charged for the factorisation.
    """

    def __init__(self, matrix, spd: bool = False) -> None:
        self.n = matrix.shape[0]
        self.sparse = sp.issparse(matrix)
        if self.sparse:
            csc = sp.csc_matrix(matrix, dtype=float)
            self._lu = spla.splu(csc)
            self._half_band = flops.half_bandwidth(csc)
            self.factor_flops = flops.banded_factor(self.n, self._half_band)
        elif spd:
            self._cho = la.cho_factor(np.asarray(matrix, dtype=float))
            self.factor_flops = flops.dense_cholesky(self.n)
        else:
            self._lu_dense = la.lu_factor(np.asarray(matrix, dtype=float))
            self.factor_flops = flops.dense_lu(self.n)
        self._spd = spd

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``A x = rhs`` for a vector or the columns of a matrix."""
        rhs = np.asarray(rhs, dtype=float)
        if self.sparse:
            return self._lu.solve(rhs)
        if self._spd:
            return la.cho_solve(self._cho, rhs)
        return la.lu_solve(self._lu_dense, rhs)

    def solve_flops(self, nrhs: int = 1) -> float:
        """Flops of one solve with ``nrhs`` right-hand sides."""
        if self.sparse:
            return flops.banded_solve(self.n, self._half_band, nrhs)
        return flops.dense_solve(self.n, nrhs)


def factorize(matrix, spd: bool = False) -> Factorization:
    """Factorise ``matrix`` (dense or sparse); see :class:`Factorization`."""
    return Factorization(matrix, spd=spd)


def symmetry_defect(matrix) -> float:
    """``max |A - A^T| / max |A|`` (0 for an exactly symmetric matrix)."""
    if sp.issparse(matrix):
        scale = abs(matrix).max()
        defect = abs(matrix - matrix.T).max() if matrix.nnz else 0.0
    else:
        dense = np.asarray(matrix)
        scale = np.max(np.abs(dense)) if dense.size else 0.0
        defect = np.max(np.abs(dense - dense.T)) if dense.size else 0.0
    return float(defect / scale) if scale > 0 else 0.0


def as_dense(matrix) -> np.ndarray:
    """``matrix`` as a dense float64 array (sparse matrices are expanded)."""
    return matrix.toarray() if sp.issparse(matrix) else np.asarray(matrix, dtype=float)
