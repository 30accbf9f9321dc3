"""The quasi-static part ``s = K(t)^-1 rho`` of a projected residual, at a cost per sample free of ``n``.

For ``rho = R x(t)`` (:mod:`reducedbasis.projected_residual`) and ``K(t) = K_c + E D(t) E^T``
with rank-one terms on the active DOF ``A`` (``E`` selects them), block
elimination with ``A`` last (:class:`~reducedbasis.linalg.ActiveSetSolver`)
gives constant ``U`` (``U[I] = K_II^-1 R[I]``, ``U[A] = 0``), ``b = R[A] - K_AI U[I]``
and the lift ``V`` (``V[I] = -K_II^-1 K_IA``, ``V[A] = I``), with

    s = U x + V sigma,   S(t) sigma = b x,   S(t) = S_c + D(t)

(``S`` the ``|A| x |A|`` Schur complement). Differentiating ``K s = rho``,
``K' = E D' E^T`` and ``K^-1 E = V S^-1``:

    s'  = U x'  + V sigma',   S sigma'  = b x'  - D' sigma,
    s'' = U x'' + V sigma'',  S sigma'' = b x'' - 2 D' sigma' - D'' sigma.

So with ``Y = [V, U]`` and ``z = [sigma; x]`` (and its derivatives) the
bound's terms are norms of combinations of columns fixed for the window
(:class:`~reducedbasis.spans.TransformedColumns`): ``Y^T K_c Y`` is block
diagonal (``K_c U = R - E b``, ``K_c V = E S_c``), so

    s^T K(t) s = ||R[I] x||_{K_II^-1}^2 + sigma^T S(t) sigma,   s'^T M s' = ||Y z'||_M^2,

and ``||M s'' + C s'||_{M^-1}`` is the norm of ``[M Y, C Y] [z''; z']`` in
``M^-1``. A constant ``K`` is the case ``A`` empty (``U = K^-1 R``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from . import flops
from .active_growth import active_set_solver
from .flops import FlopCounter
from .linalg import HalfCholesky
from .spans import TransformedColumns
from .systems import SecondOrderSystem

__all__ = ["QuasiStatic", "mass_half_cholesky", "quasi_static_projects", "quasi_static_for"]


def mass_half_cholesky(system: SecondOrderSystem) -> HalfCholesky:
    """``M = U^T U`` of ``system``, once for it and its copies (its ``shared`` work)."""
    half, _ = system.shared("mass_half_cholesky", lambda: HalfCholesky(system.mass))
    return half


def quasi_static_projects(system: SecondOrderSystem) -> bool:
    """Whether the quasi-static part of ``system``'s bound projects: a constant ``K``, or symmetric rank-one terms."""
    stiffness = system.affine_stiffness
    return system.time_invariant or (stiffness is not None and stiffness.matrix_terms is None
                                     and stiffness.symmetric)


def quasi_static_for(system: SecondOrderSystem, mass_half: HalfCholesky,
                     counter: FlopCounter) -> "QuasiStatic | None":
    """The :class:`QuasiStatic` of ``system``: constant ``K``, or rank-one terms alone; else None.

    Charges ``counter`` for the factorisation of a constant ``K`` and the lift; that of ``K_II``
    is the :class:`~reducedbasis.active_growth.ActiveGrowthRate`'s, which shares it.
    """
    n = system.n
    if system.time_invariant:
        inner, _ = system.shared("stiffness_half_cholesky", lambda: HalfCholesky(system.stiffness_at(system.t0)))
        counter.add("solve", inner.factor_flops)
        return QuasiStatic(system, mass_half, inner, np.arange(n), np.zeros(0, dtype=int), None,
                           np.zeros((n, 0)), np.zeros((0, 0)), counter)
    if not quasi_static_projects(system):
        return None
    solver = active_set_solver(system)
    factor = solver.inner_factor
    inner = None if factor is None else HalfCholesky(banded=factor)  # (its factorisation: the growth rate's charge)
    return QuasiStatic(system, mass_half, inner, solver.inactive, solver.active, solver.coupling, solver.lift,
                       solver.constant_schur, counter)


class _Directions:
    """Columns of one inner product, transformed, added block by block, and the sizes of the blocks."""

    def __init__(self, n: int) -> None:
        self.columns = TransformedColumns(n)
        self.sizes: list[int] = []

    def copy(self) -> "_Directions":
        other = _Directions.__new__(_Directions)
        other.columns, other.sizes = self.columns.copy(), list(self.sizes)
        return other

    def extend(self, transformed: np.ndarray, size: int) -> None:
        self.columns.extend(transformed)
        self.sizes.append(size)


