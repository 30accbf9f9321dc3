# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The space crane: reduced inverse dynamics of a 3-D articulated truss (issue 29)
#
# The crane of the paper's Fig. 1 (docs/models.md, "The space crane"): N booms
# of triangular truss bays, hinged on shared frame edges, each joint angle set
# by a length-adjustable bar (LAB), a 300 000 lbm payload, a rest-to-rest
# manoeuvre of about three first periods. The deflection obeys
# $M\ddot u + K(q(t))\,u = p(t)$ with the affine $K(q(t))$ of the turning
# booms; the LAB forces come from the upper partition,
# $(GR)^T\tau = -R^T M(\ddot u + \ddot x_r)$, the reduced ones from each
# window's own reduced acceleration $Q\ddot c$.
#
# Every run is stepped by generalized-α (ρ∞ = 0.8): the unreduced one with
# `step`, the reduced windows with `reduced_step`, restarted snapshot segments
# with `step`. Each basis of the package is rebuilt every `T`; the modal basis
# also as the modes of `points` configurations of its window (the motion is
# prescribed, so K over a window is known when it starts); POD is of the
# unreduced run itself, the offline best case, not a causal method. Every run
# is made in each Galerkin form of `forms` (standard, Eq. 5; mass-normalised,
# Eq. 24); the figures and the data file hold the standard form's. Snapshots
# and path derivatives also get error-controlled twins (`control_targets`,
# `control_t_min`; `reducedbasis.controlled`, the same integrators): the
# basis is rebuilt when the energy-norm error bound, turned into a bound of
# the tip error, would pass the requested tip error. Errors
# are the largest tip and LAB-force differences from the unreduced run over
# its peaks; jumps are the new window's value at an update minus the previous
# window's. The statements below are computed from the runs table by
# `reducedbasis_studies.space_crane_findings`; the real-time question at
# n ≥ 10⁴ is answered by `benchmarks/space_crane.py` (docs/benchmarks.md).

# %% tags=["parameters"]
# Parameters (papermill replaces them). Keys left out take the defaults of
# reducedbasis_studies.settings.SpaceCraneSettings.
space_crane = {}
out_csv = "../results/manual/space_crane.csv"
out_runs = "../results/manual/space_crane_runs.csv"
out_summary = "../results/manual/space_crane_summary.csv"
out_truss = "../results/manual/space_crane_truss.png"
out_tip = "../results/manual/space_crane_tip.png"
out_forces = "../results/manual/space_crane_lab_forces.png"
out_cost = "../results/manual/space_crane_error_vs_cost.png"
out_motion = "../results/manual/space_crane_motion.gif"

# %%
from IPython.display import HTML, Markdown

from reducedbasis.io import write_csv
from reducedbasis_studies.animation import gif_html
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.settings import SpaceCraneSettings
from reducedbasis_studies.shown_figures import show_figure
from reducedbasis_studies.space_crane import runs_table, series_table, space_crane_study
from reducedbasis_studies.space_crane_figures import (
    plot_error_vs_cost,
    plot_lab_forces,
    plot_tip,
    plot_truss,
    run_label,
    truss_instants,
    write_space_crane_motion,
)
from reducedbasis_studies.space_crane_findings import shown_runs, space_crane_findings
from reducedbasis_studies.space_crane_summary import summary_rows

settings = SpaceCraneSettings.from_config(space_crane, "space_crane")
study = space_crane_study(settings)
table = runs_table(study)
series = series_table(study)
write_csv(series, out_csv)
write_csv(table, out_runs)
write_csv(summary_rows(study), out_summary)  # the space crane's rows of summary.csv (notebook 04)
findings = space_crane_findings(table, settings.duration)

# %% [markdown]
# ## What this notebook found

# %%
crane = study.crane
Markdown(f"Crane: {crane!r}, n = {crane.n}, first period {crane.first_period():.2f} s, manoeuvre "
         f"{settings.duration:g} s; {len(table) - 1} reduced runs ({len(study.failed)} broke down), "
         f"T = {settings.T:g} s. Windows whose projected system could grow: {int(table.growing_windows.sum())} "
         "(counted in the runs table, column `growing_windows`).\n\n"
         + findings_table(findings))

# %% [markdown]
# ## The truss in motion
#
# Rigid configuration (grey) and the unreduced deflection (blue), magnified
# so that its largest node displacement is about half a bay, at the start, a
# quarter and half of the manoeuvre and at the tip's largest deflection.

# %%
samples, magnification = truss_instants(study.unreduced.tip, study.unreduced.u, crane.parameters.bay_length)
show_figure(plot_truss(crane, study.unreduced.t[samples], study.unreduced.u[:, samples], magnification), out_truss);

# %% [markdown]
# In motion over the manoeuvre (`out_motion`), with the same magnification:
# the unreduced crane beside the run the figures below show first (the
# cheapest causal run meeting the target, else the most accurate).

# %%
method, points, size = shown_runs(table)[0]
moving = study.run(method, points, size).run
write_space_crane_motion(crane, study.unreduced.t, {"unreduced": study.unreduced.u,
                                                    run_label(method, points, size): moving.u}, out_motion,
                         magnification)
HTML(gif_html(out_motion, "the space crane in motion, unreduced and reduced"))

# %% [markdown]
# ## Tip and LAB forces
#
# Unreduced against the cheapest causal run meeting the target (POD, built
# from the unreduced run itself, is left out) and against the modal basis of
# the window's start at the same m.

# %%
shown = shown_runs(table)
show_figure(plot_tip(crane, series, shown), out_tip);

# %%
show_figure(plot_lab_forces(series, shown), out_forces);

# %% [markdown]
# ## Error against cost
#
# The larger of the two errors against the flops of each standard-form reduced run (bases,
# projections and reduced steps; `docs/flops.md`), m beside each point.

# %%
show_figure(plot_error_vs_cost(table), out_cost);

# %% [markdown]
# ## The runs (`out_runs`)
#
# Errors and jumps relative to the unreduced peaks (tip: its Euclidean norm;
# LAB forces: the largest), operation counts, wall times of single runs.

# %%
Markdown(table_preview(table.drop(columns=["detail"]), out_runs,
                       units={"T": "s", "basis_flops": "flops", "solve_flops": "flops", "flops": "flops",
                              "wall_s": "s", "bound_flops": "flops"}))
