# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # A structure from files: every basis method on it
#
# The structure configured as `models.<name>`: its mass and stiffness matrices,
# load vectors with their time functions and initial state, read from the files
# the configuration names (checked before any job ran: shapes, symmetry,
# M positive definite, K positive semi-definite, finite values). On it, every
# basis method of the paper's comparison (path derivatives, snapshots, Ritz,
# modal, Guyan, and POD as an a-posteriori best case) at every basis size `m`,
# rebuilt every `T` seconds, under the readings of the readings study (path
# derivatives and snapshots under all four, the others under `(reduced, restart)`).
# The errors are measured on the configured output: one DOF's displacement,
# the norm over a set of DOFs, or `c^T u`.
#
# Outputs: `out_csv` (columns `method, m, start, source, t, output`, the
# standard Galerkin form), `fig_output` (the output of every method at the
# largest `m`) and `fig_cost` (err_max against operations, both forms, read from
# the timed runs `runs` of the `summary_runs` rule and their controlled twins
# `twins` of the `summary_twins` rule, whose rows are also in `summary.csv`).

# %% tags=["parameters"]
# Parameters (papermill replaces them). By hand: name a model and give its
# section as in config/examples/cantilever.yaml (paths relative to the directory
# the notebook runs in).
name = "cantilever"
grid = {}
model = {
    "mass": "../config/examples/cantilever/mass.mtx",
    "stiffness": "../config/examples/cantilever/stiffness.mtx",
    "u0": "../config/examples/cantilever/u0.npy",
    "output": {"dofs": [14]},
    "m": [2, 4, 6],
    "T": 0.4,
    "dt": 0.01,
}
runs = "../results/tables/summary_runs_cantilever.csv"
twins = "../results/tables/summary_twins_cantilever.csv"
out_csv = "../results/manual/cantilever.csv"
fig_output = "../results/manual/model_cantilever_output.png"
fig_cost = "../results/manual/model_cantilever_error_vs_cost.png"

# %%
from IPython.display import Markdown, display

from reducedbasis.io import write_csv
from reducedbasis.plotting import mark_updates, new_figure, plot_methods
from reducedbasis_studies.display import findings_table, markdown_table, table_preview
from reducedbasis_studies.figures import plot_error_vs_cost
from reducedbasis_studies.readings import PRACTICAL_READING, reading_frame
from reducedbasis_studies.runs import OUTPUT_COLUMN, error_summary, tidy_frame, update_times
from reducedbasis_studies.shown_figures import show_figure
from reducedbasis_studies.summary import CONTROLLED_SUFFIX, bounded
from reducedbasis_studies.summary_findings import (
    data_agreement,
    read_summary,
    table_findings,
    twin_interval_statement,
)
from reducedbasis_studies.user_models import lowest_frequencies, model_grid, model_settings, model_setup, model_study

settings = model_settings(name, model)
setup = model_setup(name, settings)
time_grid = model_grid(settings, grid)
system = setup.system
omega = lowest_frequencies(system)
Markdown(
    f"**{name}**: n = {system.n} DOF, {'sparse' if system.sparse else 'dense'} matrices"
    f"{f' ({system.mass.nnz} and {system.stiffness_at(0.0).nnz} stored entries)' if system.sparse else ''}, "
    f"{'damped' if system.damped else 'undamped'}, {len(settings.loads)} load term(s), "
    f"run over {time_grid.times[-1]:g} s in steps of {time_grid.step:g} s; "
    f"lowest natural frequencies ω = " + ", ".join(f"{w:.4g}" for w in omega) + " rad/s."
)

# %% [markdown]
# **The runs** (standard form): every method, m and reading, into the data file `out_csv`.

# %%
result, failures = model_study(setup, settings, time_grid)
frame = tidy_frame(result, {OUTPUT_COLUMN: setup.quantity})
write_csv(frame, out_csv)
Markdown("Every run reached the end of the grid." if not failures else
         "Runs that did not reach the end of the grid (left out of the data file):\n\n" + "\n".join(
             f"- {spec.method}, m = {spec.m}, ({spec.start}, {spec.source}): {reason}" for spec, reason in failures))

# %%
errors = error_summary(result, setup.quantity)
summary = read_summary([runs, twins])
# the timed rows' errors recomputed from the data file written above (a disagreement stops the notebook)
findings = data_agreement(summary, {name: frame}) + table_findings(summary, [name])

# %% [markdown]
# ## What this notebook found
#
# Whether the timed rows of the `summary_runs` rule agree with the data file
# written above, then the best and cheapest runs, snapshots against path
# derivatives, the two forms, the error-controlled twins and the wall times
# (`reducedbasis_studies.summary_findings`). The tables are at the end.

# %%
display(Markdown(twin_interval_statement(summary, time_grid.step)))
Markdown(findings_table(findings))

# %% [markdown]
# ## The output at the largest basis size
#
# The unreduced run and every method at the largest `m`, reading `(reduced, restart)`
# (the one a user can run); dotted lines mark the basis updates.

# %%
largest = max(settings.m)
fig, ax = new_figure()
plot_methods(reading_frame(frame, PRACTICAL_READING, largest), y=OUTPUT_COLUMN, ax=ax)
mark_updates(ax, update_times(result))
ax.set(xlabel="t (s)", ylabel="output", title=f"{name}, m = {largest}")
show_figure(fig, fig_output)

# %% [markdown]
# ## Error against operations (timed runs, both forms)
#
# The rows the `summary_runs` rule timed alone on the machine. The figure
# shows the runs on a fixed schedule that stayed bounded (`status`
# `ok`); the runs that did not, and why, are listed under it (`unstable`: the
# output exceeds 10 times the unreduced peak; `failed`, `rank_deficient`: the
# run stopped).

# %%
shown = bounded(summary)
shown = shown[~shown.method.str.endswith(CONTROLLED_SUFFIX)]
fig, ax = new_figure(width=9.0, height=6.2)
plot_error_vs_cost(shown, ax, name)
ax.legend(fontsize=7, loc="best")
show_figure(fig, fig_cost)
Markdown(markdown_table(summary[summary.status != "ok"][["method", "form", "m", "start", "source", "status",
                                                         "err_max", "detail"]], digits=3))

# %% [markdown]
# ## The error table (the standard form's runs of the data file)

# %%
Markdown(table_preview(errors[["method", "m", "start", "source", "err_max", "err_rms", "traj_err_rel",
                               "basis_flops", "solve_flops"]], None,
                       units={"basis_flops": "flops", "solve_flops": "flops"}))
