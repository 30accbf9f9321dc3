"""Reduced bases, all chosen by one rank-revealing selector.

Every method produces candidate vectors in its own order and hands them to
the selector of :mod:`reducedbasis.selector`, which keeps the first ``m``
linearly independent ones (``docs/methods.md``, "Candidates and rank").

Methods (``BASIS_METHODS``): ``path_derivatives`` (Noor), ``snapshots`` (the
paper's suggested method), ``ritz`` (Wilson-Yuan-Dickens load-dependent Ritz
vectors), ``modal`` (lowest eigenvectors), ``guyan`` (Guyan-Irons static
condensation) and ``pod`` (proper orthogonal decomposition of given
snapshots).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from math import comb

import numpy as np
import scipy.sparse as sp

from . import flops
from .eigen import lowest_modes, uses_shift_invert
from .flops import FlopCounter
from .integrators import Trajectory, integrate
from .linalg import as_dense, factorize, symmetry_defect
from .pod import pod_modes
from .selector import BasisSelection, IndependentSetSelector, select_basis
from .systems import SecondOrderSystem
from .tolerances import SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL, SYMMETRY_TOL

__all__ = [
    "path_derivatives",
    "snapshots",
    "ritz",
    "modal",
    "guyan",
    "pod",
    "pod_modes",
    "guyan_masters",
    "BASIS_METHODS",
]

def _check_size(system: SecondOrderSystem, m) -> None:
    if isinstance(m, bool) or int(m) != m or not 1 <= m <= system.n:
        raise ValueError(f"m must be an integer with 1 <= m <= n = {system.n}, got {m}")


def _check_state(system: SecondOrderSystem, u, v):
    u = system.u0 if u is None else np.asarray(u, dtype=float)
    v = system.v0 if v is None else np.asarray(v, dtype=float)
    if u.shape != (system.n,) or v.shape != (system.n,):
        raise ValueError(f"u and v must have shape ({system.n},), got {u.shape}, {v.shape}")
    return u, v


def _path_derivative_candidates(system, t0, u, v, counter) -> Iterator[np.ndarray]:
    """``u^(0) = u``, ``u^(1) = v``, ``u^(j+2) = M^{-1}(p^(j) - C u^(j+1) - sum_i C(j,i) K^(i) u^(j-i))``."""
    derivatives = [u, v]
    yield u
    yield v
    stiffness_terms: list = []
    j = 0
    while True:
        orders = 1 if system.time_invariant else j + 1
        while len(stiffness_terms) < orders:
            stiffness_terms.append(system.stiffness_derivative_at(t0, len(stiffness_terms)))
        force = system.load_derivative_at(t0, j).copy()
        for i in range(orders):
            force -= comb(j, i) * (stiffness_terms[i] @ derivatives[j - i])
            if counter is not None:
                counter.add("basis", flops.matvec(stiffness_terms[i]) + flops.vector_op(system.n))
        if system.damped:
            force -= system.damping @ derivatives[j + 1]
            if counter is not None:
                counter.add("basis", system.damping_apply_flops + flops.vector_op(system.n))
        derivative = system.mass_factor.solve(force)
        if counter is not None:
            counter.add("basis", system.mass_factor.solve_flops())
        derivatives.append(derivative)
        yield derivative
        j += 1


def path_derivatives(system: SecondOrderSystem, m: int, t0: float | None = None, u=None, v=None,
                     *, counter: FlopCounter | None = None, **options) -> BasisSelection:
    """Noor's path derivatives: the state and its time derivatives at ``t0``.

    ``u^(0) = u``, ``u^(1) = v`` and, differentiating ``M u'' + C u' + K u = p``
    (Leibniz rule for a time-varying ``K``; ``C`` is constant),
    ``u^(j+2) = M^{-1}(p^(j) - C u^(j+1) - sum_{i<=j} C(j,i) K^(i) u^(j-i))``
    (binomial coefficients ``C(j,i)``; the damping term is absent for an
    undamped system).
    Load and stiffness derivatives come from the system (exact, never finite
    differences). Dependent derivatives are skipped and the next one taken.

    Parameters
    ----------
    system : SecondOrderSystem
    m : int
        Basis size.
    t0 : float, optional
        Expansion time (s); ``system.t0`` by default.
    u, v : array_like, optional
        State at ``t0`` (m, m/s); the system's initial state by default.
    counter : FlopCounter, optional
        Charged under ``"basis"``.
    **options
        Passed to :class:`IndependentSetSelector` (``tol``, ``context``, ...).

    Examples
    --------
    >>> from reducedbasis.models.spring_mass import spring_mass_system
    >>> selection = path_derivatives(spring_mass_system(), 5)
    >>> selection.statuses.count("dependent")  # K^2 e1 lies in span{e1, e3, K e1}
    1
    """
    t0 = system.t0 if t0 is None else float(t0)
    u, v = _check_state(system, u, v)
    candidates = _path_derivative_candidates(system, t0, u, v, counter)
    return select_basis(candidates, system.n, m, method="path_derivatives", counter=counter, **options)


def _snapshot_candidates(system, t0, u, v, dt, chunk, counter, rtol, atol_relative,
                         integrator=None, integration="dop853"):
    """Deflections at ``t0 + i dt``, integrated ``chunk`` snapshots at a time."""
    yield u
    state_u, state_v, start = u, v, t0
    while True:
        segment = system.with_state(state_u, state_v, t0=start)
        times = start + dt * np.arange(1, chunk + 1)
        if integrator is not None:
            trajectory = integrator(segment, times, counter)
        else:
            trajectory = integrate(segment, times, rtol, atol_relative, counter=counter,
                                   category="basis", integration=integration)
        yield from trajectory.u.T
        state_u, state_v, start = trajectory.u[:, -1], trajectory.v[:, -1], float(times[-1])


def snapshots(system: SecondOrderSystem, m: int, dt: float, t0: float | None = None, u=None, v=None,
              *, reference: Trajectory | None = None, rtol: float = SNAPSHOT_RTOL,
              atol_relative: float = SNAPSHOT_ATOL_RELATIVE, counter: FlopCounter | None = None,
              integrator: Callable[..., Trajectory] | None = None, integration: str = "dop853",
              **options) -> BasisSelection:
    """The paper's suggested basis: deflections ``u(t0 + i dt)``, ``i = 0, 1, ...``.

    By default the unreduced system (with its damping, if any) is restarted
    from the state ``(u, v)`` at ``t0`` and integrated for the few ``dt``
    needed: exactly for a constant load-free system, otherwise with DOP853 at ``rtol`` and an
    absolute tolerance ``atol_relative`` times the segment's largest
    ``|u|`` (``docs/methods.md``, "Error control of restarted segments"). With ``reference`` the snapshots are read
    from that (unreduced) trajectory instead, at times that must lie on its
    grid.

    Parameters
    ----------
    system : SecondOrderSystem
    m : int
        Basis size.
    dt : float
        Snapshot spacing (s), > 0.
    t0, u, v :
        Start time (s) and state; the system's by default.
    reference : Trajectory, optional
        Source of the snapshots instead of a restart.
    rtol, atol_relative : float
        Error control of restarted segments.
    counter : FlopCounter, optional
        Charged under ``"basis"`` (segments included).
    integrator : callable, optional
        ``integrator(segment, times, counter) -> Trajectory``: integrates
        restarted segments instead of the default (e.g. a fixed-step
        generalized-alpha run for a stiff system, where DOP853 is hopeless).
        ``segment`` is the system restarted at the segment's start, ``times``
        the snapshot times (a multiple of ``dt`` after it); it must charge
        ``counter`` (if not None) under ``"basis"``. Segments then hold
        ``m - 1`` snapshots after a non-zero start (which is the first
        candidate), ``m`` after a zero one.
    integration : {"dop853", "gauss"}
        Without ``integrator``: what :func:`~reducedbasis.integrators.integrate`
        runs on a segment it cannot propagate exactly (``"gauss"``:
        collocation; ``rtol``, ``atol_relative`` then unused).
    **options
        Passed to :class:`IndependentSetSelector`.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number, got {dt}")
    t0 = system.t0 if t0 is None else float(t0)
    u, v = _check_state(system, u, v)
    if reference is not None:
        candidates = _reference_candidates(reference, t0, dt)
    else:
        chunk = m if not np.any(u) else max(1, m - 1)  # the start itself is a candidate
        candidates = _snapshot_candidates(system, t0, u, v, dt, chunk, counter, rtol, atol_relative,
                                          integrator, integration)
    return select_basis(candidates, system.n, m, method="snapshots", counter=counter, **options)


