"""Structures from files in the studies (``reducedbasis_studies.user_models``) and the example cantilever."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.linalg
import yaml

from reducedbasis.grid import TimeGrid
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.windows import simulate_full
from reducedbasis_studies.config import validate_config
from reducedbasis_studies.runs import RunSpec, error_summary
from reducedbasis_studies.settings import BASIS_METHOD_NAMES, GridSettings, SpringMassSettings, method_readings
from reducedbasis_studies.settings.models import model_file_paths
from reducedbasis_studies.setups import study_setup
from reducedbasis_studies.spring_mass import spring_mass_study
from reducedbasis_studies.summary import measure_runs
from reducedbasis_studies.user_models import (
    lowest_frequencies,
    model_grid,
    model_settings,
    model_setup,
    model_study,
)
from script_modules import load_script

REPO = Path(__file__).resolve().parents[1]

EXAMPLE = REPO / "config" / "examples"
#: beta_i L of a clamped-free Euler-Bernoulli beam: cos(bL) cosh(bL) = -1.
BETA_L = (1.875104068711961, 4.694091132974175, 7.854757438237613, 10.99554073487547)


def load_example_script():
    return load_script("config/examples/write_cantilever.py", "write_cantilever")


def chain_files(directory, n=7, k=50.0):
    """The paper's chain written as a user would bring it: M, K, u0 = e1, v0 = e3."""
    system = spring_mass_system(n, 1.0, k)
    scipy.io.mmwrite(directory / "M.mtx", np.asarray(system.mass))  # dense, as the chain's own system
    np.savez(directory / "K.npz", K=np.asarray(system.stiffness_at(0.0)), unused=np.zeros(1))
    np.save(directory / "u0.npy", system.u0)
    scipy.io.savemat(directory / "v0.mat", {"v0": system.v0[:, None]})
    return {"mass": str(directory / "M.mtx"), "stiffness": {"file": str(directory / "K.npz"), "key": "K"},
            "u0": str(directory / "u0.npy"), "v0": str(directory / "v0.mat"), "output": {"dofs": list(range(n))}}


def test_the_chain_from_files_gives_the_spring_mass_study_exactly(tmp_path):
    # Two paths to the same runs: the paper's chain built in code, and its matrices read from files.
    section = {**chain_files(tmp_path), "m": [3], "T": 0.4, "dt": 0.005}
    settings = model_settings("chain", section)
    setup = model_setup("chain", settings)
    grid = model_grid(settings, {"step": 0.005, "samples": 400})
    result, failures = model_study(setup, settings, grid)
    assert failures == []
    ours = error_summary(result, setup.quantity)
    paper = spring_mass_study(SpringMassSettings(m=(3,)), GridSettings().grid)
    theirs = error_summary(paper, study_setup(SpringMassSettings()).quantity)
    columns = ["method", "m", "start", "source", "err_max", "err_rms", "traj_err_rel", "basis_flops", "solve_flops"]
    merged = ours[columns].merge(theirs[columns], on=["method", "m", "start", "source"], suffixes=("", "_paper"))
    assert len(merged) == len(theirs) == len(ours)
    for column in columns[4:]:
        np.testing.assert_array_equal(merged[column], merged[f"{column}_paper"], err_msg=column)


def test_an_output_vector_and_its_dof_agree(tmp_path):
    section = chain_files(tmp_path)
    np.save(tmp_path / "c.npy", np.eye(7)[4])
    by_dof = model_setup("chain", model_settings("chain", {**section, "output": {"dofs": [4]}}))
    vector = {**section, "output": {"vector": str(tmp_path / "c.npy")}}
    by_vector = model_setup("chain", model_settings("chain", vector))
    u = np.random.default_rng(1).standard_normal((7, 11))
    np.testing.assert_array_equal(by_dof.quantity(u), by_vector.quantity(u))
    norm = model_setup("chain", model_settings("chain", section))
    np.testing.assert_allclose(norm.quantity(u), np.linalg.norm(u, axis=0), rtol=1e-15)
    # Their rows Y give the quantity: Y u for one row, ||Y u|| for several (the controlled runs' targets).
    for setup, expected in ((by_dof, u[4]), (by_vector, u[4]), (norm, np.linalg.norm(u, axis=0))):
        rows = setup.output_rows
        np.testing.assert_allclose(rows @ u if rows.shape[0] == 1 else np.linalg.norm(rows @ u, axis=0),
                                   np.ravel(expected) if rows.shape[0] > 1 else expected[None, :], rtol=1e-15)
    assert by_dof.output_rows.shape == by_vector.output_rows.shape == (1, 7) and norm.output_rows.shape == (7, 7)


