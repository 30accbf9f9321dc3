"""The settings of the space-crane study (``space_crane:``, notebook 10)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from reducedbasis.choices import FORMS
from reducedbasis.grid import whole_multiple
from reducedbasis.models.space_crane_geometry import SpaceCraneGeometry
from reducedbasis.models.space_crane_parameters import SpaceCraneParameters

from .core import BASIS_METHOD_NAMES, Settings

__all__ = ["SpaceCraneSettings"]


@dataclass(frozen=True)
class SpaceCraneSettings(Settings):
    """The 3-D space crane's reduced inverse dynamics (``space_crane:``, ``docs/models.md``).

    Attributes
    ----------
    n_booms, bays, segments : int
        Booms, bays per boom, bar elements per strut (``SpaceCraneParameters``).
    duration : float
        The rest-to-rest manoeuvre (s).
    amplitudes : tuple of float
        Each joint's turn over the manoeuvre (rad), one per boom.
    step : float
        Generalized-alpha step of the unreduced run and of restarted snapshot segments (s).
    output_step : float
        Output spacing (s), a whole multiple of ``step``; ``duration`` a whole multiple of it.
    reduced_step : float
        Step of the reduced windows (s), dividing ``output_step``.
    methods : tuple of str
        Bases run; ``modal`` twice when ``points > 1`` (the window's start alone, and ``points`` configurations).
    m : tuple of int
        Basis sizes.
    T : float
        Update interval (s), a whole multiple of ``output_step``.
    points : int
        Configurations per window of the modal basis (:func:`reducedbasis.bases.modal`).
    dt : float
        Snapshot spacing (s), a whole multiple of ``step``.
    forms : tuple of str
        Galerkin forms of every reduced run (:data:`reducedbasis.choices.FORMS`), ``standard`` among them.
    control_targets : tuple of float
        Requested tip errors, relative to the unreduced tip peak, each in (0, 1): every run of
        snapshots and path derivatives (standard form, each m) gets an error-controlled twin per
        target (:func:`reducedbasis.controlled.simulate_controlled`). Empty: none.
    control_t_min : float
        The twins' least interval between updates (s), a whole multiple of ``output_step``, at most
        ``duration``.
    """

    n_booms: int = 3
    bays: int = 2
    segments: int = 1
    duration: float = 48.0
    amplitudes: tuple[float, ...] = (0.4, -0.3, 0.5)
    step: float = 0.05
    output_step: float = 0.2
    reduced_step: float = 0.1
    methods: tuple[str, ...] = ("modal", "snapshots", "path_derivatives", "ritz", "pod")
    m: tuple[int, ...] = (15,)
    T: float = 16.0
    points: int = 3
    dt: float = 0.2
    forms: tuple[str, ...] = FORMS
    control_targets: tuple[float, ...] = (0.01,)
    control_t_min: float = 4.0

    def __post_init__(self) -> None:
        # Every message starts "<field> = <value>: ", so that the workflow's check can name the config key.
        for name in ("n_booms", "bays", "segments", "points"):
            _integer(name, getattr(self, name))
        for name in ("duration", "step", "output_step", "reduced_step", "T", "dt", "control_t_min"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                    math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a positive number (s)")
        unknown = [method for method in self.methods if method not in BASIS_METHOD_NAMES or method == "guyan"]
        if not self.methods or unknown:
            raise ValueError(f"methods = {list(self.methods)!r}: must be a non-empty list of "
                             f"{[m for m in BASIS_METHOD_NAMES if m != 'guyan']}")
        if not self.m:
            raise ValueError(f"m = {list(self.m)!r}: must be a non-empty list of integers >= 1")
        if (any(form not in FORMS for form in self.forms) or len(set(self.forms)) != len(self.forms)
                or "standard" not in self.forms):
            raise ValueError(f"forms = {list(self.forms)!r}: must list 'standard' (the figures and the data "
                             f"file are its runs), each of {list(FORMS)} at most once")
        for size in self.m:
            _integer("m", size)
        whole_multiple(self.output_step, self.step, "output_step", step_name="step", minimum=1)
        whole_multiple(self.output_step, self.reduced_step, "output_step", step_name="reduced_step", minimum=1)
        for name in ("duration", "T", "control_t_min"):
            whole_multiple(getattr(self, name), self.output_step, name, step_name="output_step", minimum=1)
        if self.control_t_min > self.duration:
            raise ValueError(f"control_t_min = {self.control_t_min!r}: must not exceed duration = {self.duration!r} s")
        if (len(set(self.control_targets)) != len(self.control_targets) or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) or not 0 < x < 1 for x in self.control_targets)):
            raise ValueError(f"control_targets = {list(self.control_targets)!r}: must be distinct numbers in (0, 1)")
        whole_multiple(self.dt, self.step, "dt", step_name="step", minimum=1)
        n = SpaceCraneGeometry(self.parameters).n  # (the parameters' own checks name their field)
        if max(self.m) > n:
            raise ValueError(f"m = {max(self.m)}: exceeds n = {n} of the crane")

    @property
    def parameters(self) -> SpaceCraneParameters:
        """The crane of these settings (the other parameters at their defaults, docs/models.md)."""
        return SpaceCraneParameters(n_booms=self.n_booms, bays=self.bays, segments=self.segments,
                                    duration=self.duration, amplitudes=self.amplitudes)

    @property
    def every(self) -> int:
        """Steps of ``step`` per output sample."""
        return int(round(self.output_step / self.step))


def _integer(name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} = {value!r}: must be an integer >= 1")
