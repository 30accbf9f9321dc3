"""Tests of the planar crane model (``models/crane.py``, ``crane_exact.py``, ``series.py``).

The reference computations here are written independently of the package,
straight from ``docs/models.md``: a plain per-bar loop assembly
and a per-section loop for the rigid kinematics, both written so that they
also accept complex time (for Cauchy-integral derivatives).
"""

from __future__ import annotations

from math import factorial

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given, settings
from hypothesis import strategies as st

from crane_reference import integrate_linear, paper_linear_run
from reducedbasis.models import series
from reducedbasis.models.crane import Crane, CraneParameters, angles, crane_system
from reducedbasis.models.crane_exact import exact_internal_force, simulate_exact
from reducedbasis.systems import SecondOrderSystem

PAPER = CraneParameters()
FIVE = CraneParameters(
    n_sections=5, amplitudes=(0.2, -0.15, 0.1, 0.05, -0.3), bar_stiffness=2500.0,
    bay_length=0.7, depth=0.45, bar_mass=1.3,
)
TIMES = (0.0, 0.23, 0.5, 1.14, 1.71)


# ------------------------------------------------------ reference model (loops)
def reference_node_positions(params: CraneParameters, q) -> dict[str, np.ndarray]:
    """Node coordinates (2, ...) by the recursion of docs/models.md.

    From angles ``q`` of shape (N, ...) (real or complex).
    """
    a, h = params.bay_length, params.depth
    q = np.asarray(q)
    shape = q.shape[1:]
    zero = np.zeros(shape, dtype=q.dtype)
    nodes = {"B0": np.array([zero, zero]), "T0": np.array([zero, zero + h])}
    theta = zero
    for k in range(1, params.n_sections + 1):
        theta = theta + (np.pi / 2 - q[k - 1])
        c, s = np.cos(theta), np.sin(theta)
        joint = nodes[f"B{k - 1}"]
        nodes[f"B{k}"] = joint + np.array([a * c, a * s])
        nodes[f"T{k}"] = joint + np.array([a * c - h * s, a * s + h * c])
    return nodes


def reference_angles(params: CraneParameters, t):
    t = np.asarray(t)
    alpha = np.asarray(params.amplitudes).reshape((-1,) + (1,) * t.ndim)
    return np.pi / 2 + alpha * (1 - np.cos(np.pi * t))


def reference_dof(name: str, component: int) -> int:
    """Free DOF index of node ``B_k`` / ``T_k`` (order B1, T1, B2, T2, ...)."""
    k = int(name[1:])
    return 4 * (k - 1) + (2 if name[0] == "T" else 0) + component


def reference_bars(params: CraneParameters) -> list[tuple[str, str, bool]]:
    bars = []
    for k in range(1, params.n_sections + 1):
        bars += [
            (f"B{k - 1}", f"B{k}", False),
            (f"B{k}", f"T{k}", False),
            (f"B{k - 1}", f"T{k}", False),
            (f"T{k - 1}", f"T{k}", True),  # LAB k
        ]
    return bars


def reference_positions(params: CraneParameters, q) -> np.ndarray:
    nodes = reference_node_positions(params, q)
    q = np.asarray(q)
    out = np.zeros((4 * params.n_sections,) + q.shape[1:], dtype=q.dtype)
    for k in range(1, params.n_sections + 1):
        for name in (f"B{k}", f"T{k}"):
            for c in range(2):
                out[reference_dof(name, c)] = nodes[name][c]
    return out


