"""Linear second-order systems ``M u'' + C u' + K(t) u = p(t)``.

The paper's unreduced system (Eq. 3) and every reduced system derived from it
are instances of :class:`SecondOrderSystem`: a constant symmetric positive
definite mass matrix, an optional constant damping matrix (the paper's
systems are undamped: ``C = 0``), a stiffness that is constant or a function
of time, a load that is zero, constant or a function of time, and the initial state
``u(t0) = u0``, ``u'(t0) = v0``. It implements the operator interface
:class:`~reducedbasis.interface.StructuralSystem` of the fixed-step
integrators.
"""

from __future__ import annotations

import copy as copy_module
from collections.abc import Callable
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse as sp

from . import flops
from .affine_terms import AffineAcceleration, AffineLoad, AffineStiffness
from .linalg import Factorization, RefactorisingSolver, ReusedSolver, factorize, is_positive_definite, symmetry_defect
from .tolerances import SYMMETRY_TOL

__all__ = ["SecondOrderSystem", "as_vector", "PREMULTIPLIED_MAX_N"]

Matrix = Any  # ndarray or scipy.sparse matrix

#: Sparse systems with affine terms up to this order apply ``M^{-1}`` to the
#: pieces once (:class:`~reducedbasis.affine_terms.AffineAcceleration`); dense
#: systems always do. Beyond it an n x n dense ``M^{-1} K_c`` would cost more than
#: the sparse product and solve it replaces.
PREMULTIPLIED_MAX_N = 64


def as_vector(value, n: int, name: str) -> np.ndarray:
    """Return ``value`` as a finite float64 vector of length ``n``.

    Raises
    ------
    ValueError
        Naming ``name`` if the shape is wrong or a value is not finite.
    """
    array = np.asarray(value, dtype=float)
    if array.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array}")
    return array


def _check_matrix(value, n: int | None, name: str) -> Matrix:
    if sp.issparse(value):
        matrix = sp.csr_matrix(value, dtype=float)
        data = matrix.data
    else:
        matrix = np.asarray(value, dtype=float)
        data = matrix
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {matrix.shape}")
    if n is not None and matrix.shape[0] != n:
        raise ValueError(f"{name} must have shape ({n}, {n}), got {matrix.shape}")
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{name} must be finite")
    return matrix


def _factorize_spd(mass: Matrix) -> Factorization:
    """Factorise ``mass``, raising ``ValueError`` unless it is SPD."""
    if symmetry_defect(mass) > SYMMETRY_TOL:
        raise ValueError(
            f"mass must be symmetric, relative asymmetry {symmetry_defect(mass):.3e}"
        )
    diagonal = mass.diagonal()
    if np.any(diagonal <= 0):
        raise ValueError("mass must be positive definite (a diagonal entry is <= 0)")
    if sp.issparse(mass):
        if not is_positive_definite(mass):
            raise ValueError("mass must be positive definite")
        return factorize(mass)
    try:
        return factorize(mass, spd=True)
    except np.linalg.LinAlgError as error:
        raise ValueError("mass must be positive definite") from error


