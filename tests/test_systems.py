import numpy as np
import pytest
import scipy.sparse as sp

from reducedbasis.systems import SecondOrderSystem


def test_time_varying_system_evaluates_callables():
    system = SecondOrderSystem(
        np.eye(2), lambda t: (1 + t) * np.eye(2), load=lambda t: np.array([t, 0.0]),
        load_derivative=lambda t, j: np.array([1.0 if j == 1 else 0.0, 0.0]),
    )
    assert not system.time_invariant and not system.load_free
    np.testing.assert_allclose(system.stiffness_at(2.0), 3 * np.eye(2))
    np.testing.assert_allclose(system.load_derivative_at(0.0, 1), [1.0, 0.0])
    np.testing.assert_allclose(system.acceleration(2.0, np.ones(2)), [2.0 - 3.0, -3.0])


def test_sparse_mass_factor_matches_dense():
    mass = np.array([[2.0, 1.0, 0], [1.0, 2.0, 1.0], [0, 1.0, 2.0]])
    dense = SecondOrderSystem(mass, np.eye(3))
    sparse = SecondOrderSystem(sp.csr_matrix(mass), sp.eye(3))
    rhs = np.array([1.0, -2.0, 3.0])
    np.testing.assert_allclose(sparse.mass_factor.solve(rhs), dense.mass_factor.solve(rhs), rtol=1e-14)


def test_with_state_keeps_equations():
    system = SecondOrderSystem(np.eye(2), np.eye(2), u0=[1.0, 0.0])
    moved = system.with_state([0.0, 1.0], [2.0, 0.0], t0=1.5)
    assert moved.t0 == 1.5 and moved.mass_factor is system.mass_factor
    np.testing.assert_array_equal(moved.v0, [2.0, 0.0])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(mass=np.ones((2, 3)), stiffness=np.eye(2)), "mass"),
        (dict(mass=np.array([[1.0, 0.5], [0.0, 1.0]]), stiffness=np.eye(2)), "mass"),
        (dict(mass=np.array([[1.0, 2.0], [2.0, 1.0]]), stiffness=np.eye(2)), "mass"),
        (dict(mass=sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]])), stiffness=np.eye(2)), "mass"),
        (dict(mass=np.diag([1.0, -1.0]), stiffness=np.eye(2)), "mass"),
        (dict(mass=np.eye(2), stiffness=np.eye(3)), "stiffness"),
        (dict(mass=np.eye(2), stiffness=np.array([[np.nan, 0], [0, 1.0]])), "stiffness"),
        (dict(mass=np.eye(2), stiffness=lambda t: np.eye(3)), "stiffness(t0)"),
        (dict(mass=np.eye(2), stiffness=np.eye(2), load=np.ones(3)), "load"),
        (dict(mass=np.eye(2), stiffness=np.eye(2), load=lambda t: np.ones(3)), "load(t0)"),
        (dict(mass=np.eye(2), stiffness=np.eye(2), u0=[1.0]), "u0"),
        (dict(mass=np.eye(2), stiffness=np.eye(2), v0=[np.inf, 0.0]), "v0"),
        (dict(mass=np.eye(2), stiffness=np.eye(2), t0=np.nan), "t0"),
        (dict(mass=np.eye(2), stiffness=np.eye(2), load_derivative=3.0), "load_derivative"),
    ],
)
def test_bad_input_names_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name.replace("(", r"\(").replace(")", r"\)")):
        SecondOrderSystem(**kwargs)


def test_missing_derivatives_are_an_error():
    system = SecondOrderSystem(np.eye(1), lambda t: np.eye(1), load=lambda t: np.ones(1))
    with pytest.raises(ValueError, match="load_derivative"):
        system.load_derivative_at(0.0, 1)
    with pytest.raises(ValueError, match="stiffness_derivative"):
        system.stiffness_derivative_at(0.0, 1)
