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
# n = 4N DOF, every bar `k_b = 1500 (N/2)^4` N/m (first frequency near 9 rad/s
# for every N, highest ~ N²), `alpha = (0.1, -0.1, 0, …)`: section 1 swings,
# the rest of the boom translates and whips. Every solver produces the tip
# displacement on the grid `t_j = 0.005 j` (0 to 2 s) and is compared with a
# reference run; `tip_err_rel` is max |tip − tip_ref| / max |tip_ref|.
#
# The solvers (all in `reducedbasis.scaling`, see its docstring):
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
# * **reduced_snapshots** — the paper's windowed snapshot method (T = 0.4 s,
#   Δt = 0.01 s), through `simulate_reduced` with a fixed-step generalized-α
#   segment integrator and a reduced integrator that projects the affine pieces
#   once per window; every cost included.
# * **reduced_global** — offline: a training run on another manoeuvre, its POD,
#   and the projected pieces (m × m matrices, m-vectors); online: O(m²) steps,
#   nothing of size n. **reduced_global_offline** is the offline cost.
# * **reference**, **roundoff_floor** — the reference run (accuracy by step
#   halving) and the float64 round-off floor (the `full` run against the same run
#   in extended precision, `np.longdouble`).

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

import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from reducedbasis.io import save_figure, write_csv
from reducedbasis.plotting import new_figure
from reducedbasis_studies.figures import plot_scaling
from reducedbasis_studies.scaling import (
    evaluate_targets, profile_run, scaling_study, settings_from_config, slopes,
)
from reducedbasis_studies.scaling_solvers import CraneCase, full_run, snapshot_run
from reducedbasis_studies.settings import GridSettings

pd.set_option("display.width", 200)
pd.set_option("display.max_columns", 20)

# %% [markdown]
# ## The sweep
#
# Every solver on every size (progress printed as it goes).

# %%
config = {"grid": GridSettings.from_config(grid, "grid").to_config(), "scaling": scaling}
sizes, study_settings, slope_range = settings_from_config(config)
started = time.perf_counter()
table, details = scaling_study(sizes, study_settings, log=print)
elapsed = time.perf_counter() - started
write_csv(table, out_csv)
print(f"sweep: {elapsed:.1f} s")
table.drop(columns="note")

# %% [markdown]
# ## Wall time per simulated second against n

# %%
fitted = slopes(table, *slope_range)
fig, ax = new_figure(7.6, 5.2)
plot_scaling(table, ax=ax, slopes=fitted)
ax.set_title(f"large cranes: medians of {study_settings.repeats} runs, slopes over n = {slope_range[0]}..{slope_range[1]}",
             fontsize=10)
save_figure(fig, out_fig)

# %% [markdown]
# ## Targets (issue 6), as measured

# %%
targets = evaluate_targets(table, slope_range, study_settings.full_tol, study_settings.reduced_tol)
write_csv(targets, out_targets)
targets

# %% [markdown]
# ## Reference accuracy and round-off floor, per size

# %%
accuracy = pd.DataFrame([{
    "N": d["N"], "n": 4 * d["N"], "reference_step": d["reference"]["step"],
    "extended_precision": d["reference"]["extended_precision"],
    "halving_difference": d["reference"]["halving_difference"],
    "estimated_error": d["reference"]["estimated_error"],
    "floor": d.get("floor", {}).get("total", np.nan),
    "floor_arithmetic_only": d.get("floor", {}).get("arithmetic", np.nan),
    "peak_tip_m": d["reference"]["peak_tip"], "peak_time_s": d["reference"]["peak_time"],
    "full_step": min(s for s, e in d["full_trials"].items() if e <= study_settings.full_tol)
                 if any(e <= study_settings.full_tol for e in d["full_trials"].values()) else np.nan,
    "m_snapshots": max(d["snapshot_trials"]), "m_global": max(d["global_trials"]),
} for d in details])
accuracy

# %% [markdown]
# ## Where the time goes (largest size)

