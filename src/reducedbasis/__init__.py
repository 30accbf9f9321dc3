"""reducedbasis: reduced-basis simulation of second-order systems with basis updating.

The library: systems, integrators, bases, projection, the windowed
simulation, metrics, flops, models, I/O and the plotting style. The studies
of the pipeline live in the sibling package :mod:`reducedbasis_studies`,
which this package never imports.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    #: The installed version; its one source is ``pyproject.toml``.
    __version__ = version("reducedbasis")
except PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "unknown"
