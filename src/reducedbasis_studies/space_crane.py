"""The space crane's reduced inverse dynamics: LAB forces and tip of reduced runs against the unreduced one.

:func:`unreduced_run` steps the crane by generalized-alpha; :func:`reduced_run`
runs the windowed reduced simulation (:func:`~reducedbasis.windows.simulate_reduced`,
segments and windows by generalized-alpha; the modal basis optionally of
several configurations of each window, :func:`~reducedbasis.bases.modal`'s
``points``), :func:`controlled_run` its error-controlled twin
(:func:`~reducedbasis.controlled.simulate_controlled`, the same integrators);
all give the tip deflection and the LAB forces of the upper partition
(``(G R)^T tau = -R^T M (u'' + x_r'')``, the route of the paper's inverse
dynamics), the reduced ones from each window's own reduced acceleration
``Q c''``. :func:`errors` compares a reduced run with the unreduced one,
:func:`update_jumps` measures the jumps at basis updates, and
:func:`space_crane_study` runs the ``space_crane:`` settings (notebook 10)
into :func:`runs_table` and :func:`series_table`.
"""

from __future__ import annotations

import resource
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from reducedbasis.controlled import energy_target, simulate_controlled
from reducedbasis.fixed_step import generalized_alpha
from reducedbasis.fixed_step_windows import fixed_step_segments, fixed_step_windows
from reducedbasis.grid import TimeGrid, whole_multiple
from reducedbasis.models.space_crane import SpaceCrane, SpaceCraneParameters
from reducedbasis.tolerances import RHO_INF  # (damps the unresolved strut modes)
from reducedbasis.windows import ReducedRun, growing_modes_unwarned, simulate_reduced

from .runs import BREAKDOWNS, breakdown_status
from .settings import SpaceCraneSettings
from .summary import CONTROLLED_METHODS, CONTROLLED_SUFFIX, bounded_status

__all__ = ["SpaceCraneRun", "unreduced_run", "reduced_run", "controlled_run", "reduced_accelerations",
           "errors", "update_jumps", "control_specs", "study_specs", "spec_key",
           "SpaceCraneStudy", "space_crane_study", "runs_table", "series_table", "step_time"]


@dataclass(frozen=True)
class SpaceCraneRun:
    """Outputs of one space-crane run on its grid.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times (s).
    tip : ndarray, shape (3, n_t)
        End-effector deflection (m).
    lab_forces : ndarray, shape (N, n_t)
        LAB forces of the upper partition (N, tension positive).
    wall : float
        Wall time of the run, LAB forces included (s).
    run : ReducedRun or None
        The reduced run (None for the unreduced one).
    u : ndarray or None
        The unreduced deflections (n, n_t) (m); None for a reduced run (``run.u``).
    flops : float
        The unreduced run's operation count (NaN for a reduced run: ``run`` has its own).
    control : dict
        Of an error-controlled run: ``err_bound`` (the bound of the tip error over the run, over the
        unreduced tip peak) and ``bound_flops`` (the bound's part of the solve flops); else empty.
    """

    t: np.ndarray
    tip: np.ndarray
    lab_forces: np.ndarray
    wall: float
    run: ReducedRun | None = None
    u: np.ndarray | None = None
    flops: float = float("nan")
    control: dict = field(default_factory=dict)

    @property
    def tip_peak(self) -> float:
        """The largest Euclidean norm of the tip deflection over the run (m)."""
        return float(np.linalg.norm(self.tip, axis=0).max())

    @property
    def force_peak(self) -> float:
        """The largest LAB force over the run and the LABs (N, in magnitude)."""
        return float(np.abs(self.lab_forces).max())


def _grid(crane: SpaceCrane, step: float, every: int) -> TimeGrid:
    """The output grid over the manoeuvre: every ``every`` steps of ``step`` (s)."""
    steps = whole_multiple(crane.parameters.duration, step * every, "duration", step_name="output spacing")
    return TimeGrid(step * every, steps)


def unreduced_run(crane: SpaceCrane, step: float, every: int) -> SpaceCraneRun:
    """Generalized-alpha over the manoeuvre with step ``step`` (s), outputs every ``every`` steps."""
    start = time.perf_counter()
    grid = _grid(crane, step, every)
    run = generalized_alpha(crane.system(), step, grid.samples * every, rho_inf=RHO_INF, output_every=every,
                            keep=("u", "a"))
    forces = crane.lab_forces_from_upper(run.t, run.a)
    return SpaceCraneRun(run.t, crane.tip_rows() @ run.u, forces, time.perf_counter() - start, u=run.u,
                         flops=run.flops)


