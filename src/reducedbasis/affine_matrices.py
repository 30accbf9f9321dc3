"""Matrix terms of an affine stiffness: ``sum_i theta_i(t) K_i`` with fixed matrices ``K_i``.

The rank-one terms of :class:`~reducedbasis.affine_terms.AffineStiffness`
(``k_j (A_j g_j)(B_j g_j)^T``) are cheap only where their vectors touch few
rows. Where many bars turn together -- the bars of one boom of the space
crane turn with the boom's rotation ``R(t)`` -- the same time dependence is
carried by a few scalar functions multiplying fixed sparse matrices,

    sum_i theta_i(t) K_i,   e.g.  (I (x) R) K_ref (I (x) R)^T = sum_{ab,cd} R_ab R_cd K_{ab,cd},

the classical affine decomposition of model reduction. :class:`MatrixTerms`
holds the ``K_i`` and the functions ``theta(t)``:

* ``sum_i theta_i K_i`` is assembled on the union pattern of the ``K_i`` by
  one sparse product with ``theta`` (:meth:`MatrixTerms.matrix`);
* ``W^T K_i V`` is formed once per basis on each term's own rows and columns
  (:meth:`MatrixTerms.project`), and each reduced evaluation then costs
  ``O(I m^2)``, independent of ``n``;
* time derivatives are those of ``theta``, from its Taylor series.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from math import factorial

import numpy as np
import scipy.sparse as sp

from . import flops
from .linalg import symmetry_defect
from .tolerances import SYMMETRY_TOL

__all__ = ["MatrixTerms"]


class MatrixTerms:
    """``sum_i theta_i(t) K_i`` (N/m) for fixed ``K_i`` and scalar functions ``theta(t)``.

    Parameters
    ----------
    matrices : sequence of sparse matrices or ndarray, shape (I, n, n)
        ``K_i`` (N/m per unit ``theta_i``). Sparse matrices give sparse
        evaluations; a dense stack gives dense ones (a reduced system).
    coefficients : callable
        ``t -> theta(t)``, shape (I,) (dimensionless).
    coefficient_series : callable, optional
        ``(t, order) -> c``, shape (order + 1, I): the normalised Taylor
        coefficients of ``theta`` about ``t``; needed for :meth:`derivative`.
    coefficients_flops : float
        Flops of one evaluation of ``coefficients``.
    dtype : numpy dtype
        Precision of the matrices and of ``theta``.

    Attributes
    ----------
    n, count : int
        Order of the ``K_i`` and their number ``I``.
    sparse, symmetric : bool
        Sparse storage; every ``K_i`` symmetric.
    apply_flops : float
        Flops of one :meth:`apply` to a vector (``theta`` itself not included).

    Examples
    --------
    >>> import numpy as np
    >>> terms = MatrixTerms(np.stack([np.eye(2), np.ones((2, 2))]), lambda t: np.array([1.0, t]))
    >>> terms.matrix(terms.coefficients_at(2.0))
    array([[3., 2.],
           [2., 3.]])
    """

    def __init__(self, matrices, coefficients: Callable, *, coefficient_series: Callable | None = None,
                 coefficients_flops: float = 0.0, dtype=np.float64) -> None:
        self.dtype = np.dtype(dtype)
        self.sparse = not isinstance(matrices, np.ndarray)
        if self.sparse:
            self.terms = [sp.csr_matrix(matrix, dtype=self.dtype) for matrix in matrices]
            shapes = {matrix.shape for matrix in self.terms}
        else:
            self.stack = np.asarray(matrices, dtype=self.dtype)
            shapes = {self.stack.shape[1:]} if self.stack.ndim == 3 else {self.stack.shape}
        self.count = len(self.terms) if self.sparse else (self.stack.shape[0] if self.stack.ndim == 3 else 0)
        if self.count == 0:
            raise ValueError("matrices must hold at least one matrix")
        if len(shapes) != 1 or len(next(iter(shapes))) != 2 or len(set(next(iter(shapes)))) != 1:
            raise ValueError(f"matrices must be square and of one shape, got shapes {sorted(shapes)}")
        self.n = next(iter(shapes))[0]
        self.coefficients = coefficients
        self.coefficient_series = coefficient_series
        self.coefficients_flops = float(coefficients_flops)
        self._cache: tuple = (None, None)
        self._pieces: list | None = None
        if self.sparse:
            self._build_scatter()
            self.symmetric = all(symmetry_defect(matrix) <= SYMMETRY_TOL for matrix in self.terms)
            self.apply_flops = flops.sparse_matvec(self._scatter.nnz) + flops.sparse_matvec(self._indices.size)
        else:
            self.symmetric = all(symmetry_defect(matrix) <= SYMMETRY_TOL for matrix in self.stack)
            self.apply_flops = flops.vector_op(self.n * self.n, self.count) + flops.dense_matvec(self.n, self.n)

    def _build_scatter(self) -> None:
        """The union pattern of the ``K_i`` and the sparse map ``theta -> its values``."""
        coo = [matrix.tocoo() for matrix in self.terms]
        keys = np.concatenate([c.row.astype(np.int64) * self.n + c.col for c in coo])
        term = np.concatenate([np.full(c.nnz, i) for i, c in enumerate(coo)])
        unique, position = np.unique(keys, return_inverse=True)
        self._indices = (unique % self.n).astype(np.int32)
        self._indptr = np.concatenate([[0], np.cumsum(np.bincount(unique // self.n, minlength=self.n))]
                                      ).astype(np.int32)
        values = np.concatenate([c.data for c in coo])
        self._scatter = sp.csr_matrix((values, (position, term)), shape=(unique.size, self.count),
                                      dtype=self.dtype)

    # ------------------------------------------------------------ evaluation
    def coefficients_at(self, t) -> np.ndarray:
        """``theta(t)``, shape (I,), kept for the last ``t`` asked."""
        cached_t, theta = self._cache
        if cached_t is None or cached_t != t:
            theta = np.asarray(self.coefficients(t), dtype=self.dtype)
            if theta.shape != (self.count,):
                raise ValueError(f"coefficients(t) at t = {float(t):.10g} s returned shape {theta.shape}; "
                                 f"expected ({self.count},)")
            self._cache = (t, theta)
        return theta

    def matrix(self, theta: np.ndarray):
        """``sum_i theta_i K_i``: sparse CSR on the union pattern, or a dense array."""
        if not self.sparse:
            return np.tensordot(theta, self.stack, axes=1)
        return sp.csr_matrix((self._scatter @ theta, self._indices.copy(), self._indptr.copy()),
                             shape=(self.n, self.n))

    def apply(self, t, u: np.ndarray) -> np.ndarray:
        """``sum_i theta_i(t) K_i u`` for ``u`` (n,) or (n, k)."""
        return self.matrix(self.coefficients_at(t)) @ u

    def derivative(self, t, order: int):
        """``sum_i theta_i^(order)(t) K_i``, exact, from ``coefficient_series``."""
        if self.coefficient_series is None:
            raise ValueError("coefficient_series is required for derivatives of matrix terms")
        series = np.asarray(self.coefficient_series(t, order), dtype=self.dtype)
        if series.shape != (order + 1, self.count):
            raise ValueError(f"coefficient_series(t, {order}) returned shape {series.shape}; "
                             f"expected ({order + 1}, {self.count})")
        return self.matrix(series[order] * float(factorial(order)))

    # ------------------------------------------------------------ projection
    def project(self, left_basis: np.ndarray, right_basis: np.ndarray, symmetrize: bool) -> tuple["MatrixTerms", float]:
        """``W^T K_i V`` for every term, as dense terms with the same functions, and the flops.

        Each product is formed on the term's own rows and columns; with
        ``symmetrize`` (``W = V`` and symmetric ``K_i``) round-off is removed.
        """
        w, v = (np.asarray(basis, dtype=float) for basis in (left_basis, right_basis))
        m_left, m = w.shape[1], v.shape[1]
        if self.sparse:
            reduced = np.empty((self.count, m_left, m))
            cost = 0.0
            for i, (rows, cols, block) in enumerate(self._term_pieces()):
                reduced[i] = w[rows].T @ (block @ v[cols])
                cost += flops.sparse_matvec(block.nnz) * m + flops.dense_matmat(m_left, rows.size, m)
        else:
            stack = self.stack.astype(float)
            reduced = np.einsum("ak,iab,bl->ikl", w, stack, v, optimize=True)
            cost = self.count * (flops.dense_matmat(self.n, self.n, m) + flops.dense_matmat(m_left, self.n, m))
        if symmetrize:
            reduced = 0.5 * (reduced + np.swapaxes(reduced, 1, 2))
        return MatrixTerms(reduced, self.coefficients, coefficient_series=self.coefficient_series,
                           coefficients_flops=self.coefficients_flops), cost

    def _term_pieces(self) -> list:
        """Each sparse ``K_i`` on its non-zero rows and columns: ``(rows, cols, block)``, built once."""
        if self._pieces is None:
            pieces = []
            for matrix in self.terms:
                matrix = matrix.astype(float).tocsr()
                rows = np.flatnonzero(np.diff(matrix.indptr))
                cols = np.unique(matrix.indices)
                pieces.append((rows, cols, matrix[rows][:, cols].tocsr()))
            self._pieces = pieces
        return self._pieces

    # --------------------------------------------------------------- copies
    def with_functions(self, coefficients: Callable | None = None,
                       coefficient_series: Callable | None = None) -> "MatrixTerms":
        """The same matrices with other scalar functions (e.g. counting wrappers)."""
        copy = object.__new__(MatrixTerms)
        copy.__dict__.update(self.__dict__)
        copy.coefficients = self.coefficients if coefficients is None else coefficients
        copy.coefficient_series = self.coefficient_series if coefficient_series is None else coefficient_series
        copy._cache = (None, None)
        return copy

    def astype(self, dtype) -> "MatrixTerms":
        """The same terms in precision ``dtype`` (``theta`` converted when evaluated)."""
        copy = self.with_functions()
        copy.dtype = np.dtype(dtype)
        if self.sparse:
            copy.terms = [matrix.astype(copy.dtype) for matrix in self.terms]
            copy._scatter = self._scatter.astype(copy.dtype)
        else:
            copy.stack = self.stack.astype(copy.dtype)
        return copy

    def clear_cache(self) -> None:
        """Forget the ``theta`` kept for the last time."""
        self._cache = (None, None)

    def __repr__(self) -> str:
        kind = "sparse" if self.sparse else "dense"
        return f"MatrixTerms(n={self.n}, {kind}, I={self.count})"


def as_matrix_terms(matrices: Sequence | np.ndarray | MatrixTerms | None) -> MatrixTerms | None:
    """``matrices`` if it is :class:`MatrixTerms` or ``None``; else a ``ValueError`` naming it."""
    if matrices is None or isinstance(matrices, MatrixTerms):
        return matrices
    raise ValueError(f"matrix_terms must be a MatrixTerms or None, got {type(matrices).__name__}")
