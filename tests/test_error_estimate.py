"""The energy-norm error bound of windowed reduced runs (reducedbasis.error_estimate)."""

import warnings

import numpy as np
import pytest

from reducedbasis.error_estimate import companion_size, energy_error, error_bound, hierarchical_bound, output_factor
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


@pytest.fixture(scope="module")
def crane_case():
    """The paper's crane, its system, a 1 s grid and a tight unreduced run on it."""
    crane = Crane()
    system = crane.system()
    grid = TimeGrid(0.005, 200)
    return crane, system, grid, integrate_adaptive(system, grid.times, rtol=1e-12, atol=1e-14)


@pytest.fixture(scope="module")
def crane_hierarchy(crane_case):
    """On the crane case: a run of 4 path derivatives, its companion and their hierarchical bound."""
    _, system, grid, _ = crane_case
    run = simulate_reduced(system, "path_derivatives", 4, grid, T=0.4, dt=0.01)
    companion = simulate_reduced(system, "path_derivatives", companion_size(4, system.n), grid, T=0.4, dt=0.01)
    return run, companion, hierarchical_bound(system, run, companion)


def test_the_bound_holds_on_the_crane_with_its_time_varying_stiffness(crane_case):
    crane, system, grid, reference = crane_case
    run = simulate_reduced(system, "snapshots", 7, grid, T=0.4, dt=0.01)
    bound = error_bound(system, run)
    true = energy_error(system, grid.times, reference.u, reference.v, run.u, run.v)
    resolved = true > 1e-6 * np.max(true)  # below: the integrators' tolerances, not the basis
    assert np.all(bound.energy[resolved] >= true[resolved])
    assert bound.growth[-1] > 1.0  # K(q(t)) pumps energy: the Gronwall factor enters (1.4 at 1 s)
    # The tip (the norm of the tip node's two DOF) is bounded through the output factor.
    rows = np.zeros((2, system.n))
    rows[0, -2] = rows[1, -1] = 1.0
    tip_error = np.abs(crane.tip_displacement(reference.u) - crane.tip_displacement(run.u))
    factors = np.array([output_factor(system, rows, t) for t in grid.times])
    assert np.all(bound.output(factors)[resolved] >= tip_error[resolved])


def test_the_bound_of_a_remembering_crane_is_the_same_to_the_last_bit(crane_case, crane_hierarchy):
    _, system, grid, reference = crane_case
    run, companion, bound = crane_hierarchy  # bound: hierarchical_bound(system, run, companion)
    remembering = system.remembering()
    # The hierarchical bound bounds the run and then the companion at the same times: the second
    # reads every K^(k)(t), p^(k)(t) and kappa(t) the first kept.
    np.testing.assert_array_equal(hierarchical_bound(remembering, run, companion).energy, bound.energy)
    assert any(key[0] == "kappa" for key in remembering._remembered)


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


def test_a_cap_restarts_the_bound_which_then_grows_from_it_by_the_residual():
    # The constant out-of-basis load of the test above: a cap of 0 at t = 1 s (a perfect second bound
    # there) restarts both bounds, so afterwards the bound is min(f (t - 1), 2 f / sqrt(k2)).
    f, k2 = 0.7, 9.0
    system = SecondOrderSystem(np.eye(2), np.diag([1.0, k2]), load=np.array([0.0, f]))
    grid = TimeGrid(0.01, 300)
    run = simulate_reduced(system, "modal", 1, grid, T=3.0)
    cap = np.full(grid.times.size, np.inf)
    cap[100] = 0.0
    bound = error_bound(system, run, cap=cap).energy
    plain = error_bound(system, run).energy
    t, peak = grid.times, 2 * f / np.sqrt(k2)
    np.testing.assert_allclose(bound[:100], plain[:100], rtol=1e-12)
    np.testing.assert_allclose(bound[100:], np.minimum(f * (t[100:] - 1.0), peak), rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="cap must hold one non-negative number per output time"):
        error_bound(system, run, cap=cap[:-1])
    with pytest.raises(ValueError, match="cap must hold"):
        error_bound(system, run, cap=np.full(t.size, np.nan))


def test_the_hierarchical_bound_adds_the_computed_difference_and_the_companions_bound():
    # Three decoupled free modes; the run holds the first, the companion the first two. The run's error is
    # the free vibration of modes 2 and 3, each of constant energy E2, E3; the companion's is mode 3's.
    # So ||w - u~||_E = E2 and the companion's bound is E3 (exact, no residual): together E2 + E3, above
    # the run's own bound, which is exact here (no residual, the start error carried): sqrt(E2^2 + E3^2).
    # On the output |u_3| the companion wins: its gap is 0, what is left is mode 3's E3 / omega_3.
    system = SecondOrderSystem(np.eye(3), np.diag([4.0, 25.0, 64.0]), u0=[1.0, 0.3, 0.1], v0=[0.0, 0.5, -0.2])
    grid = TimeGrid(0.01, 200)
    run = simulate_reduced(system, "modal", 1, grid, T=0.5)
    companion = simulate_reduced(system, "modal", 2, grid, T=0.5)
    bound = hierarchical_bound(system, run, companion)
    e2, e3 = np.hypot(0.5, 5 * 0.3), np.hypot(0.2, 8 * 0.1)
    np.testing.assert_allclose(bound.difference, e2, rtol=1e-9)
    np.testing.assert_allclose(bound.companion.energy, e3, rtol=1e-12)
    np.testing.assert_allclose(bound.energy, np.hypot(e2, e3), rtol=1e-9)
    rows = np.array([[0.0, 0.0, 1.0]])
    gap = np.abs(rows @ companion.u - rows @ run.u)[0]
    np.testing.assert_allclose(bound.output(output_factor(system, rows), gap), e3 / 8, rtol=1e-12)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(("method", "m"), [("snapshots", 2), ("path_derivatives", 3), ("ritz", 3)])
