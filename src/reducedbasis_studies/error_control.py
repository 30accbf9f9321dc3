"""Error-controlled updates on systems no setting was chosen on (issue 15; notebook 09).

The held-out set (:data:`HELD_OUT`) was written down before the controller
was first run (commit a8f5331); the controller's settings are chosen on the
tuning set only, the paper's two studies (:data:`TUNING`): ``t_min`` was
fixed a priori, the trigger rule by ``python benchmarks/error_control.py
tune``. The basis growth: ``m_max = min(n, 2 m)`` fixed a priori; the
switch to ``m_max`` at the first update that comes soon after the last one
chosen on the tuning set over growing by one or two vectors at each such
update (a first version, one vector at a time, was also run on ``chain10``
while it was written; its numbers chose nothing), and "soon", ``t_grow``,
on the tuning set too (``reducedbasis.controlled``).

For each system, method, starting size m, requested output error (relative
to the peak of the unreduced output) and basis growth (``m_max = m``: the
size kept; ``m_max = min(n, 2 m)``), the controlled run
(:func:`reducedbasis.controlled.simulate_controlled`) against the fixed
schedules run by the same driver (same integration and bound, so equal
costs per step) at every T of ``periods`` and every size from m to
``m_max``. Per case: the achieved output error (against :func:`unreduced_response`:
DOP853 at rtol 1e-12, or the unreduced run by the case's generalized-alpha
step), whether it meets the target, the flops, and the cheapest fixed
(T, size) that meets the target.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from reducedbasis.controlled import default_estimator, largest_output_factor, simulate_controlled
from reducedbasis.fixed_step import generalized_alpha
from reducedbasis.fixed_step_windows import fixed_step_segments, fixed_step_windows
from reducedbasis.grid import TimeGrid, whole_multiple
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.selector import BasisRankError
from reducedbasis.tolerances import RHO_INF
from reducedbasis.windows import growing_modes_unwarned

from .error_control_systems import HELD_OUT, TUNING
from .settings import ErrorControlSettings

__all__ = ["HELD_OUT", "TUNING", "ErrorControlSettings", "COLUMNS", "evaluate", "stepping_options",
           "unreduced_response", "scores", "score_table", "statements"]


#: Columns of ``results/tables/error_control.csv`` (docs/outputs.md, "Error control").
COLUMNS = ["system", "kind", "n", "rule", "method", "m", "m_max", "m_final", "target_rel", "target", "err_max", "met",
           "output_bound", "updates", "flops", "estimate_flops", "cheapest_fixed_T", "cheapest_fixed_m",
           "cheapest_fixed_flops", "flops_ratio", "cheapest_plain_flops", "flops_ratio_plain", "companion",
           "t_grow", "t_shrink", "estimator", "restart"]


def setup(name: str):
    """``(system, rows, case)``: the output is ``||Y u||`` for the rows ``Y`` (the chain's ``||u||``, the tip)."""
    build, case = {**HELD_OUT, **TUNING}[name]
    built = build()
    if case.kind == "crane":
        system = built.system()
        rows = built.tip_rows()
    else:
        system = built
        rows = np.eye(system.n)
    return system, rows, case


def unreduced_response(system, grid: TimeGrid, step: float | None = None):
    """The unreduced run on ``grid``: DOP853 at rtol 1e-12, or generalized-alpha at ``step`` (s; :attr:`Case.step`)."""
    if step is None:
        return integrate_adaptive(system, grid.times, rtol=1e-12, atol=1e-14)
    every = whole_multiple(grid.step, step, "grid.step", step_name="the step")
    return generalized_alpha(system, step, grid.samples * every, RHO_INF, output_every=every, keep=("u", "v"))


def stepping_options(step: float | None = None) -> dict:
    """The keywords of :func:`~reducedbasis.controlled.simulate_controlled` stepping by ``step`` (None: none)."""
    if step is None:
        return {}
    return {"segment_integrator": fixed_step_segments(step, RHO_INF),
            "reduced_integrator": fixed_step_windows(step, RHO_INF)}


def _output(rows, u):
    return np.linalg.norm(rows @ u, axis=0)


def _quiet(run):
    with growing_modes_unwarned():
        return run()


def evaluate(settings: ErrorControlSettings, grid: TimeGrid, progress=None) -> pd.DataFrame:
    """One row per (system, method, m, m_max, target), columns :data:`COLUMNS`."""
    rows_out = []
    for name in settings.systems:
        system, rows, case = setup(name)
        reference = unreduced_response(system, grid, case.step)
        stepping = stepping_options(case.step)
        true_output = _output(rows, reference.u)
        peak = float(np.max(true_output))
        factor = largest_output_factor(system, rows, grid.times)  # output error per energy error
        estimator = settings.estimator or default_estimator(system)
        energies = {relative: relative * peak / factor for relative in settings.targets}
        for method in settings.methods:
            fixed = {}  # (T, size) -> (err_max, flops, the bound's flops)

            def fixed_runs(size):
                for period in settings.periods:
                    if (period, size) in fixed:
                        continue
                    try:
                        run = _quiet(lambda: simulate_controlled(system, method, size, grid, period=period,
                                                                 dt=case.dt, companion=settings.companion,
                                                                 estimator=settings.estimator,
                                                                 restart=settings.restart, **stepping))
                    except BasisRankError:
                        fixed[period, size] = (np.inf, np.nan, np.nan)
                        continue
                    fixed[period, size] = (float(np.max(np.abs(_output(rows, run.run.u) - true_output))),
                                           run.run.total_flops, run.estimate_flops)

            for m in case.sizes:
                grown = min(system.n, 2 * m) if settings.grow_limit == "double" else system.n
                for m_max in dict.fromkeys([m, grown] if settings.grow else [m]):
                    for size in range(m, m_max + 1):
                        fixed_runs(size)
                    for relative in settings.targets:
                        target = relative * peak
                        try:
                            controlled = _quiet(lambda: simulate_controlled(
                                system, method, m, grid, target=energies[relative], t_min=settings.t_min,
                                dt=case.dt, rule=settings.rule, m_max=None if m_max == m else m_max,
                                companion=settings.companion, t_grow=settings.t_grow,  # None: its default
                                t_shrink=None if m_max == m else settings.t_shrink,
                                estimator=settings.estimator, restart=settings.restart, **stepping))
                            error = float(np.max(np.abs(_output(rows, controlled.run.u) - true_output)))
                            run_flops, updates = controlled.run.total_flops, controlled.updates
                            estimate, final = controlled.estimate_flops, controlled.sizes[-1]
                            bound = float(np.max(controlled.bound) * target / energies[relative])
                        except BasisRankError:
                            error = run_flops = bound = estimate = np.nan
                            updates = final = -1
                        meeting = {key: f for key, (e, f, _) in fixed.items()
                                   if e <= target and m <= key[1] <= m_max}
                        plain = {key: f - fixed[key][2] for key, f in meeting.items()}
                        cheapest = min(meeting, key=meeting.get) if meeting else (np.nan, np.nan)
                        cheapest_plain = min(plain.values()) if plain else np.nan
                        rows_out.append({
                            "system": name, "kind": case.kind, "n": system.n, "rule": settings.rule,
                            "method": method, "m": m,
                            "m_max": m_max, "m_final": final, "target_rel": relative, "target": target,
                            "err_max": error, "met": bool(error <= target), "output_bound": bound,
                            "updates": updates, "flops": run_flops, "estimate_flops": estimate,
                            "cheapest_fixed_T": cheapest[0], "cheapest_fixed_m": cheapest[1],
                            "cheapest_fixed_flops": meeting[cheapest] if meeting else np.nan,
                            "flops_ratio": run_flops / meeting[cheapest] if meeting else np.nan,
                            "cheapest_plain_flops": cheapest_plain, "flops_ratio_plain": run_flops / cheapest_plain,
                            "companion": settings.companion, "t_grow": settings.effective_t_grow,
                            "t_shrink": np.nan if settings.t_shrink is None else settings.t_shrink,
                            "estimator": estimator, "restart": settings.restart,
                        })
                if progress is not None:
                    progress(f"{name} {method} m = {m}: done")
    return pd.DataFrame(rows_out, columns=COLUMNS)


def scores(table: pd.DataFrame) -> dict:
    """The issue's scores of a table of cases.

    ``met``: the share of cases meeting the target; ``met_where_a_fixed_meets``:
    the same among the cases some fixed schedule (sizes m ... m_max) meets;
    ``within_1.2x``: of the met cases a fixed schedule also meets, the share
    within 1.2x the cheapest one's flops, and the median ratio; ``_plain``:
    the same against the fixed schedules' flops without the bound's work.
    """
    valid = table.dropna(subset=["err_max"])
    feasible = valid[valid.cheapest_fixed_T.notna()]
    compared = feasible[feasible.met]
    return {"cases": len(valid), "met": float(valid.met.mean()) if len(valid) else np.nan,
            "met_where_a_fixed_meets": float(feasible.met.mean()) if len(feasible) else np.nan,
            "within_1.2x": float((compared.flops_ratio <= 1.2).mean()) if len(compared) else np.nan,
            "median_flops_ratio": float(compared.flops_ratio.median()) if len(compared) else np.nan,
            "within_1.2x_plain": float((compared.flops_ratio_plain <= 1.2).mean()) if len(compared) else np.nan,
            "median_flops_ratio_plain": float(compared.flops_ratio_plain.median()) if len(compared) else np.nan}


def score_table(table: pd.DataFrame) -> pd.DataFrame:
    """:func:`scores` for all cases, by basis growth, and by growth and kind of system."""
    groups = [("all", "all", table)]
    for grown, part in table.groupby(table.m_max > table.m):
        label = "grown" if grown else "kept"
        groups.append((label, "all", part))
        for kind, sub in part.groupby("kind"):
            groups.append((label, kind, sub))
    return pd.DataFrame([{"basis": basis, "kind": kind, **scores(part)} for basis, kind, part in groups])


#: The issue's targets: shares of cases meeting the requested error, and within 1.2x the cheapest fixed schedule.
TARGET_MET, TARGET_WITHIN = 0.9, 0.75
#: Issue 31's targets for the bound's share of a controlled run's flops: at the paper's sizes (n <= 12),
#: and at size (n >= AT_SIZE).
TARGET_BOUND_SHARE, TARGET_BOUND_SHARE_AT_SIZE, AT_SIZE = 0.5, 0.2, 1000


def _share(value: float) -> str:
    return f"{100 * value:.0f} %" if np.isfinite(value) else "n/a"


def statements(cases: pd.DataFrame, scores: pd.DataFrame) -> list[str]:
    """What notebook 09 states, as Markdown list items, from the cases and their :func:`score_table`."""
    lines = []
    for _, row in scores.iterrows():
        lines.append(f"- {row.basis} basis, {row.kind} systems ({row.cases} cases): target met in "
                     f"{_share(row.met)} of all cases and in {_share(row.met_where_a_fixed_meets)} of those a fixed "
                     f"schedule meets; within 1.2× its flops in {_share(row['within_1.2x'])} "
                     f"(median ratio {row.median_flops_ratio:.2f}); against fixed schedules without the bound's "
                     f"work, within 1.2× in {_share(row['within_1.2x_plain'])} (median ratio "
                     f"{row.median_flops_ratio_plain:.2f}).")
    valid = cases.dropna(subset=["err_max"])
    met = valid[valid.met]
    if len(met):
        lines.append(f"- Where met, the achieved error is a median {np.median(met.target / met.err_max):.1f}× "
                     f"below the target; the largest bound is a median "
                     f"{np.median(met.output_bound / met.err_max):.1f}× the achieved error.")
    for basis in ("kept", "grown"):
        overall = scores[(scores.basis == basis) & (scores.kind == "all")]
        if len(overall):
            row = overall.iloc[0]
            lines.append(
                f"- {basis} basis against the issue's targets: target met in {_share(row.met)} (at least "
                f"{_share(TARGET_MET)}: {'met' if row.met >= TARGET_MET else 'not met'}); within 1.2× the "
                f"cheapest fixed schedule in {_share(row['within_1.2x'])} (at least {_share(TARGET_WITHIN)}: "
                f"{'met' if row['within_1.2x'] >= TARGET_WITHIN else 'not met'}).")
    small, large = valid[valid.n < AT_SIZE], valid[valid.n >= AT_SIZE]
    if len(small):
        share = small.estimate_flops / small.flops
        by_kind = "; ".join(f"{kind} {_share(float(part.median()))}" for kind, part in share.groupby(small.kind))
        estimators = ", ".join(f"`{name}`" for name in dict.fromkeys(small.estimator))
        median = float(share.median())
        lines.append(f"- The bound's work (estimator {estimators}) is a median {_share(median)} of a controlled "
                     f"run's flops ({by_kind}); the target at these sizes, at most {_share(TARGET_BOUND_SHARE)}: "
                     f"{'met' if median <= TARGET_BOUND_SHARE else 'not met'}.")
    if len(large):
        median = float((large.estimate_flops / large.flops).median())
        verdict = "met" if median <= TARGET_BOUND_SHARE_AT_SIZE else "not met"
        lines.append(f"- At n ≥ {AT_SIZE} ({', '.join(dict.fromkeys(large.system))}) the bound's work is a median "
                     f"{_share(median)} of a controlled run's flops; the target there, at most "
                     f"{_share(TARGET_BOUND_SHARE_AT_SIZE)}: {verdict}.")
    return lines
