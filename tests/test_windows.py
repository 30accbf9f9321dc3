import numpy as np
import pytest

from reducedbasis.bases import BASIS_METHODS
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import propagate_exact
from reducedbasis.metrics import traj_err_rel
from reducedbasis.projection import project
from reducedbasis.selector import BasisRankError
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import simulate_full, simulate_reduced

GRID = TimeGrid(0.005, 400)


def _options(method, full):
    return {"snapshot_matrix": full.u} if method == "pod" else None


@pytest.mark.parametrize("form", ["standard", "mass_normalized"])
@pytest.mark.parametrize("method", sorted(BASIS_METHODS))
def test_m_equal_n_reproduces_the_unreduced_run(chain, method, form):
    full = simulate_full(chain, GRID)
    run = simulate_reduced(chain, method, 7, GRID, T=0.4, dt=0.005, form=form,
                           basis_options=_options(method, full))
    assert np.max(np.abs(run.u - full.u)) <= 1e-10
    assert np.max(np.abs(run.v - full.v)) <= 1e-9


def test_m_equal_n_with_time_varying_stiffness_and_load():
    rng = np.random.default_rng(3)
    base = rng.standard_normal((4, 4))
    stiffness0 = base @ base.T + 4 * np.eye(4)
    system = SecondOrderSystem(
        np.diag([1.0, 2.0, 1.5, 1.0]), lambda t: stiffness0 * (1 + 0.3 * np.sin(t)),
        load=lambda t: np.array([1.0, 0.0, -1.0, 0.5]) * np.cos(2 * t),
        load_derivative=lambda t, j: np.array([1.0, 0.0, -1.0, 0.5]) * 2.0**j * np.cos(2 * t + j * np.pi / 2),
        stiffness_derivative=lambda t, j: stiffness0 * 0.3 * np.sin(t + j * np.pi / 2),
    )
    grid = TimeGrid(0.01, 100)
    full = simulate_full(system, grid)
    for method in ("snapshots", "path_derivatives"):
        run = simulate_reduced(system, method, 4, grid, T=0.3, dt=0.01, backtrack=0.02)
        assert np.max(np.abs(run.u - full.u)) <= 1e-8 * np.max(np.abs(full.u))


def test_windows_follow_integer_sample_indices(chain):
    run = simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005)
    np.testing.assert_array_equal([w.t0 for w in run.windows], GRID.times[[0, 80, 160, 240, 320]])
    uneven = simulate_reduced(chain, "snapshots", 3, GRID, T=0.75, dt=0.005)
    assert len(uneven.windows) == 3 and uneven.windows[-1].t0 == GRID.times[300]


def test_each_window_is_a_plain_projection_from_the_carried_state(chain):
    """Window 2 equals projecting the unreduced system onto its basis from window 1's state."""
    run = simulate_reduced(chain, "path_derivatives", 3, GRID, T=0.4)
    window = run.windows[2]
    model = project(chain, window.basis, u0=window.u_before, v0=window.v_before, t0=window.t0)
    times = GRID.times[160:241]
    expected = model.reconstruct(propagate_exact(model.system, times).u)
    np.testing.assert_allclose(run.u[:, 160:240], expected[:, :-1], atol=1e-12)


def test_restart_snapshots_keep_the_displacement_continuous(chain):
    run = simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005)
    assert max(abs(w.jump_norm_u) for w in run.windows[1:]) <= 1e-12
    # the velocity is projected onto the new span, so it does jump
    assert max(abs(w.jump_norm_v) for w in run.windows[1:]) > 1e-8


def test_reference_snapshots_jump_and_backtracking_starts_earlier(chain):
    reference = simulate_full(chain, GRID)
    run = simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005, source="reference",
                           reference=reference)
    assert max(abs(w.jump_norm_u) for w in run.windows[1:]) > 1e-4
    backtracked = simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005, backtrack=0.02)
    assert [w.t_start for w in backtracked.windows[1:]] == pytest.approx([0.38, 0.78, 1.18, 1.58])
    assert not np.allclose(backtracked.u, simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005).u)


def test_one_window_when_t_covers_the_run(chain):
    run = simulate_reduced(chain, "modal", 3, GRID, T=2.0)
    model = project(chain, run.windows[0].basis)
    expected = model.reconstruct(propagate_exact(model.system, GRID.times).u)
    assert len(run.windows) == 1
    np.testing.assert_allclose(run.u, expected, atol=1e-13)


