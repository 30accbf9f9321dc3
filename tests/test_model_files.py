"""Reading a structure from files and checking it (``reducedbasis.model_files``, ``time_functions``)."""

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from reducedbasis.grid import TimeGrid
from reducedbasis.model_files import SEMIDEFINITE_RTOL, check_structure, read_array, structure_system
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.time_functions import Constant, Ramp, Sine, load_terms, time_function
from reducedbasis.windows import simulate_full, simulate_reduced


def chain_matrices(n=5, k=50.0):
    """Fixed-free chain: M = I, tridiagonal K (as spring_mass_system builds it)."""
    system = spring_mass_system(n, 1.0, k, sparse=True)
    return sp.csr_matrix(system.mass), sp.csr_matrix(system.stiffness_at(0.0))


# ----------------------------------------------------------------------------- formats
def write_every_format(directory, name, array):
    """``array`` (dense or sparse) in each format read_array knows; the paths and their keys."""
    dense = array.toarray() if sp.issparse(array) else array
    paths = []
    np.save(directory / f"{name}.npy", dense)
    paths.append((directory / f"{name}.npy", None))
    np.savez(directory / f"{name}_one.npz", dense)
    paths.append((directory / f"{name}_one.npz", None))
    np.savez(directory / f"{name}_many.npz", other=np.zeros(3), wanted=dense)
    paths.append((directory / f"{name}_many.npz", "wanted"))
    sp.save_npz(directory / f"{name}_sparse.npz", sp.csr_matrix(dense))
    paths.append((directory / f"{name}_sparse.npz", None))
    scipy.io.mmwrite(directory / f"{name}_dense.mtx", dense)
    paths.append((directory / f"{name}_dense.mtx", None))
    scipy.io.mmwrite(directory / f"{name}_coo.mtx", sp.coo_matrix(dense), symmetry="symmetric")
    paths.append((directory / f"{name}_coo.mtx", None))
    scipy.io.savemat(directory / f"{name}.mat", {"K": sp.csc_matrix(dense), "note": np.ones(2)})
    paths.append((directory / f"{name}.mat", "K"))
    scipy.io.savemat(directory / f"{name}_one.mat", {"M": dense})
    paths.append((directory / f"{name}_one.mat", None))
    return paths


def test_every_format_reads_the_same_matrix(tmp_path):
    _, stiffness = chain_matrices()
    expected = stiffness.toarray()
    for path, key in write_every_format(tmp_path, "K", stiffness):
        value = read_array(path, key, "stiffness")
        dense = value.toarray() if sp.issparse(value) else value
        assert dense.dtype == np.float64
        np.testing.assert_array_equal(dense, expected, err_msg=str(path))


@pytest.mark.parametrize(("file", "write", "key", "message"), [
    ("K.npy", lambda path: None, None, "no such file"),
    ("K.txt", lambda path: path.write_text("1"), None, "unknown format '.txt'"),
    ("K.npz", lambda path: np.savez(path, a=np.eye(2), b=np.eye(2)), None, "holds 2 arrays ['a', 'b']; name one"),
    ("K.npz", lambda path: np.savez(path, a=np.eye(2)), "K", "has no array 'K'"),
    ("K.npy", lambda path: np.save(path, np.eye(2) * (1 + 1j)), None, "entries must be real numbers"),
    ("K.mtx", lambda path: path.write_text("not a matrix market file"), None, "cannot be read"),
])
def test_a_bad_file_is_named_with_its_defect(tmp_path, file, write, key, message):
    path = tmp_path / file
    write(path)
    with pytest.raises(ValueError, match=f"^stiffness file '{path}': ") as error:
        read_array(path, key, "stiffness")
    assert message in str(error.value)


# ------------------------------------------------------------------------------ checks
def test_the_checks_name_each_defect():
    mass, stiffness = chain_matrices()
    check_structure(mass, stiffness)  # the chain is fine
    asymmetric = stiffness.tolil()
    asymmetric[0, 1] += 1.0
    with pytest.raises(ValueError, match=r"^stiffness: not symmetric \(max \|A - A\^T\| / max \|A\| = 1\.00e-02"):
        check_structure(mass, asymmetric.tocsr())
    with pytest.raises(ValueError, match="^mass: not positive definite"):
        check_structure(sp.diags([1.0, 1.0, 1.0, 1.0, 0.0]).tocsr(), stiffness)
    with pytest.raises(ValueError, match="^stiffness: not positive semi-definite"):
        check_structure(mass, stiffness - 20.0 * sp.identity(5))
    with pytest.raises(ValueError, match="must be 5 x 5 like the mass matrix"):
        check_structure(mass, sp.identity(4).tocsr())
    bad = stiffness.toarray()
    bad[2, 2] = np.nan
    with pytest.raises(ValueError, match="has 1 entries that are not finite"):
        check_structure(mass.toarray(), bad)


