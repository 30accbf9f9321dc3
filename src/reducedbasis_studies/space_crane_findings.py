"""The statements of notebook 10 (the space crane), computed from its runs table (:func:`~.space_crane.runs_table`)."""

from __future__ import annotations

import pandas as pd

from .findings import Finding
from .space_crane_figures import run_label, standard_runs

__all__ = ["space_crane_findings", "control_findings", "causal_runs", "ranked_runs", "standard_runs", "shown_runs",
           "mass_normalised_findings", "TARGET"]

#: The issue's accuracy target: tip and LAB-force errors at most 1 % of their unreduced peaks.
TARGET = 0.01


def _label(row) -> str:
    return run_label(row.method, int(row.points), int(row.m))


def _error(rows: pd.DataFrame) -> pd.Series:
    return rows[["tip_error", "lab_force_error"]].max(axis=1)


def causal_runs(table: pd.DataFrame) -> pd.DataFrame:
    """The standard-form runs built as the run goes (not ``full``, not POD of the unreduced run), with ``error``."""
    table = standard_runs(table)
    return table[~table.method.isin(["full", "pod"])].assign(error=lambda frame: _error(frame))


def ranked_runs(table: pd.DataFrame) -> pd.DataFrame:
    """The runs the figures choose among: the causal ones, or POD's where no other method ran (``methods: [pod]``)."""
    causal = causal_runs(table)
    if not causal.empty:
        return causal
    table = standard_runs(table)
    return table[table.method != "full"].assign(error=lambda frame: _error(frame))


def shown_runs(table: pd.DataFrame) -> list[tuple[str, int, int]]:
    """``(method, points, m)`` of the runs the figures show.

    The cheapest causal run meeting the target (else the most accurate; POD's
    where no causal run exists, :func:`ranked_runs`), and the modal basis of
    the window's start at its m.
    """
    reduced = ranked_runs(table)
    met = reduced[reduced.meets]
    best = met.loc[met.flops.idxmin()] if not met.empty else reduced.loc[reduced.error.idxmin()]
    shown = [(best.method, int(best.points), int(best.m))]
    start_only = reduced[(reduced.method == "modal") & (reduced.points == 1) & (reduced.m == best.m)]
    if not start_only.empty and (best.method, int(best.points)) != ("modal", 1):
        shown.append(("modal", 1, int(best.m)))
    return shown


def meeting_findings(table: pd.DataFrame) -> list[Finding]:
    """Which runs meet the target, the cheapest by flops, and the modal basis of one configuration against several."""
    reduced = causal_runs(table)
    met = reduced[reduced.meets]
    findings = []
    pod = standard_runs(table)
    pod = pod[pod.method == "pod"]
    if not pod.empty:
        findings.append(Finding("which basis meets the target", f"POD of the unreduced run itself (the offline "
                                f"best case, not a causal method) gives {_error(pod).min():.2g} at m = "
                                f"{int(pod.m.iloc[int(_error(pod).argmin())])}; the other bases below are built "
                                "from the reduced run as it goes.", None, {"pod": float(_error(pod).min())}))
    if reduced.empty:
        findings.append(Finding("which basis meets the target", "No causal run: space_crane.methods holds no basis "
                                "built from the reduced run as it goes.", None, {"met": 0}))
    elif met.empty:
        findings.append(Finding("which basis meets the target", f"No reduced run meets tip and LAB-force errors "
                                f"≤ {TARGET:.0%}; the best is {_label(reduced.loc[reduced.error.idxmin()])} "
                                f"({reduced.error.min():.2g}).", False, {"met": 0}))
    else:
        cheapest = met.loc[met.flops.idxmin()]
        names = ", ".join(_label(row) for row in met.itertuples())
        findings.append(Finding("which basis meets the target", f"{len(met)} of {len(reduced)} causal runs meet "
                                f"tip and LAB-force errors ≤ {TARGET:.0%}: {names}. The cheapest is "
                                f"{_label(cheapest)}: tip {cheapest.tip_error:.2g}, LAB forces "
                                f"{cheapest.lab_force_error:.2g}, {cheapest.flops:.3g} flops.", True,
                                {"met": len(met), "cheapest": _label(cheapest)}))
    modal = reduced[reduced.method == "modal"]
    several = modal[modal.points > 1]
    for row in several.itertuples():
        single = modal[(modal.points == 1) & (modal.m == row.m)]
        if single.empty:
            continue
        single_error = float(_error(single).iloc[0])
        findings.append(Finding(
            "modes of the window's configurations", f"At m = {row.m}, modes of {row.points} configurations per "
            f"window give {row.error:.2g} where the modes of the window's start alone give {single_error:.2g}: "
            f"the booms turn away from the latter within a window (T = {row.T:g} s).",
            None, {"m": row.m, "several": row.error, "single": single_error}))
    return findings


