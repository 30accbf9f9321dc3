# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Large cranes: how the solvers scale with n (issue 6)
#
# The family of `CraneParameters.scaled(N)`: N sections of the paper's bay,
# n = 4N DOF, every bar `k_b = 1500 (N/2)^4` N/m, `alpha = (0.1, -0.1, 0, …)`:
# section 1 swings, the rest of the boom translates and whips (its lowest and
# highest frequencies per N are measured below). Every solver produces the tip
# displacement on the output grid of the `grid` settings and is compared with a
# reference run; `tip_err_rel` is max |tip − tip_ref| / max |tip_ref|.
#
# The solvers (all in `reducedbasis_studies.scaling_solvers`, see its docstring):
#
# * **full** — generalized-α (Chung–Hulbert, `rho_inf`) on the affine form of
#   `K(q(t))`: in this family only five bars change direction (section 1's three
#   and LABs 1, 2, on six DOF), so `K(t) = K_c + Σ_b k_b (R_b g_b(t))(R_b g_b(t))ᵀ`.
#   The effective matrix is factorised **once** (banded Cholesky of its inactive
#   block) and each step refreshes only the 6 × 6 Schur complement on the active
#   DOF: exact block elimination, O(n) per step, no per-bar loops.
# * **full_solve_ivp** — `solve_ivp(method=BDF)` with a sparse Jacobian. The
#   consistent mass makes `[[0, I], [−M⁻¹K, 0]]` dense, so scipy's BDF is used in
#   mass-matrix form (`MassMatrixBDF`: Newton matrix `diag(I, M) − c[[0, I], [−K, 0]]`,
#   right-hand sides times `diag(I, M)`; exact Newton, sparse throughout).
#   **full_solve_ivp_radau**: the same with Radau IIA.
# * **reduced_snapshots** — the paper's windowed snapshot method (update
#   interval `T` and snapshot spacing `dt` of the settings), through
#   `simulate_reduced` with a fixed-step generalized-α segment integrator and a
#   reduced integrator that projects the affine pieces once per window; every
#   cost included.
# * **reduced_global** — offline: a training run on another manoeuvre, its POD,
#   and the projected pieces (m × m matrices, m-vectors); online: O(m²) steps,
#   nothing of size n. **reduced_global_offline** is the offline cost.
# * **reference**, **roundoff_floor** — the reference run (accuracy by step
#   halving) and the float64 round-off floor (the `full` run against the same run
#   in extended precision, `np.longdouble`).
#
# Every statement under "What the measurements show" is computed from the
# tables below by `reducedbasis_studies.scaling_findings`.

# %% tags=["parameters"]
# Parameters (papermill replaces them). Keys left out take the defaults of
# reducedbasis_studies.scaling (ScalingSettings); by hand this runs a quick case.
grid = {}
scaling = {"sizes": [2, 5, 10, 20], "repeats": 1, "slope_range": [40, 80], "ivp_full_span_max_sections": 10}
out_csv = "../results/manual/scaling.csv"
out_targets = "../results/manual/scaling_targets.csv"
out_fig = "../results/manual/scaling.png"

# %%
import time

import pandas as pd
from IPython.display import Markdown, display

from reducedbasis.io import write_csv
from reducedbasis.plotting import new_figure
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.figures import plot_scaling
from reducedbasis_studies.machine import with_machine
from reducedbasis_studies.scaling import evaluate_targets, scaling_study, slopes
from reducedbasis_studies.scaling_findings import (
    accuracy_findings,
    accuracy_table,
    breakdown_seconds,
    family_findings,
    frequency_table,
    reduced_findings,
    run_findings,
    small_size_findings,
    target_findings,
    target_scope,
    time_profiles,
    unreduced_findings,
    wall_time_label,
)
from reducedbasis_studies.settings import GridSettings
from reducedbasis_studies.settings.beyond import settings_from_config
from reducedbasis_studies.shown_figures import show_figure

pd.set_option("display.width", 200)
pd.set_option("display.max_columns", 20)

# %% [markdown]
# **The sweep**: every solver on every size (progress printed as it goes), then what the
# statements read: the slopes, the targets (written to `out_targets`), the
# reference accuracy and round-off floor, the crane family's frequencies, and
# one `full` and one `reduced_snapshots` run at the largest size under
# cProfile (with the step and m of the table).

