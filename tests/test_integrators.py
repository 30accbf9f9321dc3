import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings

from reducedbasis import flops
from reducedbasis.fixed_step import newmark
from reducedbasis.flops import FlopCounter
from reducedbasis.integrators import integrate_adaptive, propagate_exact
from reducedbasis.systems import SecondOrderSystem
from strategies import small_systems

TIMES = np.linspace(0.0, 2.0, 81)


def test_exact_propagation_matches_single_dof_closed_form():
    omega, u0, v0 = 3.0, 0.7, -1.1
    system = SecondOrderSystem(np.eye(1) * 2.0, np.eye(1) * 2.0 * omega**2, u0=[u0], v0=[v0])
    result = propagate_exact(system, TIMES)
    expected = u0 * np.cos(omega * TIMES) + v0 / omega * np.sin(omega * TIMES)
    np.testing.assert_allclose(result.u[0], expected, atol=1e-14)
    np.testing.assert_allclose(result.a[0], -omega**2 * expected, atol=1e-12)


def test_exact_propagation_handles_zero_and_negative_eigenvalues():
    system = SecondOrderSystem(np.eye(2), np.diag([0.0, -4.0]), u0=[1.0, 1.0], v0=[2.0, 0.0])
    result = propagate_exact(system, TIMES)
    np.testing.assert_allclose(result.u[0], 1.0 + 2.0 * TIMES, rtol=1e-14)
    np.testing.assert_allclose(result.u[1], np.cosh(2.0 * TIMES), rtol=1e-13)


def test_exact_propagation_of_nonsymmetric_stiffness_matches_adaptive():
    stiffness = np.array([[5.0, 1.0], [-0.5, 3.0]])
    system = SecondOrderSystem(np.eye(2), stiffness, u0=[1.0, 0.0], v0=[0.0, 1.0])
    exact = propagate_exact(system, TIMES)
    adaptive = integrate_adaptive(system, TIMES, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(exact.u, adaptive.u, atol=1e-10)


@settings(max_examples=15, deadline=None)
@given(small_systems)
def test_exact_propagation_agrees_with_adaptive_integration(system):
    exact = propagate_exact(system, TIMES)
    adaptive = integrate_adaptive(system, TIMES, rtol=1e-13, atol=1e-14)
    scale = np.max(np.abs(exact.u))
    assert np.max(np.abs(exact.u - adaptive.u)) <= 1e-9 * scale


def test_exact_propagation_agrees_with_adaptive_on_the_chain(chain):
    exact = propagate_exact(chain, TIMES)
    for method in ("DOP853", "BDF"):
        rtol = 1e-13 if method == "DOP853" else 1e-10
        adaptive = integrate_adaptive(chain, TIMES, method=method, rtol=rtol, atol=1e-14)
        tolerance = 1e-9 if method == "DOP853" else 1e-5
        assert np.max(np.abs(exact.u - adaptive.u)) <= tolerance


def test_relative_absolute_tolerance_follows_the_solution_scale(chain):
    """A response scaled by 1e-6 is integrated to the same relative accuracy."""
    exact = propagate_exact(chain, TIMES)
    tiny = chain.with_state(1e-6 * chain.u0, 1e-6 * chain.v0)
    adaptive = integrate_adaptive(tiny, TIMES, rtol=1e-12, atol_relative=1e-12)
    assert np.max(np.abs(adaptive.u / 1e-6 - exact.u)) <= 1e-8


def test_newmark_converges_at_second_order(chain):
    exact = propagate_exact(chain, TIMES)
    errors = []
    for refinement in (1, 2, 4, 8):
        steps = 80 * refinement
        result = newmark(chain, 2.0 / steps, steps, output_every=refinement)
        errors.append(np.max(np.abs(result.u - exact.u)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 2.0, atol=0.05)


def test_newmark_sparse_equals_dense_and_time_varying_path(chain):
    dense = newmark(chain, 0.01, 200)
    sparse_system = SecondOrderSystem(sp.csr_matrix(chain.mass), sp.csr_matrix(chain.stiffness_at(0)),
                                      u0=chain.u0, v0=chain.v0)
    sparse = newmark(sparse_system, 0.01, 200)
    stiffness = chain.stiffness_at(0)
    varying = newmark(SecondOrderSystem(chain.mass, lambda t: stiffness, u0=chain.u0, v0=chain.v0), 0.01, 200)
    np.testing.assert_allclose(sparse.u, dense.u, atol=1e-13)
    np.testing.assert_allclose(varying.u, dense.u, atol=1e-13)


def test_newmark_with_load_matches_static_plus_vibration():
    """Constant load: u = K^{-1} p (1 - cos w t) from rest."""
    system = SecondOrderSystem(np.eye(1), np.eye(1) * 4.0, load=np.array([8.0]))
    result = newmark(system, 1e-3, 2000)
    expected = 2.0 * (1.0 - np.cos(2.0 * result.t))
    assert np.max(np.abs(result.u[0] - expected)) < 1e-5


def test_integrators_count_flops(chain):
    counter = FlopCounter()
    newmark(chain, 0.01, 10, counter=counter, category="full")
    integrate_adaptive(chain, TIMES[:5], counter=counter, category="basis")
    assert counter["full"] > 10 * 2 * 7 * 7 and counter["basis"] > 0


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda s: newmark(s, -0.1, 10), "step"),
        (lambda s: newmark(s, 0.1, 0), "n_steps"),
        (lambda s: newmark(s, 0.1, 10, output_every=3), "output_every"),
        (lambda s: newmark(s, 0.1, 10, beta=0.0), "beta"),
        (lambda s: integrate_adaptive(s, TIMES, method="Euler"), "method"),
        (lambda s: integrate_adaptive(s, TIMES, rtol=0.0), "rtol"),
        (lambda s: integrate_adaptive(s, TIMES, atol=-1.0), "atol"),
        (lambda s: integrate_adaptive(s, [1.0, 0.5]), "times"),
        (lambda s: propagate_exact(s, [-1.0, 0.5]), "times"),
        (lambda s: propagate_exact(SecondOrderSystem(s.mass, lambda t: s.stiffness_at(0)), TIMES), "system"),
    ],
)
def test_bad_arguments_raise(chain, call, name):
    with pytest.raises(ValueError, match=name):
        call(chain)


