"""The space crane (reducedbasis.models.space_crane) against independent computations.

References written here, not taken from the model: the joint rotations by
scipy's Rotation, the rigid motion by a per-node loop in complex time (its
derivatives by the Cauchy integral), the stiffness by a per-element dense loop.
"""

from __future__ import annotations

from math import factorial

import numpy as np
import pandas as pd
import pytest
import scipy.sparse as sp
from scipy.spatial.transform import Rotation

from reducedbasis.fixed_step import generalized_alpha
from reducedbasis.fixed_step_windows import fixed_step_segments, fixed_step_windows
from reducedbasis.models.space_crane import SpaceCrane, SpaceCraneParameters
from reducedbasis.models.space_crane_geometry import LAB, SpaceCraneGeometry
from reducedbasis.models.space_crane_motion import body_series
from reducedbasis.projection import project
from reducedbasis.windows import TimeGrid, simulate_reduced
from reducedbasis_studies.space_crane import reduced_accelerations
from space_crane_exudyn import simulate_exudyn

SMALL = SpaceCraneParameters()
SUBDIVIDED = SpaceCraneParameters(n_booms=2, bays=2, segments=3, amplitudes=(0.3, -0.5), duration=30.0)
FRACTIONS = (0.0, 0.15, 0.5, 0.87)  # of the manoeuvre's duration


def times_of(crane) -> list[float]:
    return [fraction * crane.parameters.duration for fraction in FRACTIONS]


@pytest.fixture(scope="module", params=[SMALL, SUBDIVIDED], ids=["default", "subdivided"])
def crane(request) -> SpaceCrane:
    return SpaceCrane(request.param)


# ------------------------------------------------------------ references
def reference_angles(params: SpaceCraneParameters, t):
    """theta_k(t) on [0, D] (complex t allowed, near the real segment): Theta_k (tau - sin(2 pi tau)/(2 pi))."""
    tau = np.asarray(t) / params.duration
    return np.multiply.outer(np.asarray(params.amplitudes), tau - np.sin(2 * np.pi * tau) / (2 * np.pi))


def rodrigues(axis, angle):
    """Rotation about the unit ``axis`` by ``angle`` (complex allowed), shape angle.shape + (3, 3)."""
    x, y, z = axis
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    angle = np.asarray(angle)[..., None, None]
    return np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * (skew @ skew)


def reference_node_positions(geometry: SpaceCraneGeometry, t) -> np.ndarray:
    """Every node's position (n_nodes, 3, n_t) by the body recursion, node by node."""
    params = geometry.parameters
    t = np.atleast_1d(np.asarray(t))
    theta = reference_angles(params, t)
    rotations = [np.broadcast_to(np.eye(3), t.shape + (3, 3))]
    shifts = [np.zeros(t.shape + (3,))]
    for k in range(params.n_booms):
        rotation = rotations[-1] @ rodrigues(geometry.hinge_axes[k], theta[k])
        hinge = geometry.hinge_points[k]
        shifts.append(shifts[-1] + (rotations[-1] - rotation) @ hinge)
        rotations.append(rotation)
    out = np.empty((geometry.reference.shape[0], 3, t.size), dtype=np.result_type(t, float))
    for node, (position, body) in enumerate(zip(geometry.reference, geometry.owner)):
        out[node] = (shifts[body] + rotations[body] @ position).T
    return out


def reference_free(geometry: SpaceCraneGeometry, nodes: np.ndarray) -> np.ndarray:
    return nodes[geometry.free].reshape(geometry.n, -1)


def cauchy_derivatives(function, t0: float, orders, radius: float, points: int = 128):
    phi = 2 * np.pi * np.arange(points) / points
    values = function(t0 + radius * np.exp(1j * phi))
    return [np.real(np.mean(values * np.exp(-1j * j * phi), axis=-1)) * factorial(j) / radius**j for j in orders]


