"""The error bound from quantities projected once per window, against the bound formed with products of order n."""

from math import factorial

import numpy as np
import pytest
import scipy.linalg as la

from reducedbasis.active_growth import ActiveGrowthRate
from reducedbasis.affine_terms import AffineLoad, AffineStiffness
from reducedbasis.controlled import default_estimator, simulate_controlled
from reducedbasis.error_estimate import _kappa_value
from reducedbasis.flops import FlopCounter
from reducedbasis.grid import TimeGrid
from reducedbasis.linalg import HalfCholesky
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.space_crane import SpaceCrane
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.projected_residual import ResidualDirections, projectable, time_functions
from reducedbasis.projection import project
from reducedbasis.residual import WindowResidual
from reducedbasis.spans import TransformedColumns
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import growing_modes_unwarned


def _harmonic_series(frequency: float, phase: float, t: float, order: int) -> np.ndarray:
    """Normalised Taylor coefficients of ``cos(frequency t + phase)`` about ``t``, orders 0..order."""
    return np.array([frequency**k * np.cos(frequency * t + phase + k * np.pi / 2) / factorial(k)
                     for k in range(order + 1)])


def random_affine_system(seed: int, damped: bool) -> SecondOrderSystem:
    """``K(t) = K_c + sum_j k_j (A_j g_j)(A_j g_j)^T`` with turning unit directions ``g_j``, ``p = P phi(t)``."""
    rng = np.random.default_rng(seed)
    n, terms = 9, 3
    base = rng.standard_normal((n, n))
    constant = base @ base.T + n * np.eye(n)
    mass = np.diag(rng.uniform(1.0, 2.0, n))
    vectors = np.zeros((n, 2 * terms))
    vectors[:4] = rng.standard_normal((4, 2 * terms))  # four active DOF
    weights = rng.uniform(5.0, 10.0, terms)
    omega = rng.uniform(0.5, 2.0, terms)

    def directions(t):
        return np.column_stack([np.cos(omega * t), np.sin(omega * t)])

    def outer_series(t, order):  # g g^T = [[1 + cos 2wt, sin 2wt], [sin 2wt, 1 - cos 2wt]] / 2
        out = np.zeros((order + 1, terms, 2, 2))
        for j in range(terms):
            cosine = _harmonic_series(2 * omega[j], 0.0, t, order)
            sine = _harmonic_series(2 * omega[j], -np.pi / 2, t, order)
            out[:, j, 0, 0], out[:, j, 1, 1] = 0.5 * cosine, -0.5 * cosine
            out[:, j, 0, 1] = out[:, j, 1, 0] = 0.5 * sine
            out[0, j, 0, 0] += 0.5
            out[0, j, 1, 1] += 0.5
        return out

    stiffness = AffineStiffness(constant, vectors, weights, directions, outer_series=outer_series)
    frequencies = np.array([1.3, 0.7])
    load = AffineLoad(rng.standard_normal((n, 2)), lambda t: np.cos(frequencies * t),
                      weight_series=lambda t, order: np.column_stack(
                          [_harmonic_series(w, 0.0, t, order) for w in frequencies]))
    damping = 0.02 * constant + 0.1 * mass if damped else None
    return SecondOrderSystem(mass, stiffness, load, u0=rng.standard_normal(n), damping=damping)


def constant_with_affine_load(damped: bool) -> SecondOrderSystem:
    """A constant K (projected as a matrix, its load as a callable) with an affine load."""
    affine = random_affine_system(3, damped)
    stiffness = affine.affine_stiffness.constant
    return SecondOrderSystem(affine.mass, stiffness, affine.affine_load, u0=affine.u0, damping=affine.damping)


SYSTEMS = {
    "affine": lambda: random_affine_system(1, damped=False),
    "constant K, affine load": lambda: constant_with_affine_load(damped=False),
    "constant K, affine load, damped": lambda: constant_with_affine_load(damped=True),
    "affine, damped": lambda: random_affine_system(2, damped=True),
    "crane": lambda: Crane().system(),
    "crane of 3 sections": lambda: Crane(CraneParameters.scaled(3)).system(),
    "chain": spring_mass_system,
    "chain, damped": lambda: SecondOrderSystem(spring_mass_system().mass, spring_mass_system().stiffness_at(0.0),
                                               u0=spring_mass_system().u0,
                                               damping=0.05 * spring_mass_system().stiffness_at(0.0)),
}