def reduced_run(crane: SpaceCrane, method: str, m: int, T: float, step: float, every: int, *,
                reduced_step: float | None = None, dt: float | None = None, points: int = 1,
                snapshot_matrix: np.ndarray | None = None, form: str = "standard") -> SpaceCraneRun:
    """The windowed reduced run: basis ``method`` of size ``m`` rebuilt every ``T`` (s), Galerkin ``form``.

    Restarted snapshot segments (spacing ``dt``) are stepped with ``step``, the
    reduced windows with ``reduced_step`` (``step`` by default); a modal basis
    with ``points > 1`` holds the modes of ``points`` configurations of its
    window (``m / points`` each); ``pod`` needs ``snapshot_matrix``.
    """
    start = time.perf_counter()
    system = crane.system()
    grid = _grid(crane, step, every)
    options = {"form": form} if dt is None else {"dt": dt, "form": form}
    if points > 1:
        options["basis_options"] = {"points": points, "span": T}
    if method == "pod":
        options["basis_options"] = {"snapshot_matrix": snapshot_matrix}
    run = simulate_reduced(system, method, m, grid, T, segment_integrator=fixed_step_segments(step, RHO_INF),
                           reduced_integrator=fixed_step_windows(reduced_step or step, RHO_INF), **options)
    return _crane_outputs(crane, run, start)


def _crane_outputs(crane: SpaceCrane, run: ReducedRun, start: float, control: dict | None = None):
    """The tip and the LAB forces of a reduced ``run`` (each window's own acceleration), timed from ``start``."""
    accelerations = reduced_accelerations(run)
    forces = np.hstack([crane.lab_forces_from_upper(times, c_ddot, basis) for times, c_ddot, basis in accelerations])
    return SpaceCraneRun(run.t, crane.tip_rows() @ run.u, forces, time.perf_counter() - start, run,
                         control=control or {})


def controlled_run(crane: SpaceCrane, method: str, m: int, target: float, t_min: float, step: float, every: int,
                   tip_peak: float, *, reduced_step: float | None = None, dt: float | None = None) -> SpaceCraneRun:
    """The error-controlled run: a bound on the tip error of ``target`` times ``tip_peak`` (m), size ``m`` kept.

    The tip target becomes one on the energy norm through the largest
    output factor over the grid (:func:`~reducedbasis.controlled.energy_target`);
    the basis is rebuilt when the bound would pass it (rule ``extrapolate``),
    never sooner than ``t_min`` (s) after the last update. Segments and
    windows are stepped as by :func:`reduced_run`.
    """
    start = time.perf_counter()
    system = crane.system()
    grid = _grid(crane, step, every)
    energy = energy_target(system, crane.tip_rows(), target * tip_peak, grid.times)
    controlled = simulate_controlled(system, method, m, grid, target=energy, t_min=t_min,
                                     segment_integrator=fixed_step_segments(step, RHO_INF),
                                     reduced_integrator=fixed_step_windows(reduced_step or step, RHO_INF),
                                     **({} if dt is None else {"dt": dt}))
    control = {"err_bound": float(np.max(controlled.bound)) / energy * target,
               "bound_flops": controlled.estimate_flops}
    return _crane_outputs(crane, controlled.run, start, control)


def _reduced_acceleration(model, t: float, u: np.ndarray) -> np.ndarray:
    """``c'' = M_r^{-1}(f_r(t) - K_r(t) c)`` of ``model`` at one state ``c = Q^T u`` (Q Euclidean-orthonormal)."""
    return model.system.acceleration(float(t), model.basis.T @ u)