def test_global_pod_basis_is_built_once(chain):
    full = simulate_full(chain, GRID)
    run = simulate_reduced(chain, "pod", 4, GRID, T=0.4, basis_options={"snapshot_matrix": full.u})
    assert all(w.selection is run.windows[0].selection for w in run.windows)
    assert run.windows[0].basis_flops > 0 and run.windows[1].basis_flops == 0


def test_error_falls_to_zero_as_m_reaches_n(chain):
    full = simulate_full(chain, GRID)
    errors = [traj_err_rel(simulate_reduced(chain, "modal", m, GRID, T=0.4).u, full.u) for m in (2, 4, 6, 7)]
    assert errors[0] > errors[1] > errors[2] > 1e3 * errors[3]


def test_flops_are_split_into_basis_and_solve(chain):
    run = simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005)
    assert run.basis_flops > 0 and run.solve_flops > 0
    # Each window's basis cost, rebuilt by hand: restarted snapshots from its start state. K and M
    # are constant, so the run decomposes them once (window 0) and every later segment reuses that.
    from reducedbasis import flops
    from reducedbasis.bases import snapshots
    from reducedbasis.flops import FlopCounter
    for index, decomposition in [(0, 0.0), (1, flops.symmetric_eig(chain.n)), (4, flops.symmetric_eig(chain.n))]:
        counter = FlopCounter()
        window = run.windows[index]
        snapshots(chain.fresh(), 3, 0.005, t0=window.t_start, u=window.u_before, v=window.v_before,
                  counter=counter)
        assert window.basis_flops == pytest.approx(counter["basis"] - decomposition)
    again = simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005)
    assert (again.basis_flops, again.solve_flops) == (run.basis_flops, run.solve_flops)  # charged per run
    more = simulate_reduced(chain, "snapshots", 5, GRID, T=0.4, dt=0.005)
    assert more.basis_flops > run.basis_flops and more.solve_flops > run.solve_flops


def test_a_constant_system_is_decomposed_once_per_run(chain):
    from reducedbasis import flops
    from reducedbasis.flops import FlopCounter

    counts = []
    for _ in range(2):  # the full run is charged its decomposition every time it is made
        counter = FlopCounter()
        simulate_full(chain, GRID, counter=counter)
        counts.append(counter["full"])
    assert counts[0] == counts[1] > flops.symmetric_eig(chain.n)
    run = simulate_reduced(chain, "modal", 3, GRID, T=0.4)
    assert run.windows[0].basis_flops >= flops.symmetric_eig(chain.n)
    later = {w.basis_flops for w in run.windows[1:]}  # only the orthonormal copy of the same basis
    assert len(later) == 1 and later.pop() < flops.symmetric_eig(chain.n) / 10
    for window in run.windows[1:]:
        np.testing.assert_array_equal(window.basis, run.windows[0].basis)


def test_rank_failure_names_window_and_method():
    system = SecondOrderSystem(np.eye(3), np.eye(3), u0=[1.0, 0, 0])  # one mode excited only
    with pytest.raises(BasisRankError, match=r"snapshots.*window 0"):
        simulate_reduced(system, "snapshots", 2, TimeGrid(0.01, 10), T=0.05, dt=0.01)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(method="krylov"), "method"),
        (dict(m=0), "m"),
        (dict(m=8), "m"),
        (dict(form="weak"), "form"),
        (dict(source="disk"), "source"),
        (dict(T=0.0042), "T"),
        (dict(T=0.0), "T"),
        (dict(backtrack=0.4), "backtrack"),
        (dict(backtrack=0.003), "backtrack"),
        (dict(dt=None), "dt"),
        (dict(dt=-0.1), "dt"),
        (dict(source="reference"), "reference"),
        (dict(reference=object()), "reference"),
        (dict(m=True), "m"),
    ],
)
def test_bad_arguments(chain, kwargs, name):
    arguments = dict(method="snapshots", m=3, grid=GRID, T=0.4, dt=0.005) | kwargs
    with pytest.raises(ValueError, match=name):
        simulate_reduced(chain, **arguments)


@pytest.mark.parametrize("kwargs, name", [(dict(step=0.0, samples=4), "step"), (dict(step=0.1, samples=0), "samples")])
def test_bad_grid(kwargs, name):
    with pytest.raises(ValueError, match=name):
        TimeGrid(**kwargs)


