"""The systems of the error-control evaluation: the held-out set and the tuning set (issues 15 and 31).

The held-out set (:data:`HELD_OUT`) was written down before the controller
was first run (commit a8f5331); the controller's settings are chosen on the
tuning set only, the paper's two studies (:data:`TUNING`). The large cranes
of issue 31, item 4 (``crane250``, ``crane1000``: the planar crane family
``CraneParameters.scaled(N)`` at n = 1000 and 4000) joined it after every
setting had been chosen; they are stepped by generalized-alpha
(:attr:`Case.step`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from reducedbasis.models.crane import Crane
    from reducedbasis.systems import SecondOrderSystem

__all__ = ["Case", "HELD_OUT", "TUNING"]


@dataclass(frozen=True)
class Case:
    """One system of the evaluation: its kind, its two starting basis sizes and snapshot spacing (s).

    ``step`` (s): None, the controller's default integration (exact or
    DOP853) against a DOP853 reference at rtol 1e-12; a step, generalized-alpha
    (``rho_inf`` :data:`reducedbasis.tolerances.RHO_INF`) for the snapshot segments, the windows and
    the unreduced reference alike, so that the error measured is the basis's,
    not the step's (a stiff system of 10^3 DOF and more, which DOP853 crawls
    through).
    """

    kind: str  # "chain" or "crane"
    sizes: tuple[int, int]
    dt: float
    step: float | None = None

    @property
    def benchmark_scale(self) -> bool:
        """Whether the case is sized for the benchmarks target (stepped: 10^3 DOF and more), not the default run."""
        return self.step is not None


# The builders import the models when called: the workflow's configuration check reads the
# names of these sets before any job, and the models' imports (scipy) would cost every
# Snakemake start-up half a second.


def _chain(n, mass=1.0, spring=50.0, damping=None) -> SecondOrderSystem:
    from reducedbasis.model_files import rayleigh_damping
    from reducedbasis.models.spring_mass import spring_mass_matrices, spring_mass_system
    from reducedbasis.systems import SecondOrderSystem

    mass_matrix, stiffness = spring_mass_matrices(n, mass, spring)
    plain = spring_mass_system(n, mass, spring)
    c = None if damping is None else rayleigh_damping(mass_matrix, stiffness, *damping)
    return SecondOrderSystem(mass_matrix, stiffness, u0=plain.u0, v0=plain.v0, damping=c)


def _crane(sections: int = 2, amplitude: float | None = None) -> Crane:
    """The crane of ``sections`` sections (``CraneParameters.scaled``), its amplitudes ``(a, -a)`` if given (rad)."""
    from reducedbasis.models.crane import Crane, CraneParameters

    parameters = CraneParameters() if sections == 2 else CraneParameters.scaled(sections)
    if amplitude is not None:
        parameters = replace(parameters, amplitudes=(amplitude, -amplitude))
    return Crane(parameters)


def _paper_chain() -> SecondOrderSystem:
    from reducedbasis.models.spring_mass import spring_mass_system

    return spring_mass_system()


#: The held-out set (fixed before the controller was first run): name -> (builder, case).
HELD_OUT = {
    "chain10": (lambda: _chain(10), Case("chain", (3, 5), 0.005)),
    "chain7_graded_masses": (lambda: _chain(7, mass=np.linspace(1.0, 3.0, 7)), Case("chain", (3, 5), 0.005)),
    "chain12_random_springs": (lambda: _chain(12, spring=np.random.default_rng(11).uniform(30.0, 70.0, 12)),
                               Case("chain", (3, 5), 0.005)),
    "chain7_damped": (lambda: _chain(7, damping=(0.2, 0.002)), Case("chain", (3, 5), 0.005)),
    "crane3": (lambda: _crane(3), Case("crane", (5, 7), 0.01)),
    "crane_amplitude_0.5": (lambda: _crane(amplitude=0.05), Case("crane", (5, 7), 0.01)),
    "crane_amplitude_1.5": (lambda: _crane(amplitude=0.15), Case("crane", (5, 7), 0.01)),
    "crane250": (lambda: _crane(250), Case("crane", (5, 7), 0.01, step=0.0025)),
    "crane1000": (lambda: _crane(1000), Case("crane", (5, 7), 0.01, step=0.0025)),
}

#: The tuning set: the paper's two studies (the only systems a setting may be chosen on).
TUNING = {
    "paper_chain": (_paper_chain, Case("chain", (3, 5), 0.005)),
    "paper_crane": (_crane, Case("crane", (5, 7), 0.01)),
}
