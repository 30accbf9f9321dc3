"""Gauss--Legendre collocation for ``M u'' + C u' + K(t) u = p(t)``, every step at once.

The structure's motion is prescribed, so ``K(t)`` and ``p(t)`` are known
before the run: a collocation method needs them only at its stage times,
which are known as soon as the steps are. :func:`collocate` evaluates
``M^{-1} K`` and ``M^{-1} p`` at every stage time of every step in one pass
(:func:`stage_operators`), solves every step's stage equations in one batched
LAPACK call, and is left with a linear recurrence ``x_{k+1} = Phi_k x_k +
psi_k`` on ``x = [u, v]`` of ``2 n`` numbers per step. There is no
per-right-hand-side Python call, which is what an adaptive Runge--Kutta
method pays on a small system (about 50 us per evaluation of the crane's
acceleration, against microseconds of arithmetic).

The method: the ``s``-stage Gauss--Legendre collocation (order ``2 s``,
A-stable, symplectic for an undamped constant system) written for the
second-order system. With stage accelerations ``F_i``,

    U_i = u_0 + c_i h v_0 + h^2 sum_k (A^2)_ik F_k,   V_i = v_0 + h sum_k A_ik F_k,
    M F_i = p(t_i) - K(t_i) U_i - C V_i,              t_i = t_0 + c_i h,

    u_1 = u_0 + h v_0 + h^2 sum_k (b^T A)_k F_k,      v_1 = v_0 + h sum_k b_k F_k,

which is the Gauss Runge--Kutta method applied to the first-order form
(``docs/methods.md``, "Collocation"). Steps end on the output times and are
no longer than ``phase / omega_max`` (``omega_max`` the largest
``|lambda|^(1/2)`` of ``M^{-1} K(t_0)`` plus the largest ``|lambda|`` of
``M^{-1} C``): the per-step error of the stage polynomial is then about
``(omega_max h)^(2 s + 1)`` times the method's error constant.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import flops
from .flops import FlopCounter
from .linalg import as_dense
from .systems import SecondOrderSystem
from .trajectory import Trajectory, check_finite, check_times

__all__ = ["GaussLegendre", "gauss_legendre", "StageOperators", "stage_operators", "constant_pieces_flops", "collocate",
           "COLLOCATION_STAGES", "COLLOCATION_PHASE"]

#: Stages of the default method (order 8).
COLLOCATION_STAGES = 4
#: Largest ``omega_max h`` of a step (rad): with 4 stages a relative error of about 1e-12 per step.
COLLOCATION_PHASE = 0.4
#: Entries of the stage matrices ``(s n)^2`` per step times steps solved in one batch (32 MB of
#: float64): a stiff system's many steps go in blocks instead of one array that outgrows memory.
COLLOCATION_BLOCK = 2**22


@dataclass(frozen=True)
class GaussLegendre:
    """The Butcher tableau of the ``s``-stage Gauss--Legendre method on [0, 1].

    Attributes
    ----------
    c : ndarray, shape (s,)
        Nodes (fractions of the step).
    A : ndarray, shape (s, s)
        ``A_ij = int_0^{c_i} l_j``, ``l_j`` the Lagrange polynomials of the nodes.
    b : ndarray, shape (s,)
        Weights.
    """

    c: np.ndarray
    A: np.ndarray
    b: np.ndarray

    @property
    def stages(self) -> int:
        """Number ``s`` of stages."""
        return self.c.size


@lru_cache(maxsize=8)
def gauss_legendre(stages: int) -> GaussLegendre:
    """The ``stages``-stage Gauss--Legendre tableau (``ValueError`` unless 1 <= stages <= 8).

    The nodes and weights are numpy's Gauss--Legendre quadrature mapped to
    [0, 1]; ``A`` integrates the Lagrange basis of the nodes exactly.
    """
    if isinstance(stages, bool) or int(stages) != stages or not 1 <= stages <= 8:
        raise ValueError(f"stages must be an integer in [1, 8], got {stages!r}")
    x, w = np.polynomial.legendre.leggauss(int(stages))
    c, b = (x + 1.0) / 2.0, w / 2.0
    powers = np.arange(c.size)
    vandermonde = c[:, None] ** powers                       # V_ik = c_i^k
    integrated = c[:, None] ** (powers + 1) / (powers + 1)   # int_0^{c_i} tau^k
    return GaussLegendre(c=c, A=np.linalg.solve(vandermonde.T, integrated.T).T, b=b)


@dataclass(frozen=True)
class StageOperators:
    """``M^{-1} K(t)`` and ``M^{-1} p(t)`` at many times, and the constant ``M^{-1} C``.

    Attributes
    ----------
    stiffness : ndarray, shape (T, n, n)
        ``M^{-1} K(t_k)`` (1/s^2).
    load : ndarray, shape (T, n), or None
        ``M^{-1} p(t_k)`` (m/s^2); None for a load-free system.
    damping : ndarray, shape (n, n), or None
        ``M^{-1} C`` (1/s); None for an undamped system.
    flops : float
        Their per-time cost by the flop model (the model's scalar functions
        at their declared ``directions_flops``, ``weights_flops`` included;
        the constant pieces, ``M^{-1}`` and ``M^{-1} K_c`` say, are
        :func:`constant_pieces_flops`).
    """

    stiffness: np.ndarray
    load: np.ndarray | None
    damping: np.ndarray | None
    flops: float


@dataclass(frozen=True)
class _ConstantPieces:
    """What :func:`stage_operators` needs that does not change in time, formed once per system.

    ``stiffness``: ``M^{-1} K_c`` (affine terms) or ``M^{-1} K`` (constant
    ``K``), None for another time-dependent ``K``; ``left``: ``k_j M^{-1} A_j``
    and ``right``: ``B_j`` on every row, (n, J, d); ``load``: ``M^{-1} P``
    (affine load); ``damping``: ``M^{-1} C``; ``inverse``: ``M^{-1}``;
    ``flops``: their cost.
    """

    inverse: np.ndarray
    stiffness: np.ndarray | None
    left: np.ndarray | None
    right: np.ndarray | None
    load: np.ndarray | None
    damping: np.ndarray | None
    flops: float


def _constant_pieces(system: SecondOrderSystem) -> _ConstantPieces:
    n = system.n
    inverse = system.mass_factor.solve(np.eye(n))
    work = system.mass_factor.solve_flops(n)
    terms, stiffness, left, right = system.affine_stiffness, None, None, None
    if terms is not None and terms.n_terms and terms.matrix_terms is None:
        j_d = terms.n_terms * terms.d
        left, right = terms.full_vectors()
        left = (inverse @ left.reshape(n, j_d)).reshape(n, terms.n_terms, terms.d) * terms.weights[None, :, None]
        stiffness = inverse @ as_dense(terms.constant)
        work += flops.dense_matmat(n, n, n + j_d)
    elif system.time_invariant:
        stiffness = inverse @ as_dense(system.stiffness_at(system.t0))
        work += flops.dense_matmat(n, n, n)
    load = None
    if system.affine_load is not None:
        load = inverse @ system.affine_load.vectors
        work += flops.dense_matmat(n, n, load.shape[1])
    damping = None if not system.damped else inverse @ as_dense(system.damping)
    if damping is not None:
        work += flops.dense_matmat(n, n, n)
    return _ConstantPieces(inverse, stiffness, left, right, load, damping, work)


def _pieces(system: SecondOrderSystem) -> _ConstantPieces:
    """The constant pieces of ``system``, formed once for it and its ``with_state`` copies."""
    return system.shared("collocation_pieces", lambda: _constant_pieces(system))[0]


def constant_pieces_flops(system: SecondOrderSystem) -> float:
    """Flops of forming ``M^{-1}`` and the constant pieces of :func:`stage_operators` (charged once per run)."""
    return _pieces(system).flops


def stage_operators(system: SecondOrderSystem, times: np.ndarray) -> StageOperators:
    """:class:`StageOperators` of ``system`` at ``times`` (s), shape (T,).

    ``M^{-1}`` and the constant pieces are dense matrices (the operators are
    dense anyway) formed once for the system and its
    :meth:`~reducedbasis.systems.SecondOrderSystem.with_state` copies; their
    cost is :func:`constant_pieces_flops`, which :func:`collocate` charges to
    every run, so that a run's count does not depend on the runs before it.
    Affine terms are evaluated at all times in one call where the model
    gives its functions on arrays (``directions_many``, ``weights_many``)
    and assembled by batched products
    (``M^{-1} K_c + sum_j (k_j M^{-1} A_j g_j)(B_j g_j)^T``); other
    time-dependent operators are evaluated time by time.
    """
    n, count = system.n, times.size
    pieces = _pieces(system)
    work = 0.0
    terms = system.affine_stiffness
    if pieces.left is not None:
        g = terms.directions_for(times)                                           # (T, J, d)
        z_left = np.einsum("njd,tjd->tnj", pieces.left, g)
        z_right = np.einsum("njd,tjd->tnj", pieces.right, g)
        stiffness = pieces.stiffness[None] + z_left @ np.swapaxes(z_right, 1, 2)
        work += count * (terms.directions_flops + 2 * terms.n_terms * flops.dense_matvec(n, terms.d)
                         + flops.dense_matmat(n, terms.n_terms, n) + flops.vector_op(n * n))
    elif pieces.stiffness is not None:
        stiffness = np.broadcast_to(pieces.stiffness, (count, n, n))
    else:
        stiffness = np.stack([pieces.inverse @ as_dense(system.stiffness_at(float(t))) for t in times])
        work += count * flops.dense_matmat(n, n, n)
    load = None
    if pieces.load is not None:
        load = system.affine_load.weights_for(times) @ pieces.load.T
        work += count * (system.affine_load.weights_flops + flops.dense_matvec(n, pieces.load.shape[1]))
    elif not system.load_free:
        load = np.stack([system.load_at(float(t)) for t in times]) @ pieces.inverse.T
        work += count * flops.dense_matvec(n, n)
    return StageOperators(stiffness=np.asarray(stiffness), load=load, damping=pieces.damping, flops=work)


def _omega_max(operators: StageOperators) -> float:
    """``max |lambda(M^{-1} K(t_0))|^(1/2) + max |lambda(M^{-1} C)|`` (rad/s)."""
    omega = float(np.sqrt(np.max(np.abs(np.linalg.eigvals(operators.stiffness[0])))))
    if operators.damping is not None:
        omega += float(np.max(np.abs(np.linalg.eigvals(operators.damping))))
    return omega


def _steps(system: SecondOrderSystem, times: np.ndarray,
           phase: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Steps ending on every output time, each at most ``phase / omega_max`` long.

    Returns the steps' start times and sizes (s), the index of the step after
    which each output time is reached (0: ``t0`` itself) and the flops.
    """
    start = stage_operators(system, np.array([system.t0]))
    omega = _omega_max(start)
    ends = np.concatenate([[system.t0], times])
    intervals = np.diff(ends)
    longest = np.inf if omega == 0 else phase / omega
    pieces = np.where(intervals > 0, np.ceil(intervals / longest), 0).astype(int)
    first = np.cumsum(pieces) - pieces                      # the first step of each interval
    local = np.arange(int(pieces.sum())) - np.repeat(first, pieces)
    sizes = np.repeat(intervals / np.maximum(pieces, 1), pieces)
    starts = np.repeat(ends[:-1], pieces) + sizes * local
    work = start.flops + (1 + system.damped) * flops.symmetric_eig(system.n)  # one eigvals per matrix
    return starts, sizes, np.cumsum(pieces), work