class SecondOrderSystem:
    """``M u'' + C u' + K(t) u = p(t)``, ``u(t0) = u0``, ``u'(t0) = v0``.

    Parameters
    ----------
    mass : ndarray or scipy.sparse matrix, shape (n, n)
        Constant mass matrix ``M``, symmetric positive definite (kg).
    stiffness : matrix or callable
        ``K`` (N/m), either a constant (n, n) matrix, dense or sparse, a
        function ``t -> K(t)`` returning one, or an
        :class:`~reducedbasis.affine_terms.AffineStiffness` (then ``K(t) u``
        is applied without assembling ``K(t)``, a projection is affine again
        and the derivatives are the terms' own unless ``stiffness_derivative``
        is given).
    load : None, array_like or callable, optional
        ``p`` (N): ``None`` for free vibration, a constant (n,) vector, a
        function ``t -> p(t)``, or an
        :class:`~reducedbasis.affine_terms.AffineLoad` (its derivatives as
        for the stiffness).
    u0, v0 : array_like, shape (n,), optional
        Initial displacement (m) and velocity (m/s); zero by default.
    t0 : float, optional
        Initial time (s).
    load_derivative : callable, optional
        ``(t, j) -> d^j p / dt^j (t)``, exact (analytic) derivatives of the
        load. Needed by path derivatives when the load is a function of time.
    stiffness_derivative : callable, optional
        ``(t, j) -> d^j K / dt^j (t)``, exact derivatives of a time-varying
        stiffness, for path derivatives (Leibniz recursion).
    damping : ndarray or scipy.sparse matrix, shape (n, n), optional
        Constant damping matrix ``C`` (N s/m); ``None`` (the default) for an
        undamped system, whose every computation is the same as before
        damping existed. Any real matrix (a reduced mass-normalised ``C`` is
        not symmetric); :func:`~reducedbasis.model_files.check_structure`
        checks a user's ``C`` for symmetry and semi-definiteness.

    Attributes
    ----------
    n : int
        Number of degrees of freedom.
    mass_factor : Factorization
        Factorisation of ``M``, computed once and shared with
        :meth:`with_state` copies.
    dtype : numpy dtype
        ``float64`` (always).
    load_flops, per_time_flops : float
        0: evaluations of ``K(t)`` and ``p(t)`` are not counted.

    Notes
    -----
    Implements :class:`~reducedbasis.interface.StructuralSystem`
    (:meth:`stiffness_apply`, :meth:`mass_apply`, :meth:`load`,
    :meth:`mass_solve`, :meth:`effective_solver`, :meth:`tabulate`, ...), so
    :func:`~reducedbasis.fixed_step.newmark` and
    :func:`~reducedbasis.fixed_step.generalized_alpha` accept it.

    Raises
    ------
    ValueError
        Naming the argument, if shapes disagree, a value is not finite, or
        ``mass`` is not symmetric positive definite.

    Examples
    --------
    >>> import numpy as np
    >>> system = SecondOrderSystem(np.eye(2), np.array([[2.0, -1.0], [-1.0, 1.0]]),
    ...                            u0=[1.0, 0.0])
    >>> system.n, system.time_invariant, system.load_free
    (2, True, True)
    """

    #: Precision of the state and operators.
    dtype = np.dtype(np.float64)
    #: The projections :func:`~reducedbasis.projection.project` makes of it.
    forms = ("standard", "mass_normalized")
    #: How the operator interface treats ``K(t)``: assembled at each new time
    #: and the effective matrix refactorised (once for constant ``K``).
    stepping = "assembled"
    #: Flops of one :meth:`load` (user functions of time are not counted).
    load_flops = 0.0
    #: Flops once per new time point (none).
    per_time_flops = 0.0

    def __init__(
        self,
        mass: Matrix,
        stiffness: Matrix | Callable[[float], Matrix],
        load: None | np.ndarray | Callable[[float], np.ndarray] = None,
        u0=None,
        v0=None,
        t0: float = 0.0,
        load_derivative: Callable[[float, int], np.ndarray] | None = None,
        stiffness_derivative: Callable[[float, int], Matrix] | None = None,
        damping: Matrix | None = None,
        _mass_factor: Factorization | None = None,
        _shared: dict | None = None,
    ) -> None:
        self.mass = _check_matrix(mass, None, "mass")
        n = self.mass.shape[0]
        self.n = n
        self.damping = None if damping is None else _check_matrix(damping, n, "damping")
        if not np.isfinite(t0):
            raise ValueError(f"t0 must be finite, got {t0}")
        self.t0 = float(t0)
        self.u0 = np.zeros(n) if u0 is None else as_vector(u0, n, "u0")
        self.v0 = np.zeros(n) if v0 is None else as_vector(v0, n, "v0")

        self.affine_stiffness = stiffness if isinstance(stiffness, AffineStiffness) else None
        self.affine_load = load if isinstance(load, AffineLoad) else None
        for name, terms in (("stiffness", self.affine_stiffness), ("load", self.affine_load)):
            if terms is not None and terms.n != n:
                raise ValueError(f"{name} has {terms.n} rows, expected n = {n}")
        if self.affine_load is not None:
            self.load_flops = self.affine_load.evaluate_flops
        if callable(stiffness):
            self._stiffness_fn = stiffness
            self._stiffness = None
            _check_matrix(stiffness(self.t0), n, "stiffness(t0)")
        else:
            self._stiffness_fn = None
            self._stiffness = _check_matrix(stiffness, n, "stiffness")

        if load is None:
            self._load_fn = None
            self._load = None
        elif callable(load):
            self._load_fn = load
            self._load = None
            as_vector(load(self.t0), n, "load(t0)")
        else:
            self._load_fn = None
            self._load = as_vector(load, n, "load")
        if load_derivative is not None and not callable(load_derivative):
            raise ValueError("load_derivative must be callable (t, j) -> vector")
        if stiffness_derivative is not None and not callable(stiffness_derivative):
            raise ValueError("stiffness_derivative must be callable (t, j) -> matrix")
        self._load_derivative = load_derivative
        self._stiffness_derivative = stiffness_derivative
        # Factorising M validates it (symmetric positive definite) at construction.
        self.mass_factor = _factorize_spd(self.mass) if _mass_factor is None else _mass_factor
        # One-entry cache of K(t) at the last t asked by the operator interface.
        self._k_cache: tuple = (None, None)
        # Work on the constant operators shared by every copy of with_state
        # (one decomposition per run, not per window); fresh() starts anew.
        self._shared: dict = {} if _shared is None else _shared
        # Whether this system is a with_state copy (copies share effective-matrix factorisations).
        self._is_copy = _shared is not None
        self._remembered: dict | None = None  # see remembering()

    # ------------------------------------------------------------------ kind
    @property
    def time_invariant(self) -> bool:
        """Whether ``K`` is constant."""
        return self._stiffness_fn is None

    @property
    def damped(self) -> bool:
        """Whether the system has a damping matrix ``C``."""
        return self.damping is not None

    @property
    def load_free(self) -> bool:
        """Whether ``p`` is identically zero."""
        return self._load is None and self._load_fn is None

    @property
    def load_constant(self) -> bool:
        """Whether ``p`` is constant in time (zero included)."""
        return self._load_fn is None

    @property
    def derivatives_given(self) -> bool:
        """Whether derivative callables were given (``load_derivative``, ``stiffness_derivative``).

        They take precedence over the affine terms' series.
        """
        return self._load_derivative is not None or self._stiffness_derivative is not None

    @property
    def sparse(self) -> bool:
        """Whether ``M`` is stored sparse."""
        return sp.issparse(self.mass)

    # ------------------------------------------------------------ evaluation
    def stiffness_at(self, t: float) -> Matrix:
        """``K(t)`` (N/m).

        Raises
        ------
        ValueError
            If the stiffness callable returns a matrix of another shape or
            with a non-finite entry, naming the time.
        """
        if self._stiffness_fn is None:
            return self._stiffness
        return self.remembered(("stiffness", t, 0), lambda: self._checked_stiffness(t))

    def _checked_stiffness(self, t: float) -> Matrix:
        value = self._stiffness_fn(t)
        shape = getattr(value, "shape", None)
        data = value.data if sp.issparse(value) else np.asarray(value)
        if shape != (self.n, self.n) or not np.all(np.isfinite(data)):
            what = "non-finite entries" if shape == (self.n, self.n) else f"shape {shape}"
            raise ValueError(f"stiffness(t) at t = {float(t):.10g} s returned {what}; "
                             f"expected a finite ({self.n}, {self.n}) matrix")
        return value

    def load_at(self, t: float) -> np.ndarray:
        """``p(t)`` (N).

        Raises
        ------
        ValueError
            If the load callable returns a vector of another shape or a
            non-finite entry, naming the time.
        """
        if self.affine_load is not None:  # its shape is checked by the terms; finiteness by the run
            return self.remembered(("load", t, 0), lambda: self.affine_load(t))
        if self._load_fn is not None:
            return self.remembered(("load", t, 0), lambda: self._checked_load(t))
        if self._load is not None:
            return self._load
        return np.zeros(self.n)

    def _checked_load(self, t: float) -> np.ndarray:
        value = np.asarray(self._load_fn(t), dtype=float)
        if value.shape != (self.n,) or not np.all(np.isfinite(value)):
            what = "non-finite entries" if value.shape == (self.n,) else f"shape {value.shape}"
            raise ValueError(f"load(t) at t = {float(t):.10g} s returned {what}; "
                             f"expected a finite vector of length {self.n}")
        return value

    def load_derivative_at(self, t: float, order: int) -> np.ndarray:
        """``d^order p / dt^order`` at ``t`` (exact; N/s^order).

        Raises
        ------
        ValueError
            If the load is time-varying and no ``load_derivative`` was given.
        """
        if order == 0:
            return self.load_at(t)
        if self._load_fn is None:
            return np.zeros(self.n)
        if self._load_derivative is None and self.affine_load is not None:
            return self.remembered(("load", t, order), lambda: self.affine_load.derivative(t, order))
        if self._load_derivative is None:
            raise ValueError(
                "load_derivative is required for derivatives of a time-varying load"
            )
        return self.remembered(("load", t, order),
                               lambda: np.asarray(self._load_derivative(t, order), dtype=float))

    def stiffness_derivative_at(self, t: float, order: int) -> Matrix:
        """``d^order K / dt^order`` at ``t`` (exact), zero for constant ``K``.

        Raises
        ------
        ValueError
            If ``K`` is time-varying and no ``stiffness_derivative`` was given.
        """
        if order == 0:
            return self.stiffness_at(t)
        if self._stiffness_fn is None:
            return sp.csr_matrix((self.n, self.n)) if self.sparse else np.zeros((self.n, self.n))
        if self._stiffness_derivative is None and self.affine_stiffness is not None:
            return self.remembered(("stiffness", t, order), lambda: self.affine_stiffness.derivative(t, order))
        if self._stiffness_derivative is None:
            raise ValueError(
                "stiffness_derivative is required for derivatives of a time-varying stiffness"
            )
        return self.remembered(("stiffness", t, order), lambda: self._stiffness_derivative(t, order))

    @cached_property
    def _stiffness_matvec_flops(self) -> float:
        if self.affine_stiffness is not None:
            return self.affine_stiffness.apply_flops
        return flops.matvec(self.stiffness_at(self.t0))

    @cached_property
    def _premultiplied(self) -> AffineAcceleration | None:
        """The acceleration with ``M^{-1}`` applied to the affine pieces once, where that pays."""
        if self.affine_stiffness is None or (self.sparse and self.n > PREMULTIPLIED_MAX_N) or self.damped:
            return None
        if self.affine_stiffness.matrix_terms is not None:  # (M^{-1} K_i would be I dense matrices)
            return None
        if self.affine_load is None and self._load_fn is not None:
            return None
        return AffineAcceleration(self.mass_factor.solve, self.affine_stiffness,
                                  self.affine_load if self.affine_load is not None else self._load)

    def acceleration(self, t: float, u: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
        """``M^{-1} (p(t) - C v - K(t) u)`` (m/s^2); ``u``, ``v`` may hold one state per column.

        ``v`` (m/s) is needed only by a damped system (``ValueError`` without it).
        """
        if self.damped and v is None:
            raise ValueError("v (the velocity) is required for the acceleration of a damped system")
        if self._premultiplied is not None:  # (never for a damped system)
            return self._premultiplied(t, u)
        # Affine loads directly: their P phi is charged in load_flops, not as a formed p(t).
        load = self.affine_load(t) if self.affine_load is not None else self.load_at(t)
        if self.affine_stiffness is not None:
            restoring = self.affine_stiffness.apply(t, u)
        else:
            restoring = self.stiffness_at(t) @ u
        if self.damped:
            restoring = restoring + self.damping @ v
        rhs = (load if u.ndim == 1 else load[:, None]) - restoring
        return self.mass_factor.solve(rhs)

    def acceleration_flops(self, nvec: int = 1) -> float:
        """Flops of :meth:`acceleration` for ``nvec`` states.

        The evaluation of ``K(t)`` and ``p(t)`` is not counted; for affine
        terms the products with their pieces are (``P phi`` as
        :attr:`load_flops`), the scalar functions ``g(t)``, ``phi(t)`` are not.
        """
        if self._premultiplied is not None:
            return self._premultiplied.flops * nvec
        return (
            self._stiffness_matvec_flops * nvec
            + self.damping_apply_flops * nvec
            + (flops.vector_op(self.n, nvec) if self.damped else 0.0)
            + self.load_flops
            + flops.vector_op(self.n, nvec)
            + self.mass_factor.solve_flops(nvec)
        )

    # ---------------------------------------------- operator interface
    # (reducedbasis.interface.StructuralSystem, for the fixed-step integrators)
    def _stiffness_cached(self, t: float) -> Matrix:
        """``K(t)``, re-used while ``t`` is the last time asked for."""
        cached_t, stiffness = self._k_cache
        if cached_t != t:
            stiffness = self.stiffness_at(t)
            self._k_cache = (t, stiffness)
        return stiffness

    @property
    def stiffness_apply_flops(self) -> float:
        """Flops of one :meth:`stiffness_apply` (``K(t0)``'s product with a vector)."""
        return self._stiffness_matvec_flops

    @cached_property
    def mass_apply_flops(self) -> float:
        """Flops of one :meth:`mass_apply`."""
        return flops.matvec(self.mass)

    @cached_property
    def damping_apply_flops(self) -> float:
        """Flops of one :meth:`damping_apply` (0 for an undamped system)."""
        return 0.0 if self.damping is None else flops.matvec(self.damping)

    def stiffness_apply(self, t: float, u: np.ndarray) -> np.ndarray:
        """``K(t) u`` (N) for a displacement ``u`` (m) at time ``t`` (s)."""
        if self.affine_stiffness is not None:
            return self.affine_stiffness.apply(t, u)
        return self._stiffness_cached(t) @ u

    def mass_apply(self, x: np.ndarray) -> np.ndarray:
        """``M x`` (N) for an acceleration ``x`` (m/s^2)."""
        return self.mass @ x

    def damping_apply(self, v: np.ndarray) -> np.ndarray:
        """``C v`` (N) for a velocity ``v`` (m/s); zeros for an undamped system."""
        if self.damping is None:
            return np.zeros_like(v)
        return self.damping @ v

    def load(self, t: float) -> np.ndarray:
        """``p(t)`` (N); the same as :meth:`load_at`."""
        return self.load_at(t)

    def mass_solve(self, rhs: np.ndarray) -> np.ndarray:
        """``M^{-1} rhs`` (m/s^2) for a force ``rhs`` (N), by :attr:`mass_factor`."""
        return self.mass_factor.solve(rhs)

    def mass_solve_flops(self) -> float:
        """Flops of one :meth:`mass_solve`."""
        return self.mass_factor.solve_flops()

    def effective_solver(self, c_mass: float, c_stiffness: float,
                         c_damping: float = 0.0) -> RefactorisingSolver:
        """A solver of ``(c_mass M + c_damping C + c_stiffness K(t)) x = r``.

        Parameters
        ----------
        c_mass : float
            Weight of ``M`` (dimensionless).
        c_stiffness : float
            Weight of ``K`` (s^2).
        c_damping : float
            Weight of ``C`` (s); ignored for an undamped system.

        Returns
        -------
        RefactorisingSolver or ReusedSolver
            Factorised at ``t0`` (its ``factor_flops``); once for constant
            ``K``, again at every new time otherwise (charged per solve).
            For constant ``K`` the :meth:`with_state` copies of a system
            (restarted segments) share one factorisation: the first copy to
            ask is charged for it, the others get it again at no cost. The
            system itself (not a copy) factorises at every call, so that two
            runs of the same system cost the same.
        """
        def build():
            return RefactorisingSolver(self.mass, self._stiffness_cached, c_mass, c_stiffness, self.t0,
                                       self.time_invariant, damping=self.damping, c_damping=c_damping)

        if not self.time_invariant or not self._is_copy:
            return build()
        key = ("effective_solver", float(c_mass), float(c_stiffness), float(c_damping) if self.damped else 0.0)
        solver, computed = self.shared(key, build)
        return solver if computed else ReusedSolver(solver)

    def tabulate(self, times) -> float:
        """Let an affine load's model prepare its functions of time at all ``times`` at once; 0 flops.

        :attr:`AffineLoad.tabulate <reducedbasis.affine_terms.AffineLoad>`, where the model gives one
        (the space crane's rigid motion); otherwise ``K(t)`` and ``p(t)`` are evaluated when asked. The
        evaluations are charged when made, as without.
        """
        if self.affine_load is not None and self.affine_load.tabulate is not None:
            self.affine_load.tabulate(np.asarray(times, dtype=float))
        return 0.0

    # ------------------------------------------------------------ copies
    def with_operators(self, mass, stiffness, load, *, u0, v0, t0: float, damping=None) -> "SecondOrderSystem":
        """A ``SecondOrderSystem`` of other operators (a projection's, :func:`~reducedbasis.projection.project`)."""
        return SecondOrderSystem(mass, stiffness, load, u0=u0, v0=v0, t0=t0, damping=damping)

    def with_state(self, u0, v0, t0: float | None = None) -> "SecondOrderSystem":
        """The same equations with another initial state (and time)."""
        return SecondOrderSystem(
            self.mass,
            self._stiffness_fn if self._stiffness_fn is not None else self._stiffness,
            self._load_fn if self._load_fn is not None else self._load,
            u0=u0,
            v0=v0,
            t0=self.t0 if t0 is None else t0,
            load_derivative=self._load_derivative,
            stiffness_derivative=self._stiffness_derivative,
            damping=self.damping,
            _mass_factor=self.mass_factor,
            _shared=self._shared,
        )

    def fresh(self) -> "SecondOrderSystem":
        """A copy that shares no decomposition with this one (one run's own work, honestly counted)."""
        copy = self.with_state(self.u0, self.v0, self.t0)
        copy._shared = {}
        copy._is_copy = False
        return copy

    def remembering(self) -> "SecondOrderSystem":
        """A copy that keeps every value of ``K``, ``p`` and their derivatives it computes, by time.

        For analyses that visit the same times many times over, such as the
        error bounds of many runs of one system: each ``K^(k)(t)``,
        ``p^(k)(t)`` (and each :meth:`remembered` value) is computed once,
        the same numbers as without. Memory grows with the distinct times
        asked, a few hundred matrices for a study's output grid: meant for
        post-processing small and medium systems, not for integrating. The
        values returned are shared: callers must not modify them in place.
        """
        copy = copy_module.copy(self)
        copy._remembered = {}
        return copy

    def remembered(self, key: tuple, compute: Callable[[], Any]) -> Any:
        """``compute()``, kept under ``key`` (e.g. ``(name, t, order)``) by a :meth:`remembering` copy.

        Any other system computes it at every call.
        """
        if self._remembered is None:
            return compute()
        if key not in self._remembered:
            self._remembered[key] = compute()
        return self._remembered[key]

    def shared(self, key: str, compute: Callable[[], object]) -> tuple[object, bool]:
        """``compute()``, once for this system and all its :meth:`with_state` copies.

        Returns the value and whether it was computed by this call (so that
        its work is charged once). Only for work on constant operators.
        """
        if key in self._shared:
            return self._shared[key], False
        value = self._shared[key] = compute()
        return value, True

    def __repr__(self) -> str:
        kind = "constant" if self.time_invariant else "time-varying"
        damped = ", damped" if self.damped else ""
        return f"SecondOrderSystem(n={self.n}, {kind} K{damped}, load_free={self.load_free})"
