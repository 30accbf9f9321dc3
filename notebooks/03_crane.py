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
# (`shared/design/crane-model.md`), since the paper gives no geometry or values.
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
# Outputs: `out_csv` (`method, m, t, tip, tau_1, tau_2`), Figs. 11–14 (`figs`,
# one per `m`), the LAB forces, a drawing of the truss and a strip of deformed
# frames, and the tables of the jumps at updates, both forms, path derivatives
# against snapshots (accuracy and operation counts), the snapshot-tolerance
# sensitivity, the integration check and the exact-versus-linear comparison.

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's case); figs empty:
# one figure per basis size under ../results/manual/.
grid = {}
crane = {}
out_csv = "../results/manual/crane.csv"
out_errors = "../results/manual/crane_errors.csv"
out_jumps = "../results/manual/crane_jumps.csv"
out_forms = "../results/manual/crane_forms.csv"
out_cost = "../results/manual/crane_cost.csv"
out_tolerance = "../results/manual/crane_tolerance.csv"
out_integration = "../results/manual/crane_integration.csv"
out_exact = "../results/manual/crane_exact.csv"
figs = []
fig_lab_forces = "../results/manual/crane_lab_forces.png"
fig_truss = "../results/manual/crane_truss.png"
fig_frames = "../results/manual/crane_frames.png"
fig_jumps = "../results/manual/crane_jumps.png"

# %%
import numpy as np
import pandas as pd
from IPython.display import Markdown

from reducedbasis_studies.crane_figures import (
    draw_truss, plot_backtracking, plot_deformed_frames, plot_lab_forces, plot_tip,
)
from reducedbasis_studies.crane import (
    SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL, crane_study,
)
from reducedbasis_studies.crane_checks import (
    exact_vs_linear, integration_check, snapshot_tolerance_table,
)
from reducedbasis.io import save_figure, write_csv
from reducedbasis_studies.settings import CraneSettings, GridSettings

pd.set_option("display.precision", 4)
pd.set_option("display.width", 200)

# %%
settings = CraneSettings.from_config(crane, "crane")
time_grid = GridSettings.from_config(grid, "grid").grid
figs = figs or [f"../results/manual/fig{size + 7:02d}_crane_m{size}.png" for size in settings.m]
if len(figs) != len(settings.m):
    raise ValueError(f"figs must name one figure per basis size m = {settings.m}, got {len(figs)}")
# Every run of the study: the data file's, path derivatives and both forms for the
# comparison, restart and reference snapshots with each backtrack time for the jumps.
study = crane_study(settings, time_grid, sources=["restart", "reference"])
frame = study.frame()
errors = study.errors()
write_csv(frame, out_csv)
write_csv(errors, out_errors)
errors[["method", "form", "source", "b", "m", "err_max", "err_rms", "traj_err_rel", "tau_err_max", "wall_s"]]

# %% [markdown]
# ## Tip displacement: actual against the reduced system (Figs. 11–14)
#
# As in the paper: the unreduced solution solid, the reduced system `+`
# (the methods of `methods`, restart snapshots, standard form, no backtracking).
# Dotted vertical lines mark the basis updates (every `T`).

# %%
data_run = study.run(settings.methods[0], settings.m[0])
update_times = [window.t0 for window in data_run.windows[1:]]
for size, path in zip(settings.m, figs):
    ax = plot_tip(frame, size, methods=settings.methods, update_times=update_times)
    save_figure(ax.figure, path)

# %% [markdown]
# ## LAB forces (the inverse-dynamics output)
#
# $\tau_k = k_b g_{\mathrm{LAB}\,k}^T u$ of the unreduced deflection and of the
# reconstructed deflection of the smallest and largest basis.

# %%
lab_sizes = sorted({min(settings.m), max(settings.m)})
axes = plot_lab_forces(frame, lab_sizes, method=settings.methods[0], update_times=update_times)
save_figure(axes[0].figure, fig_lab_forces)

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
save_figure(ax.figure, fig_truss)
frame_times = [0.25 * k for k in range(1, 9) if 0.25 * k <= time_grid.times[-1] + 1e-12]
indices = [int(round(t / time_grid.step)) for t in frame_times]
axes = plot_deformed_frames(study.crane, frame_times, study.full.u[:, indices], scale=3.0)
save_figure(axes[0].figure, fig_frames)