def test_a_free_structure_is_semi_definite_and_a_little_below_is_refused():
    # A free-free chain has a rigid-body mode: K is singular but semi-definite.
    n = 6
    k = sp.diags([np.r_[1.0, 2.0 * np.ones(n - 2), 1.0], -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1]).tocsr()
    mass = sp.identity(n, format="csr")
    check_structure(mass, k)
    check_structure(mass.toarray(), k.toarray())
    # Shifted below zero by 100 sigma: an eigenvalue of -100 sigma is refused, dense and sparse alike.
    shift = 100 * SEMIDEFINITE_RTOL * 2.0
    for form in (lambda a: a, lambda a: a.toarray()):
        with pytest.raises(ValueError, match="not positive semi-definite"):
            check_structure(form(mass), form(k - shift * mass))


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 7), st.floats(-3.0, 3.0), st.integers(0, 2**32 - 1))
def test_dense_and_sparse_checks_agree(n, shift, seed):
    # Two computations of the same verdict: dense Cholesky and sparse LDL^T without pivoting.
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    mass = a @ a.T + n * np.eye(n)
    b = rng.standard_normal((n, n - 1))
    stiffness = b @ b.T + shift * np.eye(n)  # semi-definite for shift >= 0, indefinite well below

    def verdict(m, k):
        try:
            check_structure(m, k)
        except ValueError as error:
            return str(error).split(":")[1]
        return "fine"

    dense = verdict(mass, stiffness)
    assert dense == verdict(sp.csr_matrix(mass), sp.csr_matrix(stiffness))
    factor = np.linalg.cholesky(mass)
    reduced = np.linalg.solve(factor, np.linalg.solve(factor, stiffness).T)  # L^-1 K L^-T
    smallest = np.min(np.linalg.eigvalsh(0.5 * (reduced + reduced.T)))
    if smallest > 1e-6:
        assert dense == "fine"
    if smallest < -1e-6:
        assert dense.startswith(" not positive semi-definite")


# ------------------------------------------------------------------------ time functions
@pytest.mark.parametrize("function", [Constant(2.5), Ramp(3.0, 0.7), Sine(1.5, 4.0, 0.3)])
def test_taylor_coefficients_match_finite_differences(function):
    t, h = 0.35, 1e-3
    coefficients = function.taylor(t, 3)
    assert coefficients[0] == pytest.approx(function(t), abs=1e-15)
    first = (function(t + h) - function(t - h)) / (2 * h)
    second = (function(t + h) - 2 * function(t) + function(t - h)) / h**2
    assert coefficients[1] == pytest.approx(first, rel=1e-5, abs=1e-9)
    assert 2 * coefficients[2] == pytest.approx(second, rel=1e-4, abs=1e-6)


def test_the_ramp_takes_the_following_piece_at_its_kinks():
    ramp = Ramp(2.0, 0.5)
    assert ramp.taylor(0.0, 1).tolist() == [0.0, 4.0]
    assert ramp.taylor(0.5, 1).tolist() == [2.0, 0.0]
    assert ramp(-1.0) == 0.0


@pytest.mark.parametrize(("spec", "message"), [
    ({"kind": "square"}, "time.kind = 'square': must be one of"),
    ({"amplitude": 1.0}, "must be a mapping with a 'kind'"),
    ({"kind": "sine", "omega": -2.0}, "time.omega = -2.0: must be a positive number"),
    ({"kind": "ramp", "duration": "1"}, "time.duration = '1': must be a number"),
    ({"kind": "constant", "period": 1.0}, "unknown parameter(s) ['period'] of kind 'constant'"),
])
def test_a_bad_time_function_is_named(spec, message):
    with pytest.raises(ValueError) as error:
        time_function(spec)
    assert message in str(error.value)


# ---------------------------------------------------------------------- the system built
def test_a_loaded_structure_runs_as_the_same_system_built_by_hand():
    # Two independent constructions: the affine load of the files against a load function.
    mass, stiffness = chain_matrices()
    vector = np.linspace(0.0, 1.0, 5)
    wave, ramp = Sine(2.0, 9.0), Ramp(1.0, 0.3)
    system = structure_system(mass, stiffness, [(vector, wave), (np.ones(5), ramp)])
    by_hand = SecondOrderSystem(mass, stiffness, lambda t: vector * wave(t) + np.ones(5) * ramp(t),
                                load_derivative=lambda t, j: (vector * wave.taylor(t, j)[j]
                                                              + np.ones(5) * ramp.taylor(t, j)[j])
                                * float(np.prod(np.arange(1, j + 1))))
    grid = TimeGrid(0.01, 100)
    full = simulate_full(by_hand, grid).u
    # DOP853 at rtol 1e-12 on both: the loads' round-off moves its steps, not its accuracy.
    np.testing.assert_allclose(simulate_full(system, grid).u, full, rtol=0, atol=1e-10 * np.max(np.abs(full)))
    for method in ("path_derivatives", "snapshots"):
        ours = simulate_reduced(system, method, 3, grid, T=0.2, dt=0.01).u
        theirs = simulate_reduced(by_hand, method, 3, grid, T=0.2, dt=0.01).u
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9 * np.max(np.abs(theirs)))
    weights, series = load_terms([wave, ramp])
    np.testing.assert_array_equal(system.load_at(0.2), vector * weights(0.2)[0] + np.ones(5) * weights(0.2)[1])
    assert series(0.2, 2).shape == (3, 2)


def test_vector_lengths_are_checked_with_their_labels():
    mass, stiffness = chain_matrices()
    with pytest.raises(ValueError, match="loads\\[0\\] file 'p.npy': must be a vector of length n = 5"):
        structure_system(mass, stiffness, [(np.ones(4), Constant(), "loads[0] file 'p.npy'")])
    with pytest.raises(ValueError, match="^u0: has 1 entries that are not finite"):
        structure_system(mass, stiffness, u0=np.r_[np.ones(4), np.inf])
    column = structure_system(mass, stiffness, u0=np.ones((5, 1)))
    assert column.u0.shape == (5,)

