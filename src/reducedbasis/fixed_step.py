"""Fixed-step integrators of the Newmark family: Newmark and generalized-alpha.

One stepping loop (:func:`_step_family`) serves both: Newmark's method is
the member with ``alpha_m = alpha_f = 0``, generalized-alpha (Chung &
Hulbert 1993) the one whose four parameters follow from ``rho_inf``.

For ``M u'' + K(t) u = p(t)`` the step from ``t_k`` to ``t_{k+1} = t_k + h``
solves the balance at the intermediate points

    M a_{k+1-alpha_m} + [K u]_{k+1-alpha_f} = p_{k+1-alpha_f},
    x_{k+1-alpha} = (1 - alpha) x_{k+1} + alpha x_k,

with Newmark's updates ``u_{k+1} = u_k + h v_k + h^2 ((1/2 - beta) a_k + beta a_{k+1})``,
``v_{k+1} = v_k + h ((1 - gamma) a_k + gamma a_{k+1})``. The elastic and
external forces are interpolated (``[K u]_{k+1-alpha_f} = (1 - alpha_f) K_{k+1} u_{k+1}
+ alpha_f K_k u_k``), so a time-varying ``K`` needs ``K`` only at the step
points. One parameter, the spectral radius at infinity ``rho_inf`` in
[0, 1], fixes the others for second-order accuracy and optimal dissipation:

    alpha_m = (2 rho_inf - 1) / (rho_inf + 1),  alpha_f = rho_inf / (rho_inf + 1),
    gamma = 1/2 - alpha_m + alpha_f,             beta = (1 - alpha_m + alpha_f)^2 / 4.

``rho_inf = 1`` is the (non-dissipative) trapezoidal rule; ``rho_inf < 1``
damps the modes with ``omega h >> 1`` by the factor ``rho_inf`` per step while
the resolved ones lose only ``O((omega h)^3)`` of their amplitude per step.
That is what a stiff truss needs when a step in the load (the crane's
prescribed acceleration at t = 0) excites every mode: the unresolved high
modes are damped out within a few steps instead of ringing, undamped and
with the wrong frequency, for the whole run.

A damped system ``M u'' + C u' + K(t) u = p(t)`` interpolates ``[C v + K u]``
the same way (Chung & Hulbert's form); for ``C = 0`` every operation is the
undamped one.

Each step solves once with ``S_{k+1} = (1 - alpha_m) M + (1 - alpha_f) gamma h C
+ (1 - alpha_f) beta h^2 K(t_{k+1})``.
The integrators accept any :class:`~reducedbasis.interface.StructuralSystem`
and leave how to the system (its ``effective_solver``): a
:class:`~reducedbasis.systems.SecondOrderSystem` factorises ``S`` once for
constant ``K`` and at every step otherwise
(:class:`~reducedbasis.linalg.RefactorisingSolver`); an
:class:`~reducedbasis.affine.AffineSystem` keeps one factorisation for the
whole run and updates a small Schur complement (sparse,
:class:`~reducedbasis.linalg.ActiveSetSolver`) or uses the Woodbury identity
(reduced, dense, :class:`~reducedbasis.linalg.WoodburySolver`). A dense
float64 ``AffineSystem`` (a reduced window) is stepped by precomputed affine
step maps instead (:mod:`reducedbasis.step_maps`): the same scheme, one small
matrix product per step; a small dense undamped system with constant ``K``
and load by powers of its one step map, a few matrix products for the whole run.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass

import numpy as np

from . import flops
from .flops import FlopCounter
from .integrators import Trajectory
from .interface import StructuralSystem, missing_members
from .step_maps import applies as step_maps_apply
from .step_maps import constant_applies, constant_step_powers, step_maps
from .trajectory import check_finite

__all__ = ["check_fixed_step", "generalized_alpha", "generalized_alpha_parameters", "newmark", "Storage"]

STATES = ("u", "v", "a")


def check_fixed_step(step: float, n_steps: int, output_every: int) -> None:
    """Validate the arguments of a fixed-step integrator (``ValueError`` naming each)."""
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step must be a positive number, got {step}")
    if int(n_steps) != n_steps or n_steps < 1:
        raise ValueError(f"n_steps must be a positive integer, got {n_steps}")
    if int(output_every) != output_every or output_every < 1 or n_steps % output_every:
        raise ValueError(
            f"output_every must be a positive integer dividing n_steps={n_steps}, got {output_every}"
        )


def generalized_alpha_parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """``(alpha_m, alpha_f, beta, gamma)`` of Chung & Hulbert for ``rho_inf``.

    Parameters
    ----------
    rho_inf : float
        Spectral radius of the amplification matrix as ``omega h -> infinity``,
        ``0 <= rho_inf <= 1``.

    Examples
    --------
    >>> generalized_alpha_parameters(1.0)  # the trapezoidal rule
    (0.5, 0.5, 0.25, 0.5)
    """
    if not (np.isfinite(rho_inf) and 0.0 <= rho_inf <= 1.0):
        raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf}")
    alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    alpha_f = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (1.0 - alpha_m + alpha_f) ** 2
    return alpha_m, alpha_f, beta, gamma


@dataclass(frozen=True)
class Storage:
    """What a fixed-step run keeps of its states, and where (``keep``, ``out``, ``on_sample`` of :func:`newmark`)."""

    keep: tuple[str, ...]
    out: Mapping[str, np.ndarray]
    on_sample: Callable[[float, dict[str, np.ndarray]], None] | None

    @classmethod
    def of(cls, keep: Collection[str], out: Mapping[str, np.ndarray] | None,
           on_sample: Callable | None) -> Storage:
        """The checked options (``ValueError`` naming ``keep``, ``out`` or ``on_sample`` otherwise)."""
        if (isinstance(keep, str) or not isinstance(keep, Collection)
                or not all(isinstance(name, str) for name in keep)):
            raise ValueError(f"keep must be a collection of names among {STATES}, got {keep!r}")
        kept = tuple(name for name in STATES if name in keep)
        if len(kept) != len(keep):
            raise ValueError(f"keep must name each of {STATES} at most once, got {keep!r}")
        if out is not None and not isinstance(out, Mapping):
            raise ValueError(f"out must be a mapping of state names to arrays, got {type(out).__name__}")
        out = dict(out or {})
        if not set(out) <= set(kept):
            raise ValueError(f"out may only hold arrays for the kept states {kept}, got {sorted(out)}")
        if on_sample is not None and not callable(on_sample):
            raise ValueError(f"on_sample must be callable, got {type(on_sample).__name__}")
        return cls(kept, out, on_sample)

    def arrays(self, n_out: int, n: int, dtype: np.dtype) -> dict[str, np.ndarray]:
        """Per kept state its ``(n_out, n)`` sample-major array: the caller's from ``out``, or a new one."""
        arrays = {}
        for name in self.keep:
            if name not in self.out:
                arrays[name] = np.empty((n_out, n), dtype=dtype)
                continue
            array = self.out[name]
            if (not isinstance(array, np.ndarray) or array.shape != (n_out, n) or array.dtype != dtype
                    or not array.flags.writeable):
                raise ValueError(f"out[{name!r}] must be a writable {dtype} array of shape ({n_out}, {n}), got "
                                 f"{type(array).__name__} {getattr(array, 'shape', None)} "
                                 f"{getattr(array, 'dtype', None)}")
            arrays[name] = array
        return arrays

    def record(self, arrays: dict[str, np.ndarray], j: int, t: float, u, v, a) -> None:
        """Store (and stream) output sample ``j`` at time ``t`` (s)."""
        states = {"u": u, "v": v, "a": a}
        for name, array in arrays.items():
            array[j] = states[name]
        if self.on_sample is not None:
            self.on_sample(t, states)

    def trajectory(self, arrays: dict[str, np.ndarray], times: np.ndarray, method: str,
                   work: float) -> Trajectory:
        """The result: each kept state as the ``(n, n_out)`` view of its array, the others ``None``."""
        fields = {name: (arrays[name].T if name in arrays else None) for name in STATES}
        return Trajectory(times, fields["u"], fields["v"], fields["a"], method, work)


