"""Gauss--Legendre collocation (reducedbasis.collocation) against exact and adaptive integration."""

from __future__ import annotations

import numpy as np
import pytest

from reducedbasis.affine_terms import AffineLoad, AffineStiffness
from reducedbasis.collocation import collocate, gauss_legendre, stage_operators
from reducedbasis.flops import FlopCounter
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive, propagate_exact
from reducedbasis.model_files import rayleigh_damping
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.crane_affine import crane_affine_terms
from reducedbasis.models.spring_mass import spring_mass_matrices, spring_mass_system
from reducedbasis.run_options import RunOptions
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import simulate_full, simulate_reduced
from reducedbasis_studies.crane import crane_run_options

GRID = TimeGrid(step=0.005, samples=400)


@pytest.mark.parametrize("stages", [1, 2, 3, 4, 5])
def test_the_tableau_meets_the_order_conditions_of_gauss_collocation(stages):
    t = gauss_legendre(stages)
    k = np.arange(1, 2 * stages + 1)
    # quadrature exact to degree 2s - 1; stage integrals exact to degree s - 1
    np.testing.assert_allclose(t.b @ t.c[:, None] ** (k - 1), 1.0 / k, rtol=0, atol=1e-14)
    q = np.arange(1, stages + 1)
    np.testing.assert_allclose(t.A @ t.c[:, None] ** (q - 1), t.c[:, None] ** q / q, rtol=0, atol=1e-14)


def test_a_constant_load_free_system_matches_exact_propagation(chain):
    exact = propagate_exact(chain, GRID.times)
    run = collocate(chain, GRID.times)
    assert np.max(np.abs(run.u - exact.u)) < 1e-12 * np.max(np.abs(exact.u))
    assert np.max(np.abs(run.v - exact.v)) < 1e-12 * np.max(np.abs(exact.v))
    assert np.max(np.abs(run.a - exact.a)) < 1e-11 * np.max(np.abs(exact.a))


def _rotating_spring() -> SecondOrderSystem:
    """Two masses on a spring whose direction turns (K(t) affine in g(t)), pushed by p(t) = P phi(t)."""
    stiffness = AffineStiffness(np.diag([40.0, 60.0]), np.eye(2), [25.0],
                                lambda t: np.array([[np.cos(t), np.sin(t)]]))
    load = AffineLoad(np.array([[1.0], [0.5]]), lambda t: np.array([np.sin(3.0 * t)]))
    return SecondOrderSystem(np.diag([1.0, 2.0]), stiffness, load=load, u0=[0.01, 0.0], v0=[0.0, 0.02])


@pytest.mark.parametrize("stages", [1, 2, 3])
def test_the_error_falls_with_the_order_2s_of_the_method(stages):
    system = _rotating_spring()
    times = np.linspace(0.0, 2.0, 11)
    reference = integrate_adaptive(system, times, rtol=1e-13, atol=1e-16)
    errors = [np.max(np.abs(collocate(system, times, stages=stages, phase=phase).u - reference.u))
              for phase in (0.1, 0.05)]
    observed = np.log2(errors[0] / errors[1])  # measured 1.91, 3.83, 5.82: order 2 s, approached from below
    assert 2 * stages - 0.3 < observed < 2 * stages + 0.5, (errors, observed)


def test_a_damped_loaded_chain_agrees_with_dop853():
    mass, stiffness = spring_mass_matrices(7, 1.0, 50.0)
    plain = spring_mass_system()
    system = SecondOrderSystem(mass, stiffness, load=lambda t: np.full(7, np.sin(2.0 * t)), u0=plain.u0,
                               v0=plain.v0, damping=rayleigh_damping(mass, stiffness, 0.2, 0.002))
    reference = integrate_adaptive(system, GRID.times, rtol=1e-13, atol=1e-15)
    run = collocate(system, GRID.times)
    assert np.max(np.abs(run.u - reference.u)) < 1e-10 * np.max(np.abs(reference.u))
    assert np.max(np.abs(run.a - reference.a)) < 1e-9 * np.max(np.abs(reference.a))


@pytest.mark.parametrize("sections", [2, 3])
def test_the_crane_agrees_with_dop853_to_round_off(sections):
    crane = Crane() if sections == 2 else Crane(CraneParameters.scaled(sections))
    system = crane.system()
    reference = integrate_adaptive(system, GRID.times, rtol=1e-13, atol=1e-16)
    run = collocate(system, GRID.times)
    tip = np.max(np.abs(crane.tip_displacement(run.u) - crane.tip_displacement(reference.u)))
    assert tip < 1e-11  # m; measured 4e-14 (N = 2) and 3e-15 (N = 3); the tip is about 0.1 m
    assert np.max(np.abs(run.a - reference.a)) < 1e-8 * np.max(np.abs(reference.a))  # measured 2e-10


def test_the_crane_functions_on_arrays_equal_the_scalar_ones():
    stiffness, load = crane_affine_terms(Crane())
    times = np.random.default_rng(3).uniform(0.0, 2.0, 17)
    np.testing.assert_allclose(stiffness.directions_for(times),
                               np.array([stiffness.directions(t) for t in times]), rtol=0, atol=1e-15)
    np.testing.assert_allclose(load.weights_for(times), np.array([load.weights(t) for t in times]),
                               rtol=1e-14, atol=1e-14)


