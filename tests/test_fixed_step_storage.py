"""What the fixed-step integrators keep, and where: keep, out (e.g. a memory map), on_sample."""

import tracemalloc

import numpy as np
import pytest

from reducedbasis.fixed_step import generalized_alpha, newmark
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.crane_affine import crane_affine_system
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.projection import project
from reducedbasis.step_maps import applies

ALL = ("u", "v", "a")


@pytest.fixture(scope="module")
def long_chain():
    n = 400
    u0 = np.linspace(0.0, 1.0, n)  # a smooth start, not an eigenvector
    return spring_mass_system(n, spring=50.0 * n**2, u0=u0, sparse=True)


@pytest.mark.parametrize("integrate", [lambda s, **o: newmark(s, 0.005, 40, output_every=2, **o),
                                       lambda s, **o: generalized_alpha(s, 0.005, 40, rho_inf=0.8,
                                                                        output_every=2, **o)],
                         ids=["newmark", "generalized_alpha"])
def test_the_kept_states_are_those_of_a_run_that_keeps_all(long_chain, integrate):
    everything = integrate(long_chain, keep=ALL)
    displacement = integrate(long_chain)  # the default: displacements only
    assert displacement.v is None and displacement.a is None
    np.testing.assert_array_equal(displacement.u, everything.u)
    assert displacement.flops == everything.flops
    velocity = integrate(long_chain, keep=["v"])
    assert velocity.u is None and velocity.a is None
    np.testing.assert_array_equal(velocity.v, everything.v)


def test_samples_stream_to_a_callback_and_a_memory_map(long_chain, tmp_path):
    reference = newmark(long_chain, 0.005, 40, output_every=4, keep=ALL)
    seen = []
    streamed = newmark(long_chain, 0.005, 40, output_every=4, keep=(),  # a stream, nothing stored
                       on_sample=lambda t, states: seen.append((t, {k: x.copy() for k, x in states.items()})))
    assert streamed.u is None and streamed.v is None and streamed.a is None
    np.testing.assert_array_equal([t for t, _ in seen], reference.t)
    for name in ALL:
        np.testing.assert_array_equal(np.array([states[name] for _, states in seen]).T, getattr(reference, name))

    mapped = np.lib.format.open_memmap(tmp_path / "u.npy", mode="w+", dtype=float, shape=(11, long_chain.n))
    run = newmark(long_chain, 0.005, 40, output_every=4, out={"u": mapped})
    assert np.shares_memory(run.u, mapped)
    mapped.flush()
    np.testing.assert_array_equal(np.load(tmp_path / "u.npy").T, reference.u)


def test_a_reduced_affine_run_stores_the_same_way():
    affine = crane_affine_system(Crane(CraneParameters.scaled(5)))
    basis = np.linalg.qr(np.random.default_rng(1).standard_normal((affine.n, 5)))[0]
    reduced = project(affine, basis).system.with_state(1e-3 * np.ones(5), np.zeros(5), 0.0)
    assert applies(reduced)  # stepped by the step maps
    everything = generalized_alpha(reduced, 0.005, 60, output_every=3, keep=ALL)
    seen = []
    run = generalized_alpha(reduced, 0.005, 60, output_every=3, on_sample=lambda t, states: seen.append(t))
    assert run.v is None and run.a is None
    np.testing.assert_array_equal(run.u, everything.u)
    np.testing.assert_array_equal(seen, everything.t)


@pytest.mark.parametrize(("options", "name"), [
    ({"keep": "u"}, "keep"), ({"keep": ("u", "w")}, "keep"), ({"keep": ("u", "u")}, "keep"),
    ({"keep": None}, "keep"), ({"keep": 5}, "keep"), ({"keep": (name for name in "uv")}, "keep"),
    ({"out": np.zeros((11, 400))}, "out"),
    ({"out": {"v": np.empty((11, 400))}}, "out"), ({"out": {"u": np.empty((10, 400))}}, r"out\['u'\]"),
    ({"out": {"u": np.empty((11, 400), dtype=np.float32)}}, r"out\['u'\]"), ({"on_sample": 3}, "on_sample"),
])
def test_bad_storage_options_are_named(long_chain, options, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        newmark(long_chain, 0.005, 40, output_every=4, **options)


def test_a_displacement_run_allocates_little_beyond_its_output():
    # The peak of new memory during the run, against the array it returns:
    # the per-step temporaries are a few n-vectors, next to n_out of them.
    n, n_steps = 20_000, 200
    system = spring_mass_system(n, spring=50.0 * n**2, u0=np.linspace(0.0, 1.0, n), sparse=True)
    newmark(system, 0.001, 2)  # factorisation code paths warmed up
    tracemalloc.start()
    try:
        run = newmark(system, 0.001, n_steps)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= 1.2 * run.u.nbytes, peak / run.u.nbytes