class QuasiStatic:
    """``s = K(t)^-1 R x`` of a projected residual and the bound's terms (module docstring).

    Parameters
    ----------
    system : SecondOrderSystem
    mass_half : HalfCholesky
        ``M = U_M^T U_M``.
    inner : HalfCholesky or None
        ``K_II = U_K^T U_K`` (``K`` itself when constant; None without inactive DOF).
    inactive, active : ndarray of int
        ``I`` and ``A``.
    coupling : sparse matrix (|A|, |I|) or None
        ``K_AI``.
    lift : ndarray, shape (n, |A|)
        ``V``.
    constant_schur : ndarray, shape (|A|, |A|)
        ``S_c``.
    counter : FlopCounter
        Charged under ``"solve"`` for the lift's products.
    """

    def __init__(self, system: SecondOrderSystem, mass_half: HalfCholesky, inner: HalfCholesky | None,
                 inactive: np.ndarray, active: np.ndarray, coupling, lift: np.ndarray,
                 constant_schur: np.ndarray, counter: FlopCounter) -> None:
        self.system, self.mass_half, self.inner = system, mass_half, inner
        self.inactive, self.active, self.coupling = inactive, active, coupling
        self.constant_schur = constant_schur
        n = system.n
        self.active_size = lift.shape[1]
        self.directions = np.zeros((n, 0))  # Y = [V, U]: s = Y z
        self.elastic = None if inner is None else _Directions(inactive.size)  # R[I] in K_II^-1: U_K^-T R[I]
        self.kinetic = _Directions(n)  # Y in M: U_M Y
        self.drive = _Directions(n) if system.damped else self.kinetic  # [M Y, C Y] in M^-1: [U_M Y, U_M^-T C Y]
        self.b = np.zeros((self.active_size, 0))
        self.columns = 0  # residual directions appended
        self.kept: list[int] = []  # those with a part on the inactive DOF (the others have U = 0): Y's U columns
        if self.active_size:
            self._add_directions(lift, counter)

    def copy(self) -> "QuasiStatic":
        """A copy that a window extends on its own."""
        other = QuasiStatic.__new__(QuasiStatic)
        other.__dict__.update(self.__dict__)
        other.kept = list(self.kept)
        other.elastic = None if self.elastic is None else self.elastic.copy()
        other.kinetic = self.kinetic.copy()
        other.drive = self.drive.copy() if self.system.damped else other.kinetic
        return other

    def _add_directions(self, y: np.ndarray, counter: FlopCounter) -> None:
        """Append the directions ``y`` (n, b) of ``s``."""
        system, half = self.system, self.mass_half
        size = y.shape[1]
        self.directions = np.column_stack([self.directions, y])
        kinetic = half.times(y)
        self.kinetic.extend(kinetic, size)
        work = half.times_flops(size)
        if system.damped:
            self.drive.extend(np.hstack([kinetic, half.inverse_transpose(system.damping @ y)]), size)
            work += flops.matvec(system.damping, size) + half.inverse_transpose_flops(size)
        counter.add("solve", work)

    def extend(self, columns: np.ndarray, counter: FlopCounter) -> None:
        """Append residual directions ``columns`` (n, b): their eliminations and transformed columns.

        A column without a part on the inactive DOF (the active unit vectors of
        the rank-one terms) has ``U = 0`` and ``b`` its active part: no solve,
        and no direction of ``s`` beyond ``V``.
        """
        n, size = columns.shape
        inactive_part = columns[self.inactive]
        kept = np.flatnonzero(np.any(inactive_part != 0, axis=0))
        u = np.zeros((n, kept.size))
        work = 0.0
        if self.inner is not None and kept.size:
            half_solved = self.inner.inverse_transpose(inactive_part[:, kept])
            self.elastic.extend(half_solved, kept.size)
            u[self.inactive] = self.inner.inverse(half_solved)
            work += 2 * self.inner.inverse_transpose_flops(kept.size)
        b = columns[self.active].copy()
        if self.coupling is not None and kept.size:
            b[:, kept] -= self.coupling @ u[self.inactive]
            work += flops.sparse_matvec(self.coupling.nnz) * kept.size
        self.b = np.column_stack([self.b, b])
        self.kept += [self.columns + int(index) for index in kept]
        self.columns += size
        counter.add("solve", work)
        if kept.size:
            self._add_directions(u, counter)

    def _parts(self) -> list[_Directions]:
        return [self.kinetic] + ([self.drive] if self.system.damped else []) + \
            ([] if self.elastic is None else [self.elastic])

    def factor(self, counter: FlopCounter) -> None:
        """Factor the window's transformed columns (after the last :meth:`extend`)."""
        counter.add("solve", sum(part.columns.factor() for part in self._parts()))

    def sigma(self, x: np.ndarray, blocks: np.ndarray | None, counter: FlopCounter):
        """``sigma, sigma', sigma''`` at each sample, (3, |A|, k), and ``S(t)`` there, (k, |A|, |A|).

        ``x``: ``x, x', x''`` (3, r, k); ``blocks``: ``D, D', D''`` at the
        samples (3, k, |A|, |A|; None without active DOF).
        """
        a, k = self.active_size, x.shape[2]
        out = np.zeros((3, a, k))
        if not a:
            return out, np.zeros((k, 0, 0))
        bx = np.einsum("ar,ork->oak", self.b, x)
        schur = self.constant_schur[None] + blocks[0]
        for j in range(k):
            factor = la.cho_factor(schur[j])
            first, second = blocks[1, j], blocks[2, j]
            # (check_finite off: a diverged window's NaN states give NaN terms, as the direct form's)
            out[0, :, j] = la.cho_solve(factor, bx[0, :, j], check_finite=False)
            out[1, :, j] = la.cho_solve(factor, bx[1, :, j] - first @ out[0, :, j], check_finite=False)
            out[2, :, j] = la.cho_solve(factor, bx[2, :, j] - 2 * first @ out[1, :, j] - second @ out[0, :, j],
                                        check_finite=False)
        pieces = self.system.affine_stiffness.n_terms * self.system.affine_stiffness.d
        counter.add("solve", k * (3 * flops.dense_matmat(a, pieces, a) + flops.dense_cholesky(a)
                                  + 3 * flops.dense_solve(a) + 3 * flops.dense_matvec(a, a)
                                  + flops.dense_matmat(a, self.b.shape[1], 3)))
        return out, schur

    def _z(self, sigma: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The coefficients of ``Y = [V, U]`` for ``sigma`` (a, ...) and ``x`` (r, ...)."""
        kept = x[self.kept]
        return np.concatenate([sigma, kept]) if self.active_size else kept

    def _drive_z(self, sigma: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The drive's coefficients: per block ``[z''; z']`` when damped, ``z''`` when not."""
        second = self._z(sigma[2], x[2])
        if not self.system.damped:
            return second
        first = self._z(sigma[1], x[1])
        parts, start = [], 0
        for size in self.drive.sizes:
            parts += [second[start:start + size], first[start:start + size]]
            start += size
        return np.concatenate(parts)

    def norms(self, x: np.ndarray, sigma: np.ndarray, schur: np.ndarray, counter: FlopCounter):
        """``(||(s, s')||_E, ||M s'' + C s'||_{M^-1})`` per sample, from :meth:`sigma`'s results."""
        k, a = x.shape[2], self.active_size
        elastic = np.zeros(k) if self.elastic is None else self.elastic.columns.norms(x[0][self.kept]) ** 2
        if a:
            elastic += np.einsum("ak,kab,bk->k", sigma[0], schur, sigma[0])
        z1 = self._z(sigma[1], x[1])
        static = np.sqrt(np.maximum(elastic, 0.0) + self.kinetic.columns.norms(z1) ** 2)
        drive = self.drive.columns.norms(self._drive_z(sigma, x))
        parts = [self.kinetic, self.drive] + ([] if self.elastic is None else [self.elastic])
        work = sum(part.columns.norm_flops(k) for part in parts)
        counter.add("solve", work + k * (flops.dense_matvec(a, a) + flops.vector_op(max(a, 1), 2)))
        return static, drive

    def state(self, x: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, s')`` (n-vectors) of one sample's ``x`` (3, r) and ``sigma`` (3, |A|): products of order ``n``."""
        s = self.directions @ self._z(sigma[0], x[0])
        s_dot = self.directions @ self._z(sigma[1], x[1])
        return s, s_dot