# %%
largest = details[-1]
N_max = largest["N"]
case = CraneCase(N_max, study_settings)
row = table[(table.N == N_max) & (table.solver == "full")].iloc[0]
full_profile = profile_run(lambda: full_run(case, float(row.step_s)))
m_snap = int(table[(table.N == N_max) & (table.solver == "reduced_snapshots")].m.iloc[0])
snapshot_profile = profile_run(lambda: snapshot_run(case, m_snap, float(row.step_s)))
breakdown = pd.Series(largest["snapshot_breakdown"]).drop(["steps", "unreduced_steps"])
print(f"full, N = {N_max}: top functions by own time")
display(full_profile)
print(f"reduced_snapshots, N = {N_max}, m = {m_snap}: wall time by part (s)")
display(breakdown.to_frame("s"))
display(snapshot_profile)

# %% [markdown]
# ## What the measurements show (computed from the tables above)

# %%
n_max = int(table.n.max())
at = table[table.n == n_max].set_index("solver")
lines = [f"Sweep over N = {', '.join(str(d['N']) for d in details)} (n up to {n_max}) in {elapsed:.0f} s; "
         f"wall times are medians of {study_settings.repeats} runs."]
lines.append("")
lines.append("**Targets.**")
for t in targets.itertuples():
    if not np.isfinite(t.threshold):
        lines.append(f"- {t.target}: {t.measured:.3g} ({t.note}).")
        continue
    verdict = "met" if t.met else "**missed**"
    how = (f"{t.factor:.2f}x inside the threshold" if t.met else f"off by a factor {1 / t.factor:.2f}")
    lines.append(f"- {t.target}: {t.measured:.3g} against {t.threshold:g} -> {verdict} ({how})"
                 + (f"; {t.note}" if t.note else "") + ".")
lines.append("")
full = at.loc["full"]
lines.append(f"**full** at n = {n_max}: step {full.step_s:g} s ({int(full.steps)} steps), "
             f"{full.wall_per_step_s * 1e6:.0f} µs per step, {full.wall_s:.3f} s for the 2 s, tip error "
             f"{full.tip_err_rel:.1e}. Per step: one banded Cholesky solve of the constant inactive block, two "
             "products with the constant K_c (plus the rank-5 term), one with M and a 6 x 6 solve; the profile "
             "above shows the banded solve and the sparse products on top, no factorisation inside the loop.")
bdf = at.loc["full_solve_ivp"] if "full_solve_ivp" in at.index else None
glob_online = at.loc["reduced_global"].wall_s
if bdf is not None:
    measured = table[(table.solver == "full_solve_ivp") & ~table.extrapolated]
    rate = fit_rate = np.nan
    if len(measured) >= 2:
        last = measured.tail(2)
        fit_rate = np.log(last.steps.iloc[1] / last.steps.iloc[0]) / np.log(last.N.iloc[1] / last.N.iloc[0])
    lines.append("")
    lines.append(f"**solve_ivp BDF** needs {int(measured.steps.iloc[-1])} steps at N = {int(measured.N.iloc[-1])}"
                 f" (growing like N^{fit_rate:.2f} between the two largest fully measured sizes): BDF of order 3-5 "
                 "is not A-stable, and an undamped truss has eigenvalues ±iω up to ω_max ~ N²; scipy's order "
                 "and step control keeps ω_max h small. "
                 + (f"At n = {n_max} it was run over the first {study_settings.ivp_span:g} s only and its 2 s cost "
                    f"extrapolated: {bdf.wall_s:.3g} s ({bdf.wall_s / 3600:.2g} h; lower bound, one right-hand "
                    f"side per step: {largest['bdf_extrapolation']['lower_bound_s']:.3g} s, "
                    f"{largest['bdf_extrapolation']['lower_bound_s'] / glob_online:.2g}x the reduced_global "
                    "online time)." if bool(bdf.extrapolated) else f"At n = {n_max}: {bdf.wall_s:.3g} s."))
if "full_solve_ivp_radau" in at.index:
    radau = at.loc["full_solve_ivp_radau"]
    lines.append(f"Radau IIA (L-stable) with the same mass-matrix trick needs only {int(radau.steps)} steps at "
                 f"n = {n_max}: {radau.wall_s:.3g} s, {radau.wall_s / full.wall_s:.1f}x the cost of full "
                 "(its LU factorisations of the 2n x 2n real and complex Newton matrices dominate).")
