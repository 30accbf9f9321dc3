# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Taylor coefficients recovered by a snapshot basis (Fig. 2)
#
# Das, Utku & Wada (1990), Eq. 27. A basis of `m` snapshots taken at
# $t_0 + i\,\Delta t$, $i = 0,\dots,m-1$, is combined with the Lagrange weights
# $\ell_i(k)$ of interpolation at those nodes, so that it matches the Taylor
# series of $u$ at $t_0 + k\,\Delta t$ in its first `m` terms. This notebook
# computes the coefficient that combination puts on each derivative
# $u^{(j)}$, relative to the true Taylor coefficient $(k\Delta t)^j/j!$:
#
# $$\text{percent}_j(k) = 100 \sum_{i=0}^{m-1} \ell_i(k)\, \frac{i^j}{k^j}.$$
#
# It is exactly 100 for $j < m$ and decays with $k$ for $j \ge m$; $\Delta t$
# cancels. Values are computed in exact rational arithmetic
# (`reducedbasis_studies.taylor`), written to `out_csv` (columns `m, k, derivative,
# percent`) and plotted to `out_fig` (PNG, with a PDF copy beside it).

# %% tags=["parameters"]
# Parameters (papermill replaces them). A config section left empty takes the
# defaults of reducedbasis_studies.settings (the paper's case).
taylor = {}
out_csv = "../results/manual/taylor_coefficients.csv"
out_fig = "../results/manual/fig02_taylor.png"

# %%
from IPython.display import Markdown

from reducedbasis.io import write_csv
from reducedbasis_studies.display import findings_table, markdown_table
from reducedbasis_studies.figures import plot_taylor_coefficients
from reducedbasis_studies.settings import TaylorSettings
from reducedbasis_studies.shown_figures import show_figure
from reducedbasis_studies.taylor import taylor_coefficient_table
from reducedbasis_studies.taylor_findings import taylor_findings

settings = TaylorSettings.from_config(taylor, "taylor")

# %%
table = taylor_coefficient_table(settings.m, settings.k, settings.max_derivative)
write_csv(table, out_csv)
findings = taylor_findings(table, settings.m)

# %% [markdown]
# ## What this notebook found
#
# Computed from the table (`reducedbasis_studies.taylor_findings`): Eq. 27's
# two properties, the exact share below m and its fall with k above.

# %%
Markdown(findings_table(findings))

# %% [markdown]
# ## Fig. 2

# %%
ax = plot_taylor_coefficients(table)
show_figure(ax.figure, out_fig);

# %% [markdown]
# ## The table (`out_csv`): percent of each derivative j (rows) at each k (columns)

# %%
Markdown(markdown_table(table.pivot(index="derivative", columns="k", values="percent").reset_index()
                        .rename(columns=str), digits=4))