def reference_stiffness(params: CraneParameters, t, labs: bool = True) -> np.ndarray:
    """Dense K(q(t)) (n, n, ...) by a per-bar loop; t may be a complex array."""
    t = np.asarray(t)
    nodes = reference_node_positions(params, reference_angles(params, t))
    n = 4 * params.n_sections
    K = np.zeros((n, n) + t.shape, dtype=np.result_type(t, float))
    for start, end, is_lab in reference_bars(params):
        if is_lab and not labs:
            continue
        d = nodes[end] - nodes[start]
        g = d / np.sqrt(d[0] ** 2 + d[1] ** 2)
        for node_i, sign_i in ((start, -1.0), (end, 1.0)):
            for node_j, sign_j in ((start, -1.0), (end, 1.0)):
                if node_i in ("B0", "T0") or node_j in ("B0", "T0"):
                    continue
                for ci in range(2):
                    for cj in range(2):
                        K[reference_dof(node_i, ci), reference_dof(node_j, cj)] += (
                            params.bar_stiffness * sign_i * sign_j * g[ci] * g[cj]
                        )
    return K


def reference_mass(params: CraneParameters) -> np.ndarray:
    n = 4 * params.n_sections
    M = np.zeros((n, n))
    for start, end, _ in reference_bars(params):
        for node_i in (start, end):
            for node_j in (start, end):
                if node_i in ("B0", "T0") or node_j in ("B0", "T0"):
                    continue
                weight = 2.0 if node_i == node_j else 1.0
                for c in range(2):
                    M[reference_dof(node_i, c), reference_dof(node_j, c)] += (
                        params.bar_mass / 6.0 * weight
                    )
    return M


def cauchy_derivatives(function, t0: float, orders, radius: float = 0.4, points: int = 256):
    """``f^(j)(t0)`` from the Cauchy integral on a circle in complex time (trapezoidal rule = FFT).

    ``function`` maps a complex t array (points,) to an array (..., points).
    """
    phi = 2 * np.pi * np.arange(points) / points
    values = function(t0 + radius * np.exp(1j * phi))
    out = []
    for j in orders:
        coefficient = np.mean(values * np.exp(-1j * j * phi), axis=-1)
        out.append(np.real(coefficient) * factorial(j) / radius**j)
    return out


def relative(a, b) -> float:
    """``||a - b||_F / ||b||_F``: on sparse pairs without forming them (n = 4000 dense is 128 MB)."""
    if sp.issparse(a) and sp.issparse(b):
        return float(spla.norm(sp.csr_matrix(a) - sp.csr_matrix(b)) / spla.norm(b))
    a = a.toarray() if sp.issparse(a) else np.asarray(a)
    b = b.toarray() if sp.issparse(b) else np.asarray(b)
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


# ---------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def crane() -> Crane:
    return Crane()


GRID = np.linspace(0.0, 2.0, 401)


@pytest.fixture(scope="module")
def linear_paper(crane):
    assert crane.parameters == PAPER
    return paper_linear_run()


@pytest.fixture(scope="module")
def exact_vs_linear():
    """max_t ||u_exact - u_lin|| and friends for alpha and alpha / 2."""
    out = {}
    for factor in (1.0, 0.5):
        params = CraneParameters(amplitudes=(0.1 * factor, -0.1 * factor))
        model = Crane(params)
        linear = paper_linear_run() if params == PAPER else integrate_linear(model)
        u_lin = linear.sol(GRID)[: model.n]
        exact = simulate_exact(model, GRID)
        difference = np.linalg.norm(exact.deflection - u_lin, axis=0)
        tip_lin = model.tip_displacement(u_lin)
        tip_exact = model.tip_displacement(exact.deflection)
        out[factor] = {
            "max_difference": difference.max(),
            "vector_relative": difference.max() / np.linalg.norm(u_lin, axis=0).max(),
            "tip_relative": np.abs(tip_exact - tip_lin).max() / tip_lin.max(),
            "tau_lin": model.lab_forces(GRID, u_lin),
            "tau_exact": exact.lab_forces,
        }
    return out


# ------------------------------------------------------------ parameters
def test_default_parameters_are_the_paper_case():
    assert PAPER.n_sections == 2
    assert PAPER.bay_length == 0.65 and PAPER.depth == 0.5
    assert PAPER.bar_mass == 1.0 and PAPER.bar_stiffness == 1500.0
    assert PAPER.amplitudes == (0.1, -0.1)
    assert PAPER.n_dof == 8
    with pytest.raises(AttributeError):
        PAPER.depth = 1.0  # frozen


