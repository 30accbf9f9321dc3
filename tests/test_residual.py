"""The window residual, evaluated at many samples at once, against the same samples one at a time."""

import numpy as np
import pytest

from reducedbasis.flops import FlopCounter
from reducedbasis.grid import TimeGrid
from reducedbasis.models.crane import Crane
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.residual import WindowResidual
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import simulate_reduced


def damped_chain() -> SecondOrderSystem:
    chain = spring_mass_system()
    return SecondOrderSystem(chain.mass, chain.stiffness_at(0.0), u0=chain.u0, v0=chain.v0,
                             damping=0.05 * chain.stiffness_at(0.0))


SYSTEMS = {"chain": spring_mass_system, "damped chain": damped_chain, "crane": lambda: Crane().system()}


@pytest.mark.parametrize("form", ["standard", "mass_normalized"])
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_the_samples_together_are_the_samples_one_at_a_time(name, form):
    system = SYSTEMS[name]()
    grid = TimeGrid(0.01, 40)
    run = simulate_reduced(system, "snapshots", 4, grid, T=0.4, dt=0.01, form=form)
    window = run.windows[0]
    basis, times = window.basis, grid.times[:12]
    c, c_dot = basis.T @ system.mass @ run.u[:, :12], basis.T @ system.mass @ run.v[:, :12]
    together_counter, apart_counter = FlopCounter(), FlopCounter()
    solver = system.effective_solver(0.0, 1.0)
    together = WindowResidual(system, basis, form, together_counter, solver)
    apart = WindowResidual(system, basis, form, apart_counter, system.effective_solver(0.0, 1.0))
    u, v = basis @ c, basis @ c_dot
    c_ddot = together.accelerations(times, u, v)
    samples = together.evaluate(times, c, c_dot, c_ddot)
    # The residual is a small difference of large terms (M u'' against p - K u), so the two agree to
    # the round-off of those terms: within 1e-8 of each quantity's largest value over the samples
    # (a sample mixed up with another, or a wrong derivative, is off by its whole size).
    for j in range(times.size):
        column = slice(j, j + 1)
        one = apart.evaluate(times[column], c[:, column], c_dot[:, column],
                             apart.accelerations(times[column], u[:, column], v[:, column]))
        for field in ("rate", "drive", "static", "s", "s_dot"):
            every = np.asarray(getattr(samples, field))
            np.testing.assert_allclose(every[..., j], np.asarray(getattr(one, field))[..., 0], rtol=0,
                                       atol=1e-8 * np.max(np.abs(every)), err_msg=f"{field} at sample {j}")
    # The work charged is per sample: the same for the samples together as one at a time.
    assert together_counter["solve"] == pytest.approx(apart_counter["solve"], rel=1e-12)
    assert together_counter["solve"] > 0
    assert samples.rate.shape == (12,) and np.all(samples.rate > 0)
