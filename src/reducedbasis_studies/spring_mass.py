"""Study 1: the paper's seven-DOF spring-mass chain in free vibration (Figs. 4-8)."""

from __future__ import annotations

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system

from .runs import RunSpec, StudyResult, run_study
from .settings import GridSettings, SpringMassSettings, method_readings

__all__ = ["spring_mass_study"]


def spring_mass_study(settings: SpringMassSettings = SpringMassSettings(),
                      grid: TimeGrid = GridSettings().grid) -> StudyResult:
    """The paper's Study 1 (Figs. 4-8): the chain in free vibration from ``e1, e3``.

    Every method of ``settings.methods`` at every basis size of
    ``settings.m``: path derivatives and snapshots under each of the four
    readings of :data:`~reducedbasis_studies.settings.READINGS`, the other
    methods under ``(reduced, restart)`` (:func:`~reducedbasis_studies.settings.method_readings`).

    Parameters
    ----------
    settings : SpringMassSettings
        The chain (``n``, ``mass`` in kg, ``spring`` in N/m) and the runs'
        ``T``, ``dt`` (s), ``form`` and ``backtrack`` (s).
    grid : TimeGrid
        Output grid (the paper's: 0.005 s, 0 to 2 s).

    Examples
    --------
    >>> from reducedbasis.metrics import norm_over_time
    >>> from reducedbasis_studies.runs import tidy_frame
    >>> result = spring_mass_study(SpringMassSettings(methods=("snapshots",), m=(3,)))
    >>> frame = tidy_frame(result, {"norm_u": norm_over_time})
    >>> list(frame.columns), len(frame), frame.groupby(["start", "source"]).ngroups
    (['method', 'm', 'start', 'source', 't', 'norm_u'], 2005, 5)
    """
    s = settings
    system = spring_mass_system(s.n, s.mass, s.spring)
    specs = [RunSpec(method, int(m), T=s.T, dt=s.dt, form=s.form, backtrack=s.backtrack, source=source,
                     start=start)
             for method in s.methods for m in s.m for start, source in method_readings(method)]
    return run_study("spring_mass", system, grid, specs)
