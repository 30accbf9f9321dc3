"""The energy-norm error bound of windowed reduced runs (reducedbasis.error_estimate)."""

import warnings

import numpy as np
import pytest

from reducedbasis.error_estimate import energy_error, error_bound, output_factor
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.models.crane import Crane
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import GrowingModeWarning, simulate_full, simulate_reduced


def test_the_bound_is_exact_when_the_error_is_a_free_mode_outside_the_basis():
    # Two decoupled modes, the basis holds the first: the reduced run is the first mode exactly, the
    # residual is zero and the error is the second mode's free vibration, of constant energy.
    system = SecondOrderSystem(np.eye(2), np.diag([4.0, 25.0]), u0=[1.0, 0.3], v0=[0.0, 0.5])
    grid = TimeGrid(0.01, 200)
    run = simulate_reduced(system, "modal", 1, grid, T=0.5)
    full = simulate_full(system, grid)
    bound = error_bound(system, run)
    true = energy_error(system, grid.times, full.u, full.v, run.u, run.v)
    np.testing.assert_allclose(true, np.sqrt(0.5**2 + 25.0 * 0.3**2), rtol=1e-12)
    np.testing.assert_allclose(bound.energy, true, rtol=1e-12)
    assert np.all(bound.residual < 1e-12)


def test_an_out_of_basis_load_is_bounded_by_its_residual_integral_then_by_its_static_response():
    # M = I, K = diag(k1, k2), p = f e2 constant, basis e1, at rest: the reduced solution stays zero,
    # rho = f e2. The error is the second mode's step response,
    # ||e||_E = 2 f / sqrt(k2) |sin(omega_2 t / 2)|. The residual integral bounds it by f t (tangent at
    # t = 0); the quasi-static split e = s + (e - s), s = K^-1 rho = f / k2 e2 constant, by
    # ||s||_E + ||s(0)||_E = 2 f / sqrt(k2): the true error's peak. The bound is the smaller of the two.
    f, k2 = 0.7, 9.0
    system = SecondOrderSystem(np.eye(2), np.diag([1.0, k2]), load=np.array([0.0, f]))
    grid = TimeGrid(0.01, 300)
    run = simulate_reduced(system, "modal", 1, grid, T=3.0)
    bound = error_bound(system, run)
    peak = 2 * f / np.sqrt(k2)
    np.testing.assert_allclose(bound.energy, np.minimum(f * grid.times, peak), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(bound.static, f / np.sqrt(k2), rtol=1e-12)
    true = peak * np.abs(np.sin(np.sqrt(k2) * grid.times / 2))
    full = simulate_full(system, grid)
    np.testing.assert_allclose(energy_error(system, grid.times, full.u, full.v, run.u, run.v), true,
                               rtol=1e-6, atol=1e-9)
    assert np.all(bound.energy >= true - 1e-12)
    assert np.max(true) == pytest.approx(np.max(bound.energy), rel=1e-4)  # reached at the peaks


def test_a_slow_load_outside_the_basis_is_bounded_by_its_static_response_not_by_its_integral():
    # A load ramped up slowly (p = f t / t1 e2) outside the basis: the error follows it quasi-statically,
    # e ~ K^-1 p, and the quasi-static split keeps the bound within a few times that, while the
    # residual integral f t^2 / (2 t1) grows far beyond it.
    f, k2, t1 = 0.7, 400.0, 1.0
    ramp = np.array([0.0, f / t1])
    system = SecondOrderSystem(np.eye(2), np.diag([1.0, k2]), load=lambda t: ramp * t,
                               load_derivative=lambda t, order: ramp if order == 1 else np.zeros(2))
    grid = TimeGrid(0.01, 300)
    run = simulate_reduced(system, "modal", 1, grid, T=3.0)
    full = integrate_adaptive(system, grid.times, rtol=1e-12, atol=1e-14)
    true = energy_error(system, grid.times, full.u, full.v, run.u, run.v)
    bound = error_bound(system, run)
    late = grid.times > 0.5
    assert np.all(bound.energy >= true - 1e-12)
    assert np.max(bound.energy[late] / true[late]) < 3.0
    assert f * grid.times[-1] ** 2 / (2 * t1) > 20 * true[-1]  # the residual integral alone: 30x at 3 s


def _random_system(seed: int) -> SecondOrderSystem:
    rng = np.random.default_rng(seed)
    n = 6
    a = rng.standard_normal((n, n))
    mass = a @ a.T / n + np.eye(n)
    b = rng.standard_normal((n, n))
    stiffness = 50.0 * (b @ b.T / n + 0.1 * np.eye(n))
    c = rng.standard_normal((n, 2))
    damping = 0.2 * c @ c.T if seed % 2 else None
    return SecondOrderSystem(mass, stiffness, u0=rng.standard_normal(n), v0=rng.standard_normal(n),
                             damping=damping)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(("method", "m"), [("snapshots", 2), ("path_derivatives", 3), ("modal", 2), ("ritz", 3)])
@pytest.mark.parametrize("form", ["standard", "mass_normalized"])
def test_the_bound_is_an_upper_bound_on_random_constant_systems(seed, method, m, form):
    system = _random_system(seed)
    grid = TimeGrid(0.002, 500)
    with warnings.catch_warnings():  # a mass-normalised window may grow: the bound holds all the same
        warnings.simplefilter("ignore", GrowingModeWarning)
        run = simulate_reduced(system, method, m, grid, T=0.25, dt=0.01, form=form)
    full = simulate_full(system, grid)
    true = energy_error(system, grid.times, full.u, full.v, run.u, run.v)
    bound = error_bound(system, run)
    assert np.all(bound.energy >= true - 1e-10), np.min(bound.energy - true)
    assert np.all(bound.growth == 1.0)


def test_the_bound_holds_on_the_crane_with_its_time_varying_stiffness():
    crane = Crane()
    system = crane.system()
    grid = TimeGrid(0.005, 400)
    reference = integrate_adaptive(system, grid.times, rtol=1e-12, atol=1e-14)
    run = simulate_reduced(system, "snapshots", 7, grid, T=0.4, dt=0.01)
    bound = error_bound(system, run)
    true = energy_error(system, grid.times, reference.u, reference.v, run.u, run.v)
    resolved = true > 1e-6 * np.max(true)  # below: the integrators' tolerances, not the basis
    assert np.all(bound.energy[resolved] >= true[resolved])
    assert bound.growth[-1] > 1.0  # K(q(t)) pumps energy: the Gronwall factor enters
    # The tip (the norm of the tip node's two DOF) is bounded through the output factor.
    rows = np.zeros((2, system.n))
    rows[0, -2] = rows[1, -1] = 1.0
    tip_error = np.abs(crane.tip_displacement(reference.u) - crane.tip_displacement(run.u))
    factors = np.array([output_factor(system, rows, t) for t in grid.times])
    assert np.all(bound.output(factors)[resolved] >= tip_error[resolved])


def test_output_factor_is_the_compliance_of_the_output():
    system = SecondOrderSystem(np.eye(3), np.diag([4.0, 1.0, 9.0]))
    assert output_factor(system, np.eye(3)) == pytest.approx(1.0)  # 1 / sqrt(lambda_min K)
    assert output_factor(system, [0.0, 0.0, 1.0]) == pytest.approx(1 / 3)
    free = SecondOrderSystem(np.eye(2), np.array([[1.0, -1.0], [-1.0, 1.0]]))
    with pytest.raises(ValueError, match="not positive definite"):
        output_factor(free, np.eye(2))


def test_systems_outside_the_bounds_assumptions_are_refused():
    # Negative damping feeds energy into the error: the "bound" would be wrong, so it is refused.
    grid = TimeGrid(0.01, 100)
    pumped = SecondOrderSystem(np.eye(2), np.diag([4.0, 25.0]), u0=[1.0, 0.3], damping=np.diag([0.0, -0.2]))
    run = simulate_reduced(pumped, "modal", 1, grid, T=0.5)
    with pytest.raises(ValueError, match="system.damping: not positive semi-definite"):
        error_bound(pumped, run)
    free = SecondOrderSystem(np.eye(2), np.array([[1.0, -1.0], [-1.0, 1.0]]), u0=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"K\(t0 = 0 s\) is not positive definite"):
        error_bound(free, simulate_reduced(free, "snapshots", 1, grid, T=0.5, dt=0.01))


def test_runs_the_bound_does_not_cover_are_refused():
    system = _random_system(0)
    grid = TimeGrid(0.01, 100)
    output_only = simulate_reduced(system, "modal", 2, grid, T=0.5, output=np.eye(6)[:1])
    with pytest.raises(ValueError, match="full states"):
        error_bound(system, output_only)
    backtracked = simulate_reduced(system, "snapshots", 2, grid, T=0.5, dt=0.01, backtrack=0.1)
    with pytest.raises(ValueError, match="backtrack"):
        error_bound(system, backtracked)


def test_a_load_given_without_its_derivatives_gets_the_residual_integral_alone():
    # The quasi-static part needs p' and p''; without them the bound is the residual integral, here f t^2 / 2
    # in upper sums (the reduced solution stays zero, rho = p = f t e2).
    f, k2 = 0.7, 400.0
    ramp = np.array([0.0, f])
    system = SecondOrderSystem(np.eye(2), np.diag([1.0, k2]), load=lambda t: ramp * t)
    grid = TimeGrid(0.01, 300)
    run = simulate_reduced(system, "modal", 1, grid, T=3.0)
    bound = error_bound(system, run)
    t, h = grid.times, grid.step
    np.testing.assert_allclose(bound.energy, f * t * (t + h) / 2, rtol=1e-12, atol=1e-15)
    assert np.all(bound.static == 0.0)