def reference_stiffness(crane: SpaceCrane, t: float) -> np.ndarray:
    """Dense ``sum_b k_b (grad l_b)(grad l_b)^T`` plus the bending springs, element by element."""
    geometry = crane.geometry
    nodes = reference_node_positions(geometry, t)[:, :, 0]
    full = np.zeros((3 * nodes.shape[0], 3 * nodes.shape[0]))
    for (start, end), k in zip(geometry.bars, geometry.bar_stiffness):
        g = nodes[end] - nodes[start]
        g /= np.linalg.norm(g)
        gradient = np.zeros(full.shape[0])
        gradient[3 * start:3 * start + 3], gradient[3 * end:3 * end + 3] = -g, g
        full += k * np.outer(gradient, gradient)
    for triple, c in zip(geometry.bends, geometry.bend_stiffness):
        for p, weight_p in zip(triple, (1, -2, 1)):
            for q, weight_q in zip(triple, (1, -2, 1)):
                full[3 * p:3 * p + 3, 3 * q:3 * q + 3] += c * weight_p * weight_q * np.eye(3)
    dofs = (3 * geometry.free[:, None] + np.arange(3)).ravel()
    return full[np.ix_(dofs, dofs)]


def relative(a, b) -> float:
    a = a.toarray() if sp.issparse(a) else np.asarray(a)
    b = b.toarray() if sp.issparse(b) else np.asarray(b)
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


# ------------------------------------------------------------ parameters
@pytest.mark.parametrize("change, name", [
    (dict(n_booms=0), "n_booms"), (dict(bays=1.5), "bays"), (dict(segments=0), "segments"),
    (dict(edge=-1.0), "edge"), (dict(payload=-1.0), "payload"), (dict(duration=float("nan")), "duration"),
    (dict(amplitudes=(0.1, 0.2)), "amplitudes"), (dict(amplitudes=(0.1, 0.2, 2.0)), "amplitudes"),
    (dict(mass_matrix="diagonal"), "mass_matrix"),
])
def test_bad_parameters_are_refused_by_name(change, name):
    with pytest.raises(ValueError, match=name):
        SpaceCraneParameters(**change)


@pytest.mark.parametrize("n_booms, bays, segments", [(1, 1, 1), (3, 2, 1), (2, 3, 4), (4, 1, 2)])
def test_the_dof_count_is_the_documented_formula(n_booms, bays, segments):
    params = SpaceCraneParameters(n_booms=n_booms, bays=bays, segments=segments, amplitudes=(0.1,) * n_booms)
    geometry = SpaceCraneGeometry(params)
    assert geometry.n == params.n_dof
    assert geometry.labs.size == n_booms and np.all(geometry.bar_kind[geometry.labs] == LAB)
    if segments == 1:  # statically determinate: one bar per DOF, no springs
        assert geometry.n_bars == geometry.n and geometry.bends.size == 0


def test_the_lumped_mass_puts_half_of_each_element_on_each_free_end():
    consistent, lumped = SpaceCrane(SUBDIVIDED), SpaceCrane(SpaceCraneParameters(**{
        **SUBDIVIDED.__dict__, "mass_matrix": "lumped"}))
    geometry = lumped.geometry
    assert (lumped.mass - sp.diags(lumped.mass.diagonal())).count_nonzero() == 0
    free_ends = (geometry.node_dof[geometry.bars] >= 0).sum(axis=1)
    expected = np.sum(geometry.bar_mass / 2 * free_ends) + SUBDIVIDED.payload
    np.testing.assert_allclose(lumped.mass.diagonal().sum() / 3, expected, rtol=1e-13)
    np.testing.assert_allclose(consistent.mass.sum() / 3 + np.sum(geometry.bar_mass[free_ends == 1]) / 6, expected,
                               rtol=1e-13)


