"""The options every reduced schedule shares: basis, form and the integrators' tolerances.

:func:`~reducedbasis.windows.simulate_reduced`,
:func:`~reducedbasis.adaptive.simulate_adaptive` and
:func:`~reducedbasis.controlled.simulate_controlled` take these as keyword
arguments (``**options``) and differ only in when they rebuild the basis.
"""

from __future__ import annotations

from dataclasses import dataclass

from .choices import INTEGRATIONS
from .selector import DEFAULT_TOL
from .tolerances import REDUCED_ATOL_RELATIVE, REDUCED_RTOL, SNAPSHOT_ATOL_RELATIVE, SNAPSHOT_RTOL

__all__ = ["RunOptions"]


@dataclass(frozen=True)
class RunOptions:
    """The common keyword arguments of the reduced schedules.

    Attributes
    ----------
    dt : float, optional
        Snapshot spacing (s), > 0; required for ``snapshots``.
    form : {"standard", "mass_normalized"}
        Galerkin form (Eq. 5 or Eq. 24).
    tol : float
        Selector tolerance (``docs/methods.md``, "Candidates and rank").
    basis_options : dict, optional
        Extra keyword arguments of the basis method (``snapshot_matrix`` for
        ``pod``, ``masters`` for ``guyan``).
    rtol, atol_relative : float
        Error control of the reduced integration when it is not exact
        (DOP853; the absolute tolerance relative to the solution's size).
    snapshot_rtol, snapshot_atol_relative : float
        Error control of restarted snapshot segments.
    integration : {"dop853", "gauss"}
        What integrates the reduced windows and the restarted snapshot
        segments when they are not propagated exactly
        (:func:`~reducedbasis.integrators.integrate`): DOP853 at the
        tolerances above, or Gauss--Legendre collocation (the tolerances then
        unused). The residual-triggered and error-controlled schedules march
        their windows with DOP853 step by step either way; their segments
        follow this choice.

    The arguments are checked by
    :func:`~reducedbasis.windows.check_run_arguments` with the schedule's own,
    ``integration`` at construction.
    """

    dt: float | None = None
    form: str = "standard"
    tol: float = DEFAULT_TOL
    basis_options: dict | None = None
    rtol: float = REDUCED_RTOL
    atol_relative: float = REDUCED_ATOL_RELATIVE
    snapshot_rtol: float = SNAPSHOT_RTOL
    snapshot_atol_relative: float = SNAPSHOT_ATOL_RELATIVE
    integration: str = "dop853"

    def __post_init__(self) -> None:
        if self.integration not in INTEGRATIONS:
            raise ValueError(f"integration must be one of {INTEGRATIONS}, got {self.integration!r}")

    @property
    def builder_options(self) -> dict:
        """The keywords of :func:`~reducedbasis.windows.basis_builder` among them."""
        return dict(dt=self.dt, tol=self.tol, basis_options=self.basis_options, snapshot_rtol=self.snapshot_rtol,
                    snapshot_atol_relative=self.snapshot_atol_relative, snapshot_integration=self.integration)

    @property
    def recorded_dt(self) -> float | None:
        """``dt`` as a run records it (a float, or None)."""
        return None if self.dt is None else float(self.dt)
