# A quick run for tests and CI: snakemake -c2 --configfile config/test.yaml
# Merged over config/config.yaml by Snakemake; every key is repeated here so the
# file reads on its own. Same schema as config/config.yaml.

grid:
  step: 0.005
  samples: 400

taylor:
  m: 3
  k: [4, 10]
  max_derivative: 5

spring_mass:
  n: 7
  mass: 1.0
  spring: 50.0
  methods: [path_derivatives, snapshots]
  m: [2, 4]
  T: 0.4
  dt: 0.005
  form: standard
  backtrack: 0.0

summary:
  methods: [path_derivatives, snapshots, modal]
  forms: [standard, mass_normalized]
  repeats: 1

sweep:
  T: [0.4, 2.0]
  dt: [0.005]
  m: {spring_mass: 4, crane: 5}
