"""Taylor-coefficient analysis of snapshot bases (paper Eq. 27, Fig. 2).

Snapshots taken at ``t0 + i*dt`` for the nodes ``i = 0, ..., m-1`` contain,
by Eq. 26, every time derivative of the solution.  Combine them with the
multipliers that make ``X e**`` match the Taylor series of ``u`` at
``t0 + k*dt`` in its first ``m`` terms: node ``i`` then gets the Lagrange
weight ``l_i(k)`` of polynomial interpolation at the nodes ``0, ..., m-1``.
The coefficient that combination puts on the ``j``-th derivative ``u^(j)``,
relative to the true Taylor coefficient ``(k dt)^j / j!``, is

    percent_j(k) = 100 * sum_i l_i(k) * i**j / k**j        (0**0 = 1)

It is exactly 100 for ``j < m`` (interpolation reproduces polynomials of
degree below ``m``) and decays with ``k`` for ``j >= m``.  The step ``dt``
cancels.  Everything is computed in exact rational arithmetic and rounded to
float64 once at the end, so the values are the correctly rounded ones.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from fractions import Fraction

import numpy as np
import pandas as pd

__all__ = [
    "lagrange_weights",
    "taylor_coefficient_percent",
    "taylor_coefficient_table",
]


def _check_m(m: object) -> int:
    if isinstance(m, bool) or not isinstance(m, numbers.Integral):
        raise ValueError(f"m must be an integer >= 1, got {m!r}")
    if m < 1:
        raise ValueError(f"m must be an integer >= 1, got {m!r}")
    return int(m)


def _check_k(k: object, name: str = "k") -> Fraction:
    if isinstance(k, bool) or not isinstance(k, numbers.Real):
        raise ValueError(f"{name} must be a finite real number > 0, got {k!r}")
    if isinstance(k, float | np.floating) and not math.isfinite(k):
        raise ValueError(f"{name} must be a finite real number > 0, got {k!r}")
    # Fraction(float) is exact, so float inputs lose nothing either.
    value = Fraction(k) if not isinstance(k, np.floating) else Fraction(float(k))
    if value <= 0:
        raise ValueError(f"{name} must be a finite real number > 0, got {k!r}")
    return value


def _check_derivatives(derivatives: object) -> list[int]:
    if isinstance(derivatives, numbers.Integral) and not isinstance(derivatives, bool):
        items: list[object] = [derivatives]
    elif isinstance(derivatives, Iterable) and not isinstance(derivatives, str | bytes):
        items = list(derivatives)
    else:
        raise ValueError(
            "derivatives must be an integer or an iterable of integers >= 0, "
            f"got {derivatives!r}"
        )
    result = []
    for j in items:
        if isinstance(j, bool) or not isinstance(j, numbers.Integral) or j < 0:
            raise ValueError(
                f"derivatives must hold integers >= 0, got {j!r} in {derivatives!r}"
            )
        result.append(int(j))
    return result


def lagrange_weights(m: int, k: numbers.Real) -> list[Fraction]:
    """Exact Lagrange weights ``l_i(k)`` of interpolation at nodes ``0..m-1``.

    Parameters
    ----------
    m : int
        Number of nodes (basis size), ``m >= 1``.
    k : real
        Evaluation point, in units of the node spacing; ``k > 0``.

    Returns
    -------
    list of Fraction
        ``[l_0(k), ..., l_{m-1}(k)]``; they sum to 1.

    Examples
    --------
    >>> [str(w) for w in lagrange_weights(3, 4)]
    ['3', '-8', '6']
    """
    m = _check_m(m)
    x = _check_k(k)
    weights = []
    for i in range(m):
        weight = Fraction(1)
        for node in range(m):
            if node != i:
                weight *= (x - node) / (i - node)
        weights.append(weight)
    return weights


def _percent_exact(weights: Sequence[Fraction], k: Fraction, j: int) -> Fraction:
    # Python evaluates 0**0 as 1, as the Taylor series requires.
    total = sum((w * i**j for i, w in enumerate(weights)), Fraction(0))
    return 100 * total / k**j


def taylor_coefficient_percent(
    m: int, k: numbers.Real, derivatives: int | Iterable[int]
) -> np.ndarray:
    """Percentage of each Taylor coefficient a snapshot combination recovers.

    Parameters
    ----------
    m : int
        Number of snapshots (basis size), at nodes ``0, ..., m-1``; ``m >= 1``.
    k : real
        Evaluation point ``t0 + k*dt`` in units of the snapshot spacing;
        ``k > 0`` (the paper uses ``k > m``).
    derivatives : int or iterable of int
        Derivative orders ``j >= 0``.

    Returns
    -------
    numpy.ndarray
        float64 array, one entry per derivative: ``percent_j(k)``, rounded
        once from the exact rational value.

    Raises
    ------
    ValueError
        Naming ``m``, ``k`` or ``derivatives`` if one is out of range.

    Examples
    --------
    >>> taylor_coefficient_percent(3, 4, [0, 1, 2, 3]).tolist()
    [100.0, 100.0, 100.0, 62.5]
    """
    m = _check_m(m)
    x = _check_k(k)
    orders = _check_derivatives(derivatives)
    weights = lagrange_weights(m, k)
    return np.array(
        [float(_percent_exact(weights, x, j)) for j in orders], dtype=np.float64
    )


def taylor_coefficient_table(
    m: int, ks: numbers.Real | Iterable[numbers.Real], max_derivative: int
) -> pd.DataFrame:
    """Tidy table of :func:`taylor_coefficient_percent` (Fig. 2 data).

    Parameters
    ----------
    m : int
        Basis size, ``m >= 1``.
    ks : real or iterable of real
        Evaluation points, each ``> 0``; rows follow their order.
    max_derivative : int
        Derivatives ``0, ..., max_derivative`` are tabulated; ``>= 0``.

    Returns
    -------
    pandas.DataFrame
        Columns ``m`` (int64), ``k`` (int64 if every k is integral, else
        float64), ``derivative`` (int64), ``percent`` (float64); rows grouped
        by ``k`` in the given order, ``derivative`` ascending.

    Examples
    --------
    >>> taylor_coefficient_table(3, [4], 3)["percent"].tolist()
    [100.0, 100.0, 100.0, 62.5]
    """
    m = _check_m(m)
    if isinstance(max_derivative, bool) or not isinstance(
        max_derivative, numbers.Integral
    ) or max_derivative < 0:
        raise ValueError(
            f"max_derivative must be an integer >= 0, got {max_derivative!r}"
        )
    if isinstance(ks, numbers.Real) and not isinstance(ks, bool):
        k_list: list[object] = [ks]
    elif isinstance(ks, Iterable) and not isinstance(ks, str | bytes):
        k_list = list(ks)
    else:
        raise ValueError(f"ks must be a number or an iterable of numbers > 0, got {ks!r}")
    if not k_list:
        raise ValueError(f"ks must not be empty, got {ks!r}")
    for k in k_list:
        _check_k(k, name="ks")
    orders = list(range(int(max_derivative) + 1))
    integral = all(Fraction(_check_k(k, "ks")).denominator == 1 for k in k_list)

    rows_m, rows_k, rows_j, rows_p = [], [], [], []
    for k in k_list:
        percents = taylor_coefficient_percent(m, k, orders)  # type: ignore[arg-type]
        rows_m.extend([m] * len(orders))
        rows_k.extend([int(k) if integral else float(k)] * len(orders))  # type: ignore[arg-type]
        rows_j.extend(orders)
        rows_p.extend(percents.tolist())
    return pd.DataFrame(
        {
            "m": np.array(rows_m, dtype=np.int64),
            "k": np.array(rows_k, dtype=np.int64 if integral else np.float64),
            "derivative": np.array(rows_j, dtype=np.int64),
            "percent": np.array(rows_p, dtype=np.float64),
        }
    )
