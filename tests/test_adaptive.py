import numpy as np
import pytest

from reducedbasis.adaptive import ResidualIndicator, residual_indicator, simulate_adaptive
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive, propagate_exact
from reducedbasis.metrics import norm_over_time
from reducedbasis.projection import project
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import simulate_full, simulate_reduced
from reducedbasis_studies.adaptive import compare_schedules

GRID = TimeGrid(0.005, 200)


def forced_system():
    rng = np.random.default_rng(5)
    base = rng.standard_normal((5, 5))
    stiffness0 = base @ base.T + 5 * np.eye(5)
    shape = rng.standard_normal(5)
    return SecondOrderSystem(
        np.diag([1.0, 2.0, 1.0, 1.5, 1.0]), lambda t: stiffness0 * (1 + 0.2 * np.sin(t)),
        load=lambda t: shape * np.sin(3 * t),
        load_derivative=lambda t, j: shape * 3.0**j * np.sin(3 * t + j * np.pi / 2),
        stiffness_derivative=lambda t, j: stiffness0 * 0.2 * np.sin(t + j * np.pi / 2),
    )


@pytest.mark.parametrize("make", ["chain", "forced"])
def test_indicator_vanishes_when_the_basis_holds_the_solution(chain, make):
    system = chain if make == "chain" else forced_system()
    model = project(system, np.linalg.qr(np.random.default_rng(0).standard_normal((system.n, system.n)))[0])
    times = GRID.times[:60]
    if model.system.time_invariant and model.system.load_free:
        reduced = propagate_exact(model.system, times)
    else:
        reduced = integrate_adaptive(model.system, times, rtol=1e-12)
    eta = residual_indicator(system, model, reduced)
    assert np.max(eta) <= 1e-12


def test_indicator_is_the_residual_of_the_unreduced_equations(chain):
    model = project(chain, np.eye(7)[:, :3])
    reduced = propagate_exact(model.system, GRID.times[:5])
    u, a = model.reconstruct(reduced.u), model.reconstruct(reduced.a)
    stiffness = chain.stiffness_at(0)
    residual = -(chain.mass @ a) - stiffness @ u
    expected = np.linalg.norm(residual, axis=0) / np.linalg.norm(stiffness @ u, axis=0)  # M = I
    np.testing.assert_allclose(ResidualIndicator(chain, model)(reduced), expected, rtol=1e-12)


@pytest.mark.parametrize("system_name", ["chain", "forced"])
def test_infinite_tolerance_is_a_single_window(chain, system_name):
    system = chain if system_name == "chain" else forced_system()
    single = simulate_reduced(system, "snapshots", 3, GRID, T=1.0, dt=0.01)
    adaptive = simulate_adaptive(system, "snapshots", 3, GRID, tolerance=np.inf, t_min=0.1, dt=0.01)
    assert adaptive.updates == 0
    np.testing.assert_allclose(adaptive.run.u, single.u, atol=1e-9 * np.max(np.abs(single.u)))


def test_zero_tolerance_updates_at_every_allowed_point(chain):
    result = simulate_adaptive(chain, "modal", 3, GRID, tolerance=0.0, t_min=0.05, t_check=0.025)
    np.testing.assert_allclose(result.update_times, GRID.times[10:200:10])
    np.testing.assert_allclose(np.diff(result.indicator_times), 0.025)


def test_updates_follow_the_indicator(chain):
    tolerance, t_min = 0.05, 0.05
    result = simulate_adaptive(chain, "snapshots", 4, GRID, tolerance=tolerance, t_min=t_min, dt=0.005)
    assert result.updates >= 2
    windows = result.run.windows
    ends = [w.t0 for w in windows[1:]] + [float(GRID.times[-1])]
    for window, end in zip(windows, ends):
        # The window's own indicator, recomputed from its basis and start state: at most the
        # tolerance at every checked sample from t0 + t_min until the update, above it at the update.
        model = project(chain, window.basis, u0=window.u_after, v0=window.v_after, t0=window.t0)
        checked = result.indicator_times[(result.indicator_times >= window.t0 + t_min - 1e-12)
                                         & (result.indicator_times <= end + 1e-12)]
        eta = residual_indicator(chain, model, propagate_exact(model.system, checked))
        updated = window is not windows[-1]
        assert np.all(eta[:-1] <= tolerance) and (eta[-1] > tolerance or not updated)
        if updated:
            assert checked[-1] == pytest.approx(end) and end - window.t0 >= t_min - 1e-12
    full = simulate_full(chain, GRID)
    fixed = simulate_reduced(chain, "snapshots", 4, GRID, T=1.0, dt=0.005)
    assert np.max(norm_over_time(result.run.u - full.u)) < np.max(norm_over_time(fixed.u - full.u))


def test_compare_schedules_tables(chain):
    table, traces = compare_schedules(chain, norm_over_time, GRID, "modal", 3, tolerance=0.3, t_min=0.1,
                                   t_check=0.05, tolerances=[0.1], periods=[0.5])
    assert list(table.schedule) == ["fixed", "adaptive", "chosen"]
    assert len(traces) == GRID.times.size and traces.updated.sum() == table.updates.iloc[-1]


def test_compare_schedules_gives_pod_the_unreduced_snapshots(chain):
    # Found by the property test: adaptive.method = pod crashed ("snapshot_matrix is required").
    # A complete POD basis (m = n) reproduces the unreduced run under every schedule.
    table, traces = compare_schedules(chain, norm_over_time, GRID, "pod", 7, tolerance=0.3, t_min=0.1,
                                      t_check=0.05, tolerances=[0.1], periods=[0.5])
    assert (table.err_max < 1e-8).all() and (traces.error < 1e-8).all()


@pytest.mark.parametrize("kwargs, name", [(dict(tolerance=-1.0), "tolerance"), (dict(tolerance=np.nan), "tolerance"),
                                          (dict(t_min=0.0), "t_min"), (dict(t_min=0.0123), "t_min"),
                                          (dict(t_check=0.03), "t_check"), (dict(t_min=1.5), "t_min")])
def test_bad_arguments(chain, kwargs, name):
    arguments = dict(tolerance=0.1, t_min=0.1) | kwargs
    with pytest.raises(ValueError, match=name):
        simulate_adaptive(chain, "modal", 3, GRID, **arguments)
