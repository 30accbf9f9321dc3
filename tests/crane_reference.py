"""The crane's linear deflection integrated independently of the package's integrators (tests only).

A plain module on the tests path, imported once per process: ``tests/test_crane.py`` and
``tests/test_scaling.py`` share the paper case's integration through :func:`paper_linear_run`.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp

from reducedbasis.models.crane import Crane, CraneParameters


def integrate_linear(crane: Crane, t_end: float = 2.0):
    """The lower partition integrated with DOP853 (rtol 1e-11), M by sparse LU."""
    n = crane.n
    mass_solve = spla.factorized(sp.csc_matrix(crane.mass))

    def rhs(t, y):
        return np.concatenate([y[n:], mass_solve(crane.load(t) - crane.stiffness(t) @ y[:n])])

    return solve_ivp(
        rhs, (0.0, t_end), np.zeros(2 * n), method="DOP853", rtol=1e-11, atol=1e-13,
        dense_output=True,
    )


@functools.cache
def paper_linear_run():
    """:func:`integrate_linear` of the paper case (``CraneParameters()``, 0-2 s), once per process.

    Deterministic and read only (``.sol``): the paper-case figures and the exact-model comparison
    at the paper's amplitudes in ``tests/test_crane.py`` and the reference of ``tests/test_scaling.py``
    (``CraneParameters.scaled(2)`` is the paper case) are one and the same integration.
    """
    return integrate_linear(Crane(CraneParameters()))