def test_scaled_parameters():
    params = CraneParameters.scaled(6)
    assert params.amplitudes == (0.1, -0.1, 0.0, 0.0, 0.0, 0.0)
    assert params.bar_stiffness == pytest.approx(1500.0 * 3.0**4)
    assert CraneParameters.scaled(2).bar_stiffness == 1500.0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"n_sections": 0}, "n_sections"),
        ({"n_sections": 2.5}, "n_sections"),
        ({"n_sections": True}, "n_sections"),
        ({"bay_length": -0.65}, "bay_length"),
        ({"bay_length": float("nan")}, "bay_length"),
        ({"depth": 0.0}, "depth"),
        ({"bar_mass": -1.0}, "bar_mass"),
        ({"bar_stiffness": float("inf")}, "bar_stiffness"),
        ({"bar_stiffness": "1500"}, "bar_stiffness"),
        ({"amplitudes": (0.1,)}, "amplitudes"),
        ({"amplitudes": (0.1, float("nan"))}, "amplitudes"),
        ({"n_sections": 3}, "amplitudes"),
    ],
)
def test_bad_parameters_raise_naming_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        CraneParameters(**kwargs)


def test_bad_call_arguments_raise(crane):
    with pytest.raises(ValueError, match="order"):
        crane.stiffness_derivative(0.1, -1)
    with pytest.raises(ValueError, match="order"):
        crane.load_derivative(0.1, 1.5)
    with pytest.raises(ValueError, match="t must be finite"):
        crane.stiffness(float("nan"))
    with pytest.raises(ValueError, match="u must have shape"):
        crane.lab_forces(0.0, np.zeros(7))
    with pytest.raises(ValueError, match="t must have shape"):
        crane.lab_forces(np.zeros(3), np.zeros((8, 4)))
    with pytest.raises(ValueError, match="acceleration"):
        crane.lab_forces_from_upper(0.0, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="t_eval"):
        simulate_exact(crane, [0.5, 0.2])
    with pytest.raises(ValueError, match="parameters"):
        Crane({"n_sections": 2})
    with pytest.raises(ValueError, match="n_sections"):
        CraneParameters.scaled(1)