def _states(system, model, times, rng):
    """Random reduced states and the accelerations of the window's reduced equations."""
    m = model.basis.shape[1]
    c, c_dot = rng.standard_normal((m, times.size)), rng.standard_normal((m, times.size))
    c_ddot = np.column_stack([model.system.acceleration(float(t), c[:, j], c_dot[:, j]) for j, t in enumerate(times)])
    return c, c_dot, c_ddot


@pytest.mark.parametrize("form", ["standard", "mass_normalized"])
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_the_projected_terms_are_the_direct_ones(name, form):
    system = SYSTEMS[name]()
    rng = np.random.default_rng(5)
    times = np.array([0.1, 0.45, 1.3])
    for m in (3, system.n - 2):
        basis = la.qr(rng.standard_normal((system.n, m)), mode="economic")[0]
        model = project(system, basis, form, t0=0.0)
        c, c_dot, c_ddot = _states(system, model, times, rng)
        counter = FlopCounter()
        projected = ResidualDirections(system, counter).window(model, counter).evaluate(times, c, c_dot, c_ddot)
        direct = WindowResidual(system, basis, form, FlopCounter(), system.effective_solver(0.0, 1.0)).evaluate(
            times, c, c_dot, c_ddot)
        for field in ("rate", "static", "drive"):
            np.testing.assert_allclose(getattr(projected, field), getattr(direct, field), rtol=1e-11,
                                       err_msg=f"{field}, m = {m}")
        for k in range(times.size):
            s, s_dot = projected.state(k)
            np.testing.assert_allclose(s, direct.s[:, k], rtol=0, atol=1e-11 * np.max(np.abs(direct.s)))
            np.testing.assert_allclose(s_dot, direct.s_dot[:, k], rtol=0, atol=1e-11 * np.max(np.abs(direct.s_dot)))
        assert counter["solve"] > 0


@pytest.mark.parametrize("name", ["chain", "chain, damped", "affine"])
def test_the_reduced_jerk_and_snap_are_charged_the_products_they_make(name):
    """Per sample and order o = 1, 2 of ``M_r c^(o+2) = p_r^(o) - sum_l binom(o, l) K_r^(l) c^(o-l) - C_r c^(o+1)``.

    A constant ``K_r`` is one product (its derivatives vanish: nothing is multiplied), ``C_r``
    one, the load's projection one, ``M_r`` one solve; the rank-one terms go through their
    factors: ``R_j^T c^(l)`` once for each ``l``, the o + 1 Leibniz terms of d x d, ``L_j`` once.
    (Before, each order was charged o + 2 products of order m, and the rank-one terms' blocks
    were formed and not charged.)
    """
    system = SYSTEMS[name]()
    rng = np.random.default_rng(7)
    times = np.array([0.2, 0.9, 1.4])
    m, k = 4, times.size
    basis = la.qr(rng.standard_normal((system.n, m)), mode="economic")[0]
    model = project(system, basis, "standard", t0=0.0)
    c, c_dot, c_ddot = _states(system, model, times, rng)
    counter = FlopCounter()
    window = ResidualDirections(system, counter).window(model, counter)
    functions = time_functions(system, times, 2, FlopCounter())
    before = counter["solve"]
    derivatives = window._reduced_derivatives(functions, c, c_dot, c_ddot, 3)
    expected = 0.0
    terms = model.system.affine_stiffness
    for order in (1, 2):
        step = 2 * m * m + 2 * m + 2 * m * m  # K_r c^(o), its subtraction, the solve with M_r
        if system.damped:
            step += 2 * m * m + 2 * m
        if window.reduced_load is not None:  # p_r^(o): the load vectors' projection times the weights' derivative
            step += 2 * m * window.reduced_load.shape[1] + 2 * m
        if terms is not None:
            pieces, d, a = terms.n_terms * terms.d, terms.d, terms.active.size
            step += (order + 1) * (2 * pieces * d + 2 * pieces) + 2 * a * pieces + 2 * a
        expected += k * step
    if terms is not None:
        expected += k * 3 * 2 * pieces * a  # R_j^T c^(l), l = 0, 1, 2
    assert counter["solve"] - before == expected
    assert len(derivatives) == 5 and all(np.all(np.isfinite(x)) for x in derivatives)
    before = counter["solve"]  # x alone (no quasi-static part): no jerk or snap is made, nothing is charged
    assert len(window._reduced_derivatives(functions, c, c_dot, c_ddot, 1)) == 3
    assert counter["solve"] == before