def reduced_accelerations(run: ReducedRun) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Each window's samples, reduced accelerations ``c''`` there (m, n_w) and basis ``Q``.

    Window ``w`` owns the samples from its update time to the next's (the
    last also the final sample); ``c''`` is that of its own projection, the
    one its reduced solution solved (:attr:`~reducedbasis.windows.WindowRecord.model`).
    """
    models = [window.model for window in run.windows]
    if any(model is None for model in models):
        raise ValueError("run: its windows keep no projected model (a run read back from a pickle); run it again")
    starts = [int(np.searchsorted(run.t, window.t0 - 1e-9 * max(1.0, abs(window.t0)))) for window in run.windows]
    ends = starts[1:] + [run.t.size]
    out = []
    for model, first, last in zip(models, starts, ends):
        model.system.tabulate(run.t[first:last])  # (the model's functions of time at all its samples at once)
        coordinates = model.basis.T @ run.u[:, first:last]
        c_ddot = np.column_stack([model.system.acceleration(float(t), coordinates[:, j])
                                  for j, t in enumerate(run.t[first:last])])
        out.append((run.t[first:last], c_ddot, model.basis))
    return out


def errors(reduced: SpaceCraneRun, unreduced: SpaceCraneRun) -> dict[str, float]:
    """Largest tip and LAB-force differences, each over its unreduced peak (the grids must agree)."""
    if reduced.t.shape != unreduced.t.shape or not np.allclose(reduced.t, unreduced.t):
        raise ValueError("the two runs must share their output grid")
    return {
        "tip_error": float(np.linalg.norm(reduced.tip - unreduced.tip, axis=0).max()) / unreduced.tip_peak,
        "lab_force_error": float(np.abs(reduced.lab_forces - unreduced.lab_forces).max()) / unreduced.force_peak,
    }


def update_jumps(crane: SpaceCrane, run: SpaceCraneRun) -> tuple[np.ndarray, np.ndarray]:
    """At every update t0 (window >= 1): the jump of the tip (m) and of the LAB forces (N, largest over the LABs).

    New window's value at t0 minus the previous window's there (``docs/methods.md``),
    the LAB forces from each window's own reduced acceleration (its ``model``).
    """
    tips, forces = [], []
    windows = run.run.windows
    models = [window.model for window in windows]
    for previous, model, window in zip(models[:-1], models[1:], windows[1:]):
        values = [(crane.tip_rows() @ u, crane.lab_forces_from_upper(window.t0, _reduced_acceleration(m, window.t0, u),
                                                                     m.basis))
                  for m, u in ((previous, window.u_before), (model, window.u_after))]
        tips.append(float(np.linalg.norm(values[1][0] - values[0][0])))
        forces.append(float(np.abs(values[1][1] - values[0][1]).max()))
    return np.array(tips), np.array(forces)


@dataclass(frozen=True)
class SpaceCraneStudy:
    """The runs of one ``space_crane:`` configuration.

    Attributes
    ----------
    crane : SpaceCrane
    settings : SpaceCraneSettings
    unreduced : SpaceCraneRun
    reduced : list of (dict, SpaceCraneRun)
        Each completed run's specification (``method, points, form, m``; a twin's also
        ``target_rel``: :func:`control_specs`) and outputs.
    failed : list of (dict, str, str)
        The specification of each run that broke down, its status
        (``failed``: it blew up; ``rank_deficient``: a basis lost rank) and why.
    """

    crane: SpaceCrane
    settings: SpaceCraneSettings
    unreduced: SpaceCraneRun
    reduced: list
    failed: list = field(default_factory=list)

    def run(self, method: str, points: int, m: int, form: str = "standard") -> SpaceCraneRun:
        """The completed fixed-schedule run of ``method`` (``points`` configurations for modal), ``m``, ``form``.

        Raises
        ------
        ValueError
            If the study has no such completed run.
        """
        for spec, run in self.reduced:
            if "target_rel" not in spec and (spec["method"], spec["points"], spec["m"], spec["form"]) == (
                    method, points, m, form):
                return run
        raise ValueError(f"no completed run of method {method!r}, points {points}, m = {m}, form {form!r}")


def run_specs(settings: SpaceCraneSettings) -> list[dict]:
    """``method, points, form, m`` of every reduced run: modal of the window's start and of ``points`` configurations.

    Each method's standard-form runs come in the same order whatever the forms.
    """
    specs = []
    for method in settings.methods:
        variants = (1, settings.points) if method == "modal" and settings.points > 1 else (1,)
        specs += [{"method": method, "points": points, "form": form, "m": m}
                  for form in settings.forms for points in variants for m in settings.m]
    return specs


def control_specs(settings: SpaceCraneSettings) -> list[dict]:
    """``method, points, form, m, target_rel`` of every error-controlled twin (after every run of :func:`run_specs`).

    Methods ``<method>_controlled`` of :data:`~reducedbasis_studies.summary.CONTROLLED_METHODS`
    among ``settings.methods``, standard form, at each m and target.
    """
    return [{"method": method + CONTROLLED_SUFFIX, "points": 1, "form": "standard", "m": m, "target_rel": target}
            for method in settings.methods if method in CONTROLLED_METHODS
            for m in settings.m for target in settings.control_targets]


def study_specs(settings: SpaceCraneSettings) -> list[dict]:
    """Every reduced run of ``settings`` in the study's order: :func:`run_specs`, then :func:`control_specs`."""
    return run_specs(settings) + control_specs(settings)