# ------------------------------------------------------------ kinematics
def test_angles_and_their_derivatives():
    t = np.linspace(0.0, 2.0, 9)
    q = angles(t, PAPER.amplitudes)
    assert q.shape == (2, 9)
    np.testing.assert_allclose(q[:, 0], np.pi / 2)
    np.testing.assert_allclose(q[0, 4], np.pi / 2 + 0.2)  # t = 1
    step = 1e-5
    for order in range(1, 6):
        fd = (angles(t + step, PAPER.amplitudes, order - 1)
              - angles(t - step, PAPER.amplitudes, order - 1)) / (2 * step)
        np.testing.assert_allclose(angles(t, PAPER.amplitudes, order), fd, atol=1e-7 * np.pi**order)


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_rigid_positions_match_the_recursion_and_the_geometry(params):
    model = Crane(params)
    t = np.array(TIMES)
    x = model.rigid_positions(t)
    assert x.shape == (model.n, t.size)
    np.testing.assert_allclose(x, reference_positions(params, reference_angles(params, t)), atol=1e-14)
    np.testing.assert_allclose(model.rigid_positions(0.0), model.reference_positions)
    # Section bars keep their length; LABs follow the rigid length.
    bars = model.bar_vectors(x)
    lengths = np.abs(bars)
    section = np.setdiff1d(np.arange(model.n_bars), model.lab_bars)
    np.testing.assert_allclose(lengths[section], model.reference_lengths[section, None] * np.ones(t.size))
    np.testing.assert_allclose(lengths[model.lab_bars], model.rigid_lab_lengths(t))
    # The angle at joint k between T_{k-1} - B_{k-1} and B_k - B_{k-1} is q_k(t).
    nodes = reference_node_positions(params, reference_angles(params, t))
    for k in range(1, params.n_sections + 1):
        up = nodes[f"T{k - 1}"] - nodes[f"B{k - 1}"]
        along = model.rigid_positions(t)[4 * (k - 1): 4 * (k - 1) + 2] - nodes[f"B{k - 1}"]
        cosine = np.sum(up * along, axis=0) / np.linalg.norm(up, axis=0) / np.linalg.norm(along, axis=0)
        np.testing.assert_allclose(np.arccos(cosine), model.angles(t)[k - 1], atol=1e-12)


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_velocities_and_accelerations_match_finite_differences(params):
    model = Crane(params)
    t = np.array(TIMES[1:])
    step = 1e-5
    fd_velocity = (model.rigid_positions(t + step) - model.rigid_positions(t - step)) / (2 * step)
    np.testing.assert_allclose(model.rigid_velocities(t), fd_velocity, atol=1e-9)
    fd_acceleration = (model.rigid_velocities(t + step) - model.rigid_velocities(t - step)) / (2 * step)
    np.testing.assert_allclose(model.rigid_accelerations(t), fd_acceleration, atol=1e-8)
    step = 1e-4
    second_difference = (
        model.rigid_positions(t + step) - 2 * model.rigid_positions(t) + model.rigid_positions(t - step)
    ) / step**2
    np.testing.assert_allclose(model.rigid_accelerations(t), second_difference, atol=1e-6)
    # The series route gives the same low orders.
    for time in t:
        np.testing.assert_allclose(model.rigid_derivative(time, 0), model.rigid_positions(time), atol=1e-14)
        np.testing.assert_allclose(model.rigid_derivative(time, 1), model.rigid_velocities(time), atol=1e-13)
        np.testing.assert_allclose(model.rigid_derivative(time, 2), model.rigid_accelerations(time), atol=1e-12)


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_rigid_jacobian_matches_finite_differences_in_the_angles(params):
    model = Crane(params)
    step = 1e-6
    for t in TIMES[1:3]:
        R = model.rigid_jacobian(t)
        assert R.shape == (model.n, params.n_sections)
        q = model.angles(t)
        for i in range(params.n_sections):
            dq = np.zeros_like(q)
            dq[i] = step
            fd = (reference_positions(params, q + dq) - reference_positions(params, q - dq)) / (2 * step)
            np.testing.assert_allclose(R[:, i], fd, atol=1e-9)
        # chain rule: x_r' = R q'
        np.testing.assert_allclose(R @ model.angles(t, 1), model.rigid_velocities(t), atol=1e-13)


