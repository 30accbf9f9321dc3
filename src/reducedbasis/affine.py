"""Second-order systems whose time dependence has a few scalar parameters.

An *affine* system is ``M u'' + K(t) u = p(t)`` with

    K(t) = K_c + sum_j k_j z_j(t) z_j(t)^T,   z_j(t) = R_j g_j(t),
    p(t) = P phi(t),

``K_c`` constant, ``R_j`` a fixed ``n x d`` block of ``R`` (``n x J d``),
``g_j(t)`` a ``d``-vector (for a truss: the unit direction of bar ``j``,
``d = 2``), ``k_j > 0`` and ``P`` a fixed ``n x L`` matrix with scalar
weights ``phi(t)``. Everything that changes in time is the ``J d + L``
numbers ``g(t), phi(t)``, so

* ``K(t) u`` costs one product with ``K_c`` plus ``O(J d)`` work on the few
  *active* DOF (the non-zero rows of ``R``);
* the effective matrix ``c_M M + c_K K(t)`` of an implicit step can keep its
  factorisation for the whole run: with the active DOF ordered last, only
  the small Schur complement on them changes (:class:`ActiveSetSolver`,
  exact block elimination, no cancellation);
* a Galerkin projection onto a basis ``Q`` (:meth:`AffineSystem.project`) is
  again affine, with ``m x m`` matrices ``Q^T M Q``, ``Q^T K_c Q`` and
  ``m``-vectors ``Q^T R``, ``Q^T P``, computed once (offline); each reduced
  evaluation then costs ``O(m^2 + m J d)``, independent of ``n``, and the
  implicit reduced step uses the Woodbury identity on a factorisation kept
  for the whole run (:class:`WoodburySolver`).

Arrays may be float64 or ``np.longdouble`` (extended precision, to measure
the round-off floor of float64 runs); sparse systems of extended precision
are solved with the float64 factorisation and iterative refinement of the
residual in extended precision (:class:`RefinedSolver`).
"""

from __future__ import annotations

from collections.abc import Callable
import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import flops
from .systems import SecondOrderSystem

__all__ = [
    "AffineSystem",
    "ActiveSetSolver",
    "WoodburySolver",
    "RefinedSolver",
    "BandedCholesky",
]


