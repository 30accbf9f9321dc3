"""The settings of the error-control evaluation (``error_control:``, notebook 09)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reducedbasis.choices import ESTIMATORS, RESTARTS, RULES
from reducedbasis.tolerances import T_GROW_FACTOR

from ..error_control_systems import HELD_OUT, TUNING
from .core import Settings, check_relative_targets

__all__ = ["ErrorControlSettings", "FULL_EVALUATION", "GROW_LIMITS"]

#: How far a growing basis of the evaluation may grow (:attr:`ErrorControlSettings.grow_limit`).
GROW_LIMITS = ("double", "n")


#: The full evaluation grid (``snakemake -c2 benchmarks``, ``benchmarks/error_control.py``): every
#: held-out system, both restarted methods, five targets, six fixed periods. The defaults of
#: :class:`ErrorControlSettings` are the everyday run's smaller grid.
FULL_EVALUATION = {"systems": tuple(HELD_OUT), "methods": ("snapshots", "path_derivatives"),
                   "targets": (0.3, 0.1, 0.03, 0.01, 0.003), "periods": (0.05, 0.1, 0.2, 0.4, 0.8, 2.0)}


@dataclass(frozen=True)
class ErrorControlSettings(Settings):
    """The evaluation of error-controlled updates (``error_control:``).

    Attributes
    ----------
    systems : tuple of str
        Names from :data:`HELD_OUT` (or :data:`TUNING`).
    methods : tuple of str
        Basis methods (restarted: snapshots, path derivatives).
    targets : tuple of float
        Requested output errors, relative to the peak of the unreduced output.
    periods : tuple of float
        Update intervals of the fixed schedules compared with (s).
    t_min : float
        Least interval between the controller's updates (s).
    rule : str
        The controller's trigger rule (``reducedbasis.controlled.RULES``).
    grow : bool
        Also run each case with a growing basis, up to ``grow_limit``.
    grow_limit : str
        How far a growing basis may grow: ``"double"``, ``m_max = min(n, 2 m)``
        (one switch at the first update soon after the last); ``"n"``, up to
        the whole model, doubling at each such update (the size chosen by the
        controller).
    t_grow : float or None
        A grown case doubles its size (to at most ``m_max``) at each update
        within this time of the last one (s), at least ``t_min``; ``None``: the
        controller's default, ``3 t_min`` (:attr:`effective_t_grow`).
    t_shrink : float or None
        A grown case halves its size (to at least ``m``) after this long
        without an update (s), longer than ``t_grow``; ``None``: never (the
        choice on the tuning set, ``benchmarks/error_control.py tune-shrink``).
    companion : bool
        Controlled and fixed runs carry the hierarchical bound (a companion
        run, :class:`reducedbasis.companion.CompanionTrack`).
    estimator : str or None
        How controlled and fixed runs form the bound
        (``reducedbasis.controlled.ESTIMATORS``); ``None``: the library's
        default, the direct form's bound at the least cost
        (:func:`reducedbasis.controlled.default_estimator`).
    restart : str
        What the windows of controlled and fixed runs after the first start
        from (``reducedbasis.controlled.RESTARTS``): ``"reduced"`` (the choice
        on the tuning set, ``benchmarks/error_control.py tune-restart``) or
        ``"corrected"``, with the quasi-static correction.
    """

    systems: tuple[str, ...] = tuple(name for name, (_, case) in HELD_OUT.items()
                                     if name not in ("crane3", "crane_amplitude_0.5") and not case.benchmark_scale)
    methods: tuple[str, ...] = ("snapshots",)
    targets: tuple[float, ...] = (0.1, 0.01)
    periods: tuple[float, ...] = (0.1, 0.4, 2.0)
    t_min: float = 0.05
    rule: str = "extrapolate"
    grow: bool = True
    grow_limit: str = "double"
    companion: bool = False
    t_grow: float | None = None
    t_shrink: float | None = None
    estimator: str | None = None
    restart: str = "reduced"

    def __post_init__(self) -> None:
        known = {**HELD_OUT, **TUNING}
        for name in self.systems:
            if name not in known:
                raise ValueError(f"error_control.systems: unknown system {name!r}; known: {sorted(known)}")
        for method in self.methods:
            if method not in ("snapshots", "path_derivatives"):
                raise ValueError(f"error_control.methods: {method!r} is not a restarted method "
                                 "(snapshots, path_derivatives)")
        check_relative_targets(self.targets, "error_control.targets")
        for value in (*self.periods, self.t_min):
            if not value > 0:
                raise ValueError(f"error_control.periods and t_min must be positive, got {value!r}")
        if self.t_grow is not None and (isinstance(self.t_grow, bool) or not isinstance(self.t_grow, (int, float))
                                        or not self.t_grow >= self.t_min):
            raise ValueError(f"error_control.t_grow must be a time of at least t_min = {self.t_min!r} s (or null), "
                             f"got {self.t_grow!r}")
        if self.t_shrink is not None and (isinstance(self.t_shrink, bool)
                                          or not isinstance(self.t_shrink, (int, float))
                                          or not self.t_shrink > self.effective_t_grow):
            raise ValueError(f"error_control.t_shrink must be a time longer than t_grow = {self.effective_t_grow!r} s "
                             f"(or null), got {self.t_shrink!r}")
        if self.restart not in RESTARTS:
            raise ValueError(f"error_control.restart must be one of {RESTARTS}, got {self.restart!r}")
        if self.grow_limit not in GROW_LIMITS:
            raise ValueError(f"error_control.grow_limit must be one of {GROW_LIMITS}, got {self.grow_limit!r}")
        if self.estimator is not None and self.estimator not in ESTIMATORS:
            raise ValueError(f"error_control.estimator must be one of {ESTIMATORS} (or null), got {self.estimator!r}")
        if self.rule not in RULES:
            raise ValueError(f"error_control.rule must be one of {RULES}, got {self.rule!r}")
        for key in ("grow", "companion"):
            if not isinstance(getattr(self, key), (bool, np.bool_)):
                raise ValueError(f"error_control.{key} must be true or false, got {getattr(self, key)!r}")

    @property
    def effective_t_grow(self) -> float:
        """The ``t_grow`` the controller uses (s), for the table: ``t_grow``, or its default ``T_GROW_FACTOR t_min``."""
        return float(self.t_grow) if self.t_grow is not None else round(T_GROW_FACTOR * self.t_min, 12)
