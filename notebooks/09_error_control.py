# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Error-controlled basis updates on held-out systems
#
# A user asks for an output error, `err_max ≤ target`; the controller
# (`reducedbasis.controlled.simulate_controlled`) carries an upper bound of the
# energy norm of the error along the run (`reducedbasis.error_estimate`,
# derivation in `docs/methods.md`, "Error bound") and rebuilds the basis when
# the bound would leave its budget, never sooner than `t_min` after the last
# update; with a growing basis, from the first update that came within
# `t_grow` of the last one, every basis has `m_max = min(n, 2m)` vectors, and a
# window whose bound passes the target before `t_min` is cut back to its
# first step and grows from there.
#
# The systems here are the held-out set of `reducedbasis_studies.error_control`:
# written down before the controller first ran, and never used to choose a
# setting (those were chosen on the paper's two studies). Each case is compared
# with the fixed schedules of the same driver at every T of `periods` and every
# size from m to `m_max`: the cheapest one that meets the same target.
#
# Outputs: `results/tables/error_control.csv` (one row per case),
# `results/tables/error_control_scores.csv` (the scores below) and
# `results/figures/error_control.png`.

# %% tags=["parameters"]
# Parameters (papermill replaces them). An empty section takes the defaults of
# reducedbasis_studies.error_control.ErrorControlSettings; `parts` are the
# tables of the systems, one each (rule error_control_system; run by hand:
# python workflow/scripts/error_control_system.py SYSTEM SETTINGS_JSON OUT_CSV).
error_control = {}
parts = ["../results/manual/error_control/chain7_graded_masses.csv"]
table = "../results/manual/error_control.csv"
scores_table = "../results/manual/error_control_scores.csv"
figure = "../results/manual/error_control.png"

# %%
import pandas as pd
from IPython.display import Markdown, display

from reducedbasis.io import write_csv
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.error_control import COLUMNS, ErrorControlSettings, score_table, statements
from reducedbasis_studies.figures import plot_error_control
from reducedbasis_studies.findings import Finding
from reducedbasis_studies.shown_figures import show_figure

settings = ErrorControlSettings.from_config(error_control, "error_control")
cases = pd.concat([pd.read_csv(path) for path in parts], ignore_index=True)[COLUMNS]
write_csv(cases, table)
scores = score_table(cases)
write_csv(scores, scores_table)
display(Markdown(f"{len(cases)} cases: systems {', '.join(settings.systems)}; rule `{settings.rule}`, "
                 f"t_min = {settings.t_min} s, t_grow = {settings.effective_t_grow} s, t_shrink = "
                 f"{'never' if settings.t_shrink is None else f'{settings.t_shrink} s'}; restarts "
                 f"`{settings.restart}`; targets "
                 f"{list(settings.targets)} of the output's peak."))

# %% [markdown]
# ## What this notebook found
#
# The scores of the issue, from the score table (at the end): the share of
# cases whose achieved error meets the target (all cases, and those some
# fixed schedule of sizes m … m_max meets), and, where both meet it, the
# share within 1.2× the cheapest fixed schedule's flops. The flops of both
# include the bound's own work (`estimate_flops`, the residual and its
# quasi-static part at every sample, from quantities projected once per
# window where the estimator is `projected`): a fixed schedule without a
# bound would not know whether it met the target. The `_plain` scores compare with the
# fixed schedules' flops without that work, what a schedule costs when its
# error is known from elsewhere.

# %%
Markdown(findings_table([Finding("error control", line.removeprefix("- ")) for line in statements(cases, scores)]))

# %% [markdown]
# ## Achieved error against the requested one
#
# One panel per system: each line a (method, m, basis) case; on or below the
# dashed line the target is met. Open markers: the size kept; filled: the
# basis allowed to grow.

# %%
show_figure(plot_error_control(cases, settings.targets), figure)

# %% [markdown]
# ## The score table (`scores_table`) and the cases (`table`)

# %%
display(Markdown(table_preview(scores, scores_table)))
Markdown(table_preview(cases, table, units={"flops": "flops", "estimate_flops": "flops", "cheapest_fixed_T": "s"}))