# ------------------------------------------------------------ rigid motion
def test_joint_rotations_are_scipys_composed_rotations():
    crane = SpaceCrane()
    geometry = crane.geometry
    for t in times_of(crane):
        rotations, _ = body_series(geometry, t, 0)
        composed = Rotation.identity()
        for k, theta in enumerate(reference_angles(SMALL, t)):
            axis = composed.apply(geometry.hinge_axes[k])
            composed = Rotation.from_rotvec(theta * axis) * composed
            np.testing.assert_allclose(rotations[0, 0, k + 1], composed.as_matrix(), atol=1e-14)


def test_rigid_motion_and_its_derivatives_equal_the_node_loop(crane):
    geometry = crane.geometry
    for t in times_of(crane)[1:]:
        np.testing.assert_allclose(crane.rigid_positions(t), reference_free(geometry, reference_node_positions(
            geometry, t))[:, 0], rtol=0, atol=1e-12 * crane.parameters.bay_length)
        velocity, acceleration, jerk = cauchy_derivatives(
            lambda tau: reference_free(geometry, reference_node_positions(geometry, tau)), t, [1, 2, 3], radius=2.0)
        scale = np.abs(acceleration).max()
        np.testing.assert_allclose(crane.rigid_velocities(t), velocity, atol=1e-10 * np.abs(velocity).max())
        np.testing.assert_allclose(crane.rigid_accelerations(t), acceleration, atol=1e-9 * scale)
        np.testing.assert_allclose(-crane.mass @ acceleration, crane.load(t), atol=1e-9 * np.abs(crane.load(t)).max())
        np.testing.assert_allclose(crane.load_derivative(t, 1), -crane.mass @ jerk,
                                   atol=1e-8 * np.abs(crane.mass @ jerk).max())


def test_only_the_labs_change_length(crane):
    geometry = crane.geometry
    reference = np.linalg.norm(geometry.reference[geometry.bars[:, 1]] - geometry.reference[geometry.bars[:, 0]],
                               axis=1)
    fixed = geometry.bar_kind != LAB
    for t in times_of(crane):
        nodes = reference_node_positions(geometry, t)[:, :, 0]
        lengths = np.linalg.norm(nodes[geometry.bars[:, 1]] - nodes[geometry.bars[:, 0]], axis=1)
        np.testing.assert_allclose(lengths[fixed], reference[fixed], rtol=1e-13)
        if t > 0:
            assert np.all(np.abs(lengths[geometry.labs] - reference[geometry.labs]) > 1e-3)


def test_the_rest_to_rest_manoeuvre_starts_and_ends_at_rest():
    """At rest and unloaded at 0 and just before D (the manoeuvre's own formula), and continuous into the hold."""
    crane = SpaceCrane()
    end = SMALL.duration
    # Just before D the load vanishes like (2 pi)^2 epsilon (epsilon = 1e-7), the rate like its square.
    for t, load_bound in ((0.0, 1e-12), (end * (1 - 1e-7), 1e-5), (end, 1e-12), (end + 5.0, 1e-12)):
        assert np.abs(crane.rigid_velocities(t)).max() < 1e-12
        assert np.abs(crane.load(t)).max() < load_bound * np.abs(crane.load(end / 4)).max()
    np.testing.assert_allclose(crane.rigid_positions(end * (1 - 1e-9)), crane.rigid_positions(end), rtol=0,
                               atol=1e-9 * SMALL.bay_length)
    assert np.abs(crane.rigid_positions(end) - crane.rigid_positions(0.0)).max() > SMALL.bay_length


# -------------------------------------------------------------- stiffness
def test_stiffness_is_the_element_loop_and_positive_definite(crane):
    for t in times_of(crane):
        stiffness = crane.stiffness(t)
        assert relative(stiffness, reference_stiffness(crane, t)) <= 1e-13
        assert np.linalg.eigvalsh(stiffness.toarray()).min() > 0


