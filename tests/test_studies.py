import numpy as np
import pytest

from reducedbasis.grid import TimeGrid
from reducedbasis.metrics import norm_over_time
from reducedbasis_studies.runs import RunSpec, error_summary, run_study, tidy_frame
from reducedbasis_studies.settings import READINGS, SpringMassSettings
from reducedbasis_studies.spring_mass import spring_mass_study


@pytest.fixture(scope="module")
def study():
    return spring_mass_study(SpringMassSettings(methods=("snapshots", "path_derivatives"), m=(3, 2)))


def test_tidy_frame_layout_follows_the_output_contract(study):
    frame = tidy_frame(study, {"norm_u": norm_over_time})
    assert list(frame.columns) == ["method", "m", "start", "source", "t", "norm_u"]
    groups = list(dict.fromkeys(zip(frame.method, frame.m, frame.start, frame.source)))
    reduced = [(method, m, *reading) for method in ("path_derivatives", "snapshots") for m in (2, 3)
               for reading in READINGS]
    assert groups == [("full", 7, "none", "none"), *reduced]
    assert len(frame) == 17 * 401 and frame.m.dtype == np.int64
    first = frame[frame.method == "full"]
    assert first.t.is_monotonic_increasing and first.t.iloc[-1] == 2.0 and first.t.iloc[80] == 0.4


def test_error_summary_is_recomputable_from_the_tidy_frame(study):
    frame = tidy_frame(study, {"norm_u": norm_over_time})
    errors = error_summary(study, norm_over_time)
    full = frame[frame.method == "full"].norm_u.to_numpy()
    for row in errors.itertuples():
        reduced = frame[(frame.method == row.method) & (frame.m == row.m) & (frame.start == row.start)
                        & (frame.source == row.source)].norm_u.to_numpy()
        assert row.err_max == np.max(np.abs(reduced - full))
        assert row.err_rms == pytest.approx(np.sqrt(np.mean((reduced - full) ** 2)), rel=1e-14)
    assert (errors.full_flops > 0).all() and (errors.basis_flops > 0).all()


def test_pod_and_reference_runs_use_the_full_run(chain):
    grid = TimeGrid(0.005, 100)
    result = run_study("spring_mass", chain, grid, [
        RunSpec("pod", 7, T=0.25), RunSpec("snapshots", 3, T=0.25, dt=0.005, source="reference")])
    assert np.max(np.abs(result.run("pod", 7).u - result.full.u)) < 1e-10
    assert result.run("snapshots", 3, source="reference").source == "reference"
    with pytest.raises(KeyError):
        result.run("modal", 3)
    frame = tidy_frame(result, {"norm_u": norm_over_time})
    assert list(dict.fromkeys(zip(frame.method, frame.source))) == [("full", "none"), ("snapshots", "reference"),
                                                                  ("pod", "restart")]
    twice = run_study("spring_mass", chain, grid, [RunSpec("pod", 7, T=0.25), RunSpec("pod", 7, T=0.5)])
    with pytest.raises(ValueError, match="twice"):
        tidy_frame(twice, {"norm_u": norm_over_time})


@pytest.mark.parametrize("override", [{"backtrack": 0.01}, {"form": "mass_normalized"},
                                      {"T": 5.0, "backtrack": 3.0}],
                         ids=["backtrack", "mass_normalized", "one_window_backtrack"])
def test_documented_chain_settings_give_a_complete_data_frame(override):
    # Settings config/config.yaml documents once crashed the spring_mass rule
    # ("methods names 'path_derivatives', which frame does not hold"): the
    # study and its data frame must hold every method, size and reading.
    settings = SpringMassSettings(methods=("path_derivatives", "snapshots"), m=(2, 4), **override)
    frame = tidy_frame(spring_mass_study(settings), {"norm_u": norm_over_time})
    groups = set(zip(frame.method, frame.m, frame.start, frame.source))
    assert groups == {("full", 7, "none", "none")} | {(method, m, *reading) for method in
                                                     ("path_derivatives", "snapshots")
                                                     for m in (2, 4) for reading in READINGS}
    assert len(frame) == 17 * 401 and np.all(np.isfinite(frame.norm_u))
