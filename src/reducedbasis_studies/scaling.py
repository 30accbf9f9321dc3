"""Large cranes: how the unreduced and reduced solvers scale with n (the benchmark).

The family (:meth:`reducedbasis.models.crane.CraneParameters.scaled`): N
sections, n = 4N DOF. :func:`run_size` times every solver of
:mod:`reducedbasis_studies.scaling_solvers` (:data:`SOLVERS`) on one size
against a reference run, :func:`scaling_study` sweeps the sizes,
:func:`slopes` fits the log-log slopes of wall time against n,
:func:`evaluate_targets` checks the pass/fail targets and
:func:`settings_from_config` reads the ``scaling:`` section of the config.

Wall times are medians of ``repeats`` runs, each from scratch (no cached
factorisation); ``full`` and the reduced solvers are timed in alternation,
round after round, so that load from other processes hits them alike. Flops
follow :mod:`reducedbasis.flops`.
"""

from __future__ import annotations

import cProfile
import io
import pstats
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd

from reducedbasis.selector import BasisRankError

from .runs import timed, wall_spread
from .scaling_solvers import (
    CraneCase,
    SolverRun,
    full_run,
    global_offline,
    global_online,
    reference_run,
    roundoff_floor,
    snapshot_run,
    solve_ivp_run,
    tip_error,
    training_pod,
)
from .settings import ScalingSettings

__all__ = [
    "SOLVERS",
    "scaling_study",
    "fit_slope",
    "slopes",
    "profile_run",
    "evaluate_targets",
    "run_size",
    "TABLE_COLUMNS",
]

SOLVERS = (
    "reference", "roundoff_floor", "full", "full_solve_ivp", "full_solve_ivp_radau",
    "reduced_snapshots", "reduced_global", "reduced_global_offline",
)
TABLE_COLUMNS = ["solver", "N", "n", "m", "steps", "wall_s", "wall_per_step_s", "flops",
                 "tip_err_rel", "step_s", "span_s", "wall_per_sim_s", "unreduced_steps", "rtol",
                 "extrapolated", "note", "wall_spread", "wall_repeats"]


def _row(run: SolverRun, wall: float, error: float, note: str = "", walls: Sequence[float] = ()) -> dict:
    """One table row; ``walls``: the timed runs behind ``wall`` (none: a single untimed-for-spread run)."""
    return {
        "solver": run.solver, "N": run.n_sections, "n": run.n, "m": run.m, "steps": int(run.steps),
        "wall_s": wall, "wall_per_step_s": wall / run.steps if run.steps else np.nan,
        "flops": float(run.flops), "tip_err_rel": error,
        "step_s": np.nan if run.step is None else float(run.step), "span_s": float(run.span),
        "wall_per_sim_s": wall / run.span if run.span else np.nan,
        "unreduced_steps": int(run.extra.get("unreduced_steps", run.steps if run.m == run.n else 0)),
        "rtol": float(run.extra.get("rtol", np.nan)), "extrapolated": False, "note": note,
        "wall_spread": wall_spread(walls) if len(walls) > 1 else np.nan, "wall_repeats": max(len(walls), 1),
    }


def _enough(walls: Sequence[float], settings: ScalingSettings) -> bool:
    """Whether the timed runs so far pin the median down: ``min_repeats`` of them within ``spread``."""
    return len(walls) >= settings.repeats or (len(walls) >= settings.min_repeats
                                              and wall_spread(walls) <= settings.spread)


def _smallest_m(trial: Callable[[int], float], max_m: int, tol: float) -> tuple[int, float, dict]:
    """Smallest m in 1..max_m with ``trial(m) <= tol`` (else the most accurate), and every error tried.

    An error is ``inf`` where the basis has fewer than m independent vectors or the run blew up.
    """
    errors = {}
    for m in range(1, max_m + 1):
        try:
            errors[m] = trial(m)
        except (BasisRankError, FloatingPointError):
            errors[m] = float("inf")
        if errors[m] <= tol:
            return m, errors[m], errors
    best = min(errors, key=errors.get)
    return best, errors[best], errors


