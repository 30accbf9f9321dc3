"""What ``notebooks/04_summary`` states, computed from its tables.

The summary notebook reads the tables of the ``summary_runs`` and
``summary_twins`` rules (two per study, columns
:data:`~reducedbasis_studies.summary.SUMMARY_COLUMNS` and ``row``), the
study data files (``results/data/<study>.csv``) and the points of the (T, Δt)
sweep (columns :data:`~reducedbasis_studies.summary.SWEEP_COLUMNS`). This
module reads them (:func:`read_summary`, :func:`read_data`,
:func:`read_sweep`), checks that the summary agrees with the data files
(:func:`data_agreement`, which raises on disagreement) and turns the tables
into :class:`~reducedbasis_studies.findings.Finding` records:
:func:`table_findings` (best and cheapest method per m, snapshots against
path derivatives, the two Galerkin forms) and :func:`sweep_findings`.

Errors (``err_max``) are in the unit of the study's plotted quantity
(``||u||`` in m for the spring-mass chain, the tip displacement in m for the
crane); operation counts in flops; times in s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from os import PathLike

import numpy as np
import pandas as pd

from reducedbasis.metrics import err_max, err_rms

from .findings import Finding
from .runs import OUTPUT_COLUMN
from .summary import (
    CONTROLLED_SUFFIX,
    FAILED_STATUSES,
    SUMMARY_COLUMNS,
    SWEEP_COLUMNS,
    best_methods,
    carried,
    completed,
    total_flops,
)

__all__ = [
    "QUANTITY",
    "AGREEMENT_TOLERANCE",
    "COINCIDE_RTOL",
    "read_summary",
    "summary_view",
    "read_data",
    "read_sweep",
    "recomputation_differences",
    "data_agreement",
    "best_method_findings",
    "snapshots_vs_path_derivatives",
    "form_findings",
    "table_findings",
    "controlled_findings",
    "twin_interval_statement",
    "sweep_findings",
]

#: Column of ``results/data/<study>.csv`` holding the plotted quantity of each paper study; a model
#: from files has its measured output in :data:`~reducedbasis_studies.runs.OUTPUT_COLUMN`.
QUANTITY = {"spring_mass": "norm_u", "crane": "tip"}
#: Largest accepted difference between the summary's errors and their recomputation.
AGREEMENT_TOLERANCE = 1e-12
#: Relative tolerance under which the two Galerkin forms count as giving the same err_max.
COINCIDE_RTOL = 1e-9


# ------------------------------------------------------------------ tables
def read_summary(paths: Sequence[str | PathLike]) -> pd.DataFrame:
    """The summary table: the ``summary_runs_<study>.csv`` and ``summary_twins_<study>.csv`` tables, merged.

    Parameters
    ----------
    paths : sequence of path-like
        Tables of :func:`~reducedbasis_studies.summary.measure_runs`, columns
        at least :data:`SUMMARY_COLUMNS`: a study's fixed-schedule runs and
        its controlled twins may be in two tables.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SUMMARY_COLUMNS`: the studies in the order they first
        appear, each study's rows in the order of its column ``row`` (that of
        one ``rows="all"`` table), or in the tables' order if none has it.

    Raises
    ------
    ValueError
        For no ``paths``, tables of which only some have ``row``, or a study's
        ``row`` twice (tables of different settings).
    """
    if not paths:
        raise ValueError("paths: no summary table given")
    tables = [pd.read_csv(path) for path in paths]
    numbered = {"row" in table for table in tables}
    if len(numbered) > 1:
        raise ValueError(f"paths: only some of {[str(path) for path in paths]} have the column 'row'")
    table = pd.concat([table for table in tables if len(table)] or tables[:1], ignore_index=True)
    if numbered == {True}:
        if table.duplicated(["study", "row"]).any():
            raise ValueError(f"paths: a study's row appears twice in {[str(path) for path in paths]}")
        studies = {study: k for k, study in enumerate(dict.fromkeys(table.study))}
        table = table.assign(study_order=table.study.map(studies)).sort_values(["study_order", "row"],
                                                                               kind="stable")
    return table.reset_index(drop=True)[SUMMARY_COLUMNS]


def summary_view(summary: pd.DataFrame) -> pd.DataFrame:
    """The columns of the summary worth reading, with ``total_flops`` (:func:`.summary.total_flops`).

    Parameters
    ----------
    summary : pandas.DataFrame
        The summary table (:data:`SUMMARY_COLUMNS`).

    Returns
    -------
    pandas.DataFrame
        ``study, method, form, m, target_rel, err_max, err_rms, traj_err_rel,
        total_flops, wall_s, wall_s_full`` (errors in the unit of the plotted
        quantity, wall times in s; ``target_rel`` of the controlled rows).
    """
    return summary.assign(total_flops=total_flops(summary))[
        ["study", "method", "form", "m", "target_rel", "err_max", "err_rms", "traj_err_rel", "total_flops",
         "wall_s", "wall_s_full"]]


def read_data(studies: Sequence[str], paths: Sequence[str | PathLike]) -> dict[str, pd.DataFrame]:
    """The study data files (``results/data/<study>.csv``) by study, paired in order.

    Parameters
    ----------
    studies : sequence of str
    paths : sequence of path-like
        One data file per study, in the same order.

    Returns
    -------
    dict of str to pandas.DataFrame

    Raises
    ------
    ValueError
        If the two sequences differ in length.
    """
    if len(studies) != len(paths):
        raise ValueError(f"{len(studies)} studies but {len(paths)} data files")
    return {study: pd.read_csv(path) for study, path in zip(studies, paths)}


def read_sweep(paths: Sequence[str | PathLike]) -> pd.DataFrame:
    """The points of the (T, Δt) sweep, concatenated.

    Parameters
    ----------
    paths : sequence of path-like
        One CSV file per point (``results/sweeps/<study>/T<T>_dt<dt>.csv``).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SWEEP_COLUMNS`; empty if ``paths`` is.

    Examples
    --------
    >>> read_sweep([]).empty
    True
    """
    if not paths:
        return pd.DataFrame(columns=SWEEP_COLUMNS)
    return pd.concat([pd.read_csv(path) for path in paths], ignore_index=True)


# --------------------------------------------------- agreement with the data
def recomputation_differences(summary: pd.DataFrame, data: Mapping[str, pd.DataFrame],
                              data_runs: Mapping[str, Mapping[str, object]] | None = None) -> list[float]:
    """err_max and err_rms of every summary row the data files hold, recomputed from them.

    Parameters
    ----------
    summary : pandas.DataFrame
        The summary table (:data:`SUMMARY_COLUMNS`).
    data : mapping of str to pandas.DataFrame
        Per study its data file: columns ``method``, ``m``, ``start``,
        ``source`` and the plotted quantity :data:`QUANTITY` ``[study]``, the
        unreduced run as method ``full``.
    data_runs : mapping, optional
        Per study the ``form`` and backtrack time ``b`` (s) of the runs its
        data file holds (default ``standard``, 0): only summary rows of those
        settings are recomputed.

    Returns
    -------
    list of float
        Per recomputed row, ``max(|err_max - recomputed|, |err_rms - recomputed|)``
        (unit of the plotted quantity). Rows whose method, m and reading the data file
        does not hold (the study notebook was not configured to write them)
        are skipped.
    """
    differences = []
    for study, frame in data.items():
        column = QUANTITY.get(study, OUTPUT_COLUMN)
        full = frame[frame.method == "full"][column].to_numpy()
        settings = {"form": "standard", "b": 0.0, **dict((data_runs or {}).get(study, {}))}
        done = completed(summary)
        rows = done[(done.study == study) & (done.form == settings["form"])
                    & np.isclose(done.b, float(settings["b"]), rtol=0, atol=1e-12)]
        for row in rows.itertuples():
            reduced = frame[(frame.method == row.method) & (frame.m == row.m) & (frame.start == row.start)
                            & (frame.source == row.source)][column].to_numpy()
            if reduced.size == 0:
                continue
            differences.append(max(abs(err_max(reduced, full) - row.err_max),
                                   abs(err_rms(reduced, full) - row.err_rms)))
    return differences


def data_agreement(summary: pd.DataFrame, data: Mapping[str, pd.DataFrame],
                   tolerance: float = AGREEMENT_TOLERANCE,
                   data_runs: Mapping[str, Mapping[str, object]] | None = None) -> list[Finding]:
    """Check that the summary's errors are those of the data files.

    Parameters
    ----------
    summary, data, data_runs
        As for :func:`recomputation_differences`.
    tolerance : float
        Largest accepted difference (unit of the plotted quantity).

    Returns
    -------
    list of Finding
        One finding: how many rows were recomputed and the largest difference;
        or, when the summary holds rows of the data files' studies but none of
        their runs (e.g. ``summary.forms`` without the data file's form), that
        nothing could be recomputed.

    Raises
    ------
    ValueError
        ``summary and data files disagree: largest difference <d>`` when a
        difference exceeds ``tolerance``, or when the summary holds no row of
        the data files' studies at all (``nan``: the tables do not belong together).
    """
    differences = recomputation_differences(summary, data, data_runs)
    if not differences and set(summary.study) & set(data):
        # The configuration asked for no run the data files hold (other forms, b or methods): say so.
        return [Finding(
            "agreement with the data files",
            "No summary row is a run the data files hold (the summary's methods, forms and backtrack "
            "times share none with the study notebooks' data): nothing to recompute.",
            values={"rows": 0, "largest_difference": float("nan"), "tolerance": tolerance},
        )]
    worst = max(differences) if differences else float("nan")
    if not worst <= tolerance:
        raise ValueError(f"summary and data files disagree: largest difference {worst:.3e}")
    return [Finding(
        "agreement with the data files",
        f"{len(differences)} rows recomputed from the plotted quantity in the data files: "
        f"largest difference in err_max or err_rms {worst:.1e} (accepted: {tolerance:g}).",
        holds=True, values={"rows": len(differences), "largest_difference": worst, "tolerance": tolerance},
    )]


# ------------------------------------------------------ what the table shows
def _m_list(values) -> str:
    return ", ".join(str(int(m)) for m in values)


def best_method_findings(summary: pd.DataFrame, study: str, within: float = 0.10) -> list[Finding]:
    """The most accurate run at each m, and the cheapest run nearly as accurate.

    Parameters
    ----------
    summary : pandas.DataFrame
        The summary table (every method and form).
    study : str
    within : float
        The cheapest run (least total flops, evaluations included) among those whose
        err_max is at most ``(1 + within)`` times the best
        (:func:`~reducedbasis_studies.summary.best_methods`).

    Returns
    -------
    list of Finding
        Two findings (topic ``study``); ``values`` maps each m to
        ``(method, form, err_max)`` (best) or ``(method, form, err_max, flops)``
        (cheapest). Empty if the study has no rows.
    """
    best = best_methods(summary[summary.study == study], within=within)
    if best.empty:
        return []
    most_accurate = {int(r.m): (r.best_method, r.best_form, float(r.best_err_max)) for r in best.itertuples()}
    cheapest = {int(r.m): (r.cheapest_method, r.cheapest_form, float(r.cheapest_err_max),
                           float(r.cheapest_flops)) for r in best.itertuples()}
    return [
        Finding(study, "Most accurate run at each m (method, form, err_max): " + ", ".join(
            f"m = {m}: {method} ({form}, {error:.3g})" for m, (method, form, error) in most_accurate.items())
            + ".", values={"best": most_accurate}),
        Finding(study, f"Cheapest run (total flops) within {within:.0%} of the best err_max: "
                + ", ".join(f"m = {m}: {method} ({form})" for m, (method, form, _, _) in cheapest.items())
                + ".", values={"cheapest": cheapest, "within": within}),
    ]


def snapshots_vs_path_derivatives(summary: pd.DataFrame, study: str) -> list[Finding]:
    """Standard form: where the snapshot basis beats path derivatives, and what its basis costs.

    Parameters
    ----------
    summary : pandas.DataFrame
        The summary table (err_max in the unit of the plotted quantity,
        ``basis_flops`` and ``basis_eval_flops`` in flops).
    study : str

    Returns
    -------
    list of Finding
        One finding (topic ``study``) if the study ran both methods in the
        standard form, else none. ``values``: ``m`` (the sizes both ran),
        ``better_m`` (those where snapshots have the smaller err_max) and
        ``basis_flops_ratio`` (snapshot over path-derivative basis flops,
        the model's evaluations included, summed over ``m``).
    """
    std = carried(summary)
    std = std[(std.study == study) & (std.form == "standard")]
    if not {"snapshots", "path_derivatives"} <= set(std.method):
        return []
    snap = std[std.method == "snapshots"].set_index("m")
    path = std[std.method == "path_derivatives"].set_index("m")
    common = [m for m in snap.index if m in path.index]
    better = [int(m) for m in common if snap.loc[m, "err_max"] < path.loc[m, "err_max"]]
    def basis(rows):  # the package's linear algebra and the model's evaluations of K, p and derivatives
        evaluations = rows["basis_eval_flops"].fillna(0.0) if "basis_eval_flops" in rows else 0.0
        return float((rows["basis_flops"] + evaluations).sum())

    ratio = basis(snap.loc[common]) / basis(path.loc[common])
    where = f"at m = {_m_list(better)}" if better else "at no m"
    return [Finding(
        study,
        f"Standard form: snapshots have a smaller err_max than path derivatives {where} "
        f"(of m = {_m_list(common)}); their bases cost {ratio:.3g}x the flops of the path-derivative bases, "
        "summed over these m.",
        values={"m": [int(m) for m in common], "better_m": better, "basis_flops_ratio": ratio},
    )]


def form_findings(summary: pd.DataFrame, study: str, method: str = "path_derivatives",
                  rtol: float = COINCIDE_RTOL) -> list[Finding]:
    """Mass-normalised (Eq. 24) against standard form (Eq. 5) for one method.

    Parameters
    ----------
    summary : pandas.DataFrame
    study : str
    method : str
        The basis method compared (path derivatives in the notebook).
    rtol : float
        The forms *coincide* when their err_max agree to this relative
        tolerance at every m.

    Returns
    -------
    list of Finding
        None if the study did not run both forms of ``method``. Else the
        ratio ``err_max(mass_normalized) / err_max(standard)`` per m, rounded
        to three decimals (``values["ratio"]``; the form *helps* where the
        rounded ratio is below 1, ``values["helped_m"]``), and, when the two
        forms coincide, a second finding saying so.
    """
    rows = carried(summary)
    rows = rows[(rows.study == study) & (rows.method == method)]
    if not {"standard", "mass_normalized"} <= set(rows.form):
        return []
    failed = summary.iloc[:0]
    if "status" in summary:
        failed = summary[(summary.study == study) & (summary.method == method) & (summary.start == "reduced")
                         & (summary.source == "restart") & summary.status.isin(FAILED_STATUSES)]
    standard = rows[rows.form == "standard"].set_index("m").err_max
    normalised = rows[rows.form == "mass_normalized"].set_index("m").err_max
    common = [m for m in standard.index if m in normalised.index]
    standard, normalised = standard.loc[common], normalised.loc[common]
    ratio = (normalised / standard).round(3)
    helped = [int(m) for m in ratio.index if ratio[m] < 1]
    label = method.replace("_", " ")
    findings = [Finding(
        study,
        f"{label.capitalize()}, err_max of the mass-normalised form over the standard form: "
        + ", ".join(f"m = {int(m)}: {ratio[m]:g}" for m in ratio.index)
        + "; the mass-normalised form is more accurate (ratio below 1 to three decimals) "
        + (f"at m = {_m_list(helped)}." if helped else "at no m."),
        values={"ratio": {int(m): float(ratio[m]) for m in ratio.index}, "helped_m": helped},
    )]
    if not failed.empty:
        findings.append(Finding(
            study,
            f"{label.capitalize()} broke down (no error to compare) in "
            + "; ".join(f"the {form.replace('_', '-')} form at m = {_m_list(sorted(int(m) for m in group.m))}"
                        for form, group in failed.groupby("form", sort=False))
            + f": {failed.detail.iloc[0]}",
            values={"failed": [(str(row.form), int(row.m), str(row.status)) for row in failed.itertuples()]},
        ))
    if np.allclose(normalised.values, standard.values, rtol=rtol, atol=0):
        findings.append(Finding(
            study,
            f"The two forms give the same err_max for {label} at every m (to a relative {rtol:g}), "
            "as they must when M is the identity.",
            values={"coincide": True, "rtol": rtol},
        ))
    return findings


def table_findings(summary: pd.DataFrame, studies: Sequence[str]) -> list[Finding]:
    """Everything the notebook states about the summary table, study by study.

    Parameters
    ----------
    summary : pandas.DataFrame
        The summary table (:data:`SUMMARY_COLUMNS`).
    studies : sequence of str
        The studies, in the order stated.

    Returns
    -------
    list of Finding
        Per study (the topic): :func:`best_method_findings`,
        :func:`snapshots_vs_path_derivatives`, :func:`form_findings`,
        :func:`reading_findings` and :func:`controlled_findings`.
    """
    findings: list[Finding] = []
    for study in studies:
        findings += best_method_findings(summary, study)
        findings += snapshots_vs_path_derivatives(summary, study)
        findings += form_findings(summary, study)
        findings += reading_findings(summary, study)
        findings += controlled_findings(summary, study)
        findings += wall_time_findings(summary, study)
    return findings


def wall_time_findings(summary: pd.DataFrame, study: str) -> list[Finding]:
    """The fixed-schedule runs' wall times against the unreduced run's, and what they follow.

    The claim "every reduced run is faster than the unreduced one" (``wall_s
    < wall_s_full``) over the carried fixed-schedule rows that were timed,
    with the reason a ratio above one has on this table: the runs' operations
    (:func:`~reducedbasis_studies.summary.total_flops`) over the unreduced
    run's (``full_flops + full_eval_flops``), for the slower and the faster
    runs, and the rank correlation of the two ratios. ``values``: ``runs``,
    ``faster``, ``wall_ratio`` (median, min, max), ``flops_ratio_slower``,
    ``flops_ratio_faster`` (medians; NaN without such runs), ``spearman``.
    Empty without timed rows.
    """
    rows = carried(summary)
    rows = rows[(rows.study == study) & ~rows.method.str.endswith(CONTROLLED_SUFFIX)]
    rows = rows[np.isfinite(rows.wall_s) & np.isfinite(rows.wall_s_full) & (rows.wall_s_full > 0)]
    if rows.empty:
        return []
    wall = rows.wall_s / rows.wall_s_full
    flops = total_flops(rows) / (rows.full_flops + rows.full_eval_flops.fillna(0.0))
    faster = wall < 1.0
    spearman = float(wall.corr(flops, method="spearman")) if len(rows) > 2 else float("nan")
    values = {"runs": len(rows), "faster": int(faster.sum()),
              "wall_ratio": (float(wall.median()), float(wall.min()), float(wall.max())),
              "flops_ratio_slower": float(flops[~faster].median()) if (~faster).any() else float("nan"),
              "flops_ratio_faster": float(flops[faster].median()) if faster.any() else float("nan"),
              "spearman": spearman}
    repeats = sorted({int(r) for r in rows.wall_repeats}) if "wall_repeats" in rows else []
    timing = f"median of {repeats[0]}–{repeats[-1]} timed runs" if len(repeats) > 1 else \
        (f"median of {repeats[0]} timed runs" if repeats and repeats[0] > 1 else "single timed runs")
    text = (f"Every fixed-schedule run faster than the unreduced run (wall times: {timing}, this machine): "
            f"{values['faster']} of {values['runs']} are (wall_s / wall_s_full a median "
            f"{values['wall_ratio'][0]:.3g}, {values['wall_ratio'][1]:.3g}–{values['wall_ratio'][2]:.3g}).")
    if (~faster).any():
        text += (f" The slower runs do a median {values['flops_ratio_slower']:.2g} of the unreduced run's "
                 "operations" + (f", the faster ones {values['flops_ratio_faster']:.2g}" if faster.any() else "")
                 + ".")
    if np.isfinite(spearman):
        text += f" Rank correlation of the wall-time and operation ratios: {spearman:.2f}."
    return [Finding(study, text, holds=bool(faster.all()), values=values)]


def controlled_findings(summary: pd.DataFrame, study: str) -> list[Finding]:
    """The error-controlled twins against the requested error and against their fixed-schedule runs.

    Per target (relative to the unreduced peak): how many completed twins meet
    it (``err_max <= target``), the median of their largest bound over the
    error, and the median of their total flops over those of the fixed-T run
    of the same method, form and m. ``values`` by ``target_rel``: ``runs``,
    ``met``, ``bound_over_error``, ``flops_over_fixed``. Empty without twins.
    """
    if "target_rel" not in summary:
        return []
    everything = summary[(summary.study == study) & summary.method.str.endswith(CONTROLLED_SUFFIX)]
    failed = everything[everything.status.isin(FAILED_STATUSES)] if "status" in everything else everything.iloc[:0]
    rows = carried(summary)
    rows = rows[rows.study == study].assign(total_flops=lambda frame: total_flops(frame))
    twins = rows[rows.method.str.endswith(CONTROLLED_SUFFIX)]
    if twins.empty:
        if failed.empty:
            return []
        return [Finding(study, f"Error-controlled runs: all {len(failed)} failed ({failed.detail.iloc[0]}).",
                        values={"failed": len(failed)})]
    fixed = rows[~rows.method.str.endswith(CONTROLLED_SUFFIX)].set_index(["method", "form", "m"]).total_flops
    keys = list(zip(twins.method.str.removesuffix(CONTROLLED_SUFFIX), twins.form, twins.m))
    over_fixed = twins.total_flops.to_numpy() / np.array([fixed.get(key, np.nan) for key in keys])
    twins = twins.assign(over_fixed=over_fixed, met=twins.err_max <= twins.target)
    values, parts = {}, []
    for relative, group in twins.groupby("target_rel"):
        values[float(relative)] = {"runs": len(group), "met": int(group.met.sum()),
                                   "bound_over_error": float(np.median(group.err_bound / group.err_max)),
                                   "flops_over_fixed": float(group.over_fixed.median())}  # NaN-skipping
        entry = values[float(relative)]
        parts.append(f"target {relative:g} × peak: met in {entry['met']} of {entry['runs']} runs, largest bound a "
                     f"median {entry['bound_over_error']:.3g}× the error, a median {entry['flops_over_fixed']:.3g}× "
                     "the flops of the fixed schedule at the same m")
    text = "Error-controlled runs (the size kept, the bound's work included): " + "; ".join(parts) + "."
    if len(failed):
        text += f" {len(failed)} more failed ({failed.detail.iloc[0]})."
    missed = twins[~twins.met]
    if len(missed) and twins.met.any():
        text += (f" The runs that miss their target updated a median {np.median(missed.updates):g} times, those "
                 f"that meet it {np.median(twins[twins.met].updates):g} times.")
    return [Finding(study, text, values=values)]


def reading_findings(summary: pd.DataFrame, study: str) -> list[Finding]:
    """The paper's reading (each window from the unreduced solution) against the carried runs.

    For every method with both readings in the standard form: err_max with
    ``start = reduced, source = restart`` over err_max with ``start =
    unreduced, source = reference``, per m. ``values``: ``ratios`` by method.
    """
    done = completed(summary)
    rows = done[(done.study == study) & (done.form == "standard")
                & ~done.method.str.endswith(CONTROLLED_SUFFIX)]
    carried_rows = rows[(rows.start == "reduced") & (rows.source == "restart")].set_index(["method", "m"])
    paper_rows = rows[(rows.start == "unreduced") & (rows.source == "reference")].set_index(["method", "m"])
    common = carried_rows.index.intersection(paper_rows.index)
    if common.empty:
        return []
    ratio = carried_rows.loc[common, "err_max"] / paper_rows.loc[common, "err_max"]
    parts, values = [], {}
    for method in dict.fromkeys(common.get_level_values(0)):
        series = ratio.loc[method]
        values[method] = {int(m): float(r) for m, r in series.items()}
        parts.append(f"{method} " + ", ".join(f"m = {m}: {r:.3g}" for m, r in series.items()))
    return [Finding(study, "err_max of the carried runs (start = reduced) over that of the paper's reading "
                    "(start = unreduced, source = reference; a-posteriori, the unreduced run not charged): "
                    + "; ".join(parts) + ".", values={"ratios": values})]


# -------------------------------------------------------------------- sweep
def sweep_findings(sweep: pd.DataFrame, studies: Sequence[str]) -> list[Finding]:
    """The (T, Δt) sweep of the snapshot method, per study.

    Parameters
    ----------
    sweep : pandas.DataFrame
        Columns :data:`SWEEP_COLUMNS`: ``T``, ``dt`` in s, ``status``
        ``"ok"`` or why the point failed, ``err_max`` (unit of the plotted
        quantity), ``total_flops``.
    studies : sequence of str

    Returns
    -------
    list of Finding
        Per study with points (topic ``"<study>"``): the smallest err_max of
        the ``ok`` points with its T, Δt and flops, and the median err_max
        per T (``values``: ``err_max, T, dt, total_flops, median_by_T``);
        then the points that failed or were unstable (``values["failed"]``:
        ``(T, dt, status)``), or that none did.
    """
    findings: list[Finding] = []
    for study in studies:
        points = sweep[sweep.study == study]
        if points.empty:
            continue
        ok = points[points.status == "ok"]
        failed = points[points.status != "ok"]
        if len(ok):
            best = ok.loc[ok.err_max.idxmin()]
            by_T = ok.groupby("T").err_max.median()
            findings.append(Finding(
                study,
                f"Snapshot method, m = {int(points.m.iloc[0])}: smallest err_max {best.err_max:.3g} at "
                f"T = {best['T']:g} s, Δt = {best['dt']:g} s ({best.total_flops:.3g} flops); median err_max "
                "by T: " + ", ".join(f"{T:g} s: {value:.3g}" for T, value in by_T.items()) + ".",
                values={"err_max": float(best.err_max), "T": float(best["T"]), "dt": float(best["dt"]),
                        "total_flops": float(best.total_flops),
                        "median_by_T": {float(T): float(v) for T, v in by_T.items()}},
            ))
        failures = [(float(r.T), float(r.dt), str(r.status)) for r in failed.itertuples()]
        if failures:
            text = (f"{len(failures)} of {len(points)} point(s) failed or were unstable: "
                    + ", ".join(f"(T = {T:g} s, Δt = {dt:g} s: {status})" for T, dt, status in failures)
                    + ".")
        else:
            text = f"No point of the {len(points)} failed or was unstable."
        findings.append(Finding(study, text, values={"failed": failures, "points": len(points)}))
    return findings


def twin_interval_statement(summary: pd.DataFrame, step: float) -> str:
    """How often the error-controlled twins of ``summary`` may rebuild, on a grid of ``step`` (s).

    The twins' ``T`` is the controller's ``t_min`` in whole grid steps, rounded up
    where it is not (:func:`~reducedbasis_studies.settings.beyond.twin_t_min`).
    """
    twins = summary[summary.method.str.endswith(CONTROLLED_SUFFIX)]
    if twins.empty:
        return "No error-controlled twins were run (`summary.targets` is empty)."
    intervals = ", ".join(f"{value:g}" for value in sorted(set(twins["T"].astype(float))))
    return (f"The error-controlled twins (`<method>{CONTROLLED_SUFFIX}`) rebuild at most every {intervals} s: "
            f"`error_control.t_min` in whole steps of this grid ({step:g} s), rounded up where it is not one.")
