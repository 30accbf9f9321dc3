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

from math import factorial

import numpy as np

from . import flops
from .flops import FlopCounter
from .projection import ReducedModel
from .quasi_static import mass_half_cholesky, quasi_static_for
from .residual import ResidualSamples
from .spans import TransformedColumns
from .systems import SecondOrderSystem

__all__ = ["ProjectedResidual", "ResidualDirections", "projectable"]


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

    Raises
    ------
    ValueError
        If ``system`` is not :func:`projectable`.
    """

    def __init__(self, system: SecondOrderSystem, counter: FlopCounter, quasi_static: bool = True) -> None:
        if not projectable(system):
            raise ValueError("the projected residual needs a constant or affine K and a zero, constant or affine "
                             f"load, got {system!r}")
        self.system = system
        self.stiffness, self.load = system.affine_stiffness, system.affine_load
        self.mass_half = mass_half_cholesky(system)
        counter.add("solve", self.mass_half.factor_flops)
        parts = []
        if self.load is not None:
            parts.append(np.asarray(self.load.vectors, dtype=float))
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
        blocks = [system.mass @ basis]
        transformed = [half.times(basis)]  # U_M^-T (M Q) = U_M Q: no solve
        work = flops.matvec(system.mass, m) + half.times_flops(m)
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
        columns = np.hstack(blocks)
        self.span = directions.span.copy()
        self.span.extend(np.hstack(transformed))
        work += self.span.factor()
        self.right_projected = None
        if stiffness is not None and stiffness.n_terms:  # B_j^T Q on the active rows, (J, d, m)
            self.right_projected = np.einsum("ajc,am->jcm", stiffness.right_active, basis[stiffness.active])
            work += flops.dense_matmat(stiffness.n_terms * stiffness.d, stiffness.active.size, m)
        counter.add("solve", work)
        self.quasi_static = None
        if directions.quasi_static is not None:
            self.quasi_static = directions.quasi_static.copy()
            self.quasi_static.extend(columns, counter)
            self.quasi_static.factor(counter)

    def evaluate(self, times, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray) -> ResidualSamples:
        """The residual samples of the error bound at the times ``times`` (s) of reduced states (columns)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        orders = 3 if self.quasi_static is not None else 1
        x = self.coefficients(times, *self._reduced_derivatives(times, c, c_dot, c_ddot, orders))
        rate = self.span.norms(x[0])
        self.counter.add("solve", self.span.norm_flops(times.size))
        if self.quasi_static is None:
            return ResidualSamples(rate, np.zeros_like(rate), np.full_like(rate, np.inf), None, None)
        sigma = self.quasi_static.sigma(times, x, self.counter)
        static, drive = self.quasi_static.norms(times, x, sigma, self.counter)
        return ResidualSamples(rate, static, drive, None, None,
                               lambda j: self.quasi_static.state(x[:, :, j], sigma[:, :, j]))

    def _reduced_derivatives(self, times: np.ndarray, c, c_dot, c_ddot, orders: int) -> list[np.ndarray]:
        """``c, c', ..., c^(orders + 1)`` (each m x k): the jerk and snap from the window's reduced equations."""
        derivatives = [np.atleast_2d(c), np.atleast_2d(c_dot), np.atleast_2d(c_ddot)]
        reduced = self.model.system
        m = self.basis.shape[1]
        for order in range(1, orders):  # M_r c^(o+2) = p_r^(o) - sum_l binom(o, l) K_r^(l) c^(o-l) - C_r c^(o+1)
            force = np.zeros((m, times.size))
            for j, time in enumerate(times):
                time = float(time)
                if not reduced.load_constant:
                    force[:, j] += reduced.load_derivative_at(time, order)
                for level in range(order + 1):
                    if level and reduced.time_invariant:
                        break
                    stiffness = reduced.stiffness_at(time) if level == 0 else \
                        reduced.stiffness_derivative_at(time, level)
                    force[:, j] -= _binomial(order, level) * (stiffness @ derivatives[order - level][:, j])
            if reduced.damped:
                force -= reduced.damping @ derivatives[order + 1]
            derivatives.append(reduced.mass_factor.solve(force))
            self.counter.add("solve", times.size * ((order + 2) * flops.dense_matvec(m, m) + flops.dense_solve(m)))
        return derivatives

    def coefficients(self, times: np.ndarray, *c: np.ndarray) -> np.ndarray:
        """``x(t)`` and its time derivatives, shape (orders, r, k), in the order of the columns of ``R``.

        ``c`` holds ``c, c', ..., c^(orders + 1)`` (each m x k): ``orders`` is 1
        (``x`` alone) or 3 (``x, x', x''``).
        """
        directions, system = self.directions, self.directions.system
        stiffness, load = directions.stiffness, directions.load
        orders, k = len(c) - 2, times.size
        parts, work = [], 0.0
        if load is not None:
            if orders == 1:
                parts.append(load.weights_for(times).T[None])
            else:
                series = np.array([load.weight_series(float(time), orders - 1) for time in times])  # (k, o, L)
                parts.append(_from_series(series))
            work += k * load.weights_flops
        elif not system.load_free:
            parts.append(np.concatenate([np.ones((1, 1, k)), np.zeros((orders - 1, 1, k))]))
        if stiffness is not None and stiffness.n_terms:
            parts.append(self._rank_one_coefficients(times, c, orders))
            pieces = stiffness.n_terms * stiffness.d
            work += k * orders * (stiffness.directions_flops + flops.dense_matvec(pieces, self.basis.shape[1] + 2)
                                  + (flops.dense_matvec(stiffness.active.size, pieces) if directions.on_active else 0))
        parts.append(-np.stack(c[2:2 + orders]))  # M Q
        if system.damped:
            parts.append(-np.stack(c[1:1 + orders]))  # C Q
        parts.append(-np.stack(c[:orders]))  # K_c Q
        if stiffness is not None and stiffness.matrix_terms is not None:
            parts.append(self._matrix_term_coefficients(times, c, orders))
            work += k * orders * flops.vector_op(stiffness.matrix_terms.count * self.basis.shape[1])
        self.counter.add("solve", work)
        return np.concatenate(parts, axis=1)

    def _rank_one_coefficients(self, times: np.ndarray, c, orders: int) -> np.ndarray:
        """``w_j = -k_j (g_j g_j^T B_j^T Q c)^(o)`` by Leibniz, shape (orders, J d, k).

        On the active DOF ``sum_j A_j w_j`` instead, (orders, |A|, k), where they are fewer.
        """
        stiffness = self.directions.stiffness
        k = times.size
        # b_j^(l) = B_j^T Q c^(l), shape (orders, k, J, d)
        along = np.einsum("jcm,lmk->lkjc", self.right_projected, np.stack(c[:orders]))
        if orders == 1:
            g = stiffness.directions_for(times)  # (k, J, d)
            outer = [np.einsum("kjc,kjd->kjcd", g, g)]
        else:
            series = np.array([np.asarray(stiffness.outer_series(float(time), orders - 1), dtype=float)[:orders]
                               for time in times])  # (k, o, J, d, d)
            outer = [series[:, level] * factorial(level) for level in range(orders)]
        out = np.zeros((orders, k, stiffness.n_terms, stiffness.d))
        for order in range(orders):
            for level in range(order + 1):
                out[order] += _binomial(order, level) * np.einsum("kjcd,kjd->kjc", outer[level], along[order - level])
        out *= -stiffness.weights[None, None, :, None]
        if self.directions.on_active:  # sum_j A_j w_j on the active DOF
            return np.einsum("ajc,okjc->oak", stiffness.left_active, out)
        return out.reshape(orders, k, -1).transpose(0, 2, 1)

    def _matrix_term_coefficients(self, times: np.ndarray, c, orders: int) -> np.ndarray:
        """``-(theta_i c)^(o)`` by Leibniz, shape (orders, I m, k)."""
        terms = self.directions.stiffness.matrix_terms
        k, m = times.size, self.basis.shape[1]
        if orders == 1:
            theta = np.array([terms.coefficients_at(float(time)) for time in times])[:, None]  # (k, 1, I)
        else:
            theta = _from_series(np.array([terms.coefficient_series(float(time), orders - 1)
                                           for time in times])).transpose(2, 0, 1)  # (k, o, I)
        out = np.zeros((orders, k, terms.count, m))
        for order in range(orders):
            for level in range(order + 1):
                out[order] += _binomial(order, level) * theta[:, level, :, None] * c[order - level].T[:, None, :]
        return -out.reshape(orders, k, -1).transpose(0, 2, 1)


def _from_series(series: np.ndarray) -> np.ndarray:
    """Normalised Taylor coefficients (k, orders, L) to derivatives (orders, L, k)."""
    orders = series.shape[1]
    scale = np.array([factorial(level) for level in range(orders)], dtype=float)
    return (series * scale[None, :, None]).transpose(1, 2, 0)


def _binomial(n: int, k: int) -> int:
    return factorial(n) // (factorial(k) * factorial(n - k))