# %% [markdown]
# ## Jumps at basis updates
#
# The jump at an update is the new window's value at the update time minus the
# previous window's (`outputs.md`). `tau_k` is the constitutive force of the
# deflection, `tau_k_upper` the force of the upper partition,
# $(G R)^T \tau = -R^T M (\ddot u + \ddot x_r)$, with each window's own reduced
# acceleration $Q \ddot c$. With `restart` snapshots the current state is the
# first candidate, so the displacement (and with it the constitutive force) is
# continuous by construction; with `reference` snapshots (taken from the
# unreduced trajectory) it is not. Backtracking `b` builds each new basis from
# the state at $t_0 - b$ and starts the new window there.

# %%
jumps = study.jumps()
write_csv(jumps, out_jumps)
force_columns = [c for c in jumps.columns if c.startswith("jump_tau")]
largest = (jumps.assign(**{c: jumps[c].abs() for c in jumps.columns if c.startswith("jump_")})
           .groupby(["method", "form", "source", "b", "m"], sort=False)
           [["jump_tip", "jump_norm_u", "jump_norm_v", "jump_norm_a", *force_columns]].max()
           .reset_index())
snapshot_jumps = largest[(largest.method == "snapshots") & (largest.form == "standard")]
snapshot_jumps

# %%
size = min(settings.m)
tip_full = study.crane.tip_displacement(study.full.u)
tips = {f"reference, b = {b:g} s": study.crane.tip_displacement(study.run("snapshots", size, source="reference", backtrack=b).u)
        for b in settings.backtracks}
tips["restart, b = 0 s"] = study.crane.tip_displacement(study.run("snapshots", size).u)
axes = plot_backtracking(time_grid.times, tip_full, tips, update_times)
axes[0].figure.suptitle(f"snapshots, m = {size}: the tip near each update")
save_figure(axes[0].figure, fig_jumps)

# %% [markdown]
# ## Both Galerkin forms
#
# Standard (Eq. 5) against mass-normalised (Eq. 24): tip error `err_max` (m)
# and whole-vector error `traj_err_rel`, restart, no backtracking.

# %%
forms = study.forms()
write_csv(forms, out_forms)
forms

# %% [markdown]
# ## Path derivatives against snapshots: accuracy and operation counts
#
# `basis_flops`, `solve_flops`: the package's flop model (linear algebra:
# products with $K(t)$ and $M$, solves, Gram–Schmidt, projections; a snapshot
# segment's adaptive steps count their right-hand sides). `*_eval_flops`: the
# crane's own evaluations, which the package does not count — assembling
# $K(q(t))$ and $p(t)$ at every right-hand side, and the Taylor series of the
# rigid nodes and of $K$ from which path derivatives take $K^{(i)}$, $p^{(j)}$
# (model in `reducedbasis.crane_study`: each real operation one flop, the
# series to the highest order needed at each update time). `basis_K_evals`:
# assemblies of $K$ by the basis (snapshot segments); `basis_derivatives`:
# $K^{(i)}$, $p^{(j)}$ taken; `max_derivative_order`: the highest order needed.

# %%
costs = study.costs()
write_csv(costs, out_cost)
costs[["method", "m", "err_max", "traj_err_rel", "basis_flops", "basis_eval_flops", "basis_total_flops",
       "solve_total_flops", "total_flops", "full_total_flops", "basis_K_evals", "basis_derivatives",
       "max_derivative_order", "wall_s", "wall_s_full"]]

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
tolerance = snapshot_tolerance_table(study, sizes=settings.tolerance.m, spacings=settings.tolerance.dt,
                                     atol_relatives=settings.tolerance.atol_relative)
write_csv(tolerance, out_tolerance)
tolerance

# %% [markdown]
# ## How much of the result is the integrator's
#
# The data runs again at a looser and a tighter reduced-integration rtol;
# `tip_change_max` against the tightest.

# %%
integration = integration_check(study, rtols=[10 * settings.rtol, settings.rtol / 10])
write_csv(integration, out_integration)
integration

# %% [markdown]
# ## What the linearisation costs
#
# The geometrically exact crane (absolute coordinates, bar forces
# $k_b(\ell_b(x) - L_b)$, LAB rest lengths following the rigid motion) against
# the linear model, for the paper's amplitudes scaled by `factor`.

# %%
exact = exact_vs_linear(settings.n_sections, factors=(1.0, 0.5, 0.25), grid=time_grid)
write_csv(exact, out_exact)
exact


# %% [markdown]
# ## What the runs show (computed from the tables above)

# %%
def fmt(values, spec=".3g"):
    return ", ".join(f"{value:{spec}}" for value in values)