def _as_array(matrix, dtype):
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

    def _schur_at(self, t: float) -> np.ndarray:
        if self._cache_t is None or self._cache_t != t:
            self._cache_schur = self._schur + self._block(t)
            self._cache_t = t
        return self._cache_schur

    def solve(self, t: float, rhs: np.ndarray) -> np.ndarray:
        """``S(t)^{-1} rhs`` (float64 vector)."""
        rhs = np.asarray(rhs, dtype=float)
        out = np.empty(self.n)
        if self._inner is None:
            out[self.active] = np.linalg.solve(self._schur_at(t), rhs[self.active])
            return out
        y = self._inner.solve(rhs[self.inactive])
        x_a = np.linalg.solve(self._schur_at(t),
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


class AffineSystem:
    """``M u'' + K(t) u = p(t)`` with ``K(t) = K_c + sum_j k_j z_j z_j^T``,
    ``z_j = R_j g_j(t)``, and ``p(t) = P phi(t)``.

    Parameters
    ----------
    mass : sparse matrix or ndarray, shape (n, n)
        ``M`` (kg), symmetric positive definite.
    stiffness_constant : sparse matrix or ndarray, shape (n, n)
        ``K_c`` (N/m), symmetric positive semi-definite.
    stiffness_vectors : sparse matrix or ndarray, shape (n, J d)
        ``R`` (dimensionless); columns ``j d ... j d + d - 1`` are ``R_j``.
    stiffness_weights : array_like, shape (J,)
        ``k_j`` (N/m), > 0.
    directions : callable
        ``t -> g(t)``, shape (J, d) (dimensionless). Called with a scalar
        time, or with an array of ``n_t`` times (then returning
        ``(n_t, J, d)``; see :meth:`tabulate`); must accept the system's
        precision.
    load_vectors : sparse matrix or ndarray, shape (n, L)
        ``P`` (N per unit weight).
    load_weights : callable
        ``t -> phi(t)``, shape (L,) (or ``(n_t, L)`` for an array of times).
    u0, v0 : array_like, shape (n,), optional
        Initial state at ``t0`` (m, m/s); zero by default.
    t0 : float
        Initial time (s).
    dtype : numpy dtype
        ``np.float64`` (default) or ``np.longdouble``.
    directions_flops, load_weights_flops : float
        Flops of one evaluation of ``directions`` and ``load_weights`` (one time).

    Examples
    --------
    >>> import numpy as np
    >>> system = AffineSystem(np.eye(2), np.diag([1.0, 0.0]), np.eye(2), [2.0],
    ...                       lambda t: np.array([[np.cos(t), np.sin(t)]]),
    ...                       np.ones((2, 1)), lambda t: np.array([1.0]))
    >>> system.stiffness(0.0)
    array([[3., 0.],
           [0., 0.]])
    """

    def __init__(self, mass, stiffness_constant, stiffness_vectors, stiffness_weights,
                 directions: Callable, load_vectors, load_weights: Callable, u0=None, v0=None,
                 t0: float = 0.0, dtype=np.float64, directions_flops: float = 0.0,
                 load_weights_flops: float = 0.0) -> None:
        self.dtype = np.dtype(dtype)
        self.mass = _as_array(mass, self.dtype)
        n = self.mass.shape[0]
        if self.mass.ndim != 2 or self.mass.shape != (n, n):
            raise ValueError(f"mass must be square, got shape {self.mass.shape}")
        self.n = n
        self.sparse = sp.issparse(self.mass)
        self.stiffness_constant = _as_array(stiffness_constant, self.dtype)
        if self.stiffness_constant.shape != (n, n):
            raise ValueError(
                f"stiffness_constant must have shape ({n}, {n}), got {self.stiffness_constant.shape}"
            )
        weights = np.asarray(stiffness_weights, dtype=self.dtype).reshape(-1)
        if np.any(~np.isfinite(weights)) or np.any(weights <= 0):
            raise ValueError(f"stiffness_weights must be positive and finite, got {weights}")
        self.stiffness_weights = weights
        vectors = stiffness_vectors.toarray() if sp.issparse(stiffness_vectors) else stiffness_vectors
        vectors = np.asarray(vectors, dtype=self.dtype)
        if vectors.ndim != 2 or vectors.shape[0] != n or (weights.size and vectors.shape[1] % weights.size):
            raise ValueError(
                f"stiffness_vectors must have shape ({n}, J d) with J = {weights.size}, "
                f"got {vectors.shape}"
            )
        self.d = vectors.shape[1] // weights.size if weights.size else 0
        self.stiffness_vectors = vectors
        # The active DOF: rows of R with a non-zero entry (all rows for a dense basis).
        self.active = np.flatnonzero(np.any(vectors != 0, axis=1))
        self._vectors_active = np.ascontiguousarray(
            vectors[self.active].reshape(self.active.size, weights.size, self.d))
        self.directions = directions
        load = load_vectors.toarray() if sp.issparse(load_vectors) else load_vectors
        load = np.asarray(load, dtype=self.dtype)
        if load.ndim != 2 or load.shape[0] != n:
            raise ValueError(f"load_vectors must have shape ({n}, L), got {load.shape}")
        self.load_vectors = load
        self.load_weights = load_weights
        self.u0 = np.zeros(n, dtype=self.dtype) if u0 is None else np.asarray(u0, dtype=self.dtype)
        self.v0 = np.zeros(n, dtype=self.dtype) if v0 is None else np.asarray(v0, dtype=self.dtype)
        if self.u0.shape != (n,) or self.v0.shape != (n,):
            raise ValueError(f"u0 and v0 must have shape ({n},), got {self.u0.shape}, {self.v0.shape}")
        self.t0 = float(t0)
        self.directions_flops = float(directions_flops)
        self.load_weights_flops = float(load_weights_flops)
        n_a, j = self.active.size, weights.size
        self._z_flops = flops.dense_matvec(n_a * j, self.d)
        self.stiffness_apply_flops = (
            flops.matvec(self.stiffness_constant) + 2 * flops.dense_matvec(n_a, j) + flops.vector_op(j)
        )
        self.mass_apply_flops = flops.matvec(self.mass)
        self.load_flops = flops.dense_matvec(n, load.shape[1])
        #: Work once per new time point: ``Z(t)`` from ``g(t)`` (``g``, ``phi`` by :meth:`tabulate`).
        self.per_time_flops = self._z_flops
        # Shared by with_state copies: they hold the same matrices and functions.
        self._shared = {"solvers": {}, "mass_solver": None, "directions": {}, "load": {}}
        self._z_cache: tuple = (None, None)

    # ------------------------------------------------------------ structure
    @property
    def n_terms(self) -> int:
        """Number ``J`` of rank-one stiffness terms."""
        return int(self.stiffness_weights.size)

    def fresh(self) -> "AffineSystem":
        """A copy without cached factorisations or tables (for honest repeated timing)."""
        copy = self.with_state(self.u0, self.v0, self.t0)
        copy._shared = {"solvers": {}, "mass_solver": None, "directions": {}, "load": {}}
        return copy  # (no "pattern": rebuilt on first use)

    def with_state(self, u0, v0, t0: float) -> "AffineSystem":
        """The same equations from another state at ``t0`` (factorisations shared)."""
        copy = object.__new__(AffineSystem)
        copy.__dict__.update(self.__dict__)
        copy.u0 = np.array(u0, dtype=self.dtype)
        copy.v0 = np.array(v0, dtype=self.dtype)
        if copy.u0.shape != (self.n,) or copy.v0.shape != (self.n,):
            raise ValueError(f"u0 and v0 must have shape ({self.n},), got {copy.u0.shape}, {copy.v0.shape}")
        copy.t0 = float(t0)
        copy._z_cache = (None, None)
        return copy

    # ------------------------------------------------------- time functions
    def tabulate(self, times) -> float:
        """Evaluate ``g`` and ``phi`` at all ``times`` at once (vectorised).

        Later evaluations at exactly these time values are table look-ups.
        Integrators call this with their step times before stepping.

        Returns
        -------
        float
            Flops charged (the scalar functions at every time).
        """
        times = list(times)
        if not times:
            return 0.0
        array = np.array(times, dtype=self.dtype)
        directions = self._shared["directions"]
        loads = self._shared["load"]
        try:
            g = np.asarray(self.directions(array), dtype=self.dtype)
            phi = np.asarray(self.load_weights(array), dtype=self.dtype)
            vectorised = (g.shape == (len(times), self.n_terms, self.d)
                          and phi.shape == (len(times), self.load_vectors.shape[1]))
        except (TypeError, ValueError):
            vectorised = False
        if vectorised:
            directions.update(zip(times, g))
            loads.update(zip(times, phi))
        return len(times) * (self.directions_flops + self.load_weights_flops)

    def _g(self, t) -> np.ndarray:
        table = self._shared["directions"]
        value = table.get(t)
        if value is None:
            value = np.asarray(self.directions(t), dtype=self.dtype)
        return value

    def _phi(self, t) -> np.ndarray:
        value = self._shared["load"].get(t)
        if value is None:
            value = np.asarray(self.load_weights(t), dtype=self.dtype)
        return value

    def _z(self, t) -> np.ndarray:
        """``Z(t)`` on the active DOF, ``(|A|, J)``: column j is ``R_j g_j(t)``."""
        cached_t, z = self._z_cache
        if cached_t is None or cached_t != t:
            g = self._g(t)
            z = np.einsum("ajc,jc->aj", self._vectors_active, g)
            self._z_cache = (t, z)
        return z

    def _active_block(self, t) -> np.ndarray:
        """``sum_j k_j (R_j g_j)(R_j g_j)^T`` restricted to the active DOF."""
        z = self._z(t)
        return (z * self.stiffness_weights) @ z.T

    # ----------------------------------------------------------- evaluation
    def stiffness(self, t) -> sp.csr_matrix | np.ndarray:
        """``K(t)`` (N/m): sparse CSR for a sparse system, else dense."""
        block = self._active_block(t)
        if self.sparse:
            # A fixed pattern (K_c's plus the active block), built once: each
            # evaluation copies K_c's values and adds the |A| x |A| block.
            if "pattern" not in self._shared:
                rows = np.repeat(self.active, self.active.size)
                cols = np.tile(self.active, self.active.size)
                marker = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(self.n, self.n))
                base = (abs(self.stiffness_constant).astype(float) + marker).tocsr()
                base.sort_indices()
                pattern = sp.csr_matrix((np.zeros(base.nnz, dtype=self.dtype), base.indices, base.indptr),
                                        shape=(self.n, self.n))
                constant = sp.csr_matrix(self.stiffness_constant)
                constant.sum_duplicates()
                coo = constant.tocoo()
                data = np.zeros(base.nnz, dtype=self.dtype)
                data[_positions(base, coo.row, coo.col)] = coo.data
                self._shared["pattern"] = (pattern.indices, pattern.indptr, data,
                                           _positions(base, rows, cols))
            indices, indptr, data, positions = self._shared["pattern"]
            values = data.copy()
            values[positions] += block.ravel()
            return sp.csr_matrix((values, indices, indptr), shape=(self.n, self.n))
        out = np.array(self.stiffness_constant)
        out[np.ix_(self.active, self.active)] += block
        return out

    def stiffness_apply(self, t, u: np.ndarray) -> np.ndarray:
        """``K(t) u`` for a vector ``u``, without assembling ``K(t)``:
        ``K_c u + Z (k * (Z^T u))`` on the active DOF."""
        out = self.stiffness_constant @ u
        if self.n_terms:
            z = self._z(t)
            if self.sparse:
                out[self.active] += z @ (self.stiffness_weights * (u[self.active] @ z))
            else:
                out += z @ (self.stiffness_weights * (u @ z))
        return out

    def mass_apply(self, x: np.ndarray) -> np.ndarray:
        """``M x``."""
        return self.mass @ x

    def load(self, t) -> np.ndarray:
        """``p(t) = P phi(t)`` (N)."""
        return self.load_vectors @ self._phi(t)

    # --------------------------------------------------------------- solves
    def mass_solve(self, rhs: np.ndarray) -> np.ndarray:
        """``M^{-1} rhs`` (factorised on first use; refined for extended precision)."""
        solver = self._shared["mass_solver"]
        if solver is None:
            solver = _ConstantSolver(self.mass)
            if self.dtype != np.float64:
                solver = RefinedSolver(solver, lambda t, x: self.mass @ x, self.dtype,
                                       self.mass_apply_flops)
            self._shared["mass_solver"] = solver
        return solver.solve(self.t0, rhs)

    def mass_solve_flops(self) -> float:
        """Flops of one :meth:`mass_solve`."""
        if self.sparse:
            return flops.banded_solve(self.n, flops.half_bandwidth(self.mass))
        return flops.dense_solve(self.n)

    def effective_solver(self, c_mass: float, c_stiffness: float):
        """A solver of ``(c_mass M + c_stiffness K(t)) x = r``, kept for the whole run.

        Sparse systems: :class:`ActiveSetSolver` (exact block elimination with
        the active DOF last). Dense (reduced) systems: :class:`WoodburySolver`.
        Extended precision: the float64 solver with iterative refinement
        (:class:`RefinedSolver`). Solvers are cached per ``(c_mass,
        c_stiffness)`` and shared by :meth:`with_state` copies; the first
        request carries the factorisation flops (``factor_flops``), later
        ones none.
        """
        key = (float(c_mass), float(c_stiffness))
        cache = self._shared["solvers"]
        if key in cache:
            return _Reused(cache[key])
        c_mass, c_stiffness = key
        constant = c_mass * self.mass + c_stiffness * self.stiffness_constant
        weights = c_stiffness * np.asarray(self.stiffness_weights, dtype=float)
        if self.sparse:
            block_flops = self._z_flops + flops.dense_matmat(self.active.size, self.n_terms,
                                                             self.active.size)
            inner = ActiveSetSolver(
                sp.csr_matrix(constant, dtype=float), self.active,
                lambda t: c_stiffness * np.asarray(self._active_block(t), dtype=float),
                block_flops=block_flops,
            )
        else:
            inner = WoodburySolver(np.asarray(constant, dtype=float), weights,
                                   lambda t: np.asarray(self._z(t), dtype=float))
        if self.dtype != np.float64:
            def apply(t, x):
                return c_mass * (self.mass @ x) + c_stiffness * self.stiffness_apply(t, x)

            apply_flops = self.mass_apply_flops + self.stiffness_apply_flops + flops.vector_op(self.n, 2)
            inner = RefinedSolver(inner, apply, self.dtype, apply_flops)
        cache[key] = inner
        return inner

    # ----------------------------------------------------------- projection
    def project(self, basis, u0=None, v0=None, t0: float | None = None) -> tuple["AffineSystem", float]:
        """Galerkin projection (standard form, Eq. 5) onto an orthonormal ``basis``.

        Parameters
        ----------
        basis : ndarray, shape (n, m)
            Euclidean-orthonormal ``Q`` (e.g. from
            :func:`reducedbasis.projection.orthonormalize`).
        u0, v0 : array_like, shape (n,), optional
            State to transfer by ``c = Q^T u`` (Eq. 6); the system's by default.
        t0 : float, optional
            Start time of the reduced system (s); the system's by default.

        Returns
        -------
        (AffineSystem, float)
            The dense ``m``-dimensional affine system -- ``Q^T M Q``,
            ``Q^T K_c Q``, ``Q^T R``, the same ``k``, ``Q^T P`` and the same
            scalar functions ``g(t)``, ``phi(t)`` -- and the flops spent
            (the offline cost: ``O(nnz m + n m^2)``).
        """
        q = np.asarray(basis, dtype=float)
        if q.ndim != 2 or q.shape[0] != self.n or not 1 <= q.shape[1] <= self.n:
            raise ValueError(f"basis must have shape ({self.n}, m), 1 <= m <= n, got {q.shape}")
        m = q.shape[1]
        mass = _as_array(self.mass, np.float64)
        stiffness = _as_array(self.stiffness_constant, np.float64)
        reduced_mass = q.T @ (mass @ q)
        reduced_stiffness = q.T @ (stiffness @ q)
        reduced_mass = 0.5 * (reduced_mass + reduced_mass.T)
        reduced_stiffness = 0.5 * (reduced_stiffness + reduced_stiffness.T)
        active = self._vectors_active.reshape(self.active.size, -1).astype(float)
        vectors = q[self.active].T @ active
        load = q.T @ np.asarray(self.load_vectors, dtype=float)
        c0 = q.T @ np.asarray(self.u0 if u0 is None else u0, dtype=float)
        c_dot0 = q.T @ np.asarray(self.v0 if v0 is None else v0, dtype=float)
        cost = (flops.matvec(mass, m) + flops.matvec(stiffness, m) + 2 * flops.dense_matmat(m, self.n, m)
                + flops.dense_matmat(m, self.active.size, active.shape[1])
                + flops.dense_matmat(m, self.n, self.load_vectors.shape[1])
                + 2 * flops.dense_matvec(m, self.n))
        reduced = AffineSystem(
            reduced_mass, reduced_stiffness, vectors, np.asarray(self.stiffness_weights, dtype=float),
            self.directions, load, self.load_weights, u0=c0, v0=c_dot0,
            t0=self.t0 if t0 is None else t0, directions_flops=self.directions_flops,
            load_weights_flops=self.load_weights_flops,
        )
        return reduced, cost

    def second_order_system(self) -> SecondOrderSystem:
        """The same equations as a (float64) :class:`~reducedbasis.systems.SecondOrderSystem`."""
        def stiffness(t):
            return _as_array(self.stiffness(t), np.float64)

        def load(t):
            return np.asarray(self.load(t), dtype=float)

        return SecondOrderSystem(_as_array(self.mass, np.float64), stiffness, load,
                                 u0=np.asarray(self.u0, dtype=float), v0=np.asarray(self.v0, dtype=float),
                                 t0=self.t0)

    def __repr__(self) -> str:
        kind = "sparse" if self.sparse else "dense"
        return (f"AffineSystem(n={self.n}, {kind}, J={self.n_terms}, active={self.active.size}, "
                f"L={self.load_vectors.shape[1]}, dtype={self.dtype.name})")


