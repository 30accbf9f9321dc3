"""reducedbasis: reduced-basis simulation of second-order systems with basis updating.

The library: systems, integrators, bases, projection, the windowed
simulation, metrics, flops, models, I/O and the plotting style. The studies
of the pipeline live in the sibling package :mod:`reducedbasis_studies`,
which this package never imports.
"""