def run_size(n_sections: int, settings: ScalingSettings, log: Callable[[str], None] | None = None,
             state: dict | None = None) -> tuple[list[dict], dict]:
    """Every solver on one crane of the family; returns table rows and details.

    ``state`` carries what the next (larger) size starts from: the tolerances
    found so far (the searches start there) and the BDF step rates (for the
    extrapolation of BDF above ``ivp_full_span_max_sections``).
    """
    say = log or (lambda message: None)
    state = {} if state is None else state
    case = CraneCase(n_sections, settings)
    rows: list[dict] = []
    details: dict = {"N": n_sections}
    tip_ref, floor_quick = _reference_row(case, settings, rows, details, say)
    chosen = _full_step(case, settings, tip_ref, details, say)
    if settings.floor:
        floor, precise, arithmetic = roundoff_floor(case, chosen, split=True)
        details["floor"] = {"total": floor, "arithmetic": arithmetic, "at_coarsest_step": floor_quick}
        rows.append(_row(precise, precise.wall_s, floor,
                         "float64 full vs the same run in extended precision; arithmetic alone "
                         f"(float64 data, extended arithmetic): {arithmetic:.2g}"))
        say(f"N={n_sections}: round-off floor {floor:.2e} (arithmetic {arithmetic:.2e})")

    scale = _response_scale(case, chosen)
    _ivp_rows(case, settings, state, scale, tip_ref, rows, details, say)
    sizes = _reduced_sizes(case, settings, chosen, tip_ref, details)
    _timed_rows(case, settings, chosen, sizes, tip_ref, rows, details, say)
    return rows, details


def _reference_row(case: CraneCase, settings: ScalingSettings, rows: list, details: dict, say):
    """The reference run's row (in extended precision where the round-off floor asks for it).

    Returns its tip (m) and the round-off floor at the coarsest step (0 without ``settings.floor``).
    """
    n_sections = case.n_sections
    # Round-off floor first (it is step-independent: the rounding of K, M, p to
    # float64 dominates); it decides the precision of the reference.
    floor_quick = roundoff_floor(case, settings.steps[0])[0] if settings.floor else 0.0
    extended = {"always": True, "never": False}.get(
        settings.extended_reference, floor_quick > 0.1 * settings.reference_tol)
    reference, accuracy = reference_run(case, extended=extended)
    tip_ref = reference.tip
    details["reference"] = {"step": reference.step, "estimated_error": accuracy,
                            "halving_difference": reference.extra["halving_difference"],
                            "extended_precision": extended, "peak_tip": float(tip_ref.max()),
                            "peak_time": float(settings.grid.times[int(np.argmax(tip_ref))])}
    rows.append(_row(reference, reference.wall_s, accuracy,
                     f"{'extended precision; ' if extended else ''}tip error estimated by step "
                     f"halving (vs h = {2 * reference.step:g} s)"))
    say(f"N={n_sections}: reference ({'longdouble' if extended else 'float64'}) done, "
        f"halving estimate {accuracy:.2e}")

    return tip_ref, floor_quick


def _full_step(case: CraneCase, settings: ScalingSettings, tip_ref: np.ndarray, details: dict, say) -> float:
    """The largest step of ``settings.steps`` whose full run meets ``full_tol`` (s)."""
    n_sections = case.n_sections
    # full: the largest step meeting full_tol.
    trials = {}
    chosen = settings.steps[-1]
    for step in settings.steps:
        trials[step] = tip_error(full_run(case, step).tip, tip_ref)
        if trials[step] <= settings.full_tol:
            chosen = step
            break
    details["full_trials"] = trials
    say(f"N={n_sections}: full h = {chosen:g} (error {trials[chosen]:.2e})")

    return chosen


