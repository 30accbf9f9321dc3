# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Study 2: the planar adaptive crane (Figs. 9–14)
#
# Das, Utku & Wada (1990), section 6; the model is the project's
# (`docs/models.md`, Study 2), since the paper gives no geometry or values.
# Two triangular truss sections of bay `a = 0.65 m` and depth `h = 0.5 m` are
# hinged at their bottom nodes; nodes `B_0`, `T_0` are fixed, the free nodes
# `B_1, T_1, B_2, T_2` give n = 8 degrees of freedom, and the end node is `T_2`.
# Every bar (the two top-chord LABs — length-adjustable bars — included) has
# mass 1 kg and axial stiffness 1500 N/m; no gravity, no damping. The LAB
# strokes command the joint angles
# $q_k(t) = \pi/2 + \alpha_k (1 - \cos \pi t)$, $\alpha = (0.1, -0.1)$ (Eq. 36).
# The flexible deflection $u = x - x_r(q(t))$ from the rigid configuration obeys
# the lower partition (Eq. 35), linear in $u$ with a time-varying stiffness,
#
# $$M \ddot u + K(q(t))\, u = -M \ddot x_r(t), \qquad u(0) = \dot u(0) = 0,$$
#
# and the inverse-dynamics output, the LAB forces, is
# $\tau_k = k_b\, g_{\mathrm{LAB}\,k}^T u$ (tension positive). The tip
# displacement is $\|u_{T_2}\|$.
#
# The unreduced ("actual") run is DOP853 at rtol 1e-12. Each reduced run
# rebuilds its basis every `T` from the reduced state reached, transfers the
# state by the Euclidean projection of Eq. 6 and integrates the projected
# time-varying system with DOP853 at `rtol` (chosen so that the integrator's
# share of the tip error stays below 1e-7 m; measured below). Bases: the paper's
# suggested method — deflections of the unreduced system restarted at the
# current state, `dt` apart (the first `m` independent ones; from rest the zero
# state is skipped) — and Noor's path derivatives with the Leibniz recursion
# for $K(t)$, whose derivatives $K^{(i)}$ and $p^{(j)}$ come exactly from
# truncated Taylor-series arithmetic.
#
# **Readings.** Path derivatives and snapshots run under all four window-start
# readings `(start, source)` (notebook 02 explains them); Figs. 11–14 are
# drawn under the reading `crane.reading` names (`paper`: the one the readings
# study, notebook 07, selects). The forms, cost, tolerance and integration
# tables are those of the reading a user can run, `(reduced, restart)`; the
# jumps table holds every run (all four readings, and restart and reference
# snapshots with each backtrack time), its statements below those with
# `start = reduced` unless they name the figures' reading.
#
# Outputs: `out_csv` (`method, m, start, source, t, tip, tau_1, tau_2`), Figs. 11–14 (`figs`,
# one per `m`), every reading (`fig_readings`), the LAB forces, a drawing of the truss and a strip of deformed
# frames, and the tables of the jumps at updates, both forms, path derivatives
# against snapshots (accuracy and operation counts), the snapshot-tolerance
# sensitivity, the integration check and the exact-versus-linear comparison.

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's case); figs empty:
# one figure per basis size under ../results/manual/. verdicts: the readings
# study's verdicts (results/tables/readings_verdicts.csv), read when
# crane.reading is "paper".
grid = {}
crane = {}
verdicts = "../results/tables/readings_verdicts.csv"
out_csv = "../results/manual/crane.csv"
out_errors = "../results/manual/crane_errors.csv"
out_jumps = "../results/manual/crane_jumps.csv"
out_forms = "../results/manual/crane_forms.csv"
out_cost = "../results/manual/crane_cost.csv"
out_tolerance = "../results/manual/crane_tolerance.csv"
out_integration = "../results/manual/crane_integration.csv"
out_exact = "../results/manual/crane_exact.csv"
figs = []
fig_readings = "../results/manual/crane_readings.png"
fig_lab_forces = "../results/manual/crane_lab_forces.png"
fig_truss = "../results/manual/crane_truss.png"
fig_frames = "../results/manual/crane_frames.png"
fig_jumps = "../results/manual/crane_jumps.png"
fig_motion = "../results/manual/crane_motion.gif"

# %%
import pandas as pd
from IPython.display import HTML, Markdown, display

