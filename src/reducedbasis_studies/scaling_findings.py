"""What ``notebooks/05_scaling`` states, computed from its tables.

The scaling notebook runs :func:`~reducedbasis_studies.scaling.scaling_study`,
which returns the table (``results/tables/scaling.csv``, columns
:data:`~reducedbasis_studies.scaling.TABLE_COLUMNS`) and a list of per-size
``details`` (dicts: reference accuracy, step and tolerance trials, errors per
m, round-off floor, the BDF extrapolation, the time breakdown of
``reduced_snapshots``), and evaluates the targets
(:func:`~reducedbasis_studies.scaling.evaluate_targets`). This module holds
what the notebook derives from them:

* data: the tables of :mod:`reducedbasis_studies.scaling_tables`
  (:func:`accuracy_table`, :func:`bdf_step_growth`,
  :func:`breakdown_seconds`, :func:`time_shares`, :func:`time_profiles`,
  :func:`frequency_table`), also importable from here;
* findings (lists of :class:`~reducedbasis_studies.findings.Finding`):
  :func:`run_findings`, :func:`family_findings`, :func:`target_findings`,
  :func:`unreduced_findings`, :func:`reduced_findings`,
  :func:`small_size_findings`, :func:`accuracy_findings`, and all of them in
  the notebook's order, :func:`scaling_findings`.

Units: wall times in s (per step in µs where stated), steps in s, tip errors
relative to the peak reference tip (dimensionless), frequencies in rad/s.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .findings import Finding
from .scaling import fit_slope
from .scaling_tables import (
    TimeProfiles,
    accuracy_table,
    bdf_step_growth,
    breakdown_seconds,
    frequency_table,
    time_profiles,
    time_shares,
)
from .settings import ScalingSettings

__all__ = [
    "FACTORISATION",
    "TimeProfiles",
    "accuracy_table",
    "bdf_step_growth",
    "breakdown_seconds",
    "time_shares",
    "time_profiles",
    "frequency_table",
    "run_findings",
    "family_findings",
    "target_findings",
    "target_scope",
    "wall_time_label",
    "TARGET_N",
    "unreduced_findings",
    "profile_findings",
    "reduced_findings",
    "small_size_findings",
    "accuracy_findings",
    "scaling_findings",
]

#: The crane size the scaling targets are set for (issue 6); ``snakemake -c2 benchmarks`` reaches it.
TARGET_N = 4000

#: Profiled functions that factorise a matrix (flop-model helpers of ``reducedbasis/flops.py`` excluded).
FACTORISATION = re.compile(r"cholesky|cho_factor|splu|gstrf|getrf|potrf|lu_factor|factoriz", re.IGNORECASE)


def _short_name(function: str) -> str:
    """``module.function`` of a :func:`profile_run` name (``path/module.py:line(function)``)."""
    match = re.fullmatch(r"(.*):\d+\((.*)\)", function)
    if not match:
        return function
    path, name = match.groups()
    if name.startswith("<"):  # a built-in: '<built-in method a.b.c>' -> 'c'
        return re.sub(r"^<(built-in )?method ", "", name).rstrip(">").split(".")[-1]
    stem = path.rsplit("/", 1)[-1].removesuffix(".py")
    return f"{stem}.{name}" if stem and stem != "~" else name


def _calls(count: int) -> str:
    return f"{count} call" + ("" if count == 1 else "s")


def _at_largest(table: pd.DataFrame) -> tuple[int, pd.DataFrame]:
    n_max = int(table.n.max())
    return n_max, table[table.n == n_max].set_index("solver")


def wall_time_label(repeats: int) -> str:
    """How the wall times of ``repeats`` timed runs are reported: ``"single runs"`` or ``"medians of up to k runs"``."""
    return "single runs" if repeats == 1 else f"medians of up to {repeats} runs"


def target_scope(table: pd.DataFrame) -> Finding:
    """Where the targets are read: at the table's largest n, which may fall short of :data:`TARGET_N`.

    Parameters
    ----------
    table : pandas.DataFrame
        The sweep's table (column ``n``).

    Returns
    -------
    Finding
        Topic ``targets``, a plain statement (``holds`` None); ``values``:
        ``n_max`` and ``target_n``.
    """
    n_max = int(table.n.max())
    if n_max >= TARGET_N:
        text = f"The targets are set for n = {TARGET_N} and read at this run's largest n = {n_max}."
    else:
        text = (f"The targets are set for n = {TARGET_N}; this run's largest n is {n_max}, where the speed-ups and "
                f"errors below are read: they say nothing about n = {TARGET_N}. `snakemake -c2 benchmarks` runs the "
                f"sizes up to n = {TARGET_N} (results/benchmarks/tables/scaling_targets.csv).")
    return Finding("targets", text, values={"n_max": n_max, "target_n": TARGET_N})


def run_findings(table: pd.DataFrame, details: Sequence[Mapping], settings: ScalingSettings,
                 elapsed: float) -> list[Finding]:
    """What was run: sizes, the sweep's wall time, repeats and the settings that shape the numbers.

    Parameters
    ----------
    table, details
        Of :func:`~reducedbasis_studies.scaling.scaling_study`.
    settings : ScalingSettings
        Grid (s), ``rho_inf``, the tip-error targets, ``T`` and ``dt`` (s), ``repeats``.
    elapsed : float
        Wall time of the whole sweep (s).

    Returns
    -------
    list of Finding
        One finding, topic ``the sweep``.
    """
    sizes = [int(d["N"]) for d in details]
    n_max = int(table.n.max())
    return [Finding(
        "the sweep",
        f"Sweep over N = {', '.join(str(N) for N in sizes)} (n up to {n_max}) in {elapsed:.0f} s; wall times "
        f"are {wall_time_label(settings.repeats)}. Every solver covers 0 to {settings.duration:g} s on the "
        f"output grid of {settings.grid_step:g} s; fixed-step runs use generalized-α with "
        f"ρ∞ = {settings.rho_inf:g}; targets: tip error {settings.full_tol:g} (unreduced), "
        f"{settings.reduced_tol:g} (reduced); reduced_snapshots with T = {settings.T:g} s, "
        f"Δt = {settings.dt:g} s.",
        values={"sizes": sizes, "n_max": n_max, "elapsed_s": float(elapsed), "repeats": settings.repeats},
    )]


def family_findings(frequencies: pd.DataFrame) -> list[Finding]:
    """The frequency range of the family.

    Parameters
    ----------
    frequencies : pandas.DataFrame
        :func:`frequency_table` (rad/s).

    Returns
    -------
    list of Finding
        One finding, topic ``the crane family``: the lowest frequencies, the
        highest at the smallest and largest N and the fitted exponent of
        ``omega_max ~ N^p``, the largest stiffness ratio and its exponent.
        ``values`` holds them by N. Empty if the table is.
    """
    if frequencies.empty:
        return []
    first, last = frequencies.iloc[0], frequencies.iloc[-1]
    growth = fit_slope(frequencies.N, frequencies.omega_max)
    ratio_growth = fit_slope(frequencies.N, frequencies.stiffness_ratio)
    return [Finding(
        "the crane family",
        f"Lowest natural frequency (K(q(0)), M) from {frequencies.omega_1.min():.3g} to "
        f"{frequencies.omega_1.max():.3g} rad/s over N = {int(first.N)}..{int(last.N)} "
        f"({', '.join(f'{w:.3g}' for w in frequencies.omega_1)}); highest from {first.omega_max:.3g} rad/s "
        f"(N = {int(first.N)}) to {last.omega_max:.3g} rad/s (N = {int(last.N)}), fitted ~ N^{growth:.2f}; "
        f"stiffness ratio (ω_max/ω_1)² up to {last.stiffness_ratio:.1g} (N = {int(last.N)}), "
        f"fitted ~ N^{ratio_growth:.2f}.",
        values={"omega_1": dict(zip(frequencies.N.astype(int), frequencies.omega_1)),
                "omega_max": dict(zip(frequencies.N.astype(int), frequencies.omega_max)),
                "omega_max_exponent": growth, "stiffness_ratio_exponent": ratio_growth,
                "largest_stiffness_ratio": float(last.stiffness_ratio)},
    )]


def target_findings(targets: pd.DataFrame) -> list[Finding]:
    """One finding per target of :func:`~reducedbasis_studies.scaling.evaluate_targets`.

    Parameters
    ----------
    targets : pandas.DataFrame
        Columns ``target, measured, threshold, met, factor, note`` (units
        those of each target: slopes dimensionless, speed-ups as ratios of
        wall times, tip errors relative).

    Returns
    -------
    list of Finding
        Topic ``targets``, in the table's order. ``holds`` is the target's
        ``met`` (None for a row without a threshold, given for reference);
        the text says how far inside (``factor`` > 1) or outside the
        threshold the measurement lies.
    """
    findings = []
    for t in targets.itertuples():
        values = {"measured": float(t.measured), "threshold": float(t.threshold), "factor": float(t.factor)}
        if not np.isfinite(t.threshold):
            findings.append(Finding("targets", f"{t.target}: {t.measured:.3g} ({t.note}).", values=values))
            continue
        if not np.isfinite(t.measured):
            how = "not measured"
        elif t.met:
            how = f"{t.factor:.2f}x inside the threshold" if np.isfinite(t.factor) else "inside the threshold"
        else:
            how = f"off by a factor {1 / t.factor:.2f}"
        findings.append(Finding(
            "targets", f"{t.target}: {t.measured:.3g} against {t.threshold:g} ({how})"
            + (f"; {t.note}" if t.note else "") + ".", holds=bool(t.met), values=values))
    return findings


def profile_findings(profile: pd.DataFrame, steps: int, N: int, top: int = 3) -> list[Finding]:
    """What one profiled ``full`` run spends its time on, and whether it factorises inside the loop.

    Parameters
    ----------
    profile : pandas.DataFrame
        :func:`~reducedbasis_studies.scaling.profile_run` of one ``full`` run
        (columns ``function, calls, own_s``), by own time.
    steps : int
        Time steps of that run.
    N : int
        Its size (sections).
    top : int
        Functions named.

    Returns
    -------
    list of Finding
        The ``top`` functions by own time, and the claim that no
        factorisation routine (:data:`FACTORISATION`) is called more than
        once over the ``steps`` steps (``holds``).
    """
    head = profile.head(top)
    names = profile.function.str
    factor = profile[names.contains(FACTORISATION) & ~names.contains("flops.py")]
    calls = {_short_name(f): int(c) for f, c in zip(factor.function, factor.calls)}
    most = max(calls.values(), default=0)
    return [
        Finding("full", f"Profile of one full run at N = {N} ({steps} steps), most own time: "
                + ", ".join(f"{_short_name(r.function)} ({r.own_s:.3g} s, {_calls(int(r.calls))})"
                            for r in head.itertuples()) + ".",
                values={"top": list(head.function), "steps": int(steps)}),
        Finding("full", "No factorisation inside the step loop: each factorisation routine of the profile "
                f"is called at most once ({', '.join(f'{n}: {c}' for n, c in calls.items()) or 'none found'})"
                ".",
                holds=bool(most <= 1), values={"factorisation_calls": calls}),
    ]


def unreduced_findings(table: pd.DataFrame, details: Sequence[Mapping], settings: ScalingSettings,
                       profile: pd.DataFrame | None = None) -> list[Finding]:
    """``full``, ``solve_ivp`` BDF and Radau at the largest n.

    Parameters
    ----------
    table, details
        Of :func:`~reducedbasis_studies.scaling.scaling_study`.
    settings : ScalingSettings
    profile : pandas.DataFrame, optional
        Profile of one ``full`` run at the largest size (:func:`time_profiles`).

    Returns
    -------
    list of Finding
        Topics ``full`` (step, cost per step, wall time, tip error; the
        profile) and ``solve_ivp`` (BDF's steps and their growth with N, its
        wall time or extrapolation with the lower bound; Radau's steps and
        cost relative to ``full``).
    """
    n_max, at = _at_largest(table)
    findings = []
    full = at.loc["full"]
    findings.append(Finding(
        "full",
        f"At n = {n_max}: step {full.step_s:g} s ({int(full.steps)} steps), "
        f"{full.wall_per_step_s * 1e6:.0f} µs per step, {full.wall_s:.3f} s for the {full.span_s:g} s, "
        f"tip error {full.tip_err_rel:.1e}.",
        values={"step_s": float(full.step_s), "steps": int(full.steps), "wall_s": float(full.wall_s),
                "wall_per_step_s": float(full.wall_per_step_s), "tip_err_rel": float(full.tip_err_rel)},
    ))
    if profile is not None:
        findings += profile_findings(profile, int(full.steps), int(at.loc["full", "N"]))
    if "full_solve_ivp" in at.index:
        bdf = at.loc["full_solve_ivp"]
        measured = table[(table.solver == "full_solve_ivp") & ~table.extrapolated.astype(bool)]
        measured = measured.sort_values("N")
        growth = bdf_step_growth(table)
        parts = []
        if len(measured):
            parts.append(f"BDF needs {int(measured.steps.iloc[-1])} steps at N = {int(measured.N.iloc[-1])}, "
                         "the largest size run over the whole span")
            if np.isfinite(growth):
                parts[-1] += (f" (growing like N^{growth:.2f} between N = {int(measured.N.iloc[-2])} and "
                              f"{int(measured.N.iloc[-1])})")
        extrapolation = dict(details[-1].get("bdf_extrapolation", {})) if details else {}
        if bool(bdf.extrapolated) and extrapolation:
            online = float(at.loc["reduced_global", "wall_s"]) if "reduced_global" in at.index else np.nan
            lower = float(extrapolation["lower_bound_s"])
            parts.append(
                f"at n = {n_max} it was run over the first {extrapolation['measured_span_s']:g} s only "
                f"({int(extrapolation['measured_steps'])} steps) and its {settings.duration:g} s cost "
                f"extrapolated with {extrapolation['steps_per_second']:.3g} steps per simulated s "
                f"(~ N^{extrapolation['exponent']:.2f} from N = {int(extrapolation['from_N'])}): "
                f"{bdf.wall_s:.3g} s ({bdf.wall_s / 3600:.2g} h); lower bound, one right-hand side per step: "
                f"{lower:.3g} s, {lower / online:.2g}x the reduced_global online time")
        else:
            parts.append(f"at n = {n_max}: {int(bdf.steps)} steps, {bdf.wall_s:.3g} s, tip error "
                         f"{bdf.tip_err_rel:.1e}"
                         + (" (over the measured span)" if bool(bdf.extrapolated) else ""))
        text = "; ".join(parts)
        findings.append(Finding(
            "solve_ivp", text[0].upper() + text[1:] + ".",
            values={"steps_growth_exponent": growth, "wall_s": float(bdf.wall_s),
                    "extrapolated": bool(bdf.extrapolated), "extrapolation": extrapolation},
        ))
    if "full_solve_ivp_radau" in at.index:
        radau = at.loc["full_solve_ivp_radau"]
        bdf_steps = (f" (BDF: {int(at.loc['full_solve_ivp', 'steps'])}"
                     + (", extrapolated)" if bool(at.loc["full_solve_ivp", "extrapolated"]) else ")")
                     if "full_solve_ivp" in at.index else "")
        findings.append(Finding(
            "solve_ivp",
            f"Radau IIA with the same mass-matrix form needs {int(radau.steps)} steps at n = {n_max}"
            f"{bdf_steps}: {radau.wall_s:.3g} s, {radau.wall_s / full.wall_s:.1f}x the wall time of full, "
            f"{radau.wall_per_step_s * 1e6:.0f} µs per step.",
            values={"steps": int(radau.steps), "wall_s": float(radau.wall_s),
                    "over_full": float(radau.wall_s / full.wall_s)},
        ))
    return findings


def reduced_findings(table: pd.DataFrame, details: Sequence[Mapping],
                     settings: ScalingSettings) -> list[Finding]:
    """``reduced_snapshots`` and ``reduced_global`` at the largest n.

    Parameters
    ----------
    table, details
        Of :func:`~reducedbasis_studies.scaling.scaling_study` (the time
        breakdown is that of the last size).
    settings : ScalingSettings
        ``T``, ``dt`` (s) and ``training_scale``.

    Returns
    -------
    list of Finding
        Topic ``reduced_snapshots``: m, tip error, wall time and speed-up
        over ``full``, the bound ``T / ((m - 1) dt)`` on that speed-up when
        only the unreduced segments cost, and the time shares by part
        (:func:`time_shares`). Topic ``reduced_global``: m, tip error,
        online wall time and speed-up, offline cost and how many online runs
        repay it; and the online cost per step over all sizes.
    """
    n_max, at = _at_largest(table)
    full = at.loc["full"]
    findings = []
    snap = at.loc["reduced_snapshots"]
    bound = settings.T / (max(int(snap.m) - 1, 1) * settings.dt)
    share = time_shares(details[-1]["snapshot_breakdown"]) if details else pd.Series(dtype=int)
    speedup = full.wall_s / snap.wall_s
    findings.append(Finding(
        "reduced_snapshots",
        f"At n = {n_max}: m = {int(snap.m)}, tip error {snap.tip_err_rel:.1e}, {snap.wall_s:.3f} s, "
        f"speed-up over full {speedup:.2g}x; were the unreduced segments its only cost, the speed-up "
        f"would be T/((m-1)Δt) = {bound:.1f}.",
        values={"m": int(snap.m), "tip_err_rel": float(snap.tip_err_rel), "wall_s": float(snap.wall_s),
                "speedup": float(speedup), "bound": float(bound)},
    ))
    if len(share):
        findings.append(Finding(
            "reduced_snapshots",
            "Of its time: " + ", ".join(f"{name} {value}%" for name, value in share.items())
            + f" (segments: {int(snap.unreduced_steps)} unreduced steps).",
            values={"shares_percent": {name: int(value) for name, value in share.items()},
                    "unreduced_steps": int(snap.unreduced_steps)},
        ))
    glob = at.loc["reduced_global"]
    off = at.loc["reduced_global_offline"]
    gain = full.wall_s - glob.wall_s
    repaid = off.wall_s / gain if gain > 0 else np.inf
    findings.append(Finding(
        "reduced_global",
        f"At n = {n_max}: m = {int(glob.m)}, tip error {glob.tip_err_rel:.1e} (trained at "
        f"{settings.training_scale:g} x the amplitudes), online {glob.wall_s * 1e3:.1f} ms "
        f"({glob.wall_per_step_s * 1e6:.0f} µs per step), speed-up over full "
        f"{full.wall_s / glob.wall_s:.3g}x. "
        f"Offline {off.wall_s:.3f} s (training run, SVD, projection): "
        + (f"repaid after {repaid:.1f} online runs." if gain > 0 else "never repaid (online is not faster)."),
        values={"m": int(glob.m), "tip_err_rel": float(glob.tip_err_rel), "online_s": float(glob.wall_s),
                "speedup": float(full.wall_s / glob.wall_s), "offline_s": float(off.wall_s),
                "repaid_after_runs": float(repaid)},
    ))
    online = table[table.solver == "reduced_global"].sort_values("n")
    per_step = online.wall_per_step_s * 1e6
    low, high = online.loc[per_step.idxmin()], online.loc[per_step.idxmax()]
    findings.append(Finding(
        "reduced_global",
        f"Online wall time per step over n = {int(online.n.iloc[0])}..{int(online.n.iloc[-1])}: "
        f"{per_step.min():.0f} µs (n = {int(low.n)}) to {per_step.max():.0f} µs (n = {int(high.n)}), "
        f"a ratio of {per_step.max() / per_step.min():.2g}.",
        values={"per_step_us": dict(zip(online.n.astype(int), per_step)),
                "ratio": float(per_step.max() / per_step.min())},
    ))
    return findings


def small_size_findings(table: pd.DataFrame, below: int = 100, solvers: Sequence[str] = (
        "full", "reduced_snapshots", "reduced_global")) -> list[Finding]:
    """Cost per step and per simulated second of the fixed-step solvers below ``n = below``.

    Parameters
    ----------
    table : pandas.DataFrame
        The scaling table.
    below : int
        Sizes with ``n < below`` count as small.
    solvers : sequence of str

    Returns
    -------
    list of Finding
        Topic ``small sizes``: per solver the range of wall time per step
        (µs) and the fitted log-log slope of wall time per simulated second
        against n over those sizes (at least two sizes needed; else none).
    """
    small = table[table.n < below]
    if small.n.nunique() < 2:
        return []
    parts, values = [], {}
    for solver in solvers:
        rows = small[small.solver == solver].sort_values("n")
        if rows.empty:
            continue
        per_step = rows.wall_per_step_s * 1e6
        steps = [int(s) for s in rows.steps]
        slope = fit_slope(rows.n, rows.wall_per_sim_s)
        parts.append(f"{solver} {per_step.min():.0f}-{per_step.max():.0f} µs per step "
                     f"(steps {', '.join(map(str, steps))}; slope per simulated second {slope:.2f})")
        values[solver] = {"per_step_us": list(per_step), "steps": steps, "slope": slope}
    sizes = sorted(int(n) for n in small.n.unique())
    return [Finding("small sizes", f"Below n = {below} (n = {', '.join(map(str, sizes))}): "
                    + "; ".join(parts) + ".", values=values)]


def accuracy_findings(accuracy: pd.DataFrame, settings: ScalingSettings,
                      frequencies: pd.DataFrame | None = None) -> list[Finding]:
    """Reference accuracy and the float64 round-off floor (:func:`accuracy_table`).

    Parameters
    ----------
    accuracy : pandas.DataFrame
        :func:`accuracy_table`.
    settings : ScalingSettings
        ``full_tol`` and ``reduced_tol``, the targets the floor is compared with.
    frequencies : pandas.DataFrame, optional
        :func:`frequency_table`: the stiffness ratio that amplifies the
        rounding of the data.

    Returns
    -------
    list of Finding
        Topic ``accuracy and round-off``: the reference's worst estimated
        error and where it was integrated in extended precision; the floor
        per N, how much it rises and where it falls; at the largest size
        with a floor, the arithmetic-only part and the claim that the floor
        is mostly the rounding of the data (arithmetic below half of it,
        ``holds``); and the claim that every floor lies below both targets
        (``holds``).
    """
    topic = "accuracy and round-off"
    extended = [int(N) for N in accuracy[accuracy.extended_precision.astype(bool)].N]
    worst_reference = float(accuracy.estimated_error.max())
    findings = [Finding(
        topic, f"Reference: estimated tip error (step halving) at most {worst_reference:.1e}"
        + (f"; integrated in extended precision for N = {', '.join(map(str, extended))}" if extended else "")
        + ".", values={"worst_estimated_error": worst_reference, "extended_N": extended})]
    floors = accuracy.dropna(subset=["floor"])
    if floors.empty:
        return findings
    sizes, values = floors.N.to_numpy(dtype=int), floors.floor.to_numpy(dtype=float)
    falls = [(int(a), int(b)) for a, b, fa, fb in zip(sizes, sizes[1:], values, values[1:]) if fb < fa]
    rise = floors.floor.iloc[-1] / floors.floor.iloc[0]
    findings.append(Finding(
        topic, "The float64 round-off floor (full in float64 against the same run in extended precision): "
        + ", ".join(f"{f:.1g} (N = {int(n)})" for n, f in zip(floors.N, floors.floor))
        + f"; a factor {rise:.1g} from N = {int(floors.N.iloc[0])} to {int(floors.N.iloc[-1])}"
        + (", falling from N = " + ", ".join(f"{a} to {b}" for a, b in falls) if falls
           else ", rising at every size")
        + ".", values={"floor": dict(zip(sizes, values)), "rise": float(rise), "falls": falls}))
    big = floors.iloc[-1]
    share = big.floor_arithmetic_only / big.floor
    amplified = ""
    if frequencies is not None and int(big.N) in set(frequencies.N.astype(int)):
        ratio = float(frequencies.set_index("N").loc[int(big.N), "stiffness_ratio"])
        amplified = (f"; the stiffness ratio (ω_max/ω_1)² = {ratio:.1g} at this size turns relative "
                     f"perturbations of {np.finfo(float).eps / 2:.1g} of the entries into errors of the slow "
                     "response that grow with it")
    findings.append(Finding(
        topic, f"At N = {int(big.N)} the arithmetic alone (float64 data, extended arithmetic) contributes "
        f"{big.floor_arithmetic_only:.1g}, {share:.0%} of the floor ({big.floor:.1g}). Claim: the floor is "
        f"mostly (more than half) the rounding of K, M and p to float64, which every float64 method shares, "
        f"not the solver{amplified}.",
        holds=bool(share < 0.5),
        values={"arithmetic": float(big.floor_arithmetic_only), "share": float(share)}))
    worst = floors.loc[floors.floor.idxmax()]
    findings.append(Finding(
        topic, f"The largest floor, {worst.floor:.1g} (N = {int(worst.N)}), lies below the tip-error targets "
        f"({settings.full_tol:g} unreduced, {settings.reduced_tol:g} reduced).",
        holds=bool(worst.floor < min(settings.full_tol, settings.reduced_tol)),
        values={"largest_floor": float(worst.floor)}))
    return findings


def scaling_findings(table: pd.DataFrame, targets: pd.DataFrame, details: Sequence[Mapping],
                     settings: ScalingSettings, elapsed: float, profile: pd.DataFrame | None = None,
                     frequencies: pd.DataFrame | None = None) -> list[Finding]:
    """Every finding of the notebook, in its order.

    Parameters
    ----------
    table, details
        Of :func:`~reducedbasis_studies.scaling.scaling_study`.
    targets : pandas.DataFrame
        :func:`~reducedbasis_studies.scaling.evaluate_targets`.
    settings : ScalingSettings
    elapsed : float
        Wall time of the sweep (s).
    profile : pandas.DataFrame, optional
        Profile of one ``full`` run at the largest size (:attr:`TimeProfiles.full`).
    frequencies : pandas.DataFrame, optional
        :func:`frequency_table`.

    Returns
    -------
    list of Finding
        :func:`run_findings`, :func:`family_findings`, :func:`target_findings`,
        :func:`unreduced_findings`, :func:`reduced_findings`,
        :func:`small_size_findings`, :func:`accuracy_findings`.
    """
    accuracy = accuracy_table(details, settings.full_tol)
    return (run_findings(table, details, settings, elapsed)
            + (family_findings(frequencies) if frequencies is not None else [])
            + target_findings(targets)
            + unreduced_findings(table, details, settings, profile)
            + reduced_findings(table, details, settings)
            + small_size_findings(table)
            + accuracy_findings(accuracy, settings, frequencies))