def _ivp_rows(case: CraneCase, settings: ScalingSettings, state: dict, scale, tip_ref: np.ndarray, rows: list,
              details: dict, say) -> None:
    """The rows of solve_ivp's BDF (and Radau), each at the loosest tolerance meeting ``full_tol``."""
    n_sections = case.n_sections
    # solve_ivp: BDF (what a user writes) and Radau (what a user should write).
    methods = ["BDF"] + (["Radau"] if settings.radau else [])
    for method in methods:
        partial = method == "BDF" and n_sections > settings.ivp_full_span_max_sections
        span = settings.ivp_span if partial else None
        # Start one step looser than the previous size's choice (saves the
        # loosest, failing trials at large n).
        # A short BDF span cannot validate a tolerance over 2 s: it keeps the one
        # chosen at the largest fully measured size.
        previous = state.get(f"rtol_{method}")
        first = 0 if previous is None else max(0, settings.ivp_rtols.index(previous) - (0 if partial else 1))
        candidates = [previous] if partial and previous is not None else list(settings.ivp_rtols[first:])
        tried = {}
        chosen_rtol = None
        run = None
        for rtol in candidates:
            run = solve_ivp_run(case, method, rtol, scale, span)
            tried[rtol] = tip_error(run.tip, tip_ref)
            if tried[rtol] <= settings.full_tol:
                chosen_rtol = rtol
                break
        if chosen_rtol is None:
            chosen_rtol = min(tried, key=tried.get)
        if not partial:
            state[f"rtol_{method}"] = chosen_rtol
        details[f"ivp_{method}_trials"] = tried
        walls = [run.wall_s] if run.extra["rtol"] == chosen_rtol else []
        while not _enough(walls, settings):
            run = solve_ivp_run(case, method, chosen_rtol, scale, span)
            walls.append(run.wall_s)
        wall = float(np.median(walls))
        error = tip_error(run.tip, tip_ref)
        note = f"mass-matrix {method}, sparse Jacobian, atol = rtol * (max|u|, max|v|)"
        if partial:
            row, details["bdf_extrapolation"] = _extrapolated_bdf_row(run, wall, error, state,
                                                                      settings, note, walls)
            rows.append(row)
            say(f"N={n_sections}: solve_ivp BDF extrapolated to {row['wall_s']:.3g} s "
                f"({run.steps} steps measured over {run.span:g} s)")
            continue
        if method == "BDF":
            state.setdefault("bdf_rates", []).append((n_sections, run.steps / run.span))
        rows.append(_row(run, wall, error, note, walls))
        say(f"N={n_sections}: solve_ivp {method} rtol {chosen_rtol:g}, {wall:.3f} s")


def _reduced_sizes(case: CraneCase, settings: ScalingSettings, chosen: float, tip_ref: np.ndarray,
                   details: dict) -> tuple[int, int, CraneCase]:
    """The smallest m of the windowed snapshots and of the global POD meeting ``reduced_tol``, and the training case."""
    n_sections = case.n_sections
    # reduced_snapshots and reduced_global: the smallest m meeting reduced_tol.
    m_snap, _, snap_errors = _smallest_m(
        lambda m: tip_error(snapshot_run(case, m, chosen).tip, tip_ref), settings.max_m,
        settings.reduced_tol)
    details["snapshot_trials"] = snap_errors
    training = CraneCase(n_sections, settings, amplitude_scale=settings.training_scale)
    left, singular, pod_flops, pod_steps = training_pod(case, training, chosen, settings.max_m + 1)
    pod = (left, pod_flops, pod_steps)
    m_global, _, global_errors = _smallest_m(
        lambda m: tip_error(global_online(case, global_offline(case, m, chosen, training, pod)[0]).tip,
                            tip_ref),
        settings.max_m, settings.reduced_tol)
    details["global_trials"] = global_errors
    details["singular_values"] = singular[: settings.max_m + 1]

    return m_snap, m_global, training


