"""Study 1: the paper's seven-DOF spring-mass chain in free vibration (Figs. 4-8)."""

from __future__ import annotations

from collections.abc import Sequence

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system

from .runs import RunSpec, StudyResult, run_study
from .settings import GridSettings, SpringMassSettings

__all__ = ["spring_mass_study"]


def spring_mass_study(settings: SpringMassSettings = SpringMassSettings(),
                      grid: TimeGrid = GridSettings().grid,
                      sources: Sequence[str] = ("restart",)) -> StudyResult:
    """The paper's Study 1 (Figs. 4-8): the chain in free vibration from ``e1, e3``.

    Parameters
    ----------
    settings : SpringMassSettings
        The chain (``n``, ``mass`` in kg, ``spring`` in N/m) and the runs:
        every method of ``settings.methods`` for every basis size of
        ``settings.m``, with its ``T``, ``dt`` (s), ``form`` and ``backtrack`` (s).
    grid : TimeGrid
        Output grid (the paper's: 0.005 s, 0 to 2 s).
    sources : sequence of str
        Snapshot sources to run (``"restart"``, ``"reference"``); other
        methods always run with ``"restart"``.

    Examples
    --------
    >>> from reducedbasis.metrics import norm_over_time
    >>> from reducedbasis_studies.runs import tidy_frame
    >>> result = spring_mass_study(SpringMassSettings(methods=("snapshots",), m=(3,)))
    >>> frame = tidy_frame(result, {"norm_u": norm_over_time})
    >>> list(frame.columns), len(frame)
    (['method', 'm', 't', 'norm_u'], 802)
    """
    s = settings
    system = spring_mass_system(s.n, s.mass, s.spring)
    specs = [RunSpec(method, int(m), T=s.T, dt=s.dt, form=s.form, backtrack=s.backtrack, source=source)
             for method in s.methods
             for source in (sources if method == "snapshots" else ("restart",))
             for m in s.m]
    return run_study("spring_mass", system, grid, specs)
