"""The error bound's growth rate ``kappa(t)`` of a stiffness with rank-one terms, at a cost free of ``n``.

``kappa(t) = max(0, lambda_max(K'(t), K(t)))`` (:mod:`reducedbasis.error_estimate`)
is an eigenproblem of order ``n``. For ``K(t) = K_c + E D(t) E^T`` with
rank-one terms on the active DOF ``A`` (``E`` selects them;
:class:`~reducedbasis.affine_terms.AffineStiffness` without matrix terms),
``K'(t) = E D'(t) E^T`` touches only ``x_A``, and the least ``x^T K(t) x``
over the other components at a given ``x_A`` is ``x_A^T S(t) x_A`` with the
Schur complement ``S(t) = K_AA(t) - K_AI K_II^{-1} K_IA`` (``K_AI``, ``K_II``
are ``K_c``'s, constant). So

    lambda_max(K'(t), K(t)) = lambda_max(D'(t), S(t)),

an eigenproblem of order ``|A|`` per time once ``K_II^{-1} K_IA`` is known
(:class:`~reducedbasis.linalg.ActiveSetSolver`, computed once per system).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from . import flops
from .linalg import ActiveSetSolver
from .systems import SecondOrderSystem

__all__ = ["ActiveGrowthRate", "active_set_solver", "largest_growth"]


def largest_growth(derivative: np.ndarray, stiffness: np.ndarray) -> float:
    """``max(0, lambda_max(A', A))`` of a symmetric pencil, dense (1/s): ``kappa`` of order n or of the active DOF."""
    size = stiffness.shape[0]
    largest = la.eigvalsh(0.5 * (derivative + derivative.T), 0.5 * (stiffness + stiffness.T),
                          subset_by_index=[size - 1, size - 1])[0]
    return max(float(largest), 0.0)


def active_set_solver(system: SecondOrderSystem) -> ActiveSetSolver:
    """The block elimination of ``K_c`` with the active DOF last, once per system (its ``shared`` work)."""
    stiffness = system.affine_stiffness
    solver, _ = system.shared("active_set_solver", lambda: ActiveSetSolver(
        stiffness.constant, stiffness.active, lambda t: stiffness.active_block(t)))
    return solver


class ActiveGrowthRate:
    """``kappa(t)`` on the active DOF of ``system``'s rank-one stiffness terms (module docstring).

    Parameters
    ----------
    system : SecondOrderSystem
        Its stiffness an :class:`~reducedbasis.affine_terms.AffineStiffness`
        with rank-one terms, symmetric, no matrix terms (:meth:`applies`),
        and ``outer_series`` for ``K'``.

    Attributes
    ----------
    setup_flops : float
        The one factorisation of ``K_II`` and ``K_II^{-1} K_IA``.
    time_flops : float
        Flops of one :meth:`__call__`.
    value_flops : float
        Flops of one :meth:`value` (the eigenproblem alone).

    Raises
    ------
    ValueError
        If the stiffness is not of that kind.
    """

    def __init__(self, system: SecondOrderSystem) -> None:
        if not self.applies(system):
            raise ValueError(f"ActiveGrowthRate needs symmetric rank-one stiffness terms and no matrix terms, "
                             f"got {system!r}")
        stiffness = self.stiffness = system.affine_stiffness
        self.solver = active_set_solver(system)
        size, pieces = stiffness.active.size, stiffness.n_terms * stiffness.d
        self.setup_flops = self.solver.factor_flops
        self.value_flops = flops.symmetric_eig_largest(size, 1)
        self.time_flops = stiffness.directions_flops + 2 * flops.dense_matmat(size, pieces, size) + self.value_flops

    @staticmethod
    def applies(system: SecondOrderSystem) -> bool:
        """Whether ``system``'s stiffness has the form of the module docstring."""
        stiffness = system.affine_stiffness
        return bool(stiffness is not None and stiffness.n_terms and stiffness.matrix_terms is None
                    and stiffness.symmetric and stiffness.outer_series is not None)

    def __call__(self, t: float) -> float:
        """``kappa(t)`` (1/s)."""
        return self.value(self.stiffness.active_block(t, 1), self.solver.schur_at(t))

    @staticmethod
    def value(derivative: np.ndarray, schur: np.ndarray) -> float:
        """``max(0, lambda_max(D'(t), S(t)))`` of the active blocks (1/s)."""
        if not np.any(derivative):
            return 0.0
        return largest_growth(derivative, schur)