snap = at.loc["reduced_snapshots"]
bound = study_settings.T / (max(int(snap.m) - 1, 1) * study_settings.dt)
parts = pd.Series(largest["snapshot_breakdown"]).drop(["steps", "unreduced_steps"])
share = (parts / parts.sum() * 100).round(0).astype(int)
lines.append("")
lines.append(f"**reduced_snapshots** at n = {n_max}: m = {int(snap.m)}, tip error {snap.tip_err_rel:.1e}, "
             f"{snap.wall_s:.3f} s, {full.wall_s / snap.wall_s:.2g}x faster than full; the bound "
             f"T/((m-1)Δt) = {bound:.1f} counts only the unreduced segments. Of its time: "
             + ", ".join(f"{name} {value}%" for name, value in share.items())
             + f" (segments: {int(snap.unreduced_steps)} unreduced steps; 'other' is simulate_reduced's own work: "
             "the plain projection, snapshot selection, reconstruction of u on the grid).")
glob = at.loc["reduced_global"]
off = at.loc["reduced_global_offline"]
gain = full.wall_s - glob.wall_s
lines.append("")
lines.append(f"**reduced_global** at n = {n_max}: m = {int(glob.m)}, tip error {glob.tip_err_rel:.1e} (trained at "
             f"{study_settings.training_scale:g} x the amplitudes), online {glob.wall_s * 1e3:.1f} ms "
             f"({glob.wall_per_step_s * 1e6:.0f} µs per step, the same at every n: Python overhead of a few small "
             f"matrix products per step), {full.wall_s / glob.wall_s:.3g}x faster than full. Offline "
             f"{off.wall_s:.3f} s (training run, SVD, projection): repaid after "
             f"{off.wall_s / gain:.1f} online runs." if gain > 0 else "")
worst_ref = accuracy.estimated_error.max()
lines.append("")
floors = accuracy.dropna(subset=["floor"])
if len(floors):
    big = floors.iloc[-1]
    lines.append(f"**Accuracy.** Reference: estimated tip error (step halving) at most {worst_ref:.1e}"
                 + (f"; integrated in extended precision for N = {', '.join(str(int(x)) for x in accuracy[accuracy.extended_precision].N)}"
                    if accuracy.extended_precision.any() else "")
                 + f". The float64 round-off floor grows steeply with N: "
                 + ", ".join(f"{f:.1g} (N = {int(n)})" for n, f in zip(floors.N, floors.floor))
                 + f". At N = {int(big.N)} the arithmetic alone contributes {big.floor_arithmetic_only:.1g}: the floor is "
                 "the rounding of K, M and p to float64 (the stiffness ratio ω_max²/ω_1² grows like N⁴, ~6e12 at "
                 "N = 1000, and turns relative perturbations of 1e-16 of the entries into errors of the slow "
                 "response that grow with it), not the solver — every "
                 "float64 method shares it; the targets (1e-3, 1e-2) sit above it.")
Markdown("\n".join(lines))

# %% [markdown]
# **Reading the figure.** Slopes are fitted over the range named in the
# legend's title. Below n ≈ 100 every fixed-step solver is dominated by the
# per-step Python overhead (tens of µs), so the curves are flat there; the
# reduced online cost stays flat for all n because nothing of size n is touched
# online. BDF's points above its full-span limit are extrapolations (open
# markers, dashed): the cost per step is measured, the number of steps is
# extrapolated from the fully measured sizes.
#
# **How the unresolved modes are handled.** The prescribed acceleration starts
# with a step at t = 0, which excites every mode, up to ω_max ~ 10⁷ rad/s at
# N = 1000. Generalized-α with `rho_inf` < 1 damps the modes with ωh ≫ 1 by
# `rho_inf` per step (they carry tiny displacements, p_i/ω_i², but would ring for
# the whole run with the trapezoidal rule) while the resolved ones lose only
# O((ωh)³) per step; with ρ∞ = 0.8 the tip error at a given step is within a few
# per cent of ρ∞ = 1. Radau damps them too (L-stable); BDF 3–5 cannot, which is
# why it crawls.
