"""Damping ``M u'' + C u' + K(t) u = p(t)`` through the package.

Each test checks a property that fails if ``C`` is dropped or misplaced
somewhere: a closed-form damped oscillator, the integrators' orders, the
first-order form as an independent computation of path derivatives,
exactness of projection at m = n and invariance to the basis of a span,
energy decay, and that a zero ``C`` reproduces the undamped run.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp

from reducedbasis import flops
from reducedbasis.adaptive import residual_indicator
from reducedbasis.bases import BASIS_METHODS, _path_derivative_candidates, path_derivatives
from reducedbasis.fixed_step import generalized_alpha, newmark
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive, propagate_exact
from reducedbasis.model_files import check_structure, rayleigh_damping, structure_system
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.projection import has_growing_modes, project
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.time_functions import Sine
from reducedbasis.windows import simulate_full, simulate_reduced

OMEGA, ZETA = 2.0, 0.1


def oscillator() -> SecondOrderSystem:
    """``u'' + 2 zeta omega u' + omega^2 u = 0``, ``u(0) = 1``, ``u'(0) = 0``."""
    return SecondOrderSystem(np.eye(1), np.array([[OMEGA**2]]), u0=[1.0],
                             damping=np.array([[2 * ZETA * OMEGA]]))


def oscillator_response(t):
    damped = OMEGA * np.sqrt(1 - ZETA**2)
    return np.exp(-ZETA * OMEGA * t) * (np.cos(damped * t) + ZETA * OMEGA / damped * np.sin(damped * t))


def damped_chain(loads=(), sparse=False) -> SecondOrderSystem:
    """The paper's 7-mass chain with Rayleigh damping and a dashpot between masses 3 and 4 (not proportional)."""
    chain = spring_mass_system()
    mass, stiffness = chain.mass, chain.stiffness_at(0.0)
    damping = rayleigh_damping(mass, stiffness, 0.05, 0.002)
    dashpot = np.zeros((7, 7))
    dashpot[np.ix_([2, 3], [2, 3])] = 0.5 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    damping = damping + dashpot
    if sparse:
        mass, stiffness, damping = (sp.csr_matrix(a) for a in (mass, stiffness, damping))
    return structure_system(mass, stiffness, loads, chain.u0, np.linspace(0.0, 1.0, 7), damping=damping)


def first_order_matrix(system: SecondOrderSystem) -> np.ndarray:
    mass = system.mass.toarray() if sp.issparse(system.mass) else system.mass
    stiffness = system.stiffness_at(system.t0)
    damping = system.damping.toarray() if sp.issparse(system.damping) else system.damping
    stiffness = stiffness.toarray() if sp.issparse(stiffness) else stiffness
    n = system.n
    return np.block([[np.zeros((n, n)), np.eye(n)], [-la.solve(mass, stiffness), -la.solve(mass, damping)]])


def test_every_integrator_gets_the_damped_oscillator():
    system = oscillator()
    times = np.linspace(0.0, 5.0, 501)
    exact = oscillator_response(times)
    assert np.max(np.abs(propagate_exact(system, times).u[0] - exact)) < 1e-13
    assert np.max(np.abs(integrate_adaptive(system, times, rtol=1e-11, atol=1e-14).u[0] - exact)) < 1e-9
    for method in ("Radau", "BDF"):  # implicit: the Jacobian carries -M^{-1} C
        run = integrate_adaptive(system, times, method=method, rtol=1e-8, atol=1e-11)
        assert np.max(np.abs(run.u[0] - exact)) < 1e-5


@pytest.mark.parametrize("integrator", [
    lambda s, h, k: newmark(s, h, k),
    lambda s, h, k: generalized_alpha(s, h, k, rho_inf=0.8),
], ids=["newmark", "generalized_alpha"])
def test_fixed_step_integrators_converge_at_second_order_with_damping(integrator):
    system = oscillator()
    errors = [abs(integrator(system, h, int(round(4.0 / h))).u[0, -1] - oscillator_response(4.0))
              for h in (0.02, 0.01, 0.005)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.9) and np.all(orders < 2.1)


@pytest.mark.parametrize("sparse", [False, True], ids=["dense", "sparse"])
def test_fixed_step_runs_converge_to_the_exact_damped_chain(sparse):
    system = damped_chain(sparse=sparse)
    exact = propagate_exact(damped_chain(), [1.0]).u[:, -1]
    errors = [np.max(np.abs(generalized_alpha(system, h, int(round(1.0 / h)), rho_inf=0.9).u[:, -1] - exact))
              for h in (0.004, 0.002)]
    assert 3.5 < errors[0] / errors[1] < 4.5