def test_derivatives_of_stiffness_and_load_are_their_taylor_series(crane):
    """K(t + h) and p(t + h) from the exact derivatives at t, summed as a Taylor series, for a finite h."""
    t, h = 0.26 * crane.parameters.duration, 0.03 * crane.parameters.duration
    stiffness, load = crane.stiffness(t), crane.load(t)
    for order in range(1, 11):
        stiffness = stiffness + crane.stiffness_derivative(t, order) * (h**order / factorial(order))
        load = load + crane.load_derivative(t, order) * (h**order / factorial(order))
    assert relative(stiffness, crane.stiffness(t + h)) <= 1e-9
    assert relative(load, crane.load(t + h)) <= 1e-9
    first = (crane.stiffness(t + 1e-4) - crane.stiffness(t - 1e-4)) / 2e-4
    assert relative(crane.stiffness_derivative(t, 1), first) <= 1e-6


def test_affine_stiffness_is_the_element_loop_with_its_derivatives(crane):
    """The 45 N rotation terms, the LAB terms and the springs sum to K(t); their derivatives are exact."""
    terms = crane.affine_stiffness()
    assert terms.matrix_terms.count == 45 * crane.n_booms and terms.n_terms == crane.n_booms and terms.symmetric
    u = np.random.default_rng(4).standard_normal(crane.n)
    for t in times_of(crane):
        reference = reference_stiffness(crane, t)
        assert relative(terms(t), reference) <= 1e-13
        assert np.abs(terms.apply(t, u) - reference @ u).max() <= 1e-13 * np.abs(reference @ u).max()
    t = 0.41 * crane.parameters.duration
    for order in (1, 2, 5):
        assert relative(terms.derivative(t, order), crane.stiffness_derivative(t, order)) <= 1e-12
    # projected once, each reduced evaluation is the projection of K(t)
    basis = np.linalg.qr(np.random.default_rng(5).standard_normal((crane.n, 7)))[0]
    reduced, _ = terms.project(basis, basis)
    for t in times_of(crane):
        assert relative(reduced(t), basis.T @ reference_stiffness(crane, t) @ basis) <= 1e-12


def test_joint_rotations_strain_only_their_lab(crane):
    """R = dx_r/dtheta: the stiffness without the LABs annihilates it, and G R is diagonal."""
    geometry = crane.geometry
    for t in times_of(crane):
        jacobian = crane.rigid_jacobian(t)
        lab = crane.lab_matrix(t)
        without_labs = crane.stiffness(t) - lab.T @ sp.diags(geometry.bar_stiffness[geometry.labs]) @ lab
        assert np.abs(without_labs @ jacobian).max() <= 1e-12 * abs(crane.stiffness(t)).max()
        lever = lab @ jacobian
        assert np.abs(lever - np.diag(np.diag(lever))).max() <= 1e-12 * np.abs(lever).max()
        assert np.all(np.abs(np.diag(lever)) > 0.1 * crane.parameters.bay_length)
    # and R is the derivative of the positions with respect to the angles
    t, h = 0.4 * crane.parameters.duration, 1e-6
    angle_rate = (reference_angles(crane.parameters, t + h) - reference_angles(crane.parameters, t - h)) / (2 * h)
    np.testing.assert_allclose(crane.rigid_jacobian(t) @ angle_rate, crane.rigid_velocities(t),
                               atol=1e-7 * np.abs(crane.rigid_velocities(t)).max())


def test_lab_forces_from_upper_at_several_times_are_the_upper_partition_at_each(crane):
    # (G R)^T tau = -R^T M (u'' + x_r''), formed with G, R and M themselves, one time at a time
    times = np.array([0.13, 0.5, 0.87]) * crane.parameters.duration
    rng = np.random.default_rng(11)
    acceleration = rng.standard_normal((crane.n, times.size))
    basis = np.linalg.qr(rng.standard_normal((crane.n, 4)))[0]
    c_ddot = rng.standard_normal((4, times.size))
    for argument, u_ddot in ((None, acceleration), (basis, basis @ c_ddot)):
        forces = crane.lab_forces_from_upper(times, acceleration if argument is None else c_ddot, argument)
        for j, t in enumerate(times):
            jacobian = crane.rigid_jacobian(t)
            inertia = -jacobian.T @ (crane.mass @ (u_ddot[:, j] + crane.rigid_accelerations(t)))
            expected = inertia / np.diag(crane.lab_matrix(t) @ jacobian)
            np.testing.assert_allclose(forces[:, j], expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())
            single = crane.lab_forces_from_upper(t, u_ddot[:, j])
            np.testing.assert_allclose(single, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())