def test_chunked_exact_propagation_costs_and_equals_one_call(chain):
    from reducedbasis.integrators import ExactPropagator
    whole = propagate_exact(chain.fresh(), TIMES)
    counter = FlopCounter()
    system = chain.fresh()
    propagator = ExactPropagator(system, counter)
    pieces = [propagator(TIMES[j:j + 10]) for j in range(0, TIMES.size, 10)]
    np.testing.assert_allclose(np.hstack([p.u for p in pieces]), whole.u, rtol=0, atol=1e-15)
    assert counter["full"] == pytest.approx(whole.flops)
    # A restart of the same system (another state) reuses the decomposition: not charged again.
    again, restarted = FlopCounter(), system.with_state(whole.u[:, 5], whole.v[:, 5], float(TIMES[5]))
    ExactPropagator(restarted, again)
    first = FlopCounter()
    ExactPropagator(restarted.fresh(), first)
    assert first["full"] - again["full"] == flops.symmetric_eig(chain.n)


def test_march_reproduces_integrate_adaptive_and_stops_early():
    from reducedbasis.integrators import march, relative_atol
    system = SecondOrderSystem(np.diag([1.0, 2.0]), lambda t: np.array([[5.0 + t, -1.0], [-1.0, 3.0]]),
                               load=lambda t: np.array([np.sin(t), 0.0]))
    atol = relative_atol(system, 2.0, 1e-10)
    reference = integrate_adaptive(system, TIMES, rtol=1e-11, atol=atol)
    pieces = list(march(system, TIMES, rtol=1e-11, atol=atol))
    np.testing.assert_array_equal(np.hstack([p.u for p in pieces]), reference.u)
    np.testing.assert_allclose(np.hstack([p.a for p in pieces]), reference.a, rtol=1e-14, atol=1e-14)
    full_cost, early_cost = FlopCounter(), FlopCounter()
    list(march(system, TIMES, rtol=1e-11, atol=atol, counter=full_cost))
    for piece in march(system, TIMES, rtol=1e-11, atol=atol, counter=early_cost):
        if piece.t[-1] > 0.5:
            break
    assert 0 < early_cost["solve"] < 0.5 * full_cost["solve"]


def test_a_run_from_rest_under_a_load_starting_at_zero_sizes_its_tolerance_from_the_load(chain):
    # u0 = v0 = 0 and p(0) = 0 (a sine), projected on path derivatives: the tolerance pass used to
    # size its absolute tolerance from nothing (1e-38) and crawl at steps of 1e-15 s.
    from reducedbasis.bases import path_derivatives
    from reducedbasis.integrators import relative_atol
    from reducedbasis.projection import project

    shape = np.linspace(0.0, 1.0, chain.n)
    system = SecondOrderSystem(chain.mass, chain.stiffness_at(0.0), lambda t: shape * 2.0 * np.sin(9.0 * t),
                               load_derivative=lambda t, j: shape * 2.0 * 9.0**j * np.sin(9.0 * t + j * np.pi / 2))
    reduced = project(system, path_derivatives(system, 3).basis).system
    assert not (np.any(reduced.u0) or np.any(reduced.v0) or np.any(reduced.acceleration(0.0, reduced.u0)))
    calls, acceleration = [0], reduced.acceleration

    def counted(t, u, v=None):
        calls[0] += 1
        if calls[0] > 20_000:
            raise RuntimeError(f"the tolerance pass crawls: t = {t:.3g} s after {calls[0]} evaluations")
        return acceleration(t, u, v)

    reduced.acceleration = counted
    atol = relative_atol(reduced, 0.2, atol_relative=1e-8)
    assert calls[0] < 2_000 and atol[0] > 1e-20
