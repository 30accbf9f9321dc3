"""benchmarks/large_model.py on a short bar: the model scikit-fem writes, and the table the benchmark writes."""

import numpy as np
import pandas as pd
import pytest

from reducedbasis.eigen import DENSE_EIGEN_MAX_N, lowest_modes
from reducedbasis.grid import TimeGrid
from script_modules import load_script

bench = load_script("benchmarks/large_model.py", "large_model")


def test_the_bar_is_a_cantilever_whose_first_bending_frequency_approaches_the_beam_value():
    # Euler-Bernoulli: omega_1 = 1.8751^2 sqrt(E I / (rho A L^4)), I = b^4 / 12, A = b^2. Trilinear
    # hexahedra are stiffer in bending (shear locking): 60 % above on 10 x 4 x 4 elements, within a few
    # percent on 60 x 4 x 4 (measured 2.8 %; the assembly by scikit-fem costs ~linearly in the elements).
    beam = 1.875104068711961**2 * np.sqrt(bench.YOUNG * bench.SIDE**2 / 12 / bench.DENSITY / bench.LENGTH**4)
    errors = []
    for elements in (10, 60):
        mass, stiffness, load = bench.bar_matrices(elements)
        assert mass.shape == stiffness.shape == (75 * elements, 75 * elements)
        omega = np.sqrt(lowest_modes(stiffness, mass, 2, vectors=False))
        np.testing.assert_allclose(omega[1], omega[0], rtol=1e-8)  # two bending planes, the same frequency
        assert np.isclose(load.sum(), bench.TIP_FORCE) and np.count_nonzero(load) == 25
        errors.append(float(np.max(np.abs(omega / beam - 1.0))))
    assert mass.shape[0] > DENSE_EIGEN_MAX_N  # the fine bar through eigsh: above the dense limit
    np.testing.assert_allclose(omega, beam, rtol=0.05)
    assert errors[1] < errors[0]  # the finer bar is the nearer: the frequency approaches the beam value


def test_the_benchmark_writes_its_table(tmp_path, monkeypatch):
    # Over 1 s instead of the benchmark's 2 s (this module's own copy of it): the ramp (0.1 s), the
    # windows of T = 0.4 s (two whole ones and a part) and the bases' convergence all show, at half the cost.
    monkeypatch.setattr(bench, "GRID", TimeGrid(0.01, 100))
    table = bench.main(str(tmp_path / "large_model.csv"), repeats=1, elements=8)  # (one BLAS thread: conftest.py)
    written = pd.read_csv(tmp_path / "large_model.csv")
    assert len(written) == len(table) == 1 + 2 * len(bench.METHODS) * len(bench.SIZES)
    assert set(written.part) == {"unreduced", "basis", "reduced"} and (written.n == 600).all()
    reduced = written[written.part == "reduced"].set_index(["method", "m"])
    # The load-dependent bases hold the tip's static response: Ritz and POD converge with m.
    for method in ("ritz", "pod"):
        errors = reduced.loc[method].tip_error_rel
        assert errors.iloc[-1] < errors.iloc[0] and errors.iloc[-1] < 1e-3
    assert np.all(np.isfinite(reduced.speedup)) and "machine_cpu" in written.columns
    assert (tmp_path / "large_model" / "bar8_mass.npz").exists()  # cached for the next run
    with pytest.raises(ValueError, match="repeats must be a positive integer"):
        bench.main(str(tmp_path / "again.csv"), repeats=0, elements=8)