# ------------------------------------------------------------ LAB forces
@pytest.fixture(scope="module")
def unreduced():
    crane = SpaceCrane()
    run = generalized_alpha(crane.system(), 0.02, 1200, rho_inf=0.8, output_every=10, keep=("u", "v", "a"))
    return crane, run


def test_lab_forces_by_both_routes_agree(unreduced):
    crane, run = unreduced
    tau = crane.lab_forces(run.t, run.u)
    scale = np.abs(tau).max()
    upper = crane.lab_forces_from_upper(run.t, run.a)
    assert np.abs(upper - tau).max() <= 3e-4 * scale
    assert np.abs(crane.lab_forces_from_upper(run.t, 0 * run.a) - tau).max() > 0.05 * scale
    np.testing.assert_allclose(crane.lab_forces(run.t[7], run.u[:, 7]), tau[:, 7], rtol=1e-13)
    assert np.all(tau[:, 0] == 0) and crane.tip_displacement(run.u).max() > 0.01
    # the reduced route (u'' = Q c'', nothing n-sized per time) is the same computation
    basis = np.linalg.qr(np.random.default_rng(6).standard_normal((crane.n, 9)))[0]
    c_ddot = np.random.default_rng(7).standard_normal((9, run.t.size))
    np.testing.assert_allclose(crane.lab_forces_from_upper(run.t, c_ddot, basis),
                               crane.lab_forces_from_upper(run.t, basis @ c_ddot), rtol=1e-10, atol=1e-9 * scale)
    with pytest.raises(ValueError, match=r"acceleration must be a finite array of shape \(9,\)"):
        crane.lab_forces_from_upper(run.t, basis @ c_ddot, basis)


def test_a_complete_basis_reproduces_the_unreduced_run(unreduced):
    crane, run = unreduced
    basis = np.linalg.qr(np.random.default_rng(3).standard_normal((crane.n, crane.n)))[0]
    reduced = project(crane.system(), basis)
    again = generalized_alpha(reduced.system, 0.02, 1200, rho_inf=0.8, output_every=10)
    scale = np.abs(run.u).max()
    assert np.abs(reduced.reconstruct(again.u) - run.u).max() <= 1e-9 * scale


def test_modes_of_each_windows_configurations_give_the_unreduced_tip_and_lab_forces(unreduced):
    """Modal bases of three configurations per window follow the turning booms; those of its start alone do not."""
    crane, run = unreduced
    system, grid = crane.system(), TimeGrid(0.2, 120)
    peaks = np.abs(crane.tip_rows() @ run.u).max(), np.abs(crane.lab_forces_from_upper(run.t, run.a)).max()
    errors = {}
    for points in (1, 3):
        reduced = simulate_reduced(system, "modal", 30, grid, 8.0, basis_options={"points": points, "span": 8.0},
                                   segment_integrator=fixed_step_segments(0.02),
                                   reduced_integrator=fixed_step_windows(0.1))
        forces = np.hstack([crane.lab_forces_from_upper(t, c_ddot, basis)
                            for t, c_ddot, basis in reduced_accelerations(reduced)])
        errors[points] = (np.abs(crane.tip_rows() @ (reduced.u - run.u)).max() / peaks[0],
                          np.abs(forces - crane.lab_forces_from_upper(run.t, run.a)).max() / peaks[1])
    assert max(errors[3]) <= 1e-3 and min(errors[1]) > 10 * max(errors[3]), errors