def monotone(values):
    return bool((np.diff(np.asarray(values)) < 0).all())


full_tip = frame[frame.method == "full"]
peak = full_tip.loc[full_tip.tip.idxmax()]
tau_names = [c for c in frame.columns if c.startswith("tau_")]
tau_peaks = [full_tip[name].abs().max() for name in tau_names]
text = [f"**Unreduced run.** Tip peak {peak.tip:.4f} m at t = {peak.t:.3f} s; "
        + ", ".join(f"max |{name}| = {value:.2f} N" for name, value in zip(tau_names, tau_peaks))
        + f"; τ(0) = {fmt([full_tip[name].iloc[0] for name in tau_names], '.1g')} N.", ""]

data = errors[(errors.form == "standard") & (errors.source == "restart") & (errors.b == 0)]
for method in settings.methods:
    rows = data[data.method == method].sort_values("m")
    text.append(f"- **{method}**, m = {list(rows.m)}: tip err_max {fmt(rows.err_max)} m "
                f"({fmt(100 * rows.err_max / peak.tip, '.2g')} % of the tip peak)"
                + (" — falls monotonically with m" if monotone(rows.err_max) else " — **not** monotone in m")
                + f"; LAB-force error {fmt(rows.tau_err_max)} N; whole-vector error {fmt(rows.traj_err_rel)}.")

# Jumps.
snap = largest[(largest.method == "snapshots") & (largest.form == "standard")]
def jump_line(source, b):
    rows = snap[(snap.source == source) & (snap.b == b)]
    if rows.empty:
        return None
    upper = rows[[c for c in rows.columns if c.endswith("_upper")]].max(axis=1)
    return (f"  - {source}, b = {b:g} s: largest |jump| of the tip {rows.jump_tip.max():.2g} m, "
            f"‖u̇‖ {rows.jump_norm_v.max():.2g} m/s, upper-partition LAB force {upper.max():.2g} N "
            f"(per m = {list(rows.m)}: tip {fmt(rows.jump_tip, '.2g')}; ‖u̇‖ {fmt(rows.jump_norm_v, '.2g')})")
text += ["", "**Jumps at the updates** (largest over the updates, snapshots, standard form):"]
text += [line for source in ("restart", "reference") for b in settings.backtracks if (line := jump_line(source, b))]
restart0 = snap[(snap.source == "restart") & (snap.b == 0)]
if len(restart0):
    text.append(f"  - Restart, b = 0: the displacement is continuous to round-off (largest ‖u‖ jump "
                f"{restart0.jump_norm_u.max():.1g} m) and so is the constitutive force; the velocity jumps "
                f"only slightly ({restart0.jump_norm_v.max():.2g} m/s at most — the snapshots a few dt apart "
                f"hold the velocity too); the acceleration, and the LAB forces of the upper partition that "
                f"depend on it, jump by up to {restart0.jump_norm_a.max():.2g} m/s² and "
                f"{restart0[[c for c in restart0.columns if c.endswith('_upper')]].max().max():.2g} N.")
for source in ("restart", "reference"):
    base = snap[(snap.source == source) & (snap.b == 0)].set_index("m")
    base_err = errors[(errors.method == "snapshots") & (errors.form == "standard") & (errors.source == source)]
    for b in [b for b in settings.backtracks if b > 0]:
        other = snap[(snap.source == source) & (snap.b == b)].set_index("m")
        if base.empty or other.empty:
            continue
        key = "jump_norm_v" if source == "restart" else "jump_tip"
        better = int((other[key] < base[key]).sum())
        err0 = base_err[base_err.b == 0].set_index("m").err_max
        errb = base_err[base_err.b == b].set_index("m").err_max
        text.append(f"  - Backtracking b = {b:g} s with {source} snapshots: the largest {key.replace('jump_', '')} "
                    f"jump is smaller for {better} of {len(other)} sizes "
                    f"({fmt(base[key], '.2g')} → {fmt(other[key], '.2g')}); tip err_max "
                    f"{fmt(err0, '.3g')} → {fmt(errb, '.3g')} m"
                    + (" (with restart snapshots backtracking *creates* displacement jumps, up to "
                       f"{other.jump_tip.max():.2g} m)" if source == "restart" else "") + ".")