def _check_system(system) -> None:
    """``ValueError`` naming ``system`` and its type unless it is a :class:`StructuralSystem`."""
    if not isinstance(system, StructuralSystem):
        raise ValueError(
            "system must implement the operator interface reducedbasis.interface.StructuralSystem "
            f"(e.g. a SecondOrderSystem or an AffineSystem), got {type(system).__name__} "
            f"(missing {missing_members(system)})"
        )


def generalized_alpha(
    system: StructuralSystem,
    step: float,
    n_steps: int,
    rho_inf: float = 0.9,
    output_every: int = 1,
    a0=None,
    counter: FlopCounter | None = None,
    category: str = "full",
    keep: Collection[str] = ("u",),
    out: Mapping[str, np.ndarray] | None = None,
    on_sample: Callable[[float, dict[str, np.ndarray]], None] | None = None,
) -> Trajectory:
    """Integrate ``M u'' + K(t) u = p(t)`` by the generalized-alpha method.

    Parameters
    ----------
    system : StructuralSystem
        E.g. a :class:`~reducedbasis.systems.SecondOrderSystem` or an
        :class:`~reducedbasis.affine.AffineSystem`: any object with the
        operator interface :class:`~reducedbasis.interface.StructuralSystem`.
        Starts at ``system.t0`` (s) from ``system.u0`` (m), ``system.v0``
        (m/s); its precision (``dtype``) is kept throughout.
    step : float
        Time step ``h`` (s), > 0.
    n_steps : int
        Number of steps, >= 1.
    rho_inf : float
        Spectral radius at infinity, in [0, 1] (1: trapezoidal rule, no
        numerical damping; 0: the high modes are annihilated in one step).
    output_every : int
        Keep every ``output_every``-th step (and the initial state); must
        divide ``n_steps``.
    a0 : array_like, optional
        Initial acceleration (m/s^2); by default the consistent
        ``M^{-1}(p(t0) - K(t0) u0)``.
    counter : FlopCounter, optional
        Charged under ``category``.
    keep : collection of str
        Which of ``"u"``, ``"v"``, ``"a"`` to store at the output times;
        displacements only by default. The others are ``None`` in the result.
    out : mapping of str to array, optional
        Where to store them instead of fresh arrays: per kept name a writable
        array of shape ``(n_out, n)`` (sample-major, e.g. an ``np.memmap`` for
        a run larger than memory), ``n_out = n_steps // output_every + 1``;
        the result's field is its transposed view.
    on_sample : callable, optional
        Called as ``on_sample(t, states)`` at each output time with the dict
        ``{"u": ..., "v": ..., "a": ...}`` of the current vectors, whatever
        ``keep`` says (valid only during the call): a stream instead of, or
        beside, storage (``keep=()`` stores nothing).

    Returns
    -------
    Trajectory
        The kept ``u``, ``v``, ``a`` at ``t0 + j * output_every * step``
        (``(n, n_out)``, time last); method ``"generalized_alpha"``;
        ``flops`` from the flop model (setup, factorisations and every step).

    Raises
    ------
    ValueError
        Naming the argument: ``system`` not a ``StructuralSystem``, or a bad
        ``step``, ``n_steps``, ``output_every``, ``rho_inf``, ``a0``, ``keep``
        or ``out``.
    FloatingPointError
        The response is not finite: the run blew up.

    Examples
    --------
    >>> import numpy as np
    >>> from reducedbasis.systems import SecondOrderSystem
    >>> system = SecondOrderSystem(np.eye(1), np.array([[4.0]]), u0=[1.0])
    >>> run = generalized_alpha(system, np.pi / 400, 200, rho_inf=1.0)
    >>> round(float(run.u[0, -1]), 4)  # cos(2 t) at t = pi / 2
    -1.0
    """
    alpha_m, alpha_f, beta, gamma = generalized_alpha_parameters(rho_inf)
    return _step_family(system, step, n_steps, alpha_m, alpha_f, beta, gamma, output_every, a0,
                        counter, category, "generalized_alpha", Storage.of(keep, out, on_sample))