def test_zero_damping_reproduces_the_undamped_runs():
    undamped = spring_mass_system()
    zero = SecondOrderSystem(undamped.mass, undamped.stiffness_at(0.0), u0=undamped.u0, v0=undamped.v0,
                             damping=np.zeros((7, 7)))
    times = np.linspace(0.0, 2.0, 81)
    np.testing.assert_allclose(propagate_exact(zero, times).u, propagate_exact(undamped, times).u,
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(generalized_alpha(zero, 0.005, 400).u, generalized_alpha(undamped, 0.005, 400).u,
                               rtol=0, atol=1e-13)
    for method in ("path_derivatives", "ritz", "modal", "guyan"):
        basis = BASIS_METHODS[method](zero, 4).basis
        np.testing.assert_allclose(basis, BASIS_METHODS[method](undamped, 4).basis, rtol=0, atol=1e-12)


def test_energy_decays_at_the_rate_the_damping_dissipates():
    # d/dt (v^T M v + u^T K u) / 2 = -v^T C v: the energy never rises, and falls by the integral.
    system = damped_chain()
    times = np.linspace(0.0, 3.0, 3001)
    run = propagate_exact(system, times)
    energy = 0.5 * (np.sum(run.v * (system.mass @ run.v), axis=0) + np.sum(run.u * (system.stiffness_at(0.0) @ run.u),
                                                                         axis=0))
    power = np.sum(run.v * (system.damping @ run.v), axis=0)
    assert np.all(np.diff(energy) <= 1e-15 * energy[0])
    dissipated = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(times))])
    np.testing.assert_allclose(energy[0] - energy, dissipated, rtol=0, atol=1e-5 * energy[0])


def test_path_derivatives_are_the_derivatives_of_the_first_order_form():
    # y' = A y + b (constant load): y^(1) = A y0 + b, y^(k) = A^(k-1) y^(1); u^(k) is its upper half.
    load = np.linspace(1.0, 2.0, 7)
    system = SecondOrderSystem(damped_chain().mass, damped_chain().stiffness_at(0.0), load=load,
                               u0=damped_chain().u0, v0=damped_chain().v0, damping=damped_chain().damping)
    a = first_order_matrix(system)
    forcing = np.concatenate([np.zeros(7), la.solve(system.mass, load)])
    y = a @ np.concatenate([system.u0, system.v0]) + forcing
    expected = [system.u0, system.v0]
    for _ in range(4):
        expected.append(y[7:])
        y = a @ y
    candidates = _path_derivative_candidates(system, 0.0, system.u0, system.v0, None)
    for k, want in enumerate(expected):
        np.testing.assert_allclose(next(candidates), want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))


def test_path_derivatives_with_a_time_varying_load_match_the_taylor_series_of_the_response():
    system = damped_chain([(np.ones(7), Sine(3.0, 5.0))])
    selection = path_derivatives(system, 7)
    assert selection.basis.shape == (7, 7)
    derivatives = [next(c) for c in [_path_derivative_candidates(system, 0.0, system.u0, system.v0, None)]
                   for _ in range(10)]
    tau = 1e-3
    taylor = sum(d * tau**k / np.prod(np.arange(1, k + 1)) for k, d in enumerate(derivatives))
    reference = integrate_adaptive(system, [tau], rtol=1e-13, atol=1e-16).u[:, -1]
    assert np.max(np.abs(taylor - reference)) < 1e-12 * max(1.0, np.max(np.abs(reference)))