# --------------------------------------------------------- mass, stiffness
@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_counts_and_sparsity_pattern(params):
    model = Crane(params)
    N = params.n_sections
    assert model.n == 4 * N and model.n_bars == 4 * N
    assert model.lab_bars.shape == (N,)
    K = model.stiffness(0.37)
    M = model.mass
    assert sp.isspmatrix_csr(K) and sp.isspmatrix_csr(M)
    assert K.shape == M.shape == (4 * N, 4 * N)
    # 2x2 blocks for every free node and (twice) every bar between free nodes.
    free_free_bars = 4 * N - 3
    assert K.nnz == 4 * (2 * N + 2 * free_free_bars)
    assert M.nnz == 2 * (2 * N + 2 * free_free_bars)
    assert K.has_sorted_indices
    pattern = K.copy()
    pattern.data[:] = 1.0  # the stored (structural) pattern
    assert abs(pattern - pattern.T).max() == 0
    rows, cols = K.nonzero()
    assert np.max(np.abs(rows - cols)) <= 7
    # Fixed pattern: the same indices at every time and for every derivative.
    for other in (model.stiffness(1.3), model.stiffness_derivative(0.8, 5)):
        np.testing.assert_array_equal(other.indices, K.indices)
        np.testing.assert_array_equal(other.indptr, K.indptr)
    G = model.lab_matrix(0.4)
    assert G.shape == (N, 4 * N) and G.nnz == 4 * N - 2


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_mass_is_spd_and_exact_for_rigid_kinetic_energy_at_every_time(params):
    model = Crane(params)
    M = model.mass.toarray()
    np.testing.assert_array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(M, reference_mass(params), rtol=1e-15, atol=0)
    # The consistent mass of a uniform bar is exact for linear velocity fields,
    # so the one constant M reproduces the kinetic energy of the rigid motion
    # in every configuration (Gauss quadrature along each bar).
    xi, w = np.polynomial.legendre.leggauss(3)
    s, w = (xi + 1) / 2, w / 2
    for t in TIMES[1:]:
        v = model.rigid_velocities(t)
        v_nodes = {"B0": np.zeros(2), "T0": np.zeros(2)}
        for k in range(1, params.n_sections + 1):
            for name in (f"B{k}", f"T{k}"):
                v_nodes[name] = v[[reference_dof(name, 0), reference_dof(name, 1)]]
        energy = 0.0
        for start, end, _ in reference_bars(params):
            along = np.outer(1 - s, v_nodes[start]) + np.outer(s, v_nodes[end])
            energy += 0.5 * params.bar_mass * np.sum(w * np.sum(along**2, axis=1))
        assert 0.5 * v @ M @ v == pytest.approx(energy, rel=1e-13)


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_stiffness_symmetric_positive_definite_and_rigid_modes(params):
    model = Crane(params)
    k_b = params.bar_stiffness
    for t in TIMES:
        K = model.stiffness(t)
        dense = K.toarray()
        assert abs(K - K.T).max() <= 1e-14 * abs(K).max()
        eigenvalues = np.linalg.eigvalsh(dense)
        # PSD; in fact definite: with the LABs the truss is statically determinate.
        assert eigenvalues.min() > 1e-6 * eigenvalues.max()
        R = model.rigid_jacobian(t)
        G = model.lab_matrix(t)
        non_lab = dense - k_b * (G.T @ G).toarray()
        np.testing.assert_allclose(non_lab, reference_stiffness(params, t, labs=False), atol=1e-12 * k_b)
        assert np.abs(non_lab @ R).max() <= 1e-12 * k_b
        assert np.abs(dense @ R).max() > 0.1 * k_b * params.depth  # the LABs are stretched
        GR = (G @ R)
        np.testing.assert_allclose(GR - np.diag(np.diag(GR)), 0.0, atol=1e-14)
        assert np.all(np.abs(np.diag(GR)) > 0.5 * params.depth)


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_vectorised_assembly_equals_per_bar_loop(params):
    model = Crane(params)
    M_ref = reference_mass(params)
    for t in TIMES:
        K_ref = reference_stiffness(params, t)
        assert relative(model.stiffness(t), K_ref) <= 1e-12
        # the load, with the reference accelerations from a Cauchy integral
        # of the reference positions in complex time
        (acceleration,) = cauchy_derivatives(
            lambda tau: reference_positions(params, reference_angles(params, tau)), t, [2],
            radius=0.2, points=64,
        )
        p_ref = -M_ref @ acceleration
        assert relative(model.load(t), p_ref) <= 1e-12
    # the load vectorised over time columns
    t = np.array(TIMES)
    np.testing.assert_allclose(model.load(t), np.stack([model.load(s) for s in t], axis=1), rtol=1e-14, atol=1e-14)


def test_large_crane_is_fast_and_consistent():
    model = Crane(CraneParameters.scaled(1000))
    assert model.n == 4000
    K = model.stiffness(0.7)
    assert K.nnz == 40 * 1000 - 24
    K12 = model.stiffness_derivative(0.7, 12)
    assert np.all(np.isfinite(K12.data))
    p = model.load_derivative(0.7, 12)
    assert p.shape == (4000,)
    u = np.random.default_rng(0).standard_normal((4000, 3))
    np.testing.assert_allclose(
        model.lab_forces(0.7, u), model.parameters.bar_stiffness * (model.lab_matrix(0.7) @ u),
        rtol=1e-12, atol=1e-12 * model.parameters.bar_stiffness,
    )


