"""Scalar functions of time for loads ``p(t) = sum_j P_j f_j(t)``, with exact Taylor coefficients.

Path derivatives need the load's derivatives at each window start, so every
function here gives its normalised Taylor coefficients ``f^(i)(t) / i!``
exactly, as :class:`~reducedbasis.affine_terms.AffineLoad` asks
(``weight_series``). :func:`load_terms` turns a list of them into the
``weights`` and ``weight_series`` of one affine load.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from math import factorial

import numpy as np

__all__ = ["Constant", "Ramp", "Sine", "TIME_FUNCTIONS", "time_function", "load_terms"]


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} = {value!r}: must be a number")
    return float(value)


def _positive(name: str, value) -> float:
    number = _number(name, value)
    if not (np.isfinite(number) and number > 0):
        raise ValueError(f"{name} = {value!r}: must be a positive number")
    return number


def _finite(name: str, value) -> float:
    number = _number(name, value)
    if not np.isfinite(number):
        raise ValueError(f"{name} = {value!r}: must be finite")
    return number


class Constant:
    """``f(t) = amplitude`` (dimensionless weight of its load vector).

    Examples
    --------
    >>> Constant(2.0).taylor(0.3, 2).tolist()
    [2.0, 0.0, 0.0]
    """

    def __init__(self, amplitude: float = 1.0) -> None:
        self.amplitude = _finite("amplitude", amplitude)

    def __call__(self, t: float) -> float:
        """``f(t)``."""
        return self.amplitude

    def taylor(self, t: float, order: int) -> np.ndarray:
        """``f^(i)(t) / i!`` for ``i = 0 ... order``."""
        coefficients = np.zeros(order + 1)
        coefficients[0] = self.amplitude
        return coefficients


class Ramp:
    """``f(t) = amplitude min(t / duration, 1)`` for ``t >= 0`` (0 before).

    At the kinks ``t = 0`` and ``t = duration`` the coefficients are those of
    the piece that follows (the right-sided derivatives), which is the piece
    a window starting there integrates over.

    Parameters
    ----------
    amplitude : float
        Final value.
    duration : float
        Rise time (s), > 0.

    Examples
    --------
    >>> ramp = Ramp(2.0, 0.5)
    >>> ramp(0.25), ramp(1.0), ramp.taylor(0.25, 2).tolist()
    (1.0, 2.0, [1.0, 4.0, 0.0])
    """

    def __init__(self, amplitude: float = 1.0, duration: float = 1.0) -> None:
        self.amplitude = _finite("amplitude", amplitude)
        self.duration = _positive("duration", duration)

    def __call__(self, t: float) -> float:
        """``f(t)``."""
        return self.amplitude * min(max(t, 0.0) / self.duration, 1.0)

    def taylor(self, t: float, order: int) -> np.ndarray:
        """``f^(i)(t) / i!`` (right-sided) for ``i = 0 ... order``."""
        coefficients = np.zeros(order + 1)
        coefficients[0] = self(t)
        if order >= 1 and 0.0 <= t < self.duration:
            coefficients[1] = self.amplitude / self.duration
        return coefficients


class Sine:
    """``f(t) = amplitude sin(omega t + phase)``.

    Parameters
    ----------
    amplitude : float
    omega : float
        Circular frequency (rad/s), > 0.
    phase : float
        (rad); ``pi / 2`` gives a cosine.

    Examples
    --------
    >>> import numpy as np
    >>> wave = Sine(1.0, 2.0)
    >>> np.round(wave.taylor(0.0, 3), 12).tolist()  # sin 2t = 2t - (8/6) t^3 + ...
    [0.0, 2.0, 0.0, -1.333333333333]
    """

    def __init__(self, amplitude: float = 1.0, omega: float = 1.0, phase: float = 0.0) -> None:
        self.amplitude = _finite("amplitude", amplitude)
        self.omega = _positive("omega", omega)
        self.phase = _finite("phase", phase)

    def __call__(self, t: float) -> float:
        """``f(t)``."""
        return self.amplitude * np.sin(self.omega * t + self.phase)

    def taylor(self, t: float, order: int) -> np.ndarray:
        """``f^(i)(t) / i!`` for ``i = 0 ... order``."""
        i = np.arange(order + 1)
        derivatives = self.amplitude * self.omega**i * np.sin(self.omega * t + self.phase + i * np.pi / 2)
        return derivatives / np.array([float(factorial(k)) for k in i])


#: The kinds a load's time function may be, by name.
TIME_FUNCTIONS = {"constant": Constant, "ramp": Ramp, "sine": Sine}


def time_function(spec: Mapping, name: str = "time") -> Constant | Ramp | Sine:
    """A time function from ``{"kind": <name>, <parameter>: value, ...}``.

    Raises
    ------
    ValueError
        Naming ``name``: an unknown kind or parameter, or a bad value.

    Examples
    --------
    >>> time_function({"kind": "ramp", "amplitude": 3.0, "duration": 0.1})(1.0)
    3.0
    """
    if not isinstance(spec, Mapping) or "kind" not in spec:
        raise ValueError(f"{name} = {spec!r}: must be a mapping with a 'kind' (one of {sorted(TIME_FUNCTIONS)})")
    kind = spec["kind"]
    if kind not in TIME_FUNCTIONS:
        raise ValueError(f"{name}.kind = {kind!r}: must be one of {sorted(TIME_FUNCTIONS)}")
    parameters = {key: value for key, value in spec.items() if key != "kind"}
    factory = TIME_FUNCTIONS[kind]
    known = list(inspect.signature(factory).parameters)
    unknown = sorted(set(parameters) - set(known))
    if unknown:
        raise ValueError(f"{name}: unknown parameter(s) {unknown} of kind {kind!r}; known: {sorted(known)}")
    try:
        return factory(**parameters)
    except ValueError as error:  # the messages start "<parameter> = <value>: ..."
        raise ValueError(f"{name}.{error}") from None


def load_terms(functions: Sequence) -> tuple:
    """``weights(t) -> (L,)`` and ``weight_series(t, order) -> (order + 1, L)`` of ``functions``.

    The two callables of an :class:`~reducedbasis.affine_terms.AffineLoad`.

    Examples
    --------
    >>> weights, series = load_terms([Constant(1.0), Ramp(1.0, 2.0)])
    >>> weights(1.0).tolist(), series(1.0, 1).tolist()
    ([1.0, 0.5], [[1.0, 0.5], [0.0, 0.5]])
    """
    functions = tuple(functions)

    def weights(t: float) -> np.ndarray:
        return np.array([f(t) for f in functions], dtype=float)

    def weight_series(t: float, order: int) -> np.ndarray:
        return np.column_stack([f.taylor(t, order) for f in functions])

    return weights, weight_series
