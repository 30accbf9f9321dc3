"""What the crane's check tables show: both forms, the costs, the tolerances, the linearisation.

One function per table of notebook 03 (``crane_forms``, ``crane_cost``,
``crane_tolerance``, ``crane_integration``, ``crane_exact``), each a list
of :class:`~reducedbasis_studies.findings.Finding` computed from the table
alone; :func:`reducedbasis_studies.crane_findings.crane_findings` assembles
them with the others. The number formatting helpers of both modules live
here.

Units: m (tip), s (times), flops (operation counts); relative errors are
fractions unless marked %.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from reducedbasis.tolerances import SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL

from .findings import Finding, fmt
from .settings import PAPER_METHODS

__all__ = ["TIP_SHARE_BUDGET", "cost_findings", "form_findings", "integration_findings", "linearisation_findings",
           "tolerance_findings"]

#: The numerics' share of the tip error the crane runs allow, m: docs/models.md, "Reduced crane
#: runs" (rtol 1e-12 "keeps the integrator's share of the tip error below 1e-7 m").
TIP_SHARE_BUDGET = 1e-7

_SNAPSHOTS = "snapshots"


# --------------------------------------------------------------- helpers
def _close(values, value: float) -> np.ndarray:
    """Where float ``values`` equal ``value`` to round-off (settings and tables carry the same floats)."""
    return np.isclose(np.asarray(values, dtype=float), float(value), rtol=1e-9, atol=0.0)


def _e(value: float) -> str:
    """A number in ``g`` format with a short exponent: ``1e-07`` -> ``1e-7``."""
    return f"{value:g}".replace("e-0", "e-").replace("e+0", "e+")


def _floats(values) -> list[float]:
    return [float(value) for value in values]


def _ints(values) -> list[int]:
    return [int(value) for value in values]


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


def integration_findings(integration: pd.DataFrame) -> list[Finding]:
    """How much of the data runs' tip is the integrator's.

    Parameters
    ----------
    integration : pandas.DataFrame
        The integration table (:func:`~reducedbasis_studies.crane_checks.integration_check`):
        ``integration, rtol, tip_change_max`` (m, against the tightest DOP853 run), ``study``.

    Returns
    -------
    list of Finding
        The largest tip change (m) per integrator and rtol; the claim that
        the study's own integration keeps it below :data:`TIP_SHARE_BUDGET`.
    """
    topic = "Integration"
    labels = integration.apply(lambda row: "collocation (Gauss, 4 stages)" if row.integration == "gauss"
                               else f"DOP853 rtol {row.rtol:g}", axis=1)
    worst = integration.groupby(labels, sort=False).tip_change_max.max()
    findings = [Finding(topic, "Largest tip change over the data runs against DOP853 at the tightest rtol: "
                        + ", ".join(f"{label}: {v:.2g} m" for label, v in worst.items()) + ".", None,
                        {"tip_change_max": {str(label): float(v) for label, v in worst.items()}})]
    own = integration[integration.study]
    if len(own):
        largest = float(own.tip_change_max.max())
        findings.append(Finding(
            topic, f"The study's own integration ({labels[own.index[0]]}) keeps the integrator's share of the "
            f"tip below {_e(TIP_SHARE_BUDGET)} m (largest change {largest:.2g} m).", largest < TIP_SHARE_BUDGET,
            {"tip_change_max": largest, "budget": TIP_SHARE_BUDGET}))
    else:
        findings.append(Finding(topic, "The study's own runs are not in the integration table.", None, {}))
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