def test_matrix_terms_leave_the_residual_integral_alone():
    """The space crane's K(t) has matrix terms: the residual is projected, its quasi-static part is not."""
    system = SpaceCrane().system()
    rng = np.random.default_rng(2)
    basis = la.qr(rng.standard_normal((system.n, 6)), mode="economic")[0]
    model = project(system, basis, "standard", t0=0.0)
    times = np.array([1.0, 7.5])
    c, c_dot, c_ddot = _states(system, model, times, rng)
    counter = FlopCounter()
    projected = ResidualDirections(system, counter).window(model, counter).evaluate(times, c, c_dot, c_ddot)
    direct = WindowResidual(system, basis, "standard", FlopCounter(), system.effective_solver(0.0, 1.0)).evaluate(
        times, c, c_dot, c_ddot)
    np.testing.assert_allclose(projected.rate, direct.rate, rtol=1e-11)
    assert not projected.split and np.all(projected.static == 0) and np.all(np.isinf(projected.drive))


def test_a_norm_small_against_its_parts_keeps_its_digits_where_a_gram_form_loses_them():
    """``x = a - (a - eps b)``: the Gram form's error grows as the result shrinks; the triangle's does not."""
    rng = np.random.default_rng(3)
    n = 40
    mass = np.diag(rng.uniform(1.0, 3.0, n))
    half = HalfCholesky(mass)
    a, b = rng.standard_normal(n), rng.standard_normal(n)
    exact_b = np.sqrt(b @ np.linalg.solve(mass, b))
    scale = 2 * np.sqrt(a @ np.linalg.solve(mass, a))
    gram_errors, triangle_errors = [], []  # relative to the scale of the parts
    sizes = 10.0 ** -np.arange(2, 12, 2)
    for size in sizes:
        columns = np.column_stack([a, a - size * b])
        transformed = TransformedColumns(n)
        transformed.extend(half.inverse_transpose(columns))
        transformed.factor()
        z = np.array([[1.0], [-1.0]])
        gram = columns.T @ np.linalg.solve(mass, columns)
        gram_value = np.sqrt(max((z.T @ gram @ z).item(), 0.0))
        truth = size * exact_b
        gram_errors.append(abs(gram_value - truth) / scale)
        triangle_errors.append(abs(transformed.norms(z)[0] - truth) / scale)
    relative = sizes * exact_b / scale  # the norm against the scale of its parts
    # the triangle: the round-off of forming x itself, eps times the scale of its parts, at every size
    assert max(triangle_errors) < 100 * np.finfo(float).eps
    # the Gram form: sqrt(eps) times the scale; at 1e-8 of the scale no digit is left (measured: 5e-9 of 5e-9)
    assert gram_errors[1] / relative[1] > 1e-9 and gram_errors[3] / relative[3] > 0.5
    assert triangle_errors[3] / relative[3] < 1e-6


@pytest.mark.parametrize("name", ["affine", "crane", "crane of 3 sections"])
def test_the_growth_rate_on_the_active_dof_is_the_pencil_of_order_n(name):
    system = SYSTEMS[name]()
    rate = ActiveGrowthRate(system)
    values = [(rate(t), _kappa_value(system, t)) for t in np.linspace(0.05, 1.9, 7)]
    assert any(expected > 0 for _, expected in values)
    for value, expected in values:
        assert value == pytest.approx(expected, rel=1e-9, abs=1e-12)


GRID = TimeGrid(0.005, 200)


@pytest.mark.parametrize(("name", "schedule"), [("crane", {"period": 0.2}), ("chain, damped", {"period": 0.1}),
                                                 ("affine, damped", {"period": 0.25})])
def test_projected_and_direct_runs_carry_the_same_bound(name, schedule):
    system = SYSTEMS[name]()
    with growing_modes_unwarned():
        runs = {estimator: simulate_controlled(system, "snapshots", 4, GRID, dt=0.01, estimator=estimator, **schedule)
                for estimator in ("projected", "direct", "integral")}
    np.testing.assert_allclose(runs["projected"].bound, runs["direct"].bound, rtol=1e-9)
    np.testing.assert_allclose(runs["projected"].residual, runs["direct"].residual, rtol=1e-9, atol=1e-12)
    # the residual integral alone is never below the bound that may also restart from the quasi-static one
    assert np.all(runs["integral"].bound >= runs["projected"].bound * (1 - 1e-12))
    assert runs["projected"].estimator == "projected" and runs["direct"].estimator == "direct"