def test_the_tabulated_rigid_motion_is_the_same_numbers_and_the_integrators_ask_for_it():
    tabulated, fresh = SpaceCrane(), SpaceCrane()
    times = 3.0 + 0.1 * np.arange(40)
    tabulated.tabulate(times)
    table = tabulated._series_table
    for t in times[::7]:
        for order in (0, 1, 2):
            for mine, theirs, kept in zip(tabulated.body_numbers_series(t, order),
                                          fresh.body_numbers_series(t, order), table[1:]):
                assert np.array_equal(mine, theirs) and np.shares_memory(mine, kept)  # read from the table
    assert np.array_equal(tabulated.system().load(times[5]), fresh.system().load(times[5]))
    # a fixed-step run hands its step times to the model through the system (SecondOrderSystem.tabulate),
    # and so does a reduced one: the projection keeps the hook
    generalized_alpha(tabulated.system(), 0.05, 10, rho_inf=0.8)
    assert set(tabulated._series_table[0]) == {0.05 * k for k in range(11)}
    basis = np.linalg.qr(np.random.default_rng(2).standard_normal((tabulated.n, 3)))[0]
    generalized_alpha(project(tabulated.system(), basis).system, 0.1, 4, rho_inf=0.8)
    assert set(tabulated._series_table[0]) == {0.1 * k for k in range(5)}
    with pytest.raises(ValueError, match="times must be finite"):
        tabulated.tabulate([0.0, np.nan])


def test_a_run_pickles_without_its_window_models(unreduced):
    import pickle

    crane, _ = unreduced
    run = simulate_reduced(crane.system(), "path_derivatives", 4, TimeGrid(0.2, 10), 1.0,
                           segment_integrator=fixed_step_segments(0.02), reduced_integrator=fixed_step_windows(0.1))
    assert all(window.model is not None for window in run.windows)
    again = pickle.loads(pickle.dumps(run))  # (a time-varying model's functions are local closures)
    assert np.array_equal(again.u, run.u) and all(window.model is None for window in again.windows)
    assert np.array_equal(again.windows[1].basis, run.windows[1].basis)
    with pytest.raises(ValueError, match="keep no projected model"):
        reduced_accelerations(again)


def test_a_configuration_shared_by_two_windows_is_solved_once_for_the_same_run():
    # span = T: each window's last configuration is the next one's first; its modes are reused
    crane = SpaceCrane()
    system, grid = crane.system(), TimeGrid(0.2, 60)
    runs = {}
    for reused in (True, False):  # the run's own dict of modes (the default), or none
        options = {"points": 3, "span": 4.0, **({} if reused else {"modes": None})}
        runs[reused] = simulate_reduced(system, "modal", 12, grid, 4.0, basis_options=options,
                                        segment_integrator=fixed_step_segments(0.02),
                                        reduced_integrator=fixed_step_windows(0.1))
    shared, alone = runs[True], runs[False]
    assert len(shared.windows) == 3
    assert np.array_equal(shared.u, alone.u)
    per_window = [(a.basis_flops, b.basis_flops) for a, b in zip(shared.windows, alone.windows)]
    assert per_window[0][0] == per_window[0][1]  # the first window solves all three
    solve = per_window[0][1] / 3  # (the selector's share is small beside three dense eigensolvers)
    for with_modes, without in per_window[1:]:
        assert 0.5 * solve < without - with_modes <= 1.01 * solve


def test_bad_arguments_are_refused_by_name():
    crane = SpaceCrane()
    with pytest.raises(ValueError, match="parameters"):
        SpaceCrane("big")
    with pytest.raises(ValueError, match="u must"):
        crane.lab_forces(0.0, np.zeros(5))
    with pytest.raises(ValueError, match="t must"):
        crane.lab_forces(np.zeros(3), np.zeros((crane.n, 2)))
    with pytest.raises(ValueError, match="order"):
        crane.stiffness_derivative(1.0, -1)
    for bad_time in (float("inf"), np.array([1.0, 2.0]), None, "x"):
        with pytest.raises(ValueError, match="t must"):
            crane.stiffness(bad_time)
    with pytest.raises(ValueError, match="t must"):
        crane.load("x")
    for bad_order in ("a", None, 1.5):
        with pytest.raises(ValueError, match="order"):
            crane.stiffness_derivative(1.0, bad_order)
    with pytest.raises(ValueError, match="u must"):
        crane.tip_displacement(np.full(crane.n, np.nan))
    with pytest.raises(ValueError, match="mass_matrix"):
        SpaceCraneParameters(mass_matrix=np.array("lumped"))
    rotations, _, _ = crane.body_numbers_series(3.0, 2)
    with pytest.raises(ValueError):
        rotations[0] *= 0.0  # the cache is read-only


