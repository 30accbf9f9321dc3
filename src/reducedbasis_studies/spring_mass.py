"""Study 1: the paper's seven-DOF spring-mass chain in free vibration (Figs. 4-8)."""

from __future__ import annotations

from collections.abc import Sequence

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system

from .runs import RunSpec, StudyResult, run_study

__all__ = ["spring_mass_study"]


def spring_mass_study(
    methods: Sequence[str] = ("path_derivatives", "snapshots"),
    sizes: Sequence[int] = (2, 3, 4, 5, 6),
    T: float = 0.4,
    dt: float = 0.005,
    form: str = "standard",
    backtrack: float = 0.0,
    n: int = 7,
    mass: float = 1.0,
    spring: float = 50.0,
    grid: TimeGrid = TimeGrid(0.005, 400),
    sources: Sequence[str] = ("restart",),
) -> StudyResult:
    """The paper's Study 1 (Figs. 4-8): the chain in free vibration from ``e1, e3``.

    Parameters
    ----------
    methods : sequence of str
        Basis methods, each run for every ``m`` of ``sizes``.
    sizes : sequence of int
        Basis sizes ``m``.
    T, dt, form, backtrack :
        Update interval (s), snapshot spacing (s), Galerkin form, backtrack (s).
    n, mass, spring :
        Chain size, masses (kg), spring stiffness (N/m).
    grid : TimeGrid
        Output grid (the paper's: 0.005 s, 0 to 2 s).
    sources : sequence of str
        Snapshot sources to run (``"restart"``, ``"reference"``); other
        methods always run with ``"restart"``.

    Examples
    --------
    >>> from reducedbasis.metrics import norm_over_time
    >>> from reducedbasis_studies.runs import tidy_frame
    >>> result = spring_mass_study(methods=["snapshots"], sizes=[3])
    >>> frame = tidy_frame(result, {"norm_u": norm_over_time})
    >>> list(frame.columns), len(frame)
    (['method', 'm', 't', 'norm_u'], 802)
    """
    system = spring_mass_system(n, mass, spring)
    specs = [RunSpec(method, int(m), T=T, dt=dt, form=form, backtrack=backtrack, source=source)
             for method in methods
             for source in (sources if method == "snapshots" else ("restart",))
             for m in sizes]
    return run_study("spring_mass", system, grid, specs)
