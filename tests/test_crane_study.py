"""Tests of the crane study driver (``reducedbasis.crane_study``) and its figures.

Properties rather than stored numbers: a full basis reproduces the unreduced
run; restart snapshots keep the displacement continuous across updates; the
path-derivative basis at t = 0 skips the vanishing odd derivatives; the Leibniz
derivatives are the Taylor coefficients of the unreduced solution; the tidy
frame's LAB forces are ``k_b G u``; the evaluation meter changes no result and
charges each evaluation to its phase.
"""

from __future__ import annotations

from math import factorial

import matplotlib
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reducedbasis.bases import _path_derivative_candidates, path_derivatives
from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import traj_err_rel
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.windows import simulate_reduced
from reducedbasis_studies.crane import crane_parameters, crane_quantities, crane_study
from reducedbasis_studies.crane_checks import (
    exact_vs_linear,
    integration_check,
    snapshot_tolerance_table,
)
from reducedbasis_studies.crane_cost import EvaluationMeter, evaluation_costs
from reducedbasis_studies.crane_figures import (
    draw_truss,
    plot_backtracking,
    plot_deformed_frames,
    plot_lab_forces,
    plot_tip,
)
from reducedbasis_studies.figures import plot_reading_panels
from reducedbasis_studies.readings import reading_frame
from reducedbasis_studies.settings import READINGS, CraneSettings

matplotlib.use("Agg")

SHORT = TimeGrid(0.005, 160)  # 0 to 0.8 s: two windows of T = 0.4 s


@pytest.fixture(scope="module")
def study():
    settings = CraneSettings(methods=("snapshots",), m=(4, 8), compared=("path_derivatives", "snapshots"),
                             backtracks=(0.0, 0.02))
    return crane_study(settings, SHORT, forms=["standard"], sources=["restart", "reference"])


def test_frame_follows_the_output_contract(study):
    frame = study.frame()
    assert list(frame.columns) == ["method", "m", "start", "source", "t", "tip", "tau_1", "tau_2"]
    groups = list(dict.fromkeys(zip(frame.method, frame.m, frame.start, frame.source)))
    assert groups == [("full", 8, "none", "none")] + [("snapshots", m, *reading) for m in (4, 8)
                                                      for reading in READINGS]
    assert frame.m.dtype == np.int64 and len(frame) == 9 * 161
    full = frame[frame.method == "full"]
    assert full.t.is_monotonic_increasing and full.t.iloc[80] == 0.4 and full.t.iloc[-1] == 0.8
    assert full.tip.iloc[0] == 0.0 and full.tau_1.iloc[0] == 0.0  # starts at rest, unstressed


