"""The quasi-static correction of a reduced state at an update: ``(u~ + s, u~' + s')``, ``s = K(t)^-1 rho``.

A window's reduced solution ``u~ = Q c`` leaves the residual
``rho = p - M Q c'' - C Q c' - K(t) Q c`` of the unreduced equations, and
the error ``e = u - u~`` obeys ``M e'' + C e' + K(t) e = rho``. Where
``rho`` varies slowly against the frequencies of the structure that it
excites, the error follows it quasi-statically, ``e ~ s`` (``docs/methods.md``,
"Error bound": the split ``e = s + e~``). For a modal basis ``u~ + s`` is
the mode-acceleration solution of structural dynamics (the static response
of the truncated modes to the load added to the modal one; Cornwell, Craig
and Johnson, Earthquake Eng. Struct. Dyn. 11, 1983); here it is formed for
any Galerkin basis. A controlled run with ``restart = "corrected"``
(:func:`~reducedbasis.controlled.simulate_controlled`) starts each new
window, and the snapshot segments its basis is built from, at the corrected
state instead of the reduced one. Its error bound stays an upper bound
whatever the correction is worth: the error jumps by the state's change at
the update, as at any update. Where the error is not quasi-static (free
vibration in modes outside the basis, a residual that oscillates fast) the
correction can make the error larger (``docs/methods.md``, "Corrected
restarts", the measurements).
"""

from __future__ import annotations

import numpy as np

from .flops import FlopCounter
from .projection import ReducedModel
from .residual import WindowResidual, split_derivatives
from .systems import SecondOrderSystem

__all__ = ["StaticCorrection"]


class StaticCorrection:
    """``(s, s')`` at one sample of a window's reduced solution, formed directly (order ``n``).

    ``s = K(t)^-1 rho`` and ``s' = K(t)^-1 (rho' - K'(t) s)`` with ``rho'``
    from the window's reduced equations
    (:class:`~reducedbasis.residual.WindowResidual`, the direct form of the
    error bound's quasi-static part): once per update, where the run's bound
    does not form ``(s, s')`` itself (the ``"integral"`` estimator; where it
    does, :meth:`~reducedbasis.bound_trigger.BoundTrigger.restart_state`
    takes the bound's).

    Parameters
    ----------
    system : SecondOrderSystem
    form : {"standard", "mass_normalized"}
        The windows' Galerkin form.

    Raises
    ------
    ValueError
        For a system without ``p'``, ``p''``, ``K'``, ``K''`` (``s'`` needs them).
    """

    def __init__(self, system: SecondOrderSystem, form: str) -> None:
        if not split_derivatives(system):
            raise ValueError(f"restart = 'corrected' needs the time derivatives of K(t) and p(t) "
                             f"(s' = K^-1 (rho' - K' s)), which {system!r} does not give; use restart = 'reduced'")
        self.system, self.form = system, form
        self.solver = None

    def __call__(self, model: ReducedModel, t: float, c: np.ndarray, c_dot: np.ndarray, c_ddot: np.ndarray,
                 counter: FlopCounter) -> tuple[np.ndarray, np.ndarray]:
        """``(s, s')`` (m, m/s) of ``model``'s reduced state ``c, c', c''`` at ``t`` (s), charged to ``counter``."""
        if self.solver is None:  # K^-1 factorised once for a constant K (refactorised at each t otherwise)
            self.solver = self.system.effective_solver(0.0, 1.0)
            counter.add("solve", self.solver.factor_flops)
        residual = WindowResidual(self.system, model.basis, self.form, counter, self.solver)
        samples = residual.evaluate(np.array([float(t)]), *(np.asarray(x, dtype=float)[:, None]
                                                           for x in (c, c_dot, c_ddot)))
        s, s_dot = samples.state(0)
        return s.copy(), s_dot.copy()
