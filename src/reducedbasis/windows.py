"""The basis-updating reduced simulation (paper section 3, ``docs/methods.md``).

The output grid is ``t_j = t0 + j * step``, ``j = 0 ... samples``. All window
arithmetic is in integer sample indices: the update interval ``T`` and the
backtrack time ``b`` must be whole multiples of ``step``. Window ``w`` owns
the samples ``[w nT, (w + 1) nT)`` (``nT = T / step``), the last window also
the final sample; a sample at an update time belongs to the window that
starts there.

Each window

1. takes the state at its start -- the initial conditions for the first
   window, afterwards the previous window's reduced state at ``t0 - b``;
2. builds its basis from that state (for ``snapshots``: restarting the
   unreduced system there, or reading a reference trajectory);
3. projects the system (standard or mass-normalised form) and transfers the
   state by the Euclidean projection of Eq. 6;
4. integrates the reduced system up to the next update time and
   reconstructs ``u ~ Q c``.

The jump at an update is the new window's value at ``t0`` minus the previous
window's value at ``t0``.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .bases import BASIS_METHODS
from .choices import FORMS
from .flops import FlopCounter
from .grid import TimeGrid
from .integrators import Trajectory, integrate
from .projection import ReducedModel, project
from .run_options import RunOptions
from .selector import DEFAULT_TOL, BasisSelection
from .systems import SecondOrderSystem
from .tolerances import FULL_ATOL_RELATIVE, FULL_RTOL, SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL
from .window_march import FixedPeriod, ReducedStates, Trigger, WholeWindow, march_window

__all__ = [
    "TimeGrid",
    "WindowRecord",
    "ReducedRun",
    "GrowingModeWarning",
    "growing_modes_unwarned",
    "SOURCES",
    "STARTS",
    "GLOBAL_METHODS",
    "STATE_FREE_METHODS",
    "simulate_full",
    "simulate_reduced",
    "basis_builder",
    "check_run_arguments",
    "run_windows",
    "ReducedStates",
    "RunOptions",
]

class GrowingModeWarning(RuntimeWarning):
    """A window's projected system can grow instead of oscillating (warned once per run)."""


@contextlib.contextmanager
def growing_modes_unwarned():
    """Runs inside it do not warn of growing modes: each run counts them (:attr:`ReducedRun.growing_windows`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GrowingModeWarning)
        yield


SOURCES = ("restart", "reference")
#: The state a window's reduced solution starts from (``docs/methods.md``, "Readings").
STARTS = ("reduced", "unreduced")
GLOBAL_METHODS = frozenset({"pod"})  # one basis for the whole run
#: Methods whose basis depends only on K(t0) and M, not on the state: built once per run when K is constant.
STATE_FREE_METHODS = frozenset({"modal", "guyan"})


@dataclass(frozen=True)
class WindowRecord:
    """What one window did.

    Attributes
    ----------
    index : int
        Window number, from 0.
    t0 : float
        Update time: the first output sample of this window (s).
    t_start : float
        Time the basis is built and the reduced solution starts, ``t0 - b`` (s).
    selection : BasisSelection
        The basis and, per candidate tried, its status and residual ratio.
    basis : ndarray, shape (n, m)
        Euclidean-orthonormal basis used in this window.
    u_before, v_before : ndarray or None
        Previous window's state at ``t0`` (None for the first window).
    u_after, v_after : ndarray
        This window's state at ``t0``.
    basis_flops, solve_flops : float
        Operations spent in this window on the basis and on the reduced solve.
    model : ReducedModel or None
        The window's projection of the system onto ``basis``, from its start
        state at ``t_start`` (what its reduced solution solved: the reduced
        accelerations of its outputs are read from it, not projected again).
        Not pickled (it holds the model's functions of time, often local
        closures): a record read back from a pickle has None.
    growing_modes : bool
        Whether the window's projected system had a growing mode at its start
        (:func:`~reducedbasis.projection.has_growing_modes`; the
        mass-normalised form only).
    """

    index: int
    t0: float
    t_start: float
    selection: BasisSelection
    basis: np.ndarray
    u_before: np.ndarray | None
    v_before: np.ndarray | None
    u_after: np.ndarray
    v_after: np.ndarray
    basis_flops: float
    solve_flops: float
    model: ReducedModel | None = field(repr=False, compare=False)
    growing_modes: bool = False

    def __getstate__(self) -> dict:
        """The record without its model, for pickling (see ``model``)."""
        return {**self.__dict__, "model": None}

    @property
    def rank(self) -> int:
        """Basis size."""
        return self.basis.shape[1]

    def jump(self, quantity: Callable[[np.ndarray], float], of: str = "u") -> float:
        """``quantity(new state at t0) - quantity(previous state at t0)``; 0 for window 0.

        ``of`` selects displacement (``"u"``) or velocity (``"v"``).
        """
        if of not in ("u", "v"):
            raise ValueError(f"of must be 'u' or 'v', got {of!r}")
        before = self.u_before if of == "u" else self.v_before
        after = self.u_after if of == "u" else self.v_after
        if before is None:
            return 0.0
        return float(quantity(after) - quantity(before))

    @property
    def jump_norm_u(self) -> float:
        """Jump of ``||u||`` at the update (m)."""
        return self.jump(np.linalg.norm, "u")

    @property
    def jump_norm_v(self) -> float:
        """Jump of ``||u'||`` at the update (m/s)."""
        return self.jump(np.linalg.norm, "v")


