# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Study 1: the seven-DOF spring–mass chain (Figs. 4–8)
#
# Das, Utku & Wada (1990), Eqs. 28–32. Seven unit masses in a chain fixed to the
# base at mass 1, springs of 50 N/m, free vibration from $u_0 = e_1$,
# $\dot u_0 = e_3$. The unreduced ("actual") response is propagated exactly
# (generalised eigendecomposition). Each reduced run rebuilds its basis every
# `T` seconds, transfers the window's start state by the Euclidean projection
# of Eq. 6, and propagates the constant-coefficient reduced system exactly, so
# every difference below is the basis's, not an integrator's. Bases: Noor's
# path derivatives $u_0, \dot u_0, \ddot u_0, \dots$ and the paper's suggested
# method, deflections of the unreduced system `dt` apart (first `m` linearly
# independent ones).
#
# **Readings.** The paper leaves open which state a window starts from and
# which state its basis is built from. Path derivatives and snapshots run under
# all four readings `(start, source)`: `start` = `reduced` (the state the
# previous window reached: the only choice in real use) or `unreduced` (the
# unreduced solution there: each window's own error); `source` = `restart`
# (the basis from the carried reduced state) or `reference` (from the
# unreduced solution). The other methods run under `(reduced, restart)`.
# Figs. 4–8 are drawn under the reading `spring_mass.reading` names: `paper`
# takes the one the readings study (notebook 07) selects from the paper's own
# figures and text.
#
# Outputs: `out_csv` (columns `method, m, start, source, t, norm_u`), one
# figure per `m` (`figs`, in the order of `m`), `fig_readings` (every reading),
# and `out_errors`, the error and cost of every run.

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's case); figs empty:
# one figure per basis size under ../results/manual/. verdicts: the readings
# study's verdicts (results/tables/readings_verdicts.csv), read when
# spring_mass.reading is "paper".
grid = {}
spring_mass = {}
verdicts = "../results/tables/readings_verdicts.csv"
out_csv = "../results/manual/spring_mass.csv"
out_errors = "../results/manual/spring_mass_errors.csv"
figs = []
fig_readings = "../results/manual/spring_mass_readings.png"

# %%
from IPython.display import Markdown, display

from reducedbasis.io import write_csv
from reducedbasis.metrics import norm_over_time
from reducedbasis.plotting import mark_updates, new_figure, plot_methods
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.error_bounds import (
    bounded_runs,
    companion_runner,
    coverage_statement,
    effectivity_figures,
    effectivity_frame,
    effectivity_summary,
)
from reducedbasis_studies.figures import plot_reading_panels
from reducedbasis_studies.readings import drawn_reading, figure_methods, reading_label
from reducedbasis_studies.runs import error_summary, tidy_frame
from reducedbasis_studies.settings import GridSettings, SpringMassSettings
from reducedbasis_studies.shown_figures import show_figure
from reducedbasis_studies.spring_mass import spring_mass_study
from reducedbasis_studies.spring_mass_findings import figure_rows, spring_mass_findings, update_times

settings = SpringMassSettings.from_config(spring_mass, "spring_mass")
time_grid = GridSettings.from_config(grid, "grid").grid
figs = figs or [f"../results/manual/fig{size + 2:02d}_spring_mass_m{size}.png" for size in settings.m]
reading, sentence = drawn_reading(settings.reading, verdicts, "spring_mass.reading", "Figs. 4–8", settings.methods)
Markdown(sentence)

# %%
if len(figs) != len(settings.m):
    raise ValueError(f"figs must name one figure per basis size m = {settings.m}, got {len(figs)}")
result = spring_mass_study(settings, time_grid)
frame = tidy_frame(result, {"norm_u": norm_over_time})
errors = error_summary(result, norm_over_time)
write_csv(frame, out_csv)
write_csv(errors, out_errors)
findings = spring_mass_findings(frame, errors, settings, reading)

# %% [markdown]
# ## What this notebook found
#
# Each statement is computed from the data file and the error table
# (`reducedbasis_studies.spring_mass_findings`). A statement that tests the
# paper is marked *holds* or *does not hold*, per reading: that the reduced
# errors fall as m grows, and that the suggested method is better than path
# derivatives at most basis sizes. The errors are those of `‖u(t)‖`, in m.
# The error table is at the end.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## ‖u(t)‖: actual against the reduced runs, under the figures' reading
#
# As in the paper, the figures show path derivatives and the suggested method
# (the other methods' curves are in the data file and the error table; they are
# compared in the summary notebook). Dotted vertical lines mark the basis
# updates (every `T`); each title names the reading.

# %%
for size, path in zip(settings.m, figs):
    fig, ax = new_figure()
    plot_methods(figure_rows(frame, size, reading), ax=ax, methods=["full", *figure_methods(settings, reading)])
    mark_updates(ax, update_times(result))
    ax.set(xlabel="time (seconds)", ylabel="norm of displacement n-tuple",
           xlim=(0, float(time_grid.times[-1])), title=f"m = {size}, reading {reading_label(reading)}")
    show_figure(fig, path)

# %% [markdown]
# ## Every reading
#
# One row per basis size, one column per reading `(start, source)`; the
# column of the figures' reading is titled so.

# %%
axes = plot_reading_panels(frame, "norm_u", settings.m, figure_methods(settings), "‖u‖ (m)", reading,
                           update_times(result))
show_figure(axes[0, 0].figure, fig_readings)

# %% [markdown]
# ## The error bound over time
#
# `reducedbasis.error_estimate.error_bound` bounds each run's energy-norm
# error `‖e(t)‖_E` from its residual and update jumps alone (`docs/methods.md`,
# "Error bound"); `hierarchical_bound` sharpens it with a companion run of the
# same method and two more vectors (the difference computed, the companion's
# error bounded). Their effectivity, bound over the true energy error against
# the actual run, for the runs they cover (reduced start, restarted bases);
# samples where the true error is below 1e-6 of its largest value are left out.

# %%
display(Markdown(coverage_statement(result.runs)))
effectivity = effectivity_frame(result.system, result.full, bounded_runs(result.runs),
                                companion_runner(result.system, time_grid, result.full, result.runs))
for figure in effectivity_figures(effectivity, "spring-mass chain", methods=["path_derivatives", "snapshots"]):
    show_figure(figure)
effectivity_summary(effectivity)

# %% [markdown]
# **Against the paper.** The statements above say, reading by reading, which of
# the paper's two statements about Figs. 4–8 hold; the readings notebook (07)
# tests the curves against the paper's printed axes. Every reduced solution is
# propagated exactly for its basis (a test checks that m = n reproduces the
# actual deflections to 1e-10 m), so the differences are the bases' and the
# readings', not an integrator's.

# %% [markdown]
# ## The error table (`out_errors`)
#
# One row per reduced run: errors of `‖u(t)‖` and of the whole trajectory,
# operation counts.

# %%
Markdown(table_preview(errors[["method", "start", "source", "m", "err_max", "err_rms", "traj_err_rel",
                               "basis_flops", "solve_flops"]], out_errors,
                       units={"err_max": "m", "err_rms": "m", "basis_flops": "flops", "solve_flops": "flops"}))