def newmark(
    system: StructuralSystem,
    step: float,
    n_steps: int,
    output_every: int = 1,
    beta: float = 0.25,
    gamma: float = 0.5,
    counter: FlopCounter | None = None,
    category: str = "full",
    keep: Collection[str] = ("u",),
    out: Mapping[str, np.ndarray] | None = None,
    on_sample: Callable[[float, dict[str, np.ndarray]], None] | None = None,
) -> Trajectory:
    """Newmark integration with a fixed step (average acceleration by default).

    Each step solves ``(M + beta h^2 K_{k+1}) a_{k+1} = p_{k+1} - K_{k+1} u~``
    with the predictor ``u~ = u_k + h v_k + h^2 (1/2 - beta) a_k``: the member
    ``alpha_m = alpha_f = 0`` of the family of :func:`generalized_alpha`.
    Sparse matrices stay sparse; for constant ``K`` the effective matrix is
    factorised once, for time-varying ``K`` at every step. Average
    acceleration (``beta = 1/4, gamma = 1/2``) is unconditionally stable and
    second-order accurate.

    Parameters
    ----------
    system : StructuralSystem
        E.g. a :class:`~reducedbasis.systems.SecondOrderSystem` or an
        :class:`~reducedbasis.affine.AffineSystem`; starts at ``system.t0``
        (s) from ``system.u0`` (m), ``system.v0`` (m/s).
    step : float
        Time step ``h`` (s), > 0.
    n_steps : int
        Number of steps, >= 1.
    output_every : int, optional
        Keep every ``output_every``-th step (and the initial state).
    beta, gamma : float, optional
        Newmark parameters.
    counter : FlopCounter, optional
        Charged under ``category``.
    keep, out, on_sample :
        What to store and where, or to stream, as for :func:`generalized_alpha`.

    Returns
    -------
    Trajectory
        The kept states at ``t0 + k * output_every * step``; method ``"newmark"``.

    Raises
    ------
    ValueError
        Naming the argument: ``system`` not a ``StructuralSystem``, or a bad
        ``step``, ``n_steps``, ``output_every``, ``beta``, ``gamma``, ``keep``
        or ``out``.
    FloatingPointError
        The response is not finite: the run blew up.

    Examples
    --------
    >>> import numpy as np
    >>> from reducedbasis.systems import SecondOrderSystem
    >>> system = SecondOrderSystem(np.eye(1), np.array([[4.0]]), u0=[1.0])
    >>> run = newmark(system, np.pi / 400, 200)
    >>> round(float(run.u[0, -1]), 4)  # cos(2 t) at t = pi / 2
    -1.0
    """
    if not (0 < beta <= 0.5 and 0 < gamma <= 1):
        raise ValueError(f"beta, gamma must satisfy 0 < beta <= 1/2, 0 < gamma <= 1, got {beta}, {gamma}")
    return _step_family(system, step, n_steps, 0.0, 0.0, beta, gamma, output_every, None,
                        counter, category, "newmark", Storage.of(keep, out, on_sample))


