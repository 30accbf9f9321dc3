"""The residual of a window's reduced solution and its quasi-static part, sample by sample.

:class:`WindowResidual` forms ``rho = p - M u~'' - C u~' - K(t) u~`` of one
window's reduced solution ``u~ = Q c`` at the times asked for, with its
time derivatives (from the window's reduced equations) and the quasi-static
error ``s = K(t)^-1 rho``: what the error bound of
:mod:`reducedbasis.error_estimate` carries (:class:`ResidualSamples`).
:func:`energy_norm` is the norm both measure the error in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from . import flops
from .flops import FlopCounter
from .systems import SecondOrderSystem

__all__ = ["ResidualSamples", "WindowResidual", "energy_norm"]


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
    s, s_dot : ndarray, shape (n, k)
        ``s`` (m) and ``s'`` (m/s).
    """

    rate: np.ndarray
    static: np.ndarray
    drive: np.ndarray
    s: np.ndarray
    s_dot: np.ndarray


class WindowResidual:
    """The residual ``rho`` of one window's reduced solution and its quasi-static part (module docstring).

    ``rho = p - M u~'' - C u~' - K(t) u~`` for ``u~ = Q c``; its time
    derivatives follow from the window's reduced equations (the reduced jerk
    and snap), so that ``s = K^-1 rho``, ``s'`` and ``s''`` are exact at each
    sample. ``M Q``, ``C Q`` and (constant ``K``) ``K Q`` are formed once;
    each sample then costs products with ``Q``, three solves with ``K(t)``
    (``stiffness_solver``) and two with ``M``. Charged to ``counter`` under
    ``"solve"``.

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
        self.system, self.basis, self.form, self.counter = system, basis, form, counter
        self.stiffness_solver = stiffness_solver
        self._derivatives: tuple = (None, {})  # (t, {order: K^(order)(t)}) of the last time
        # The quasi-static part needs p', p'' and K', K'': a system given without them gets the
        # residual integral alone.
        self.split = True
        try:
            for order in (1, 2):
                if not system.load_constant:
                    system.load_derivative_at(system.t0, order)
                if not system.time_invariant:
                    system.stiffness_derivative_at(system.t0, order)
        except ValueError:  # p', p'' or K'' not given: the residual integral alone
            self.split = False
        n, m = basis.shape
        self.mass_basis = system.mass @ basis
        self.damping_basis = None if not system.damped else system.damping @ basis
        self.stiffness_basis = None
        work = flops.matvec(system.mass, m)
        if system.time_invariant:
            stiffness = system.stiffness_at(system.t0)
            self.stiffness_basis = stiffness @ basis
            work += flops.matvec(stiffness, m)
        if system.damped:
            work += flops.matvec(system.damping, m)
        if form == "standard":  # the reduced mass, factorised: c'' = (Q^T M Q)^-1 Q^T force
            self.reduced_mass = la.cho_factor(basis.T @ self.mass_basis)
            work += flops.dense_matmat(m, n, m) + flops.dense_cholesky(m)
        counter.add("solve", work)

    def _reduced(self, force: np.ndarray) -> np.ndarray:
        """The reduced equations' response ``c`` derivative to a force (the map ``force -> c''``)."""
        n, m = self.basis.shape
        if self.form == "mass_normalized":
            self.counter.add("solve", self.system.mass_factor.solve_flops(1) + flops.dense_matvec(m, n))
            return self.basis.T @ self.system.mass_factor.solve(force)
        self.counter.add("solve", flops.dense_matvec(m, n) + flops.dense_solve(m))
        return la.cho_solve(self.reduced_mass, self.basis.T @ force)

    def accelerations(self, t: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``c''`` of the window's reduced equations at the reduced states ``u = Q c``, ``v = Q c'`` (columns)."""
        system = self.system
        columns = []
        for j, time in enumerate(np.asarray(t, dtype=float)):
            force = self._load(float(time), 0) - self._stiffness_times(float(time), 0, u[:, j])
            if system.damped:
                self.counter.add("solve", flops.matvec(system.damping))
                force = force - system.damping @ v[:, j]
            columns.append(self._reduced(force))
        return np.column_stack(columns)

    def _stiffness_times(self, t: float, order: int, x: np.ndarray) -> np.ndarray:
        """``K^(order)(t) x`` (zero for a constant ``K`` and order > 0); the derivatives formed once per time."""
        system = self.system
        if order == 0:
            self.counter.add("solve", system.stiffness_apply_flops)
            return system.stiffness_apply(t, x)
        if system.time_invariant:
            return np.zeros_like(x)
        if self._derivatives[0] != t:
            self._derivatives = (t, {})
        formed = self._derivatives[1]
        if order not in formed:
            formed[order] = system.stiffness_derivative_at(t, order)
        self.counter.add("solve", system.stiffness_apply_flops)
        return formed[order] @ x

    def _load(self, t: float, order: int) -> np.ndarray:
        system = self.system
        if system.load_free or (order and system.load_constant):
            return np.zeros(system.n)
        self.counter.add("solve", system.load_flops)
        return system.load_derivative_at(t, order)

    def evaluate(self, t: np.ndarray, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray) -> ResidualSamples:
        """The residual and its quasi-static part at the times ``t`` of reduced states (columns)."""
        system, basis, counter = self.system, self.basis, self.counter
        n, m = basis.shape
        mass, damping = system.mass, system.damping
        columns = {name: [] for name in ("rate", "static", "drive", "s", "s_dot")}
        damp = (lambda x: damping @ x) if system.damped else (lambda x: np.zeros_like(x))
        damping_work = flops.matvec(damping) if system.damped else 0.0
        for j, time in enumerate(np.asarray(t, dtype=float)):
            time = float(time)
            u, v, a = basis @ c[:, j], basis @ c_dot[:, j], basis @ c_ddot[:, j]
            counter.add("solve", 3 * flops.dense_matvec(n, m))
            if self.stiffness_basis is not None:
                ku = self.stiffness_basis @ c[:, j]
            else:
                ku = self._stiffness_times(time, 0, u)
            counter.add("solve", flops.matvec(mass) + damping_work)
            rho = self._load(time, 0) - mass @ a - damp(v) - ku
            if not self.split:  # the residual integral alone: no quasi-static part, an infinite load on e - s
                columns["rate"].append(np.sqrt(max(float(rho @ system.mass_factor.solve(rho)), 0.0)))
                counter.add("solve", system.mass_factor.solve_flops(1) + flops.vector_op(n, 4))
                columns["drive"].append(np.inf)
                columns["static"].append(0.0)
                columns["s"].append(np.zeros(n))
                columns["s_dot"].append(np.zeros(n))
                continue
            damped_a = damp(a)
            jerk = basis @ self._reduced(self._load(time, 1) - self._stiffness_times(time, 1, u)
                                         - self._stiffness_times(time, 0, v) - damped_a)
            damped_jerk = damp(jerk)
            snap = basis @ self._reduced(self._load(time, 2) - self._stiffness_times(time, 2, u)
                                         - 2 * self._stiffness_times(time, 1, v) - self._stiffness_times(time, 0, a)
                                         - damped_jerk)
            counter.add("solve", 2 * flops.dense_matvec(n, m) + 2 * flops.matvec(mass) + 2 * damping_work)
            rho_dot = (self._load(time, 1) - mass @ jerk - damped_a - self._stiffness_times(time, 1, u)
                       - self._stiffness_times(time, 0, v))
            rho_ddot = (self._load(time, 2) - mass @ snap - damped_jerk - self._stiffness_times(time, 2, u)
                        - 2 * self._stiffness_times(time, 1, v) - self._stiffness_times(time, 0, a))
            solver = self.stiffness_solver
            s = solver.solve(time, rho)
            s_dot = solver.solve(time, rho_dot - self._stiffness_times(time, 1, s))
            s_ddot = solver.solve(time, rho_ddot - 2 * self._stiffness_times(time, 1, s_dot)
                                  - self._stiffness_times(time, 2, s))
            again = solver.solve_flops() - (0.0 if system.time_invariant else solver.factor_flops)
            counter.add("solve", solver.solve_flops() + 2 * again + flops.vector_op(n, 24))
            drive = mass @ s_ddot + damp(s_dot)
            weighted = system.mass_factor.solve(np.column_stack([rho, drive]))
            # M s'' + C s', then the energy of (s, s'): K(t) s and M s'.
            counter.add("solve", system.mass_factor.solve_flops(2) + 2 * flops.matvec(mass) + damping_work
                        + system.stiffness_apply_flops + flops.vector_op(n, 8))
            columns["rate"].append(np.sqrt(max(float(rho @ weighted[:, 0]), 0.0)))
            columns["drive"].append(np.sqrt(max(float(drive @ weighted[:, 1]), 0.0)))
            columns["static"].append(energy_norm(system, time, s, s_dot))
            columns["s"].append(s)
            columns["s_dot"].append(s_dot)
        return ResidualSamples(np.array(columns["rate"]), np.array(columns["static"]), np.array(columns["drive"]),
                               np.column_stack(columns["s"]), np.column_stack(columns["s_dot"]))
