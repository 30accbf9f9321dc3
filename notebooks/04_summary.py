# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Error versus cost of every reduced basis
#
# For both paper studies, every basis method (path derivatives, the paper's
# suggested snapshots, load-dependent Ritz vectors, modal, Guyan, and POD as an
# a-posteriori best case), both Galerkin forms (standard, Eq. 5;
# mass-normalised, Eq. 24) and every basis size: what each basis buys in
# accuracy for what it costs. The runs were made by the `summary_runs` rule
# (alone on the machine, wall times as medians); this notebook only reads
# tables. It also reads the snapshot sweep over the update interval T and the
# snapshot spacing Δt.
#
# Outputs: `out_csv` and `out_md` (the summary table), `out_fig` (error against
# operations) and `sweep_figs` (one heat map per study).

# %% tags=["parameters"]
# Parameters (papermill replaces them; these defaults read a finished pipeline run by hand)
studies = ["spring_mass", "crane"]
runs = ["../results/tables/summary_runs_spring_mass.csv", "../results/tables/summary_runs_crane.csv"]
data = ["../results/data/spring_mass.csv", "../results/data/crane.csv"]
sweeps = []
sweep_figs = ["../results/manual/sweep_T_dt_spring_mass.png", "../results/manual/sweep_T_dt_crane.png"]
out_csv = "../results/manual/summary.csv"
out_md = "../results/manual/summary.md"
out_fig = "../results/manual/summary_error_vs_cost.png"

# %%
import numpy as np
import pandas as pd
from IPython.display import Markdown

from reducedbasis.io import save_figure, write_csv, write_text
from reducedbasis.plotting import new_figure
from reducedbasis_studies.figures import plot_error_vs_cost, plot_sweep
from reducedbasis_studies.summary import SUMMARY_COLUMNS, best_methods, summary_markdown
from reducedbasis.metrics import err_max, err_rms

QUANTITY = {"spring_mass": "norm_u", "crane": "tip"}

# %%
summary = pd.concat([pd.read_csv(path) for path in runs], ignore_index=True)[SUMMARY_COLUMNS]
write_csv(summary, out_csv)
write_text(summary_markdown(summary), out_md)
summary.assign(total_flops=summary.basis_flops + summary.solve_flops)[
    ["study", "method", "form", "m", "err_max", "err_rms", "traj_err_rel", "total_flops", "wall_s", "wall_s_full"]]

# %% [markdown]
# ## The table agrees with the data files
#
# err_max and err_rms of every standard-form row, recomputed from the plotted
# quantity in `results/data/<study>.csv`:

# %%
discrepancy = []
for study, path in zip(studies, data):
    frame = pd.read_csv(path)
    column = QUANTITY[study]
    full = frame[frame.method == "full"][column].to_numpy()
    rows = summary[(summary.study == study) & (summary.form == "standard")]
    for row in rows.itertuples():
        reduced = frame[(frame.method == row.method) & (frame.m == row.m)][column].to_numpy()
        if reduced.size == 0:
            continue  # a method the study notebook was not configured to write
        discrepancy.append(max(abs(err_max(reduced, full) - row.err_max), abs(err_rms(reduced, full) - row.err_rms)))
worst = max(discrepancy) if discrepancy else float("nan")
if not worst <= 1e-12:
    raise ValueError(f"summary and data files disagree: largest difference {worst:.3e}")
print(f"{len(discrepancy)} rows recomputed from the data files; largest difference {worst:.1e}")

# %% [markdown]
# ## Error against operations

# %%
fig, axes = new_figure(width=max(9.0, 6.5 * len(studies)), height=6.2, ncols=len(studies))
axes = np.atleast_1d(axes)
for ax, study in zip(axes, studies):
    plot_error_vs_cost(summary, ax, study)
handles, labels = axes[0].get_legend_handles_labels()
fig.legend(handles, labels, loc="outside lower center", ncols=min(3, len(labels)), fontsize=8, frameon=False)
save_figure(fig, out_fig)


# %% [markdown]
# ## What the table shows (computed)

# %%
def describe(summary):
    text = []
    best = best_methods(summary)
    total = summary.basis_flops + summary.solve_flops
    for study in studies:
        rows = summary[summary.study == study].assign(total_flops=total)
        b = best[best.study == study]
        text.append(f"### {study}")
        wins = b.best_method.value_counts()
        text.append("Most accurate method per m: " + ", ".join(
            f"m = {r.m}: {r.best_method} ({r.best_form}, {r.best_err_max:.3g})" for r in b.itertuples()) + ".")
        text.append("Cheapest within 10 % of the best: " + ", ".join(
            f"m = {r.m}: {r.cheapest_method} ({r.cheapest_form})" for r in b.itertuples()) + ".")
        std = rows[rows.form == "standard"]
        if {"snapshots", "path_derivatives"} <= set(std.method):
            s = std[std.method == "snapshots"].set_index("m")
            p = std[std.method == "path_derivatives"].set_index("m")
            better = [m for m in s.index if s.loc[m, "err_max"] < p.loc[m, "err_max"]]
            text.append(f"Snapshots beat path derivatives by err_max at m = {better or 'none'} of {list(s.index)}; "
                        f"their basis costs {s.basis_flops.sum() / p.basis_flops.sum():.3g}x the flops "
                        "of path derivatives over these m.")
        pd_rows = rows[rows.method == "path_derivatives"]
        if set(pd_rows.form) >= {"standard", "mass_normalized"}:
            a = pd_rows[pd_rows.form == "standard"].set_index("m").err_max
            c = pd_rows[pd_rows.form == "mass_normalized"].set_index("m").err_max
            ratio = (c / a).round(3)
            helped = [m for m in ratio.index if ratio[m] < 1]
            text.append("Mass-normalised over standard err_max for path derivatives: "
                        + ", ".join(f"m = {m}: {ratio[m]:g}" for m in ratio.index)
                        + f" (helps at m = {helped or 'none'})."
                        + (" The two forms coincide here because M is the identity."
                           if np.allclose(c.values, a.values, rtol=1e-9, atol=0) else ""))
        text.append("")
    return "\n\n".join(text)

Markdown(describe(summary))

# %% [markdown]
# ## Update interval and snapshot spacing (snapshot method)

# %%
sweep = pd.concat([pd.read_csv(path) for path in sweeps], ignore_index=True) if sweeps else pd.DataFrame()
sweep_text = []
for study, path in zip(studies, sweep_figs):
    points = sweep[sweep.study == study]
    fig, ax = new_figure()
    plot_sweep(points, ax)
    ax.set_title(f"{study}, snapshots, m = {int(points.m.iloc[0])}")
    save_figure(fig, path)
    ok = points[points.status == "ok"]
    failed = points[points.status != "ok"]
    if len(ok):
        best = ok.loc[ok.err_max.idxmin()]
        by_T = ok.groupby("T").err_max.median()
        sweep_text.append(
            f"- **{study}**: smallest err_max {best.err_max:.3g} at T = {best.loc['T']:g} s, Δt = {best.loc['dt']:g} s "
            f"({best.total_flops:.3g} flops); median err_max by T: "
            + ", ".join(f"{T:g} s: {value:.3g}" for T, value in by_T.items())
            + (f"; {len(failed)} point(s) failed or were unstable: "
               + ", ".join(f"(T = {r.T:g}, Δt = {r.dt:g}: {r.status})" for r in failed.itertuples())
               if len(failed) else "; no point failed."))
Markdown("\n".join(sweep_text))