# -------------------------------------------------------- exact derivatives
@pytest.mark.parametrize("params", [PAPER, FIVE])
@pytest.mark.parametrize("t0", [0.0, 0.37, 1.5])
def test_taylor_sum_of_stiffness_and_load_derivatives_reproduces_the_function(params, t0):
    model = Crane(params)
    h = 0.05
    for step in (h, -h):
        K_sum = sum(model.stiffness_derivative(t0, j) * step**j / factorial(j) for j in range(13))
        assert relative(K_sum, model.stiffness(t0 + step)) <= 1e-12
        p_sum = sum(model.load_derivative(t0, j) * step**j / factorial(j) for j in range(13))
        assert relative(p_sum, model.load(t0 + step)) <= 1e-12


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_low_order_derivatives_match_finite_differences(params):
    model = Crane(params)
    t0, step = 0.61, 1e-4
    for j in range(1, 4):
        fd_K = (model.stiffness_derivative(t0 + step, j - 1)
                - model.stiffness_derivative(t0 - step, j - 1)) / (2 * step)
        assert relative(fd_K, model.stiffness_derivative(t0, j)) <= 1e-6
        fd_p = (model.load_derivative(t0 + step, j - 1) - model.load_derivative(t0 - step, j - 1)) / (2 * step)
        assert relative(fd_p, model.load_derivative(t0, j)) <= 1e-6


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_high_order_derivatives_match_a_cauchy_integral_of_the_loop_assembly(params):
    model = Crane(params)
    t0 = 0.83
    orders = list(range(1, 13))
    K_cauchy = cauchy_derivatives(lambda tau: reference_stiffness(params, tau), t0, orders)
    x_cauchy = cauchy_derivatives(
        lambda tau: reference_positions(params, reference_angles(params, tau)), t0,
        [j + 2 for j in orders], radius=1.0,  # x_r is entire: a wide circle
    )
    M_ref = reference_mass(params)
    for j, K_j, x_j in zip(orders, K_cauchy, x_cauchy):
        assert relative(model.stiffness_derivative(t0, j), K_j) <= 1e-9, j
        assert relative(model.load_derivative(t0, j), -M_ref @ x_j) <= 1e-9, j


def test_derivatives_are_consistent_under_a_shift_of_the_expansion_point(crane):
    # K^(j)(t0 + h) = sum_i K^(j+i)(t0) h^i / i!  for every j, up to order 12.
    t0, h = 0.4, 0.03
    coefficients = crane.stiffness_taylor(t0, 40)
    for j in (1, 6, 12):
        shifted = sum(
            coefficients[j + i] * (factorial(j + i) / factorial(i)) * h**i for i in range(41 - j)
        )
        assert relative(shifted, crane.stiffness_derivative(t0 + h, j)) <= 1e-11


def test_system_wires_the_model(crane):
    system = crane.system()
    assert isinstance(system, SecondOrderSystem)
    assert system.n == 8 and not system.time_invariant and not system.load_constant
    assert system.affine_stiffness is not None and system.affine_load is not None
    np.testing.assert_array_equal(system.u0, 0.0)
    np.testing.assert_array_equal(system.v0, 0.0)
    assert system.t0 == 0.0
    assert crane_system().n == 8


@pytest.mark.parametrize("parameters", [CraneParameters(), CraneParameters(n_sections=3, amplitudes=(0.1, -0.25, 0.2))],
                         ids=["paper", "three_sections"])