def test_lab_forces_of_the_frame_are_k_b_G_u(study):
    frame = study.frame()
    crane = study.crane
    for method, m, u in [("full", 8, study.full.u), ("snapshots", 4, study.run("snapshots", 4).u)]:
        rows = frame[(frame.method == method) & (frame.m == m) & frame.start.isin(["none", "reduced"])
                     & frame.source.isin(["none", "restart"])]
        for j in (0, 37, 80, 160):
            tau = crane.parameters.bar_stiffness * (crane.lab_matrix(study.grid.times[j]) @ u[:, j])
            np.testing.assert_allclose(rows[["tau_1", "tau_2"]].to_numpy()[j], tau, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(rows.tip.to_numpy(), np.hypot(u[-2], u[-1]))


def test_a_full_basis_reproduces_the_unreduced_run(study):
    for method in ("snapshots", "path_derivatives"):
        run = study.run(method, 8)
        assert traj_err_rel(run.u, study.full.u) < 1e-9, method
        assert np.max(np.abs(study.crane.tip_displacement(run.u)
                             - study.crane.tip_displacement(study.full.u))) < 1e-10


def test_restart_snapshots_are_continuous_across_updates_and_reference_ones_jump(study):
    jumps = study.jumps()
    assert {"jump_tip", "jump_norm_u", "jump_norm_v", "jump_norm_a", "jump_tau_1", "jump_tau_2",
            "jump_tau_1_upper", "jump_tau_2_upper"} <= set(jumps.columns)
    assert (jumps.window == 1).all() and np.allclose(jumps.t, 0.4)  # one update on 0-0.8 s
    snapshots = jumps[(jumps.method == "snapshots") & (jumps.m == 4)]
    restart = snapshots[(snapshots.source == "restart") & (snapshots.b == 0)].iloc[0]
    scale = study.crane.tip_displacement(study.full.u).max()
    assert abs(restart.jump_norm_u) < 1e-12 * scale and abs(restart.jump_tau_1) < 1e-9
    assert abs(restart.jump_norm_a) > 1e-3  # the reduced acceleration does jump
    reference = snapshots[(snapshots.source == "reference") & (snapshots.b == 0)].iloc[0]
    assert abs(reference.jump_norm_u) > 1e-6
    backtracked = snapshots[(snapshots.source == "restart") & (snapshots.b == 0.02)].iloc[0]
    assert abs(backtracked.jump_norm_u) > 1e-8  # backtracking breaks the restart continuity
    # Path derivatives hold u and u' themselves: both are continuous.
    path = jumps[(jumps.method == "path_derivatives") & (jumps.m == 4)].iloc[0]
    assert abs(path.jump_norm_u) < 1e-12 * scale and abs(path.jump_norm_v) < 1e-12


def test_path_derivatives_at_rest_skip_the_vanishing_odd_derivatives():
    crane = Crane()
    system = crane.system()
    selection = path_derivatives(system, 4)
    assert selection.statuses == ("zero", "zero", "kept", "zero", "kept", "zero", "kept", "zero", "kept")
    # u(t) is even about t = 0 (q(t) is): the odd derivatives vanish exactly.
    candidates = _path_derivative_candidates(system, 0.0, system.u0, system.v0, None)
    derivatives = [next(candidates) for _ in range(8)]
    scale = max(np.linalg.norm(d) for d in derivatives)
    assert all(np.linalg.norm(derivatives[j]) <= 1e-13 * scale for j in (1, 3, 5, 7))


def test_leibniz_derivatives_are_the_taylor_coefficients_of_the_unreduced_solution():
    crane = Crane()
    system = crane.system()
    n, t0 = crane.n, 0.3

    def rhs(t, y):
        return np.concatenate([y[n:], system.acceleration(t, y[:n])])

    solution = solve_ivp(rhs, (0.0, t0 + 0.02), np.zeros(2 * n), method="DOP853", rtol=1e-13,
                         atol=1e-16, dense_output=True)
    state = solution.sol(t0)
    candidates = _path_derivative_candidates(system, t0, state[:n], state[n:], None)
    derivatives = [next(candidates) for _ in range(14)]
    # Low order against the equation of motion and a finite difference of the dense output.
    np.testing.assert_allclose(derivatives[2], system.acceleration(t0, state[:n]), rtol=1e-12)
    step = 2e-4  # fourth-order central difference of the acceleration

    def acceleration(shift):
        return rhs(t0 + shift * step, solution.sol(t0 + shift * step))[n:]

    third = (-acceleration(2) + 8 * acceleration(1) - 8 * acceleration(-1) + acceleration(-2)) / (12 * step)
    np.testing.assert_allclose(derivatives[3], third, rtol=1e-7, atol=1e-8 * np.abs(third).max())
    # High order: the Taylor polynomial through order J matches the solution to its remainder.
    for h in (0.01, 0.02, -0.01):
        for order in (4, 8, 12):
            taylor = sum(derivatives[j] * h**j / factorial(j) for j in range(order + 1))
            error = np.linalg.norm(taylor - solution.sol(t0 + h)[:n])
            remainder = np.linalg.norm(derivatives[order + 1]) * abs(h) ** (order + 1) / factorial(order + 1)
            assert error <= 3 * remainder + 2e-14, (h, order, error, remainder)


def test_the_meter_changes_no_result_and_charges_the_right_phase():
    crane = Crane()
    meter = EvaluationMeter(crane)
    metered = meter.system()
    grid = TimeGrid(0.005, 80)
    for method in ("path_derivatives", "snapshots"):
        meter.reset()
        meter.phase = "solve"
        ours = simulate_reduced(metered, method, 4, grid, T=0.2, dt=0.01)
        plain = simulate_reduced(crane.system(), method, 4, grid, T=0.2, dt=0.01)
        np.testing.assert_array_equal(ours.u, plain.u)
        basis, solve = meter.counts["basis"], meter.counts["solve"]
        assert solve.stiffness > 100 and solve.stiffness_derivatives == 0 and not solve.series
        # the reduced right-hand sides evaluate g(t), phi(t) and never assemble K(t)
        assert solve.load == solve.stiffness and solve.assemblies == solve.load_vectors == 0
        if method == "path_derivatives":
            # one K(t0), one p(t0) per window, each one g(t0) and phi(t0);
            # derivatives from one series per window
            assert basis.assemblies == basis.load_vectors == len(ours.windows) == 2
            assert basis.stiffness == basis.load == 2
            assert len(basis.series) == 2 and basis.stiffness_derivatives > 0
        else:
            # restarted segments: g and phi at every right-hand side, no assembly, no series
            assert basis.stiffness > 100 and basis.series == {} and basis.assemblies == 0
        assert meter.counts["full"].stiffness == 0
        assert basis.flops(crane) > 0 and solve.flops(crane) > 0
    costs = evaluation_costs(crane)
    # a K(t) matrix costs more than its scalar functions, which cost more than phi(t)
    assert costs["assembly"] > costs["stiffness"] > costs["load"] > 0


def test_evaluation_costs_by_hand_on_a_two_window_path_derivative_run():
    # Paper crane: J = 5 changing bars on |A| = 6 active DOF, G = 1 amplitude group,
    # L = 2 load weights, n = 8, nnz(K_c) = 22 (docs/flops.md, "Crane evaluation costs").
    crane = Crane()
    assert evaluation_costs(crane) == {
        "stiffness": 20 * 5 + 10 * 2, "load": 20 * 1, "assembly": 22 + 2 * 6 * 5 * (2 + 6),
        "load_vector": 2 * 8 * 2, "stiffness_derivative": 5 * (8 * 6 + 4 * 36), "load_derivative": 2 * 8 * 2,
    }
    meter = EvaluationMeter(crane)
    system = meter.system()
    meter.phase = "solve"
    simulate_reduced(system, "path_derivatives", 4, TimeGrid(0.005, 80), T=0.2)
    basis = meter.counts["basis"]
    # Window 0 starts at rest (u = v = 0 are rejected): derivatives to order 6 at t = 0;
    # window 1 needs K' and p' at t = 0.2 s. One K(t0), p(t0), g(t0), phi(t0) per window.
    assert (basis.assemblies, basis.load_vectors, basis.stiffness, basis.load) == (2, 2, 2, 2)
    assert (basis.stiffness_derivatives, basis.load_derivatives) == (7, 7)
    assert basis.series == {0.0: [8, 6], 0.2: [3, 1]}
    # Series at t = 0: exponentials to order 8 (9 coefficients, G + 1 = 2 series),
    # g g^T to order 6, phi to order 6; at t = 0.2: exponentials to 3, g g^T to 1, phi to 1.
    series_0 = (9 + 2 * (9 + 4 * 8 * 9)) + (8 * 7 * 5 * 2 + 5 * (4 * 6 * 7 + 13 * 7)) + 4 * 7
    series_1 = (4 + 2 * (4 + 4 * 3 * 4)) + (8 * 2 * 5 * 2 + 5 * (4 * 1 * 2 + 13 * 2)) + 4 * 2
    per_window = 120 + 20 + 502 + 32
    assert basis.flops(crane) == 2 * per_window + 7 * 960 + 7 * 32 + series_0 + series_1


def test_errors_costs_and_forms_tables(study):
    errors = study.errors()
    assert len(errors) == len(study.runs)
    assert {"err_max", "tau_err_max", "basis_eval_flops", "solve_eval_flops", "wall_s"} <= set(errors.columns)
    costs = study.costs()
    assert list(dict.fromkeys(costs.method)) == ["path_derivatives", "snapshots"]
    path = costs[costs.method == "path_derivatives"].set_index("m")
    snap = costs[costs.method == "snapshots"].set_index("m")
    assert (path.basis_derivatives > 0).all() and (snap.basis_derivatives == 0).all()
    assert (snap.basis_K_evals > path.basis_K_evals).all()
    np.testing.assert_allclose(costs.total_flops, costs.basis_total_flops + costs.solve_total_flops)
    forms = study.forms()
    assert list(forms.columns[:2]) == ["method", "m"] and "err_max_standard" in forms


def test_sensitivity_tables(study):
    tolerance = snapshot_tolerance_table(study, sizes=[4], spacings=[0.01], atol_relatives=[1e-14, 1e-8])
    assert list(tolerance.atol_relative) == [1e-14, 1e-8]
    assert tolerance.shift_max.iloc[0] == 0.0 and tolerance.shift_max.iloc[1] > 0
    assert (tolerance.min_kept_ratio > 0).all() and (tolerance.atol_window0 > 0).all()
    check = integration_check(study, rtols=[1e-10, 1e-12])
    own = check[check.study]
    assert study.options["integration"] == "gauss" and set(own.integration) == {"gauss"} and own.rtol.isna().all()
    assert set(check[~check.study].rtol) == {1e-10, 1e-12}
    assert (check[check.rtol == 1e-12].tip_change_max == 0).all()  # the tightest: the comparison itself
    assert (check[check.rtol == 1e-10].tip_change_max > 0).all()
    assert (own.tip_change_max < 1e-7).all()  # the integrator's share of the study's tip, below the budget


def test_exact_vs_linear_on_a_short_run():
    table = exact_vs_linear(factors=(1.0, 0.5), grid=TimeGrid(0.01, 40))
    assert list(table.factor) == [1.0, 0.5]
    assert (table.tip_diff_relative < 0.05).all()
    assert 2.5 < table.halving_ratio.iloc[1] < 6.0


def test_parameters_and_validation():
    assert crane_parameters(2) == CraneParameters()
    assert crane_parameters(3).n_sections == 3
    with pytest.raises(ValueError, match="n_sections"):
        crane_parameters(1)
    with pytest.raises(ValueError, match="methods"):
        crane_study(CraneSettings(methods=("snapshot",)), SHORT)
    crane = Crane()
    quantities = crane_quantities(crane, SHORT.times)
    assert list(quantities) == ["tip", "tau_1", "tau_2"]


def test_figures_draw(study):
    frame = study.frame()
    with pytest.raises(ValueError, match="several readings"):
        plot_tip(frame, 4)  # four readings of each run: the caller picks one
    practical = reading_frame(frame, READINGS[0])
    ax = plot_tip(practical, 4, update_times=[0.4])
    assert ax.get_xlabel() == "time (sec)" and "tip displacement" in ax.get_ylabel()
    assert [line.get_label() for line in ax.get_lines()[:2]] == ["actual", "reduced system (suggested method)"]
    expected = study.crane.tip_displacement(study.run("snapshots", 4).u)
    np.testing.assert_array_equal(ax.get_lines()[1].get_ydata(), expected)
    axes = plot_lab_forces(practical, [4, 8])
    assert len(axes) == 2
    panels = plot_reading_panels(frame, "tip", [4, 8], ["snapshots"], "tip (m)", READINGS[2], [0.4])
    assert panels.shape == (2, 4) and "the figures'" in panels[0, 2].get_title()
    assert panels[1, 3].get_title().startswith("m = 8: (unreduced, restart)")
    assert len(panels[0, 1].get_lines()) == 3  # actual, snapshots, the update line
    ax = draw_truss(study.crane)
    assert len(ax.get_lines()) >= study.crane.n_bars
    axes = plot_deformed_frames(study.crane, [0.4, 0.8], study.full.u[:, [80, 160]], scale=3.0)
    assert len(axes) == 2
    with pytest.raises(ValueError, match="deflections"):
        plot_deformed_frames(study.crane, [0.4], study.full.u[:, [80, 160]])
    tip = study.crane.tip_displacement(study.full.u)
    axes = plot_backtracking(study.grid.times, tip, {"same": tip}, [0.4])
    assert len(axes) == 1
    import matplotlib.pyplot as plt

    plt.close("all")


def test_a_reset_meter_counts_the_first_evaluation_of_every_run():
    # The terms keep g(t), phi(t) of the last time; after reset() a run at the same
    # time must evaluate (and be charged for) them again.
    meter = EvaluationMeter(Crane())
    system = meter.system()
    counts = []
    for _ in range(2):
        meter.reset()
        system.stiffness_derivative_at(0.0, 0)
        system.load_derivative_at(0.0, 0)
        basis = meter.counts["basis"]
        counts.append((basis.stiffness, basis.load, basis.assemblies, basis.load_vectors))
    assert counts == [(1, 1, 1, 1), (1, 1, 1, 1)]