def _timed_rows(case: CraneCase, settings: ScalingSettings, chosen: float, sizes: tuple, tip_ref: np.ndarray,
                rows: list, details: dict, say) -> None:
    """The timed rows of full and the reduced solvers at the chosen step and sizes."""
    n_sections = case.n_sections
    m_snap, m_global, training = sizes
    # The timed runs of full and of the reduced solvers, in alternation (round
    # after round), so that load from other processes hits them alike; medians,
    # rounds until every solver's times agree within ``spread`` (``_enough``).
    walls: dict[str, list[float]] = {"full": [], "reduced_snapshots": [], "reduced_global_offline": [],
                                     "reduced_global": []}
    while not all(_enough(values, settings) for values in walls.values()):
        full, time_full, _ = timed(lambda: full_run(case, chosen), 1)
        snap, time_snap, _ = timed(lambda: snapshot_run(case, m_snap, chosen), 1)
        (model, offline), time_offline, _ = timed(
            lambda: global_offline(case, m_global, chosen, training), 1)
        online, time_online, _ = timed(lambda: global_online(case, model), 1)
        for name, value in (("full", time_full), ("reduced_snapshots", time_snap),
                            ("reduced_global_offline", time_offline), ("reduced_global", time_online)):
            walls[name].append(value)
    details["walls"] = walls
    wall = {name: float(np.median(values)) for name, values in walls.items()}
    full_error = tip_error(full.tip, tip_ref)
    rows.append(_row(full, wall["full"], full_error, f"generalized-alpha rho_inf = {settings.rho_inf}, "
                     "one factorisation + 6 x 6 Schur update per step", walls["full"]))
    rows.append(_row(snap, wall["reduced_snapshots"], tip_error(snap.tip, tip_ref),
                     f"T = {settings.T:g} s, dt = {settings.dt:g} s, segments h = "
                     f"{min(chosen, settings.dt):g} s, reduced h = {settings.reduced_step:g} s",
                     walls["reduced_snapshots"]))
    details["snapshot_breakdown"] = snap.extra["breakdown"]
    online_error = tip_error(online.tip, tip_ref)
    rows.append(_row(online, wall["reduced_global"], online_error,
                     f"online only; POD of a training run at {settings.training_scale:g} x the amplitudes",
                     walls["reduced_global"]))
    rows.append(_row(offline, wall["reduced_global_offline"], online_error,
                     "training run + POD + projection of the affine pieces", walls["reduced_global_offline"]))
    say(f"N={n_sections}: full {wall['full']:.3f} s (error {full_error:.2e}); reduced_snapshots "
        f"m = {m_snap}, {wall['reduced_snapshots']:.3f} s; reduced_global m = {m_global}, online "
        f"{wall['reduced_global']:.4f} s, offline {wall['reduced_global_offline']:.3f} s")


def _extrapolated_bdf_row(run: SolverRun, wall: float, error: float, state: dict,
                          settings: ScalingSettings, note: str, walls: Sequence[float]) -> tuple[dict, dict]:
    """BDF above the full-span limit: extrapolated step count, measured cost per step.

    The steps per simulated second of the fully measured sizes grow like
    ``N^p`` (fitted on the two largest; p ~ 2: BDF orders 3-5 must keep
    ``omega_max h`` small and ``omega_max ~ N^2``). The estimate is that many
    steps at the cost per step measured here over the first ``ivp_span``
    seconds (start-up steps, with more LU factorisations than the later
    ones: an overestimate of up to a few times); the note also gives a
    lower bound, one right-hand side per step at its measured cost.
    """
    rates = state.get("bdf_rates", [])
    per_step = wall / run.steps
    if not rates:
        row = _row(run, wall, error, note + f"; first {run.span:g} s only", walls)
        return row, {}
    if len(rates) >= 2:
        (n1, r1), (n2, r2) = rates[-2], rates[-1]
        exponent = float(np.log(r2 / r1) / np.log(n2 / n1))
    else:
        (n2, r2), exponent = rates[-1], 2.0
    rate = r2 * (run.n_sections / n2) ** exponent
    steps = int(round(rate * settings.duration))
    estimated = per_step * steps
    lower_bound = steps * run.extra.get("rhs_seconds", 0.0)
    extrapolated = replace(run, steps=steps, flops=run.flops / run.steps * steps,
                           span=settings.duration)
    row = _row(extrapolated, estimated, error,
               note + f"; EXTRAPOLATED: {rate:.3g} steps per simulated s (~ N^{exponent:.2f} from "
               f"N = {n2}) x {per_step:.3g} s per step measured over the first {run.span:g} s; "
               f"lower bound (one right-hand side per step) {lower_bound:.3g} s; tip error over "
               f"that span", walls)
    row["extrapolated"] = True
    info = {"steps_per_second": rate, "exponent": exponent, "from_N": n2, "per_step_s": per_step,
            "estimate_s": estimated, "lower_bound_s": lower_bound, "measured_span_s": run.span,
            "measured_steps": run.steps}
    return row, info