@pytest.mark.parametrize(("change", "message"), [
    ({"mass": 3}, "models.chain.mass = 3: must be a file path or {file: <path>, key: <array name>}"),
    ({"output": {"dofs": [7]}}, "output.dofs = [7]: a DOF index >= n = 7"),
    ({"output": {"dofs": []}}, "models.chain.output.dofs = []: must be a non-empty list"),
    ({"m": [8]}, "m = [8]: a basis size above n = 7"),
    ({"loads": [{"vector": "p.npy"}]}, "models.chain.loads[0] = {'vector': 'p.npy'}: must be"),
    ({"loads": [{"vector": "p.npy", "time": {"kind": "saw"}}]}, "loads[0].time.kind = 'saw'"),
    ({"colour": "red"}, "models.chain: unknown key(s) ['colour']"),
    ({"damping": {"rayleigh": [0.1]}}, "models.chain.damping.rayleigh = [0.1]: must be [alpha (1/s), beta (s)]"),
    ({"damping": {"rayleigh": [0.1, -1e-3]}}, "damping.rayleigh = [0.1, -0.001]: beta must be a finite number >= 0"),
    ({"damping": {"rayleigh": [0.1, 0.0], "file": "C.npy"}}, "takes no other key"),
    ({"damping": 5}, "models.chain.damping = 5: must be a file path"),
    ({"grid": {"step": -1.0}}, "grid.step"),
])
def test_bad_model_settings_are_named(tmp_path, change, message):
    with pytest.raises(ValueError) as error:
        model_setup("chain", model_settings("chain", {**chain_files(tmp_path), **change}))
    assert message in str(error.value)


def test_a_model_too_large_for_the_workflow_is_refused_with_the_way_out(tmp_path):
    from reducedbasis_studies.user_models import MAX_WORKFLOW_N

    n = MAX_WORKFLOW_N + 1
    chain = spring_mass_system(n, 1.0, 50.0, sparse=True)
    scipy.io.mmwrite(tmp_path / "M.mtx", chain.mass)
    scipy.io.mmwrite(tmp_path / "K.mtx", chain.stiffness_at(0.0))
    np.save(tmp_path / "u0.npy", np.ones(n))
    section = {"mass": str(tmp_path / "M.mtx"), "stiffness": str(tmp_path / "K.mtx"),
               "u0": str(tmp_path / "u0.npy"), "output": {"dofs": [0]}}
    with pytest.raises(ValueError, match=rf"^n = {n} DOF: above the {MAX_WORKFLOW_N} DOF .*fixed_step_windows"):
        model_setup("big", model_settings("big", section))


@pytest.mark.parametrize("name", ["crane", "Chain", "2nd", "my-model"])
def test_a_model_name_is_a_fresh_identifier(name, tmp_path):
    with pytest.raises(ValueError, match=f"models.{name}: "):
        model_settings(name, chain_files(tmp_path))


def base_config():
    return {"grid": {"step": 0.005, "samples": 400}, "taylor": {"m": 3, "k": [4], "max_derivative": 3}}


