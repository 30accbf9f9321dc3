$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the reducedbasis workflow (config/config.yaml). Unknown keys
  are errors at every level. Cross-field rules (m <= n; T and backtrack whole
  multiples of grid.step) are checked by reducedbasis.config.validate_config.
type: object
additionalProperties: false
required: [grid, taylor, spring_mass, summary, sweep]
properties:

  grid:
    description: Output time grid t_j = step * j, j = 0..samples.
    type: object
    additionalProperties: false
    required: [step, samples]
    properties:
      step:
        description: Grid spacing, s.
        type: number
        exclusiveMinimum: 0
      samples:
        description: Index of the last sample (samples + 1 points).
        type: integer
        minimum: 1

  taylor:
    description: Taylor-coefficient analysis of snapshot bases (Eq. 27, Fig. 2).
    type: object
    additionalProperties: false
    required: [m, k, max_derivative]
    properties:
      m:
        description: Number of snapshots (nodes 0..m-1).
        type: integer
        minimum: 1
      k:
        description: Evaluation points t0 + k dt, in units of dt.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
      max_derivative:
        description: Derivatives 0..max_derivative are tabulated.
        type: integer
        minimum: 0

  spring_mass:
    description: Study 1, the n-DOF spring-mass chain (Figs. 4-8).
    type: object
    additionalProperties: false
    required: [n, mass, spring, methods, m, T, dt, form, backtrack]
    properties:
      n:
        description: Number of masses (degrees of freedom).
        type: integer
        minimum: 1
      mass:
        description: Mass of each body, kg.
        type: number
        exclusiveMinimum: 0
      spring:
        description: Stiffness of each spring, N/m.
        type: number
        exclusiveMinimum: 0
      methods:
        description: Basis methods compared against the unreduced solution.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [path_derivatives, snapshots, ritz, modal, guyan, pod]
      m:
        description: Reduced basis sizes (each <= n).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: integer
          minimum: 1
      T:
        description: Basis update interval, s (a whole multiple of grid.step).
        type: number
        exclusiveMinimum: 0
      dt:
        description: Snapshot spacing, s.
        type: number
        exclusiveMinimum: 0
      form:
        description: Reduced form, standard (Eq. 5) or mass_normalized (Eq. 24).
        type: string
        enum: [standard, mass_normalized]
      backtrack:
        description: Backtrack time b at updates, s (a whole multiple of grid.step, <= T).
        type: number
        minimum: 0

  summary:
    description: Error-versus-cost table over every basis method and both Galerkin forms.
    type: object
    additionalProperties: false
    required: [methods, forms, repeats]
    properties:
      methods:
        description: Basis methods run for every study and basis size.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [path_derivatives, snapshots, ritz, modal, guyan, pod]
      forms:
        description: Galerkin forms, standard (Eq. 5) and/or mass_normalized (Eq. 24).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [standard, mass_normalized]
      repeats:
        description: Wall times are medians of this many runs (>= 5 for the paper settings).
        type: integer
        minimum: 1

  sweep:
    description: Snapshot method over update interval T x snapshot spacing dt.
    type: object
    additionalProperties: false
    required: [T, dt, m]
    properties:
      T:
        description: Update intervals, s (whole multiples of grid.step).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
      dt:
        description: Snapshot spacings, s.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
      m:
        description: Basis size per study.
        type: object
        additionalProperties: false
        properties:
          spring_mass:
            type: integer
            minimum: 1
          crane:
            type: integer
            minimum: 1
