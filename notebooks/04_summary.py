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
# For both paper studies (and the 3-D space crane of notebook 10, whose rows
# that notebook writes from its own runs), every basis method (path derivatives, the paper's
# suggested snapshots, load-dependent Ritz vectors, modal, Guyan, and POD as an
# a-posteriori best case), both Galerkin forms (standard, Eq. 5;
# mass-normalised, Eq. 24) and every basis size: what each basis buys in
# accuracy for what it costs. The runs on fixed schedules were made by the
# `summary_runs` rule (alone on the machine; `wall_repeats` says how many timed
# runs each wall time is the median of: one with the everyday settings, 3 to 5
# in `snakemake -c2 benchmarks`, results/benchmarks/), their error-controlled
# twins by the `summary_twins` rule; this notebook only reads tables. It also
# reads the snapshot sweep over the update interval T and the snapshot spacing
# Δt.
#
# Outputs: `out_csv` and `out_md` (the summary table), `out_fig` (error against
# operations) and `sweep_figs` (one heat map per study). Every statement below
# is computed from these tables by `reducedbasis_studies.summary_findings`.

# %% tags=["parameters"]
# Parameters (papermill replaces them; these defaults read a finished pipeline run by hand)
studies = ["spring_mass", "crane", "space_crane"]
# the studies whose data files the table is checked against (the space crane's rows come from its own
# notebook's runs, in the same process as its data file)
data_studies = ["spring_mass", "crane"]
# the fixed-schedule runs and the controlled twins of every study (summary_runs, summary_twins), and the
# space crane's rows (notebook 10)
runs = [f"../results/tables/summary_{kind}_{study}.csv" for kind in ("runs", "twins") for study in data_studies]
runs += ["../results/tables/space_crane_summary.csv"]
data = ["../results/data/spring_mass.csv", "../results/data/crane.csv"]
# form and backtrack time b (s) of the runs each data file holds (spring_mass.form, spring_mass.backtrack)
data_runs = {"spring_mass": {"form": "standard", "b": 0.0}, "crane": {"form": "standard", "b": 0.0}}
# the studies of the (T, dt) sweep (the paper's; not the models from files), one figure each
sweep_studies = ["spring_mass", "crane"]
sweeps = []
sweep_figs = ["../results/manual/sweep_T_dt_spring_mass.png", "../results/manual/sweep_T_dt_crane.png"]
out_csv = "../results/manual/summary.csv"
out_md = "../results/manual/summary.md"
out_fig = "../results/manual/summary_error_vs_cost.png"

# %%
from IPython.display import Markdown

from reducedbasis.io import write_csv, write_text
from reducedbasis.plotting import new_figure
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.figures import plot_studies_error_vs_cost, plot_sweep
from reducedbasis_studies.shown_figures import show_figure
from reducedbasis_studies.summary import summary_markdown
from reducedbasis_studies.summary_findings import (
    data_agreement,
    read_data,
    read_summary,
    read_sweep,
    summary_view,
    sweep_findings,
    table_findings,
)

# %%
summary = read_summary(runs)
write_csv(summary, out_csv)
write_text(summary_markdown(summary), out_md)
# the data files check the table first: a disagreement stops the notebook
agreement = data_agreement(summary, read_data(data_studies, data), data_runs=data_runs)
sweep = read_sweep(sweeps)
findings = agreement + table_findings(summary, studies) + sweep_findings(sweep, sweep_studies)

# %% [markdown]
# ## What this notebook found
#
# First whether the table agrees with the data files (err_max and err_rms of
# every row of the data files' form and backtrack time, recomputed from the
# plotted quantity in `results/data/<study>.csv`; a disagreement stops the
# notebook). Then, per study: the most accurate run at each basis size m over
# every method and form, the cheapest run nearly as accurate, where the
# paper's snapshots beat Noor's path derivatives, what the mass-normalised
# form changes for path derivatives, how often the error-controlled twins
# (`<method>_controlled`) meet their target and at what cost against the
# fixed schedule, the wall times; last, what the (T, Δt) sweep shows. The
# summary table is at the end.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## Error against operations
#
# The runs that stayed bounded (`status` `ok`); the others are in the table
# at the end with their status and reason.

# %%
show_figure(plot_studies_error_vs_cost(summary, studies), out_fig)

# %% [markdown]
# ## Update interval and snapshot spacing (snapshot method)
#
# err_max over the (T, Δt) grid of the sweep, one heat map per study; points
# that failed or were unstable are kept and named.

# %%
for study, path in zip(sweep_studies, sweep_figs, strict=True):
    points = sweep[sweep.study == study]
    if points.empty:
        continue
    fig, ax = new_figure()
    plot_sweep(points, ax)
    ax.set_title(f"{study}, snapshots, m = {int(points.m.iloc[0])}")
    show_figure(fig, path)

# %% [markdown]
# ## The summary table (`out_csv`)
#
# The runs of every study (`out_md` holds them all, with the best methods per
# m); below the columns worth reading, errors in the unit of each study's
# plotted quantity (m), total flops = basis + solve, the model's evaluations of
# K(t), p(t) and their derivatives included.

# %%
Markdown(table_preview(summary_view(summary), out_csv, units={"total_flops": "flops", "wall_s": "s",
                                                              "wall_s_full": "s"}))
