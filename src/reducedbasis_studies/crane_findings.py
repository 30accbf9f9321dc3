"""What the crane notebook states, as :class:`~reducedbasis_studies.findings.Finding` records.

The crane notebook (``notebooks/03_crane.py``) writes the tables of
:mod:`reducedbasis_studies.crane` and :mod:`reducedbasis_studies.crane_checks`
and then only renders what this module computes from them:

- :func:`crane_findings` -- what the runs show: the unreduced run, the
  accuracy of the data runs, the jumps at the updates, both Galerkin forms,
  path derivatives against snapshots, the snapshot tolerance, the
  integration and the linearisation;
- :func:`~reducedbasis_studies.crane_reference_findings.reference_findings`
  (its own module) -- the runs against the reference numbers of
  ``docs/models.md`` and against the paper's statements.

Both are assembled from smaller functions, one per topic, that take only the
tables they read (those of the check tables in
:mod:`reducedbasis_studies.crane_check_findings`). The helpers :func:`largest_jumps`, :func:`backtracking_tips`,
:func:`update_times`, :func:`deformed_frame_times` and :func:`tip_figure_paths`
hold the table and run handling of the notebook's other cells.

Units: m (tip, displacement jumps), m/s, m/s^2, N (LAB forces), s (times),
flops (operation counts); relative errors are fractions unless marked %.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from reducedbasis.grid import TimeGrid

from .crane import CraneStudy
from .crane_check_findings import (
    TIP_SHARE_BUDGET,
    _close,
    _floats,
    _ints,
    cost_findings,
    form_findings,
    integration_findings,
    linearisation_findings,
    tolerance_findings,
)
from .findings import Finding, falls_monotonically, fmt
from .readings import PRACTICAL_READING
from .readings_findings import per_reading_findings
from .settings import PAPER_METHODS, CraneSettings

__all__ = [
    "TIP_SHARE_BUDGET",
    "ROUND_OFF_RELATIVE",
    "JUMP_KEYS",
    "largest_jumps",
    "update_times",
    "backtracking_tips",
    "deformed_frame_times",
    "tip_figure_paths",
    "unreduced_findings",
    "accuracy_findings",
    "jump_findings",
    "form_findings",
    "cost_findings",
    "tolerance_findings",
    "integration_findings",
    "linearisation_findings",
    "crane_findings",
]


#: A displacement jump at most this fraction of the tip peak is round-off (the bound of
#: ``tests/test_crane_study.py`` for the continuity of restart snapshots).
ROUND_OFF_RELATIVE = 1e-12
#: Keys of a run in the jumps table.
JUMP_KEYS = ["method", "form", "start", "source", "b", "m"]

_SNAPSHOTS, _STANDARD = "snapshots", "standard"


# --------------------------------------------------------------- helpers
def _tip_peak(frame: pd.DataFrame) -> tuple[float, float]:
    """Peak of the unreduced tip (m) and its time (s)."""
    full = frame[frame.method == "full"]
    peak = full.loc[full.tip.idxmax()]
    return float(peak.tip), float(peak.t)


def largest_jumps(jumps: pd.DataFrame, method: str | None = None, form: str | None = None,
                  start: str | None = None) -> pd.DataFrame:
    """The largest jump at the updates of every run: ``|jump|`` maximised over the updates.

    Parameters
    ----------
    jumps : pandas.DataFrame
        The jumps table (:meth:`~reducedbasis_studies.crane.CraneStudy.jumps`): keys
        ``method, form, start, source, b, m`` and ``jump_*`` columns (m, m/s, m/s^2, N).
    method, form, start : str, optional
        Keep only the runs of this basis method, Galerkin form and window start.

    Returns
    -------
    pandas.DataFrame
        One row per run, in the order of the table: the keys, then the largest
        ``|jump_tip|`` (m), ``|jump_norm_u|`` (m), ``|jump_norm_v|`` (m/s),
        ``|jump_norm_a|`` (m/s^2) and of each ``jump_tau_*`` column (N).
        The index is the running number over all runs (a filtered table keeps it).
    """
    force_columns = [c for c in jumps.columns if c.startswith("jump_tau")]
    if jumps.empty:  # no updates (or no runs): the columns, no rows
        return pd.DataFrame(columns=[*JUMP_KEYS, "jump_tip", "jump_norm_u", "jump_norm_v", "jump_norm_a",
                                     *force_columns])
    largest = (jumps.assign(**{c: jumps[c].abs() for c in jumps.columns if c.startswith("jump_")})
               .groupby(JUMP_KEYS, sort=False)
               [["jump_tip", "jump_norm_u", "jump_norm_v", "jump_norm_a", *force_columns]].max()
               .reset_index())
    if method is not None:
        largest = largest[largest.method == method]
    if form is not None:
        largest = largest[largest.form == form]
    if start is not None:
        largest = largest[largest.start == start]
    return largest


def update_times(study: CraneStudy, method: str, m: int) -> list[float]:
    """Basis update times (s) of the run of ``method`` and ``m`` (standard form, restart, b = 0)."""
    return [window.t0 for window in study.run(method, m).windows[1:]]


def backtracking_tips(study: CraneStudy, m: int, backtracks: Sequence[float]) -> dict[str, np.ndarray]:
    """Reduced tips (m) of the backtracking figure: reference snapshots per ``b``, then restart at b = 0.

    Parameters
    ----------
    study : CraneStudy
        Holds the snapshot runs of every source and backtrack time.
    m : int
        Basis size.
    backtracks : sequence of float
        Backtrack times (s) of the reference-snapshot runs.

    Returns
    -------
    dict
        Label (``"reference, b = 0.02 s"``, ..., ``"restart, b = 0 s"``) -> tip on the grid (m).
    """
    tips = {f"reference, b = {b:g} s":
            study.crane.tip_displacement(study.run(_SNAPSHOTS, m, source="reference", backtrack=b).u)
            for b in backtracks}
    tips["restart, b = 0 s"] = study.crane.tip_displacement(study.run(_SNAPSHOTS, m).u)
    return tips


def deformed_frame_times(grid: TimeGrid, spacing: float = 0.25,
                         count: int = 8) -> tuple[list[float], list[int]]:
    """Times (s) and grid indices of the deformed frames: ``spacing, 2 spacing, ...`` within the grid.

    Examples
    --------
    >>> deformed_frame_times(TimeGrid(0.005, 160))
    ([0.25, 0.5, 0.75], [50, 100, 150])
    """
    times = [spacing * k for k in range(1, count + 1) if spacing * k <= grid.times[-1] + 1e-12]
    return times, [int(round(t / grid.step)) for t in times]


def tip_figure_paths(figs: Sequence[str], sizes: Sequence[int],
                     directory: str = "../results/manual") -> list[str]:
    """One figure path per basis size: ``figs``, or ``fig<m + 7>_crane_m<m>.png`` under ``directory``.

    Raises
    ------
    ValueError
        If ``figs`` is given and does not name one figure per size.
    """
    paths = list(figs) or [f"{directory}/fig{size + 7:02d}_crane_m{size}.png" for size in sizes]
    if len(paths) != len(sizes):
        raise ValueError(f"figs must name one figure per basis size m = {tuple(sizes)}, got {len(paths)}")
    return paths


def unreduced_findings(frame: pd.DataFrame) -> list[Finding]:
    """The unreduced run: tip peak (m) and its time (s), largest |tau_k| (N), tau(0) (N).

    Parameters
    ----------
    frame : pandas.DataFrame
        The data file (``method, m, start, source, t, tip, tau_1 .. tau_N``), with ``method == "full"`` rows.
    """
    full = frame[frame.method == "full"]
    tip, t = _tip_peak(frame)
    names = [c for c in frame.columns if c.startswith("tau_")]
    peaks = [float(full[name].abs().max()) for name in names]
    initial = [float(full[name].iloc[0]) for name in names]
    text = (f"Tip peak {tip:.4f} m at t = {t:.3f} s; "
            + ", ".join(f"max |{name}| = {value:.2f} N" for name, value in zip(names, peaks))
            + f"; τ(0) = {fmt(initial, '.1g')} N.")
    return [Finding("Unreduced run", text, None,
                    {"tip_peak": tip, "t_peak": t, "tau_peaks": dict(zip(names, peaks)),
                     "tau_initial": dict(zip(names, initial)), "n": int(full.m.iloc[0])})]


def _data_rows(errors: pd.DataFrame, method: str) -> pd.DataFrame:
    """The runs of the data file under the practical reading: standard form, (reduced, restart), b = 0, by m."""
    rows = errors[(errors.form == _STANDARD) & (errors.start == "reduced") & (errors.source == "restart")
                  & (errors.b == 0) & (errors.method == method)]
    return rows.sort_values("m")


def _monotone_finding(topic: str, method: str, rows: pd.DataFrame, prefix: str = "") -> Finding:
    """The claim that the tip err_max (m) of ``rows`` (by m) falls monotonically with m."""
    sizes, values = _ints(rows.m), [float(v) for v in rows.err_max]
    if len(values) < 2:
        return Finding(topic, f"{prefix}{method} was run for one basis size only (m = {sizes}): the trend "
                       f"in m is not measured.", None, {"method": method, "m": sizes, "err_max": values})
    return Finding(topic, f"{prefix}The tip err_max of {method} falls monotonically with m: {fmt(values)} m "
                   f"for m = {sizes}.", falls_monotonically(values),
                   {"method": method, "m": sizes, "err_max": values})


def accuracy_findings(frame: pd.DataFrame, errors: pd.DataFrame, methods: Sequence[str]) -> list[Finding]:
    """Errors of the data runs (standard form, reading (reduced, restart), b = 0) and whether they fall with m.

    Parameters
    ----------
    frame : pandas.DataFrame
        The data file (for the unreduced tip peak, m).
    errors : pandas.DataFrame
        The errors table: ``method, form, source, b, m, err_max`` (tip, m),
        ``tau_err_max`` (N), ``traj_err_rel``.
    methods : sequence of str
        The data file's methods.

    Returns
    -------
    list of Finding
        Per method: the errors (tip in m and in % of the tip peak, LAB forces
        in N, whole vector relative), then the claim that the tip err_max falls
        monotonically with m (:func:`~reducedbasis_studies.findings.falls_monotonically`).
    """
    topic = "Accuracy of the data runs (standard form, reading (reduced, restart), no backtracking)"
    tip, _ = _tip_peak(frame)
    findings = []
    for method in methods:
        rows = _data_rows(errors, method)
        if rows.empty:
            continue
        percent = [100 * float(v) / tip for v in rows.err_max]
        findings.append(Finding(
            topic, f"{method}, m = {_ints(rows.m)}: tip err_max {fmt(rows.err_max)} m "
            f"({fmt(percent, '.2g')} % of the tip peak); LAB-force error {fmt(rows.tau_err_max)} N; "
            f"whole-vector error {fmt(rows.traj_err_rel)}.", None,
            {"method": method, "m": _ints(rows.m), "err_max": [float(v) for v in rows.err_max],
             "err_max_percent": percent, "tau_err_max": [float(v) for v in rows.tau_err_max],
             "traj_err_rel": [float(v) for v in rows.traj_err_rel]}))
        findings.append(_monotone_finding(topic, method, rows))
    return findings


def _upper_columns(rows: pd.DataFrame) -> list[str]:
    return [c for c in rows.columns if c.endswith("_upper")]


def jump_findings(frame: pd.DataFrame, errors: pd.DataFrame, jumps: pd.DataFrame,
                  backtracks: Sequence[float]) -> list[Finding]:
    """Jumps at the updates of the snapshot runs (standard form, reduced start), with and without backtracking.

    Parameters
    ----------
    frame : pandas.DataFrame
        The data file (for the unreduced tip peak, m: the round-off scale).
    errors : pandas.DataFrame
        The errors table (tip err_max, m, of each source and backtrack time).
    jumps : pandas.DataFrame
        The jumps table (m, m/s, m/s^2, N).
    backtracks : sequence of float
        Backtrack times b (s).

    Returns
    -------
    list of Finding
        Per source and b: the largest jumps of the tip (m), ``||u'||`` (m/s)
        and the upper-partition LAB forces (N). For restart snapshots at b = 0,
        the claim that the displacement (and the constitutive LAB force) is
        continuous to round-off (``|jump| <= ROUND_OFF_RELATIVE`` times the tip
        peak, resp. the largest |tau_k|), and the jumps of the velocity,
        acceleration and upper-partition forces. Per source and b > 0, the
        paper's remedy: backtracking makes the largest jump (``||u'||`` for
        restart, tip for reference snapshots) smaller at every size; holds only
        if it does at all sizes.
    """
    topic = "Jumps at the updates (largest over the updates, snapshots, standard form, reduced start)"
    tip_peak, _ = _tip_peak(frame)
    snap = largest_jumps(jumps, _SNAPSHOTS, _STANDARD, "reduced")
    findings = []
    for source in ("restart", "reference"):
        for b in backtracks:
            rows = snap[(snap.source == source) & _close(snap.b, b)]
            if rows.empty:
                continue
            upper = float(rows[_upper_columns(rows)].max(axis=1).max())
            findings.append(Finding(
                topic, f"{source}, b = {b:g} s: largest |jump| of the tip {rows.jump_tip.max():.2g} m, "
                f"‖u̇‖ {rows.jump_norm_v.max():.2g} m/s, upper-partition LAB force {upper:.2g} N "
                f"(per m = {_ints(rows.m)}: tip {fmt(rows.jump_tip, '.2g')} m; "
                f"‖u̇‖ {fmt(rows.jump_norm_v, '.2g')} m/s).", None,
                {"source": source, "b": float(b), "m": _ints(rows.m),
                 "jump_tip": [float(v) for v in rows.jump_tip],
                 "jump_norm_v": [float(v) for v in rows.jump_norm_v], "jump_tau_upper": upper}))
    restart0 = snap[(snap.source == "restart") & (snap.b == 0)]
    if len(restart0):
        full = frame[frame.method == "full"]
        tau_scale = float(full[[c for c in frame.columns if c.startswith("tau_")]].abs().max().max())
        constitutive = [c for c in restart0.columns if c.startswith("jump_tau") and not c.endswith("_upper")]
        jump_u = float(restart0.jump_norm_u.max())
        jump_tau = float(restart0[constitutive].max().max())
        upper = float(restart0[_upper_columns(restart0)].max().max())
        bound_u, bound_tau = ROUND_OFF_RELATIVE * tip_peak, ROUND_OFF_RELATIVE * tau_scale
        findings.append(Finding(
            topic, f"Restart snapshots, b = 0: the displacement and the constitutive LAB force are "
            f"continuous across the updates to round-off (at most {ROUND_OFF_RELATIVE:g} of the tip peak "
            f"and of the largest |tau|): largest ‖u‖ jump {jump_u:.1g} m, constitutive-force jump "
            f"{jump_tau:.1g} N.", bool(jump_u <= bound_u and jump_tau <= bound_tau),
            {"jump_norm_u": jump_u, "jump_tau": jump_tau, "bound_u": bound_u, "bound_tau": bound_tau}))
        jump_v, jump_a = float(restart0.jump_norm_v.max()), float(restart0.jump_norm_a.max())
        findings.append(Finding(
            topic, f"Restart snapshots, b = 0: the velocity jumps by {jump_v:.2g} m/s at most (the "
            f"snapshots, a few dt apart, carry the velocity too); the acceleration, and the LAB forces of "
            f"the upper partition that depend on it, jump by up to {jump_a:.2g} m/s² and {upper:.2g} N.",
            None, {"jump_norm_v": jump_v, "jump_norm_a": jump_a, "jump_tau_upper": upper}))
    for source in ("restart", "reference"):
        base = snap[(snap.source == source) & (snap.b == 0)].set_index("m")
        base_err = errors[(errors.method == _SNAPSHOTS) & (errors.form == _STANDARD)
                          & (errors.start == "reduced") & (errors.source == source)]
        for b in [b for b in backtracks if b > 0]:
            other = snap[(snap.source == source) & _close(snap.b, b)].set_index("m")
            if base.empty or other.empty:
                continue
            key, name, unit = (("jump_norm_v", "‖u̇‖", "m/s") if source == "restart"
                               else ("jump_tip", "tip", "m"))
            smaller = int((other[key] < base[key]).sum())
            err0 = base_err[base_err.b == 0].set_index("m").err_max
            errb = base_err[_close(base_err.b, b)].set_index("m").err_max
            findings.append(Finding(
                topic, f"Backtracking by b = {b:g} s (the paper's remedy for the jumps) makes the largest "
                f"{name} jump of {source} snapshots smaller at every size: it is smaller at {smaller} of "
                f"{len(other)} sizes ({fmt(base[key], '.2g')} → {fmt(other[key], '.2g')} {unit}).",
                smaller == len(other),
                {"source": source, "b": float(b), "quantity": key, "smaller": smaller, "sizes": len(other),
                 "before": _floats(base[key]), "after": _floats(other[key])}))
            text = (f"Backtracking by b = {b:g} s, {source} snapshots: tip err_max {fmt(err0, '.3g')} → "
                    f"{fmt(errb, '.3g')} m")
            if source == "restart":
                text += (f"; backtracking makes the displacement of restart snapshots jump, the tip by up to "
                         f"{other.jump_tip.max():.2g} m (b = 0: {base.jump_tip.max():.2g} m)")
            findings.append(Finding(topic, text + ".", None, {
                "source": source, "b": float(b), "err_max_before": _floats(err0),
                "err_max_after": _floats(errb), "jump_tip_before": float(base.jump_tip.max()),
                "jump_tip_after": float(other.jump_tip.max())}))
    return findings


def crane_findings(frame: pd.DataFrame, errors: pd.DataFrame, jumps: pd.DataFrame, forms: pd.DataFrame,
                   costs: pd.DataFrame, tolerance: pd.DataFrame, integration: pd.DataFrame,
                   exact: pd.DataFrame, settings: CraneSettings,
                   figures: tuple[str, str] = PRACTICAL_READING) -> list[Finding]:
    """What the crane runs show, computed from the notebook's tables.

    Parameters
    ----------
    frame, errors, jumps, forms, costs, tolerance, integration, exact : pandas.DataFrame
        The tables of the crane notebook (``docs/outputs.md``): the data file,
        the errors, jumps, forms, cost, tolerance, integration and exact tables.
    settings : CraneSettings
        The study's settings (data methods, compared methods, backtrack times
        in s, reduced rtol).
    figures : (start, source)
        The reading Figs. 11-14 are drawn under.

    Returns
    -------
    list of Finding
        :func:`unreduced_findings`, :func:`accuracy_findings`, the paper's
        statements per reading
        (:func:`~reducedbasis_studies.readings_findings.per_reading_findings`
        of the tip err_max, standard form, b = 0), :func:`jump_findings`, :func:`form_findings`, :func:`cost_findings`,
        :func:`tolerance_findings`, :func:`integration_findings`,
        :func:`linearisation_findings`, in this order.
    """
    n = int(frame[frame.method == "full"].m.iloc[0])
    return [*unreduced_findings(frame),
            *accuracy_findings(frame, errors, settings.methods),
            *per_reading_findings(errors[(errors.form == _STANDARD) & (errors.b == 0)],
                                  [method for method in PAPER_METHODS if method in settings.methods],
                                  settings.m, figures),
            *jump_findings(frame, errors, jumps, settings.backtracks),
            *form_findings(forms, settings.compared),
            *cost_findings(costs, n),
            *tolerance_findings(tolerance),
            *integration_findings(integration),
            *linearisation_findings(exact)]


# ------------------------------------------------ against docs and the paper