def spec_key(spec) -> tuple:
    """A run's identity in the study's order: its specification (``target_rel`` 0 for a fixed schedule)."""
    return spec["method"], spec["points"], spec["form"], spec["m"], spec.get("target_rel", 0.0)


def _spec_run(crane: SpaceCrane, settings: SpaceCraneSettings, unreduced: SpaceCraneRun, spec: dict) -> SpaceCraneRun:
    """The reduced run of ``spec`` (:func:`run_specs`, :func:`control_specs`)."""
    method = spec["method"].removesuffix(CONTROLLED_SUFFIX)
    dt = settings.dt if method == "snapshots" else None
    if "target_rel" in spec:
        return controlled_run(crane, method, spec["m"], spec["target_rel"], settings.control_t_min, settings.step,
                              settings.every, unreduced.tip_peak, reduced_step=settings.reduced_step, dt=dt)
    return reduced_run(crane, method, spec["m"], settings.T, settings.step, settings.every,
                       reduced_step=settings.reduced_step, points=spec["points"], form=spec["form"], dt=dt,
                       snapshot_matrix=unreduced.u if method == "pod" else None)


def space_crane_study(settings: SpaceCraneSettings) -> SpaceCraneStudy:
    """The unreduced run and every reduced run of ``settings`` (POD of the unreduced run: the offline best case).

    A window whose projected system can grow is counted in its run's
    ``growing_windows`` (its warning is not shown), an overflow in its
    ``status`` (:func:`runs_table`); a run that breaks down is kept in
    ``failed``, with why.
    """
    crane = SpaceCrane(settings.parameters)
    unreduced = unreduced_run(crane, settings.step, settings.every)
    reduced, failed = [], []
    for spec in study_specs(settings):
        try:
            # A run that grows (the mass-normalised form's non-symmetric K_r) overflows: its status says so.
            with growing_modes_unwarned(), np.errstate(over="ignore", invalid="ignore"):
                run = _spec_run(crane, settings, unreduced, spec)
        except BREAKDOWNS as error:
            failed.append((spec, breakdown_status(error), str(error)))
            continue
        reduced.append((spec, run))
    return SpaceCraneStudy(crane, settings, unreduced, reduced, failed)