def _reference_candidates(reference: Trajectory, t0: float, dt: float) -> Iterator[np.ndarray]:
    spacing = np.min(np.diff(reference.t)) if reference.t.size > 1 else 1.0
    i = 0
    while True:
        t = t0 + i * dt
        j = int(np.searchsorted(reference.t, t - 1e-9 * spacing))
        if j >= reference.t.size:
            return
        if abs(reference.t[j] - t) > 1e-9 * spacing:
            raise ValueError(
                f"dt = {dt}: snapshot time {t} is not on the reference trajectory's grid"
            )
        yield reference.u[:, j]
        i += 1


def ritz(system: SecondOrderSystem, m: int, t0: float | None = None, u=None, v=None,
         *, counter: FlopCounter | None = None, **options) -> BasisSelection:
    """Load-dependent Ritz vectors (Wilson, Yuan & Dickens 1982), M-orthonormal.

    A block Krylov sequence of ``K^{-1} M`` started from ``K^{-1} f`` for the
    starting loads ``f``: the load ``p(t0)`` if it is non-zero; otherwise
    ``M u`` and ``M v`` (the inertial loads of the state), preceded, for an
    affine load ``p(t) = P phi(t)`` that is zero at ``t0`` (e.g. a ramp), by
    its spatial vectors ``P_j`` (Wilson's vectors are built from the load's
    spatial distribution). Each kept
    vector ``x`` spawns the next candidate ``K^{-1} M x`` (first in, first
    out), which is M-orthogonalised by the selector. ``K(t0)`` must be
    non-singular. Damping ``C`` is not used: the vectors are Wilson's, of
    ``(K, M)`` and the load, as in the classical damped use of Ritz vectors.
    """
    t0 = system.t0 if t0 is None else float(t0)
    u, v = _check_state(system, u, v)
    stiffness = system.stiffness_at(t0)
    factor = factorize(stiffness)
    mass = system.mass
    selector = IndependentSetSelector(system.n, m, inner=mass, method="ritz", counter=counter, **options)
    load = system.load_at(t0)
    if np.any(load != 0):
        starts = [load]
    elif system.affine_load is not None and np.any(system.affine_load.vectors != 0):
        starts = [*system.affine_load.vectors.T, mass @ u, mass @ v]
    else:
        starts = [mass @ u, mass @ v]
    if counter is not None:
        counter.add("basis", factor.factor_flops + flops.matvec(mass, len(starts)))
    queue = list(starts)
    while queue and not (selector.done or selector.exhausted):
        candidate = factor.solve(queue.pop(0))
        if counter is not None:
            counter.add("basis", factor.solve_flops())
        if selector.offer(candidate):
            queue.append(mass @ selector.kept[-1])
            if counter is not None:
                counter.add("basis", flops.matvec(mass))
    return selector.result()