def test_exudyns_geometrically_exact_run_agrees_to_the_linearisation_error():
    """Exudyn (mass points, nonlinear axial springs, LAB strokes commanded) against the linear model.

    Both with the lumped masses, over a 24-s manoeuvre at 1, 1/2 and 1/4 of the
    default joint amplitudes: the relative tip difference is below 1 % at the
    smallest and falls with the amplitude at least about linearly (the models
    agree to first order). Each is converged in the step (measured: 0.05 s and
    0.01 s give the same differences to three digits).
    """
    differences = []
    for scale in (1.0, 0.5, 0.25):
        params = SpaceCraneParameters(duration=24.0, mass_matrix="lumped",
                                      amplitudes=tuple(scale * a for a in SMALL.amplitudes))
        crane = SpaceCrane(params)
        times, exact = simulate_exudyn(crane, 0.05, 480, 2)
        linear = generalized_alpha(crane.system(), 0.05, 480, rho_inf=0.8, output_every=2)
        np.testing.assert_allclose(times, linear.t, rtol=0, atol=1e-12)
        tip, tip_linear = crane.tip_displacement(exact), crane.tip_displacement(linear.u)
        differences.append(np.abs(tip - tip_linear).max() / tip_linear.max())
    assert differences[2] < 0.01
    assert differences[0] > differences[1] > differences[2] and differences[0] > 4 * differences[2]


# ------------------------------------------------------------ the study
def test_the_study_writes_the_same_bytes_twice(tmp_path):
    """data/space_crane.csv repeats byte for byte (docs/outputs.md); its tables and findings are complete."""
    from reducedbasis.io import write_csv
    from reducedbasis_studies.settings import SpaceCraneSettings
    from reducedbasis_studies.space_crane import runs_table, series_table, space_crane_study
    from reducedbasis_studies.space_crane_findings import space_crane_findings

    settings = SpaceCraneSettings.from_config({"duration": 4.0, "T": 2.0, "methods": ["modal", "snapshots",
                                               "path_derivatives"], "dt": 0.1, "step": 0.05,
                                               "control_targets": [0.01], "control_t_min": 1.0}, "space_crane")
    paths = []
    for run in range(2):
        study = space_crane_study(settings)
        paths.append(write_csv(series_table(study), tmp_path / f"space_crane{run}.csv"))
    assert paths[0].read_bytes() == paths[1].read_bytes()
    table = runs_table(study)
    twins = table[table.target_rel.notna()]
    table = table[table.target_rel.isna()]
    assert list(table.method) == ["full"] + 4 * ["modal"] + 2 * ["snapshots"] + 2 * ["path_derivatives"]
    assert list(table.points) == [0, 1, 3, 1, 3, 1, 1, 1, 1]
    assert list(table.form) == ["none"] + 2 * ["standard"] + 2 * ["mass_normalized"] + 2 * ["standard",
                                                                                             "mass_normalized"]
    # The error-controlled twins: their bound is an upper bound of the tip error they reach, its work
    # part of theirs; never an update sooner than t_min (4 s / 1 s: at most 3).
    assert list(twins.method) == ["snapshots_controlled", "path_derivatives_controlled"]
    assert (twins.status == "ok").all() and (twins["T"] == 1.0).all() and (twins.updates <= 3).all()
    assert (twins.err_bound >= twins.tip_error).all() and (twins.bound_flops < twins.solve_flops).all()
    assert table.updates.tolist() == [0] + 8 * [1]
    standard = table[table.form != "mass_normalized"]
    assert np.isfinite(standard[["tip_error", "lab_force_error"]]).all().all() and (standard.status == "ok").all()
    # The mass-normalised form's reduced K is not symmetric: on this crane its windows can grow, and
    # every one of its runs is worse than the same basis in the standard form (notebook 10's finding).
    normalised = table[table.form == "mass_normalized"].reset_index(drop=True)
    assert (normalised.growing_windows.fillna(1) > 0).any() and (normalised.status != "ok").any()
    errors = normalised[["tip_error", "lab_force_error"]].max(axis=1).fillna(np.inf).to_numpy()
    assert (errors > standard.iloc[1:][["tip_error", "lab_force_error"]].max(axis=1).to_numpy()).all()
    series = pd.read_csv(paths[0])  # the standard form's runs only
    assert len(series) == 5 * 21 and series.groupby(["method", "points"]).t.max().eq(4.0).all()
    findings = {finding.topic: finding for finding in space_crane_findings(runs_table(study), 4.0)}
    assert findings["error-controlled updates"].values["twins"] == 2
    assert {"which basis meets the target", "the paper: small jumps at updates (snapshots)"} <= set(findings)
    assert findings["the mass-normalised form"].values["runs"] == 4
    check_summary_rows(study, series)


