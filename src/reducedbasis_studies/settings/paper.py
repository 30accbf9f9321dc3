"""The settings of the paper's studies: the grid, Fig. 2, the chain (Study 1) and the crane (Study 2)."""

from __future__ import annotations

from dataclasses import dataclass, field

from reducedbasis.choices import INTEGRATIONS
from reducedbasis.grid import TimeGrid

from .core import BASIS_METHOD_NAMES, PAPER_METHODS, PAPER_READING, Settings, reading_setting

__all__ = ["GridSettings", "TaylorSettings", "SpringMassSettings", "CraneToleranceSettings", "CraneSettings"]


@dataclass(frozen=True)
class GridSettings(Settings):
    """The output grid (``grid:``): ``t_j = step j``, ``j = 0 ... samples``.

    Attributes
    ----------
    step : float
        Sample spacing (s).
    samples : int
        Number of intervals (0 to 2 s by default).
    """

    step: float = 0.005
    samples: int = 400

    @property
    def grid(self) -> TimeGrid:
        """The :class:`~reducedbasis.grid.TimeGrid`."""
        return TimeGrid(self.step, self.samples)


@dataclass(frozen=True)
class TaylorSettings(Settings):
    """Fig. 2 (``taylor:``): Taylor coefficients kept by a snapshot basis (Eq. 27).

    Attributes
    ----------
    m : int
        Snapshots in the basis.
    k : tuple of float
        Evaluation points ``t0 + k dt``, in snapshot spacings.
    max_derivative : int
        Highest derivative order tabulated.
    """

    m: int = 3
    k: tuple[int, ...] = (4, 5, 6, 8, 10, 20)
    max_derivative: int = 8


@dataclass(frozen=True)
class SpringMassSettings(Settings):
    """Study 1 (``spring_mass:``): the paper's chain, Figs. 4-8.

    Attributes
    ----------
    n : int
        Number of masses (DOF).
    mass : float
        Each mass (kg).
    spring : float
        Each spring's stiffness (N/m).
    methods : tuple of str
        Basis methods run (Figs. 4-8 plot path derivatives and snapshots).
    m : tuple of int
        Basis sizes.
    T : float
        Update interval (s), a whole multiple of ``grid.step``.
    dt : float
        Snapshot spacing (s).
    form : {"standard", "mass_normalized"}
        Galerkin form (Eq. 5 or Eq. 24).
    backtrack : float
        Backtrack time ``b`` (s), ``0 <= b < T``.
    reading : "paper" or (start, source)
        Window-start reading of Figs. 4-8: ``"paper"``, the one the readings
        study selects (:func:`reducedbasis_studies.readings.select_paper_reading`),
        or one of :data:`READINGS`. The data file holds all four either way.
    """

    n: int = 7
    mass: float = 1.0
    spring: float = 50.0
    methods: tuple[str, ...] = BASIS_METHOD_NAMES
    m: tuple[int, ...] = (2, 3, 4, 5, 6)
    T: float = 0.4
    dt: float = 0.005
    form: str = "standard"
    backtrack: float = 0.0
    reading: str | tuple[str, str] = PAPER_READING

    def __post_init__(self) -> None:
        object.__setattr__(self, "reading", reading_setting(self.reading, "spring_mass.reading"))


@dataclass(frozen=True)
class CraneToleranceSettings(Settings):
    """How the crane's tip moves with the snapshot segments' absolute tolerance.

    Attributes
    ----------
    dt : tuple of float
        Snapshot spacings (s).
    m : tuple of int
        Basis sizes.
    atol_relative : tuple of float
        Absolute tolerances of the segments, times each segment's largest ``|u|``.
    """

    dt: tuple[float, ...] = (0.005, 0.01)
    m: tuple[int, ...] = (6, 7)
    atol_relative: tuple[float, ...] = (1e-8, 1e-11, 1e-14, 1e-17)


@dataclass(frozen=True)
class CraneSettings(Settings):
    """Study 2 (``crane:``): the planar crane, Figs. 11-14, and its checks.

    Attributes
    ----------
    n_sections : int
        Sections N (n = 4N DOF; 2 is the paper's crane).
    methods : tuple of str
        Methods of the data file besides ``full`` and of Figs. 11-14 (path
        derivatives and snapshots under every reading, others under
        ``(reduced, restart)``).
    m : tuple of int
        Basis sizes (Figs. 11-14: 4 to 7).
    T : float
        Update interval (s).
    dt : float
        Snapshot spacing (s), a whole multiple of ``grid.step``.
    rtol : float
        Relative tolerance of DOP853 where it integrates a crane run: every
        run with ``integration = "dop853"``, the step-by-step marches of the
        controlled twins, the integration check.
    integration : {"gauss", "dop853"}
        What integrates the unreduced run, the reduced windows and the
        snapshot segments (:func:`~reducedbasis.integrators.integrate`):
        Gauss--Legendre collocation (the default) or DOP853 at ``rtol``.
    compared : tuple of str
        Methods compared in accuracy, cost and Galerkin form.
    backtracks : tuple of float
        Backtrack times (s) of the jumps study.
    tolerance : CraneToleranceSettings
        The snapshot-tolerance sensitivity.
    reading : "paper" or (start, source)
        Window-start reading of Figs. 11-14, as :class:`SpringMassSettings`'s.
    """

    n_sections: int = 2
    methods: tuple[str, ...] = PAPER_METHODS
    m: tuple[int, ...] = (4, 5, 6, 7)
    T: float = 0.4
    dt: float = 0.01
    rtol: float = 1e-12
    integration: str = "gauss"
    compared: tuple[str, ...] = PAPER_METHODS
    backtracks: tuple[float, ...] = (0.0, 0.01, 0.02)
    tolerance: CraneToleranceSettings = field(default_factory=CraneToleranceSettings)
    reading: str | tuple[str, str] = PAPER_READING

    def __post_init__(self) -> None:
        object.__setattr__(self, "reading", reading_setting(self.reading, "crane.reading"))
        if self.integration not in INTEGRATIONS:
            raise ValueError(f"config key crane.integration = {self.integration!r}: must be one of {INTEGRATIONS}")
