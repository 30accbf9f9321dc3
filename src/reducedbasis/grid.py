"""The output time grid and the one rule for "a whole multiple of the step".

Windows, backtracking, snapshot spacings and fixed integration steps are all
counted in whole grid samples or steps, never compared as floating-point
times (in floating point ``3 * 0.4 != 1.2`` and ``0.4 / 0.005`` is
``80.00000000000001``). :func:`whole_multiple` is that rule, written once;
:class:`TimeGrid` is the uniform output grid that uses it.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .tolerances import MULTIPLE_RTOL

__all__ = ["MULTIPLE_RTOL", "TimeGrid", "steps_in", "whole_multiple"]


def whole_multiple(value: float, step: float, name: str = "value", *,
                   step_name: str = "the step", minimum: int = 0) -> int:
    """``value / step`` as an integer, or a ``ValueError`` naming ``name``.

    Parameters
    ----------
    value : float
        A duration (s), finite and ``>= 0``.
    step : float
        The unit it is counted in (s), finite and ``> 0``.
    name, step_name : str
        Names of the two in the error message.
    minimum : int
        Smallest count accepted (``1`` to refuse a zero duration).

    Returns
    -------
    int
        ``round(value / step)``.

    Raises
    ------
    ValueError
        Unless ``value / step`` is a whole number ``>= minimum`` within the
        relative tolerance :data:`MULTIPLE_RTOL`.

    Examples
    --------
    >>> whole_multiple(0.4, 0.005, "T")
    80
    >>> whole_multiple(0.4025, 0.005, "T", step_name="grid.step")
    Traceback (most recent call last):
    ...
    ValueError: T = 0.4025: must be a whole multiple of grid.step = 0.005 (ratio 80.5)
    """
    if isinstance(step, bool) or not isinstance(step, numbers.Real) or not (
            math.isfinite(step) and step > 0):
        raise ValueError(f"{step_name} = {step!r}: must be a finite number > 0")
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (
            math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} = {value!r}: must be a finite number >= 0")
    ratio = float(value) / float(step)
    if not math.isfinite(ratio):
        raise ValueError(f"{name} = {value!r}: is too many steps of {step_name} = {step!r} to count")
    count = round(ratio)
    if abs(ratio - count) > MULTIPLE_RTOL * max(1.0, abs(ratio)):
        raise ValueError(
            f"{name} = {value!r}: must be a whole multiple of {step_name} = {step!r} (ratio {ratio!r})"
        )
    if count < minimum:
        raise ValueError(f"{name} = {value!r}: must be at least {minimum} x {step_name} = {step!r}")
    return int(count)


def steps_in(span: float, step: float, name: str) -> int:
    """How many steps ``step`` (named ``name``) make ``span``: a whole number, at least one.

    Examples
    --------
    >>> steps_in(2.0, 0.0025, "reduced_step")
    800
    """
    return whole_multiple(span, step, f"the span {span!r} s", step_name=name, minimum=1)


@dataclass(frozen=True)
class TimeGrid:
    """Uniform output grid ``t_j = t0 + j * step``, ``j = 0 ... samples``.

    Parameters
    ----------
    step : float
        Sample spacing (s), > 0.
    samples : int
        Number of intervals, >= 1 (``samples + 1`` times).
    t0 : float
        First time (s).
    """

    step: float
    samples: int
    t0: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.step) and self.step > 0):
            raise ValueError(f"step must be a positive number, got {self.step}")
        if int(self.samples) != self.samples or self.samples < 1:
            raise ValueError(f"samples must be a positive integer, got {self.samples}")
        if not np.isfinite(self.t0):
            raise ValueError(f"t0 must be finite, got {self.t0}")

    @property
    def times(self) -> np.ndarray:
        """The ``samples + 1`` grid times (s)."""
        return self.t0 + self.step * np.arange(int(self.samples) + 1)

    def count(self, duration: float, name: str) -> int:
        """``duration / step`` as an integer; ``ValueError`` unless whole.

        Examples
        --------
        >>> TimeGrid(0.005, 400).count(0.4, "T")
        80
        """
        return whole_multiple(duration, self.step, name, step_name="the grid step")

    def sample_indices(self, t, first: int = 0) -> np.ndarray:
        """The indices of the grid samples at the times ``t`` (s), none of them before sample ``first``.

        ``t`` are grid times up to round-off (an integrator's output times).

        Examples
        --------
        >>> TimeGrid(0.1, 10).sample_indices([0.3, 0.4 - 1e-15], first=2).tolist()
        [3, 4]
        """
        return first + np.searchsorted(self.times[first:], np.asarray(t) - 1e-12 * self.step)