def test_the_crane_in_the_mass_normalized_form_warns_of_a_growing_mode_once():
    """Snapshots, m = 7, T = 0.4 s: the window starting at 0.4 s can grow (the standard form cannot)."""
    import warnings

    from reducedbasis.models.crane import Crane
    from reducedbasis.windows import GrowingModeWarning

    crane = Crane().system()
    grid = TimeGrid(0.005, 160)
    options = dict(T=0.4, dt=0.01, rtol=1e-12, atol_relative=1e-11, snapshot_rtol=1e-12,
                   snapshot_atol_relative=1e-14)
    with pytest.warns(GrowingModeWarning, match="1 of 2 windows, the first at t0 = 0.4 s") as caught:
        run = simulate_reduced(crane, "snapshots", 7, grid, form="mass_normalized", **options)
    assert len(caught) == 1
    assert [w.growing_modes for w in run.windows] == [False, True] and run.growing_windows == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        standard = simulate_reduced(crane, "snapshots", 7, grid, **options)
    assert standard.growing_windows == 0


@pytest.mark.parametrize("form", ["standard", "mass_normalized"])
def test_a_non_symmetric_stiffness_is_projected_as_it_is(chain, form):
    # Issue 14, case 4: the standard form used to symmetrise K, so with K[0, 1] += 5 a
    # complete basis missed the unreduced run by 4.8 %.
    stiffness = np.array(chain.stiffness_at(0.0), dtype=float, copy=True)
    stiffness[0, 1] += 5.0
    skew = SecondOrderSystem(chain.mass, stiffness, u0=chain.u0, v0=chain.v0)
    full = simulate_full(skew, GRID)
    run = simulate_reduced(skew, "path_derivatives", skew.n, GRID, T=0.4, form=form)
    assert traj_err_rel(run.u, full.u) < 1e-9
    model = project(skew, np.linalg.qr(np.random.default_rng(0).standard_normal((skew.n, 3)))[0], form)
    reduced = np.asarray(model.system.stiffness_at(0.0))
    assert np.max(np.abs(reduced - reduced.T)) > 1e-3  # not symmetrised
    symmetric = project(chain, np.eye(chain.n)[:, :3], "standard").system.stiffness_at(0.0)
    np.testing.assert_array_equal(symmetric, np.asarray(symmetric).T)  # round-off is still removed
    with pytest.raises(ValueError, match="modal: K.* is not symmetric"):
        simulate_reduced(skew, "modal", 3, GRID, T=0.4)  # the modal basis assumes a symmetric K


@pytest.mark.parametrize("method", ["snapshots", "modal", "path_derivatives"])
def test_a_blow_up_is_reported_as_one_in_every_method(chain, method):
    # Issue 14, case 6: with K - 1e6 I (modes growing like e^(1000 t)) snapshots used to report a rank
    # deficiency; every method must say that the run blew up, before any rank check.
    unstable = SecondOrderSystem(chain.mass, np.asarray(chain.stiffness_at(0.0)) - 1e6 * np.eye(chain.n),
                                 u0=chain.u0, v0=chain.v0)
    with np.errstate(over="ignore", invalid="ignore"), pytest.raises(FloatingPointError, match="blew up"):
        simulate_reduced(unstable, method, 4, GRID, T=0.4, dt=0.005)


def test_output_restricted_runs_agree_with_the_full_response():
    # C = the chain's last two masses: run.u is C Q c, equal to C @ (full run's u) to round-off,
    # and the recorded states at updates are the same.
    from reducedbasis.models.spring_mass import spring_mass_system
    from reducedbasis.windows import TimeGrid as Grid
    from reducedbasis.windows import simulate_reduced as reduced

    system = spring_mass_system()
    grid = Grid(0.005, 400)
    rows = np.zeros((2, 7))
    rows[0, 5] = rows[1, 6] = 1.0
    for method, options in (("snapshots", {"dt": 0.005, "backtrack": 0.01}), ("path_derivatives", {})):
        full = reduced(system, method, 3, grid, T=0.4, **options)
        kept = reduced(system, method, 3, grid, T=0.4, output=rows, **options)
        assert kept.u.shape == kept.v.shape == (2, 401)
        np.testing.assert_allclose(kept.u, rows @ full.u, rtol=0, atol=1e-12 * np.abs(full.u).max())
        np.testing.assert_allclose(kept.v, rows @ full.v, rtol=0, atol=1e-11 * np.abs(full.v).max())
        for a, b in zip(full.windows, kept.windows):
            np.testing.assert_allclose(b.u_after, a.u_after, rtol=0, atol=1e-12 * np.abs(full.u).max())
    with pytest.raises(ValueError, match=r"output must be a finite \(k, 7\) matrix"):
        reduced(system, "snapshots", 3, grid, T=0.4, dt=0.005, output=np.ones((2, 6)))