def test_on_the_crane_the_quasi_static_part_sharpens_the_projected_bound_and_target_runs_decide_alike():
    system = Crane().system()
    grid = TimeGrid(0.005, 240)
    with growing_modes_unwarned():
        integral = simulate_controlled(system, "snapshots", 5, grid, period=0.4, dt=0.01, estimator="integral")
        projected = simulate_controlled(system, "snapshots", 5, grid, period=0.4, dt=0.01, estimator="projected")
        target = 0.3 * float(np.max(projected.bound))
        decided = {estimator: simulate_controlled(system, "snapshots", 5, grid, target=target, t_min=0.05, dt=0.01,
                                                  estimator=estimator) for estimator in ("projected", "direct")}
    assert np.max(integral.bound) > 1.05 * np.max(projected.bound)
    assert [window.t0 for window in decided["projected"].run.windows] == \
        [window.t0 for window in decided["direct"].run.windows]
    assert decided["projected"].estimate_flops < decided["direct"].estimate_flops


def test_a_complete_basis_leaves_a_bound_of_round_off():
    system = SYSTEMS["affine"]()
    with growing_modes_unwarned():
        run = simulate_controlled(system, "ritz", system.n, GRID, period=0.25, estimator="projected")
    initial = np.sqrt(system.u0 @ system.stiffness_apply(0.0, system.u0))
    assert np.max(run.bound) < 1e-9 * initial


def test_derivatives_given_as_callables_keep_the_direct_form_by_default():
    """The direct form uses a system's derivative callables; the projected one the terms' series: not the same bound."""
    crane = Crane().system()
    stiffness = crane.affine_stiffness
    given = SecondOrderSystem(crane.mass, stiffness, crane.affine_load, u0=crane.u0,
                              stiffness_derivative=lambda t, order: stiffness.derivative(t, order))
    assert given.derivatives_given and default_estimator(given) == "direct"
    assert not crane.derivatives_given and default_estimator(crane) == "projected"


def test_the_default_estimator_and_the_refusals():
    chain = spring_mass_system()
    assert projectable(chain) and default_estimator(chain) == "projected"
    assert default_estimator(Crane().system()) == "projected"
    # the space crane's matrix terms leave its quasi-static part unprojected: the direct form keeps the same bound
    assert projectable(SpaceCrane().system()) and default_estimator(SpaceCrane().system()) == "direct"
    callable_stiffness = SecondOrderSystem(chain.mass, lambda t: (1 + 0.1 * t) * chain.stiffness_at(0.0),
                                           u0=chain.u0, stiffness_derivative=lambda t, j: 0.1 * chain.stiffness_at(
                                               0.0) if j == 1 else 0 * chain.stiffness_at(0.0))
    assert not projectable(callable_stiffness) and default_estimator(callable_stiffness) == "direct"
    with pytest.raises(ValueError, match="estimator = 'projected' needs"):
        simulate_controlled(callable_stiffness, "snapshots", 3, GRID, period=0.1, dt=0.01, estimator="projected")
    with pytest.raises(ValueError, match="estimator must be one of"):
        simulate_controlled(chain, "snapshots", 3, GRID, period=0.1, dt=0.01, estimator="cheap")
    with pytest.raises(ValueError, match="projected residual needs"):
        ResidualDirections(callable_stiffness, FlopCounter())


def test_a_diverged_window_gives_nan_terms_not_an_exception():
    """A reduced run that blew up (growing modes) has non-finite states: its terms are NaN, as the direct form's."""
    system = SYSTEMS["crane"]()
    basis = la.qr(np.random.default_rng(7).standard_normal((system.n, 4)), mode="economic")[0]
    model = project(system, basis, "mass_normalized", t0=0.0)
    times = np.array([0.2, 0.3])
    c = np.array([[np.inf, 1.0]] * 4)
    counter = FlopCounter()
    with np.errstate(all="ignore"):  # (inf times zero: the invalid values are the point)
        samples = ResidualDirections(system, counter).window(model, counter).evaluate(times, c, c, c)
    assert np.isnan(samples.rate[0]) and np.isnan(samples.static[0]) and np.isnan(samples.drive[0])
    # the other sample keeps its values (a diverged sample does not spoil the ones beside it)
    direct = WindowResidual(system, basis, "mass_normalized", FlopCounter(), system.effective_solver(0.0, 1.0))
    finite = direct.evaluate(times[1:], c[:, 1:], c[:, 1:], c[:, 1:])
    for field in ("rate", "static", "drive"):
        np.testing.assert_allclose(getattr(samples, field)[1], getattr(finite, field)[0], rtol=1e-10)
