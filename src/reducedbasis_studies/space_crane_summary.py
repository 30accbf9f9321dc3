"""The space crane's runs as rows of the error-versus-cost summary (``summary.csv``, study ``space_crane``).

Notebook 10 has made every run already (:func:`~.space_crane.space_crane_study`),
so its rows are written from them rather than run again by the summary's
jobs: the same key, error and cost columns as every other study
(:func:`~.runs.error_row`), the plotted quantity the tip deflection's norm
``||Y u||`` (m). The modal basis of several configurations per window is
method ``modal_configurations`` (``space_crane.points``, see ``docs/outputs.md``).
Model evaluations are not counted for this crane (the ``*_eval_flops`` columns
are empty), each wall time is of one run.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .runs import RunSpec, error_row
from .space_crane import SpaceCraneStudy, spec_key, study_specs
from .summary import CONTROLLED_SUFFIX, SUMMARY_COLUMNS, bounded_status

__all__ = ["summary_rows", "summary_method"]


def summary_method(spec: dict) -> str:
    """The summary's method name of a run specification: ``modal_configurations`` for several configurations."""
    if spec["method"] == "modal" and spec["points"] > 1:
        return "modal_configurations"
    return spec["method"]


def summary_rows(study: SpaceCraneStudy) -> pd.DataFrame:
    """One summary row per reduced run of ``study``, in the runs table's order, with its column ``row``.

    Columns :data:`~.summary.SUMMARY_COLUMNS` and ``row``. A twin's ``T`` is
    ``control_t_min``, its ``target`` and ``err_bound`` are in metres (the
    relative ones times the unreduced peak of ``||Y u||``).
    """
    settings, crane, unreduced = study.settings, study.crane, study.unreduced
    rows_of_tip = crane.tip_rows()

    def quantity(u: np.ndarray) -> np.ndarray:
        return np.linalg.norm(rows_of_tip @ u, axis=0)

    full_quantity, peak = np.linalg.norm(unreduced.tip, axis=0), unreduced.tip_peak  # (the tip is Y u)
    runs = [(spec, run, None, "") for spec, run in study.reduced]
    runs += [(spec, None, status, detail) for spec, status, detail in study.failed]
    table = []
    for spec, run, status, detail in runs:
        twin = "target_rel" in spec
        run_spec = RunSpec(spec["method"].removesuffix(CONTROLLED_SUFFIX), int(spec["m"]),
                           T=settings.control_t_min if twin else settings.T,
                           dt=settings.dt if spec["method"].startswith("snapshots") else None, form=spec["form"])
        reduced = None if run is None else run.run
        if reduced is not None:
            with np.errstate(over="ignore", invalid="ignore"):  # an unstable run's quantity may overflow
                reduced_quantity = quantity(reduced.u)
            status = bounded_status(reduced_quantity, full_quantity)
            if not np.all(np.isfinite(reduced_quantity)):
                detail = "the tip overflows: no errors"
        measured = None if detail else reduced
        row = {**error_row("space_crane", run_spec, measured, unreduced, unreduced.flops, quantity, full_quantity,
                           method=summary_method(spec)),
               "wall_s_full": unreduced.wall, "a_posteriori": spec["method"] == "pod", "unreduced_charged": False,
               "status": status, "detail": detail}
        if reduced is not None:
            row.update({"basis_flops": reduced.basis_flops, "solve_flops": reduced.solve_flops,
                        "wall_s": run.wall, "updates": len(reduced.windows) - 1,
                        "growing_windows": reduced.growing_windows, "wall_spread": 0.0, "wall_repeats": 1})
            if twin:
                row.update({"err_bound": run.control["err_bound"] * peak, "bound_flops": run.control["bound_flops"]})
        if twin:
            row.update({"target_rel": spec["target_rel"], "target": spec["target_rel"] * peak})
        table.append(row)
    order = [spec_key(spec) for spec in study_specs(settings)]
    frame = pd.DataFrame(table, columns=SUMMARY_COLUMNS)
    frame = frame.assign(row=[order.index(spec_key(spec)) for spec, *_ in runs]).sort_values("row", kind="stable")
    return frame.reset_index(drop=True)