def test_affine_evaluation_agrees_with_the_bar_by_bar_assembly(parameters):
    # Two independent computations: the system's affine terms (constant bars,
    # five changing directions, two load weights) and the model's assembly
    # over every bar, with its own Taylor series of the node coordinates.
    crane = Crane(parameters)
    system = crane.system()
    rng = np.random.default_rng(3)
    u = rng.standard_normal((crane.n, 2))
    for t in (0.13, 0.37, 1.23, 1.81):  # (odd derivatives vanish at 0 and 1 s)
        assert relative(system.stiffness_at(t), crane.stiffness(t)) <= 1e-14
        assert relative(system.load_at(t), crane.load(t)) <= 1e-14
        assert relative(system.stiffness_apply(t, u), crane.stiffness(t) @ u) <= 1e-14
        expected = spla.spsolve(crane.mass.tocsc(), crane.load(t)[:, None] - crane.stiffness(t) @ u)
        assert relative(system.acceleration(t, u), expected) <= 1e-13
        for order in range(1, 9):
            assert relative(system.stiffness_derivative_at(t, order), crane.stiffness_derivative(t, order)) <= 1e-13
            assert relative(system.load_derivative_at(t, order), crane.load_derivative(t, order)) <= 1e-13


# ---------------------------------------------------------------- series
finite = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(st.lists(finite, min_size=6, max_size=6), st.lists(finite, min_size=6, max_size=6))
def test_series_arithmetic_is_consistent(a, b):
    a = np.array(a)
    b = np.array(b)
    b[0] = 1.0 + abs(b[0])
    a_pos = a.copy()
    a_pos[0] = 1.0 + abs(a[0])
    np.testing.assert_allclose(series.mul(series.div(a, b), b), a, atol=1e-9)
    root = series.sqrt(a_pos)
    np.testing.assert_allclose(series.mul(root, root), a_pos, atol=1e-9)
    np.testing.assert_allclose(series.mul(series.exp(a), series.exp(-a)), np.eye(6)[0], atol=1e-8)


def test_series_against_known_expansions():
    s = np.zeros(9)
    s[1] = 1.0
    one = np.eye(9)[0]
    np.testing.assert_allclose(series.exp(s), [1 / factorial(j) for j in range(9)])
    np.testing.assert_allclose(series.div(one, one - s), np.ones(9))
    binomial = [1.0]
    for j in range(1, 9):
        binomial.append(binomial[-1] * (0.5 - j + 1) / j)
    np.testing.assert_allclose(series.sqrt(one + s), binomial)
    t0 = 0.3
    c = series.cos_pi_series(t0, 8)
    assert series.evaluate(c, 0.01) == pytest.approx(np.cos(np.pi * (t0 + 0.01)), rel=1e-15)


