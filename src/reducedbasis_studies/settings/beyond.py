"""The settings of the studies beyond the paper: the summary, the sweeps, residual triggers, large cranes."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from reducedbasis.grid import TimeGrid, steps_in, whole_multiple
from reducedbasis.tolerances import RHO_INF

from .core import BASIS_METHOD_NAMES, Settings, check_relative_targets

__all__ = ["SummarySettings", "SweepSettings", "AdaptiveSettings", "ScalingSettings", "DEFAULT_SIZES",
           "DEFAULT_SLOPE_RANGE", "settings_from_config", "twin_t_min"]


@dataclass(frozen=True)
class SummarySettings(Settings):
    """Error versus cost (``summary:``): every method, form and basis size.

    Attributes
    ----------
    methods : tuple of str
    forms : tuple of str
    repeats : int
        Wall times are medians of at most this many runs ...
    min_repeats : int
        ... and at least this many, stopping as soon as the times' range is
        within ``spread`` of their median.
    spread : float
        Largest accepted ``(max - min) / median`` of the times (dimensionless).
    targets : tuple of float
        Requested err_max of the plotted quantity, relative to the peak of the
        unreduced one: each run of a restarted method (snapshots, path
        derivatives) is followed by an error-controlled twin per target.
    """

    methods: tuple[str, ...] = BASIS_METHOD_NAMES
    forms: tuple[str, ...] = ("standard", "mass_normalized")
    repeats: int = 1
    min_repeats: int = 1
    spread: float = 0.10
    targets: tuple[float, ...] = (0.1,)

    def __post_init__(self) -> None:
        check_relative_targets(self.targets, "summary.targets")


@dataclass(frozen=True)
class SweepSettings(Settings):
    """The snapshot method over update interval and snapshot spacing (``sweep:``).

    Attributes
    ----------
    T : tuple of float
        Update intervals (s).
    dt : tuple of float
        Snapshot spacings (s).
    m : dict
        Basis size per study name.
    """

    T: tuple[float, ...] = (0.1, 0.2, 0.4, 0.8, 2.0)
    dt: tuple[float, ...] = (0.001, 0.005, 0.02)
    m: dict[str, int] = field(default_factory=lambda: {"spring_mass": 4, "crane": 5})


@dataclass(frozen=True)
class AdaptiveSettings(Settings):
    """Residual-triggered updates (``adaptive:``).

    Attributes
    ----------
    tolerance : float
        Update when the relative residual exceeds this ...
    t_min : float
        ... at least this long after the last update (s).
    t_check : float
        The residual is checked this often (s); divides ``t_min``.
    tolerances : tuple of float
        The tolerance scan of notebook 06.
    periods : tuple of float
        Fixed update intervals it is compared with (s).
    method : str
        Basis method of notebook 06.
    m : dict
        Basis size per study name.
    """

    tolerance: float = 0.7
    t_min: float = 0.1
    t_check: float = 0.05
    tolerances: tuple[float, ...] = (0.1, 0.2, 0.3, 0.5, 1.0)
    periods: tuple[float, ...] = (0.1, 0.2, 0.4, 0.8, 2.0)
    method: str = "snapshots"
    m: dict[str, int] = field(default_factory=lambda: {"spring_mass": 4, "crane": 5})


def _whole(name: str, value: float, rule: str, span: float, step: float) -> None:
    """``span`` is a whole number of ``step``; else a ``ValueError`` starting ``<name> = <value>: must <rule>``."""
    try:
        steps_in(span, step, name)
    except ValueError:
        raise ValueError(f"{name} = {value!r}: must {rule}") from None


@dataclass(frozen=True)
class ScalingSettings:
    """Settings of the scaling study (the ``scaling:`` section of the config).

    Attributes
    ----------
    grid_step : float
        Output grid spacing (s); ``samples`` intervals.
    samples : int
    rho_inf : float
        Generalized-alpha spectral radius at infinity (all fixed-step runs).
    steps : tuple of float
        Candidate steps of ``full`` (s), each dividing ``grid_step``.
    full_tol, reduced_tol : float
        Tip-error targets of the unreduced and the reduced solvers.
    reference_step : float
        Step of the reference run (s); halving check at twice it.
    reference_tol : float
        Accuracy wanted of the reference tip.
    extended_reference : {"auto", "always", "never"}
        Integrate the reference in extended precision; ``"auto"``: when the
        measured round-off floor exceeds a tenth of ``reference_tol``.
    T, dt : float
        Update interval and snapshot spacing of ``reduced_snapshots`` (s).
    max_m : int
        Largest basis size tried.
    reduced_step : float
        Step of every reduced integration (s), dividing ``grid_step``.
    training_scale : float
        ``reduced_global`` trains on the amplitudes times this factor.
    ivp_rtols : tuple of float
        ``rtol`` candidates of the solve_ivp runs, loosest first.
    ivp_full_span_max_sections : int
        BDF runs the whole span up to this N, a short span above.
    ivp_span : float
        That short span (s), a whole multiple of ``grid_step``.
    radau : bool
        Also run ``full_solve_ivp_radau``.
    floor : bool
        Measure the round-off floor (extended precision) at every size.
    repeats : int
        Most timed runs per solver (median), >= 1.
    min_repeats : int, optional
        Fewest timed runs per solver, in [1, repeats] (default
        ``min(2, repeats)``): the runs stop once there are this many and their
        spread (``(max - min) / median``) is at most ``spread``.
    spread : float
        That spread, > 0.
    """

    grid_step: float = 0.005
    samples: int = 400
    rho_inf: float = RHO_INF
    steps: tuple[float, ...] = (0.005, 0.0025, 0.00125, 0.001, 0.0005, 0.00025)
    full_tol: float = 1e-3
    reduced_tol: float = 1e-2
    reference_step: float = 1e-4
    reference_tol: float = 1e-4
    extended_reference: str = "auto"
    T: float = 0.4
    dt: float = 0.01
    max_m: int = 16
    reduced_step: float = 0.0025
    training_scale: float = 0.5
    ivp_rtols: tuple[float, ...] = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5)
    ivp_full_span_max_sections: int = 5
    ivp_span: float = 0.05
    radau: bool = True
    floor: bool = True
    repeats: int = 1
    min_repeats: int | None = None
    spread: float = 0.1

    def __post_init__(self) -> None:
        # Every message starts "<field> = <value>: ", so that the workflow's check can name the config key.
        for name in ("grid_step", "full_tol", "reduced_tol", "reference_step", "reference_tol", "T", "dt",
                     "reduced_step", "training_scale", "ivp_span", "spread"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a positive number")
        if self.extended_reference not in ("auto", "always", "never"):
            raise ValueError(f"extended_reference = {self.extended_reference!r}: must be auto, always or never")
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf = {self.rho_inf!r}: must be in [0, 1]")
        if self.min_repeats is None and int(self.repeats) == self.repeats:
            object.__setattr__(self, "min_repeats", min(2, int(self.repeats)))
        for name in ("samples", "max_m", "repeats", "min_repeats", "ivp_full_span_max_sections"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise ValueError(f"{name} = {value!r}: must be a positive integer")
        if self.min_repeats > self.repeats:
            raise ValueError(f"min_repeats = {self.min_repeats}: exceeds repeats = {self.repeats}")
        for name in ("steps", "ivp_rtols"):
            if not getattr(self, name):
                raise ValueError(f"{name} = {getattr(self, name)!r}: must not be empty")
        object.__setattr__(self, "steps", tuple(sorted((float(s) for s in self.steps), reverse=True)))
        object.__setattr__(self, "ivp_rtols", tuple(sorted((float(r) for r in self.ivp_rtols), reverse=True)))
        for name, value in [("steps", s) for s in self.steps] + [
                ("reference_step", self.reference_step), ("reduced_step", self.reduced_step)]:
            _whole(name, value, f"divide the grid step {self.grid_step!r}", self.grid_step, value)
        for name in ("T", "ivp_span"):
            _whole(name, getattr(self, name), f"be a whole multiple of the grid step {self.grid_step!r}",
                   getattr(self, name), self.grid_step)

    @property
    def grid(self) -> TimeGrid:
        """The output grid."""
        return TimeGrid(self.grid_step, int(self.samples))

    @property
    def duration(self) -> float:
        """Simulated span (s)."""
        return self.grid_step * int(self.samples)


#: Defaults of the two keys of the ``scaling:`` section that are not ScalingSettings.
DEFAULT_SIZES = (2, 5, 10, 20, 50)
DEFAULT_SLOPE_RANGE = (20, 200)


def settings_from_config(config: dict) -> tuple[list[int], ScalingSettings, tuple[int, int]]:
    """Sizes, settings and slope range from the workflow config (``grid`` and ``scaling``).

    Raises
    ------
    ValueError
        Naming ``config key scaling.<name>`` for a value the settings reject
        (e.g. a step that does not divide ``grid.step``).
    """
    section = dict(config.get("scaling") or {})
    sizes = [int(size) for size in section.pop("sizes", DEFAULT_SIZES)]
    low, high = (int(x) for x in section.pop("slope_range", DEFAULT_SLOPE_RANGE))
    if any(size < 2 for size in sizes) or len(set(sizes)) != len(sizes):
        raise ValueError(f"config key scaling.sizes = {sizes!r}: distinct integers >= 2 expected")
    if not 0 < low < high:
        raise ValueError(f"config key scaling.slope_range = {[low, high]!r}: 0 < low < high expected")
    for key in ("steps", "ivp_rtols"):
        if key in section:
            section[key] = tuple(section[key])
    try:
        settings = ScalingSettings(grid_step=float(config["grid"]["step"]),
                                   samples=int(config["grid"]["samples"]), **section)
    except (TypeError, ValueError) as error:
        message = str(error)
        field = message.split(" = ")[0]
        if field in section:  # "<field> = <value>: ..." names a key of the section
            raise ValueError(f"config key scaling.{message}") from error
        raise ValueError(f"config key scaling (with grid.step = {config['grid']['step']!r}): {message}") from error
    return sizes, settings, (low, high)


def twin_t_min(t_min: float, step: float) -> float:
    """The controlled twins' least interval between updates on a grid of ``step`` (s).

    ``t_min`` where it is a whole number of steps, else the next whole number
    of steps: a model's own grid may not divide the controller's default.

    Examples
    --------
    >>> twin_t_min(0.05, 0.005), twin_t_min(0.05, 0.02)
    (0.05, 0.06)
    """
    try:
        whole_multiple(t_min, step, "t_min")
        return float(t_min)
    except ValueError:
        return round(math.ceil(t_min / step) * step, 12)