def _response_scale(case: CraneCase, step: float) -> tuple[float, float]:
    """Largest ``|u|`` and ``|v|`` of the response (for absolute tolerances)."""
    run = full_run(case, step, keep_states=True).extra["trajectory"]
    return float(np.max(np.abs(run.u))), float(np.max(np.abs(run.v)))


def scaling_study(sizes: Sequence[int], settings: ScalingSettings | None = None,
                  log: Callable[[str], None] | None = None) -> tuple[pd.DataFrame, list[dict]]:
    """Run every solver for every N of ``sizes``.

    Returns
    -------
    (DataFrame, list of dict)
        The table (columns :data:`TABLE_COLUMNS`, rows by N then in the
        order of :data:`SOLVERS`) and per-size details (step and tolerance
        trials, errors per m, reference accuracy, time breakdowns).
    """
    settings = settings or ScalingSettings()
    rows, details = [], []
    state: dict = {}
    for n_sections in sorted(int(size) for size in sizes):
        size_rows, size_details = run_size(n_sections, settings, log, state)
        rows += size_rows
        details.append(size_details)
    table = pd.DataFrame(rows, columns=TABLE_COLUMNS)
    order = {name: i for i, name in enumerate(SOLVERS)}
    table["_order"] = table["solver"].map(order)
    table = table.sort_values(["N", "_order"], kind="stable").drop(columns="_order").reset_index(drop=True)
    for column in ("N", "n", "m", "steps", "unreduced_steps"):
        table[column] = table[column].astype(np.int64)
    return table, details


def fit_slope(n: Sequence[float], values: Sequence[float]) -> float:
    """Least-squares slope of ``log(values)`` against ``log(n)``."""
    n = np.asarray(n, dtype=float)
    values = np.asarray(values, dtype=float)
    keep = np.isfinite(values) & (values > 0)
    if keep.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(n[keep]), np.log(values[keep]), 1)[0])


def slopes(table: pd.DataFrame, n_min: int = 400, n_max: int = 4000,
           column: str = "wall_per_sim_s") -> dict[str, float]:
    """Fitted log-log slope of ``column`` against n per solver, over ``n_min <= n <= n_max``.

    All sizes are used if fewer than two lie in that range.
    """
    out = {}
    for solver, group in table.groupby("solver", sort=False):
        inside = group[(group.n >= n_min) & (group.n <= n_max)]
        use = inside if len(inside) >= 2 else group
        out[solver] = fit_slope(use.n, use[column])
    return out


def profile_run(function: Callable[[], object], top: int = 12) -> pd.DataFrame:
    """Profile ``function()`` with cProfile: the ``top`` functions by own time.

    Returns a frame with columns ``function, calls, own_s, cumulative_s``.
    """
    profiler = cProfile.Profile()
    profiler.enable()
    function()
    profiler.disable()
    stream = io.StringIO()
    stats = pstats.Stats(profiler, stream=stream)
    rows = []
    for (filename, line, name), (_, calls, own, cumulative, _) in stats.stats.items():
        short = filename.split("site-packages/")[-1].split("src/")[-1]
        rows.append({"function": f"{short}:{line}({name})", "calls": int(calls), "own_s": own,
                     "cumulative_s": cumulative})
    frame = pd.DataFrame(rows).sort_values("own_s", ascending=False).head(top)
    return frame.reset_index(drop=True)