def test_the_configuration_check_reads_the_files_and_names_the_defect(tmp_path):
    section = {**chain_files(tmp_path), "m": [2], "T": 0.4, "dt": 0.01}
    validate_config({**base_config(), "models": {"chain": section}})
    stiffness = np.load(tmp_path / "K.npz")["K"]
    stiffness[0, 3] = 1.0  # one asymmetric entry
    np.save(tmp_path / "K_bad.npy", stiffness)
    bad = {**section, "stiffness": str(tmp_path / "K_bad.npy")}
    with pytest.raises(ValueError) as error:
        validate_config({**base_config(), "models": {"chain": bad}})
    assert str(error.value).startswith(f"config key models.chain: stiffness file '{tmp_path / 'K_bad.npy'}': "
                                       "not symmetric")
    assert "models.<name>.symmetric: false" in str(error.value)  # the way in for a model not symmetric by design
    validate_config({**base_config(), "models": {"chain": {**bad, "symmetric": False}}})
    with pytest.raises(ValueError, match="config key models.chain.symmetric"):
        validate_config({**base_config(), "models": {"chain": {**bad, "symmetric": "no"}}})
    # A model's own coarse grid is not refused for the default of another section: the summary's
    # controlled twins take error_control.t_min rounded up to the model's steps (0.05 s -> 0.06 s).
    coarse = {**section, "grid": {"step": 0.02}, "dt": 0.02}
    validate_config({**base_config(), "models": {"chain": coarse}})
    validate_config({**base_config(), "summary": {"repeats": 1, "targets": []}, "models": {"chain": coarse}})
    with pytest.raises(ValueError, match=r"config key error_control.t_min = 9: must not exceed the run of "
                                         r"models.chain's grid \(the controlled twins of summary.targets"):
        validate_config({**base_config(), "error_control": {"t_min": 9}, "paper_studies": False,
                         "models": {"chain": coarse}})
    with pytest.raises(ValueError, match="config key models.chain.T = 0.0123: must be a whole multiple"):
        validate_config({**base_config(), "models": {"chain": {**section, "T": 0.0123}}})
    with pytest.raises(ValueError, match="config key models.chain: the model has no load and a zero initial"):
        validate_config({**base_config(), "models": {"chain": {key: value for key, value in section.items()
                                                               if key not in ("u0", "v0")}}})


def test_runs_that_break_down_are_rows_with_their_reason():
    # The example cantilever: a consistent mass matrix, where the mass-normalised form (Eq. 24) of path
    # derivatives has growing modes and blows up; the standard form stays bounded.
    settings = model_settings("cantilever", {
        "mass": str(EXAMPLE / "cantilever/mass.mtx"), "stiffness": str(EXAMPLE / "cantilever/stiffness.mtx"),
        "u0": str(EXAMPLE / "cantilever/u0.npy"), "output": {"dofs": [14]}, "m": [4]})
    setup = model_setup("cantilever", settings)
    specs = [RunSpec("path_derivatives", 4, T=0.4, form=form) for form in ("standard", "mass_normalized")]
    with pytest.warns(Warning):
        table = measure_runs(setup, model_grid(settings, {}), specs, repeats=1)
    standard, normalised = table.iloc[0], table.iloc[1]
    assert standard.status == "ok" and standard.detail == "" and np.isfinite(standard.err_max)
    assert normalised.status == "failed" and "blew up" in normalised.detail
    assert math.isnan(normalised.err_max) and math.isnan(normalised.wall_s) and normalised.full_flops > 0


def test_every_method_of_the_summary_ends_ok_on_the_example_model():
    # The README's example under config.yaml's summary (the workflow test stacks it on test.yaml, whose
    # summary runs three methods): every basis method's standard-form row, each size, ends "ok".
    section = yaml.safe_load((EXAMPLE / "cantilever.yaml").read_text())["models"]["cantilever"]
    section = {key: (str(REPO / value) if isinstance(value, str) else value) for key, value in section.items()}
    settings = model_settings("cantilever", section)
    summary = yaml.safe_load((REPO / "config/config.yaml").read_text())["summary"]
    specs = [RunSpec(method, m, T=settings.T, dt=settings.dt) for method in summary["methods"] for m in settings.m]
    table = measure_runs(model_setup("cantilever", settings), model_grid(settings, {}), specs, repeats=1)
    assert set(summary["methods"]) == set(BASIS_METHOD_NAMES)
    assert (table.status == "ok").all(), table[table.status != "ok"][["method", "m", "status", "detail"]]
    assert len(table) == len(specs) and np.isfinite(table.err_max).all()