from reducedbasis.io import write_csv
from reducedbasis.windows import growing_modes_unwarned
from reducedbasis_studies.animation import gif_html
from reducedbasis_studies.crane import crane_study
from reducedbasis_studies.crane_checks import (
    exact_vs_linear,
    integration_check,
    snapshot_tolerance_table,
)
from reducedbasis_studies.crane_figures import (
    draw_truss,
    plot_backtracking,
    plot_deformed_frames,
    plot_lab_forces,
    plot_tip,
    write_crane_motion,
)
from reducedbasis_studies.crane_findings import (
    backtracking_tips,
    crane_findings,
    deformed_frame_times,
    largest_jumps,
    tip_figure_paths,
    update_times,
)
from reducedbasis_studies.crane_reference_findings import reference_findings
from reducedbasis_studies.display import findings_table, markdown_table, table_preview
from reducedbasis_studies.error_bounds import (
    bounded_runs,
    companion_runner,
    coverage_statement,
    effectivity_figures,
    effectivity_frame,
    effectivity_summary,
)
from reducedbasis_studies.figures import plot_reading_panels
from reducedbasis_studies.findings import growing_mode_findings
from reducedbasis_studies.readings import drawn_reading, figure_methods, reading_frame, reading_label
from reducedbasis_studies.settings import PAPER_METHODS, CraneSettings, GridSettings
from reducedbasis_studies.shown_figures import show_figure

pd.set_option("display.precision", 4)
pd.set_option("display.width", 200)

# %%
settings = CraneSettings.from_config(crane, "crane")
time_grid = GridSettings.from_config(grid, "grid").grid
figs = tip_figure_paths(figs, settings.m)
reading, sentence = drawn_reading(settings.reading, verdicts, "crane.reading", "Figs. 11–14", settings.methods)
Markdown(sentence)

# %%
# Every run of the study: the data file's (path derivatives and snapshots under
# every reading), both forms for the comparison, restart and reference
# snapshots with each backtrack time for the jumps.
# (A growing mode is stated below from the table's growing_windows, not shown as a raw warning.)
with growing_modes_unwarned():
    study = crane_study(settings, time_grid, sources=["restart", "reference"])
frame = study.frame()
errors = study.errors()
write_csv(frame, out_csv)
write_csv(errors, out_errors)
# The tables the statements read, in the order they have always been made (the cost table's
# evaluation counts follow the runs before it); each is shown in its section below.
jumps = study.jumps()
write_csv(jumps, out_jumps)
forms = study.forms()
write_csv(forms, out_forms)
costs = study.costs()
write_csv(costs, out_cost)
tolerance = snapshot_tolerance_table(study, sizes=settings.tolerance.m, spacings=settings.tolerance.dt,
                                     atol_relatives=settings.tolerance.atol_relative)
write_csv(tolerance, out_tolerance)
integration = integration_check(study, rtols=[10 * settings.rtol, settings.rtol / 10])
write_csv(integration, out_integration)
exact = exact_vs_linear(settings.n_sections, factors=(1.0, 0.5, 0.25), grid=time_grid)
write_csv(exact, out_exact)
findings = (growing_mode_findings(errors)
            + crane_findings(frame, errors, jumps, forms, costs, tolerance, integration, exact, settings, reading)
            + reference_findings(frame, errors, jumps, costs, tolerance, exact, settings, time_grid, reading))

# %% [markdown]
# ## What this notebook found
#
# Each statement is computed from the tables this notebook writes
# (`reducedbasis_studies.crane_findings.crane_findings`): the unreduced run,
# the errors of the data runs, the largest jumps at the updates, both Galerkin
# forms, path derivatives against snapshots, the snapshot tolerance, the
# integrator's share and the linearisation. Statements that test a claim are
# marked *holds* or *does not hold*: that the tip error falls with m, that
# restart snapshots keep the displacement continuous across the updates, that
# backtracking (the paper's remedy) makes the jumps smaller at every size, and
# that the study's rtol keeps the integrator's share of the tip below 1e-7 m.
# Then the comparison against `docs/models.md` and the paper
# (`reducedbasis_studies.crane_reference_findings`, each reference value and
# its tolerance a named constant): the reference numbers of the paper case
# (two sections on 0 to 2 s), the first specification's expectations, the
# snapshot tolerance against what `docs/models.md` leads one to expect, and
# the paper's own statements — accuracy improving with m, small jumps at the
# updates (Figs. 11–14), path derivatives being expensive for the crane. Tips
# and displacements in m, velocities in m/s, LAB forces in N, costs in flops
# of the package's model plus the crane's own evaluations. The tables follow
# the figures.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## Tip displacement: actual against the reduced system (Figs. 11–14)
#
# As in the paper: the unreduced solution solid, the reduced systems marked
# (the methods of `methods`, standard form, no backtracking), under the
# figures' reading, which each title names. Dotted vertical lines mark the
# basis updates (every `T`).