# %%
config = {"grid": GridSettings.from_config(grid, "grid").to_config(), "scaling": scaling}
sizes, study_settings, slope_range = settings_from_config(config)
started = time.perf_counter()
table, details = scaling_study(sizes, study_settings, log=print)
elapsed = time.perf_counter() - started
write_csv(with_machine(table), out_csv)  # the machine beside its numbers
fitted = slopes(table, *slope_range)
targets = evaluate_targets(table, slope_range, study_settings.full_tol, study_settings.reduced_tol)
write_csv(with_machine(targets), out_targets)
accuracy = accuracy_table(details, study_settings.full_tol)
frequencies = frequency_table(sizes)
profiles = time_profiles(table, study_settings)
findings = (run_findings(table, details, study_settings, elapsed) + family_findings(frequencies)
            + [target_scope(table)] + target_findings(targets)
            + unreduced_findings(table, details, study_settings, profiles.full)
            + reduced_findings(table, details, study_settings) + small_size_findings(table)
            + accuracy_findings(accuracy, study_settings, frequencies))

# %% [markdown]
# ## What this notebook found
#
# Computed from the tables of this run (`reducedbasis_studies.scaling_findings`):
# the sweep and the crane family; the targets, how far inside (or outside) its
# threshold each measurement lies, speed-ups and errors read at the largest n;
# the unreduced solvers; the reduced solvers; the small sizes (cost per step,
# steps taken, the log-log slope of the fixed-step solvers); accuracy and
# round-off. What the solvers do is described after the figure.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## Wall time per simulated second against n

# %%
fig, ax = new_figure(7.6, 5.2)
plot_scaling(table, ax=ax, slopes=fitted)
ax.set_title(f"large cranes: {wall_time_label(study_settings.repeats)}, "
             f"slopes over n = {slope_range[0]}..{slope_range[1]}", fontsize=10)
show_figure(fig, out_fig)

# %% [markdown]
# **Reading the figure.** Slopes are fitted over the range named in the
# title. Where the cost per step is per-step overhead rather than work of size
# n (see the small sizes' statements), a fixed-step curve follows the number
# of steps, not n; the reduced online cost touches nothing of size n at any n.
# BDF's points above its full-span limit are extrapolations (open markers,
# dashed): the cost per step is measured, the number of steps is extrapolated
# from the fully measured sizes.
#
# **The unreduced solvers.** Per step, **full** does one banded Cholesky
# solve with the constant inactive block, two products with the constant K_c
# (plus the rank-one terms of the moving bars), one with M and a 6 × 6 solve
# on the active DOF; no factorisation belongs inside its step loop (checked
# on the profile below). **solve_ivp BDF**: BDF of order 3–5 is not A-stable,
# and an undamped truss has eigenvalues ±iω up to ω_max (below), so scipy's
# order and step control must keep ω_max h small; above
# `ivp_full_span_max_sections` it runs over a short span only and its cost is
# extrapolated (steps per simulated second from the fully measured sizes,
# cost per step measured). **Radau IIA** is L-stable; its Newton iterations
# use LU factorisations of a real and a complex 2n × 2n matrix, redone
# whenever the step size changes.
#
# **The reduced solvers.** In the time of **reduced_snapshots**, `segments`
# are the unreduced integrations that give the snapshots, `projection` the
# projection of the affine pieces once per window, `reduced_steps` the
# reduced integration, and `other` is `simulate_reduced`'s own work: the
# plain projection, snapshot selection and the reconstruction of u on the
# grid. Online, **reduced_global** does a few products of m × m matrices and
# m-vectors per step, nothing of size n; offline it pays for a training run,
# an SVD and the projection.
#
# **How the unresolved modes are handled.** The prescribed acceleration starts
# with a step at t = 0, which excites every mode, up to ω_max (see the crane
# family's frequencies below). Generalized-α with `rho_inf` < 1 damps the modes with ωh ≫ 1 by
# `rho_inf` per step (they carry tiny displacements, p_i/ω_i², but would ring for
# the whole run with the trapezoidal rule) while the resolved ones lose only
# O((ωh)³) per step. Radau damps them too (L-stable); BDF 3–5 cannot, which is
# why its step count grows with ω_max.

# %% [markdown]
# ## The tables
#
# The sweep (`out_csv`), the targets of issue 6 as measured (`out_targets`),
# the reference accuracy and round-off floor per size, the lowest and highest
# frequency per size (eigenvalues of `K(q(0)) x = ω² M x`, rad/s;
# `stiffness_ratio` is (ω_max/ω_1)²).

# %%
display(Markdown(table_preview(table.drop(columns="note"), out_csv, units={"wall_s": "s", "flops": "flops"})))
display(Markdown(table_preview(targets, out_targets)))
display(Markdown(table_preview(accuracy, None)))
Markdown(table_preview(frequencies, None))

# %% [markdown]
# ## Where the time goes (largest size)
#
# `full`: the top functions by own time; `reduced_snapshots` (timed run of
# the sweep): wall time by part (s); `reduced_snapshots`: the top functions
# by own time.

# %%
display(profiles.full.head(12))
display(breakdown_seconds(details[-1]["snapshot_breakdown"]).to_frame("s"))
profiles.snapshots.head(12)