@pytest.mark.parametrize("form", ["standard", "mass_normalized"])
def test_projection_is_exact_at_m_equals_n_and_depends_only_on_the_span(form):
    system = damped_chain([(np.ones(7), Sine(2.0, 4.0))])
    grid_times = np.linspace(0.0, 1.0, 21)
    full = integrate_adaptive(system, grid_times, rtol=1e-12, atol=1e-15)
    rotation = la.qr(np.random.default_rng(4).standard_normal((7, 7)))[0]
    whole = project(system, rotation, form)
    assert whole.system.damped
    reduced = integrate_adaptive(whole.system, grid_times, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(whole.reconstruct(reduced.u), full.u, rtol=0, atol=1e-9 * np.abs(full.u).max())
    basis = np.random.default_rng(5).standard_normal((7, 3))
    mixed = basis @ np.array([[1.0, 2.0, 0.0], [0.0, 1.0, 3.0], [1.0, 0.0, 1.0]])
    first, second = (project(system, b, form) for b in (basis, mixed))
    runs = [integrate_adaptive(m.system, grid_times, rtol=1e-12, atol=1e-15) for m in (first, second)]
    np.testing.assert_allclose(first.reconstruct(runs[0].u), second.reconstruct(runs[1].u), rtol=0,
                               atol=1e-9 * np.abs(full.u).max())


def test_the_residual_indicator_is_zero_for_the_whole_space_and_sees_the_damping_force():
    system = damped_chain()
    model = project(system, np.eye(7))
    reduced = propagate_exact(model.system, np.linspace(0.0, 1.0, 11))
    assert np.all(residual_indicator(system, model, reduced) < 1e-12)
    # Dropping C from the reduced model leaves C Q c' as residual.
    undamped = SecondOrderSystem(model.system.mass, model.system.stiffness_at(0.0), u0=model.system.u0,
                                 v0=model.system.v0)
    wrong = propagate_exact(undamped, np.linspace(0.0, 1.0, 11))
    assert np.max(residual_indicator(system, model, wrong)[1:]) > 1e-3


def test_growing_modes_of_the_damped_pencil():
    stiffness, mass = np.diag([1.0, 4.0]), np.eye(2)
    assert not has_growing_modes(stiffness, mass, 0.1 * np.eye(2))
    assert has_growing_modes(stiffness, mass, -0.1 * np.eye(2))
    # Non-symmetric reduced matrices (the mass-normalised form): against the eigenvalues of another
    # linearisation of s^2 M + s C + K, the generalised problem s [[C, M], [M, 0]] + [[K, 0], [0, -M]].
    rng = np.random.default_rng(2)
    verdicts = []
    for _ in range(40):
        k = np.diag(rng.uniform(1.0, 10.0, 3)) + 0.3 * rng.standard_normal((3, 3))
        c = 0.5 * rng.standard_normal((3, 3))
        m = np.eye(3) + 0.1 * np.diag(rng.uniform(0.0, 1.0, 3))
        pencil_a = np.block([[k, np.zeros((3, 3))], [np.zeros((3, 3)), -m]])
        pencil_b = np.block([[c, m], [m, np.zeros((3, 3))]])
        rates = la.eigvals(-pencil_a, pencil_b)  # s with (s B + A) x = 0
        grows = bool(np.any(rates.real > 1e-9 * np.max(np.abs(rates))))
        assert has_growing_modes(k, m, c) == grows
        verdicts.append(grows)
    assert 0 < sum(verdicts) < len(verdicts)  # both kinds drawn


@pytest.mark.parametrize("method", ["snapshots", "path_derivatives", "modal", "ritz", "guyan"])
def test_a_windowed_reduced_run_of_a_damped_system_is_exact_at_m_equals_n(method):
    system = damped_chain([(np.ones(7), Sine(2.0, 4.0))])
    grid = TimeGrid(0.01, 100)
    full = simulate_full(system, grid)
    run = simulate_reduced(system, method, 7, grid, T=0.5, dt=0.01)
    # Measured 1.7e-10 to 2.9e-10 of the peak (the integrators' tolerances; m = 6 errs by 4e-2 to 2e-1):
    # a 10x margin.
    np.testing.assert_allclose(run.u, full.u, rtol=0, atol=3e-9 * np.abs(full.u).max())


def test_the_flop_model_charges_the_damping_product():
    damped, undamped = damped_chain(), spring_mass_system()
    assert damped.acceleration_flops() == (undamped.acceleration_flops() + damped.damping_apply_flops
                                           + flops.vector_op(7))
    assert damped.damping_apply_flops == flops.matvec(damped.damping) > 0
    # Newmark (sparse: the stepping loop): one product with C per step beside the undamped step's work.
    steps, sparse = 50, damped_chain(sparse=True)
    plain = SecondOrderSystem(sparse.mass, sparse.stiffness_at(0.0), u0=sparse.u0, v0=sparse.v0)
    extra = newmark(sparse, 0.01, steps).flops - newmark(plain, 0.01, steps).flops
    damped = sparse
    assert extra == (steps + 1) * (damped.damping_apply_flops + flops.vector_op(7))


def test_acceleration_of_a_damped_system_needs_the_velocity():
    system = damped_chain()
    with pytest.raises(ValueError, match="v .* required"):
        system.acceleration(0.0, system.u0)
    np.testing.assert_allclose(system.mass @ system.acceleration(0.0, system.u0, system.v0),
                               -system.stiffness_at(0.0) @ system.u0 - system.damping @ system.v0, atol=1e-12)


def test_bad_damping_is_named():
    chain = spring_mass_system()
    mass, stiffness = chain.mass, chain.stiffness_at(0.0)
    with pytest.raises(ValueError, match=r"^damping: not symmetric"):
        check_structure(mass, stiffness, damping=np.triu(np.ones((7, 7))))
    with pytest.raises(ValueError, match=r"^damping: not positive semi-definite \(C \+ sigma M"):
        check_structure(mass, stiffness, damping=np.diag([1.0] * 6 + [0.0]) - 0.5 * np.ones((7, 7)))
    with pytest.raises(ValueError, match=r"^damping: must be 7 x 7"):
        check_structure(mass, stiffness, damping=np.eye(6))
    with pytest.raises(ValueError, match=r"^beta = -0.1: a Rayleigh coefficient"):
        rayleigh_damping(mass, stiffness, 0.1, -0.1)
    with pytest.raises(ValueError, match="damping must have shape"):
        SecondOrderSystem(mass, stiffness, damping=np.eye(3))
