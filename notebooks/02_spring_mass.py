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
# `T` seconds from the reduced state reached, transfers that state by the
# Euclidean projection of Eq. 6, and propagates the constant-coefficient reduced
# system exactly, so every difference below is the basis's, not an integrator's.
# Bases: Noor's path derivatives $u_0, \dot u_0, \ddot u_0, \dots$ and the
# paper's suggested method, deflections of the unreduced system restarted at the
# current state, `dt` apart (first `m` linearly independent ones).
#
# Outputs: `out_csv` (columns `method, m, t, norm_u`), one figure per `m`
# (`figs`, in the order of `m`), and `out_errors`, the error and cost of every run.

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's case); figs empty:
# one figure per basis size under ../results/manual/.
grid = {}
spring_mass = {}
out_csv = "../results/manual/spring_mass.csv"
out_errors = "../results/manual/spring_mass_errors.csv"
figs = []

# %%
from IPython.display import Markdown

from reducedbasis.io import save_figure, write_csv
from reducedbasis.metrics import norm_over_time
from reducedbasis.plotting import mark_updates, new_figure, plot_methods
from reducedbasis_studies.findings import to_markdown
from reducedbasis_studies.runs import error_summary, tidy_frame
from reducedbasis_studies.settings import GridSettings, SpringMassSettings
from reducedbasis_studies.spring_mass import spring_mass_study
from reducedbasis_studies.spring_mass_findings import figure_methods, figure_rows, spring_mass_findings, update_times

settings = SpringMassSettings.from_config(spring_mass, "spring_mass")
time_grid = GridSettings.from_config(grid, "grid").grid
figs = figs or [f"../results/manual/fig{size + 2:02d}_spring_mass_m{size}.png" for size in settings.m]

# %%
if len(figs) != len(settings.m):
    raise ValueError(f"figs must name one figure per basis size m = {settings.m}, got {len(figs)}")
# Snapshots also from the unreduced trajectory ("reference"), for comparison;
# the data file holds the restart runs (docs/outputs.md), the error table both.
result = spring_mass_study(settings, time_grid, sources=["restart", "reference"])
frame = tidy_frame(result, {"norm_u": norm_over_time})
errors = error_summary(result, norm_over_time)
write_csv(frame, out_csv)
write_csv(errors, out_errors)
errors[["method", "source", "m", "err_max", "err_rms", "traj_err_rel", "basis_flops", "solve_flops"]]

# %% [markdown]
# ## ‖u(t)‖: actual against the reduced runs
#
# As in the paper, the figures show path derivatives and the suggested method
# (the other methods' curves are in the data file and the error table; they are
# compared in the summary notebook). Dotted vertical lines mark the basis
# updates (every `T`).

# %%
for size, path in zip(settings.m, figs):
    fig, ax = new_figure()
    plot_methods(figure_rows(frame, size), ax=ax, methods=["full", *figure_methods(settings)])
    mark_updates(ax, update_times(result))
    ax.set(xlabel="time (seconds)", ylabel="norm of displacement n-tuple",
           xlim=(0, float(time_grid.times[-1])), title=f"m = {size}")
    save_figure(fig, path)

# %% [markdown]
# ## What the runs show (computed from the tables above)
#
# Each statement below is computed from the data file and the error table
# (`reducedbasis_studies.spring_mass_findings`). A statement that tests a
# reading of the paper is marked *holds* or *does not hold*: that the reduced
# errors fall as m grows (for every method, and for the snapshots read from the
# unreduced trajectory), and that the suggested method is better than path
# derivatives at most basis sizes. The errors are those of `‖u(t)‖`, in m.

# %%
Markdown(to_markdown(spring_mass_findings(frame, errors, settings)))

# %% [markdown]
# **Against the paper.** The paper reports that the reduced curves converge to
# the actual one as m grows and that the suggested method is "only marginally
# better in most cases"; the statements marked above test both readings on this
# run, so where one does not hold, this run disagrees with the paper's reading
# of its figures. Every reduced solution is propagated exactly for its basis
# (a test checks that m = n reproduces the actual deflections to 1e-10 m), so
# the differences are the bases', not an integrator's. Restart snapshots start
# each window from the reduced state reached, `reference` snapshots from the
# unreduced one; the paper does not say which state its snapshots restart from.