def modal(system: SecondOrderSystem, m: int, t0: float | None = None, u=None, v=None,
          *, counter: FlopCounter | None = None, points: int = 1, span: float = 0.0,
          modes: dict | None = None, **options) -> BasisSelection:
    """The ``m`` lowest eigenvectors of ``(K(t0), M)``, M-orthonormal; or of several ``K(t)`` of a window.

    :func:`~reducedbasis.eigen.lowest_modes`: a dense generalised symmetric
    eigensolver (``scipy.linalg.eigh``), or for a sparse system above
    :data:`~reducedbasis.eigen.DENSE_EIGEN_MAX_N` DOF ``eigsh`` in
    shift-invert mode (no dense ``n x n`` matrix). ``u`` and ``v`` are not
    used. Damping ``C`` is not used either: these are the undamped modes
    (they diagonalise a proportional ``C``; a non-proportional one couples
    them through the projected ``Q^T C Q``).

    With ``points > 1`` and ``span > 0`` (s) the candidates are the lowest
    ``ceil(m / points)`` modes of ``K(t)`` at each of the ``points`` times
    ``t0 + i span / (points - 1)``, time by time: a prescribed motion makes
    ``K`` over a window known when it starts, and modes of several of its
    configurations span the deflections of all of them (a basis concatenated
    from several parameter points, as in parametric model reduction). A
    constant ``K`` has one configuration: ``points`` is then 1.

    ``modes`` (a dict, filled in) holds the modes of this ``system`` already
    computed, by time (exactly equal) and count: those asked again are
    reused, read-only, and not charged again. A run hands one to all its
    windows (:func:`~reducedbasis.windows.basis_builder`): with ``span = T``
    a window's last configuration is the next one's first.
    """
    del u, v
    _check_size(system, m)
    points, span = _check_points(points, span)
    if modes is not None and not isinstance(modes, dict):
        raise ValueError(f"modes must be a dict (or None), got {type(modes).__name__}")
    t0 = system.t0 if t0 is None else float(t0)
    if points == 1 or system.time_invariant:
        times, count = [t0], min(m, system.n)
    else:
        times, count = [t0 + span * i / (points - 1) for i in range(points)], min(-(-m // points), system.n)
    candidates = [vector for t in times for vector in _lowest_modes_at(system, t, count, counter, modes).T]
    return select_basis(candidates, system.n, m, inner=system.mass, method="modal", counter=counter, **options)


def _check_points(points, span) -> tuple[int, float]:
    """``points`` (an integer >= 1) and ``span`` (finite, >= 0; > 0 when ``points > 1``), or a ``ValueError``."""
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 1:
        raise ValueError(f"points must be an integer >= 1, got {points!r}")
    if isinstance(span, bool) or not isinstance(span, (int, float, np.floating)) or not (
            np.isfinite(span) and span >= 0):
        raise ValueError(f"span must be a finite time >= 0 (s), got {span!r}")
    if points > 1 and span == 0:
        raise ValueError(f"span must be > 0 (s) with points = {points} > 1, got {span!r}")
    return int(points), float(span)


def _lowest_modes_at(system: SecondOrderSystem, t: float, count: int, counter: FlopCounter | None,
                     modes: dict | None = None) -> np.ndarray:
    """The ``count`` lowest eigenvectors of ``(K(t), M)``, (n, count), their work charged under ``"basis"``.

    Read from ``modes`` if there (uncharged), else computed and kept there.
    """
    key = (float(t), int(count))
    if modes is not None and key in modes:
        return modes[key]
    stiffness = system.stiffness_at(t)
    defect = symmetry_defect(stiffness)
    if defect > SYMMETRY_TOL:
        raise ValueError(f"modal: K(t0 = {t:g} s) is not symmetric (max |K - K^T| / max |K| = {defect:.2g}); "
                         "the modal basis needs a symmetric K")
    work: list[float] = []
    mass = system.mass
    if not uses_shift_invert(stiffness, mass):
        stiffness, mass = as_dense(stiffness), as_dense(mass)
    _, vectors = lowest_modes(stiffness, mass, count, work=work)
    if counter is not None:
        counter.add("basis", sum(work))
    if modes is not None:
        vectors.setflags(write=False)  # shared with the windows that reuse it
        modes[key] = vectors
    return vectors


def guyan_masters(system: SecondOrderSystem, m: int, t0: float | None = None) -> np.ndarray:
    """Master DOF for Guyan reduction: smallest ``k_ii / m_ii``.

    Ratios are rounded to 12 significant digits; ties go to the lowest DOF
    index. Returns the ``m`` indices in ascending order.
    """
    t0 = system.t0 if t0 is None else float(t0)
    ratios = np.asarray(system.stiffness_at(t0).diagonal(), dtype=float) / system.mass.diagonal()
    rounded = np.array([float(f"{ratio:.11e}") for ratio in ratios])
    order = np.lexsort((np.arange(system.n), rounded))
    return np.sort(order[:m])


def guyan(system: SecondOrderSystem, m: int, t0: float | None = None, u=None, v=None,
          *, masters=None, counter: FlopCounter | None = None, **options) -> BasisSelection:
    """Guyan-Irons static condensation onto ``m`` master DOF.

    Column ``j`` of the basis is the static deflection with master ``j`` at
    unit displacement, the other masters fixed and the slaves free:
    ``x_s = -K_ss^{-1} K_sm``. Masters by :func:`guyan_masters` unless given.
    ``u`` and ``v`` are not used; neither is damping ``C`` (the condensation
    is static: ``C`` enters only through the projected ``Q^T C Q``).
    """
    del u, v
    _check_size(system, m)
    t0 = system.t0 if t0 is None else float(t0)
    n = system.n
    if masters is None:
        masters = guyan_masters(system, m, t0)
    masters = np.asarray(masters, dtype=int)
    if masters.shape != (m,) or len(set(masters.tolist())) != m or masters.min() < 0 or masters.max() >= n:
        raise ValueError(f"masters must be {m} distinct DOF indices in [0, {n}), got {masters}")
    slaves = np.setdiff1d(np.arange(n), masters)
    stiffness = sp.csr_matrix(system.stiffness_at(t0)) if system.sparse else as_dense(system.stiffness_at(t0))
    columns = np.zeros((n, m))
    columns[masters, np.arange(m)] = 1.0
    if slaves.size:
        k_ss = stiffness[slaves][:, slaves]
        k_sm = stiffness[slaves][:, masters]
        factor = factorize(k_ss)
        columns[slaves] = -factor.solve(as_dense(k_sm))
        if counter is not None:
            counter.add("basis", factor.factor_flops + factor.solve_flops(m))
    return select_basis(columns.T, n, m, method="guyan", counter=counter, **options)


def pod(system: SecondOrderSystem, m: int, t0: float | None = None, u=None, v=None,
        *, snapshot_matrix=None, counter: FlopCounter | None = None, **options) -> BasisSelection:
    """Proper orthogonal decomposition: leading left singular vectors of ``snapshot_matrix``.

    Not centred. Candidates are ``sigma_i * U[:, i]``, so directions without
    energy are rejected as zero by the selector. ``t0``, ``u``, ``v`` are not
    used: the basis is global (built once from, e.g., the unreduced run).
    Only the leading ``m`` modes are computed (:func:`~reducedbasis.pod.pod_modes`
    with ``count = m``: the method of snapshots when ``n >= k``); the
    singular values are descending, so a candidate after the first zero
    one could only be zero too.
    """
    del t0, u, v
    _check_size(system, m)
    if snapshot_matrix is None:
        raise ValueError("snapshot_matrix is required for the pod basis")
    data = np.asarray(snapshot_matrix, dtype=float)
    if data.ndim != 2 or data.shape[0] != system.n or not np.all(np.isfinite(data)):
        raise ValueError(f"snapshot_matrix must be a finite ({system.n}, k) array, got shape {data.shape}")
    left, singular = pod_modes(data, counter, count=m)
    return select_basis((left * singular).T, system.n, m, method="pod", counter=counter, **options)


BasisMethod = Callable[..., BasisSelection]
BASIS_METHODS: dict[str, BasisMethod] = {
    "path_derivatives": path_derivatives,
    "snapshots": snapshots,
    "ritz": ritz,
    "modal": modal,
    "guyan": guyan,
    "pod": pod,
}
