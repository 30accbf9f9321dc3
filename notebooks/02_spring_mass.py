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
from reducedbasis_studies.runs import error_summary, tidy_frame
from reducedbasis_studies.settings import GridSettings, SpringMassSettings
from reducedbasis_studies.spring_mass import spring_mass_study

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
# The paper's figures compare path derivatives and the suggested method only.
plotted = [name for name in ("path_derivatives", "snapshots") if name in settings.methods] or list(settings.methods)
update_times = [w.t0 for w in result.runs[0][1].windows[1:]]
for size, path in zip(settings.m, figs):
    fig, ax = new_figure()
    rows = frame[(frame.method == "full") | (frame.m == size)]
    plot_methods(rows, ax=ax, methods=["full", *plotted])
    mark_updates(ax, update_times)
    ax.set(xlabel="time (seconds)", ylabel="norm of displacement n-tuple", xlim=(0, float(time_grid.times[-1])),
           title=f"m = {size}")
    save_figure(fig, path)

# %% [markdown]
# ## What the runs show (computed from the table above)

# %%
restart = errors[errors.source == "restart"]
reference = errors[(errors.method == "snapshots") & (errors.source == "reference")].sort_values("m")


def comparison(errors, first, second):
    lines = []
    for size in settings.m:
        a = errors[(errors.method == first) & (errors.m == size)].iloc[0]
        b = errors[(errors.method == second) & (errors.m == size)].iloc[0]
        verdict = {(True, True): "better", (False, False): "worse"}.get(
            (b.err_max < a.err_max, b.err_rms < a.err_rms), "mixed (better by one measure only)")
        lines.append(f"- m = {size}: {second} err_max {b.err_max:.4f} vs {a.err_max:.4f}, "
                     f"err_rms {b.err_rms:.4f} vs {a.err_rms:.4f} -> **{verdict}**")
    return lines

def monotone(values):
    return bool((values.diff().dropna() < 0).all())


peak_full = frame[frame.method == "full"].norm_u.max()
text = [f"Actual: max ‖u‖ = {peak_full:.3f}.", ""]
for method in settings.methods:
    e = restart[restart.method == method].sort_values("m")
    peaks = [frame[(frame.method == method) & (frame.m == size)].norm_u.max() for size in e.m]
    text.append(f"- **{method}**: err_max over m = {list(e.m)}: "
                + ", ".join(f"{value:.3f}" for value in e.err_max)
                + (" — falls monotonically with m" if monotone(e.err_max) else " — does **not** fall monotonically with m")
                + "; max ‖u‖ " + ", ".join(f"{value:.3f}" for value in peaks) + ".")
best = restart.loc[restart.groupby("m").err_max.idxmin()]
text.append("")
text.append("Most accurate method by err_max at each m: "
            + ", ".join(f"m = {row.m}: {row.method} ({row.err_max:.3f})" for row in best.itertuples()) + ".")
if {"path_derivatives", "snapshots"} <= set(settings.methods):
    text.append("")
    text.append("Suggested method (snapshots) against path derivatives, same m:")
    text += comparison(restart, "path_derivatives", "snapshots")
if len(reference):
    text.append("")
    text.append("Snapshots read from the unreduced trajectory (`reference`) instead of restarted at the reduced "
                "state: err_max " + ", ".join(f"{value:.3f}" for value in reference.err_max)
                + (" — falls monotonically with m." if monotone(reference.err_max) else " — not monotone in m."))
Markdown("\n".join(text))

# %% [markdown]
# **Against the paper.** The paper reports that the reduced curves converge to
# the actual one as m grows and that the suggested method is "only marginally
# better in most cases". The lists above are what this run measured. Where they
# show an error that does not fall with m, or the suggested method worse than
# path derivatives, this run disagrees with the paper's reading of its figures.
# It is not an integration artefact: every reduced solution is propagated
# exactly for its basis (m = n reproduces the actual solution to round-off, see
# the tests). The reduced ‖u‖ can exceed the actual maximum: each projection of
# the state onto a new basis leaves the energy unchanged or lower, but it can
# move energy into the soft, low-frequency modes, whose displacement per unit
# energy is largest. Snapshots taken from the unreduced trajectory
# (`reference`) hold the true state in every window; the paper's figures may
# correspond to that variant more closely, since the paper does not say which
# state its snapshots restart from.
