import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reducedbasis.integrators import integrate_adaptive, propagate_exact
from reducedbasis.projection import orthonormalize, project
from reducedbasis.systems import SecondOrderSystem

from strategies import random_spd, small_systems

TIMES = np.linspace(0.0, 1.5, 31)


def _reduced_response(system, basis, form):
    model = project(system, basis, form)
    return model.reconstruct(propagate_exact(model.system, TIMES).u)


@settings(max_examples=20, deadline=None)
@given(small_systems, st.integers(0, 10_000), st.sampled_from(["standard", "mass_normalized"]))
def test_result_depends_only_on_the_span(system, seed, form):
    rng = np.random.default_rng(seed)
    m = max(1, system.n - 1)
    basis = rng.standard_normal((system.n, m))
    mixed = basis @ (rng.standard_normal((m, m)) + 3 * np.eye(m))  # same span, other columns
    first = _reduced_response(system, basis, form)
    second = _reduced_response(system, mixed, form)
    assert np.max(np.abs(first - second)) <= 1e-9 * max(1.0, np.max(np.abs(first)))


@settings(max_examples=15, deadline=None)
@given(small_systems, st.sampled_from(["standard", "mass_normalized"]))
def test_full_basis_reproduces_the_unreduced_response(system, form):
    rng = np.random.default_rng(system.n)
    basis = rng.standard_normal((system.n, system.n))
    reduced = _reduced_response(system, basis, form)
    full = propagate_exact(system, TIMES).u
    assert np.max(np.abs(reduced - full)) <= 1e-9 * np.max(np.abs(full))


def test_forms_coincide_for_identity_mass_and_differ_otherwise():
    rng = np.random.default_rng(1)
    stiffness = random_spd(rng, 5)
    basis = rng.standard_normal((5, 2))
    unit = SecondOrderSystem(np.eye(5), stiffness, u0=rng.standard_normal(5))
    np.testing.assert_allclose(_reduced_response(unit, basis, "standard"),
                               _reduced_response(unit, basis, "mass_normalized"), atol=1e-12)
    heavy = SecondOrderSystem(random_spd(rng, 5), stiffness, u0=unit.u0)
    assert np.max(np.abs(_reduced_response(heavy, basis, "standard")
                         - _reduced_response(heavy, basis, "mass_normalized"))) > 1e-6


def test_mass_normalized_form_is_the_projection_of_the_scaled_equations():
    rng = np.random.default_rng(2)
    mass, stiffness = random_spd(rng, 4), random_spd(rng, 4)
    load = rng.standard_normal(4)
    system = SecondOrderSystem(mass, stiffness, load=load)
    q = orthonormalize(rng.standard_normal((4, 2)))
    model = project(system, q, "mass_normalized")
    np.testing.assert_allclose(model.system.mass, np.eye(2), atol=1e-14)
    np.testing.assert_allclose(model.system.stiffness_at(0), q.T @ np.linalg.solve(mass, stiffness) @ q, rtol=1e-12)
    np.testing.assert_allclose(model.system.load_at(0), q.T @ np.linalg.solve(mass, load), rtol=1e-12)


def test_time_varying_projection_evaluates_k_of_t():
    stiffness = lambda t: np.diag([1 + t, 2.0, 3.0])
    system = SecondOrderSystem(np.eye(3), stiffness, load=lambda t: np.array([t, 0, 0]), u0=[1.0, 0, 0])
    model = project(system, np.eye(3)[:, :2])
    np.testing.assert_allclose(model.system.stiffness_at(2.0), np.diag([3.0, 2.0]))
    reduced = integrate_adaptive(model.system, TIMES, rtol=1e-12, atol=1e-14)
    full = integrate_adaptive(system, TIMES, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(model.reconstruct(reduced.u), full.u, atol=1e-10)  # decoupled DOF 3 is at rest


def test_initial_condition_is_the_euclidean_projection(chain):
    basis = np.column_stack([chain.u0 + chain.v0, chain.u0 - chain.v0, np.ones(7)])
    model = project(chain, basis)
    np.testing.assert_allclose(model.reconstruct(model.system.u0), chain.u0, atol=1e-15)


@pytest.mark.parametrize("basis, name", [(np.ones((7, 2)), "rank"), (np.ones((6, 2)), "rows"),
                                         (np.full((7, 2), np.nan), "finite")])
def test_bad_basis(chain, basis, name):
    with pytest.raises(ValueError, match=name):
        project(chain, basis)


def test_bad_form(chain):
    with pytest.raises(ValueError, match="form"):
        project(chain, np.eye(7)[:, :2], form="galerkin")


def test_bad_state_shape(chain):
    with pytest.raises(ValueError, match="u0"):
        project(chain, np.eye(7)[:, :2], u0=np.ones(6))