def test_a_study_of_pod_alone_states_that_no_causal_run_exists():
    """Issue 32: ``methods: [pod]`` stopped notebook 10 (no causal run to rank); the figures show POD's run."""
    from reducedbasis_studies.settings import SpaceCraneSettings
    from reducedbasis_studies.space_crane import runs_table, space_crane_study
    from reducedbasis_studies.space_crane_findings import shown_runs, space_crane_findings

    settings = SpaceCraneSettings.from_config({"duration": 4.0, "T": 2.0, "methods": ["pod"], "dt": 0.1,
                                               "step": 0.05, "forms": ["standard"]}, "space_crane")
    table = runs_table(space_crane_study(settings))
    assert shown_runs(table) == [("pod", 1, 15)]
    met = [finding for finding in space_crane_findings(table, 4.0) if finding.topic == "which basis meets the target"]
    assert [finding.values for finding in met][-1] == {"met": 0} and "No causal run" in met[-1].text


def check_summary_rows(study, series):
    """The space crane's summary rows agree with its data file, in the runs table's order; twins bounded."""
    from reducedbasis_studies.space_crane_summary import summary_rows

    rows = summary_rows(study)
    assert rows.row.tolist() == list(range(len(rows))) and (rows.study == "space_crane").all()
    tips = series.assign(tip=np.linalg.norm(series[["tip_x", "tip_y", "tip_z"]].to_numpy(), axis=1))
    full = tips[tips.method == "full"].tip.to_numpy()
    fixed = rows[(rows.form == "standard") & rows.target_rel.isna()]
    assert list(fixed.method) == ["modal", "modal_configurations", "snapshots", "path_derivatives"]
    for row, (_, block) in zip(fixed.itertuples(), tips[tips.method != "full"].groupby(["method", "points"],
                                                                                        sort=False)):
        # two computations of the same error: the summary's from the run, this one from the data file
        assert row.err_max == pytest.approx(np.abs(block.tip.to_numpy() - full).max(), rel=1e-9, abs=1e-15)
    twins = rows[rows.target_rel.notna()]
    assert (twins.err_bound >= twins.err_max).all() and (twins["T"] == 1.0).all()
    assert np.isfinite(rows.full_flops).all() and (rows.full_flops > 0).all()


def test_control_targets_outside_zero_one_are_refused_by_name():
    from reducedbasis_studies.settings import SpaceCraneSettings

    for targets in ([1.5], [0.01, 0.01], [True]):
        with pytest.raises(ValueError, match=r"^control_targets = .*: must be distinct numbers in \(0, 1\)"):
            SpaceCraneSettings(control_targets=tuple(targets))