@dataclass(frozen=True)
class ReducedRun:
    """A windowed reduced simulation.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output grid (s).
    u, v : ndarray, shape (n, n_t)
        Reconstructed deflections ``Q c`` (m) and velocities (m/s); with an
        ``output`` matrix ``C`` (k, n) of :func:`simulate_reduced`, ``C Q c``
        and ``C Q c'``, shape (k, n_t).
    windows : tuple of WindowRecord
    method, form, source : str
        Basis method, Galerkin form, and the state each basis is built from
        (``"restart"``: the carried reduced state; ``"reference"``: the
        unreduced solution).
    m : int
    T, dt, backtrack : float
        Update interval, snapshot spacing (None when not given), backtrack
        time (s).
    basis_flops, solve_flops : float
        Totals over all windows.
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    windows: tuple[WindowRecord, ...]
    method: str
    m: int
    form: str
    T: float
    dt: float | None
    backtrack: float
    source: str
    basis_flops: float
    solve_flops: float
    start: str = "reduced"

    @classmethod
    def from_windows(cls, grid: TimeGrid, u: np.ndarray, v: np.ndarray, records: list[WindowRecord],
                     method: str, m: int, options: RunOptions, T: float, backtrack: float = 0.0,
                     source: str = "restart", start: str = "reduced") -> ReducedRun:
        """The run of :func:`run_windows`' response and records; the flops are the windows' totals."""
        return cls(t=grid.times, u=u, v=v, windows=tuple(records), method=method, m=int(m), form=options.form,
                   T=float(T), dt=options.recorded_dt, backtrack=float(backtrack), source=source,
                   basis_flops=sum(r.basis_flops for r in records),
                   solve_flops=sum(r.solve_flops for r in records), start=start)

    @property
    def total_flops(self) -> float:
        """Basis plus solve operations."""
        return self.basis_flops + self.solve_flops

    @property
    def growing_windows(self) -> int:
        """Number of windows whose projected system had a growing mode."""
        return sum(window.growing_modes for window in self.windows)


def simulate_full(system: SecondOrderSystem, grid: TimeGrid, rtol: float = FULL_RTOL,
                  atol_relative: float = FULL_ATOL_RELATIVE, counter: FlopCounter | None = None,
                  integration: str = "dop853") -> Trajectory:
    """The unreduced ("actual") response on ``grid``.

    Exact propagation for a constant load-free system, otherwise DOP853 at
    ``rtol`` with the absolute tolerance ``atol_relative`` times the largest
    response, or with ``integration="gauss"`` Gauss--Legendre collocation
    (:func:`~reducedbasis.integrators.integrate`). Flops are charged under ``"full"``.
    """
    _check_grid_start(system, grid)
    return integrate(_own_copy(system), grid.times, rtol, atol_relative, counter=counter, category="full",
                     integration=integration)


def _own_copy(system: SecondOrderSystem) -> SecondOrderSystem:
    """A copy sharing no decomposition with earlier runs, so each run is charged its own.

    Only constant-stiffness systems share decompositions; others are used as given
    (a copy would evaluate K(t0) once more).
    """
    if getattr(system, "time_invariant", False):  # (an AffineSystem's K varies: it has no such flag)
        return system.fresh()
    return system


def _check_grid_start(system: SecondOrderSystem, grid: TimeGrid) -> None:
    if abs(grid.t0 - system.t0) > 1e-12 * max(1.0, abs(system.t0)):
        raise ValueError(f"grid.t0 = {grid.t0} must equal the system's t0 = {system.t0}")


def check_run_arguments(system: SecondOrderSystem, method: str, m: int, grid: TimeGrid, form: str,
                        source: str, dt: float | None, reference: Trajectory | None,
                        start: str = "reduced") -> None:
    """Validate the arguments the fixed and the adaptive schedules share (``ValueError``)."""
    if method not in BASIS_METHODS:
        raise ValueError(f"method must be one of {tuple(BASIS_METHODS)}, got {method!r}")
    if isinstance(m, bool) or int(m) != m or not 1 <= m <= system.n:
        raise ValueError(f"m must be an integer with 1 <= m <= n = {system.n}, got {m}")
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}, got {form!r}")
    if source not in SOURCES:
        raise ValueError(f"source must be one of {SOURCES}, got {source!r}")
    if method == "snapshots" and (dt is None or not (np.isfinite(dt) and dt > 0)):
        raise ValueError(f"dt must be a positive number for snapshots, got {dt}")
    if dt is not None and not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number, got {dt}")
    if start not in STARTS:
        raise ValueError(f"start must be one of {STARTS}, got {start!r}")
    needed = source == "reference" or start == "unreduced"
    if needed and reference is None:
        raise ValueError(f"reference is required when source={source!r}, start={start!r}")
    if not needed and reference is not None:
        raise ValueError("reference is only used with source='reference' or start='unreduced'; "
                         f"got source={source!r}, start={start!r}")
    _check_grid_start(system, grid)
    if reference is not None:
        times = grid.times
        shape_ok = reference.u.shape == (system.n, times.size) and reference.v.shape == reference.u.shape
        if not (shape_ok and reference.t.shape == times.shape
                and np.allclose(reference.t, times, rtol=0, atol=1e-9 * grid.step)):
            raise ValueError(f"reference must be the unreduced run on the grid: (n, n_t) = "
                             f"({system.n}, {times.size}) samples at grid.times, got u {reference.u.shape}")


def basis_builder(system: SecondOrderSystem, method: str, m: int, *, dt: float | None = None,
                  source: str = "restart", reference: Trajectory | None = None,
                  tol: float = DEFAULT_TOL, basis_options: dict | None = None,
                  snapshot_rtol: float = SNAPSHOT_RTOL,
                  snapshot_atol_relative: float = SNAPSHOT_ATOL_RELATIVE,
                  snapshot_integrator: Callable[..., Trajectory] | None = None,
                  snapshot_integration: str = "dop853",
                  ) -> Callable[..., BasisSelection]:
    """The per-window basis construction of a schedule.

    Returns ``build(index, t0, t_start, u, v, counter) -> BasisSelection``:
    the basis of window ``index`` (update time ``t0``, for messages) built
    from the state ``(u, v)`` at ``t_start``. A global method
    (:data:`GLOBAL_METHODS`), and a state-free one (:data:`STATE_FREE_METHODS`)
    of a constant-stiffness system, is built once and reused by every window;
    restarted snapshot segments of a constant system share one modal
    decomposition per run.
    ``snapshot_integrator`` is the ``integrator`` of
    :func:`~reducedbasis.bases.snapshots` (restarted segments),
    ``snapshot_integration`` its ``integration``. With
    ``source="reference"`` snapshots are read from ``reference`` from the
    second window on; the first window starts from the initial conditions in
    every reading, so its snapshots are restarted there, as with
    ``source="restart"``.
    """
    options = dict(basis_options or {})
    if method == "modal":
        options.setdefault("modes", {})  # the run's modes by time: consecutive windows may share a configuration
    if method == "snapshots":
        options.update(dt=dt, rtol=snapshot_rtol, atol_relative=snapshot_atol_relative,
                       reference=reference if source == "reference" else None, integration=snapshot_integration)
        if snapshot_integrator is not None:
            options["integrator"] = snapshot_integrator
    method_function = BASIS_METHODS[method]
    built: list[BasisSelection] = []
    system = _own_copy(system)
    once = method in GLOBAL_METHODS or (method in STATE_FREE_METHODS and getattr(system, "time_invariant", False))

    def build(index: int, t0: float, t_start: float, u, v, counter: FlopCounter) -> BasisSelection:
        if built and once:
            return built[0]
        window_options = options
        if index == 0 and options.get("reference") is not None:
            window_options = {**options, "reference": None}
        selection = method_function(system, m, t0=t_start, u=u, v=v, counter=counter, tol=tol,
                                    context=f"window {index} (t0 = {t0:.10g} s)", **window_options)
        built[:] = [selection]
        return selection

    return build


def run_windows(system: SecondOrderSystem, grid: TimeGrid, form: str,
                build: Callable[..., BasisSelection], integrator, trigger: Trigger,
                back_samples: int = 0, method: str = "reduced", *, start: str = "reduced",
                source: str = "restart", reference: Trajectory | None = None,
                output: np.ndarray | None = None,
                restart_state: Callable[[np.ndarray, np.ndarray, FlopCounter], tuple[np.ndarray, np.ndarray]]
                | None = None,
                ) -> tuple[np.ndarray, np.ndarray, list[WindowRecord]]:
    """The window loop every schedule shares (a fixed period, the residual indicator, the error bound).

    Window ``w`` starts at grid sample ``first`` (0 for the first window,
    afterwards the previous window's ``end``). Its reduced solution starts
    ``back_samples`` earlier (``start = first - back_samples``, 0 for the
    first window). Two choices make the four readings of the paper
    (``docs/methods.md``, "Readings"); the first window starts from the
    initial conditions in all of them:

    - ``start``: the reduced solution starts from the previous window's
      reconstructed state there (``"reduced"``, the only choice available in
      real use) or from the unreduced solution ``reference`` there
      (``"unreduced"``, an error-analysis device: each window's own error);
    - ``source``: ``build`` (:func:`basis_builder`) makes the basis from the
      carried reduced state (``"restart"``) or from the unreduced state
      (``"reference"``).

    The basis is projected in ``form`` and the start state transferred. Then
    :func:`~reducedbasis.window_march.march_window` integrates the window
    with ``integrator`` until ``trigger`` ends it at ``end`` (the sample the
    next window starts at; ``grid.samples`` for the last window), with the
    reconstructed states at samples ``start ... end``, or, with ``output``
    (k, n), :class:`ReducedStates` (then the response holds its ``k``
    outputs only). With ``restart_state``, a window after the first starts
    (and builds its basis) from ``restart_state(u, v, counter)`` of the carried state
    (its work charged to the window's ``counter``)
    instead (a controlled run's corrected restart,
    :meth:`~reducedbasis.bound_trigger.BoundTrigger.restart_state`). The
    window owns the output samples ``first ... end - 1`` (the last window
    also ``end``).

    Returns
    -------
    u, v : ndarray, shape (n, samples + 1) or (k, samples + 1)
        The reconstructed response (or its outputs) on the grid (m, m/s).
    records : list of WindowRecord
    """
    times = grid.times
    last = int(grid.samples)
    u_out = v_out = None  # allocated at the first window: n rows, or the k outputs
    records: list[WindowRecord] = []
    previous = None  # (start index, reconstructed u, v of the previous window)
    first = 0
    while first < last:
        index = len(records)
        begin = first - back_samples if index else 0
        counter = FlopCounter()
        if previous is None:
            carried = unreduced = (system.u0, system.v0)
        else:
            carried = previous[1].state(begin - previous[0])
            if restart_state is not None:
                carried = restart_state(*carried, counter)
            unreduced = None if reference is None else (reference.u[:, begin], reference.v[:, begin])
        u_basis, v_basis = carried if source == "restart" else unreduced
        u_start, v_start = carried if start == "reduced" else unreduced
        t_start = float(times[begin])
        selection = build(index, float(times[first]), t_start, u_basis, v_basis, counter)
        model = project(system, selection.orthonormal(counter), form, u0=u_start, v0=v_start,
                        t0=t_start, counter=counter)
        end, solution = march_window(grid, index, first, begin, model, counter, integrator, trigger, output)
        stop = end + 1 if end == last else end
        u_part, v_part = solution.outputs(slice(first - begin, stop - begin))
        if u_out is None:
            u_out = np.full((u_part.shape[0], last + 1), np.nan)  # every sample must be written below
            v_out = np.full_like(u_out, np.nan)
        u_out[:, first:stop] = u_part
        v_out[:, first:stop] = v_part
        if previous is None:
            before_u = before_v = None
        else:
            before_u, before_v = previous[1].state(first - previous[0])
        after_u, after_v = solution.state(first - begin)
        records.append(WindowRecord(
            index=index, t0=float(times[first]), t_start=t_start, selection=selection,
            basis=model.basis, u_before=before_u, v_before=before_v,
            u_after=after_u, v_after=after_v,
            basis_flops=counter["basis"], solve_flops=counter["solve"],
            growing_modes=model.growing_modes, model=model,
        ))
        previous = (begin, solution)
        first = end
    growing = [record for record in records if record.growing_modes]
    if growing:
        warnings.warn(GrowingModeWarning(
            f"method {method}, {form} form: the projected system has a growing mode (a complex or "
            f"negative eigenvalue) in {len(growing)} of {len(records)} windows, the first at "
            f"t0 = {growing[0].t0:.10g} s"), stacklevel=3)
    if not (np.all(np.isfinite(u_out)) and np.all(np.isfinite(v_out))):
        raise FloatingPointError(f"method {method}: the reduced response is not finite")
    return u_out, v_out, records


def _checked_output(output, n: int) -> np.ndarray | None:
    """``output`` as a float (k, n) matrix (``ValueError`` unless finite and of n columns), or None."""
    if output is None:
        return None
    output = np.asarray(output, dtype=float)
    if output.ndim != 2 or output.shape[1] != n or not np.all(np.isfinite(output)):
        raise ValueError(f"output must be a finite (k, {n}) matrix, got shape {output.shape}")
    return output


def _window_samples(grid: TimeGrid, T: float, backtrack: float) -> tuple[int, int]:
    """``T`` and ``backtrack`` in grid samples (``ValueError`` unless ``0 <= backtrack < T``)."""
    window_samples = grid.count(T, "T")
    if window_samples < 1:
        raise ValueError(f"T must be positive, got {T}")
    back_samples = grid.count(backtrack, "backtrack")
    if back_samples >= window_samples:
        raise ValueError(f"backtrack must be smaller than T = {T}, got {backtrack}")
    return window_samples, back_samples


def simulate_reduced(
    system: SecondOrderSystem,
    method: str,
    m: int,
    grid: TimeGrid,
    T: float,
    *,
    backtrack: float = 0.0,
    source: str = "restart",
    reference: Trajectory | None = None,
    start: str = "reduced",
    segment_integrator: Callable[..., Trajectory] | None = None,
    reduced_integrator: Callable[..., Trajectory] | None = None,
    output: np.ndarray | None = None,
    **options,
) -> ReducedRun:
    """Run the reduced system with the basis rebuilt every ``T``.

    Parameters
    ----------
    system : SecondOrderSystem
        The unreduced system; its initial state starts the first window.
    method : str
        A key of :data:`reducedbasis.bases.BASIS_METHODS`.
    m : int
        Basis size, ``1 <= m <= n``.
    grid : TimeGrid
        Output grid; starts at ``system.t0``.
    T : float
        Update interval (s), a positive whole multiple of ``grid.step``.
    backtrack : float
        ``b`` (s), a whole multiple of ``grid.step``, ``0 <= b < T``: each
        new basis is built from the previous window's state at ``t0 - b``
        and the new reduced solution starts there.
    source : {"restart", "reference"}
        The state each new basis is built from: the carried reduced state
        (snapshots: the unreduced system restarted there), or the unreduced
        solution ``reference`` (snapshots are read from it; path derivatives
        are evaluated at its state).
    reference : Trajectory, optional
        The unreduced run on ``grid`` (:func:`simulate_full`), required for
        ``source="reference"`` or ``start="unreduced"``.
    start : {"reduced", "unreduced"}
        The state each new window starts from: the previous window's reduced
        state (the only choice in real use), or the unreduced solution (each
        window's own error, as the paper measures it); the first window
        starts from the initial conditions.
    segment_integrator : callable, optional
        ``(segment, times, counter) -> Trajectory``: integrates restarted
        snapshot segments instead of DOP853 (see
        :func:`~reducedbasis.bases.snapshots`, ``integrator``).
    reduced_integrator : callable, optional
        ``(model, times, counter) -> Trajectory``: the reduced coordinates of
        each window's :class:`~reducedbasis.projection.ReducedModel` at
        ``times`` (charged under ``"solve"``) instead of exact propagation or
        DOP853 at ``rtol``: a fixed-step integrator for a stiff or large system.
    output : ndarray, shape (k, n), optional
        Keep only the outputs ``C u``, ``C v`` (e.g. a few DOF): ``run.u``,
        ``run.v`` are (k, n_t), and full states are formed only where the
        windows need them (carried, recorded at updates), column by column:
        the run agrees with the one without to round-off, without the
        ``n x n_t`` response.
    **options
        The options every schedule shares, the fields of
        :class:`~reducedbasis.run_options.RunOptions`: ``dt`` (snapshot
        spacing, s; required for ``snapshots``), ``form``
        (``"standard"``, Eq. 5, or ``"mass_normalized"``, Eq. 24), ``tol``,
        ``basis_options``, ``rtol``, ``atol_relative``, ``snapshot_rtol``,
        ``snapshot_atol_relative``, ``integration``.

    Returns
    -------
    ReducedRun

    Raises
    ------
    ValueError
        For a bad argument (named in the message), or
        :class:`~reducedbasis.bases.BasisRankError` when a window finds
        fewer than ``m`` independent candidates.

    Examples
    --------
    >>> from reducedbasis.models.spring_mass import spring_mass_system
    >>> run = simulate_reduced(spring_mass_system(), "snapshots", 3,
    ...                        TimeGrid(0.005, 400), T=0.4, dt=0.005)
    >>> len(run.windows), run.u.shape
    (5, (7, 401))
    """
    options = RunOptions(**options)
    check_run_arguments(system, method, m, grid, options.form, source, options.dt, reference, start)
    output = _checked_output(output, system.n)
    window_samples, back_samples = _window_samples(grid, T, backtrack)
    build = basis_builder(system, method, int(m), source=source, reference=reference,
                          snapshot_integrator=segment_integrator, **options.builder_options)
    u_out, v_out, records = run_windows(
        system, grid, options.form, build,
        WholeWindow(options.rtol, options.atol_relative, reduced_integrator, options.integration),
        FixedPeriod(window_samples, int(grid.samples)), back_samples, method, start=start, source=source,
        reference=reference, output=output)
    return ReducedRun.from_windows(grid, u_out, v_out, records, method, m, options, T, backtrack, source, start)
