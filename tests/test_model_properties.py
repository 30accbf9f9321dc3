"""Every drawn model section is rejected by name before any run, or runs to complete, finite rows.

The property of the configuration check (issue: every accepted configuration
runs) for ``models:``: sections drawn over a pool of files, good and bad
(asymmetric, indefinite, the wrong size, not finite, missing, ambiguous), with
loads, outputs, basis sizes and times drawn near and off the grid.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
import scipy.io
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis_studies.config import validate_config
from reducedbasis_studies.runs import OUTPUT_COLUMN, RunSpec, tidy_frame
from reducedbasis_studies.summary import FAILED_STATUSES, measure_runs
from reducedbasis_studies.user_models import model_grid, model_settings, model_setup, model_study

N = 5
# A run over 0.4 s: every window length drawn near the grid (T <= 0.3 s) still gives two or more
# windows (restarts, reference snapshots read from the unreduced run). A drawn run costs the windows
# it marches: the 1 s grid this had cost about twice as much, with the same draws run and rejected.
GRID = {"step": 0.01, "samples": 40}


@pytest.fixture(scope="module")
def pool(tmp_path_factory):
    """Files a user might bring, by what they are."""
    directory = tmp_path_factory.mktemp("pool")
    chain = spring_mass_system(N, 1.0, 50.0)
    mass, stiffness = np.asarray(chain.mass), np.asarray(chain.stiffness_at(0.0))
    asymmetric = stiffness.copy()
    asymmetric[0, 2] = 3.0
    files = {
        "M.mtx": lambda path: scipy.io.mmwrite(path, sp.csr_matrix(mass), symmetry="symmetric"),
        "M_lumped.npy": lambda path: np.save(path, np.diag(np.linspace(1.0, 2.0, N))),
        "K.npz": lambda path: sp.save_npz(path, sp.csr_matrix(stiffness)),
        "K.mat": lambda path: scipy.io.savemat(path, {"K": stiffness}),
        "K_asymmetric.npy": lambda path: np.save(path, asymmetric),
        "K_indefinite.npy": lambda path: np.save(path, stiffness - 200.0 * np.eye(N)),
        "K_small.npy": lambda path: np.save(path, stiffness[:-1, :-1]),
        "two.npz": lambda path: np.savez(path, a=stiffness, b=mass),
        "u.npy": lambda path: np.save(path, np.linspace(0.1, 0.5, N)),
        "u_short.npy": lambda path: np.save(path, np.ones(N - 1)),
        "u_nan.npy": lambda path: np.save(path, np.r_[np.ones(N - 1), np.nan]),
        "p.mtx": lambda path: scipy.io.mmwrite(path, np.ones((N, 1))),
    }
    for name, write in files.items():
        write(directory / name)
    return {name: str(directory / name) for name in [*files, "missing.npy"]}


GOOD = {"mass": ["M.mtx", "M_lumped.npy"], "stiffness": ["K.npz", "K.mat"], "vector": ["u.npy", "p.mtx"]}
BAD = {"mass": ["K_indefinite.npy", "two.npz", "missing.npy"],
       "stiffness": ["K_asymmetric.npy", "K_indefinite.npy", "K_small.npy", "two.npz"],
       "vector": ["u_short.npy", "u_nan.npy", "missing.npy"]}


@st.composite
def model_sections(draw):
    """Half the sections from good values only (most of them run), half from good and bad ones."""
    clean = draw(st.booleans())

    def pick(good, wild):
        return draw(good if clean else st.one_of(good, wild))

    def file_name(kind):
        return pick(st.sampled_from(GOOD[kind]), st.sampled_from(BAD[kind]))

    number = pick(st.sampled_from([0.5, 1.0, 2.0, 20.0]), st.one_of(
        st.sampled_from([0.0, -1.0]), st.floats(-5.0, 50.0, allow_nan=False)))
    functions = [{"kind": "constant", "amplitude": number}, {"kind": "ramp", "amplitude": 1.0, "duration": 0.3},
                 {"kind": "sine", "amplitude": 1.0, "omega": number}]
    section = {"mass": file_name("mass"), "stiffness": file_name("stiffness"),
               "output": pick(st.builds(lambda dofs: {"dofs": dofs},
                                        st.lists(st.integers(0, N - 1), min_size=1, max_size=3)),
                              st.one_of(st.just({"dofs": [N]}), st.builds(lambda f: {"vector": f},
                                                                          st.sampled_from(BAD["vector"])))),
               "m": pick(st.lists(st.integers(1, 4), min_size=1, max_size=2, unique=True),
                         st.lists(st.integers(1, N + 1), min_size=1, max_size=2, unique=True)),
               "T": pick(st.sampled_from([0.1, 0.2, 0.3]), st.floats(0.001, 0.9)),
               "dt": pick(st.sampled_from([0.01, 0.02]), st.floats(0.001, 0.3))}
    for key in ("u0", "v0"):
        if draw(st.booleans()):
            section[key] = file_name("vector")
    if draw(st.booleans()) or "u0" not in section:
        section["loads"] = [{"vector": file_name("vector"),
                             "time": pick(st.sampled_from(functions), st.just({"kind": "square"}))}
                            for _ in range(draw(st.integers(1, 2)))]
    return section


def resolved(section, pool):
    """The section with pool names replaced by their paths."""
    def path(value):
        return pool[value] if isinstance(value, str) and value in pool else value

    out = {key: path(value) for key, value in section.items()}
    if "output" in out and "vector" in out["output"]:
        out["output"] = {"vector": path(out["output"]["vector"])}
    if "loads" in out:
        out["loads"] = [{"vector": path(load["vector"]), "time": load["time"]} for load in out["loads"]]
    return out


#: Of the 10 drawn models at least this many must run (5 of 10 ran when it was set): a property
#: test whose every draw is rejected tests only the rejections.
MIN_MODEL_RUNS = 3


def test_a_drawn_model_is_rejected_by_name_or_runs_to_complete_rows(pool):
    outcomes = []

    @settings(max_examples=10, deadline=None, derandomize=True)
    @given(section=model_sections())
    def draw(section):
        outcomes.append(_rejected_by_name_or_runs_to_complete_rows(pool, section))

    draw()
    print(f"model draws: {outcomes.count('ran')} ran, {outcomes.count('rejected')} rejected")
    assert outcomes.count("ran") >= MIN_MODEL_RUNS, outcomes


def _rejected_by_name_or_runs_to_complete_rows(pool, section) -> str:
    """``"rejected"`` (by name) or ``"ran"`` (complete, finite rows); anything else fails."""
    section = resolved(section, pool)
    config = {"grid": GRID, "taylor": {"m": 3, "k": [4], "max_derivative": 3}, "models": {"drawn": section}}
    try:
        validate_config(config)
    except ValueError as error:
        assert str(error).startswith("config key models.drawn"), str(error)
        return "rejected"
    settings_ = model_settings("drawn", section)
    setup, grid = model_setup("drawn", settings_), model_grid(settings_, GRID)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # growing modes of the mass-normalised form are expected here
        result, failures = model_study(setup, settings_, grid)
        specs = [RunSpec(method, m, T=settings_.T, dt=settings_.dt, form=form)
                 for method in ("path_derivatives", "snapshots", "modal") for m in settings_.m
                 for form in ("standard", "mass_normalized")]
        table = measure_runs(setup, grid, specs, repeats=1)
    frame = tidy_frame(result, {OUTPUT_COLUMN: setup.quantity})
    assert np.all(np.isfinite(frame[OUTPUT_COLUMN]))
    assert frame.groupby(["method", "m", "start", "source"]).ngroups == len(result.runs) + 1  # and full
    assert all(reason for _, reason in failures)
    done = table[~table.status.isin(FAILED_STATUSES)]
    assert np.all(np.isfinite(done[["err_max", "err_rms", "basis_flops", "solve_flops", "wall_s"]].to_numpy()))
    failed = table[table.status.isin(FAILED_STATUSES)]
    assert failed.detail.str.len().gt(0).all() and pd.isna(failed.err_max).all()
    return "ran"
