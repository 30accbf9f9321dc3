# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Residual-triggered basis updates
#
# The paper rebuilds the basis on a clock, every `T`. Here the basis is rebuilt
# when it stops fitting: at the first checked grid sample, at least `t_min`
# after the last update, where the relative residual of the unreduced equations
# at the reduced solution,
#
# $$\eta(t) = \frac{\lVert p - M Q \ddot c - K(t) Q c\rVert_{M^{-1}}}
# {\lVert p\rVert_{M^{-1}} + \lVert K(t) Q c\rVert_{M^{-1}}},$$
#
# exceeds `tolerance` (`reducedbasis.adaptive`). The error $e = u - Qc$ obeys
# $M\ddot e + K e = \rho$: the residual is what drives the error, so the two
# should rise together, the error lagging. The documented settings
# (`config/config.yaml`, section `adaptive`) are the same for both studies.
#
# Outputs, per study: `indicator_vs_error_<study>.png`, `adaptive_vs_fixed_<study>.png`
# and `results/tables/adaptive_<study>.csv` (the runs of the comparison).

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's settings).
studies = ["spring_mass", "crane"]
grid = {}
spring_mass = {}
crane = {}
adaptive = {}
tables = ["../results/manual/adaptive_spring_mass.csv", "../results/manual/adaptive_crane.csv"]
indicator_figs = ["../results/manual/indicator_vs_error_spring_mass.png",
                  "../results/manual/indicator_vs_error_crane.png"]
comparison_figs = ["../results/manual/adaptive_vs_fixed_spring_mass.png",
                   "../results/manual/adaptive_vs_fixed_crane.png"]

# %%
import numpy as np
from IPython.display import Markdown, display

from reducedbasis.io import write_csv
from reducedbasis.plotting import mark_updates, new_figure
from reducedbasis_studies.adaptive import adaptive_study
from reducedbasis_studies.adaptive_findings import adaptive_findings, checked_samples, schedule_groups
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.settings import AdaptiveSettings, GridSettings
from reducedbasis_studies.setups import STUDY_SETTINGS, study_setup
from reducedbasis_studies.shown_figures import show_figure

time_grid = GridSettings.from_config(grid, "grid").grid
adaptive = AdaptiveSettings.from_config(adaptive, "adaptive")
sections = {"spring_mass": spring_mass, "crane": crane}
settings = {study: STUDY_SETTINGS[study].from_config(sections[study], study) for study in studies}
results = {}
for study, table_path in zip(studies, tables):
    table, traces = adaptive_study(study_setup(settings[study]), time_grid, adaptive, settings[study])
    write_csv(table.assign(study=study), table_path)
    results[study] = (table, traces)
findings = adaptive_findings(results, adaptive, settings)

# %% [markdown]
# ## What this notebook found
#
# Per study, from the comparison table and the chosen run's traces
# (`reducedbasis_studies.adaptive_findings`): whether the chosen settings beat
# the study's own fixed `T` (lower err_max *and* fewer flops; marked *holds* or
# *does not hold*), how closely the indicator follows the error, and which
# adaptive runs of the scan a fixed schedule dominates. The comparison tables
# are at the end.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## The indicator against the true error
#
# Chosen settings; the error is the whole deflection vector's, relative to the
# largest unreduced norm. Dotted lines: basis updates.

# %%
for study, path in zip(studies, indicator_figs):
    table, traces = results[study]
    fig, ax = new_figure()
    checked = checked_samples(traces)
    ax.semilogy(traces.t, np.maximum(traces.error, 1e-16), color="black", label="true error (relative)")
    ax.semilogy(checked.t, np.maximum(checked.indicator, 1e-16), "o-", color="tab:red", markersize=3,
                label="residual indicator η")
    ax.axhline(adaptive.tolerance, color="tab:red", linestyle="--", linewidth=0.8, label="tolerance")
    mark_updates(ax, traces.t[traces.updated == 1])
    ax.set(xlabel="time (s)", ylabel="relative error, indicator", title=study, ylim=(1e-8, 10))
    ax.legend(loc="lower right")
    show_figure(fig, path)

# %% [markdown]
# ## Adaptive against fixed schedules: error against operations

# %%
for study, path in zip(studies, comparison_figs):
    table, _ = results[study]
    fig, ax = new_figure()
    fixed, scan, chosen = schedule_groups(table)
    ax.loglog(fixed.total_flops, fixed.err_max, "s-", color="black", label="fixed T")
    for row in fixed.itertuples():
        ax.annotate(f"T = {row.T:g}", (row.total_flops, row.err_max), textcoords="offset points",
                    xytext=(4, 3), fontsize=7)
    ax.loglog(scan.total_flops, scan.err_max, "o--", color="tab:red", label="adaptive (tolerance scan)")
    for row in scan.itertuples():
        ax.annotate(f"{row.tolerance:g}", (row.total_flops, row.err_max), textcoords="offset points",
                    xytext=(4, -9), fontsize=7, color="tab:red")
    ax.loglog(chosen.total_flops, chosen.err_max, "*", color="tab:red", markersize=14,
              label="chosen settings")
    ax.set(xlabel="total operations, flops", ylabel="err_max", title=f"{study}, {adaptive.method}")
    ax.legend(loc="best")
    show_figure(fig, path)

# %% [markdown]
# **Reading.** The documented settings were chosen from a scan on these two
# problems (snapshots, m = 4 and 5), so the check above is not an independent
# test. The held-out evaluation of issue 15 (notebook `09_error_control`) is,
# and the summary table now holds error-controlled runs instead of these
# (`<method>_controlled`, docs/outputs.md). The flop counts include the indicator (`solve_flops`). Every
# schedule pays for reconstructing `Q c` and `Q c'` on the whole output grid
# (`docs/flops.md`), so an adaptive schedule can only save the basis
# constructions it skips, and must spend less than that on the indicator —
# hence the coarse `t_check`.

# %% [markdown]
# ## The comparison tables (`tables`)
#
# Per study: the fixed schedules, the tolerance scan and the chosen settings,
# err_max relative to the unreduced peak of the plotted quantity.

# %%
for study, table_path in zip(studies, tables):
    display(Markdown(f"**{study}**, {adaptive.method}, m = {adaptive.m[study]}\n\n"
                     + table_preview(results[study][0], table_path,
                                     units={"T": "s", "t_min": "s", "total_flops": "flops"})))