# Forms.
text += ["", "**Galerkin forms** (tip err_max, standard → mass-normalised):"]
for method in settings.compared:
    rows = forms[forms.method == method]
    if "err_max_mass_normalized" in rows and "err_max_standard" in rows:
        wins = int((rows.err_max_mass_normalized < rows.err_max_standard).sum())
        text.append(f"- {method}: " + "; ".join(
            f"m = {r.m}: {r.err_max_standard:.3g} → {r.err_max_mass_normalized:.3g}" for r in rows.itertuples())
            + f" — the mass-normalised form is better for {wins} of {len(rows)} sizes.")

# Cost.
if {"path_derivatives", "snapshots"} <= set(costs.method):
    pd_rows = costs[costs.method == "path_derivatives"].set_index("m")
    sn_rows = costs[costs.method == "snapshots"].set_index("m")
    common = [size for size in pd_rows.index if size in sn_rows.index]
    ratio = sn_rows.loc[common, "basis_total_flops"] / pd_rows.loc[common, "basis_total_flops"]
    total_ratio = sn_rows.loc[common, "total_flops"] / pd_rows.loc[common, "total_flops"]
    text += ["", "**Path derivatives against snapshots** (same m = " + str(common) + "):",
             f"- Basis cost, linear algebra plus the crane's evaluations: path derivatives "
             f"{fmt(pd_rows.loc[common, 'basis_total_flops'], '.3g')} flops, snapshots "
             f"{fmt(sn_rows.loc[common, 'basis_total_flops'], '.3g')} — snapshots cost {fmt(ratio, '.2g')} times more. "
             f"Of the path-derivative basis, {fmt(100 * pd_rows.loc[common, 'basis_eval_flops'] / pd_rows.loc[common, 'basis_total_flops'], '.2g')} % "
             f"is the derivatives of K and p (Taylor series to order {list(pd_rows.loc[common, 'max_derivative_order'])}); "
             f"the snapshot segments assemble K {list(sn_rows.loc[common, 'basis_K_evals'])} times.",
             f"- The reduced solve dominates both ({fmt(pd_rows.loc[common, 'solve_total_flops'], '.3g')} and "
             f"{fmt(sn_rows.loc[common, 'solve_total_flops'], '.3g')} flops): total cost ratio snapshots/path derivatives "
             f"{fmt(total_ratio, '.3g')}. The unreduced run costs {costs.full_total_flops.iloc[0]:.3g} flops"
             + (f": for n = {study.crane.n} every reduced run is *more* expensive than the unreduced one (each "
                "right-hand side assembles the full K(t) and projects it, and each window restarts the integrator)."
                if (costs.total_flops > costs.full_total_flops).all() else "."),
             f"- Accuracy (tip err_max): path derivatives {fmt(pd_rows.loc[common, 'err_max'])} m, "
             f"snapshots {fmt(sn_rows.loc[common, 'err_max'])} m; snapshots more accurate for "
             f"{int((sn_rows.loc[common, 'err_max'] < pd_rows.loc[common, 'err_max']).sum())} of {len(common)} sizes."]

# Tolerance sensitivity.
text += ["", f"**Snapshot tolerance** (rtol {SNAPSHOT_RTOL:g}; the study uses atol_relative {SNAPSHOT_ATOL_RELATIVE:g}):"]
for (spacing, size), rows in tolerance.groupby(["dt", "m"]):
    rows = rows.sort_values("atol_relative", ascending=False)
    text.append(f"- dt = {spacing:g} s, m = {size}: tip moves by " + ", ".join(
        f"{r.shift_max:.2g} m at atol_relative {r.atol_relative:g} (window-0 atol {r.atol_window0:.1g} m)"
        for r in rows.itertuples())
        + f"; smallest residual ratio of a kept snapshot {rows.min_kept_ratio.min():.2g}.")

# Integration.
worst = integration.groupby("rtol").tip_change_max.max()
text += ["", "**Integration** (largest tip change over the data runs against the tightest rtol): "
         + ", ".join(f"rtol {r:g}: {v:.2g} m" for r, v in worst.items())
         + f". The study's rtol {settings.rtol:g} keeps the integrator's share "
         + ("below" if worst.get(settings.rtol, np.inf) < 1e-7 else "**above**") + " 1e-7 m."]

# Exact against linear.
paper = exact[exact.factor == 1.0].iloc[0]
text += ["", f"**Linearisation** (paper amplitudes): the exact tip differs from the linear one by "
         f"{100 * paper.tip_diff_relative:.2f} % of the tip peak, the whole deflection vector by "
         f"{100 * paper.vector_diff_relative:.2f} % of its largest norm, the LAB forces by "
         f"{100 * paper.tau_diff_relative:.2f} %; halving the amplitudes divides the vector difference by "
         + fmt(exact.halving_ratio.dropna(), '.3g') + "."]
