"""What the crane notebook states, as :class:`~reducedbasis_studies.findings.Finding` records.

The crane notebook (``notebooks/03_crane.py``) writes the tables of
:mod:`reducedbasis_studies.crane` and :mod:`reducedbasis_studies.crane_checks`
and then only renders what this module computes from them:

- :func:`crane_findings` -- what the runs show: the unreduced run, the
  accuracy of the data runs, the jumps at the updates, both Galerkin forms,
  path derivatives against snapshots, the snapshot tolerance, the
  integration and the linearisation;
- :func:`reference_findings` -- the runs against the reference numbers of
  ``docs/models.md`` (module constants below) and against the paper's
  statements.

Both are assembled from smaller functions, one per topic, that take only the
tables they read. The helpers :func:`largest_jumps`, :func:`backtracking_tips`,
:func:`update_times`, :func:`deformed_frame_times` and :func:`tip_figure_paths`
hold the table and run handling of the notebook's other cells.

Units: m (tip, displacement jumps), m/s, m/s^2, N (LAB forces), s (times),
flops (operation counts); relative errors are fractions unless marked %.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from reducedbasis.grid import TimeGrid
from reducedbasis.tolerances import SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL

from .crane import CraneStudy
from .findings import Finding, falls_monotonically, fmt
from .readings import PRACTICAL_READING, reading_label, reading_rows
from .readings_findings import per_reading_findings
from .settings import PAPER_METHODS, CraneSettings

__all__ = [
    "Reference",
    "TIP_PEAK",
    "TIP_PEAK_TIME",
    "TAU_PEAKS",
    "EXACT_TIP_PERCENT",
    "FIRST_SPEC_EXACT_VECTOR_PERCENT",
    "HALVING_RATIO",
    "REDUCED_TIP_ERR_MAX",
    "PAPER_TIP_PEAK",
    "TIP_SHARE_BUDGET",
    "SNAPSHOT_ATOL_PROBE",
    "SNAPSHOT_SHIFT_EXPECTED",
    "FIRST_SPEC_SNAPSHOT_ATOL_RELATIVE",
    "ROUND_OFF_RELATIVE",
    "JUMP_KEYS",
    "largest_jumps",
    "update_times",
    "backtracking_tips",
    "deformed_frame_times",
    "tip_figure_paths",
    "compare_with_reference",
    "unreduced_findings",
    "accuracy_findings",
    "jump_findings",
    "form_findings",
    "cost_findings",
    "tolerance_findings",
    "integration_findings",
    "linearisation_findings",
    "crane_findings",
    "snapshot_tolerance_expectations",
    "paper_findings",
    "reference_findings",
]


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
#: The numerics' share of the tip error the crane runs allow, m: docs/models.md, "Reduced crane
#: runs" (rtol 1e-12 "keeps the integrator's share of the tip error below 1e-7 m").
TIP_SHARE_BUDGET = 1e-7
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
#: A displacement jump at most this fraction of the tip peak is round-off (the bound of
#: ``tests/test_crane_study.py`` for the continuity of restart snapshots).
ROUND_OFF_RELATIVE = 1e-12
#: Keys of a run in the jumps table.
JUMP_KEYS = ["method", "form", "start", "source", "b", "m"]

_SNAPSHOTS, _STANDARD = "snapshots", "standard"


# --------------------------------------------------------------- helpers
def _close(values, value: float) -> np.ndarray:
    """Where float ``values`` equal ``value`` to round-off (settings and tables carry the same floats)."""
    return np.isclose(np.asarray(values, dtype=float), float(value), rtol=1e-9, atol=0.0)


def _lookup(mapping: dict[float, float], key: float) -> float | None:
    """``mapping[key]`` for a float key compared to round-off, ``None`` if absent."""
    for candidate, value in mapping.items():
        if _close([candidate], key)[0]:
            return value
    return None


def _e(value: float) -> str:
    """A number in ``g`` format with a short exponent: ``1e-07`` -> ``1e-7``."""
    return f"{value:g}".replace("e-0", "e-").replace("e+0", "e+")


def _floats(values) -> list[float]:
    return [float(value) for value in values]


def _ints(values) -> list[int]:
    return [int(value) for value in values]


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


def form_findings(forms: pd.DataFrame, compared: Sequence[str]) -> list[Finding]:
    """Both Galerkin forms: tip err_max (m), standard against mass-normalised, per compared method.

    Parameters
    ----------
    forms : pandas.DataFrame
        The forms table: ``method, m, err_max_standard, err_max_mass_normalized`` (m), ...
    compared : sequence of str
        The compared methods.

    Returns
    -------
    list of Finding
        Per method: the err_max of both forms per size and at how many sizes
        the mass-normalised one is smaller (``values["better"]`` of ``values["sizes"]``).
    """
    topic = "Galerkin forms (tip err_max, standard → mass-normalised)"
    findings = []
    if not {"err_max_mass_normalized", "err_max_standard"} <= set(forms.columns):
        return findings
    for method in compared:
        rows = forms[forms.method == method]
        if rows.empty:
            continue
        better = int((rows.err_max_mass_normalized < rows.err_max_standard).sum())
        pairs = "; ".join(f"m = {r.m}: {r.err_max_standard:.3g} → {r.err_max_mass_normalized:.3g} m"
                          for r in rows.itertuples())
        findings.append(Finding(
            topic, f"{method}: {pairs}; the mass-normalised form has the smaller error at {better} of "
            f"{len(rows)} sizes.", None,
            {"method": method, "m": _ints(rows.m), "better": better, "sizes": len(rows),
             "err_max_standard": _floats(rows.err_max_standard),
             "err_max_mass_normalized": _floats(rows.err_max_mass_normalized)}))
    return findings


def _cost_rows(costs: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame, list[int]] | None:
    """Path-derivative and snapshot rows of the cost table by m, and their common sizes."""
    if not set(PAPER_METHODS) <= set(costs.method):
        return None
    path = costs[costs.method == "path_derivatives"].set_index("m")
    snap = costs[costs.method == _SNAPSHOTS].set_index("m")
    common = [int(size) for size in path.index if size in snap.index]
    return path.loc[common], snap.loc[common], common


def cost_findings(costs: pd.DataFrame, n: int) -> list[Finding]:
    """Path derivatives against snapshots: operation counts (flops) and tip err_max (m).

    Parameters
    ----------
    costs : pandas.DataFrame
        The cost table (:meth:`~reducedbasis_studies.crane.CraneStudy.costs`).
    n : int
        DOF of the crane.

    Returns
    -------
    list of Finding
        The basis cost of both methods (flops, their ratio, the path-derivative
        basis's share of the crane's evaluations, the highest derivative order,
        the snapshot segments' evaluations of K); the solve cost against the basis
        cost and the total ratio; the unreduced run against the reduced runs;
        the accuracy of both. Empty unless the table has both methods.
    """
    rows = _cost_rows(costs)
    if rows is None:
        return []
    path, snap, common = rows
    topic = f"Path derivatives against snapshots (same m = {common})"
    ratio = snap.basis_total_flops / path.basis_total_flops
    total_ratio = snap.total_flops / path.total_flops
    share = 100 * path.basis_eval_flops / path.basis_total_flops
    orders, evaluations = _ints(path.max_derivative_order), _ints(snap.basis_K_evals)
    findings = [Finding(
        topic, f"Basis cost, linear algebra plus the crane's evaluations: path derivatives "
        f"{fmt(path.basis_total_flops)} flops, snapshots {fmt(snap.basis_total_flops)}; ratio "
        f"snapshots/path derivatives {fmt(ratio, '.2g')}. Of the path-derivative basis, "
        f"{fmt(share, '.2g')} % is the crane's evaluations of K, p and their derivatives (Taylor series "
        f"to order {orders}); the snapshot segments evaluate K {evaluations} times.", None,
        {"m": common, "basis_total_flops_path": _floats(path.basis_total_flops),
         "basis_total_flops_snapshots": _floats(snap.basis_total_flops), "basis_ratio": _floats(ratio),
         "eval_share_percent": _floats(share), "max_derivative_order": orders,
         "basis_K_evals": evaluations})]
    both = pd.concat([path, snap])
    solve_more = int((both.solve_total_flops > both.basis_total_flops).sum())
    findings.append(Finding(
        topic, f"Reduced solve: {fmt(path.solve_total_flops)} flops (path derivatives) and "
        f"{fmt(snap.solve_total_flops)} (snapshots), more than the basis in {solve_more} of {len(both)} "
        f"runs; total cost ratio snapshots/path derivatives {fmt(total_ratio)}.", None,
        {"solve_total_flops_path": _floats(path.solve_total_flops),
         "solve_total_flops_snapshots": _floats(snap.solve_total_flops),
         "solve_more": solve_more, "runs": len(both), "total_ratio": _floats(total_ratio)}))
    full = float(costs.full_total_flops.iloc[0])
    dearer = int((costs.total_flops > costs.full_total_flops).sum())
    text = f"The unreduced run costs {full:.3g} flops; "
    solve_share = costs.solve_total_flops / costs.full_total_flops
    if dearer == len(costs):
        text += f"for n = {n} every reduced run ({dearer} of {len(costs)}) costs more than the unreduced one"
    else:
        text += f"{dearer} of {len(costs)} reduced runs cost more than the unreduced one (n = {n})"
    text += (f"; the reduced solve alone costs {fmt([solve_share.min()], '.2g')} to "
             f"{fmt([solve_share.max()], '.2g')} times the unreduced run.")
    findings.append(Finding(topic, text, None,
                            {"full_total_flops": full, "dearer": dearer, "runs": len(costs), "n": int(n),
                             "solve_to_full": _floats(solve_share)}))
    more_accurate = int((snap.err_max < path.err_max).sum())
    findings.append(Finding(
        topic, f"Accuracy (tip err_max): path derivatives {fmt(path.err_max)} m, snapshots "
        f"{fmt(snap.err_max)} m; snapshots more accurate at {more_accurate} of {len(common)} sizes.", None,
        {"err_max_path": _floats(path.err_max), "err_max_snapshots": _floats(snap.err_max),
         "snapshots_more_accurate": more_accurate}))
    return findings


def tolerance_findings(tolerance: pd.DataFrame) -> list[Finding]:
    """How the reduced tip moves with the snapshot segments' absolute tolerance.

    Parameters
    ----------
    tolerance : pandas.DataFrame
        The tolerance table: ``dt`` (s), ``m``, ``atol_relative``, ``atol_window0`` (m),
        ``shift_max`` (m, against the tightest run), ``min_kept_ratio``.

    Returns
    -------
    list of Finding
        The segments' rtol and the study's atol_relative, then per (dt, m),
        loosest tolerance first: the tip shift (m) and the first window's
        absolute tolerance (m) of each, and the smallest residual ratio of a
        kept snapshot.
    """
    topic = "Snapshot tolerance"
    findings = [Finding(topic, f"Segments at rtol {SNAPSHOT_RTOL:g}, only their atol_relative changed; "
                        f"the study's runs use atol_relative {SNAPSHOT_ATOL_RELATIVE:g}.", None,
                        {"rtol": SNAPSHOT_RTOL, "atol_relative": SNAPSHOT_ATOL_RELATIVE})]
    for (spacing, size), rows in tolerance.groupby(["dt", "m"]):
        rows = rows.sort_values("atol_relative", ascending=False)
        moves = ", ".join(f"{r.shift_max:.2g} m at atol_relative {r.atol_relative:g} "
                          f"(window-0 atol {r.atol_window0:.1g} m)" for r in rows.itertuples())
        findings.append(Finding(
            topic, f"dt = {spacing:g} s, m = {size}: tip moves by {moves}; smallest residual ratio of a kept "
            f"snapshot {rows.min_kept_ratio.min():.2g}.", None,
            {"dt": float(spacing), "m": int(size), "atol_relative": _floats(rows.atol_relative),
             "shift_max": _floats(rows.shift_max), "atol_window0": _floats(rows.atol_window0),
             "min_kept_ratio": float(rows.min_kept_ratio.min())}))
    return findings


def integration_findings(integration: pd.DataFrame, rtol: float) -> list[Finding]:
    """How much of the data runs' tip is the reduced integrator's.

    Parameters
    ----------
    integration : pandas.DataFrame
        The integration table: ``method, m, rtol, tip_change_max`` (m, against the tightest rtol).
    rtol : float
        The study's reduced-integration rtol.

    Returns
    -------
    list of Finding
        The largest tip change (m) per rtol; the claim that the study's rtol
        keeps it below :data:`TIP_SHARE_BUDGET`.
    """
    topic = "Integration"
    worst = integration.groupby("rtol").tip_change_max.max()
    findings = [Finding(topic, "Largest tip change over the data runs against the tightest rtol: "
                        + ", ".join(f"rtol {r:g}: {v:.2g} m" for r, v in worst.items()) + ".", None,
                        {"tip_change_max": {float(r): float(v) for r, v in worst.items()}})]
    study = [float(v) for r, v in worst.items() if _close([r], rtol)[0]]
    if study:
        findings.append(Finding(
            topic, f"The study's rtol {rtol:g} keeps the integrator's share of the tip below "
            f"{_e(TIP_SHARE_BUDGET)} m (largest change {study[0]:.2g} m).", study[0] < TIP_SHARE_BUDGET,
            {"rtol": float(rtol), "tip_change_max": study[0], "budget": TIP_SHARE_BUDGET}))
    else:
        findings.append(Finding(topic, f"The study's rtol {rtol:g} is not in the integration table.", None,
                                {"rtol": float(rtol)}))
    return findings


def linearisation_findings(exact: pd.DataFrame) -> list[Finding]:
    """The geometrically exact crane against the linear one, paper amplitudes (factor 1).

    Parameters
    ----------
    exact : pandas.DataFrame
        The exact table: ``factor``, ``tip_diff_relative``, ``vector_diff_relative``,
        ``tau_diff_relative`` (fractions), ``halving_ratio``.

    Returns
    -------
    list of Finding
        The tip, vector and LAB-force differences (%) and the halving ratios.
    """
    paper = exact[exact.factor == 1.0]
    if paper.empty:
        return []
    paper = paper.iloc[0]
    ratios = [float(v) for v in exact.halving_ratio.dropna()]
    return [Finding(
        "Linearisation (paper amplitudes)",
        f"The exact tip differs from the linear one by {100 * paper.tip_diff_relative:.2f} % of the tip "
        f"peak, the whole deflection vector by {100 * paper.vector_diff_relative:.2f} % of its largest norm, "
        f"the LAB forces by {100 * paper.tau_diff_relative:.2f} %; halving the amplitudes divides the vector "
        f"difference by {fmt(ratios, '.3g')}.", None,
        {"tip_percent": 100 * float(paper.tip_diff_relative),
         "vector_percent": 100 * float(paper.vector_diff_relative),
         "tau_percent": 100 * float(paper.tau_diff_relative), "halving_ratio": ratios})]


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
            *integration_findings(integration, settings.rtol),
            *linearisation_findings(exact)]


# ------------------------------------------------ against docs and the paper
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
