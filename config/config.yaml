# The paper's settings (Das, Utku & Wada 1990). Schema: workflow/schemas/config.schema.yaml
# Times in seconds. Run: snakemake -c2   (quick run: snakemake -c2 --configfile config/test.yaml)

grid:                       # output grid t_j = step*j, j = 0..samples (0 to 2 s)
  step: 0.005
  samples: 400

taylor:                     # Fig. 2: Taylor coefficients kept by snapshot bases (Eq. 27)
  m: 3
  k: [4, 5, 6, 8, 10, 20]
  max_derivative: 8

spring_mass:                # Study 1, Figs. 4-8: seven-DOF spring-mass chain
  n: 7
  mass: 1.0                 # kg
  spring: 50.0              # N/m
  methods: [path_derivatives, snapshots, ritz, modal, guyan, pod]   # Figs. 4-8 plot the first two
  m: [2, 3, 4, 5, 6]
  T: 0.4                    # basis update interval, a whole multiple of grid.step
  dt: 0.005                 # snapshot spacing
  form: standard            # standard (Eq. 5) or mass_normalized (Eq. 24)
  backtrack: 0.0            # a whole multiple of grid.step, <= T

summary:                    # Error versus cost over every method (results/tables/summary.csv)
  methods: [path_derivatives, snapshots, ritz, modal, guyan, pod]
  forms: [standard, mass_normalized]
  repeats: 5                # wall times are medians of this many runs

sweep:                      # Snapshot method: update interval T x snapshot spacing dt
  T: [0.1, 0.2, 0.4, 0.8, 2.0]
  dt: [0.001, 0.005, 0.02]
  m: {spring_mass: 4, crane: 5}