# ----------------------------------------------------------- targets
def evaluate_targets(table: pd.DataFrame, slope_range: tuple[int, int] = (400, 4000),
                     full_tol: float = 1e-3, reduced_tol: float = 1e-2) -> pd.DataFrame:
    """The issue's targets, measured in ``table``: one row per target.

    Columns ``target, measured, threshold, met, factor, note``; ``factor`` is
    how far inside (> 1) or outside (< 1) the threshold the measurement lies
    (threshold / measured for upper bounds, measured / threshold for lower
    bounds). Speed-ups and errors are read at the largest n of the table.
    """
    fitted = slopes(table, *slope_range)
    n_max = int(table["n"].max())
    at = table[table["n"] == n_max].set_index("solver")
    rows = []

    def upper(name, value, threshold, note=""):
        rows.append({"target": name, "measured": value, "threshold": threshold,
                     "met": bool(value <= threshold),
                     "factor": threshold / value if value > 0 else np.inf, "note": note})

    def lower(name, value, threshold, note=""):
        rows.append({"target": name, "measured": value, "threshold": threshold,
                     "met": bool(value >= threshold), "factor": value / threshold, "note": note})

    inside = sorted(table[(table.n >= slope_range[0]) & (table.n <= slope_range[1])].n.unique())
    span = f"n = {inside[0]}..{inside[-1]}" if len(inside) >= 2 else "all sizes (fewer than 2 in range)"
    upper("full: slope of wall time vs n", fitted.get("full", np.nan), 1.1, span)
    upper("reduced_global online: slope vs n", fitted.get("reduced_global", np.nan), 0.2, span)

    def wall(solver):
        return float(at.loc[solver, "wall_per_sim_s"]) if solver in at.index else np.nan

    full = wall("full")
    lower(f"reduced_snapshots speed-up over full at n = {n_max}", full / wall("reduced_snapshots"), 5.0)
    lower(f"reduced_global online speed-up over full at n = {n_max}", full / wall("reduced_global"), 40.0)
    if "full_solve_ivp" in at.index:
        extrapolated = bool(at.loc["full_solve_ivp", "extrapolated"])
        lower(f"reduced_global online speed-up over full_solve_ivp (BDF) at n = {n_max}",
              wall("full_solve_ivp") / wall("reduced_global"), 100.0,
              "BDF wall time extrapolated (see its note)" if extrapolated else "measured")
    if "full_solve_ivp_radau" in at.index:
        rows.append({"target": f"(for reference) reduced_global online speed-up over Radau at n = {n_max}",
                     "measured": wall("full_solve_ivp_radau") / wall("reduced_global"),
                     "threshold": np.nan, "met": True, "factor": np.nan, "note": "no target"})
    for solver, tol in (("full", full_tol), ("full_solve_ivp", full_tol),
                        ("full_solve_ivp_radau", full_tol), ("reduced_snapshots", reduced_tol),
                        ("reduced_global", reduced_tol)):
        if solver in at.index:
            partial = bool(at.loc[solver, "extrapolated"]) or at.loc[solver, "span_s"] < table["span_s"].max()
            upper(f"{solver}: tip_err_rel at n = {n_max}", float(at.loc[solver, "tip_err_rel"]), tol,
                  "over the measured (short) span only" if partial else "")
    references = table[table.solver == "reference"]
    if len(references):
        worst = references.loc[references.tip_err_rel.idxmax()]
        upper("reference: tip accuracy by step halving (worst size)", float(worst.tip_err_rel), 1e-4,
              f"N = {int(worst.N)}")
    floors = table[table.solver == "roundoff_floor"]
    if len(floors):
        largest = floors.loc[floors.n.idxmax()]
        upper(f"round-off floor at n = {int(largest.n)} below the solvers' targets",
              float(largest.tip_err_rel), full_tol, "float64 vs extended precision")
    return pd.DataFrame(rows)