def _step_family(system, step: float, n_steps: int, alpha_m: float, alpha_f: float, beta: float,
                 gamma: float, output_every: int, a0, counter: FlopCounter | None, category: str,
                 name: str, storage: Storage) -> Trajectory:
    """The stepping loop of the Newmark family (module docstring); ``name`` labels the run."""
    _check_system(system)
    check_fixed_step(step, n_steps, output_every)
    n_steps, output_every = int(n_steps), int(output_every)
    dtype = np.dtype(system.dtype)
    n = system.n
    if a0 is not None:
        a0 = np.asarray(a0, dtype=dtype)
        if a0.shape != (n,) or not np.all(np.isfinite(a0)):
            raise ValueError(f"a0 must be a finite vector of shape ({n},), got shape {a0.shape}")
    n_out = n_steps // output_every + 1
    arrays = storage.arrays(n_out, n, dtype)
    times = float(system.t0) + float(step) * np.arange(0, n_steps + 1, output_every)
    # Small dense systems: batched step maps (affine K(t)) or powers of the one step map (constant K, p).
    maps = step_maps if step_maps_apply(system) else constant_step_powers if constant_applies(system) else None
    if maps is not None:
        _, u_out, v_out, a_out, work = maps(system, step, n_steps, alpha_m, alpha_f, beta, gamma, output_every, a0)
        check_finite(u_out[:, -1], v_out[:, -1], name)
        for j, t in enumerate(times):
            storage.record(arrays, j, float(t), u_out[:, j], v_out[:, j], a_out[:, j])
        if counter is not None:
            counter.add(category, work)
        return storage.trajectory(arrays, times, name, work)
    real = dtype.type
    h = real(step)
    t0 = real(system.t0)
    damped = getattr(system, "damped", False)  # (damping is optional in the interface)
    if damped:
        solver = system.effective_solver(1.0 - alpha_m, (1.0 - alpha_f) * beta * float(step) ** 2,
                                         (1.0 - alpha_f) * gamma * float(step))
    else:
        solver = system.effective_solver(1.0 - alpha_m, (1.0 - alpha_f) * beta * float(step) ** 2)
    work = solver.factor_flops
    # Step times, computed once: the same values reach every evaluation, so a
    # system may tabulate its scalar functions of time for all of them at once.
    step_times = [t0 + k * h for k in range(n_steps + 1)]
    work += system.tabulate(step_times)
    per_time = system.per_time_flops

    u = np.array(system.u0, dtype=dtype)
    v = np.array(system.v0, dtype=dtype)
    force = system.load(step_times[0]) - system.stiffness_apply(step_times[0], u)  # p - K u (- C v)
    work += system.load_flops + system.stiffness_apply_flops + flops.vector_op(n)
    if damped:
        force = force - system.damping_apply(v)
        work += system.damping_apply_flops + flops.vector_op(n)
    if a0 is None:
        a = np.asarray(system.mass_solve(force), dtype=dtype)
        work += system.mass_solve_flops()
    else:
        a = a0
    interpolated = alpha_m != 0 or alpha_f != 0  # Newmark's method needs no interpolation
    mass_a = system.mass_apply(a) if interpolated else None
    work += system.mass_apply_flops if interpolated else 0.0

    storage.record(arrays, 0, float(times[0]), u, v, a)
    c_u, c_v = real(float(step) ** 2 * (0.5 - beta)), real(float(step) * (1.0 - gamma))
    c_ua, c_va = real(beta * float(step) ** 2), real(gamma * float(step))
    w_new, w_old, w_mass = real(1.0 - alpha_f), real(alpha_f), real(alpha_m)
    for k in range(1, n_steps + 1):
        t = step_times[k]
        u_pred = u + h * v + c_u * a
        v_pred = v + c_v * a
        load = system.load(t)
        rhs = load - system.stiffness_apply(t, u_pred)
        if damped:
            rhs = rhs - system.damping_apply(v_pred)
        if interpolated:
            rhs = w_new * rhs + w_old * force - w_mass * mass_a
        try:
            a = np.asarray(solver.solve(t, rhs), dtype=dtype)
        except (ValueError, FloatingPointError):  # a solve refuses a right-hand side that overflowed: say so
            check_finite(rhs, v_pred, name)
            raise
        u = u_pred + c_ua * a
        v = v_pred + c_va * a
        if interpolated:
            force = load - system.stiffness_apply(t, u)
            if damped:
                force = force - system.damping_apply(v)
            mass_a = system.mass_apply(a)
        if k % output_every == 0:
            j = k // output_every
            storage.record(arrays, j, float(times[j]), u, v, a)
    if interpolated:
        per_step = (2 * system.stiffness_apply_flops + system.mass_apply_flops + flops.vector_op(n, 12))
    else:
        per_step = system.stiffness_apply_flops + flops.vector_op(n, 8)
    if damped:
        per_step += (2 if interpolated else 1) * (system.damping_apply_flops + flops.vector_op(n))
    work += n_steps * (per_step + system.load_flops + solver.solve_flops() + per_time)
    check_finite(u, v, name)
    if counter is not None:
        counter.add(category, work)
    return storage.trajectory(arrays, times, name, work)

