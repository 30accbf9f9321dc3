"""Step maps of small dense affine systems against the stepping loop (two code paths)."""

from __future__ import annotations

import numpy as np
import pytest

from reducedbasis.fixed_step import generalized_alpha, newmark
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.crane_affine import crane_affine_system
from reducedbasis.projection import project
from reducedbasis.step_maps import CHUNK, applies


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