# %%
updates = update_times(study, settings.methods[0], settings.m[0])
drawn = figure_methods(settings, reading)  # methods run under the figures' reading
for size, path in zip(settings.m, figs):
    ax = plot_tip(reading_frame(frame, reading, size), size, methods=drawn, update_times=updates)
    ax.set_title(f"m = {size}, reading {reading_label(reading)}")
    show_figure(ax.figure, path)

# %% [markdown]
# ## Every reading
#
# One row per basis size, one column per reading `(start, source)`, path
# derivatives and snapshots; the column of the figures' reading is titled so.

# %%
paper_methods = [method for method in PAPER_METHODS if method in settings.methods] or list(settings.methods)
axes = plot_reading_panels(frame, "tip", settings.m, paper_methods, "tip displacement (m)", reading, updates)
show_figure(axes[0, 0].figure, fig_readings)

# %% [markdown]
# ## LAB forces (the inverse-dynamics output)
#
# $\tau_k = k_b g_{\mathrm{LAB}\,k}^T u$ of the unreduced deflection and of the
# reconstructed deflection of the smallest and largest basis, under the
# figures' reading.

# %%
lab_sizes = sorted({min(settings.m), max(settings.m)})
lab_method = "snapshots" if "snapshots" in drawn else drawn[0]
axes = plot_lab_forces(reading_frame(frame, reading), lab_sizes, method=lab_method, update_times=updates)
show_figure(axes[0].figure, fig_lab_forces)

# %% [markdown]
# ## The truss and its motion
#
# The crane in its straight reference configuration (t = 0), and the
# unreduced deformed configuration at several times, deflections magnified 3
# times, over the rigid configuration $x_r(q(t))$ (grey, dashed).

# %%
ax = draw_truss(study.crane)
ax.set_title(f"{study.crane.n_sections}-section crane: n = {study.crane.n} DOF, "
             f"{study.crane.n_bars} bars ({study.crane.n_sections} LABs)")
show_figure(ax.figure, fig_truss)
frame_times, indices = deformed_frame_times(time_grid)
axes = plot_deformed_frames(study.crane, frame_times, study.full.u[:, indices], scale=3.0)
show_figure(axes[0].figure, fig_frames)

# %% [markdown]
# In motion over the whole run (`fig_motion`), deflections magnified 3 times:
# the unreduced crane beside snapshots (or the first of `methods`) at the
# smallest m under the reading a user can run (reduced start, restarted
# bases).

# %%
smallest, shown = min(settings.m), "snapshots" if "snapshots" in settings.methods else settings.methods[0]
moving = study.run(shown, smallest)  # standard form, (reduced, restart), no backtracking
write_crane_motion(study.crane, time_grid.times, {"unreduced": study.full.u,
                                                  f"{shown}, m = {smallest} (reduced, restart)": moving.u},
                   fig_motion, scale=3.0)
HTML(gif_html(fig_motion, "the crane in motion, unreduced and reduced"))

# %% [markdown]
# ## Jumps at basis updates
#
# The jump at an update is the new window's value at the update time minus the
# previous window's (`docs/outputs.md`). `tau_k` is the constitutive force of the
# deflection, `tau_k_upper` the force of the upper partition,
# $(G R)^T \tau = -R^T M (\ddot u + \ddot x_r)$, with each window's own reduced
# acceleration $Q \ddot c$. With `restart` snapshots the current state is the
# first candidate, so the displacement (and with it the constitutive force) is
# continuous by construction; with `reference` snapshots (taken from the
# unreduced trajectory) it is not. Backtracking `b` builds each new basis from
# the state at $t_0 - b$ and starts the new window there.

# %%
Markdown(markdown_table(largest_jumps(jumps, method="snapshots", form="standard"), digits=3))

# %%
size = min(settings.m)
axes = plot_backtracking(time_grid.times, study.crane.tip_displacement(study.full.u),
                         backtracking_tips(study, size, settings.backtracks), updates)
axes[0].figure.suptitle(f"snapshots, m = {size}: the tip near each update")
show_figure(axes[0].figure, fig_jumps)

# %% [markdown]
# ## Both Galerkin forms
#
# Standard (Eq. 5) against mass-normalised (Eq. 24): tip error `err_max` (m)
# and whole-vector error `traj_err_rel`, restart, no backtracking.