def paper_claim_findings(table: pd.DataFrame) -> list[Finding]:
    """The paper's claims on the 3-D crane: snapshots better than path derivatives; small jumps at updates."""
    table = standard_runs(table)
    reduced = table[table.method != "full"].assign(error=lambda frame: _error(frame))
    snapshots, derivatives = reduced[reduced.method == "snapshots"], reduced[reduced.method == "path_derivatives"]
    findings = []
    if not snapshots.empty and not derivatives.empty:
        pairs = snapshots.merge(derivatives, on="m", suffixes=("_snapshots", "_derivatives"))
        better = bool((pairs.error_snapshots < pairs.error_derivatives).all()) if not pairs.empty else None
        detail = "; ".join(f"m = {row.m}: {row.error_snapshots:.2g} against {row.error_derivatives:.2g}, "
                           f"{row.flops_snapshots / row.flops_derivatives:.2g}× the flops"
                           for row in pairs.itertuples())
        findings.append(Finding(
            "the paper: snapshots better than path derivatives for a time-varying K",
            f"Snapshots against path derivatives at the same m (larger error of tip and LAB forces): {detail}.",
            better, {"pairs": len(pairs)}))
        jumps = snapshots[["tip_jump", "lab_force_jump"]].max()
        findings.append(Finding(
            "the paper: small jumps at updates (snapshots)",
            f"Largest jumps at updates of the snapshot runs: tip {jumps.tip_jump:.2g}, LAB forces "
            f"{jumps.lab_force_jump:.2g} of their peaks (a snapshot basis holds the state it starts from, so "
            "the deflection does not jump; the LAB forces of the upper partition follow the new basis's "
            "acceleration).", bool(jumps.max() <= TARGET), {**jumps.to_dict()}))
    return findings


def cost_findings(table: pd.DataFrame) -> list[Finding]:
    """Wall time of the runs at this size (the real-time claim at n >= 10^4 is the benchmark's)."""
    full = table[table.method == "full"].iloc[0]
    met = causal_runs(table)
    met = met[met.meets]
    if met.empty:
        return []
    best = met.loc[met.wall_s.idxmin()]
    return [Finding("cost at this size", f"The unreduced run (n = {int(full.n)}) takes {full.wall_s:.2g} s, "
                    f"{full.real_time_factor:.3g}× faster than real time; the fastest run meeting the target, "
                    f"{_label(best)}, {best.wall_s:.2g} s ({best.speedup:.2g}× the unreduced run). At this size "
                    "reduction hardly pays; benchmarks/space_crane.py measures it at n = 10 503.", None,
                    {"speedup": float(best.speedup)})]


def mass_normalised_findings(table: pd.DataFrame) -> list[Finding]:
    """The mass-normalised form (Eq. 24) against the standard one, run for run."""
    if "form" not in table:
        return []
    normalised = table[table.form == "mass_normalized"]
    if normalised.empty:
        return []
    ok = normalised[normalised.status == "ok"]
    met = ok[ok.meets]
    growing = normalised[normalised.growing_windows.fillna(0) > 0]
    pairs = normalised.merge(standard_runs(table), on=["method", "points", "m"], suffixes=("", "_standard"))
    worse = int((_error(pairs).fillna(float("inf")) > pairs[["tip_error_standard", "lab_force_error_standard"]]
                 .max(axis=1)).sum())
    failed = normalised[normalised.status.isin(["failed", "rank_deficient"])]
    text = (f"Mass-normalised form (Eq. 24, neither reduced matrix symmetric): of {len(normalised)} runs, "
            f"{len(ok)} stayed bounded, {int((normalised.status == 'unstable').sum())} grew past ten times the "
            f"unreduced tip peak and {len(failed)} broke down (blew up or lost rank); {len(growing)} had "
            f"windows whose projected system can grow ({int(normalised.growing_windows.fillna(0).sum())} "
            f"windows). {len(met)} meet the "
            f"{TARGET:.0%} target; {worse} of {len(pairs)} are worse than the same basis in the standard form.")
    if not met.empty:
        text += " Meeting it: " + ", ".join(_label(row) for row in met.itertuples()) + "."
    return [Finding("the mass-normalised form", text, len(met) > 0,
                    {"runs": len(normalised), "bounded": len(ok), "met": len(met), "worse": worse,
                     "failed": len(failed), "growing_runs": len(growing)})]


def control_findings(table: pd.DataFrame, duration: float | None = None) -> list[Finding]:
    """The error-controlled twins: whether the bound steers their updates, and what they cost.

    With the manoeuvre's ``duration`` (s) a twin that updates at every ``t_min`` is said to.
    """
    if "target_rel" not in table:
        return []
    ran = table[table.target_rel.notna() & (table.status == "ok")]
    if ran.empty:
        return []
    fixed = standard_runs(table).set_index(["method", "m"])
    parts = []
    for row in ran.itertuples():
        key = (row.method.removesuffix("_controlled"), row.m)
        cost = "" if key not in fixed.index else \
            f", {row.flops / fixed['flops'][key]:.2g}× the flops of the fixed T = {fixed['T'][key]:g} s run"
        clock = duration is not None and int(row.updates) == round(duration / row.T) - 1
        parts.append(f"{_label(row)} at {row.target_rel:.0%}: bound {row.err_bound:.2g} of the tip peak "
                     f"({row.err_bound / row.target_rel:.2g}× the target), {int(row.updates)} updates"
                     f"{' (at every t_min)' if clock else ''}, tip {row.tip_error:.2g}, LAB forces "
                     f"{row.lab_force_error:.2g}{cost}, {row.bound_flops / row.flops:.0%} of them the bound's")
    certified = int((ran.err_bound <= ran.target_rel).sum())
    return [Finding("error-controlled updates", "Error-controlled twins (the bound of the tip error kept within "
                    f"the target, t_min = {ran['T'].iloc[0]:g} s, m kept): " + "; ".join(parts) + ". A bound above "
                    "its target makes the controller update as often as t_min allows: the schedule is then "
                    "t_min's.", certified == len(ran), {"twins": len(ran), "certified": certified})]


def space_crane_findings(table: pd.DataFrame, duration: float | None = None) -> list[Finding]:
    """Every statement of notebook 10, in order (``duration``: :func:`control_findings`)."""
    return (meeting_findings(table) + paper_claim_findings(table) + cost_findings(table)
            + mass_normalised_findings(table) + control_findings(table, duration))
