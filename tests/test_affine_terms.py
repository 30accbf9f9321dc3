"""Affine stiffness and load terms: evaluation, products, derivatives, projection."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from reducedbasis.affine_terms import AffineAcceleration, AffineLoad, AffineStiffness
from reducedbasis.models.crane import Crane
from reducedbasis.projection import project
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import TimeGrid, simulate_full, simulate_reduced


def _random_terms(seed: int, sparse: bool, symmetric: bool = True):
    """Random terms with J = 3 rank-one pieces of d = 2 on 4 of n = 9 rows, and their plain K(t)."""
    rng = np.random.default_rng(seed)
    n, j, d = 9, 3, 2
    base = rng.standard_normal((n, n))
    constant = base @ base.T + n * np.eye(n)
    vectors = np.zeros((n, j * d))
    rows = np.array([1, 4, 5, 7])
    vectors[rows] = rng.standard_normal((rows.size, j * d))
    right = None
    if not symmetric:
        right = np.zeros((n, j * d))
        right[rows] = rng.standard_normal((rows.size, j * d))
    weights = rng.uniform(1.0, 3.0, j)
    frequencies = rng.uniform(0.5, 2.0, (j, d))

    def directions(t):
        return np.cos(frequencies * t + np.arange(d))

    def plain(t):
        g = directions(t)
        out = constant.copy()
        b = vectors if right is None else right
        for k in range(j):
            a_g = vectors[:, k * d:(k + 1) * d] @ g[k]
            b_g = b[:, k * d:(k + 1) * d] @ g[k]
            out += weights[k] * np.outer(a_g, b_g)
        return out

    terms = AffineStiffness(sp.csr_matrix(constant) if sparse else constant, vectors, weights,
                            directions, right_vectors=right)
    return terms, plain


@pytest.mark.parametrize("sparse", [True, False])
@pytest.mark.parametrize("symmetric", [True, False])
def test_matrix_and_product_agree_with_the_plain_sum(sparse, symmetric):
    terms, plain = _random_terms(1, sparse, symmetric)
    assert terms.active.tolist() == [1, 4, 5, 7] and terms.symmetric == symmetric
    u = np.random.default_rng(2).standard_normal((9, 3))
    for t in (0.0, 0.7, 2.3):
        matrix = terms(t)
        assert sp.issparse(matrix) == sparse
        dense = matrix.toarray() if sparse else matrix
        np.testing.assert_allclose(dense, plain(t), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(terms.apply(t, u), plain(t) @ u, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(terms.apply(t, u[:, 0]), plain(t) @ u[:, 0], rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("symmetric", [True, False])
def test_projection_is_the_projected_matrix_at_every_time(symmetric):
    # Any bases W, V: the reduced terms evaluated at t equal W^T K(t) V.
    terms, plain = _random_terms(3, sparse=True, symmetric=symmetric)
    rng = np.random.default_rng(4)
    w, v = rng.standard_normal((9, 4)), rng.standard_normal((9, 4))
    reduced, cost = terms.project(w, v)
    assert reduced.n == 4 and not reduced.sparse and cost > 0
    for t in (0.1, 1.9):
        np.testing.assert_allclose(reduced(t), w.T @ plain(t) @ v, rtol=1e-12, atol=1e-11)


def test_premultiplied_acceleration_is_the_solve_of_the_sum():
    terms, plain = _random_terms(5, sparse=False)
    rng = np.random.default_rng(6)
    base = rng.standard_normal((9, 9))
    mass = base @ base.T + 9 * np.eye(9)
    vectors = rng.standard_normal((9, 2))
    load = AffineLoad(vectors, lambda t: np.array([np.sin(t), t**2]))
    acceleration = AffineAcceleration(lambda x: np.linalg.solve(mass, x), terms, load)
    u = rng.standard_normal((9, 2))
    for t in (0.3, 1.1):
        expected = np.linalg.solve(mass, load(t)[:, None] - plain(t) @ u)
        np.testing.assert_allclose(acceleration(t, u), expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(acceleration(t, u[:, 1]), expected[:, 1], rtol=1e-12, atol=1e-12)


def test_load_derivative_from_the_weight_series():
    # phi(t) = [e^t, sin t]: normalised Taylor coefficients e^t / k!, sin(t + k pi/2) / k!.
    from math import factorial

    def series(t, order):
        k = np.arange(order + 1)
        return np.stack([np.exp(t) / [factorial(i) for i in k],
                         np.sin(t + k * np.pi / 2) / [factorial(i) for i in k]], axis=1)

    vectors = np.array([[1.0, 2.0], [0.0, -1.0]])
    load = AffineLoad(vectors, lambda t: np.array([np.exp(t), np.sin(t)]), weight_series=series)
    for order in (1, 2, 5):
        expected = vectors @ np.array([np.exp(0.4), np.sin(0.4 + order * np.pi / 2)])
        np.testing.assert_allclose(load.derivative(0.4, order), expected, rtol=1e-14)
    with pytest.raises(ValueError, match="weight_series is required"):
        AffineLoad(vectors, lambda t: np.zeros(2)).derivative(0.0, 1)


def test_a_wrong_directions_shape_is_named_with_the_time():
    terms = AffineStiffness(np.eye(2), np.eye(2), [1.0], lambda t: np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"directions\(t\) at t = 0.5 s returned shape \(2, 2\)"):
        terms.apply(0.5, np.ones(2))


def test_crane_runs_through_the_terms_agree_with_the_bar_by_bar_runs():
    # The unreduced run and a reduced run of both Galerkin forms: the affine
    # evaluation changes only round-off (amplified by DOP853's adaptive steps).
    crane = Crane()
    affine = crane.system()
    assembled = SecondOrderSystem(crane.mass, crane.stiffness, crane.load,
                                  load_derivative=crane.load_derivative,
                                  stiffness_derivative=crane.stiffness_derivative)
    grid = TimeGrid(0.005, 60)  # 0.3 s: two windows (T = 0.2 s), the second restarted from a reduced state
    full = simulate_full(affine, grid)
    np.testing.assert_allclose(full.u, simulate_full(assembled, grid).u, rtol=0, atol=1e-12)
    for form in ("standard", "mass_normalized"):
        for method in ("path_derivatives", "snapshots"):
            ours = simulate_reduced(affine, method, 5, grid, T=0.2, dt=0.01, form=form)
            theirs = simulate_reduced(assembled, method, 5, grid, T=0.2, dt=0.01, form=form)
            np.testing.assert_allclose(ours.u, theirs.u, rtol=0, atol=1e-10, err_msg=f"{method} {form}")


def test_mass_normalised_projection_of_the_crane_is_affine_and_exact():
    crane = Crane()
    system = crane.system()
    q = np.linalg.qr(np.random.default_rng(7).standard_normal((8, 5)))[0]
    model = project(system, q, "mass_normalized")
    left = np.linalg.solve(crane.mass.toarray(), q)
    assert model.system.affine_stiffness is not None and not model.system.affine_stiffness.symmetric
    for t in (0.2, 1.3):
        np.testing.assert_allclose(model.system.stiffness_at(t), left.T @ crane.stiffness(t) @ q,
                                   rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(model.system.load_at(t), left.T @ crane.load(t), rtol=1e-12, atol=1e-12)


def test_a_non_symmetric_constant_part_is_kept_by_the_projection():
    # B = A but K_c not symmetric: W^T K_c W must not be symmetrised.
    rng = np.random.default_rng(8)
    constant = 5 * np.eye(4) + np.triu(np.ones((4, 4)), 1)
    terms = AffineStiffness(sp.csr_matrix(constant), np.eye(4)[:, :2], [1.0], lambda t: np.array([[1.0, t]]))
    assert not terms.symmetric
    w = rng.standard_normal((4, 3))
    reduced, _ = terms.project(w, w)
    np.testing.assert_allclose(reduced(0.5), w.T @ terms(0.5).toarray() @ w, rtol=1e-13, atol=1e-13)


def test_stored_zeros_of_the_constant_part_are_harmless():
    constant = sp.csr_matrix((np.array([2.0, 0.0]), (np.array([0, 4]), np.array([0, 4]))), shape=(5, 5))
    vectors = np.zeros((5, 2))
    vectors[1:3] = [[1.0, 0.0], [0.0, 1.0]]
    terms = AffineStiffness(constant, vectors, [3.0], lambda t: np.array([[1.0, 0.0]]))
    expected = np.diag([2.0, 3.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(terms(0.0).toarray(), expected)


def test_the_active_block_is_the_rank_one_part_of_the_matrix_and_of_its_derivatives():
    system = Crane().system()
    stiffness = system.affine_stiffness
    active = stiffness.active
    for t in (0.2, 1.1):
        for order in (0, 1, 2):
            whole = stiffness(t) if order == 0 else stiffness.derivative(t, order)
            whole = whole.toarray() if sp.issparse(whole) else np.asarray(whole)
            expected = whole[np.ix_(active, active)]
            if order == 0:
                constant = stiffness.constant.toarray() if sp.issparse(stiffness.constant) else stiffness.constant
                expected = expected - constant[np.ix_(active, active)]
            np.testing.assert_allclose(stiffness.active_block(t, order), expected, rtol=1e-12,
                                       atol=1e-12 * np.max(np.abs(expected)))