def runs_table(study: SpaceCraneStudy) -> pd.DataFrame:
    """One row per run: errors, the largest jumps at updates, flops, wall time, real-time factor, status.

    Columns ``method, points, form, m, n, T, tip_error, lab_force_error,
    tip_jump, lab_force_jump`` (jumps relative to the unreduced peaks),
    ``basis_flops, solve_flops, flops, meets`` (both errors <= 1 %),
    ``wall_s, speedup, real_time_factor, growing_windows, status`` (``ok``;
    ``unstable``: the tip exceeds ten times the unreduced peak; ``failed``: the
    run blew up; ``rank_deficient``: a basis lost rank; their numbers empty), ``detail`` (why),
    ``updates`` (basis updates after the first), and of the error-controlled twins
    (method ``<method>_controlled``, ``T`` their ``control_t_min``) ``target_rel``,
    ``err_bound`` (the bound of the tip error over the tip peak) and ``bound_flops``. The
    unreduced run is the first row (method ``full``, form ``none``).
    """
    crane, unreduced = study.crane, study.unreduced
    tip_peak, force_peak = unreduced.tip_peak, unreduced.force_peak
    duration = crane.parameters.duration
    rows = [{"method": "full", "points": 0, "form": "none", "m": crane.n, "tip_error": 0.0, "lab_force_error": 0.0,
             "tip_jump": 0.0, "lab_force_jump": 0.0, "basis_flops": 0.0, "solve_flops": np.nan, "flops": np.nan,
             "wall_s": unreduced.wall, "growing_windows": 0, "status": "ok", "detail": "", "updates": 0,
             "T": study.settings.T}]
    for spec, run in study.reduced:
        with np.errstate(over="ignore", invalid="ignore"):  # an unstable run's numbers overflow: inf, not a warning
            tips, forces = update_jumps(crane, run)
            status = bounded_status(np.linalg.norm(run.tip, axis=0), np.linalg.norm(unreduced.tip, axis=0))
            rows.append({**spec, **errors(run, unreduced),
                         "tip_jump": float(tips.max(initial=0.0)) / tip_peak,
                         "lab_force_jump": float(forces.max(initial=0.0)) / force_peak})
        rows[-1].update({"basis_flops": run.run.basis_flops, "solve_flops": run.run.solve_flops,
                         "flops": run.run.total_flops, "wall_s": run.wall,
                         "growing_windows": run.run.growing_windows, "status": status, "detail": "",
                         "updates": len(run.run.windows) - 1, **run.control})
    rows += [{**spec, "status": status, "detail": detail} for spec, status, detail in study.failed]
    settings = study.settings
    order = [spec_key(spec) for spec in study_specs(settings)]
    rows[1:] = sorted(rows[1:], key=lambda row: order.index(spec_key(row)))
    for row in rows[1:]:
        row["T"] = settings.control_t_min if "target_rel" in row else settings.T
    table = pd.DataFrame(rows).assign(n=crane.n)
    for name in ("target_rel", "err_bound", "bound_flops"):  # (no twins: the columns are empty)
        table[name] = table.get(name, np.nan)
    for name in ("growing_windows", "updates"):
        table[name] = table[name].astype("Int64")  # empty for a run that failed
    table["meets"] = (table.tip_error <= 0.01) & (table.lab_force_error <= 0.01)
    table["speedup"] = unreduced.wall / table.wall_s
    table["real_time_factor"] = duration / table.wall_s
    columns = ["method", "points", "form", "m", "n", "T", "tip_error", "lab_force_error", "tip_jump",
               "lab_force_jump", "basis_flops", "solve_flops", "flops", "meets", "wall_s", "speedup",
               "real_time_factor", "growing_windows", "status", "detail", "updates", "target_rel", "err_bound",
               "bound_flops"]
    return table[columns]


def series_table(study: SpaceCraneStudy) -> pd.DataFrame:
    """Tip (m) and LAB forces (N) of the unreduced and each standard-form run: ``method, points, m, t, tip_*, tau_*``.

    The runs of the mass-normalised form and the error-controlled twins are in :func:`runs_table` only.
    """
    parts = []
    runs = [({"method": "full", "points": 0, "m": study.crane.n}, study.unreduced),
            *[(spec, run) for spec, run in study.reduced if spec["form"] == "standard" and "target_rel" not in spec]]
    for spec, run in runs:
        frame = pd.DataFrame({"method": spec["method"], "points": spec["points"], "m": spec["m"],
                              "t": np.round(run.t, 10)})
        for axis, values in zip("xyz", run.tip):
            frame[f"tip_{axis}"] = values
        for k, values in enumerate(run.lab_forces):
            frame[f"tau_{k + 1}"] = values
        parts.append(frame)
    return pd.concat(parts, ignore_index=True)


def step_time(parameters: SpaceCraneParameters, step: float, steps: int) -> dict[str, float]:
    """Wall time per unreduced generalized-alpha step (s, the median of three runs of ``steps``) and peak memory.

    Returns ``segments, n, wall_per_step_s`` and ``peak_rss_gb``, the process's
    peak resident memory so far (GB; run it in a fresh process to have the
    crane's own).
    """
    crane = SpaceCrane(parameters)
    system = crane.system()
    generalized_alpha(system, step, 2, rho_inf=RHO_INF, output_every=2, keep=("u",))  # warm up
    walls = []
    for _ in range(3):
        start = time.perf_counter()
        generalized_alpha(system, step, steps, rho_inf=RHO_INF, output_every=steps, keep=("u",))
        walls.append((time.perf_counter() - start) / steps)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # kB on Linux
    return {"segments": parameters.segments, "n": crane.n, "wall_per_step_s": float(np.median(walls)),
            "peak_rss_gb": peak}
