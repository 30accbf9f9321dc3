"""The closed-form discrete solution that benchmarks/peer_pymor.py checks both sides against.

The benchmark itself needs pyMOR (optional, not installed by environment.txt);
its reference solution does not, and is checked here twice: against a dense
eigendecomposition, and against our Newmark run (the same scheme).
"""

import numpy as np
import scipy.linalg as la

from reducedbasis.fixed_step import newmark
from script_modules import load_script

peer = load_script("benchmarks/peer_pymor.py", "peer_pymor")


def test_the_sine_transform_modes_are_the_chains_eigenpairs():
    n = 30
    system, spring = peer.chain(n)
    samples = np.array([0, 1, 7, 400])
    by_transform = peer.closed_form(n, spring, system.u0, samples)
    eigenvalues, modes = la.eigh(system.stiffness_at(0.0).toarray())  # M = I
    theta = 2.0 * np.arctan(np.sqrt(eigenvalues) * peer.STEP / 2.0)
    by_eigh = modes @ ((modes.T @ system.u0)[:, None] * np.cos(np.outer(theta, samples)))
    np.testing.assert_allclose(by_transform, by_eigh, rtol=0, atol=1e-11 * np.abs(by_eigh).max())
    np.testing.assert_allclose(by_transform[:, 0], system.u0, rtol=1e-12)  # the static tip-load shape


def test_average_acceleration_newmark_is_the_closed_form_discrete_solution():
    n = 500
    system, spring = peer.chain(n)
    run = newmark(system, peer.STEP, peer.STEPS)
    samples = np.arange(0, peer.STEPS + 1, 40)
    exact = peer.closed_form(n, spring, system.u0, samples)
    assert np.max(np.abs(run.u[:, samples] - exact)) <= 1e-10 * np.abs(exact).max()
