"""Matrix terms of an affine stiffness: evaluation, products, exact derivatives, projection, refusals."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from reducedbasis.affine import AffineSystem
from reducedbasis.affine_matrices import MatrixTerms
from reducedbasis.affine_terms import AffineAcceleration, AffineLoad, AffineStiffness
from reducedbasis.systems import SecondOrderSystem

N, TERMS = 12, 4


def _case(seed: int, sparse: bool):
    """K(t) = K_c + sum_i theta_i(t) K_i + one rank-one term, theta_i quadratic in t; and its plain sum."""
    rng = np.random.default_rng(seed)
    base = rng.standard_normal((N, N))
    constant = base @ base.T + N * np.eye(N)
    matrices = []
    for i in range(TERMS):  # sparse, symmetric, each on a few rows and columns of its own
        rows = rng.choice(N, 4, replace=False)
        block = rng.standard_normal((4, 4))
        matrix = np.zeros((N, N))
        matrix[np.ix_(rows, rows)] = block + block.T
        matrices.append(matrix)
    coefficients = rng.standard_normal((3, TERMS))  # theta(t) = c0 + c1 t + c2 t^2

    def theta(t):
        return coefficients[0] + coefficients[1] * t + coefficients[2] * t**2

    def theta_series(t, order):
        exact = np.array([theta(t), coefficients[1] + 2 * coefficients[2] * t, coefficients[2]])
        return np.vstack([exact, np.zeros((max(0, order - 2), TERMS))])[: order + 1]

    vectors = np.zeros((N, 2))
    vectors[[2, 9]] = rng.standard_normal((2, 2))
    weight, frequency = 2.5, 0.7

    def directions(t):
        return np.array([[np.cos(frequency * t), np.sin(frequency * t)]])

    def plain(t):
        z = vectors @ directions(t)[0]
        return constant + np.tensordot(theta(t), np.array(matrices), 1) + weight * np.outer(z, z)

    terms = MatrixTerms([sp.csr_matrix(a) for a in matrices] if sparse else np.array(matrices), theta,
                        coefficient_series=theta_series)
    stiffness = AffineStiffness(sp.csr_matrix(constant) if sparse else constant, vectors, [weight], directions,
                                matrix_terms=terms)
    return stiffness, plain, np.array(matrices), coefficients


@pytest.mark.parametrize("sparse", [True, False])
def test_matrix_and_product_are_the_plain_sum(sparse):
    stiffness, plain, _, _ = _case(1, sparse)
    assert stiffness.symmetric and stiffness.matrix_terms.count == TERMS
    u = np.random.default_rng(2).standard_normal((N, 3))
    for t in (0.0, 0.8, 3.1):
        matrix = stiffness(t)
        assert sp.issparse(matrix) == sparse
        dense = matrix.toarray() if sparse else matrix
        np.testing.assert_allclose(dense, plain(t), rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(stiffness.apply(t, u), plain(t) @ u, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(stiffness.apply(t, u[:, 0]), plain(t) @ u[:, 0], rtol=1e-13, atol=1e-12)


def test_derivatives_are_the_coefficients_derivatives():
    stiffness, plain, matrices, c = _case(3, sparse=True)
    stiffness = stiffness.with_functions(outer_series=lambda s, k: _outer_series(s, k, 0.7))
    rank_one = AffineStiffness(stiffness.constant, stiffness.full_vectors()[0][:, 0, :], stiffness.weights,
                               stiffness.directions, outer_series=stiffness.outer_series)
    t = 1.3
    for order, theta_derivative in ((1, c[1] + 2 * c[2] * t), (2, 2 * c[2]), (3, np.zeros(TERMS))):
        part = stiffness.derivative(t, order) - rank_one.derivative(t, order)
        np.testing.assert_allclose(part.toarray(), np.tensordot(theta_derivative, matrices, 1), atol=1e-12)
    # and the whole first derivative is the slope of K(t) (central difference, an independent computation)
    h = 1e-5
    slope = (plain(t + h) - plain(t - h)) / (2 * h)
    np.testing.assert_allclose(stiffness.derivative(t, 1).toarray(), slope, rtol=1e-7, atol=1e-7)


def _outer_series(t, order, frequency):
    """Normalised Taylor coefficients of g g^T, g = (cos w t, sin w t): 0.5 (1 + [[cos, sin], [sin, -cos]] 2wt)."""
    k = np.arange(order + 1)
    angle = 2 * frequency * t + k * np.pi / 2  # d^k/dt^k cos(2wt) = (2w)^k cos(2wt + k pi/2)
    scale = (2 * frequency) ** k / np.array([float(np.prod(np.arange(1, j + 1))) for j in k])
    cos2, sin2 = scale * np.cos(angle), scale * np.sin(angle)
    out = np.empty((order + 1, 1, 2, 2))
    out[:, 0, 0, 0] = 0.5 * cos2
    out[:, 0, 1, 1] = -0.5 * cos2
    out[:, 0, 0, 1] = out[:, 0, 1, 0] = 0.5 * sin2
    out[0, 0, 0, 0] += 0.5
    out[0, 0, 1, 1] += 0.5
    return out


@pytest.mark.parametrize("sparse", [True, False])
def test_projection_is_the_projected_matrix_at_every_time(sparse):
    stiffness, plain, _, _ = _case(4, sparse)
    rng = np.random.default_rng(5)
    v = np.linalg.qr(rng.standard_normal((N, 5)))[0]
    w = rng.standard_normal((N, 5))
    same, _ = stiffness.project(v, v)
    other, _ = stiffness.project(w, v)
    assert same.symmetric and not other.symmetric and same.matrix_terms.count == TERMS
    for t in (0.0, 1.7):
        np.testing.assert_allclose(same(t), v.T @ plain(t) @ v, rtol=1e-12, atol=1e-11)
        np.testing.assert_allclose(other(t), w.T @ plain(t) @ v, rtol=1e-12, atol=1e-11)


def test_extended_precision_keeps_the_terms():
    stiffness, plain, _, _ = _case(6, sparse=True)
    long = stiffness.astype(np.longdouble)
    assert long.matrix_terms.dtype == np.longdouble
    value = long(0.9)
    assert value.dtype == np.longdouble
    np.testing.assert_allclose(value.toarray().astype(float), plain(0.9), rtol=1e-13, atol=1e-12)


def test_a_small_system_with_matrix_terms_accelerates_by_the_plain_solve():
    """The premultiplied (rank-one only) acceleration is not used: the terms are not lost."""
    stiffness, plain, _, _ = _case(7, sparse=False)
    mass = np.diag(np.linspace(1.0, 2.0, N))
    load = AffineLoad(np.ones((N, 1)), lambda t: np.array([np.sin(t)]))
    system = SecondOrderSystem(mass, stiffness, load)
    u = np.random.default_rng(8).standard_normal(N)
    expected = np.linalg.solve(mass, np.sin(0.6) * np.ones(N) - plain(0.6) @ u)
    np.testing.assert_allclose(system.acceleration(0.6, u), expected, rtol=1e-12)


def test_consumers_of_rank_one_terms_only_refuse_matrix_terms():
    stiffness, _, _, _ = _case(9, sparse=False)
    load = AffineLoad(np.ones((N, 1)), lambda t: np.array([1.0]))
    with pytest.raises(ValueError, match="rank-one terms only"):
        AffineSystem(np.eye(N), stiffness, load)
    with pytest.raises(ValueError, match="rank-one terms only"):
        AffineAcceleration(lambda x: x, stiffness, load)


def test_bad_matrix_terms_are_refused_by_name():
    theta = lambda t: np.ones(2)  # noqa: E731
    with pytest.raises(ValueError, match="square and of one shape"):
        MatrixTerms([sp.eye(3), sp.eye(4)], theta)
    with pytest.raises(ValueError, match="at least one"):
        MatrixTerms([], theta)
    terms = MatrixTerms([sp.eye(3), sp.eye(3)], lambda t: np.ones(3))
    with pytest.raises(ValueError, match=r"coefficients\(t\) at t = 0.5 s returned shape \(3,\)"):
        terms.coefficients_at(0.5)
    with pytest.raises(ValueError, match="matrix_terms must be sparse of order 4"):
        AffineStiffness(sp.eye(4), np.zeros((4, 0)), [], lambda t: np.zeros((0, 0)), matrix_terms=terms)
    with pytest.raises(ValueError, match="matrix_terms must be a MatrixTerms"):
        AffineStiffness(sp.eye(3), np.zeros((3, 0)), [], lambda t: np.zeros((0, 0)), matrix_terms=[sp.eye(3)])