# ------------------------------------------------ integration and LAB forces
def test_reference_figures_of_the_paper_case(crane, linear_paper):
    t = np.linspace(0.0, 2.0, 2001)
    u = linear_paper.sol(t)[: crane.n]
    tip = crane.tip_displacement(u)
    peak = np.argmax(tip)
    # The reference numbers of docs/models.md, within the tolerances stated there (one source: the
    # constants the crane notebook compares with).
    from reducedbasis_studies.crane_reference_findings import TAU_PEAKS, TIP_PEAK, TIP_PEAK_TIME

    assert abs(tip[peak] - TIP_PEAK.value) <= TIP_PEAK.tolerance
    assert abs(t[peak] - TIP_PEAK_TIME.value) <= TIP_PEAK_TIME.tolerance
    tau = crane.lab_forces(t, u)
    for k, reference in enumerate(TAU_PEAKS):
        assert abs(np.abs(tau[k]).max() - reference.value) <= reference.tolerance
    np.testing.assert_array_equal(tau[:, 0], 0.0)
    # vectorised outputs equal column-by-column calls
    columns = [0, 700, 1140]
    for i in columns:
        assert crane.tip_displacement(u[:, i]) == tip[i]
        np.testing.assert_allclose(crane.lab_forces(t[i], u[:, i]), tau[:, i], rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(
            crane.lab_forces(t[i], u[:, i]), crane.parameters.bar_stiffness * (crane.lab_matrix(t[i]) @ u[:, i]),
            rtol=1e-13, atol=1e-12,
        )


def test_lab_forces_two_ways_agree_with_independent_accelerations(crane, linear_paper):
    t = np.linspace(0.01, 1.99, 199)
    u = linear_paper.sol(t)[: crane.n]
    tau = crane.lab_forces(t, u)
    scale = np.abs(tau).max()
    # u'' from central differences of the dense-output velocity ...
    h = 1e-4
    acceleration = (linear_paper.sol(t + h)[crane.n:] - linear_paper.sol(t - h)[crane.n:]) / (2 * h)
    upper = crane.lab_forces_from_upper(t, acceleration)
    assert np.abs(upper - tau).max() <= 1e-6 * scale
    # ... and from second differences of u
    h = 1e-3
    acceleration = (linear_paper.sol(t + h)[: crane.n] - 2 * u + linear_paper.sol(t - h)[: crane.n]) / h**2
    upper = crane.lab_forces_from_upper(t, acceleration)
    assert np.abs(upper - tau).max() <= 1e-5 * scale
    # a wrong acceleration is detected: the check can fail
    assert np.abs(crane.lab_forces_from_upper(t, 0 * acceleration) - tau).max() > 0.1 * scale
    # single-vector call agrees with the vectorised one
    np.testing.assert_allclose(crane.lab_forces_from_upper(t[5], acceleration[:, 5]), upper[:, 5], rtol=1e-13)


@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_upper_partition_uses_the_jacobian_transpose(params):
    # (G R)^T tau = -R^T M (u'' + x_r'') with R and G formed explicitly.
    model = Crane(params)
    t = 0.9
    acceleration = np.random.default_rng(1).standard_normal(model.n)
    R = model.rigid_jacobian(t)
    GR = (model.lab_matrix(t) @ R)
    rhs = -R.T @ (model.mass @ (acceleration + model.rigid_accelerations(t)))
    np.testing.assert_allclose(model.lab_forces_from_upper(t, acceleration), np.linalg.solve(GR.T, rhs), rtol=1e-12)


# ----------------------------------------------------------- exact model
@pytest.mark.parametrize("params", [PAPER, FIVE])
def test_exact_internal_force_linearises_to_minus_K_u(params):
    model = Crane(params)
    t = 0.77
    x_r = model.rigid_positions(t)
    np.testing.assert_allclose(exact_internal_force(model, t, x_r), 0.0, atol=1e-10)  # stress-free
    direction = np.random.default_rng(2).standard_normal(model.n)
    K = model.stiffness(t)
    remainders = []
    for eps in (1e-3, 5e-4):
        force = exact_internal_force(model, t, x_r + eps * direction)
        remainders.append(np.linalg.norm(force + eps * (K @ direction)))
    assert remainders[0] / remainders[1] == pytest.approx(4.0, rel=0.05)  # O(eps^2)
    assert remainders[0] <= 1e-2 * np.linalg.norm(1e-3 * (K @ direction))


def test_exact_model_agrees_with_linear_to_first_order(exact_vs_linear):
    full, half = exact_vs_linear[1.0], exact_vs_linear[0.5]
    ratio = full["max_difference"] / half["max_difference"]
    assert 3.5 <= ratio <= 4.5
    # relative to the response the difference halves
    assert 1.7 <= full["vector_relative"] / half["vector_relative"] <= 2.3
    # paper case (measured: 1.5 % of the tip peak in the tip, 3.4 % in the vector)
    assert 0.005 <= full["tip_relative"] <= 0.03
    assert 0.015 <= full["vector_relative"] <= 0.07
    # exact LAB forces agree with the linear ones within a few percent
    tau_lin, tau_exact = full["tau_lin"], full["tau_exact"]
    assert np.abs(tau_exact - tau_lin).max() <= 0.05 * np.abs(tau_lin).max()
    np.testing.assert_allclose(tau_exact[:, 0], 0.0, atol=1e-9)
