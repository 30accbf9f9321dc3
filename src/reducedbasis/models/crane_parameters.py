"""The crane's parameters, the prescribed joint angles and argument checks.

:class:`CraneParameters` holds the geometry, bar properties and motion of
the planar crane of :mod:`reducedbasis.models.crane` (``docs/models.md``),
including the scaled large-crane family; :func:`angles` is the prescribed
motion ``q_k(t) = pi/2 + alpha_k (1 - cos pi t)`` and its time derivatives.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

__all__ = ["CraneParameters", "angles"]


# ----------------------------------------------------------------- parameters
def _positive_float(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a positive real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return value


@dataclass(frozen=True)
class CraneParameters:
    """Parameters of the planar crane (SI units); defaults are the paper case.

    Parameters
    ----------
    n_sections : int
        Number of sections N (>= 1); n = 4N degrees of freedom.
    bay_length : float
        Section length ``a`` (m).
    depth : float
        Truss depth ``h`` (m).
    bar_mass : float
        Total mass ``m_b`` of every bar, LABs included (kg).
    bar_stiffness : float
        Axial stiffness ``k_b = EA/L`` of every bar (N/m).
    amplitudes : tuple of float
        Angle amplitudes ``alpha_k`` (rad), length N:
        ``q_k(t) = pi/2 + alpha_k (1 - cos pi t)``.

    Raises
    ------
    ValueError
        Naming the argument and the value, if a value is out of range or
        ``amplitudes`` does not have length ``n_sections``.

    Examples
    --------
    >>> CraneParameters().n_dof
    8
    >>> CraneParameters.scaled(4).amplitudes
    (0.1, -0.1, 0.0, 0.0)
    """

    n_sections: int = 2
    bay_length: float = 0.65
    depth: float = 0.5
    bar_mass: float = 1.0
    bar_stiffness: float = 1500.0
    amplitudes: tuple[float, ...] = (0.1, -0.1)

    def __post_init__(self) -> None:
        n_sections = self.n_sections
        if (
            isinstance(n_sections, bool)
            or not isinstance(n_sections, numbers.Integral)
            or n_sections < 1
        ):
            raise ValueError(f"n_sections must be an integer >= 1, got {n_sections!r}")
        object.__setattr__(self, "n_sections", int(n_sections))
        for name in ("bay_length", "depth", "bar_mass", "bar_stiffness"):
            object.__setattr__(self, name, _positive_float(getattr(self, name), name))
        try:
            amplitudes = np.asarray(self.amplitudes, dtype=float)
        except (TypeError, ValueError) as error:
            raise ValueError(
                f"amplitudes must be a sequence of {n_sections} real numbers, "
                f"got {self.amplitudes!r}"
            ) from error
        if amplitudes.shape != (n_sections,):
            raise ValueError(
                f"amplitudes must have length n_sections = {n_sections}, "
                f"got {self.amplitudes!r}"
            )
        if not np.all(np.isfinite(amplitudes)):
            raise ValueError(f"amplitudes must be finite, got {self.amplitudes!r}")
        object.__setattr__(self, "amplitudes", tuple(float(a) for a in amplitudes))

    @property
    def n_dof(self) -> int:
        """Number of free degrees of freedom, ``4 N``."""
        return 4 * self.n_sections

    @classmethod
    def scaled(cls, n_sections: int, **overrides) -> "CraneParameters":
        """The "large crane" family with ``n_sections`` sections.

        ``alpha = (0.1, -0.1, 0, ..., 0)``, ``k_b = 1500 (N / 2)^4`` N/m, other values as the paper case.

        Parameters
        ----------
        n_sections : int
            N >= 2.
        **overrides
            Any other field of :class:`CraneParameters`.
        """
        if (
            isinstance(n_sections, bool)
            or not isinstance(n_sections, numbers.Integral)
            or n_sections < 2
        ):
            raise ValueError(f"n_sections must be an integer >= 2, got {n_sections!r}")
        values = {
            "n_sections": int(n_sections),
            "amplitudes": (0.1, -0.1) + (0.0,) * (int(n_sections) - 2),
            "bar_stiffness": 1500.0 * (n_sections / 2.0) ** 4,
        }
        values.update(overrides)
        return cls(**values)


# ---------------------------------------------------------------- validation
def _as_time(t, name: str = "t") -> np.ndarray:
    try:
        array = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a real number or 1-D array, got {t!r}") from error
    if array.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {t!r}")
    return array


def _as_scalar_time(t, name: str = "t") -> float:
    array = _as_time(t, name)
    if array.ndim != 0:
        raise ValueError(f"{name} must be a scalar, got shape {array.shape}")
    return float(array)


def _as_order(order, name: str = "order") -> int:
    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or order < 0:
        raise ValueError(f"{name} must be an integer >= 0, got {order!r}")
    return int(order)


def angles(t, amplitudes, order: int = 0) -> np.ndarray:
    """Prescribed section angles ``q_k(t) = pi/2 + alpha_k (1 - cos pi t)``.

    Parameters
    ----------
    t : float or array_like, shape (n_t,)
        Time (s).
    amplitudes : array_like, shape (N,)
        ``alpha_k`` (rad).
    order : int
        Derivative order j >= 0; ``q^(j)(t) = -alpha pi^j cos(pi t + j pi/2)``
        for j >= 1 (rad/s^j).

    Returns
    -------
    ndarray, shape (N,) or (N, n_t)
    """
    t = _as_time(t)
    order = _as_order(order)
    alpha = np.asarray(amplitudes, dtype=float).reshape((-1,) + (1,) * t.ndim)
    if order == 0:
        return 0.5 * np.pi + alpha * (1.0 - np.cos(np.pi * t))
    return -alpha * np.pi**order * _cos_shift(np.pi * t, order)


def _cos_shift(x: np.ndarray, order: int) -> np.ndarray:
    """``cos(x + order pi / 2)`` with exact signs."""
    return [np.cos(x), -np.sin(x), -np.cos(x), np.sin(x)][order % 4]