def test_damping_from_a_file_and_from_rayleigh_coefficients_agree(tmp_path):
    section = chain_files(tmp_path)
    chain = spring_mass_system()
    damping = 0.3 * chain.mass + 0.01 * chain.stiffness_at(0.0)
    np.save(tmp_path / "C.npy", damping)
    from_file = model_setup("chain", model_settings("chain", {**section, "damping": str(tmp_path / "C.npy")}))
    rayleigh = model_setup("chain", model_settings("chain", {**section, "damping": {"rayleigh": [0.3, 0.01]}}))
    np.testing.assert_array_equal(from_file.system.damping, rayleigh.system.damping)
    grid = TimeGrid(0.005, 200)
    np.testing.assert_array_equal(simulate_full(from_file.system, grid).u, simulate_full(rayleigh.system, grid).u)
    # A file that is not a damping matrix is named, by the configuration check too.
    np.save(tmp_path / "C_bad.npy", -damping)
    with pytest.raises(ValueError) as error:
        validate_config({**base_config(), "models": {"chain": {**section, "m": [2], "T": 0.4, "dt": 0.01,
                                                               "damping": str(tmp_path / "C_bad.npy")}}})
    assert str(error.value).startswith(f"config key models.chain: damping file '{tmp_path / 'C_bad.npy'}': "
                                       "not positive semi-definite")
    assert model_file_paths({**section, "damping": str(tmp_path / "C.npy")}) == sorted(
        [*model_file_paths(section), str(tmp_path / "C.npy")])
    assert model_file_paths({**section, "damping": {"rayleigh": [0.3, 0.01]}}) == model_file_paths(section)


def test_the_model_section_lists_its_files():
    section = {"mass": "M.mtx", "stiffness": {"file": "K.mat", "key": "K"}, "u0": "u.npy",
               "loads": [{"vector": "p.npz", "time": {"kind": "constant"}}], "output": {"vector": "c.npy"}}
    assert model_file_paths(section) == ["K.mat", "M.mtx", "c.npy", "p.npz", "u.npy"]


# -------------------------------------------------------------------- the example cantilever
def test_the_cantilever_frequencies_converge_to_the_beam_values_at_the_fourth_order():
    script = load_example_script()
    errors = []
    for elements in (8, 16):
        mass, stiffness, _ = script.cantilever_matrices(elements)
        omega = np.sqrt(np.sort(scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), eigvals_only=True))[:4])
        exact = np.array(BETA_L) ** 2 * np.sqrt(script.BENDING_STIFFNESS / script.MASS_PER_LENGTH) / script.LENGTH**2
        errors.append(omega / exact - 1.0)
    coarse, fine = errors
    assert np.all(coarse > 0) and np.all(fine > 0)  # a conforming discretisation is too stiff
    assert np.max(np.abs(fine)) < 2e-4
    ratios = coarse / fine  # h^4: halving h divides the error by 16
    assert np.all((ratios > 13) & (ratios < 19)), ratios


#: How far the example's matrices written on another machine may differ from the committed ones,
#: relative to the largest entry: scikit-fem sums the quadrature in an order that follows the CPU's
#: vector units (9.3e-15 measured in M between an AMD EPYC and the machine that wrote the files,
#: K identical); the pipeline reads the committed files, so its numbers do not depend on it.
ASSEMBLY_ROUND_OFF = 1e-13


