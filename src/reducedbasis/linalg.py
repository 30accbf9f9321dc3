"""Factorisations and linear solvers of dense or sparse matrices, with their flop costs.

Every solver of the package lives here, each charging the flop model of
:mod:`reducedbasis.flops`:

* :class:`Factorization` (:func:`factorize`): ``A^{-1} b`` for a dense or
  sparse matrix ``A`` -- ``M``, ``K`` or an effective stiffness -- without the
  caller caring which;
* :class:`BandedCholesky`: LAPACK's banded Cholesky of a sparse SPD matrix;
* the solvers of the effective matrix ``S(t) = c_M M + c_K K(t)`` of an
  implicit step, with the interface
  :class:`~reducedbasis.interface.EffectiveSolver` (``factor_flops``,
  ``solve(t, rhs)``, ``solve_flops()``):

  - :class:`RefactorisingSolver` -- factorises ``S`` once for constant ``K``
    and at every new ``t`` otherwise (any
    :class:`~reducedbasis.systems.SecondOrderSystem`);
  - :class:`ActiveSetSolver` -- sparse ``S(t) = S_c + E D(t) E^T`` with a
    small active set: one factorisation for the run, a small Schur
    complement per ``t`` (sparse :class:`~reducedbasis.affine.AffineSystem`);
  - :class:`WoodburySolver` -- small dense ``S_c`` plus a low-rank term, by
    the Woodbury identity (reduced, dense ``AffineSystem``);
  - :class:`RefinedSolver` -- iterative refinement of a float64 solver in
    extended precision (``np.longdouble``);
  - :class:`ConstantSolver` -- a constant matrix (``M``) behind the same
    interface, and :class:`ReusedSolver` -- a cached solver handed out again
    at no further factorisation cost.

Matrices carry the units of whatever they model (``M`` kg, ``K`` N/m, ``S``
kg); a solve returns ``A^{-1} rhs`` in the units of ``rhs`` divided by those
of ``A``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from . import flops
from .tolerances import SYMMETRY_TOL

#: SuperLU's diagonal pivot threshold with a symmetric order: the diagonal is kept unless it is
#: below this fraction of its column's largest entry (SPD effective matrices: never).
SYMMETRIC_PIVOT_THRESHOLD = 1e-3
#: Order below which a fixed symmetric order does not pay: permuting the matrix costs more than the
#: COLAMD ordering it saves (measured on the space crane: 2.5 against 2.8 ms at n = 1 053, 16.3 against
#: 10.7 ms at n = 3 573); smaller matrices keep SuperLU's own ordering.
FIXED_ORDER_MIN_N = 2000

__all__ = [
    "HalfCholesky",
    "Factorization",
    "factorize",
    "symmetric_order",
    "FIXED_ORDER_MIN_N",
    "symmetry_defect",
    "is_positive_definite",
    "as_dense",
    "as_precision",
    "BandedCholesky",
    "RefactorisingSolver",
    "ActiveSetSolver",
    "WoodburySolver",
    "RefinedSolver",
    "ConstantSolver",
    "ReusedSolver",
]


class Factorization:
    """A factorised square matrix: ``solve(b)`` returns ``A^{-1} b``.

    Parameters
    ----------
    matrix : ndarray or scipy.sparse matrix, shape (n, n)
        The matrix to factorise.
    spd : bool
        Whether ``matrix`` is known symmetric positive definite (dense:
        Cholesky instead of LU).
    order : ndarray of int, optional
        A symmetric permutation of a sparse, symmetric ``matrix``, computed
        once for its pattern (:func:`symmetric_order`): the LU of
        ``A[order][:, order]`` in that order, the diagonal as pivot where
        SuperLU's symmetric mode allows, with no column ordering of its own.
        Without it SuperLU orders the columns (COLAMD) at every
        factorisation, which costs more than the factorisation itself for a
        large banded matrix.

    Attributes
    ----------
    n : int
        Order of the matrix.
    factor_flops : float
        Flops charged for the factorisation.
    """

    def __init__(self, matrix, spd: bool = False, order: np.ndarray | None = None) -> None:
        self.n = matrix.shape[0]
        self.sparse = sp.issparse(matrix)
        self._order = order if self.sparse else None
        if self.sparse:
            csc = sp.csc_matrix(matrix, dtype=float)
            if order is None:
                self._lu = spla.splu(csc)
            else:
                self._lu = spla.splu(csc[order][:, order].tocsc(), permc_spec="NATURAL",
                                     diag_pivot_thresh=SYMMETRIC_PIVOT_THRESHOLD, options={"SymmetricMode": True})
            self._half_band = flops.half_bandwidth(csc)  # the model's charge, whatever the ordering
            self.factor_flops = flops.banded_factor(self.n, self._half_band)
        elif spd:
            self._cho = la.cho_factor(np.asarray(matrix, dtype=float))
            self.factor_flops = flops.dense_cholesky(self.n)
        else:
            self._lu_dense = la.lu_factor(np.asarray(matrix, dtype=float))
            self.factor_flops = flops.dense_lu(self.n)
        self._spd = spd

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``A x = rhs`` for a vector or the columns of a matrix.

        Raises
        ------
        FloatingPointError
            If ``rhs`` is not finite: a run that calls it has blown up (an
            integrator then reports the run failed, as for a response that is
            not finite afterwards).
        """
        rhs = np.asarray(rhs, dtype=float)
        if not np.isfinite(rhs).all():
            raise FloatingPointError("the right-hand side of a solve is not finite (the run blew up)")
        if self._order is not None:
            solution = np.empty_like(rhs)
            solution[self._order] = self._lu.solve(rhs[self._order])
            return solution
        if self.sparse:
            return self._lu.solve(rhs)
        if self._spd:
            return la.cho_solve(self._cho, rhs, check_finite=False)
        return la.lu_solve(self._lu_dense, rhs, check_finite=False)

    def solve_flops(self, nrhs: int = 1) -> float:
        """Flops of one solve with ``nrhs`` right-hand sides."""
        if self.sparse:
            return flops.banded_solve(self.n, self._half_band, nrhs)
        return flops.dense_solve(self.n, nrhs)


