"""The error bound's residual terms from quantities projected once per window: a cost per sample free of ``n``.

For a window with basis ``Q`` the residual of the reduced solution ``Q c`` is a
combination of a few fixed directions with coefficients known in reduced
coordinates:

    rho(t) = P phi(t) - M Q c'' - C Q c' - K_c Q c - sum_i theta_i(t) K_i Q c
             - sum_j A_j [k_j g_j(t) g_j(t)^T B_j^T Q c],

the columns of ``R = [P, A | M Q, C Q, K_c Q, K_1 Q, ...]`` (the load's and
the rank-one terms' for the whole run, the others per window; the rank-one
terms' as the active unit vectors where those are fewer than the ``J d``
columns of ``A``) and the coefficients ``x(t)`` (the load weights,
``-c''``, ``-c'``, ...), and ``rho' = R x'``, ``rho'' = R x''`` with the
derivatives of the time functions and the reduced jerk and snap of the
window's reduced equations. With ``M = U_M^T U_M`` and the triangle ``T`` of
a QR of ``U_M^-T R`` (formed once per window),
``||rho||_{M^-1} = ||T x||``: ``O(r^2)`` work per sample for ``r``
directions, nothing of order ``n``.

The quasi-static part ``s = K(t)^-1 rho`` of the bound
(:mod:`reducedbasis.error_estimate`) is projected too where ``K`` is constant
or ``K_c`` plus rank-one terms on a few active DOF ``A``
(:class:`~reducedbasis.linalg.ActiveSetSolver`): ``s = U x + V sigma(t)``
with ``U`` the constant block elimination of ``R`` and ``V`` its lift, both
formed once per window, and ``sigma = s_A`` from the ``|A| x |A|`` Schur
complement ``S(t)`` (:class:`QuasiStatic`). Matrix terms ``theta_i K_i``
leave the residual integral alone (as a system without ``p'``, ``p''``,
``K''``: :class:`~reducedbasis.residual.WindowResidual`).

Round-off: the norms are those of the vectors ``T x``
(:class:`~reducedbasis.spans.TransformedColumns`), not square roots of Gram
forms ``x^T (R^T M^-1 R) x``, whose squared cancellation loses the digits of
a residual small against its parts (the common case of an accurate run):
their error is that of forming ``rho`` itself, so no sample needs the
direct form.

The systems it applies to (:func:`projectable`): ``K`` constant or an
:class:`~reducedbasis.affine_terms.AffineStiffness`; a load that is zero,
constant or an :class:`~reducedbasis.affine_terms.AffineLoad`.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

from . import flops
from .flops import FlopCounter
from .projection import ReducedModel
from .quasi_static import mass_half_cholesky, quasi_static_for, quasi_static_projects
from .residual import ResidualSamples, split_derivatives
from .spans import TransformedColumns
from .systems import SecondOrderSystem

__all__ = ["ProjectedResidual", "ResidualDirections", "TimeFunctions", "projectable", "same_bound_projected",
           "time_functions"]


def same_bound_projected(system: SecondOrderSystem) -> bool:
    """Whether the projected bound of ``system`` is the direct one: its quasi-static part projects or is absent.

    Derivative callables given to the system (which the direct form uses instead of the terms' series) make
    them differ, unless no derivatives exist at all.
    """
    if system.derivatives_given:
        return not split_derivatives(system) and not _has_derivatives(system)
    return not _has_derivatives(system) or quasi_static_projects(system)


def projectable(system: SecondOrderSystem) -> bool:
    """Whether ``system``'s residual has the affine form of the module docstring."""
    stiffness_affine = system.time_invariant or system.affine_stiffness is not None
    load_affine = system.load_constant or system.affine_load is not None
    return bool(stiffness_affine and load_affine)


class ResidualDirections:
    """The run's fixed directions of the residual of ``system``: the load's ``P`` and the rank-one terms' ``A``.

    Their transformed columns and quasi-static parts are formed once;
    :meth:`window` adds a basis's directions.

    Parameters
    ----------
    system : SecondOrderSystem
        :func:`projectable`.
    counter : FlopCounter
        Charged under ``"solve"`` for the directions' solves and products.
    quasi_static : bool
        Project the quasi-static part too where it can be (module docstring);
        False: the residual integral alone.
    growth_rate : ActiveGrowthRate, optional
        With the quasi-static part: ``kappa`` from the same active blocks, carried in the samples.

    Raises
    ------
    ValueError
        If ``system`` is not :func:`projectable`.
    """

    def __init__(self, system: SecondOrderSystem, counter: FlopCounter, quasi_static: bool = True,
                 growth_rate=None) -> None:
        if not projectable(system):
            raise ValueError("the projected residual needs a constant or affine K and a zero, constant or affine "
                             f"load, got {system!r}")
        self.system, self.growth_rate = system, growth_rate
        self.stiffness, self.load = system.affine_stiffness, system.affine_load
        self.mass_half = mass_half_cholesky(system)
        counter.add("solve", self.mass_half.factor_flops)
        parts = []
        if self.load is not None:
            self.load_vectors = np.asarray(self.load.vectors, dtype=float)
            parts.append(self.load_vectors)
        elif not system.load_free:
            parts.append(system.load_at(system.t0).reshape(-1, 1))
        self.on_active = False  # the rank-one terms' directions: the active unit vectors, or the columns of A
        if self.stiffness is not None and self.stiffness.n_terms:
            active, pieces = self.stiffness.active, self.stiffness.n_terms * self.stiffness.d
            self.on_active = active.size < pieces
            left = np.zeros((system.n, min(active.size, pieces)))
            if self.on_active:
                left[active, np.arange(active.size)] = 1.0
            else:
                left[active] = self.stiffness.left_active.reshape(active.size, -1)
            parts.append(left)
        self.span = TransformedColumns(system.n)  # in M^-1: U_M^-T R
        self.quasi_static = None
        if quasi_static and _has_derivatives(system):
            self.quasi_static = quasi_static_for(system, self.mass_half, counter)
        if self.quasi_static is not None and self.load is not None:  # M^-1 P, for mass-normalised windows' jerk
            self.weighted_load_vectors = system.mass_factor.solve(self.load_vectors)
            counter.add("solve", system.mass_factor.solve_flops(self.load_vectors.shape[1]))
        if parts:
            columns = np.hstack(parts)
            self.span.extend(self.mass_half.inverse_transpose(columns))
            counter.add("solve", self.mass_half.inverse_transpose_flops(columns.shape[1]))
            if self.quasi_static is not None:
                self.quasi_static.extend(columns, counter)

    def window(self, model: ReducedModel, counter: FlopCounter) -> "ProjectedResidual":
        """The residual of reduced solutions of ``model`` (its basis and reduced equations)."""
        return ProjectedResidual(self, model, counter)


def _has_derivatives(system: SecondOrderSystem) -> bool:
    """Whether ``p'``, ``p''``, ``K'``, ``K''`` exist (the quasi-static part needs them)."""
    load, stiffness = system.affine_load, system.affine_stiffness
    if load is not None and load.weight_series is None:
        return False
    if stiffness is None:
        return True
    if stiffness.n_terms and stiffness.outer_series is None:
        return False
    return stiffness.matrix_terms is None or stiffness.matrix_terms.coefficient_series is not None


class ProjectedResidual:
    """The residual terms of the error bound for one window, ``O(r^2)`` per sample (module docstring).

    Parameters
    ----------
    directions : ResidualDirections
        The run's fixed directions.
    model : ReducedModel
        The window's basis ``Q`` and reduced system (its jerk and snap).
    counter : FlopCounter
        Charged under ``"solve"``: the set-up here, each sample's work in :meth:`evaluate`.
    """

    def __init__(self, directions: ResidualDirections, model: ReducedModel, counter: FlopCounter) -> None:
        system = directions.system
        self.directions, self.model, self.counter = directions, model, counter
        basis = self.basis = model.basis
        n, m = basis.shape
        stiffness = directions.stiffness
        half = directions.mass_half
        quasi = directions.quasi_static is not None
        blocks = [system.mass @ basis] if quasi else []  # (the raw columns: for the quasi-static part only)
        transformed = [half.times(basis)]  # U_M^-T (M Q) = U_M Q: no solve
        work = (flops.matvec(system.mass, m) if quasi else 0.0) + half.times_flops(m)
        products = [system.damping] if system.damped else []
        if stiffness is None:
            products.append(system.stiffness_at(system.t0))
        else:
            products.append(stiffness.constant)
            if stiffness.matrix_terms is not None:
                terms = stiffness.matrix_terms
                products.extend(terms.terms if terms.sparse else list(terms.stack))
        for matrix in products:
            block = matrix @ basis
            blocks.append(block)
            transformed.append(half.inverse_transpose(block))
            work += flops.matvec(matrix, m) + half.inverse_transpose_flops(m)
        self.span = directions.span.copy()
        self.span.extend(np.hstack(transformed))
        work += self.span.factor()
        self.reduced_load = None  # Q_l^T P, the reduced equations' load vectors (Q_l = Q, or M^-1 Q mass-normalised)
        if directions.load is not None and directions.quasi_static is not None:
            vectors = directions.load_vectors if model.form == "standard" else directions.weighted_load_vectors
            self.reduced_load = basis.T @ vectors
            work += flops.dense_matmat(m, n, vectors.shape[1])
        self.right_projected = None
        if stiffness is not None and stiffness.n_terms:  # B_j^T Q on the active rows, (J, d, m)
            self.right_projected = np.einsum("ajc,am->jcm", stiffness.right_active, basis[stiffness.active])
            work += flops.dense_matmat(stiffness.n_terms * stiffness.d, stiffness.active.size, m)
        counter.add("solve", work)
        self.quasi_static = None
        if quasi:
            self.quasi_static = directions.quasi_static.copy()
            self.quasi_static.extend(np.hstack(blocks), counter)
            self.quasi_static.factor(counter)

    def evaluate(self, times, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray) -> ResidualSamples:
        """The residual samples of the error bound at the times ``times`` (s) of reduced states (columns).

        The time functions of ``K(t)`` and ``p(t)`` and their derivatives are
        evaluated once per sample (:func:`time_functions`) for all that needs
        them: the reduced jerk and snap, the coefficients, the Schur complement
        and its derivatives, and ``kappa`` (carried in the samples).
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        orders = 3 if self.quasi_static is not None else 1
        functions = time_functions(self.directions.system, times, orders - 1, self.counter)
        x = self.coefficients(functions, *self._reduced_derivatives(functions, c, c_dot, c_ddot, orders))
        rate = self.span.norms(x[0])
        self.counter.add("solve", self.span.norm_flops(times.size))
        if self.quasi_static is None:
            return ResidualSamples(rate, np.zeros_like(rate), np.full_like(rate, np.inf), None, None)
        stiffness = self.directions.stiffness
        blocks = None
        if functions.outer is not None and self.quasi_static.active_size:
            blocks = stiffness.active_blocks(functions.outer)
        sigma, schur = self.quasi_static.sigma(x, blocks, self.counter)
        static, drive = self.quasi_static.norms(x, sigma, schur, self.counter)
        kappa = None
        growth_rate = self.directions.growth_rate
        if growth_rate is not None and blocks is not None:
            kappa = np.array([growth_rate.value(blocks[1, j], schur[j]) for j in range(times.size)])
            self.counter.add("solve", times.size * growth_rate.value_flops)
        return ResidualSamples(rate, static, drive, None, None, lambda j: self._state(x[:, :, j], sigma[:, :, j]),
                               kappa)

    def _state(self, x: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, s')`` of one sample (products of order ``n``: at a window's start and end only)."""
        columns = self.quasi_static.directions.shape[1]
        self.counter.add("solve", 2 * flops.dense_matvec(self.basis.shape[0], columns))
        return self.quasi_static.state(x, sigma)

    def _reduced_derivatives(self, functions: "TimeFunctions", c, c_dot, c_ddot, orders: int) -> list[np.ndarray]:
        """``c, c', ..., c^(orders + 1)`` (each m x k): the jerk and snap from the window's reduced equations.

        ``M_r c^(o+2) = p_r^(o) - sum_l binom(o, l) K_r^(l) c^(o-l) - C_r c^(o+1)``, with
        the reduced system's stiffness terms, the window's projection of the load
        vectors and the time functions already evaluated. The rank-one terms of
        ``K_r(t)`` are applied through their factors, ``L_j O_j^(l) R_j^T`` (as in
        :meth:`_rank_one_coefficients`), not as the blocks they make.
        """
        derivatives = [np.atleast_2d(c), np.atleast_2d(c_dot), np.atleast_2d(c_ddot)]
        if orders == 1:  # (x alone: no jerk or snap)
            return derivatives
        reduced = self.model.system
        m, k = self.basis.shape[1], derivatives[0].shape[1]
        terms = reduced.affine_stiffness
        if terms is not None and terms.matrix_terms is not None:  # (not reached: no quasi-static part projects them)
            raise ValueError("the reduced jerk of matrix terms is not projected")
        constant = reduced.stiffness_at(reduced.t0) if terms is None else np.asarray(terms.constant, dtype=float)
        along, work = None, 0.0
        pieces = 0 if terms is None else terms.n_terms * terms.d
        if terms is not None and functions.outer is not None:  # R_j^T c^(l) on the active rows, (orders, k, J, d)
            along = np.einsum("ajd,oak->okjd", terms.right_active, np.stack(derivatives[:orders])[:, terms.active])
            work += k * orders * flops.dense_matvec(pieces, terms.active.size)
        for order in range(1, orders):
            force = -(constant @ derivatives[order])
            step = flops.dense_matvec(m, m) + flops.vector_op(m)
            if along is not None:
                combined = _leibniz(functions.outer, along, order) * terms.weights[None, :, None]
                force[terms.active] -= np.einsum("ajc,kjc->ak", terms.left_active, combined)
                step += ((order + 1) * flops.dense_matvec(pieces, terms.d) + flops.vector_op(pieces, order + 1)
                         + flops.dense_matvec(terms.active.size, pieces) + flops.vector_op(terms.active.size))
            if self.reduced_load is not None:  # (the full load's: a constant K's projection keeps no affine load)
                force += self.reduced_load @ functions.load[order]
                step += flops.dense_matvec(m, self.reduced_load.shape[1]) + flops.vector_op(m)
            if reduced.damped:
                force -= reduced.damping @ derivatives[order + 1]
                step += flops.dense_matvec(m, m) + flops.vector_op(m)
            # a sample that diverged (growing modes) gets NaN, as in the direct form; the others their values
            finite = np.all(np.isfinite(force), axis=0)
            derivative = np.full_like(force, np.nan)
            derivative[:, finite] = reduced.mass_factor.solve(force[:, finite])
            derivatives.append(derivative)
            work += k * (step + flops.dense_solve(m))
        self.counter.add("solve", work)
        return derivatives

    def coefficients(self, functions: "TimeFunctions", *c: np.ndarray) -> np.ndarray:
        """``x(t)`` and its time derivatives, shape (orders, r, k), in the order of the columns of ``R``.

        ``functions``: the time functions at the samples (:func:`time_functions`);
        ``c`` holds ``c, c', ..., c^(orders + 1)`` (each m x k): ``orders`` is 1
        (``x`` alone) or 3 (``x, x', x''``).
        """
        directions, system = self.directions, self.directions.system
        stiffness = directions.stiffness
        orders, k = len(c) - 2, c[0].shape[1]
        parts, work = [], 0.0
        if functions.load is not None:
            parts.append(functions.load[:orders])
        elif not system.load_free:
            parts.append(np.concatenate([np.ones((1, 1, k)), np.zeros((orders - 1, 1, k))]))
        if functions.outer is not None:
            parts.append(self._rank_one_coefficients(functions.outer, c, orders))
            pieces = stiffness.n_terms * stiffness.d
            work += k * orders * (flops.dense_matvec(pieces, self.basis.shape[1] + 2)
                                  + (flops.dense_matvec(stiffness.active.size, pieces) if directions.on_active else 0))
        parts.append(-np.stack(c[2:2 + orders]))  # M Q
        if system.damped:
            parts.append(-np.stack(c[1:1 + orders]))  # C Q
        parts.append(-np.stack(c[:orders]))  # K_c Q
        if functions.theta is not None:
            parts.append(_matrix_term_coefficients(functions.theta, c))
            work += k * orders * flops.vector_op(functions.theta.shape[1] * self.basis.shape[1])
        self.counter.add("solve", work)
        return np.concatenate(parts, axis=1)

    def _rank_one_coefficients(self, outer: np.ndarray, c, orders: int) -> np.ndarray:
        """``w_j = -k_j (g_j g_j^T B_j^T Q c)^(o)`` by Leibniz, shape (orders, J d, k).

        On the active DOF ``sum_j A_j w_j`` instead, (orders, |A|, k), where they are fewer.
        """
        stiffness = self.directions.stiffness
        k = outer.shape[1]
        # b_j^(l) = B_j^T Q c^(l), shape (orders, k, J, d)
        along = np.einsum("jcm,lmk->lkjc", self.right_projected, np.stack(c[:orders]))
        out = np.stack([_leibniz(outer, along, order) for order in range(orders)])
        out *= -stiffness.weights[None, None, :, None]
        if self.directions.on_active:  # sum_j A_j w_j on the active DOF
            return np.einsum("ajc,okjc->oak", stiffness.left_active, out)
        return out.reshape(orders, k, -1).transpose(0, 2, 1)


@dataclass(frozen=True)
class TimeFunctions:
    """The time functions of ``K(t)`` and ``p(t)`` and their derivatives at some samples, evaluated once.

    Attributes
    ----------
    outer : ndarray, shape (o, k, J, d, d), or None
        ``d^l (g_j g_j^T) / dt^l`` of the rank-one terms.
    load : ndarray, shape (o, L, k), or None
        ``d^l phi / dt^l`` of an affine load.
    theta : ndarray, shape (1, I, k), or None
        ``theta`` of the matrix terms (values only: their quasi-static part is not projected).
    """

    outer: np.ndarray | None
    load: np.ndarray | None
    theta: np.ndarray | None


def time_functions(system: SecondOrderSystem, times: np.ndarray, order: int, counter: FlopCounter) -> TimeFunctions:
    """:class:`TimeFunctions` of ``system`` at ``times`` (s), derivatives up to ``order`` (0: the values alone)."""
    stiffness, load = system.affine_stiffness, system.affine_load
    k = times.size
    outer = phi = theta = None
    work = 0.0
    if stiffness is not None and stiffness.n_terms:
        outer = stiffness.outer_derivatives(times, order)
        work += k * stiffness.directions_flops
    if load is not None:
        phi = load.weight_derivatives(times, order)
        work += k * load.weights_flops
    if stiffness is not None and stiffness.matrix_terms is not None:  # (values only: no quasi-static part projects)
        terms = stiffness.matrix_terms
        theta = np.array([terms.coefficients_at(float(t)) for t in times]).T[None]
        work += k * terms.coefficients_flops
    counter.add("solve", work)
    return TimeFunctions(outer, phi, theta)


def _leibniz(outer: np.ndarray, along: np.ndarray, order: int) -> np.ndarray:
    """``sum_l binom(order, l) O_j^(l) b_j^(order-l)`` of ``outer`` (o, k, J, d, d) and ``along`` (o, k, J, d).

    The ``order``-th derivative of the rank-one terms' ``g_j g_j^T b_j`` by Leibniz's rule, (k, J, d).
    """
    out = np.zeros(along.shape[1:])
    for level in range(order + 1):
        out += comb(order, level) * np.einsum("kjcd,kjd->kjc", outer[level], along[order - level])
    return out


def _matrix_term_coefficients(theta: np.ndarray, c) -> np.ndarray:
    """``-theta_i c`` for ``theta`` (1, I, k): shape (1, I m, k)."""
    k = theta.shape[2]
    return -(theta[0].T[:, :, None] * c[0].T[:, None, :]).reshape(1, k, -1).transpose(0, 2, 1)
