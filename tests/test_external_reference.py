"""The unreduced runs against python-control, an independent code (state-space responses).

python-control propagates ``x' = A x + B w`` on the first-order form
``x = [u, u']``, ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, by the matrix exponential of
the sampled system, exact for inputs linear between samples. Our exact
propagation diagonalises the pencil (K, M) instead (undamped), and loaded or
damped runs use DOP853: different computations of the same response.
"""

from pathlib import Path

import control
import numpy as np
import scipy.linalg as la

from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.linalg import as_dense
from reducedbasis.model_files import structure_system
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.time_functions import Constant, Ramp
from reducedbasis.windows import simulate_full
from reducedbasis_studies.user_models import model_settings, model_setup

EXAMPLE = Path(__file__).resolve().parents[1] / "config" / "examples" / "cantilever"


def state_space(system, vectors=None):
    """``(A, B)`` of the first-order form; ``B`` maps load weights (default: none) to accelerations."""
    mass, stiffness = as_dense(system.mass), as_dense(system.stiffness_at(0.0))
    n = system.n
    damping = np.zeros((n, n)) if system.damping is None else as_dense(system.damping)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-la.solve(mass, stiffness), -la.solve(mass, damping)]])
    loads = np.zeros((n, 1)) if vectors is None else la.solve(mass, vectors)
    return a, np.vstack([np.zeros_like(loads), loads])


def control_response(system, grid, vectors=None, weights=None):
    a, b = state_space(system, vectors)
    plant = control.ss(a, b, np.eye(a.shape[0]), np.zeros((a.shape[0], b.shape[1])))
    x0 = np.concatenate([system.u0, system.v0])
    if weights is None:
        return control.initial_response(plant, grid.times, initial_state=x0).states[:system.n]
    return control.forced_response(plant, grid.times, inputs=weights, initial_state=x0).states[:system.n]


def relative(ours, theirs):
    return float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs)))


def test_free_vibration_of_the_chain_agrees_with_python_control_to_round_off():
    system = spring_mass_system()
    grid = TimeGrid(0.005, 400)
    assert relative(simulate_full(system, grid).u, control_response(system, grid)) < 1e-12


def test_free_vibration_of_the_cantilever_from_files_agrees_with_python_control():
    # Highest frequency 3000 rad/s against the lowest 11: a stiff pencil, propagated exactly by both.
    # python-control multiplies by expm(A dt) 400 times, and that matrix has a 2-norm of 1.1e5 here
    # (velocities against displacements), so its round-off grows with the steps: 7.5e-14 after one
    # step, 3e-11 after 200 (measured); ours evaluates each sample from t = 0.
    setup = model_setup("cantilever", model_settings("cantilever", {
        "mass": str(EXAMPLE / "mass.mtx"), "stiffness": str(EXAMPLE / "stiffness.mtx"),
        "u0": str(EXAMPLE / "u0.npy"), "output": {"dofs": [14]}}))
    grid = TimeGrid(0.005, 400)
    ours, theirs = simulate_full(setup.system, grid).u, np.asarray(control_response(setup.system, grid))
    assert relative(ours[:, :2], theirs[:, :2]) < 1e-12
    assert relative(ours, theirs) < 1e-10


def test_a_loaded_run_agrees_with_python_control_for_loads_linear_between_samples():
    # Constant and ramp loads (the ramp's kink on a sample) are linear between samples: python-control's
    # sampled system is then exact, and our DOP853 run (rtol 1e-12) must agree to its tolerance.
    chain = spring_mass_system(5, 1.0, 50.0, u0=np.zeros(5), v0=np.zeros(5))
    vectors = np.column_stack([np.linspace(0.0, 1.0, 5), np.ones(5)])
    constant, ramp = Constant(0.5), Ramp(2.0, 0.3)
    system = structure_system(chain.mass, chain.stiffness_at(0.0), [(vectors[:, 0], constant),
                                                                    (vectors[:, 1], ramp)])
    grid = TimeGrid(0.01, 200)
    weights = np.array([[constant(t) for t in grid.times], [ramp(t) for t in grid.times]])
    assert relative(simulate_full(system, grid).u, control_response(system, grid, vectors, weights)) < 1e-9


def _damped_chain(loads=()):
    """The 5-mass chain with Rayleigh damping and a dashpot to ground at the tip (not proportional)."""
    chain = spring_mass_system(5, 1.0, 50.0, u0=np.linspace(0.0, 0.01, 5), v0=np.zeros(5))
    mass, stiffness = chain.mass, chain.stiffness_at(0.0)
    damping = 0.2 * mass + 0.002 * stiffness
    damping[4, 4] += 0.8
    return structure_system(mass, stiffness, loads, chain.u0, chain.v0, damping=damping)


def test_damped_free_vibration_agrees_with_python_control():
    # Ours: exp(A dt) stepping (exact propagation) and, independently, DOP853 at rtol 1e-12.
    system = _damped_chain()
    grid = TimeGrid(0.01, 300)
    theirs = np.asarray(control_response(system, grid))
    assert relative(simulate_full(system, grid).u, theirs) < 1e-12
    adaptive = integrate_adaptive(system, grid.times, rtol=1e-12, atol=1e-16)
    assert relative(adaptive.u, theirs) < 1e-9
    # The damping took energy out: the last amplitude is well below the first.
    assert np.max(np.abs(theirs[:, -50:])) < 0.5 * np.max(np.abs(theirs[:, :50]))


def test_a_damped_loaded_run_agrees_with_python_control():
    vectors = np.column_stack([np.linspace(0.0, 1.0, 5), np.ones(5)])
    constant, ramp = Constant(0.5), Ramp(2.0, 0.3)
    system = _damped_chain([(vectors[:, 0], constant), (vectors[:, 1], ramp)])
    grid = TimeGrid(0.01, 200)
    weights = np.array([[constant(t) for t in grid.times], [ramp(t) for t in grid.times]])
    assert relative(simulate_full(system, grid).u, control_response(system, grid, vectors, weights)) < 1e-9