def factorize(matrix, spd: bool = False, order: np.ndarray | None = None) -> Factorization:
    """Factorise ``matrix`` (dense or sparse); see :class:`Factorization`."""
    return Factorization(matrix, spd=spd, order=order)


def symmetric_order(matrix) -> np.ndarray:
    """A bandwidth-reducing symmetric permutation of a sparse symmetric ``matrix`` (reverse Cuthill-McKee)."""
    return reverse_cuthill_mckee(sp.csr_matrix(matrix), symmetric_mode=True)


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


def is_positive_definite(matrix) -> bool:
    """Whether the symmetric ``matrix`` (dense or sparse) is positive definite.

    Dense: a Cholesky factorisation. Sparse: ``splu`` with a symmetric
    ordering and no row interchanges, which is an LDL^T factorisation:
    positive pivots <=> positive definite (Sylvester).
    """
    if np.any(matrix.diagonal() <= 0):
        return False
    if sp.issparse(matrix):
        try:
            lu = spla.splu(sp.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
        except RuntimeError:  # exactly singular
            return False
        return bool(np.array_equal(lu.perm_r, lu.perm_c) and np.all(lu.U.diagonal() > 0))
    try:
        la.cholesky(np.asarray(matrix), lower=True)
    except la.LinAlgError:
        return False
    return True


def as_dense(matrix) -> np.ndarray:
    """``matrix`` as a dense float64 array (sparse matrices are expanded)."""
    return matrix.toarray() if sp.issparse(matrix) else np.asarray(matrix, dtype=float)


def as_precision(matrix, dtype=np.float64):
    """``matrix`` in precision ``dtype``: CSR if sparse, else an ndarray."""
    if sp.issparse(matrix):
        return sp.csr_matrix(matrix, dtype=dtype)
    return np.asarray(matrix, dtype=dtype)


class BandedCholesky:
    """Cholesky factorisation of a sparse SPD banded matrix (LAPACK ``pbtrf``).

    Parameters
    ----------
    matrix : scipy.sparse matrix, shape (n, n)
        Symmetric positive definite; only its upper triangle is read.

    Attributes
    ----------
    n, half_band : int
    factor_flops : float
        ``flops.banded_factor(n, half_band)``.
    """

    def __init__(self, matrix) -> None:
        upper = sp.triu(sp.csr_matrix(matrix, dtype=float)).tocoo()
        self.n = matrix.shape[0]
        self.half_band = max(1, int(np.max(upper.col - upper.row))) if upper.nnz else 1
        band = np.zeros((self.half_band + 1, self.n))
        band[self.half_band + upper.row - upper.col, upper.col] = upper.data
        self._factor = la.cholesky_banded(band, lower=False, check_finite=False)
        self.band = self._factor  # the factor U (A = U^T U) in LAPACK's upper band storage
        (self._pbtrs,) = la.get_lapack_funcs(("pbtrs",), (self._factor,))
        self.factor_flops = flops.banded_factor(self.n, self.half_band)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``A^{-1} rhs`` for a vector or the columns of a matrix (float64)."""
        x, info = self._pbtrs(self._factor, np.asarray(rhs, dtype=float), lower=0)
        if info != 0:  # pragma: no cover - LAPACK argument error
            raise RuntimeError(f"banded Cholesky solve failed (pbtrs info = {info})")
        return x

    def solve_flops(self, nrhs: int = 1) -> float:
        """Flops of one solve with ``nrhs`` right-hand sides."""
        return flops.banded_solve(self.n, self.half_band, nrhs)


class HalfCholesky:
    """``A = U^T U`` of a symmetric positive definite matrix: the products and solves with the factor ``U``.

    ``||x||_{A^-1} = ||U^-T x||`` and ``||y||_A = ||U y||``: norms in these
    inner products as Euclidean norms, without squaring (:mod:`reducedbasis.spans`).

    Parameters
    ----------
    matrix : ndarray or scipy.sparse matrix, shape (n, n)
        Dense: LAPACK ``potrf``; sparse: banded, :class:`BandedCholesky`.
    banded : BandedCholesky, optional
        A factorisation of ``matrix`` already made (``matrix`` is then not read).
    """

    def __init__(self, matrix=None, banded: "BandedCholesky | None" = None) -> None:
        if banded is None and sp.issparse(matrix):
            banded = BandedCholesky(matrix)
        self._banded = banded
        if banded is not None:
            self.n = banded.n
            band = banded.band
            rows, columns = np.nonzero(band)
            self._upper = sp.csr_matrix((band[rows, columns], (columns - banded.half_band + rows, columns)),
                                        shape=(self.n, self.n))
            self.factor_flops = banded.factor_flops
            self._solve_flops = flops.banded_solve(self.n, banded.half_band) / 2
        else:
            self._upper = la.cholesky(np.asarray(matrix, dtype=float), lower=False)
            self.n = self._upper.shape[0]
            self.factor_flops = flops.dense_cholesky(self.n)
            self._solve_flops = flops.dense_solve(self.n) / 2
        self._times_flops = flops.matvec(self._upper)

    def inverse_transpose(self, rhs: np.ndarray) -> np.ndarray:
        """``U^-T rhs`` for the columns of ``rhs`` (n, k)."""
        return self._triangular_solve(rhs, transposed=True)

    def inverse(self, rhs: np.ndarray) -> np.ndarray:
        """``U^-1 rhs`` for the columns of ``rhs`` (n, k) (so ``A^-1 = U^-1 U^-T``)."""
        return self._triangular_solve(rhs, transposed=False)

    def _triangular_solve(self, rhs: np.ndarray, transposed: bool) -> np.ndarray:
        rhs = np.asarray(rhs, dtype=float)
        if self._banded is not None:
            out, info = la.lapack.dtbtrs(self._banded.band, rhs, uplo="U", trans="T" if transposed else "N")
            if info != 0:  # pragma: no cover - LAPACK argument error
                raise RuntimeError(f"banded triangular solve failed (tbtrs info = {info})")
            return out
        return la.solve_triangular(self._upper, rhs, trans="T" if transposed else "N", lower=False)

    def times(self, rhs: np.ndarray) -> np.ndarray:
        """``U rhs`` for the columns of ``rhs`` (n, k)."""
        return self._upper @ np.asarray(rhs, dtype=float)

    def inverse_transpose_flops(self, nrhs: int = 1) -> float:
        """Flops of :meth:`inverse_transpose` (or :meth:`inverse`) with ``nrhs`` columns."""
        return self._solve_flops * nrhs

    def times_flops(self, nrhs: int = 1) -> float:
        """Flops of :meth:`times` with ``nrhs`` columns."""
        return self._times_flops * nrhs


class RefactorisingSolver:
    """``(c_M M + c_C C + c_K K(t))^{-1}``: factorised once (constant ``K``) or at every new ``t``.

    The effective-matrix solver of a
    :class:`~reducedbasis.systems.SecondOrderSystem`: dense or sparse, LU
    (:func:`factorize`) of ``c_M M + c_K K(t)``. A sparse ``S`` of order at
    least :data:`FIXED_ORDER_MIN_N` of a time-varying ``K`` that is symmetric
    at ``t0`` is factorised at every time in one symmetric order computed
    then (:func:`symmetric_order`).

    Parameters
    ----------
    mass : ndarray or scipy.sparse matrix, shape (n, n)
        ``M`` (kg).
    stiffness : callable
        ``t -> K(t)`` (N/m), shape (n, n).
    c_mass : float
        ``c_M`` (dimensionless).
    c_stiffness : float
        ``c_K`` (s^2).
    t0 : float
        Time of the first factorisation (s).
    constant : bool
        Whether ``K`` is constant: then ``S`` is factorised once, otherwise
        again at every new ``t`` passed to :meth:`solve`.
    damping : ndarray or scipy.sparse matrix, shape (n, n), optional
        Constant ``C`` (N s/m); ``None`` for none.
    c_damping : float
        ``c_C`` (s).

    Attributes
    ----------
    factor_flops : float
        Flops of the first factorisation.
    constant : bool
    """

    def __init__(self, mass, stiffness: Callable, c_mass: float, c_stiffness: float, t0: float,
                 constant: bool, damping=None, c_damping: float = 0.0) -> None:
        self._mass, self._stiffness = mass, stiffness
        self._damping = damping if damping is not None and c_damping != 0.0 else None
        self._c_damping = c_damping
        self._c_mass, self._c_stiffness = c_mass, c_stiffness
        self._t: float | None = None
        self._factor = None
        self.constant = constant
        self._order = None  # for a sparse symmetric S(t): one ordering for the run (symmetric_order)
        if not constant and sp.issparse(mass) and mass.shape[0] >= FIXED_ORDER_MIN_N:
            start = self._matrix(t0)
            if symmetry_defect(start) <= SYMMETRY_TOL:
                self._order = symmetric_order(start)
        first = self._factorize(t0)
        self.factor_flops = first.factor_flops
        self._solve = first.solve_flops()
        self._refactor = 0.0 if self.constant else first.factor_flops

    def _matrix(self, t: float):
        matrix = self._c_mass * self._mass + self._c_stiffness * self._stiffness(t)
        if self._damping is not None:
            matrix = matrix + self._c_damping * self._damping
        return matrix

    def _factorize(self, t: float) -> Factorization:
        self._factor, self._t = factorize(self._matrix(t), order=self._order), t
        return self._factor

    def solve_flops(self) -> float:
        """Flops of one :meth:`solve` (a refactorisation included for time-varying ``K``)."""
        return self._solve + self._refactor

    def solve(self, t: float, rhs: np.ndarray) -> np.ndarray:
        """``S(t)^{-1} rhs`` (float64)."""
        if not self.constant and self._t != t:
            self._factorize(t)
        return self._factor.solve(rhs)


class ActiveSetSolver:
    """Solves ``(S_c + E D(t) E^T) x = r`` for sparse ``S_c`` and a small active set.

    ``E`` selects the active DOF ``A`` (the non-zero rows of the rank-one
    terms); ``I`` are the others. With the active DOF ordered last, block
    elimination of ``S(t) = [[S_II, S_IA], [S_AI, S_AA(t)]]`` needs the
    factorisation of the constant ``S_II`` and ``W = S_II^{-1} S_IA``, both
    computed once, and per solve only the ``|A| x |A|`` Schur complement
    ``S_AA(t) - S_AI W``. This is the exact Cholesky of ``S(t)`` in that
    order, re-using every column but the last ``|A|``: no cancellation, unlike
    a Woodbury correction of a factorisation without the changing terms.

    Parameters
    ----------
    constant : scipy.sparse matrix, shape (n, n)
        ``S_c`` (SPD, float64).
    active : ndarray of int
        Active DOF.
    block : callable
        ``t -> (|A|, |A|)`` array, the time-varying part ``D(t)`` on the
        active DOF (so ``S(t)[A, A] = S_c[A, A] + block(t)``).
    block_flops : float
        Flops of one ``block(t)`` evaluation.
    """

    def __init__(self, constant, active: np.ndarray, block: Callable[[float], np.ndarray],
                 block_flops: float = 0.0) -> None:
        constant = sp.csr_matrix(constant, dtype=float)
        n = constant.shape[0]
        self.n = n
        self.active = np.asarray(active, dtype=np.int64)
        self.inactive = np.setdiff1d(np.arange(n), self.active)
        self._block = block
        ii = constant[self.inactive][:, self.inactive]
        self._s_ai = sp.csr_matrix(constant[self.active][:, self.inactive])
        s_ia = constant[self.inactive][:, self.active].toarray()
        self._inner = BandedCholesky(ii) if self.inactive.size else None
        if self._inner is not None:
            self._w = self._inner.solve(s_ia) if self.active.size else np.zeros((self.inactive.size, 0))
            schur = constant[self.active][:, self.active].toarray() - self._s_ai @ self._w
        else:
            self._w = np.zeros((0, self.active.size))
            schur = constant.toarray()
        self._schur = schur
        self._w_t = np.ascontiguousarray(self._w.T)
        # S_AI touches only the neighbours of the active DOF: keep that dense block.
        self._ai_columns = np.unique(self._s_ai.indices)
        self._ai_block = self._s_ai[:, self._ai_columns].toarray()
        n_a, n_i = self.active.size, self.inactive.size
        self.factor_flops = (
            (self._inner.factor_flops + self._inner.solve_flops(n_a) if self._inner else 0.0)
            + flops.sparse_matvec(self._s_ai.nnz) * n_a
        )
        self._solve_flops = (
            (self._inner.solve_flops() if self._inner else 0.0)
            + flops.sparse_matvec(self._s_ai.nnz)
            + flops.dense_matvec(n_i, n_a)
            + block_flops
            + flops.dense_lu(n_a) + flops.dense_solve(n_a)
            + flops.vector_op(n)
        )
        self._cache_t: float | None = None
        self._cache_schur = None

    def solve_flops(self) -> float:
        """Flops of one :meth:`solve` (the Schur complement factorised every call)."""
        return self._solve_flops

    @property
    def constant_schur(self) -> np.ndarray:
        """``S_c[A, A] - S_AI S_II^{-1} S_IA``, the constant part of :meth:`schur_at`."""
        return self._schur

    @property
    def lift(self) -> np.ndarray:
        """``V``, shape (n, |A|): ``V[I] = -S_II^{-1} S_IA``, ``V[A] = I``; ``S(t)^{-1} E w = V schur_at(t)^{-1} w``.

        With ``y[I] = S_II^{-1} r[I]``, ``y[A] = 0`` and ``b = r[A] - S_AI y[I]``:
        ``S(t)^{-1} r = y + V schur_at(t)^{-1} b``.
        """
        lift = np.zeros((self.n, self.active.size))
        lift[self.inactive] = -self._w
        lift[self.active] = np.eye(self.active.size)
        return lift

    @property
    def coupling(self) -> sp.csr_matrix:
        """``S_AI``, shape (|A|, |I|)."""
        return self._s_ai

    @property
    def inner_factor(self) -> "BandedCholesky | None":
        """The factorisation of ``S_II`` (None without inactive DOF)."""
        return self._inner

    def schur_at(self, t: float) -> np.ndarray:
        """``S(t)[A, A] - S_AI S_II^{-1} S_IA``, the Schur complement on the active DOF (kept for the last ``t``)."""
        if self._cache_t is None or self._cache_t != t:
            self._cache_schur = self._schur + self._block(t)
            self._cache_t = t
        return self._cache_schur

    def solve(self, t: float, rhs: np.ndarray) -> np.ndarray:
        """``S(t)^{-1} rhs`` (float64 vector)."""
        rhs = np.asarray(rhs, dtype=float)
        out = np.empty(self.n)
        if self._inner is None:
            out[self.active] = np.linalg.solve(self.schur_at(t), rhs[self.active])
            return out
        y = self._inner.solve(rhs[self.inactive])
        x_a = np.linalg.solve(self.schur_at(t),
                              rhs[self.active] - self._ai_block @ y[self._ai_columns])
        out[self.inactive] = y - x_a @ self._w_t
        out[self.active] = x_a
        return out


class WoodburySolver:
    """Solves ``(S_c + c Z(t) D Z(t)^T) x = r`` for a small dense ``S_c`` (Woodbury).

    ``Z(t)`` is ``m x J`` (column ``j``: ``R_j g_j(t)``), ``D = diag(k)``. With
    ``S_c^{-1}`` stored (computed once),

        x = y - H (C^{-1} Z^T y),  y = S_c^{-1} r,  H = S_c^{-1} Z,
        C = (c D)^{-1} + Z^T H   (J x J),

    i.e. ``O(m^2 J)`` per new ``t`` and ``O(m^2)`` per solve, never
    ``O(m^3)``: the online cost of a reduced step does not grow with ``n``,
    and only like ``m^2`` with the basis size.

    Parameters
    ----------
    constant : ndarray, shape (m, m)
        ``S_c``, symmetric positive definite.
    weights : ndarray, shape (J,)
        ``c k_j`` (> 0).
    columns : callable
        ``t -> Z(t)``, shape (m, J).
    """

    def __init__(self, constant: np.ndarray, weights: np.ndarray,
                 columns: Callable[[float], np.ndarray]) -> None:
        constant = np.asarray(constant, dtype=float)
        m = constant.shape[0]
        self.n = m
        cho = la.cho_factor(0.5 * (constant + constant.T))
        inverse = la.cho_solve(cho, np.eye(m))
        self._inverse = 0.5 * (inverse + inverse.T)
        self._inverse_weights = np.diag(1.0 / np.asarray(weights, dtype=float))
        self._j = int(np.size(weights))
        self._columns = columns
        self._cache_t = None
        self._cache = None
        self.factor_flops = flops.dense_cholesky(m) + flops.dense_solve(m, m)
        j = self._j
        self._update_flops = (flops.dense_matmat(m, m, j) + flops.dense_matmat(j, m, j)
                              + flops.dense_lu(j))
        self._solve_flops = (2 * flops.dense_matvec(m, m) if j == 0 else
                             flops.dense_matvec(m, m) + 2 * flops.dense_matvec(m, j)
                             + flops.dense_solve(j) + flops.vector_op(m))

    def solve_flops(self) -> float:
        """Flops of one :meth:`solve` at a new ``t`` (capacitance included)."""
        return self._solve_flops + self._update_flops

    def solve(self, t: float, rhs: np.ndarray) -> np.ndarray:
        """``S(t)^{-1} rhs``."""
        y = self._inverse @ np.asarray(rhs, dtype=float)
        if self._j == 0:
            return y
        if self._cache_t is None or self._cache_t != t:
            z = np.asarray(self._columns(t), dtype=float)
            h = self._inverse @ z
            self._cache = (z, h, self._inverse_weights + z.T @ h)
            self._cache_t = t
        z, h, capacitance = self._cache
        return y - h @ np.linalg.solve(capacitance, z.T @ y)


class RefinedSolver:
    """Extended-precision solves by iterative refinement of a float64 solver.

    ``x <- x + S^{-1}_{64} (r - S x)`` with the residual in the system's
    precision, until the correction is below that precision's epsilon
    relative to ``x`` (at most ``max_iterations``).

    Parameters
    ----------
    inner : EffectiveSolver
        The float64 solver of ``S(t)`` (its ``factor_flops`` are this solver's).
    apply : callable
        ``(t, x) -> S(t) x`` in the extended precision.
    dtype : numpy dtype
        The extended precision (``np.longdouble``).
    apply_flops : float
        Flops of one ``apply``.
    max_iterations : int
        Most refinement steps per solve.

    Attributes
    ----------
    iterations : int
        Refinement steps taken so far (all solves).
    """

    def __init__(self, inner, apply: Callable[[float, np.ndarray], np.ndarray], dtype,
                 apply_flops: float, max_iterations: int = 4) -> None:
        self._inner = inner
        self._apply = apply
        self.dtype = dtype
        self.factor_flops = inner.factor_flops
        self._eps = float(np.finfo(dtype).eps)
        self._max = max_iterations
        self._apply_flops = apply_flops
        self.iterations = 0

    def solve_flops(self) -> float:
        """Flops of one solve with three refinement steps (a model)."""
        return 4 * self._inner.solve_flops() + 3 * self._apply_flops

    def solve(self, t: float, rhs: np.ndarray) -> np.ndarray:
        """``S(t)^{-1} rhs`` to (about) the extended precision."""
        rhs = np.asarray(rhs, dtype=self.dtype)
        x = self._inner.solve(t, rhs.astype(float)).astype(self.dtype)
        previous = np.inf
        for _ in range(self._max):
            residual = rhs - self._apply(t, x)
            correction = self._inner.solve(t, residual.astype(float)).astype(self.dtype)
            x = x + correction
            self.iterations += 1
            size = float(np.max(np.abs(correction)))
            # Stop at the extended precision, or when refinement stagnates
            # (the residual's own round-off, about cond * eps, is reached).
            if size <= 4 * self._eps * float(np.max(np.abs(x))) or size > 0.25 * previous:
                break
            previous = size
        return x


class ConstantSolver:
    """Factorisation of a constant matrix with the ``solve(t, rhs)`` interface.

    Sparse: LU (SuperLU); dense: Cholesky (the matrix must be SPD). Used for
    the mass matrix of an :class:`~reducedbasis.affine.AffineSystem`, whose
    flops are charged by the system (``factor_flops`` and ``solve_flops()``
    are 0 here).

    Parameters
    ----------
    matrix : ndarray or scipy.sparse matrix, shape (n, n)
    """

    def __init__(self, matrix) -> None:
        if sp.issparse(matrix):
            self._lu = spla.splu(sp.csc_matrix(matrix, dtype=float))
            self._dense = None
        else:
            self._lu = None
            self._dense = la.cho_factor(np.asarray(matrix, dtype=float))
        self.factor_flops = 0.0

    def solve(self, t, rhs):
        """``A^{-1} rhs`` (float64); ``t`` is ignored."""
        rhs = np.asarray(rhs, dtype=float)
        if self._lu is not None:
            return self._lu.solve(rhs)
        return la.cho_solve(self._dense, rhs)

    def solve_flops(self) -> float:
        """0: the owner charges its solves."""
        return 0.0


class ReusedSolver:
    """A cached solver handed out again: its factorisation costs nothing more.

    Parameters
    ----------
    solver : EffectiveSolver
        The cached solver; :meth:`solve` and :meth:`solve_flops` delegate to it.
    """

    factor_flops = 0.0

    def __init__(self, solver) -> None:
        self._solver = solver

    def solve(self, t, rhs):
        """``S(t)^{-1} rhs`` by the cached solver."""
        return self._solver.solve(t, rhs)

    def solve_flops(self) -> float:
        """Flops of one solve of the cached solver."""
        return self._solver.solve_flops()