def collocate(system: SecondOrderSystem, times, *, stages: int = COLLOCATION_STAGES,
              phase: float = COLLOCATION_PHASE, counter: FlopCounter | None = None,
              category: str = "full") -> Trajectory:
    """The response of ``system`` at ``times`` by ``stages``-stage Gauss--Legendre collocation.

    Parameters
    ----------
    system : SecondOrderSystem
        Dense operators of size ``n`` are formed at every stage time: meant
        for small and reduced systems (n up to a few hundred).
    times : array_like
        Output times (s), non-decreasing, not before ``system.t0``.
    stages : int
        Stages ``s`` (order ``2 s``), 1 to 8.
    phase : float
        Largest ``omega_max h`` of a step (rad), > 0.
    counter : FlopCounter, optional
        Charged the run's flops under ``category``.

    Returns
    -------
    Trajectory
        ``u``, ``v`` and ``a = M^{-1}(p - K u - C v)`` at ``times``; method
        ``"gauss<s>"``; flops by the flop model (stage operators, one LU of
        order ``n s`` per step with ``2 n`` right-hand sides, one more with a
        load, the recurrence, the accelerations).

    Raises
    ------
    ValueError
        For ``times`` before ``system.t0`` or not non-decreasing, a ``stages``
        outside [1, 8] or a ``phase`` that is not a positive number.
    FloatingPointError
        If the response is not finite (a growing mode blew it up).
    """
    tableau = gauss_legendre(stages)
    if isinstance(phase, bool) or not (np.isfinite(phase) and phase > 0):
        raise ValueError(f"phase must be a positive number, got {phase!r}")
    times = check_times(times, system.t0)
    n, s = system.n, tableau.stages
    starts, sizes, reached, work = _steps(system, times, float(phase))
    work += constant_pieces_flops(system)
    states = np.empty((sizes.size + 1, 2 * n))
    states[0] = np.concatenate([system.u0, system.v0])
    block = max(1, COLLOCATION_BLOCK // (s * n) ** 2)
    for first in range(0, sizes.size, block):
        last = min(first + block, sizes.size)
        stage_times = starts[first:last, None] + sizes[first:last, None] * tableau.c[None, :]
        operators = stage_operators(system, stage_times.ravel())
        maps, offsets, step_work = _step_maps(operators, sizes[first:last], tableau)
        with np.errstate(over="ignore", invalid="ignore"):  # a blow-up is reported below, by name
            for k in range(last - first):
                states[first + k + 1] = maps[k] @ states[first + k] + offsets[k]
        work += operators.flops + step_work
    check_finite(states[-1, :n], states[-1, n:], f"collocation (gauss{s})")
    u, v = states[reached, :n].T.copy(), states[reached, n:].T.copy()
    accelerations = _accelerations(system, times, u, v)
    work += sizes.size * (flops.dense_matvec(2 * n, 2 * n) + flops.vector_op(2 * n)) + accelerations[1]
    if counter is not None:
        counter.add(category, work)
    return Trajectory(t=times, u=u, v=v, a=accelerations[0], method=f"gauss{s}", flops=work)


def _step_maps(operators: StageOperators, sizes: np.ndarray,
               tableau: GaussLegendre) -> tuple[np.ndarray, np.ndarray, float]:
    """Every step's ``Phi_k`` (2n x 2n) and ``psi_k`` (2n) from its stage equations, batched.

    One LU of order ``s n`` per step, solved for ``2 n`` right-hand sides
    (``u0``, ``v0``), one more with a load.
    """
    s, steps, n = tableau.stages, sizes.size, operators.stiffness.shape[-1]
    h = sizes[:, None, None, None, None]
    stiffness = operators.stiffness.reshape(steps, s, n, n)                   # M^{-1} K at the stages
    A, A2 = tableau.A, tableau.A @ tableau.A
    eye = np.eye(n)
    # stage matrix, blocks (i, k): delta_ik I + h^2 (A^2)_ik M^{-1}K_i + h A_ik M^{-1}C
    blocks = h**2 * A2[None, :, None, :, None] * stiffness[:, :, :, None, :]
    if operators.damping is not None:
        blocks = blocks + h * A[None, :, None, :, None] * operators.damping[None, None, :, None, :]
    blocks = blocks + np.eye(s)[None, :, None, :, None] * eye[None, None, :, None, :]
    matrix = blocks.reshape(steps, s * n, s * n)
    # right-hand sides, affine in (u0, v0): -M^{-1}K_i u0, -(c_i h M^{-1}K_i + M^{-1}C) v0, M^{-1}p_i
    rhs_u = -stiffness
    rhs_v = -sizes[:, None, None, None] * tableau.c[None, :, None, None] * stiffness
    if operators.damping is not None:
        rhs_v = rhs_v - operators.damping[None, None]
    columns = [rhs_u, rhs_v]
    if operators.load is not None:
        columns.append(operators.load.reshape(steps, s, n, 1))
    rhs = np.concatenate(columns, axis=3).reshape(steps, s * n, -1)
    solution = np.linalg.solve(matrix, rhs).reshape(steps, s, n, -1)         # F = X [u0, v0, 1]
    beta, b = tableau.b @ A, tableau.b
    h = sizes[:, None, None]
    position = h**2 * np.einsum("k,tknc->tnc", beta, solution)
    velocity = h * np.einsum("k,tknc->tnc", b, solution)
    maps = np.zeros((steps, 2 * n, 2 * n))
    maps[:, :n, :n], maps[:, :n, n:] = eye + position[..., :n], h * eye + position[..., n:2 * n]
    maps[:, n:, :n], maps[:, n:, n:] = velocity[..., :n], eye + velocity[..., n:2 * n]
    offsets = np.zeros((steps, 2 * n))
    if operators.load is not None:
        offsets[:, :n], offsets[:, n:] = position[..., 2 * n], velocity[..., 2 * n]
    nrhs = rhs.shape[2]
    work = steps * (flops.dense_lu(s * n) + flops.dense_solve(s * n, nrhs) + s * s * flops.vector_op(n * n, 2)
                    + 2 * s * flops.vector_op(n * nrhs, 2))
    return maps, offsets, work


def _accelerations(system: SecondOrderSystem, times: np.ndarray, u: np.ndarray,
                   v: np.ndarray) -> tuple[np.ndarray, float]:
    """``M^{-1}(p - K u - C v)`` at ``times`` (columns of ``u``, ``v``) and its flops."""
    operators = stage_operators(system, times)
    a = -np.einsum("tij,jt->it", operators.stiffness, u)
    if operators.damping is not None:
        a -= operators.damping @ v
    if operators.load is not None:
        a += operators.load.T
    n = system.n
    return a, operators.flops + times.size * (flops.dense_matvec(n, n) * (2 if system.damped else 1)
                                             + flops.vector_op(n, 2))