def _positions(matrix: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Indices into ``matrix.data`` (sorted CSR) of the entries ``(rows, cols)``."""
    n = np.int64(matrix.shape[1])
    stored = np.repeat(np.arange(matrix.shape[0], dtype=np.int64), np.diff(matrix.indptr)) * n + matrix.indices
    return np.searchsorted(stored, np.asarray(rows, dtype=np.int64) * n + np.asarray(cols, dtype=np.int64))


class _Reused:
    """A cached solver handed out again: its factorisation costs nothing more."""

    factor_flops = 0.0

    def __init__(self, solver) -> None:
        self._solver = solver

    def solve(self, t, rhs):
        return self._solver.solve(t, rhs)

    def solve_flops(self) -> float:
        return self._solver.solve_flops()


class _ConstantSolver:
    """Factorisation of a constant matrix with the ``solve(t, rhs)`` interface."""

    def __init__(self, matrix) -> None:
        if sp.issparse(matrix):
            self._lu = spla.splu(sp.csc_matrix(matrix, dtype=float))
            self._dense = None
        else:
            self._lu = None
            self._dense = la.cho_factor(np.asarray(matrix, dtype=float))
        self.factor_flops = 0.0

    def solve(self, t, rhs):
        rhs = np.asarray(rhs, dtype=float)
        if self._lu is not None:
            return self._lu.solve(rhs)
        return la.cho_solve(self._dense, rhs)

    def solve_flops(self) -> float:
        return 0.0
