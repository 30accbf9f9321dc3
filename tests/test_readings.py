"""The four readings of a window start: (start, source) in {reduced, unreduced} x {restart, reference}."""

import numpy as np
import pytest

from reducedbasis.adaptive import simulate_adaptive
from reducedbasis.bases import path_derivatives, snapshots
from reducedbasis.grid import TimeGrid
from reducedbasis.projection import project
from reducedbasis.windows import simulate_full, simulate_reduced

READINGS = [("reduced", "restart"), ("reduced", "reference"), ("unreduced", "reference"),
            ("unreduced", "restart")]
GRID = TimeGrid(0.005, 240)  # 0 to 1.2 s: three windows of T = 0.4 s
WINDOW = 80


def run(system, full, method, m, start, source, **options):
    needs = start == "unreduced" or source == "reference"
    return simulate_reduced(system, method, m, GRID, T=0.4, dt=0.005, start=start, source=source,
                            reference=full if needs else None, **options)


@pytest.fixture
def full(chain):
    return simulate_full(chain, GRID)


@pytest.mark.parametrize("method", ["snapshots", "path_derivatives"])
def test_all_readings_agree_on_the_first_window(chain, full, method):
    first = run(chain, full, method, 3, "reduced", "restart")
    for start, source in READINGS[1:]:
        other = run(chain, full, method, 3, start, source)
        np.testing.assert_array_equal(other.u[:, :WINDOW], first.u[:, :WINDOW])
        np.testing.assert_array_equal(other.windows[0].basis, first.windows[0].basis)
        assert (other.start, other.source) == (start, source)


@pytest.mark.parametrize(("start", "source"), READINGS)
@pytest.mark.parametrize("method", ["snapshots", "path_derivatives"])
def test_a_complete_basis_reproduces_the_unreduced_run_in_every_reading(chain, full, method, start, source):
    reduced = run(chain, full, method, chain.n, start, source)
    scale = np.max(np.abs(full.u))
    assert np.max(np.abs(reduced.u - full.u)) <= 1e-9 * scale


@pytest.mark.parametrize("source", ["restart", "reference"])
def test_starting_from_the_unreduced_state_has_no_state_error_when_the_basis_spans_it(chain, full, source):
    """Snapshot bases hold the state they start from, so the window starts are exact."""
    reduced = run(chain, full, "snapshots", 3, "unreduced", "reference" if source == "reference" else source)
    scale = np.max(np.abs(full.u))
    for window in reduced.windows[1:]:
        k = int(round(window.t0 / GRID.step))
        if source == "reference":
            assert np.max(np.abs(window.u_after - full.u[:, k])) <= 1e-12 * scale
        else:  # the restart basis need not hold the unreduced state: only its projection is kept
            projected = window.basis @ (window.basis.T @ full.u[:, k])
            assert np.max(np.abs(window.u_after - projected)) <= 1e-12 * scale


def test_path_derivatives_from_the_reference_are_those_of_the_unreduced_state(chain, full):
    reduced = run(chain, full, "path_derivatives", 3, "reduced", "reference")
    for window in reduced.windows[1:]:
        k = int(round(window.t0 / GRID.step))
        direct = path_derivatives(chain, 3, t0=window.t0, u=full.u[:, k], v=full.v[:, k])
        basis = project(chain, direct.basis).basis
        # Same subspace: each basis is the other rotated.
        np.testing.assert_allclose(window.basis @ (window.basis.T @ basis), basis, atol=1e-12)


@pytest.mark.parametrize(("start", "source"), READINGS)
def test_a_hand_built_second_window_follows_its_reading(chain, full, start, source):
    """Window 1 rebuilt by hand from the state each reading names."""
    reduced = run(chain, full, "snapshots", 3, start, source)
    window0 = reduced.windows[0]
    # The carried state at t0 = 0.4 s is window 0's reduced state there (the output sample
    # there belongs to window 1); window 1's record keeps it.
    carried = (reduced.windows[1].u_before, reduced.windows[1].v_before)
    unreduced = (full.u[:, WINDOW], full.v[:, WINDOW])
    basis_state = carried if source == "restart" else unreduced
    start_state = carried if start == "reduced" else unreduced
    if source == "restart":
        expected = snapshots(chain, 3, 0.005, t0=0.4, u=basis_state[0], v=basis_state[1])
    else:
        expected = snapshots(chain, 3, 0.005, t0=0.4, reference=full)
    q = project(chain, expected.basis).basis
    window1 = reduced.windows[1]
    np.testing.assert_allclose(window1.basis @ (window1.basis.T @ q), q, atol=1e-10)
    np.testing.assert_allclose(window1.u_after, q @ (q.T @ start_state[0]), atol=1e-12)
    np.testing.assert_allclose(window1.v_after, q @ (q.T @ start_state[1]), atol=1e-10)
    assert window0.t0 == 0.0 and window1.t0 == pytest.approx(0.4)


def test_the_adaptive_schedule_takes_the_same_readings(chain, full):
    plain = simulate_adaptive(chain, "snapshots", 3, GRID, tolerance=0.05, t_min=0.1, t_check=0.05, dt=0.005)
    assert plain.updates >= 1
    measured = simulate_adaptive(chain, "snapshots", 3, GRID, tolerance=0.05, t_min=0.1, t_check=0.05,
                                 dt=0.005, start="unreduced", source="reference", reference=full)
    np.testing.assert_array_equal(measured.run.u[:, :1], plain.run.u[:, :1])
    assert measured.run.start == "unreduced" and measured.run.source == "reference"
    for window in measured.run.windows[1:]:
        k = int(round(window.t0 / GRID.step))
        assert np.max(np.abs(window.u_after - full.u[:, k])) <= 1e-12 * np.max(np.abs(full.u))


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(start="exact"), "start must be one of"),
    (dict(start="unreduced"), "reference is required"),
    (dict(source="reference"), "reference is required"),
])
def test_bad_readings_are_named(chain, kwargs, message):
    with pytest.raises(ValueError, match=message):
        simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005, **kwargs)


def test_a_reference_off_the_grid_is_refused(chain):
    other = simulate_full(chain, TimeGrid(0.01, 120))
    with pytest.raises(ValueError, match="reference must be the unreduced run on the grid"):
        simulate_reduced(chain, "snapshots", 3, GRID, T=0.4, dt=0.005, start="unreduced", reference=other)
