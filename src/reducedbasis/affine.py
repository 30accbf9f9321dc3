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
  the small Schur complement on them changes
  (:class:`~reducedbasis.linalg.ActiveSetSolver`, exact block elimination,
  no cancellation);
* a Galerkin projection onto a basis ``Q``
  (:func:`reducedbasis.projection.project`) is again affine, with ``m x m``
  matrices ``Q^T M Q``, ``Q^T K_c Q`` and ``m``-vectors ``Q^T R``, ``Q^T P``,
  computed once (offline); each reduced evaluation then costs
  ``O(m^2 + m J d)``, independent of ``n``, and the implicit reduced step
  uses the Woodbury identity on a factorisation kept for the whole run
  (:class:`~reducedbasis.linalg.WoodburySolver`).

:class:`AffineSystem` implements the operator interface
:class:`~reducedbasis.interface.StructuralSystem` of the fixed-step
integrators; its solvers live in :mod:`reducedbasis.linalg`.

Arrays may be float64 or ``np.longdouble`` (extended precision, to measure
the round-off floor of float64 runs); sparse systems of extended precision
are solved with the float64 factorisation and iterative refinement of the
residual in extended precision (:class:`~reducedbasis.linalg.RefinedSolver`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from . import flops
from .affine_terms import active_pattern
from .linalg import ActiveSetSolver, ConstantSolver, RefinedSolver, ReusedSolver, WoodburySolver
from .systems import SecondOrderSystem

__all__ = ["AffineSystem"]


def _as_array(matrix, dtype):
    if sp.issparse(matrix):
        return sp.csr_matrix(matrix, dtype=dtype)
    return np.asarray(matrix, dtype=dtype)


class AffineSystem:
    """An affine second-order system ``M u'' + K(t) u = p(t)``, undamped.

    ``K(t) = K_c + sum_j k_j z_j z_j^T`` with ``z_j = R_j g_j(t)``, and ``p(t) = P phi(t)``.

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

    Attributes
    ----------
    n : int
        Number of degrees of freedom.
    sparse : bool
        Whether ``M`` is stored sparse (an unreduced system).
    active : ndarray of int
        The active DOF: rows of ``R`` with a non-zero entry.
    stiffness_apply_flops, mass_apply_flops, load_flops : float
        Flops of one :meth:`stiffness_apply`, :meth:`mass_apply`, :meth:`load`.
    per_time_flops : float
        Flops once per new time point (``Z(t)`` from ``g(t)``).

    Notes
    -----
    Implements :class:`~reducedbasis.interface.StructuralSystem`, so
    :func:`~reducedbasis.fixed_step.newmark` and
    :func:`~reducedbasis.fixed_step.generalized_alpha` accept it;
    :func:`reducedbasis.projection.project` projects it (standard form) onto
    a reduced, dense ``AffineSystem``.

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

    def with_state(self, u0, v0, t0: float | None = None) -> "AffineSystem":
        """The same equations from another state ``u0`` (m), ``v0`` (m/s) at ``t0`` (s).

        ``t0`` defaults to the system's; factorisations and tables are shared.
        """
        copy = object.__new__(AffineSystem)
        copy.__dict__.update(self.__dict__)
        copy.u0 = np.array(u0, dtype=self.dtype)
        copy.v0 = np.array(v0, dtype=self.dtype)
        if copy.u0.shape != (self.n,) or copy.v0.shape != (self.n,):
            raise ValueError(f"u0 and v0 must have shape ({self.n},), got {copy.u0.shape}, {copy.v0.shape}")
        copy.t0 = self.t0 if t0 is None else float(t0)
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
        vectorised = self._vectorised(np.array(times, dtype=self.dtype))
        if vectorised is not None:
            self._shared["directions"].update(zip(times, vectorised[0]))
            self._shared["load"].update(zip(times, vectorised[1]))
        return len(times) * (self.directions_flops + self.load_weights_flops)

    def time_functions(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g(t)`` (n_t, J, d) and ``phi(t)`` (n_t, L) at every time: one call each where the functions allow."""
        times = np.asarray(times, dtype=self.dtype)
        vectorised = self._vectorised(times)
        if vectorised is not None:
            return vectorised
        g = np.array([self._g(t) for t in times], dtype=self.dtype).reshape(times.size, self.n_terms, self.d)
        phi = np.array([self._phi(t) for t in times], dtype=self.dtype).reshape(times.size, -1)
        return g, phi

    def _vectorised(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """``g``, ``phi`` by one call each on the array ``times``, or None if the functions do not take arrays."""
        try:
            g = np.asarray(self.directions(times), dtype=self.dtype)
            phi = np.asarray(self.load_weights(times), dtype=self.dtype)
        except (TypeError, ValueError):
            return None
        if g.shape == (times.size, self.n_terms, self.d) and phi.shape == (times.size, self.load_vectors.shape[1]):
            return g, phi
        return None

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
                self._shared["pattern"] = active_pattern(self.stiffness_constant, self.active, self.dtype)
            indices, indptr, data, positions = self._shared["pattern"]
            values = data.copy()
            values[positions] += block.ravel()
            return sp.csr_matrix((values, indices, indptr), shape=(self.n, self.n))
        out = np.array(self.stiffness_constant)
        out[np.ix_(self.active, self.active)] += block
        return out

    def stiffness_apply(self, t, u: np.ndarray) -> np.ndarray:
        """``K(t) u`` (N) for a displacement ``u`` (m) at ``t`` (s), without assembling ``K(t)``.

        Computed as ``K_c u + Z (k * (Z^T u))`` on the active DOF.
        """
        out = self.stiffness_constant @ u
        if self.n_terms:
            z = self._z(t)
            if self.sparse:
                out[self.active] += z @ (self.stiffness_weights * (u[self.active] @ z))
            else:
                out += z @ (self.stiffness_weights * (u @ z))
        return out

    def mass_apply(self, x: np.ndarray) -> np.ndarray:
        """``M x`` (N) for an acceleration ``x`` (m/s^2)."""
        return self.mass @ x

    #: Undamped (``C = 0``): :meth:`damping_apply` is zero and costs nothing.
    damped = False
    damping_apply_flops = 0.0

    def damping_apply(self, v: np.ndarray) -> np.ndarray:
        """``C v = 0`` (N): the system is undamped."""
        return np.zeros_like(v)

    def load(self, t) -> np.ndarray:
        """``p(t) = P phi(t)`` (N)."""
        return self.load_vectors @ self._phi(t)

    # --------------------------------------------------------------- solves
    def mass_solve(self, rhs: np.ndarray) -> np.ndarray:
        """``M^{-1} rhs`` (m/s^2) for a force ``rhs`` (N).

        ``M`` is factorised on first use; the solve is refined for extended precision.
        """
        solver = self._shared["mass_solver"]
        if solver is None:
            solver = ConstantSolver(self.mass)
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

    def effective_solver(self, c_mass: float, c_stiffness: float, c_damping: float = 0.0):
        """A solver of ``(c_mass M + c_stiffness K(t)) x = r``, kept for the whole run.

        Parameters
        ----------
        c_mass : float
            Weight of ``M`` (dimensionless).
        c_stiffness : float
            Weight of ``K`` (s^2).
        c_damping : float
            Weight of ``C`` (s); without effect, since ``C = 0``.

        Returns
        -------
        EffectiveSolver
            Sparse systems: :class:`~reducedbasis.linalg.ActiveSetSolver`
            (exact block elimination with the active DOF last). Dense
            (reduced) systems: :class:`~reducedbasis.linalg.WoodburySolver`.
            Extended precision: the float64 solver with iterative refinement
            (:class:`~reducedbasis.linalg.RefinedSolver`). Solvers are cached
            per ``(c_mass, c_stiffness)`` and shared by :meth:`with_state`
            copies; the first request carries the factorisation flops
            (``factor_flops``), later ones none
            (:class:`~reducedbasis.linalg.ReusedSolver`).
        """
        key = (float(c_mass), float(c_stiffness))
        cache = self._shared["solvers"]
        if key in cache:
            return ReusedSolver(cache[key])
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
    def _project(self, basis, u0=None, v0=None, t0: float | None = None) -> tuple["AffineSystem", float]:
        """Galerkin projection (standard form, Eq. 5) onto an orthonormal ``basis``.

        The affine branch of :func:`reducedbasis.projection.project`, which
        checks the arguments and orthonormalises the basis; call that.

        Parameters
        ----------
        basis : ndarray, shape (n, m)
            Euclidean-orthonormal ``Q``.
        u0, v0 : array_like, shape (n,), optional
            State (m, m/s) to transfer by ``c = Q^T u`` (Eq. 6); the system's by default.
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
