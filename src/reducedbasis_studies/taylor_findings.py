"""The statements of notebook 01 (Fig. 2), computed from the Taylor-coefficient table (:mod:`.taylor`)."""

from __future__ import annotations

import pandas as pd

from .findings import Finding, falls_monotonically

__all__ = ["taylor_findings"]


def taylor_findings(table: pd.DataFrame, m: int) -> list[Finding]:
    """What a snapshot basis of ``m`` vectors keeps of each derivative (columns ``k, derivative, percent``).

    Eq. 27's two properties: exactly 100 % of every derivative below ``m``,
    and a share of each higher one that falls as ``k`` grows.
    """
    below, above = table[table.derivative < m], table[table.derivative >= m]
    worst = float((below.percent - 100.0).abs().max()) if not below.empty else 0.0
    findings = [Finding("derivatives below m", f"m = {m}: every derivative j < {m} is kept at 100 % at every k "
                        f"(largest deviation {worst:.1e} percentage points).", worst == 0.0, {"deviation": worst})]
    if above.empty:
        return findings
    by_order = {j: rows.sort_values("k") for j, rows in above.groupby("derivative")}
    falling = [j for j, rows in by_order.items() if falls_monotonically(rows.percent.tolist())]
    first, last = by_order[min(by_order)], by_order[max(by_order)]
    findings.append(Finding(
        "derivatives from m on", f"The share of derivative j = {min(by_order)} falls from "
        f"{first.percent.iloc[0]:.3g} % at k = {first.k.iloc[0]} to {first.percent.iloc[-1]:.3g} % at k = "
        f"{first.k.iloc[-1]}, that of j = {max(by_order)} from {last.percent.iloc[0]:.3g} % to "
        f"{last.percent.iloc[-1]:.2g} %; it falls with k for {len(falling)} of the {len(by_order)} orders j ≥ {m}.",
        len(falling) == len(by_order), {"falling": len(falling), "orders": len(by_order)}))
    return findings
