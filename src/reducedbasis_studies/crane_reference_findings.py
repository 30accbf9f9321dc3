"""The crane's runs against the reference numbers of ``docs/models.md`` and the paper's statements.

:func:`reference_findings` (notebook 03) compares the unreduced run, the
exact model and, for the study's default settings, the reduced runs with the
numbers written down in ``docs/models.md`` (:class:`Reference` constants
below, each with its tolerance and the section that states it), reads the
snapshot-tolerance table against what that section expects, and states the
paper's claims (:func:`paper_findings`). What the runs show without a
reference is :func:`reducedbasis_studies.crane_findings.crane_findings`.

Units: m (tip), s (times), N (LAB forces); relative errors are fractions
unless marked %.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from reducedbasis.grid import TimeGrid
from reducedbasis.tolerances import SNAPSHOT_ATOL_RELATIVE

from .crane_check_findings import TIP_SHARE_BUDGET, _close, _cost_rows, _e, _floats
from .crane_findings import (
    _SNAPSHOTS,
    _STANDARD,
    ROUND_OFF_RELATIVE,
    _data_rows,
    _monotone_finding,
    _tip_peak,
    largest_jumps,
)
from .findings import Finding, fmt
from .readings import PRACTICAL_READING, reading_label, reading_rows
from .settings import CraneSettings

__all__ = ["Reference", "TIP_PEAK", "TIP_PEAK_TIME", "TAU_PEAKS", "EXACT_TIP_PERCENT",
           "FIRST_SPEC_EXACT_VECTOR_PERCENT", "HALVING_RATIO", "REDUCED_TIP_ERR_MAX", "PAPER_TIP_PEAK",
           "SNAPSHOT_ATOL_PROBE", "SNAPSHOT_SHIFT_EXPECTED", "FIRST_SPEC_SNAPSHOT_ATOL_RELATIVE",
           "compare_with_reference", "snapshot_tolerance_expectations", "paper_findings", "reference_findings"]


@dataclass(frozen=True)
class Reference:
    """A number the crane notebook compares a measurement with.

    Attributes
    ----------
    label : str
        What the number is (e.g. ``"tip peak"``).
    value : float
        The reference value, in ``unit``.
    tolerance : float
        Largest ``|measured - value|`` (in ``unit``) for the measurement to agree.
    unit : str
        Unit of ``value`` and ``tolerance`` (``""`` for a ratio).
    source : str
        Where the value is stated (a file of this repository and its section).
    """

    label: str
    value: float
    tolerance: float
    unit: str
    source: str


_REFERENCE_NUMBERS = "docs/models.md, Reference numbers"
_VALIDATION = "docs/models.md, Geometrically exact validation model"
_DEPARTURES = "docs/models.md, Departures from the first specification"
_SPACING = "docs/models.md, Snapshot spacing and segment tolerance"

# The unreduced paper case (N = 2, linear model, 0.005 s grid, 0-2 s): docs/models.md, "Reference numbers".
#: Tip peak, m.
TIP_PEAK = Reference("tip peak", 0.0868, 0.0005, "m", _REFERENCE_NUMBERS)
#: Time of the tip peak, s.
TIP_PEAK_TIME = Reference("time of the tip peak", 1.14, 0.01, "s", _REFERENCE_NUMBERS)
#: Largest |tau_1|, |tau_2| of the unreduced run, N.
TAU_PEAKS = (Reference("max |tau_1|", 21.7, 0.1, "N", _REFERENCE_NUMBERS),
             Reference("max |tau_2|", 7.5, 0.1, "N", _REFERENCE_NUMBERS))
# The exact model against the linear one, paper amplitudes: docs/models.md, "Geometrically exact
# validation model" and "Departures from the first specification".
#: Exact against linear tip: largest difference in % of the linear tip peak (measured 1.50 %, as expected).
EXACT_TIP_PERCENT = Reference("largest tip difference of the exact model from the linear one, in % of the "
                              "tip peak", 1.5, 0.1, "%", _VALIDATION)
#: Exact against linear deflection vector, in % of its largest norm: the first specification
#: expected about 5 %; docs/models.md records the measured 3.36 % as a departure.
FIRST_SPEC_EXACT_VECTOR_PERCENT = Reference(
    "largest whole-vector difference of the exact model from the linear one, in % of the largest norm",
    5.0, 0.5, "%", "expected by the first specification; " + _DEPARTURES)
#: max ||u_exact - u_lin|| falls by about this factor when the angle amplitudes halve
#: (first-order agreement), docs/models.md, "Geometrically exact validation model".
HALVING_RATIO = Reference("halving ratio of max ||u_exact - u_lin||", 4.0, 0.5, "", _VALIDATION)
#: Tip err_max (m) per basis size of the reduced runs with the settings of docs/models.md, "Reduced
#: crane runs" (snapshots, restart, standard form, T = 0.4 s, dt = 0.01 s, rtol 1e-12), stated in
#: "Reference numbers"; the tolerance is half a unit of the last digit stated.
REDUCED_TIP_ERR_MAX = {m: Reference(f"tip err_max of snapshots, m = {m}", value, tolerance, "m",
                                     _REFERENCE_NUMBERS)
                       for m, value, tolerance in ((4, 0.039, 5e-4), (5, 0.028, 5e-4), (6, 0.010, 5e-4),
                                                   (7, 0.0014, 5e-5))}
#: The paper's tip peak, m ("near the paper's 0.08", docs/models.md, "Study 2"); stated, not judged.
PAPER_TIP_PEAK = 0.08
#: The first window's absolute segment tolerance (m) at which the snapshot-tolerance
#: expectations are read: the segment tolerance the study uses, 1e-14, taken as an absolute value.
SNAPSHOT_ATOL_PROBE = 1e-14
#: Expected largest tip shift (m) per snapshot spacing dt (s) at the tolerance whose first-window
#: absolute value is nearest :data:`SNAPSHOT_ATOL_PROBE`, against the tightest run: at dt = 0.01 s
#: within :data:`TIP_SHARE_BUDGET` ("the shift at 1e-14 is 1e-8 m or less"); at dt = 0.005 s up to
#: 3e-3 m, "as much as the basis error itself (2.8e-3 m at m = 7)" (docs/models.md, "Snapshot
#: spacing and segment tolerance").
SNAPSHOT_SHIFT_EXPECTED = {0.01: TIP_SHARE_BUDGET, 0.005: 3e-3}
#: The first specification's bound on the snapshot segments' absolute tolerance, times the
#: segment's largest |u| (docs/models.md, "Departures from the first specification").
FIRST_SPEC_SNAPSHOT_ATOL_RELATIVE = 1e-8

def _lookup(mapping: dict[float, float], key: float) -> float | None:
    """``mapping[key]`` for a float key compared to round-off, ``None`` if absent."""
    for candidate, value in mapping.items():
        if _close([candidate], key)[0]:
            return value
    return None


def compare_with_reference(topic: str, reference: Reference, measured: float) -> Finding:
    """Whether ``measured`` agrees with ``reference`` within its tolerance.

    Parameters
    ----------
    topic : str
    reference : Reference
    measured : float
        In the reference's unit.

    Returns
    -------
    Finding
        ``holds`` is ``|measured - reference.value| <= reference.tolerance``; values
        ``measured, reference, tolerance, difference``.

    Examples
    --------
    >>> [compare_with_reference("t", TIP_PEAK, tip).holds for tip in (0.0870, 0.0880)]
    [True, False]
    """
    difference = float(measured) - reference.value
    unit = f" {reference.unit}" if reference.unit else ""
    label = reference.label[:1].upper() + reference.label[1:]
    text = (f"{label}: {float(measured):.4g}{unit}, within {reference.tolerance:g}{unit} "
            f"of {reference.value:g}{unit} ({reference.source}).")
    return Finding(topic, text, bool(abs(difference) <= reference.tolerance),
                   {"measured": float(measured), "reference": reference.value,
                    "tolerance": reference.tolerance, "difference": difference})


# ------------------------------------------------------ what the runs show
def _is_paper_case(settings: CraneSettings, grid: TimeGrid) -> bool:
    """Whether the runs are the case of the reference numbers: two sections, 0 to 2 s."""
    return settings.n_sections == 2 and grid.times[-1] >= 2.0 - 1e-12


def _has_reference_runs(settings: CraneSettings) -> bool:
    """Whether the data runs have the settings of :data:`REDUCED_TIP_ERR_MAX` (the study's defaults)."""
    defaults = CraneSettings()
    return (_SNAPSHOTS in settings.methods and settings.T == defaults.T and settings.dt == defaults.dt
            and settings.rtol == defaults.rtol)


def snapshot_tolerance_expectations(frame: pd.DataFrame, tolerance: pd.DataFrame, dt: float) -> list[Finding]:
    """The tolerance table against :data:`SNAPSHOT_SHIFT_EXPECTED` and the first specification's bound.

    Parameters
    ----------
    frame : pandas.DataFrame
        The data file (for the unreduced tip peak, m).
    tolerance : pandas.DataFrame
        The tolerance table (see :func:`tolerance_findings`).
    dt : float
        The study's snapshot spacing (s): where the first specification's bound is judged.

    Returns
    -------
    list of Finding
        Per spacing with an expectation and at least two tolerances: per m the
        tip shift (m) at the tolerance whose first-window absolute value is
        nearest :data:`SNAPSHOT_ATOL_PROBE`; holds if every such shift is within
        the expectation, ``None`` if that tolerance is the tightest run itself
        (nothing compared). Then the claim that the first specification's bound
        :data:`FIRST_SPEC_SNAPSHOT_ATOL_RELATIVE` keeps the tip shift at ``dt``
        within :data:`TIP_SHARE_BUDGET`.
    """
    topic = "Snapshot tolerance against its expectations"
    tip_peak, _ = _tip_peak(frame)
    findings = []
    for spacing, rows in tolerance.groupby("dt"):
        expected = _lookup(SNAPSHOT_SHIFT_EXPECTED, spacing)
        if expected is None or rows.atol_relative.nunique() < 2:
            continue
        tightest = float(rows.atol_relative.min())
        parts, shifts, compared = [], [], True
        for size, group in rows.groupby("m"):
            distance = (np.log10(group.atol_window0) - np.log10(SNAPSHOT_ATOL_PROBE)).abs()
            nearest = group.loc[distance.idxmin()]
            compared = compared and not _close([nearest.atol_relative], tightest)[0]
            shifts.append(float(nearest.shift_max))
            parts.append(f"m = {size}: {nearest.shift_max:.2g} m at atol_relative {nearest.atol_relative:g} "
                         f"(first window {nearest.atol_window0:.1g} m)")
        probe = f"the tolerance whose first-window value is nearest {_e(SNAPSHOT_ATOL_PROBE)} m"
        if compared:
            text = (f"At dt = {spacing:g} s, at {probe}, the tip moves by at most {_e(expected)} m "
                    f"against the tightest run ({rows.atol_window0.min():.0e} m in the first window; "
                    f"expectation from {_SPACING}): " + "; ".join(parts) + ".")
        else:
            text = (f"At dt = {spacing:g} s, {probe} is the tightest run itself (" + "; ".join(parts)
                    + f"), so the expected tip shift of at most {_e(expected)} m ({_SPACING}) is not tested.")
        findings.append(Finding(topic, text, bool(max(shifts) <= expected) if compared else None,
                                {"dt": float(spacing), "expected": expected, "shift_max": shifts,
                                 "compared": compared}))
        loosest = rows[rows.atol_relative == rows.atol_relative.max()]
        peak0 = float((rows.atol_window0 / rows.atol_relative).max())
        findings.append(Finding(
            topic, f"At dt = {spacing:g} s and atol_relative {loosest.atol_relative.iloc[0]:g} the tip "
            f"moves by up to {loosest.shift_max.max():.2g} m. The tolerance follows each segment's largest "
            f"|u|: the first window's segments reach {peak0:.2g} m, the tip later {tip_peak:.3g} m "
            f"({tip_peak / peak0:.0f} times more), so the later windows run at a correspondingly looser "
            f"absolute tolerance.", None,
            {"dt": float(spacing), "loosest_shift_max": float(loosest.shift_max.max()), "window0_peak": peak0,
             "tip_peak_over_window0_peak": tip_peak / peak0}))
    loose = tolerance[_close(tolerance.atol_relative, FIRST_SPEC_SNAPSHOT_ATOL_RELATIVE)
                      & _close(tolerance.dt, dt)]
    if len(loose):
        shift = float(loose.shift_max.max())
        findings.append(Finding(
            topic, f"The first specification's bound, atol at most {FIRST_SPEC_SNAPSHOT_ATOL_RELATIVE:g} "
            f"times the segment's largest |u| ({_DEPARTURES}), keeps the tip within "
            f"{_e(TIP_SHARE_BUDGET)} m at dt = {dt:g} s: it moves the tip by up to {shift:.2g} m. The first "
            f"window starts from rest and its first snapshots are about 1/m² of the segment's peak; the "
            f"study uses atol_relative {SNAPSHOT_ATOL_RELATIVE:g}.",
            shift <= TIP_SHARE_BUDGET, {"dt": float(dt), "shift_max": shift, "budget": TIP_SHARE_BUDGET}))
    return findings


def paper_findings(frame: pd.DataFrame, errors: pd.DataFrame, jumps: pd.DataFrame, costs: pd.DataFrame,
                   methods: Sequence[str], figures: tuple[str, str] = PRACTICAL_READING) -> list[Finding]:
    """The paper's statements about the crane, against the runs.

    Parameters
    ----------
    frame, errors, jumps, costs : pandas.DataFrame
        The data file and the errors, jumps and cost tables.
    methods : sequence of str
        The data file's methods.
    figures : (start, source)
        The reading Figs. 11-14 are drawn under.

    Returns
    -------
    list of Finding
        The tip peak (m) against the paper's 0.08 m (stated, not judged); the
        paper's "accuracy improves with m" per data method (reading
        (reduced, restart)); its jumps at the updates (holds if restart
        snapshots keep the tip continuous to round-off and reference snapshots
        make it jump), and under the figures' reading (holds if the tip jumps
        beyond round-off there); its argument that path
        derivatives are expensive for the crane (holds if the path-derivative
        basis costs at least as much as the snapshot basis at some size).
    """
    topic = "Against the paper"
    tip_peak, _ = _tip_peak(frame)
    findings = [Finding(topic, f"The paper's tip peaks near {PAPER_TIP_PEAK:g} m; the unreduced tip here "
                        f"peaks at {tip_peak:.4f} m ({tip_peak / PAPER_TIP_PEAK:.2f} times that).", None,
                        {"tip_peak": tip_peak, "paper_tip_peak": PAPER_TIP_PEAK})]
    for method in methods:
        rows = _data_rows(errors, method)
        if len(rows):
            findings.append(_monotone_finding(topic, method, rows, "The paper: accuracy improves with m. "))
    snap = largest_jumps(jumps, _SNAPSHOTS, _STANDARD, "reduced")
    restart = snap[(snap.source == "restart") & (snap.b == 0)]
    reference = snap[(snap.source == "reference") & (snap.b == 0)]
    if len(restart) and len(reference):
        bound = ROUND_OFF_RELATIVE * tip_peak
        jump_restart, jump_reference = float(restart.jump_tip.max()), float(reference.jump_tip.max())
        findings.append(Finding(
            topic, f"The paper's Figs. 11–14 show small jumps of the tip at the updates. Restart snapshots "
            f"(the reading a user can run) show none beyond round-off (largest tip jump {jump_restart:.2g} m, "
            f"bound {bound:.1g} m); snapshots taken from the unreduced trajectory (`reference`) do "
            f"(largest {jump_reference:.2g} m, {100 * jump_reference / tip_peak:.2g} % of the tip peak), as "
            f"docs/methods.md (Jumps at updates) describes.",
            bool(jump_restart <= bound < jump_reference),
            {"jump_tip_restart": jump_restart, "jump_tip_reference": jump_reference, "bound": bound}))
    drawn = reading_rows(largest_jumps(jumps, form=_STANDARD), figures)
    drawn = drawn[(drawn.b == 0) & drawn.method.isin(methods)]
    if len(drawn):
        bound = ROUND_OFF_RELATIVE * tip_peak
        largest = drawn.groupby("method", sort=False).jump_tip.max()
        parts = "; ".join(f"{method} {value:.2g} m ({100 * value / tip_peak:.2g} % of the tip peak)"
                          for method, value in largest.items())
        findings.append(Finding(
            topic, f"Under the figures' reading {reading_label(figures)} the tip jumps at the updates by up to: "
            f"{parts} (round-off bound {bound:.1g} m).", bool((largest > bound).all()),
            {"start": figures[0], "source": figures[1], "jump_tip": _floats(largest), "bound": bound}))
    rows = _cost_rows(costs)
    if rows is not None:
        path, snap_costs, common = rows
        share = path.basis_total_flops / snap_costs.basis_total_flops
        dearer = int((share >= 1).sum())
        both = pd.concat([path, snap_costs])
        solve = float((both.basis_total_flops / both.solve_total_flops).max())
        findings.append(Finding(
            topic, f"The paper argues that path derivatives are expensive for the crane (derivatives of "
            f"K(t)). With exact Taylor-series derivatives the path-derivative basis costs "
            f"{fmt(share, '.2g')} of the snapshot basis for m = {common} (dearer at {dearer} of "
            f"{len(common)} sizes); either basis costs at most {solve:.2g} of its reduced solve.", dearer > 0,
            {"m": common, "basis_ratio_path_over_snapshots": _floats(share), "dearer": dearer,
             "basis_over_solve_max": solve}))
    return findings


def reference_findings(frame: pd.DataFrame, errors: pd.DataFrame, jumps: pd.DataFrame, costs: pd.DataFrame,
                       tolerance: pd.DataFrame, exact: pd.DataFrame, settings: CraneSettings,
                       grid: TimeGrid, figures: tuple[str, str] = PRACTICAL_READING) -> list[Finding]:
    """The runs against the reference numbers of ``docs/models.md`` and the paper's statements.

    Parameters
    ----------
    frame, errors, jumps, costs, tolerance, exact : pandas.DataFrame
        The data file and the errors, jumps, cost, tolerance and exact tables.
    settings : CraneSettings
        The study's settings (sections, data methods, snapshot spacing in s).
    grid : TimeGrid
        The output grid: the reference numbers are for 0 to 2 s.
    figures : (start, source)
        The reading Figs. 11-14 are drawn under (for :func:`paper_findings`).

    Returns
    -------
    list of Finding
        For the paper case (two sections, 0 to 2 s) the comparisons with
        :data:`TIP_PEAK`, :data:`TIP_PEAK_TIME`, :data:`TAU_PEAKS`,
        :data:`EXACT_TIP_PERCENT`, :data:`FIRST_SPEC_EXACT_VECTOR_PERCENT` and
        :data:`HALVING_RATIO` (:func:`compare_with_reference`), and, if the data
        runs have the default T, dt and rtol, with :data:`REDUCED_TIP_ERR_MAX`;
        otherwise a note that they are not compared. Then
        :func:`snapshot_tolerance_expectations` and :func:`paper_findings`.
    """
    topic = "Reference numbers (docs/models.md)"
    findings = []
    if _is_paper_case(settings, grid):
        full = frame[frame.method == "full"]
        tip, t = _tip_peak(frame)
        findings += [compare_with_reference(topic, TIP_PEAK, tip),
                     compare_with_reference(topic, TIP_PEAK_TIME, t)]
        findings += [compare_with_reference(topic, reference, float(full[f"tau_{k + 1}"].abs().max()))
                     for k, reference in enumerate(TAU_PEAKS) if f"tau_{k + 1}" in full]
        paper = exact[exact.factor == 1.0]
        if len(paper):
            tip_percent = 100 * float(paper.tip_diff_relative.iloc[0])
            vector_percent = 100 * float(paper.vector_diff_relative.iloc[0])
            findings += [compare_with_reference(topic, EXACT_TIP_PERCENT, tip_percent),
                         compare_with_reference(topic, FIRST_SPEC_EXACT_VECTOR_PERCENT, vector_percent)]
        ratios = exact.halving_ratio.dropna()
        if len(ratios):
            findings.append(compare_with_reference(topic, HALVING_RATIO, float(ratios.iloc[0])))
        if _has_reference_runs(settings):
            rows = _data_rows(errors, _SNAPSHOTS)
            findings += [compare_with_reference(topic, REDUCED_TIP_ERR_MAX[int(r.m)], float(r.err_max))
                         for r in rows.itertuples() if int(r.m) in REDUCED_TIP_ERR_MAX]
    else:
        findings.append(Finding(
            topic, f"Not compared: the reference numbers are for two sections on 0 to 2 s, these runs have "
            f"{settings.n_sections} sections on 0 to {grid.times[-1]:g} s.", None,
            {"n_sections": settings.n_sections, "t_end": float(grid.times[-1])}))
    return [*findings,
            *snapshot_tolerance_expectations(frame, tolerance, settings.dt),
            *paper_findings(frame, errors, jumps, costs, settings.methods, figures)]
