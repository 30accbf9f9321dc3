"""Generalized-alpha segment and window integrators of the windowed reduced runs."""

import numpy as np
import pytest
import scipy.sparse as sp

from reducedbasis.fixed_step import generalized_alpha
from reducedbasis.fixed_step_windows import fixed_step_segments, fixed_step_windows
from reducedbasis.grid import TimeGrid
from reducedbasis.model_files import rayleigh_damping, structure_system
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.time_functions import Ramp
from reducedbasis.windows import simulate_reduced


def sparse_damped_chain():
    chain = spring_mass_system(7, 1.0, 50.0, sparse=True)
    mass, stiffness = chain.mass, chain.stiffness_at(0.0)
    return structure_system(mass, stiffness, [(np.linspace(0.0, 1.0, 7), Ramp(2.0, 0.2))], chain.u0, chain.v0,
                            damping=rayleigh_damping(mass, stiffness, 0.1, 0.002))


@pytest.mark.parametrize("method", ["snapshots", "modal", "path_derivatives"])
def test_windows_at_m_equals_n_reproduce_the_unreduced_trapezoidal_run(method):
    # rho_inf = 1 (the trapezoidal rule) keeps M a + C v + K u = p at every step, so restarting a
    # window from the carried state is the same as stepping on: the whole-space run is the unreduced one.
    system = sparse_damped_chain()
    step, grid = 0.0025, TimeGrid(0.01, 100)
    full = generalized_alpha(system, step, 400, rho_inf=1.0, output_every=4)
    run = simulate_reduced(system, method, 7, grid, T=0.25, dt=0.01,
                           segment_integrator=fixed_step_segments(step, 1.0),
                           reduced_integrator=fixed_step_windows(step, 1.0))
    np.testing.assert_allclose(run.u, full.u, rtol=0, atol=1e-10 * np.abs(full.u).max())
    assert run.solve_flops > 0 and (method != "snapshots" or run.basis_flops > 0)


def test_fixed_step_windows_converge_to_the_exact_reduced_run():
    system = sparse_damped_chain()
    grid = TimeGrid(0.01, 100)
    exact = simulate_reduced(system, "snapshots", 4, grid, T=0.5, dt=0.01)
    errors = []
    for step in (0.005, 0.0025):
        run = simulate_reduced(system, "snapshots", 4, grid, T=0.5, dt=0.01,
                               segment_integrator=fixed_step_segments(step / 4, 0.9),
                               reduced_integrator=fixed_step_windows(step, 0.9))
        errors.append(np.max(np.abs(run.u - exact.u)))
    assert errors[1] < errors[0] / 3 and errors[1] < 1e-3 * np.abs(exact.u).max()


def test_bad_steps_are_named():
    with pytest.raises(ValueError, match="step must be a positive number"):
        fixed_step_segments(0.0)
    with pytest.raises(ValueError, match=r"rho_inf must lie in \[0, 1\]"):
        fixed_step_windows(0.01, 1.5)
    segments = fixed_step_segments(0.003)
    with pytest.raises(ValueError, match="segment step"):
        segments(sparse_damped_chain(), np.array([0.01, 0.02]), None)
    with pytest.raises(ValueError, match="evenly spaced"):
        fixed_step_segments(0.005)(sparse_damped_chain(), np.array([0.01, 0.02, 0.04]), None)
    assert sp.issparse(sparse_damped_chain().damping)


def test_restarted_copies_of_a_constant_system_share_one_factorisation_charged_once():
    system = sparse_damped_chain().fresh()
    own = generalized_alpha(system, 0.01, 10, rho_inf=0.8)
    again = generalized_alpha(system, 0.01, 10, rho_inf=0.8)  # the system itself: factorised each time
    first = generalized_alpha(system.with_state(system.u0, system.v0, 0.3), 0.01, 10, rho_inf=0.8)
    second = generalized_alpha(system.with_state(system.u0, system.v0, 0.6), 0.01, 10, rho_inf=0.8)
    assert own.flops == again.flops == first.flops > second.flops
    np.testing.assert_array_equal(own.u, again.u)