def test_the_example_files_are_what_the_script_writes(tmp_path):
    load_example_script().write(tmp_path)
    for name in ("mass.mtx", "stiffness.mtx"):
        written, committed = (scipy.io.mmread(directory / name).tocsr()
                              for directory in (tmp_path, EXAMPLE / "cantilever"))
        assert written.shape == committed.shape, name
        assert np.array_equal(written.indices, committed.indices), name  # the same sparsity pattern
        assert np.array_equal(written.indptr, committed.indptr), name
        scale = np.abs(committed.data).max()
        assert np.abs(written.data - committed.data).max() <= ASSEMBLY_ROUND_OFF * scale, name
    u0_written, u0_committed = (np.load(directory / "u0.npy") for directory in (tmp_path, EXAMPLE / "cantilever"))
    assert np.abs(u0_written - u0_committed).max() <= ASSEMBLY_ROUND_OFF * np.abs(u0_committed).max()
    assert (tmp_path / "dofs.json").read_bytes() == (EXAMPLE / "cantilever" / "dofs.json").read_bytes()
    tip = json.loads((EXAMPLE / "cantilever/dofs.json").read_text())["tip"]
    assert np.load(EXAMPLE / "cantilever/u0.npy")[tip] == pytest.approx(0.01, rel=1e-12)


def test_lowest_frequencies_dense_and_shift_invert_agree_with_the_chain_formula(tmp_path, monkeypatch):
    from reducedbasis import eigen
    from reducedbasis_studies import user_models

    n, k = 40, 50.0
    system = spring_mass_system(n, 1.0, k, sparse=True)
    exact = 2.0 * np.sqrt(k) * np.sin(np.pi * (2 * np.arange(1, 7) - 1) / (2 * (2 * n + 1)))
    dense = user_models.lowest_frequencies(system)
    monkeypatch.setattr(eigen, "DENSE_EIGEN_MAX_N", 0)  # the eigsh path of large models
    sparse = user_models.lowest_frequencies(system)
    np.testing.assert_allclose(dense, exact, rtol=1e-12)
    np.testing.assert_allclose(sparse, exact, rtol=1e-10)


def test_the_damped_example_runs_every_method_and_decays():
    config = yaml.safe_load((EXAMPLE / "cantilever_damped.yaml").read_text())
    section = {**config["models"]["cantilever_damped"], "m": [4]}
    section = {key: (str(REPO / value) if isinstance(value, str) else value) for key, value in section.items()}
    settings = model_settings("cantilever_damped", section)
    setup = model_setup("cantilever_damped", settings)
    assert setup.system.damped
    omega = lowest_frequencies(setup.system, 2)
    alpha, beta = section["damping"]["rayleigh"]
    np.testing.assert_allclose(alpha / (2 * omega) + beta * omega / 2, 0.02, rtol=0.01)  # as the file says
    grid = model_grid(settings, {})
    result, failures = model_study(setup, settings, grid)
    # Every method runs in the reading a user can make, and every reading of the paper's two methods
    # either runs or is listed as failed.
    ran = {(spec.method, spec.start, spec.source) for spec, _ in result.runs}
    failed = {(spec.method, spec.start, spec.source) for spec, _ in failures}
    assert {method for method, start, source in ran if (start, source) == ("reduced", "restart")} \
        == set(BASIS_METHOD_NAMES)
    expected = {(method, *reading) for method in BASIS_METHOD_NAMES for reading in method_readings(method)}
    assert ran | failed == expected and not ran & failed
    # Runs that break down only for want of independent candidates: as the motion decays to the first
    # mode, snapshots 10 ms apart read from the unreduced run become collinear.
    assert failed <= {("snapshots", start, "reference") for start in ("reduced", "unreduced")}
    assert all("linearly independent candidates" in reason for _, reason in failures)
    tip = setup.quantity(result.full.u)
    # The first mode's envelope exp(-zeta omega_1 t) from the release to the last 0.2 s (undamped: 1).
    ratio = np.max(np.abs(tip[-40:])) / np.max(np.abs(tip[:40]))
    assert np.exp(-0.02 * omega[0] * 2.5) < ratio < np.exp(-0.02 * omega[0] * 1.5)
    errors = error_summary(result, setup.quantity).set_index(["method", "start", "source"])
    assert errors.loc[("snapshots", "reduced", "restart"), "err_max"] < 1e-2 * np.max(np.abs(tip))
