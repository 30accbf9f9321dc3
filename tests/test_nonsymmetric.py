"""Models that are not symmetric (issue 32, item 3): read with symmetric: false, modal and the bound refused."""

import numpy as np
import pytest

from reducedbasis.controlled import simulate_controlled
from reducedbasis.error_estimate import check_bound_assumptions
from reducedbasis.grid import TimeGrid
from reducedbasis.model_files import structure_system
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import GrowingModeWarning, simulate_full, simulate_reduced
from reducedbasis_studies.runs import RunSpec
from reducedbasis_studies.summary import Control, measure_runs
from reducedbasis_studies.user_models import lowest_frequencies, model_grid, model_settings, model_setup, model_study


def companion_building(n: int = 8, seed: int = 4):
    """A small building-like model in the form an identified first-order companion gives (SLICOT-style).

    M = I; K and C a shear chain's, perturbed by a skew part of about 1 % (what the identification leaves).
    """
    rng = np.random.default_rng(seed)
    springs = 400.0 * (1.0 + 0.2 * rng.random(n))
    stiffness = np.diag(springs + np.append(springs[1:], 0.0)) - np.diag(springs[1:], 1) - np.diag(springs[1:], -1)
    skew = rng.standard_normal((n, n))
    stiffness = stiffness + 0.01 * np.abs(stiffness).max() * (skew - skew.T) / np.abs(skew - skew.T).max()
    damping = 0.02 * stiffness / 40.0 + 0.05 * np.eye(n)
    return np.eye(n), stiffness, damping


def test_a_file_model_that_is_not_symmetric_is_refused_naming_the_switch_and_read_with_it():
    mass, stiffness, damping = companion_building()
    with pytest.raises(ValueError, match=r"^stiffness: not symmetric .*symmetric=False .*models\.<name>\.symmetric"):
        structure_system(mass, stiffness, u0=np.ones(8))
    system = structure_system(mass, stiffness, u0=np.ones(8), damping=damping, symmetric=False)
    assert system.n == 8 and system.damped
    with pytest.raises(ValueError, match="mass: not symmetric"):  # M must stay symmetric positive definite
        structure_system(mass + np.triu(np.ones((8, 8)), 1), stiffness, u0=np.ones(8), symmetric=False)


def test_a_skew_coupled_oscillator_follows_its_closed_form_unreduced_and_at_m_equals_n():
    # K = a I + b J (J the rotation by 90 degrees) acts on z = x1 + i x2 as a - i b: z'' + (a - i b) z = 0,
    # so from rest at z0 the response is z0 cos(w t) with w = sqrt(a - i b), complex: it decays and grows
    # by turns in its two components, which no symmetric K can do.
    a, b = 25.0, 3.0
    system = SecondOrderSystem(np.eye(2), np.array([[a, b], [-b, a]]), u0=np.array([1.0, 0.0]))
    grid = TimeGrid(0.01, 200)
    omega = np.sqrt(complex(a, -b))
    z = np.cos(omega * grid.times)
    exact = np.vstack([z.real, z.imag])
    full = simulate_full(system, grid)
    np.testing.assert_allclose(full.u, exact, rtol=0, atol=1e-9)
    with pytest.warns(GrowingModeWarning):  # (one of the complex-frequency pair grows: the system's own mode)
        reduced = simulate_reduced(system, "snapshots", 2, grid, T=0.5, dt=0.01)
    np.testing.assert_allclose(reduced.u, exact, rtol=0, atol=1e-8)


def test_the_error_bound_refuses_a_stiffness_that_is_not_symmetric():
    system = SecondOrderSystem(np.eye(2), np.array([[25.0, 3.0], [-3.0, 25.0]]), u0=np.array([1.0, 0.0]))
    with pytest.raises(ValueError, match="not symmetric .*the error bound needs a symmetric K"):
        check_bound_assumptions(system)
    with pytest.raises(ValueError, match="the error bound needs a symmetric K"):
        simulate_controlled(system, "snapshots", 1, TimeGrid(0.01, 20), target=0.1, t_min=0.05, dt=0.01)


def test_a_companion_model_from_files_runs_every_method_but_modal_and_says_why(tmp_path):
    mass, stiffness, damping = companion_building()
    for name, array in (("M", mass), ("K", stiffness), ("C", damping), ("u0", np.linspace(0.1, 1.0, 8))):
        np.save(tmp_path / f"{name}.npy", array)
    section = {"mass": str(tmp_path / "M.npy"), "stiffness": str(tmp_path / "K.npy"),
               "damping": str(tmp_path / "C.npy"), "u0": str(tmp_path / "u0.npy"), "output": {"dofs": [7]},
               "m": [3], "T": 0.2, "dt": 0.01, "symmetric": False}
    with pytest.raises(ValueError, match="symmetric: false"):
        model_setup("building", model_settings("building", {**section, "symmetric": True}))
    settings = model_settings("building", section)
    setup = model_setup("building", settings)
    grid = model_grid(settings, {"step": 0.01, "samples": 100})
    result, failures = model_study(setup, settings, grid)
    ran = {spec.method for spec, _ in result.runs}
    assert ran == {"path_derivatives", "snapshots", "ritz", "guyan", "pod"}
    assert [spec.method for spec, _ in failures] == ["modal"]
    assert "needs a symmetric K" in failures[0][1]
    frequencies = lowest_frequencies(setup.system)
    assert np.all(np.diff(frequencies) >= 0) and frequencies[0] > 0
    # The summary's rows: modal failed with the reason, the twins failed with the bound's, the others ran.
    specs = [RunSpec(method, 3, T=0.2, dt=0.01) for method in ("snapshots", "modal")]
    table = measure_runs(setup, grid, specs, repeats=1, control=Control((0.1,), 0.05),
                         refused={"modal": failures[0][1]})
    rows = dict(zip(table.method, zip(table.status, table.detail)))
    assert rows["snapshots"][0] == "ok"
    assert rows["modal"] == ("failed", failures[0][1])
    assert rows["snapshots_controlled"][0] == "failed" and "symmetric K" in rows["snapshots_controlled"][1]