def test_the_hierarchical_bound_is_an_upper_bound_below_the_runs_own_on_random_constant_systems(seed, method, m):
    system = _random_system(seed)
    grid = TimeGrid(0.002, 500)
    run = simulate_reduced(system, method, m, grid, T=0.25, dt=0.01)
    companion = simulate_reduced(system, method, companion_size(m, system.n), grid, T=0.25, dt=0.01)
    full = simulate_full(system, grid)
    true = energy_error(system, grid.times, full.u, full.v, run.u, run.v)
    bound = hierarchical_bound(system, run, companion)
    assert np.all(bound.energy >= true - 1e-10), np.min(bound.energy - true)
    assert np.all(bound.energy <= error_bound(system, run).energy * (1 + 1e-12))
    assert np.all(bound.energy <= bound.difference + bound.companion.energy + 1e-12)


def test_a_companion_with_every_vector_makes_the_bound_the_error():
    # A companion of n vectors is the unreduced run (to the reduced integrator's tolerance): its bound is
    # ~0 and the hierarchical bound is the computed error itself.
    system = _random_system(3)
    grid = TimeGrid(0.002, 500)
    run = simulate_reduced(system, "snapshots", 2, grid, T=0.25, dt=0.01)
    companion = simulate_reduced(system, "modal", system.n, grid, T=0.25)
    full = simulate_full(system, grid)
    true = energy_error(system, grid.times, full.u, full.v, run.u, run.v)
    bound = hierarchical_bound(system, run, companion)
    resolved = true > 1e-6 * np.max(true)
    np.testing.assert_allclose(bound.energy[resolved], true[resolved], rtol=1e-6)
    assert np.max(error_bound(system, run).energy[resolved] / true[resolved]) > 1.5  # the run's own: not tight


def test_the_hierarchical_bound_holds_on_the_crane_and_is_far_tighter_at_small_sizes(crane_case, crane_hierarchy):
    crane, system, grid, reference = crane_case
    run, companion, bound = crane_hierarchy
    true = energy_error(system, grid.times, reference.u, reference.v, run.u, run.v)
    resolved = true > 1e-6 * np.max(true)
    assert np.all(bound.energy[resolved] >= true[resolved])
    plain = error_bound(system, run).energy
    # (0.46 times as pessimistic on this 1 s grid, 0.36 on 2 s)
    assert np.median(bound.energy[resolved] / true[resolved]) < 0.7 * np.median(plain[resolved] / true[resolved])
    rows = crane.tip_rows()
    tip_error = np.abs(crane.tip_displacement(reference.u) - crane.tip_displacement(run.u))
    gap = np.abs(crane.tip_displacement(companion.u) - crane.tip_displacement(run.u))
    factors = np.array([output_factor(system, rows, t) for t in grid.times])
    assert np.all(bound.output(factors, gap)[resolved] >= tip_error[resolved])


def test_companions_the_bound_cannot_use_are_refused():
    system = _random_system(0)
    grid = TimeGrid(0.01, 100)
    run = simulate_reduced(system, "snapshots", 2, grid, T=0.5, dt=0.01)
    shorter = simulate_reduced(system, "snapshots", 4, TimeGrid(0.01, 50), T=0.5, dt=0.01)
    with pytest.raises(ValueError, match="companion must have the run's output times"):
        hierarchical_bound(system, run, shorter)
    output_only = simulate_reduced(system, "modal", 4, grid, T=0.5, output=np.eye(6)[:1])
    with pytest.raises(ValueError, match="companion must hold full states"):
        hierarchical_bound(system, run, output_only)
    backtracked = simulate_reduced(system, "snapshots", 4, grid, T=0.5, dt=0.01, backtrack=0.1)
    with pytest.raises(ValueError, match="companion.backtrack"):
        hierarchical_bound(system, run, backtracked)
    assert companion_size(2, 6) == 4 and companion_size(5, 6) == 6
    with pytest.raises(ValueError, match=r"companion_size needs whole numbers 1 <= m <= n, got m = 7, n = 6"):
        companion_size(7, 6)
    with pytest.raises(ValueError, match="companion_size needs whole numbers"):
        companion_size(2.5, 6)
    bound = hierarchical_bound(system, run, simulate_reduced(system, "snapshots", 4, grid, T=0.5, dt=0.01))
    with pytest.raises(ValueError, match="gap must hold one non-negative number per output time"):
        bound.output(1.0, np.zeros(3))
    with pytest.raises(ValueError, match="gap must hold"):
        bound.output(1.0, np.full(grid.times.size, -1.0))
