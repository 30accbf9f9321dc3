"""The residual of a window's reduced solution and its quasi-static part, at many samples at once.

:class:`Residual` forms ``rho = p - M u~'' - C u~' - K(t) u~`` of a reduced
solution ``u~ = Q c`` at the times asked for, with its operation count, and
the ``M^-1`` norms of forces. :class:`WindowResidual` adds the residual's
time derivatives (from the window's reduced equations) and the
quasi-static error ``s = K(t)^-1 rho``: what the error bound of
:mod:`reducedbasis.error_estimate` carries (:class:`ResidualSamples`).
:func:`energy_norm` is the norm both measure the error in.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from . import flops
from .flops import FlopCounter
from .systems import SecondOrderSystem

__all__ = ["Residual", "ResidualForces", "ResidualSamples", "WindowResidual", "energy_norm", "split_derivatives"]


def split_derivatives(system: SecondOrderSystem) -> bool:
    """Whether ``system`` gives ``p'``, ``p''``, ``K'``, ``K''`` (the direct form's quasi-static part needs them)."""
    try:
        for order in (1, 2):
            if not system.load_constant:
                system.load_derivative_at(system.t0, order)
            if not system.time_invariant:
                system.stiffness_derivative_at(system.t0, order)
    except ValueError:  # p', p'' or K'' not given: the residual integral alone
        return False
    return True


def energy_norm(system: SecondOrderSystem, t: float, u: np.ndarray, v: np.ndarray) -> float:
    """``||(u, v)||_E = sqrt(u^T K(t) u + v^T M v)`` (sqrt(J)); round-off below zero is clipped."""
    elastic = float(u @ system.stiffness_apply(t, u))
    kinetic = float(v @ (system.mass @ v))
    return float(np.sqrt(max(elastic + kinetic, 0.0)))


@dataclass(frozen=True)
class ResidualSamples:
    """The residual of a window's reduced solution at some times (columns), and its quasi-static part.

    Attributes
    ----------
    rate : ndarray, shape (k,)
        ``||rho||_{M^-1}`` (sqrt(kg) m/s^2).
    static : ndarray, shape (k,)
        ``||(s, s')||_E`` of the quasi-static error ``s = K(t)^-1 rho`` (sqrt(J)).
    drive : ndarray, shape (k,)
        ``||M s'' + C s'||_{M^-1}``, the load on the rest ``e - s`` of the error (sqrt(kg) m/s^2).
    s, s_dot : ndarray, shape (n, k), or None
        ``s`` (m) and ``s'`` (m/s); None where they are not formed at every
        sample (:class:`~reducedbasis.projected_residual.ProjectedResidual`).
    rebuild : callable, optional
        ``k -> (s, s')`` at sample ``k``, where ``s`` is None: the projected
        quasi-static part; neither (``static`` zero, ``drive`` infinite): none.
    kappa : ndarray, shape (k,), optional
        ``kappa(t)`` at the samples (1/s), where the evaluator formed it with
        the rest (its work charged there); else the carrier forms it.
    """

    rate: np.ndarray
    static: np.ndarray
    drive: np.ndarray
    s: np.ndarray | None
    s_dot: np.ndarray | None
    rebuild: Callable[[int], tuple[np.ndarray, np.ndarray]] | None = None
    kappa: np.ndarray | None = None

    @property
    def split(self) -> bool:
        """Whether the samples carry the quasi-static part (``s`` or a ``rebuild`` of it)."""
        return self.s is not None or self.rebuild is not None

    def state(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``(s, s')`` at sample ``k`` (n-vectors)."""
        if self.s is not None:
            return self.s[:, k], self.s_dot[:, k]
        return self.rebuild(k)


@dataclass(frozen=True)
class ResidualForces:
    """The residual of a reduced solution at some times (columns), and the states and forces it is made of.

    Attributes
    ----------
    rho : ndarray, shape (n, k)
        ``p - M u'' - C u' - K(t) u`` (N).
    load : ndarray, shape (n, k)
        ``p(t)`` (N; zeros for a load-free system).
    elastic : ndarray, shape (n, k)
        ``K(t) u`` (N).
    u, v, a : ndarray, shape (n, k)
        The reduced solution ``Q c`` (m), ``Q c'`` (m/s) and ``Q c''`` (m/s^2).
    """

    rho: np.ndarray
    load: np.ndarray
    elastic: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray


class Residual:
    """The residual ``rho = p - M Q c'' - C Q c' - K(t) Q c`` of reduced solutions in the basis ``Q``.

    ``M Q`` and (constant ``K``) ``K Q`` are formed once; each sample then
    costs three products with ``Q``, one with ``M``, one with ``C`` (damped)
    and, for a time-varying ``K``, one product with ``K(t)``. Charged to
    ``counter`` under ``"solve"``, as the error bound has counted them: a
    set-up product ``C Q`` is charged though the samples use ``C (Q c')``
    instead, and the product of ``K Q`` with ``c`` is not (both kept so that
    the bound's counts stay those of its tables).

    Parameters
    ----------
    system : SecondOrderSystem
    basis : ndarray, shape (n, m)
        The basis ``Q``.
    counter : FlopCounter
    """

    def __init__(self, system: SecondOrderSystem, basis: np.ndarray, counter: FlopCounter) -> None:
        self.system, self.basis, self.counter = system, basis, counter
        n, m = basis.shape
        self.mass_basis = system.mass @ basis
        self.stiffness_basis = None
        work = flops.matvec(system.mass, m)
        if system.time_invariant:
            stiffness = system.stiffness_at(system.t0)
            self.stiffness_basis = stiffness @ basis
            work += flops.matvec(stiffness, m)
        if system.damped:  # charged as the bound's tables have counted it; the samples use C (Q c')
            work += flops.matvec(system.damping, m)
        counter.add("solve", work + self._extra_setup())  # one charge: flop counts are not whole numbers
        self._derivatives: dict = {}  # {(t, order): K^(order)(t)} of the samples of one call

    def _extra_setup(self) -> float:
        """Set-up a subclass adds to the residual's, after ``M Q``; its flops (charged with the residual's)."""
        return 0.0

    def _damp(self, x: np.ndarray) -> np.ndarray:
        """``C x`` for the columns of ``x`` (zero for an undamped system)."""
        if not self.system.damped:
            return np.zeros_like(x)
        self.counter.add("solve", flops.matvec(self.system.damping, x.shape[1]))
        return self.system.damping @ x

    def _stiffness_columns(self, times: np.ndarray, order: int, x: np.ndarray) -> np.ndarray:
        """``K^(order)(t_j) x_j`` for each column ``j`` of ``x``: one product for a constant ``K``."""
        system = self.system
        if system.time_invariant:
            if order:
                return np.zeros_like(x)
            self.counter.add("solve", times.size * system.stiffness_apply_flops)
            return system.stiffness_apply(system.t0, x)
        return np.column_stack([self._stiffness_times(float(time), order, x[:, j]) for j, time in enumerate(times)])

    def _stiffness_times(self, t: float, order: int, x: np.ndarray) -> np.ndarray:
        """``K^(order)(t) x`` of a time-varying ``K``; the derivatives formed once per time."""
        system = self.system
        if order == 0:
            self.counter.add("solve", system.stiffness_apply_flops)
            return system.stiffness_apply(t, x)
        key = (t, order)
        if key not in self._derivatives:
            self._derivatives[key] = system.stiffness_derivative_at(t, order)
        self.counter.add("solve", system.stiffness_apply_flops)
        return self._derivatives[key] @ x

    def _loads(self, times: np.ndarray, order: int) -> np.ndarray:
        """``p^(order)(t_j)`` as columns, shape (n, len(times))."""
        system = self.system
        if system.load_free or (order and system.load_constant):
            return np.zeros((system.n, times.size))
        self.counter.add("solve", times.size * system.load_flops)
        return np.column_stack([system.load_derivative_at(float(time), order) for time in times])

    def forces(self, times: np.ndarray, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray) -> ResidualForces:
        """``rho`` at the times ``times`` (s) of the reduced states ``c``, ``c'``, ``c''`` (columns)."""
        system, basis, counter = self.system, self.basis, self.counter
        n, m = basis.shape
        mass = system.mass
        u, v, a = basis @ c, basis @ c_dot, basis @ c_ddot
        counter.add("solve", times.size * (3 * flops.dense_matvec(n, m) + flops.matvec(mass)))
        if self.stiffness_basis is not None:
            elastic = self.stiffness_basis @ c
        else:
            elastic = self._stiffness_columns(times, 0, u)
        load = self._loads(times, 0)
        rho = load - mass @ a - self._damp(v) - elastic
        return ResidualForces(rho, load, elastic, u, v, a)

    def mass_norms(self, *forces: np.ndarray) -> list[np.ndarray]:
        """``||f||_{M^-1}`` of each column of each of ``forces`` (round-off below zero clipped; not charged)."""
        weighted = self.system.mass_factor.solve(np.hstack(forces))
        norms, start = [], 0
        for force in forces:
            part = weighted[:, start:start + force.shape[1]]
            norms.append(np.sqrt(np.maximum(np.einsum("ij,ij->j", force, part), 0.0)))
            start += force.shape[1]
        return norms


class WindowResidual(Residual):
    """The residual ``rho`` of one window's reduced solution and its quasi-static part (module docstring).

    ``rho`` as :class:`Residual` forms it; its time derivatives follow from
    the window's reduced equations (the reduced jerk and snap), so that
    ``s = K^-1 rho``, ``s'`` and ``s''`` are exact at each sample. Each
    sample costs, beyond ``rho``, products with ``Q``, three solves with
    ``K(t)`` (``stiffness_solver``) and two with ``M``. Charged to
    ``counter`` under ``"solve"``.

    Parameters
    ----------
    system : SecondOrderSystem
    basis : ndarray, shape (n, m)
        The window's basis ``Q``.
    form : {"standard", "mass_normalized"}
        The form the window's reduced equations were projected in.
    counter : FlopCounter
    stiffness_solver : RefactorisingSolver
        ``K(t)^-1`` (``system.effective_solver(0, 1)``), shared by the windows of a run.
    """

    def __init__(self, system: SecondOrderSystem, basis: np.ndarray, form: str, counter: FlopCounter,
                 stiffness_solver) -> None:
        self.form = form
        super().__init__(system, basis, counter)
        self.stiffness_solver = stiffness_solver
        # The quasi-static part needs p', p'' and K', K'': a system given without them gets the
        # residual integral alone.
        self.split = split_derivatives(system)

    def _extra_setup(self) -> float:
        """The standard form's reduced mass, factorised: ``c'' = (Q^T M Q)^-1 Q^T force``."""
        if self.form != "standard":
            return 0.0
        n, m = self.basis.shape
        self.reduced_mass = la.cho_factor(self.basis.T @ self.mass_basis)
        return flops.dense_matmat(m, n, m) + flops.dense_cholesky(m)

    def _reduced(self, force: np.ndarray) -> np.ndarray:
        """The reduced equations' response ``c`` derivative to forces (columns; the map ``force -> c''``)."""
        n, m = self.basis.shape
        k = 1 if force.ndim == 1 else force.shape[1]
        if self.form == "mass_normalized":
            self.counter.add("solve", k * (self.system.mass_factor.solve_flops(1) + flops.dense_matvec(m, n)))
            return self.basis.T @ self.system.mass_factor.solve(force)
        self.counter.add("solve", k * (flops.dense_matvec(m, n) + flops.dense_solve(m)))
        return la.cho_solve(self.reduced_mass, self.basis.T @ force)

    def accelerations(self, t: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``c''`` of the window's reduced equations at the reduced states ``u = Q c``, ``v = Q c'`` (columns)."""
        times = np.asarray(t, dtype=float)
        return self._reduced(self._loads(times, 0) - self._stiffness_columns(times, 0, u) - self._damp(v))

    def _quasi_static(self, times: np.ndarray, rho: np.ndarray, rho_dot: np.ndarray,
                      rho_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``s = K^-1 rho`` and its first two time derivatives at each sample (columns).

        A constant ``K``: three solves with many right-hand sides. A
        time-varying one: the three solves of a sample together, so that
        ``K(t)`` is factorised once per sample.
        """
        solver = self.stiffness_solver
        if self.system.time_invariant:
            s = solver.solve(float(times[0]), rho)
            s_dot = solver.solve(float(times[0]), rho_dot)
            return s, s_dot, solver.solve(float(times[0]), rho_ddot)
        s, s_dot, s_ddot = np.empty_like(rho), np.empty_like(rho), np.empty_like(rho)
        for j, time in enumerate(times):
            time = float(time)
            s[:, j] = solver.solve(time, rho[:, j])
            s_dot[:, j] = solver.solve(time, rho_dot[:, j] - self._stiffness_times(time, 1, s[:, j]))
            s_ddot[:, j] = solver.solve(time, rho_ddot[:, j] - 2 * self._stiffness_times(time, 1, s_dot[:, j])
                                        - self._stiffness_times(time, 2, s[:, j]))
        return s, s_dot, s_ddot

    def _energy_norms(self, times: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """:func:`energy_norm` of each column pair."""
        elastic = np.einsum("ij,ij->j", u, self._stiffness_columns(times, 0, u))
        kinetic = np.einsum("ij,ij->j", v, self.system.mass @ v)
        return np.sqrt(np.maximum(elastic + kinetic, 0.0))

    def evaluate(self, t: np.ndarray, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray) -> ResidualSamples:
        """The residual and its quasi-static part at the times ``t`` of reduced states (columns).

        Every operation takes all the samples at once (as columns), except the
        products and solves with a time-varying ``K(t)``, made sample by sample.
        """
        system, basis, counter = self.system, self.basis, self.counter
        n, m = basis.shape
        times = np.asarray(t, dtype=float)
        k = times.size
        mass = system.mass
        self._derivatives = {}  # each K'(t_j), K''(t_j) formed once for this call's products
        forces = self.forces(times, c, c_dot, c_ddot)
        rho, u, v, a = forces.rho, forces.u, forces.v, forces.a
        if not self.split:  # the residual integral alone: no quasi-static part, an infinite load on e - s
            counter.add("solve", k * (system.mass_factor.solve_flops(1) + flops.vector_op(n, 4)))
            zeros = np.zeros((n, k))
            return ResidualSamples(self.mass_norms(rho)[0], np.zeros(k), np.full(k, np.inf), zeros, zeros.copy())
        damped_a = self._damp(a)
        load_1, load_2 = self._loads(times, 1), self._loads(times, 2)
        k1_u, k2_u = self._stiffness_columns(times, 1, u), self._stiffness_columns(times, 2, u)
        k0_v, k1_v = self._stiffness_columns(times, 0, v), self._stiffness_columns(times, 1, v)
        jerk = basis @ self._reduced(load_1 - k1_u - k0_v - damped_a)
        damped_jerk = self._damp(jerk)
        k0_a = self._stiffness_columns(times, 0, a)
        snap = basis @ self._reduced(load_2 - k2_u - 2 * k1_v - k0_a - damped_jerk)
        counter.add("solve", k * (2 * flops.dense_matvec(n, m) + 2 * flops.matvec(mass)))
        rho_dot = load_1 - mass @ jerk - damped_a - k1_u - k0_v
        rho_ddot = load_2 - mass @ snap - damped_jerk - k2_u - 2 * k1_v - k0_a
        solver = self.stiffness_solver
        s, s_dot, s_ddot = self._quasi_static(times, rho, rho_dot, rho_ddot)
        again = solver.solve_flops() - (0.0 if system.time_invariant else solver.factor_flops)
        counter.add("solve", k * (solver.solve_flops() + 2 * again + flops.vector_op(n, 24)))
        drive = mass @ s_ddot + self._damp(s_dot)
        # M s'' + C s', then the energy of (s, s'): M s' here, K(t) s in _energy_norms.
        counter.add("solve", k * (system.mass_factor.solve_flops(2) + 2 * flops.matvec(mass) + flops.vector_op(n, 8)))
        rate, drive_norm = self.mass_norms(rho, drive)
        static = self._energy_norms(times, s, s_dot)
        self._derivatives = {}
        return ResidualSamples(rate, static, drive_norm, s, s_dot)
