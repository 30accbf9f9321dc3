"""Step maps of small dense affine systems against the stepping loop (two code paths)."""

from __future__ import annotations

import numpy as np
import pytest

from reducedbasis.fixed_step import generalized_alpha, newmark
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.crane_affine import crane_affine_system
from reducedbasis.projection import project
from reducedbasis.step_maps import CHUNK, applies, constant_applies


@pytest.fixture(scope="module")
def reduced():
    """A 7-dimensional projection of a 40-DOF crane, moving from a non-zero state."""
    affine = crane_affine_system(Crane(CraneParameters.scaled(10)))
    q = np.linalg.qr(np.random.default_rng(1).standard_normal((affine.n, 7)))[0]
    model = project(affine, q).system
    rng = np.random.default_rng(2)
    return model.with_state(1e-3 * rng.standard_normal(7), 1e-2 * rng.standard_normal(7), 0.1)


@pytest.mark.parametrize("integrator, options", [(generalized_alpha, {"rho_inf": 0.8}),
                                                 (generalized_alpha, {"rho_inf": 1.0}),
                                                 (newmark, {})])
def test_step_maps_agree_with_the_loop_to_round_off(reduced, integrator, options):
    # More steps than one chunk, every second step kept.
    assert applies(reduced) and not applies(reduced.second_order_system())
    n_steps = CHUNK + 150
    maps = integrator(reduced, 0.0025, n_steps, output_every=2, keep=("u", "v", "a"), **options)
    loop = integrator(reduced.second_order_system(), 0.0025, n_steps, output_every=2, keep=("u", "v", "a"),
                      **options)
    np.testing.assert_array_equal(maps.t, loop.t)
    for name in ("u", "v", "a"):
        ours, theirs = getattr(maps, name), getattr(loop, name)
        assert ours.shape == theirs.shape == (7, n_steps // 2 + 1)
        assert np.max(np.abs(ours - theirs)) <= 1e-11 * np.max(np.abs(theirs)), name


def test_a_given_initial_acceleration_is_used(reduced):
    a0 = np.full(7, 0.5)
    maps = generalized_alpha(reduced, 0.005, 10, a0=a0, keep=("u", "v", "a"))
    loop = generalized_alpha(reduced.second_order_system(), 0.005, 10, a0=a0, keep=("u", "v", "a"))
    np.testing.assert_array_equal(maps.a[:, 0], a0)
    np.testing.assert_allclose(maps.u, loop.u, rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="a0 must be a finite vector"):
        generalized_alpha(reduced, 0.005, 10, a0=np.full(7, np.nan))


def test_the_flops_count_the_batched_work(reduced):
    # Per step: the batched inverse, three m x m products and one (3m+1)^2 product dominate.
    run = generalized_alpha(reduced, 0.005, 100)
    m = 7
    assert run.flops > 100 * (3 * 2 * m**3 + 2 * (3 * m + 1) ** 2)


@pytest.fixture(scope="module")
def constant_chain():
    """A loaded 12-DOF chain, dense, constant: advanced by powers of its step map."""
    from reducedbasis.models.spring_mass import spring_mass_matrices
    from reducedbasis.systems import SecondOrderSystem

    mass, stiffness = spring_mass_matrices(12, mass=np.linspace(1.0, 2.0, 12), spring=400.0)
    rng = np.random.default_rng(4)
    return SecondOrderSystem(mass, stiffness, load=rng.standard_normal(12), u0=rng.standard_normal(12),
                             v0=rng.standard_normal(12), t0=0.3)


@pytest.mark.parametrize("integrator, options", [(generalized_alpha, {"rho_inf": 0.6}),
                                                 (generalized_alpha, {"rho_inf": 1.0}),
                                                 (newmark, {}), (newmark, {"beta": 0.3, "gamma": 0.6})])
def test_powers_of_the_step_map_agree_with_the_loop(constant_chain, integrator, options):
    from reducedbasis.systems import SecondOrderSystem

    assert constant_applies(constant_chain)
    stiffness = constant_chain.stiffness_at(0.0)
    # The same system with K behind a callable: time-varying for the integrator, so the loop runs.
    looped = SecondOrderSystem(constant_chain.mass, lambda t: stiffness, load=constant_chain.load(0.0),
                               u0=constant_chain.u0, v0=constant_chain.v0, t0=0.3)
    assert not constant_applies(looped) and not applies(looped)
    everything = ("u", "v", "a")
    powers = integrator(constant_chain, 0.004, 3000, output_every=3, keep=everything, **options)
    loop = integrator(looped, 0.004, 3000, output_every=3, keep=everything, **options)
    np.testing.assert_array_equal(powers.t, loop.t)
    for name in everything:
        ours, theirs = getattr(powers, name), getattr(loop, name)
        assert ours.shape == theirs.shape == (12, 1001)
        assert np.max(np.abs(ours - theirs)) <= 1e-10 * np.max(np.abs(theirs)), name
    assert 0 < powers.flops < loop.flops
    start = generalized_alpha(constant_chain, 0.004, 4, a0=np.ones(12), keep=everything)
    np.testing.assert_array_equal(start.a[:, 0], np.ones(12))