def test_segments_and_windows_stepped_on_the_affine_crane_agree_with_the_assembled_one():
    # Two independent evaluations of the same K(q(t)), p(t): the crane's AffineSystem (the scaling
    # study's fast path) and its SecondOrderSystem; the reduced run through either must agree.
    from reducedbasis.fixed_step_windows import reprojected
    from reducedbasis.models.crane import Crane
    from reducedbasis.models.crane_affine import crane_affine_system

    crane = Crane()
    system, affine = crane.system(), crane_affine_system(crane)
    step, grid = 0.005, TimeGrid(0.01, 60)
    options = dict(T=0.2, dt=0.01, output=crane.tip_rows())
    assembled = simulate_reduced(system, "snapshots", 5, grid, segment_integrator=fixed_step_segments(step),
                                 reduced_integrator=fixed_step_windows(step), **options)
    windows = fixed_step_windows(step)
    seen = []

    def on_affine(model, times, counter):
        moved = reprojected(affine, model, float(times[0]), counter)
        seen.append((type(moved.system).__name__, moved.basis is model.basis, float(moved.system.t0)))
        return windows(moved, times, counter)

    fast = simulate_reduced(system, "snapshots", 5, grid, segment_integrator=fixed_step_segments(step, system=affine),
                            reduced_integrator=on_affine, **options)
    assert seen and all(kind == "AffineSystem" and same for kind, same, _ in seen)
    assert [t0 for *_, t0 in seen] == pytest.approx([0.0, 0.2, 0.4])
    peak = np.abs(assembled.u).max()
    assert peak > 0
    # measured 2.3e-11 of the peak (the snapshots' last directions amplify round-off): a 10x margin
    np.testing.assert_allclose(fast.u, assembled.u, rtol=0, atol=2e-10 * peak)
    assert not np.array_equal(fast.u, assembled.u)  # really the other evaluation, not the same arrays


def test_a_run_that_overflows_says_it_blew_up_dense_or_sparse():
    # A negative stiffness grows as exp(200 t): the state overflows within the 4 s. The dense LU
    # solve refuses the overflowed right-hand side, the sparse one carries it on to the end's check;
    # both must say that the run blew up (a breakdown of the studies), not raise scipy's ValueError.
    for sparse in (False, True):
        as_matrix = sp.csc_array if sparse else np.asarray
        system = SecondOrderSystem(as_matrix(np.eye(2)), lambda t: as_matrix(np.diag([-4e4, 1.0 + 0.0 * t])),
                                   lambda t: np.zeros(2), u0=np.array([1.0, 0.0]), v0=np.zeros(2))
        with np.errstate(over="ignore", invalid="ignore"), \
                pytest.raises(FloatingPointError, match="the response is not finite"):
            generalized_alpha(system, 0.01, 400, rho_inf=0.8, output_every=4)


@pytest.mark.parametrize("batch", [1, 3])
def test_a_controlled_run_marched_at_a_fixed_step_is_the_fixed_step_window_run_and_carries_its_bound(batch):
    # The same fixed schedule twice: windows stepped whole by simulate_reduced, and piece by piece by the
    # controller, each piece restarted from the generalized-alpha state reached. The coarse segment step
    # makes DOP853 segments differ (a basis not built by the segment integrator would fail here).
    from reducedbasis.controlled import simulate_controlled
    from reducedbasis.error_estimate import error_bound

    system = sparse_damped_chain()
    grid, segments = TimeGrid(0.01, 100), fixed_step_segments(0.005, 0.8)
    whole = simulate_reduced(system, "snapshots", 4, grid, T=0.25, dt=0.01, segment_integrator=segments,
                             reduced_integrator=fixed_step_windows(0.0025, 0.8))
    marched = simulate_controlled(system, "snapshots", 4, grid, period=0.25, dt=0.01, segment_integrator=segments,
                                  reduced_integrator=fixed_step_windows(0.0025, 0.8, batch))
    dop853 = simulate_controlled(system, "snapshots", 4, grid, period=0.25, dt=0.01)
    peak = np.abs(whole.u).max()
    np.testing.assert_allclose(marched.run.u, whole.u, rtol=0, atol=1e-11 * peak)
    assert np.abs(dop853.run.u - whole.u).max() > 1e-6 * peak
    # The bound carried online is the offline bound of the same run: the pieces' accelerations are the
    # reduced equations' own (generalized-alpha's own would not give it).
    np.testing.assert_allclose(marched.bound, error_bound(system, marched.run).energy, rtol=1e-10)


def test_a_companion_marched_at_a_fixed_step_gives_the_offline_hierarchical_bound():
    from reducedbasis.controlled import simulate_controlled
    from reducedbasis.error_estimate import hierarchical_bound

    system = sparse_damped_chain()
    grid = TimeGrid(0.01, 100)
    options = dict(period=0.25, dt=0.01, segment_integrator=fixed_step_segments(0.005, 0.8),
                   reduced_integrator=fixed_step_windows(0.0025, 0.8))
    run = simulate_controlled(system, "snapshots", 3, grid, companion=True, **options)
    companion = simulate_controlled(system, "snapshots", 5, grid, **options)
    offline = hierarchical_bound(system, run.run, companion.run).energy
    np.testing.assert_allclose(run.bound, offline, rtol=1e-8, atol=1e-12)


def test_a_march_that_is_not_stepwise_is_refused_by_name():
    from reducedbasis.controlled import simulate_controlled
    from reducedbasis.window_march import WholeWindow

    with pytest.raises(ValueError, match="reduced_integrator must march step by step"):
        simulate_controlled(sparse_damped_chain(), "modal", 3, TimeGrid(0.01, 10), period=0.05,
                            reduced_integrator=WholeWindow(1e-8, 1e-8, fixed_step_windows(0.01)))
    with pytest.raises(ValueError, match="batch must be a whole number >= 1, got 0"):
        fixed_step_windows(0.01, 0.8, 0)
