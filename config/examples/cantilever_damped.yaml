# The example cantilever (config/examples/cantilever.yaml) with Rayleigh damping
# C = alpha M + beta K, 2 % of critical in its first two modes (omega = 11.12 and
# 69.68 rad/s: zeta_i = alpha / (2 omega_i) + beta omega_i / 2). Run from the
# repository root:
#   snakemake -c2 --configfile config/examples/cantilever_damped.yaml

paper_studies: false

models:
  cantilever_damped:
    mass: config/examples/cantilever/mass.mtx
    stiffness: config/examples/cantilever/stiffness.mtx
    damping:
      rayleigh: [0.383, 4.95e-4]            # alpha (1/s), beta (s)
    u0: config/examples/cantilever/u0.npy   # released at rest from a static tip deflection of 0.01 m
    output:
      dofs: [14]                            # the tip deflection
    m: [2, 4, 6]
    T: 0.4
    dt: 0.01
