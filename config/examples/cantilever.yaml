# Example of a model from files: a cantilever beam assembled by scikit-fem
# (config/examples/write_cantilever.py wrote the files of config/examples/cantilever/).
# Run from the repository root:
#   snakemake -c2 --configfile config/examples/cantilever.yaml
# It builds the model's notebook (results/notebooks/08_model_cantilever.html),
# its data file and figures, and summary.csv with its rows only.

paper_studies: false

models:
  cantilever:
    mass: config/examples/cantilever/mass.mtx
    stiffness: config/examples/cantilever/stiffness.mtx
    u0: config/examples/cantilever/u0.npy   # released at rest from a static tip deflection of 0.01 m
    output:
      dofs: [14]                            # the tip deflection (config/examples/cantilever/dofs.json)
    m: [2, 4, 6]
    T: 0.4
    dt: 0.01
