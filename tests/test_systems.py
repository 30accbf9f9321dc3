import numpy as np
import pytest
import scipy.sparse as sp

from reducedbasis.integrators import integrate_adaptive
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


def test_operator_interface_of_a_second_order_system():
    from reducedbasis import flops

    mass = np.array([[2.0, 0.5], [0.5, 1.0]])
    system = SecondOrderSystem(mass, lambda t: np.array([[4.0 + t, -1.0], [-1.0, 2.0]]),
                               load=lambda t: np.array([np.sin(t), 1.0]))
    u = np.array([0.3, -0.7])
    np.testing.assert_array_equal(system.stiffness_apply(1.5, u), system.stiffness_at(1.5) @ u)
    np.testing.assert_array_equal(system.mass_apply(u), mass @ u)
    np.testing.assert_array_equal(system.load(0.4), system.load_at(0.4))
    np.testing.assert_allclose(system.mass_solve(mass @ u), u, rtol=1e-14)
    assert system.mass_solve_flops() == system.mass_factor.solve_flops()
    assert system.stiffness_apply_flops == flops.matvec(system.stiffness_at(0.0))
    assert system.mass_apply_flops == flops.matvec(mass)
    assert system.tabulate([0.0, 0.1]) == 0.0 and system.per_time_flops == 0.0 == system.load_flops


def test_stiffness_is_evaluated_once_per_new_time():
    calls = []

    def stiffness(t):
        calls.append(t)
        return (1.0 + t) * np.eye(2)

    system = SecondOrderSystem(np.eye(2), stiffness)
    calls.clear()  # (the constructor checks K(t0))
    for t in (0.5, 0.5, 0.5, 0.75, 0.75, 0.5):
        system.stiffness_apply(t, np.ones(2))
    assert calls == [0.5, 0.75, 0.5]


def test_a_remembering_copy_computes_each_time_value_once_and_the_same():
    calls = []

    def stiffness(t):
        calls.append(("K", t))
        return (1.0 + t) * np.eye(2)

    def stiffness_derivative(t, order):
        calls.append(("dK", t, order))
        return np.eye(2) if order == 1 else np.zeros((2, 2))

    def load(t):
        calls.append(("p", t))
        return np.array([t, 1.0])

    def load_derivative(t, order):
        calls.append(("dp", t, order))
        return np.array([1.0 if order == 1 else 0.0, 0.0])

    system = SecondOrderSystem(np.eye(2), stiffness, load, stiffness_derivative=stiffness_derivative,
                               load_derivative=load_derivative)
    remembering = system.remembering()
    calls.clear()
    for _ in range(3):
        for t in (0.5, 0.75):
            np.testing.assert_array_equal(remembering.stiffness_at(t), system.stiffness_at(t))
            np.testing.assert_array_equal(remembering.stiffness_derivative_at(t, 1),
                                          system.stiffness_derivative_at(t, 1))
            np.testing.assert_array_equal(remembering.load_at(t), system.load_at(t))
            np.testing.assert_array_equal(remembering.load_derivative_at(t, 2), system.load_derivative_at(t, 2))
            assert remembering.remembered(("twice", t), lambda: [t]) is remembering.remembered(("twice", t), list)
    # The plain system computed at every call (3 rounds x 2 times x 4 values), the copy once per value and time.
    assert len(calls) == 3 * 2 * 4 + 2 * 4
    assert system.remembered(("twice", 0.5), list) == []  # a plain system keeps nothing


def test_effective_solver_factorises_once_or_per_new_time():
    mass, base = np.diag([2.0, 1.0]), np.array([[3.0, -1.0], [-1.0, 2.0]])
    constant = SecondOrderSystem(mass, base).effective_solver(0.5, 0.1)
    varying_system = SecondOrderSystem(mass, lambda t: (1.0 + t) * base)
    varying = varying_system.effective_solver(0.5, 0.1)
    assert constant.constant and not varying.constant
    assert constant.factor_flops == varying.factor_flops > 0
    # A time-varying K refactorises at every new t: charged with every solve.
    assert varying.solve_flops() == constant.solve_flops() + varying.factor_flops
    rhs = np.array([1.0, -2.0])
    for t in (0.0, 0.6):
        matrix = 0.5 * mass + 0.1 * varying_system.stiffness_at(t)
        np.testing.assert_allclose(varying.solve(t, rhs), np.linalg.solve(matrix, rhs), rtol=1e-13)
        np.testing.assert_allclose(constant.solve(t, rhs), np.linalg.solve(0.5 * mass + 0.1 * base, rhs),
                                   rtol=1e-13)


@pytest.mark.parametrize(("stiffness", "load", "message"), [
    (lambda t: np.eye(2) * (np.nan if t > 0.5 else 1.0), None, r"stiffness\(t\) at t = 0.6 s returned non-finite"),
    (lambda t: np.eye(3 if t > 0.5 else 2), None, r"stiffness\(t\) at t = 0.6 s returned shape \(3, 3\)"),
    (np.eye(2), lambda t: np.full(2, np.inf if t > 0.5 else 0.0), r"load\(t\) at t = 0.6 s returned non-finite"),
    (np.eye(2), lambda t: np.zeros(3 if t > 0.5 else 2), r"load\(t\) at t = 0.6 s returned shape \(3,\)"),
])
def test_callables_are_checked_where_they_are_evaluated(stiffness, load, message):
    # Issue 14, case 5: a K(t) or p(t) that goes bad after t0 used to surface deep inside a
    # factorisation or an integrator ('array must not contain infs or NaNs', 'operands could not be
    # broadcast'); the error now names the callable and the time.
    system = SecondOrderSystem(np.eye(2), stiffness, load)
    with pytest.raises(ValueError, match=message):
        system.acceleration(0.6, np.zeros(2)) if load is None else system.load_at(0.6)
    with pytest.raises(ValueError, match=message.split(" at")[0]):
        integrate_adaptive(system, np.linspace(0.0, 1.0, 11), rtol=1e-8, atol=1e-10)
