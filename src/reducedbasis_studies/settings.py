"""The settings of every study: one frozen dataclass per config section.

These classes are the only home of the studies' defaults (the paper's
settings). ``config/config.yaml`` spells the same values out for the user to
edit, and a test checks that it agrees with the defaults here. Field names are
the config keys, so a value has one name from the config through the rule and
the notebook to the function that uses it: a rule passes its whole section, the
notebook builds the settings with :meth:`Settings.from_config`, the study
function takes the settings object.

The large-crane benchmark's :class:`ScalingSettings` is built from the
``grid`` and ``scaling`` sections by
:func:`reducedbasis_studies.scaling.settings_from_config` (two keys of that
section, ``sizes`` and ``slope_range``, are not settings of one run).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

import numpy as np

from reducedbasis.grid import TimeGrid, steps_in

__all__ = [
    "Settings",
    "GridSettings",
    "TaylorSettings",
    "SpringMassSettings",
    "CraneToleranceSettings",
    "CraneSettings",
    "SummarySettings",
    "SweepSettings",
    "AdaptiveSettings",
    "ScalingSettings",
    "BASIS_METHOD_NAMES",
    "PAPER_METHODS",
    "READINGS",
    "PAPER_READING",
    "reading_setting",
    "method_readings",
    "check_relative_targets",
]

#: Every basis method of the comparison, in the order of the data files.
BASIS_METHOD_NAMES = ("path_derivatives", "snapshots", "ritz", "modal", "guyan", "pod")
#: The two methods the paper's figures compare: Noor's path derivatives and the suggested snapshots.
PAPER_METHODS = ("path_derivatives", "snapshots")
#: (start, source) of the four window-start readings (``docs/methods.md``, "Readings"); the first
#: is the one a user can run, and the reading of every method outside :data:`PAPER_METHODS`.
READINGS = (("reduced", "restart"), ("reduced", "reference"), ("unreduced", "reference"),
            ("unreduced", "restart"))
#: The value of a ``reading`` setting that means "the reading the readings study selects".
PAPER_READING = "paper"


def reading_setting(value: Any, key: str = "reading") -> str | tuple[str, str]:
    """A ``reading`` setting: :data:`PAPER_READING`, or one ``(start, source)`` of :data:`READINGS`.

    Raises
    ------
    ValueError
        Naming ``key`` and ``value`` when it is neither.

    Examples
    --------
    >>> reading_setting(["reduced", "restart"])
    ('reduced', 'restart')
    >>> reading_setting("paper")
    'paper'
    """
    if isinstance(value, str):
        if value == PAPER_READING:
            return value
    elif hasattr(value, "__iter__") and not isinstance(value, (bytes, Mapping)):
        pair = tuple(value)
        if pair in READINGS:
            return pair  # type: ignore[return-value]
    starts = sorted({start for start, _ in READINGS})
    sources = sorted({source for _, source in READINGS})
    raise ValueError(f"{key} = {value!r}: must be {PAPER_READING!r} or [start, source] with start one of "
                     f"{starts} and source one of {sources}")


def method_readings(method: str) -> tuple[tuple[str, str], ...]:
    """The readings a study's data file holds for ``method``: all four for the paper's two, else the first.

    Examples
    --------
    >>> method_readings("modal")
    (('reduced', 'restart'),)
    """
    return READINGS if method in PAPER_METHODS else READINGS[:1]


def _coerce(value: Any, default: Any, key: str) -> Any:
    """``value`` in the shape of ``default``: tuples for lists, settings for mappings."""
    if isinstance(default, Settings):
        return type(default).from_config(value, key)
    if isinstance(default, tuple):
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise ValueError(f"{key} = {value!r}: must be a list")
        items = tuple(value)
        if default and isinstance(default[0], float):
            items = tuple(float(item) for item in items)
        return items
    if isinstance(default, dict):
        if not isinstance(value, Mapping):
            raise ValueError(f"{key} = {value!r}: must be a mapping")
        return dict(value)
    if isinstance(default, bool) or isinstance(default, str):
        return value
    if isinstance(default, float) and not isinstance(value, bool):
        return float(value)
    return value


class Settings:
    """Mixin of the settings dataclasses: construction from a config section."""

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None = None, name: str | None = None):
        """The settings of a config ``section``; keys it leaves out keep their defaults.

        Parameters
        ----------
        section : mapping, optional
            The section as read from the config (lists become tuples, nested
            sections nested settings). ``None`` or ``{}``: all defaults.
        name : str, optional
            The section's name in error messages (the class's by default).

        Raises
        ------
        ValueError
            For a key the section may not hold, named with its value.

        Examples
        --------
        >>> SpringMassSettings.from_config({"m": [2, 3], "T": 0.2}).m
        (2, 3)
        """
        name = name or cls.__name__
        section = {} if section is None else section
        if not isinstance(section, Mapping):
            raise ValueError(f"{name} = {section!r}: must be a mapping")
        # The fields' defaults, without constructing a default instance (a class may have required settings).
        defaults = {f.name: f.default if f.default is not MISSING else f.default_factory() for f in fields(cls)}
        unknown = sorted(set(section) - set(defaults))
        if unknown:
            raise ValueError(f"{name}: unknown key(s) {unknown}; known: {sorted(defaults)}")
        values = {key: _coerce(value, defaults[key], f"{name}.{key}") for key, value in section.items()}
        return cls(**values)

    def to_config(self) -> dict[str, Any]:
        """The settings as a config section (tuples as lists), e.g. for a rule's parameters."""
        section = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, Settings):
                value = value.to_config()
            elif isinstance(value, tuple):
                value = list(value)
            section[f.name] = value
        return section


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
        Relative tolerance of the reduced integration (DOP853).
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
    compared: tuple[str, ...] = PAPER_METHODS
    backtracks: tuple[float, ...] = (0.0, 0.01, 0.02)
    tolerance: CraneToleranceSettings = field(default_factory=CraneToleranceSettings)
    reading: str | tuple[str, str] = PAPER_READING

    def __post_init__(self) -> None:
        object.__setattr__(self, "reading", reading_setting(self.reading, "crane.reading"))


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
    repeats: int = 5
    min_repeats: int = 3
    spread: float = 0.10
    targets: tuple[float, ...] = (0.1, 0.01)

    def __post_init__(self) -> None:
        check_relative_targets(self.targets, "summary.targets")


def check_relative_targets(values, key: str) -> None:
    """``ValueError`` naming ``key`` unless every requested error lies in (0, 1) (relative to the peak)."""
    for value in values:
        if not (isinstance(value, (int, float)) and 0 < value < 1):
            raise ValueError(f"{key}: {value!r} must lie in (0, 1) (relative to the peak)")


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
    rho_inf: float = 0.8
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
    ivp_full_span_max_sections: int = 10
    ivp_span: float = 0.05
    radau: bool = True
    floor: bool = True
    repeats: int = 3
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
