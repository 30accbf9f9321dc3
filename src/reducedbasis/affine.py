"""Second-order systems whose time dependence has a few scalar parameters.

An *affine* system is ``M u'' + K(t) u = p(t)`` with the symmetric affine
terms of :mod:`reducedbasis.affine_terms` (the package's one representation
of them, :class:`~reducedbasis.affine_terms.AffineStiffness` and
:class:`~reducedbasis.affine_terms.AffineLoad`):

    K(t) = K_c + sum_j k_j z_j(t) z_j(t)^T,   z_j(t) = R_j g_j(t),
    p(t) = P phi(t),

``K_c`` constant, ``R_j`` a fixed ``n x d`` block of ``R`` (``n x J d``; the
terms' ``A = B = R``), ``g_j(t)`` a ``d``-vector (for a truss: the unit
direction of bar ``j``, ``d = 2``), ``k_j > 0`` and ``P`` a fixed ``n x L``
matrix with scalar weights ``phi(t)``. Everything that changes in time is
the ``J d + L`` numbers ``g(t), phi(t)``, so

* ``K(t) u`` costs one product with ``K_c`` plus ``O(J d)`` work on the few
  *active* DOF (the non-zero rows of ``R``);
* the effective matrix ``c_M M + c_K K(t)`` of an implicit step can keep its
  factorisation for the whole run: with the active DOF ordered last, only
  the small Schur complement on them changes
  (:class:`~reducedbasis.linalg.ActiveSetSolver`, exact block elimination,
  no cancellation);
* a Galerkin projection onto a basis ``Q``
  (:func:`reducedbasis.projection.project`, which projects the terms as for
  any system holding them) is again affine, with ``m x m``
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

import numpy as np
import scipy.sparse as sp

from . import flops
from .affine_terms import AffineLoad, AffineStiffness
from .linalg import ActiveSetSolver, ConstantSolver, RefinedSolver, ReusedSolver, WoodburySolver, as_precision
from .systems import SecondOrderSystem

__all__ = ["AffineSystem"]


class AffineSystem:
    """An affine second-order system ``M u'' + K(t) u = p(t)``, undamped, kept factorised.

    ``K(t) = K_c + sum_j k_j z_j z_j^T`` with ``z_j = R_j g_j(t)``, and ``p(t) = P phi(t)``.

    Parameters
    ----------
    mass : sparse matrix or ndarray, shape (n, n)
        ``M`` (kg), symmetric positive definite.
    stiffness : AffineStiffness
        ``K(t)`` (N/m): symmetric terms (no ``right_vectors``) with weights
        ``k_j > 0``. Its ``directions`` are called with a scalar time, and
        ``directions_many`` (if given) with an array of times
        (:meth:`tabulate`), in the terms' precision.
    load : AffineLoad
        ``p(t)`` (N), of the same precision; ``weights_many`` as ``directions_many``.
    u0, v0 : array_like, shape (n,), optional
        Initial state at ``t0`` (m, m/s); zero by default.
    t0 : float
        Initial time (s).

    Attributes
    ----------
    n : int
        Number of degrees of freedom.
    dtype : numpy dtype
        The terms' precision: ``np.float64`` or ``np.longdouble``.
    affine_stiffness, affine_load : AffineStiffness, AffineLoad
        The terms, as a :class:`~reducedbasis.systems.SecondOrderSystem` holds them.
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
    >>> stiffness = AffineStiffness(np.diag([1.0, 0.0]), np.eye(2), [2.0],
    ...                             lambda t: np.array([[np.cos(t), np.sin(t)]]))
    >>> system = AffineSystem(np.eye(2), stiffness, AffineLoad(np.ones((2, 1)), lambda t: np.array([1.0])))
    >>> system.stiffness(0.0)
    array([[3., 0.],
           [0., 0.]])
    """

    #: The projections :func:`~reducedbasis.projection.project` makes of it: the
    #: mass-normalised one is not symmetric, and the solvers need ``K(t)`` symmetric.
    forms = ("standard",)
    #: How the operator interface treats ``K(t)``: by its affine terms, with one
    #: factorisation for a run (:mod:`reducedbasis.step_maps` steps such systems).
    stepping = "affine"

    def __init__(self, mass, stiffness: AffineStiffness, load: AffineLoad, u0=None, v0=None,
                 t0: float = 0.0) -> None:
        if not isinstance(stiffness, AffineStiffness) or not isinstance(load, AffineLoad):
            raise ValueError(f"stiffness and load must be AffineStiffness and AffineLoad, got "
                             f"{type(stiffness).__name__} and {type(load).__name__}")
        self.dtype = stiffness.dtype
        if load.dtype != self.dtype:
            raise ValueError(f"load must have the stiffness's precision {self.dtype}, got {load.dtype}")
        self.mass = as_precision(mass, self.dtype)
        n = self.mass.shape[0]
        if self.mass.ndim != 2 or self.mass.shape != (n, n):
            raise ValueError(f"mass must be square, got shape {self.mass.shape}")
        self.n = n
        self.sparse = sp.issparse(self.mass)
        if stiffness.n != n or load.n != n:
            raise ValueError(f"stiffness and load must have n = {n} rows, got {stiffness.n} and {load.n}")
        weights = stiffness.weights
        if np.any(weights <= 0):
            raise ValueError(f"stiffness weights must be positive, got {weights}")
        if stiffness.right_active is not stiffness.left_active:
            raise ValueError("stiffness must be symmetric (no right_vectors): the solvers need K(t) symmetric")
        if stiffness.matrix_terms is not None:
            raise ValueError(f"stiffness must have rank-one terms only (its factorisation is updated on few "
                             f"active DOF), got {stiffness.matrix_terms!r}; use a SecondOrderSystem")
        self.affine_stiffness, self.affine_load = stiffness, load
        self.active = stiffness.active
        self.u0 = np.zeros(n, dtype=self.dtype) if u0 is None else np.asarray(u0, dtype=self.dtype)
        self.v0 = np.zeros(n, dtype=self.dtype) if v0 is None else np.asarray(v0, dtype=self.dtype)
        if self.u0.shape != (n,) or self.v0.shape != (n,):
            raise ValueError(f"u0 and v0 must have shape ({n},), got {self.u0.shape}, {self.v0.shape}")
        self.t0 = float(t0)
        n_a, j, d = self.active.size, stiffness.n_terms, stiffness.d
        self._z_flops = flops.dense_matvec(n_a * j, d)
        self.stiffness_apply_flops = (
            flops.matvec(stiffness.constant) + 2 * flops.dense_matvec(n_a, j) + flops.vector_op(j)
        )
        self.mass_apply_flops = flops.matvec(self.mass)
        self.load_flops = load.evaluate_flops
        #: Work once per new time point: ``Z(t)`` from ``g(t)`` (``g``, ``phi`` by :meth:`tabulate`).
        self.per_time_flops = self._z_flops
        # Shared by with_state copies: they hold the same matrices and functions.
        self._shared = {"solvers": {}, "mass_solver": None, "directions": {}, "load": {}}
        self._z_cache: tuple = (None, None)

    # ------------------------------------------------------------ structure
    @property
    def n_terms(self) -> int:
        """Number ``J`` of rank-one stiffness terms."""
        return self.affine_stiffness.n_terms

    def fresh(self) -> "AffineSystem":
        """A copy without cached factorisations or tables (for honest repeated timing)."""
        copy = self.with_state(self.u0, self.v0, self.t0)
        copy._shared = {"solvers": {}, "mass_solver": None, "directions": {}, "load": {}}
        copy.affine_stiffness = self.affine_stiffness.astype(self.dtype)  # K(t)'s pattern rebuilt on first use
        return copy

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
        return len(times) * (self.affine_stiffness.directions_flops + self.affine_load.weights_flops)

    def time_functions(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g(t)`` (n_t, J, d) and ``phi(t)`` (n_t, L) at every time: one call each where the functions allow."""
        times = np.asarray(times, dtype=self.dtype)
        vectorised = self._vectorised(times)
        if vectorised is not None:
            return vectorised
        shape = (times.size, self.n_terms, self.affine_stiffness.d)
        g = np.array([self._g(t) for t in times], dtype=self.dtype).reshape(shape)
        phi = np.array([self._phi(t) for t in times], dtype=self.dtype).reshape(times.size, -1)
        return g, phi

    def _vectorised(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """``g``, ``phi`` by one call each on the array ``times``, or None if the functions do not take arrays."""
        stiffness, load = self.affine_stiffness, self.affine_load
        try:
            g = np.asarray((stiffness.directions_many or stiffness.directions)(times), dtype=self.dtype)
            phi = np.asarray((load.weights_many or load.weights)(times), dtype=self.dtype)
        except (TypeError, ValueError):
            return None
        if g.shape == (times.size, self.n_terms, stiffness.d) and phi.shape == (times.size, load.vectors.shape[1]):
            return g, phi
        return None

    def _g(self, t) -> np.ndarray:
        table = self._shared["directions"]
        value = table.get(t)
        if value is None:
            value = np.asarray(self.affine_stiffness.directions(t), dtype=self.dtype)
        return value

    def _phi(self, t) -> np.ndarray:
        value = self._shared["load"].get(t)
        if value is None:
            value = np.asarray(self.affine_load.weights(t), dtype=self.dtype)
        return value

    def _z(self, t) -> np.ndarray:
        """``Z(t)`` on the active DOF, ``(|A|, J)``: column j is ``R_j g_j(t)``."""
        cached_t, z = self._z_cache
        if cached_t is None or cached_t != t:
            z, _ = self.affine_stiffness.rank_one_vectors(self._g(t))
            self._z_cache = (t, z)
        return z

    def _active_block(self, t) -> np.ndarray:
        """``sum_j k_j (R_j g_j)(R_j g_j)^T`` restricted to the active DOF."""
        z = self._z(t)
        return (z * self.affine_stiffness.weights) @ z.T

    # ----------------------------------------------------------- evaluation
    def stiffness(self, t) -> sp.csr_matrix | np.ndarray:
        """``K(t)`` (N/m): sparse CSR for a sparse system, else dense (the terms' at the tabulated ``g(t)``)."""
        return self.affine_stiffness.matrix_at(self._g(t))

    def stiffness_apply(self, t, u: np.ndarray) -> np.ndarray:
        """``K(t) u`` (N) for a displacement ``u`` (m) at ``t`` (s), without assembling ``K(t)``.

        Computed as ``K_c u + Z (k * (Z^T u))`` on the active DOF.
        """
        weights = self.affine_stiffness.weights
        out = self.affine_stiffness.constant @ u
        if self.n_terms:
            z = self._z(t)
            if self.sparse:
                out[self.active] += z @ (weights * (u[self.active] @ z))
            else:
                out += z @ (weights * (u @ z))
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
        return self.affine_load.vectors @ self._phi(t)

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
        constant = c_mass * self.mass + c_stiffness * self.affine_stiffness.constant
        weights = c_stiffness * np.asarray(self.affine_stiffness.weights, dtype=float)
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
    def with_operators(self, mass, stiffness: AffineStiffness, load: AffineLoad, *, u0, v0, t0: float,
                       damping=None) -> "AffineSystem":
        """An ``AffineSystem`` of other operators (a projection's, :func:`~reducedbasis.projection.project`).

        ``damping`` must be None: the system is undamped.
        """
        if damping is not None:
            raise ValueError("damping must be None for an AffineSystem (it is undamped)")
        return AffineSystem(mass, stiffness, load, u0=u0, v0=v0, t0=t0)

    def second_order_system(self) -> SecondOrderSystem:
        """The same equations as a (float64) :class:`~reducedbasis.systems.SecondOrderSystem`."""
        def stiffness(t):
            return as_precision(self.stiffness(t), np.float64)

        def load(t):
            return np.asarray(self.load(t), dtype=float)

        return SecondOrderSystem(as_precision(self.mass, np.float64), stiffness, load,
                                 u0=np.asarray(self.u0, dtype=float), v0=np.asarray(self.v0, dtype=float),
                                 t0=self.t0)

    def __repr__(self) -> str:
        kind = "sparse" if self.sparse else "dense"
        return (f"AffineSystem(n={self.n}, {kind}, J={self.n_terms}, active={self.active.size}, "
                f"L={self.affine_load.vectors.shape[1]}, dtype={self.dtype.name})")
