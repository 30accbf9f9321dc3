# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Which window-start reading the paper used
#
# The paper leaves open where a window's state comes from: "from the reduced
# basis simulation for t < t0, from the simulation of the unreduced equation
# set, or as initial conditions; ... only the simulation error in the interval
# t0 to t0 + T is considered". Two choices per window make four readings
# (`docs/methods.md`, "Readings"): `start`, the state the window's reduced
# solution starts from (`reduced`: carried over, the only choice in real use;
# `unreduced`: the unreduced solution there), and `source`, the state its basis
# is built from (`restart`: the carried state; `reference`: the unreduced one).
#
# Path derivatives and snapshots run at every basis size of both studies under
# all four readings (the crane also with its backtrack times). Each run is
# measured (`results/tables/readings.csv`), each reading is judged against the
# paper's own material — the printed y-axes of Figs. 4–8 for the chain, the
# text for the crane — and one reading is selected by the rule of
# `reducedbasis_studies.readings.select_paper_reading`. The verdicts table it
# writes is what the spring-mass and crane notebooks read to draw Figs. 4–8
# and 11–14 under the selected reading (`reading: paper` in their config
# sections).

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's case).
grid = {}
spring_mass = {}
crane = {}
out_csv = "../results/manual/readings.csv"
out_verdicts = "../results/manual/readings_verdicts.csv"
figs = ["../results/manual/readings_err_max_spring_mass.png", "../results/manual/readings_err_max_crane.png"]

# %%
import pandas as pd
from IPython.display import Markdown

from reducedbasis.io import write_csv
from reducedbasis.plotting import new_figure
from reducedbasis_studies.display import findings_table, table_preview
from reducedbasis_studies.figures import plot_readings
from reducedbasis_studies.readings import (
    PRINTED_AXES,
    mark_paper_reading,
    reading_study,
    reading_verdicts,
    readings_table,
    select_paper_reading,
)
from reducedbasis_studies.readings_findings import readings_findings
from reducedbasis_studies.settings import CraneSettings, GridSettings, SpringMassSettings
from reducedbasis_studies.setups import study_setup
from reducedbasis_studies.shown_figures import show_figure

time_grid = GridSettings.from_config(grid, "grid").grid
chain = SpringMassSettings.from_config(spring_mass, "spring_mass")
truss = CraneSettings.from_config(crane, "crane")

# %%
tables = []
for settings, axes, backtracks in [(chain, PRINTED_AXES, (0.0,)), (truss, None, truss.backtracks)]:
    setup = study_setup(settings)
    result = reading_study(setup.study, setup.system, time_grid, settings.m, settings.T, settings.dt,
                           backtracks=backtracks, **setup.options)
    tables.append(readings_table(result, setup.quantity, axes))
table = pd.concat(tables, ignore_index=True)
verdicts = reading_verdicts(table)
selected = select_paper_reading(verdicts)
table = mark_paper_reading(table, selected)
write_csv(table, out_csv)
write_csv(verdicts, out_verdicts)
findings = readings_findings(table, verdicts, selected)

# %% [markdown]
# ## What this notebook found
#
# Computed from the readings table and its verdicts
# (`reducedbasis_studies.readings_findings`); the verdicts table is at the end.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## err_max against m under each reading (b = 0)

# %%
for study, path in zip(["spring_mass", "crane"], figs):
    fig, axes = new_figure(width=10.0, height=4.2, ncols=2)
    plot_readings(table, study, axes)
    show_figure(fig, path)

# %% [markdown]
# ## The verdicts of each reading (`out_verdicts`)

# %%
Markdown(table_preview(verdicts, out_verdicts))