# %%
Markdown(table_preview(forms, out_forms, units={"err_max": "m"}))

# %% [markdown]
# ## Path derivatives against snapshots: accuracy and operation counts
#
# `basis_flops`, `solve_flops`: the package's flop model (linear algebra:
# products with $K(t)$ and $M$, solves, Gram–Schmidt, projections; a snapshot
# segment's adaptive steps count their right-hand sides). `*_eval_flops`: the
# crane's own evaluations, which the package does not count — the scalar
# functions of time of the affine $K(q(t))$ and $p(t)$ at every right-hand side,
# $K(t_0)$ formed as a matrix, and the Taylor series from which path derivatives
# take $K^{(i)}$, $p^{(j)}$ (model in `reducedbasis_studies.crane_cost`: each
# real operation one flop, the series to the highest order needed at each update
# time). `basis_K_evals`: evaluations of $K$ by the basis (one per time;
# snapshot segments: one per right-hand side); `basis_derivatives`:
# $K^{(i)}$, $p^{(j)}$ taken; `max_derivative_order`: the highest order needed.

# %%
Markdown(table_preview(costs[["method", "m", "err_max", "traj_err_rel", "basis_flops", "basis_eval_flops",
                              "basis_total_flops", "solve_total_flops", "total_flops", "full_total_flops",
                              "basis_K_evals", "basis_derivatives", "max_derivative_order", "wall_s", "wall_s_full"]],
                       out_cost, units={"err_max": "m", "wall_s": "s", "wall_s_full": "s"}))

# %% [markdown]
# ## Snapshot-tolerance sensitivity
#
# Restart snapshots with only the snapshot segments' absolute tolerance
# changed (`atol_relative` times each segment's largest $|u|$; rtol stays
# 1e-12). `shift_max` is the largest change of the reduced tip against the
# run with the smallest tolerance; `atol_window0` the absolute tolerance this
# means for the first window's segment (from rest); `min_kept_ratio` the
# smallest residual ratio of a kept snapshot — the factor by which errors of
# the snapshots are amplified in the direction they add.

# %%
Markdown(table_preview(tolerance, out_tolerance))

# %% [markdown]
# ## How much of the result is the integrator's
#
# The data runs of the reading (reduced, restart) again with DOP853 at a looser and a tighter rtol
# (10 times and a tenth of `crane.rtol`); `tip_change_max` against the tightest DOP853 run, the study's
# own runs (`study`, integrated as `crane.integration` says) included.

# %%
Markdown(table_preview(integration, out_integration))

# %% [markdown]
# ## What the linearisation costs
#
# The geometrically exact crane (absolute coordinates, bar forces
# $k_b(\ell_b(x) - L_b)$, LAB rest lengths following the rigid motion) against
# the linear model, for the paper's amplitudes scaled by `factor`.

# %%
Markdown(table_preview(exact, out_exact))


# %% [markdown]
# ## The error bound over time
#
# The energy-norm error bounds of `reducedbasis.error_estimate` (`docs/methods.md`,
# "Error bound"; for `K(q(t))` they carry the Grönwall factor of `K'(t)`)
# against the true energy error, for the data file's runs they cover (reduced
# start, restarted bases): the run's own residual bound, and the hierarchical
# bound through a companion of the same method with two more vectors (where
# m + 2 ≥ n, as from m = 6 on the paper's crane of n = 8, the companion has
# every vector and the bound is the error to the integrators' tolerances).
# Samples where the true error is below 1e-6 of its largest value are left
# out. Computed on an unmetered copy of the system, so the cost tables are
# untouched.

# %%
unmetered = study.crane.system()
pairs = [(run.spec, run.run) for run in study.runs]
display(Markdown(coverage_statement(pairs)))
effectivity = effectivity_frame(unmetered, study.full, bounded_runs(pairs),
                                companion_runner(unmetered, time_grid, study.full, pairs, **study.options))
for figure in effectivity_figures(effectivity, "crane"):
    show_figure(figure)
effectivity_summary(effectivity)

# %% [markdown]
# ## The error table (`out_errors`)

# %%
Markdown(table_preview(errors[["method", "form", "start", "source", "b", "m", "err_max", "err_rms", "traj_err_rel",
                               "tau_err_max", "wall_s"]], out_errors,
                       units={"b": "s", "err_max": "m", "err_rms": "m", "tau_err_max": "N", "wall_s": "s"}))