Markdown("\n".join(text))

# %% [markdown]
# ## Against `crane-model.md` and the paper (computed)

# %%
lines = []
def compare(name, ours, expected, tolerance):
    verdict = "agrees" if abs(ours - expected) <= tolerance else "**differs**"
    lines.append(f"- {name}: ours {ours:.4g}, crane-model.md {expected:g} — {verdict}.")

if settings.n_sections == 2 and time_grid.times[-1] >= 2.0 - 1e-12:
    compare("tip peak (m)", peak.tip, 0.0868, 0.0005)
    compare("time of the tip peak (s)", peak.t, 1.14, 0.01)
    compare("max |tau_1| (N)", tau_peaks[0], 21.7, 0.1)
    compare("max |tau_2| (N)", tau_peaks[1], 7.5, 0.1)
    compare("exact vs linear, tip (% of peak)", 100 * paper.tip_diff_relative, 1.5, 0.1)
    compare("exact vs linear, whole vector (%)", 100 * paper.vector_diff_relative, 5.0, 0.5)
    ratios = exact.halving_ratio.dropna()
    compare("halving ratio of max ||u_exact - u_lin||", ratios.iloc[0], 4.0, 0.5)
# crane-model.md: changing the segments' absolute atol from 1e-20 to 1e-14 moves the m = 6, 7 tip
# by < 1e-7 at dt = 0.01 and by up to 3e-3 at dt = 0.005. Our tolerances are relative to each
# segment's largest |u|; take, per (dt, m), the one whose first-window absolute value is nearest 1e-14.
expected = {0.01: "< 1e-7", 0.005: "up to 3e-3"}
for spacing, rows in tolerance.groupby("dt"):
    if spacing not in expected or rows.atol_relative.nunique() < 2:
        continue
    shifts = []
    for size, group in rows.groupby("m"):
        nearest = group.loc[(np.log10(group.atol_window0) + 14).abs().idxmin()]
        shifts.append(f"m = {size}: {nearest.shift_max:.2g} m (atol_relative {nearest.atol_relative:g}, "
                      f"first window {nearest.atol_window0:.1g} m)")
    loosest = rows[rows.atol_relative == rows.atol_relative.max()]
    lines.append(f"- Snapshot atol at dt = {spacing:g} s, about 1e-14 m in the first window against the tightest "
                 f"({rows.atol_window0.min():.0e} m): " + "; ".join(shifts)
                 + f" (crane-model.md: {expected[spacing]}). At atol_relative {loosest.atol_relative.iloc[0]:g} "
                 f"the tip moves by up to {loosest.shift_max.max():.2g} m. Not quite crane-model.md's experiment: "
                 "our tolerance follows each segment's peak, so the later windows, whose |u| is a few hundred "
                 "times larger, get a correspondingly looser absolute tolerance.")
if (tolerance.atol_relative == 1e-8).any() and (tolerance.dt == 0.01).any():
    loose = tolerance[(tolerance.atol_relative == 1e-8) & (tolerance.dt == 0.01)].shift_max.max()
    lines.append(f"- crane-model.md's bound atol <= 1e-8 times the segment's largest |u| moves the tip by up to "
                 f"{loose:.2g} m at dt = 0.01: too loose for the first window, which starts from rest (its first "
                 f"snapshots are about 1/m² of the segment's peak); the study uses atol_relative "
                 f"{SNAPSHOT_ATOL_RELATIVE:g}.")
lines += [
    "- The paper: the tip peaks near 0.08 (ours above), accuracy improves with m (see the list above), "
    "and its Figs. 11–14 show small jumps at the updates. With restart snapshots — the setting of the data file "
    "— there are none in the displacement; they appear with snapshots taken from the unreduced trajectory "
    "(`reference`), as crane-model.md anticipates.",
]
if {"path_derivatives", "snapshots"} <= set(costs.method):
    cheaper = bool((ratio > 1).all())
    lines.append(
        "- The paper argues that path derivatives are expensive for the crane (derivatives of K(t)). With exact "
        "Taylor-series derivatives that is " + ("**not** what we measure: the path-derivative basis costs "
        f"{fmt(1 / ratio, '.2g')} of the snapshot basis (table above)" if cheaper else
        "what we measure for some sizes (table above)")
        + "; both bases cost little next to the reduced solve.")
Markdown("\n".join(lines))