def test_stage_operators_of_the_affine_path_equal_the_assembled_matrices():
    crane = Crane()
    system = crane.system()
    times = np.array([0.0, 0.37, 1.5])
    operators = stage_operators(system, times)
    mass = system.mass.toarray()
    for k, t in enumerate(times):
        np.testing.assert_allclose(mass @ operators.stiffness[k], crane.stiffness(t).toarray(),
                                   rtol=0, atol=1e-9 * abs(crane.stiffness(t)).max())
        np.testing.assert_allclose(mass @ operators.load[k], crane.load(t), rtol=0,
                                   atol=1e-12 * np.max(np.abs(crane.load(t))))


def test_output_times_at_t0_and_repeated_return_the_start_and_the_charged_flops():
    system = _rotating_spring()
    counter = FlopCounter()
    run = collocate(system, [0.0, 0.0, 0.3, 0.3, 1.0], counter=counter, category="solve")
    np.testing.assert_array_equal(run.u[:, 0], system.u0)
    np.testing.assert_array_equal(run.u[:, 1], system.u0)
    np.testing.assert_array_equal(run.u[:, 2], run.u[:, 3])
    assert run.flops > 0 and counter["solve"] == run.flops and run.method == "gauss4"


@pytest.mark.parametrize(("options", "named"), [
    ({"stages": 0}, "stages must be an integer in [1, 8], got 0"),
    ({"stages": 2.5}, "stages must be an integer in [1, 8], got 2.5"),
    ({"phase": 0.0}, "phase must be a positive number, got 0.0"),
    ({"phase": float("nan")}, "phase must be a positive number, got nan"),
])
def test_bad_arguments_are_named(options, named):
    with pytest.raises(ValueError, match=named.replace("[", r"\[").replace("]", r"\]")):
        collocate(_rotating_spring(), [0.0, 1.0], **options)


def test_times_before_t0_are_refused():
    with pytest.raises(ValueError, match="times"):
        collocate(_rotating_spring(), [-0.1, 1.0])


# -- collocation as the integration of unreduced runs, reduced windows and snapshot segments ------------


def test_the_gauss_unreduced_crane_run_agrees_with_dop853():
    crane = Crane()
    system = crane.system()
    dop853, gauss = simulate_full(system, GRID), simulate_full(system, GRID, integration="gauss")
    assert gauss.method == "gauss4" and dop853.method == "DOP853"
    difference = np.max(np.abs(crane.tip_displacement(gauss.u) - crane.tip_displacement(dop853.u)))
    assert difference < 1e-9  # m; measured 1.1e-11 (DOP853 at rtol 1e-12 carries most of it)


@pytest.mark.parametrize("method", ["snapshots", "path_derivatives"])
def test_a_full_basis_reproduces_the_gauss_unreduced_run(method):
    crane = Crane()
    system = crane.system()
    full = simulate_full(system, GRID, integration="gauss")
    run = simulate_reduced(system, method, system.n, GRID, T=0.4, dt=0.01, integration="gauss")
    tip = np.max(np.abs(crane.tip_displacement(run.u) - crane.tip_displacement(full.u)))
    assert tip < 1e-13  # m; measured 5e-16 and 1.2e-15 (DOP853's reduced run: 1e-11)


def test_gauss_windows_and_segments_agree_with_dop853_ones():
    crane = Crane()
    system = crane.system()
    options = crane_run_options()
    dop853 = simulate_reduced(system, "path_derivatives", 4, GRID, T=0.4, **options)
    gauss = simulate_reduced(system, "path_derivatives", 4, GRID, T=0.4, **{**options, "integration": "gauss"})
    difference = np.max(np.abs(crane.tip_displacement(gauss.u) - crane.tip_displacement(dop853.u)))
    assert difference < 1e-9  # m; measured 1.2e-10 against an err_max of 0.071 m


def test_an_unknown_integration_is_named():
    with pytest.raises(ValueError, match="integration must be one of .*got 'rk4'"):
        RunOptions(integration="rk4")
    with pytest.raises(ValueError, match="integration must be one of .*got 'rk4'"):
        simulate_full(_rotating_spring(), TimeGrid(0.1, 3), integration="rk4")


def test_steps_solved_in_blocks_give_the_one_batch_result(monkeypatch):
    import reducedbasis.collocation as collocation

    system = Crane().system()
    whole = collocate(system, GRID.times)
    monkeypatch.setattr(collocation, "COLLOCATION_BLOCK", 7 * (4 * system.n) ** 2)  # blocks of 7 steps
    blocked = collocate(system, GRID.times)
    np.testing.assert_allclose(blocked.u, whole.u, rtol=0, atol=1e-14 * np.max(np.abs(whole.u)))  # 2e-15
    assert blocked.flops == pytest.approx(whole.flops, rel=1e-12)  # the constant pieces are formed once


def test_a_run_that_blows_up_is_refused_not_returned():
    growing = SecondOrderSystem(np.eye(2), -1e6 * np.eye(2), load=lambda t: np.array([1.0, 0.0]))  # e^(1000 t)
    with pytest.raises(FloatingPointError, match=r"collocation \(gauss4\): the response is not finite"):
        collocate(growing, np.linspace(0.0, 2.0, 5))


def test_output_only_at_t0_takes_no_step():
    system = _rotating_spring()
    run = collocate(system, [0.0, 0.0])
    np.testing.assert_array_equal(run.u, np.column_stack([system.u0, system.u0]))
    np.testing.assert_allclose(run.a[:, 0], system.acceleration(0.0, system.u0), rtol=1e-12)
