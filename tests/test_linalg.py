"""Sparse factorisations in a symmetric order computed once, against scipy's own solve."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from reducedbasis import linalg
from reducedbasis.linalg import RefactorisingSolver, factorize, symmetric_order


def _random_spd(seed: int, n: int = 60) -> sp.csc_matrix:
    """A sparse SPD matrix with a scrambled numbering (so that an ordering has something to do)."""
    rng = np.random.default_rng(seed)
    chain = sp.diags([np.full(n, 4.0), -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1])
    extra = sp.random(n, n, density=0.02, random_state=rng)
    scramble = rng.permutation(n)
    matrix = (chain + 0.1 * (extra @ extra.T) + sp.eye(n)).tocsc()
    return matrix[scramble][:, scramble].tocsc()


def test_a_factorisation_in_a_given_order_solves_the_matrix():
    matrix = _random_spd(1)
    order = symmetric_order(matrix)
    assert sorted(order) == list(range(matrix.shape[0]))
    rhs = np.random.default_rng(2).standard_normal((matrix.shape[0], 3))
    expected = spla.spsolve(matrix, rhs)
    np.testing.assert_allclose(factorize(matrix, order=order).solve(rhs), expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(factorize(matrix, order=order).solve(rhs[:, 0]), expected[:, 0], rtol=1e-12)
    # the flop charge is the matrix's own, whatever the ordering
    assert factorize(matrix, order=order).factor_flops == factorize(matrix).factor_flops


def test_a_time_varying_symmetric_matrix_keeps_one_order_and_a_non_symmetric_one_none(monkeypatch):
    base, change = _random_spd(3), _random_spd(4)
    mass = sp.eye(base.shape[0], format="csr")
    small = RefactorisingSolver(mass, lambda t: base + np.sin(t) * change, 1.0, 0.5, 0.0, constant=False)
    assert small._order is None  # below FIXED_ORDER_MIN_N: SuperLU's own ordering
    monkeypatch.setattr(linalg, "FIXED_ORDER_MIN_N", 10)
    solver = RefactorisingSolver(mass, lambda t: base + np.sin(t) * change, 1.0, 0.5, 0.0, constant=False)
    assert solver._order is not None
    rhs = np.ones(base.shape[0])
    for t in (0.0, 0.7, 1.9):
        effective = (mass + 0.5 * (base + np.sin(t) * change)).tocsc()
        np.testing.assert_allclose(solver.solve(t, rhs), spla.spsolve(effective, rhs), rtol=1e-12)
    skew = sp.random(base.shape[0], base.shape[0], density=0.05, random_state=5)
    unsymmetric = RefactorisingSolver(mass, lambda t: base + (1 + t) * skew, 1.0, 0.5, 0.0, constant=False)
    assert unsymmetric._order is None
    effective = (mass + 0.5 * (base + 2 * skew)).tocsc()
    np.testing.assert_allclose(unsymmetric.solve(1.0, rhs), spla.spsolve(effective, rhs), rtol=1e-12)


def test_the_half_cholesky_gives_both_inner_products_as_euclidean_norms():
    """``A = U^T U``: ``||U^-T x||^2 = x^T A^-1 x``, ``||U y||^2 = y^T A y``, ``U^-1 U^-T = A^-1``; dense and banded."""
    rng = np.random.default_rng(4)
    n = 25
    matrix = sp.diags([np.full(n - 2, -0.4), np.full(n - 1, -1.0), rng.uniform(4.0, 6.0, n), np.full(n - 1, -1.0),
                       np.full(n - 2, -0.4)], [-2, -1, 0, 1, 2]).tocsr()
    dense = matrix.toarray()
    x = rng.standard_normal((n, 3))
    for given in (matrix, dense):
        half = linalg.HalfCholesky(given)
        np.testing.assert_allclose(np.sum(half.inverse_transpose(x) ** 2, axis=0),
                                   np.einsum("ij,ij->j", x, np.linalg.solve(dense, x)), rtol=1e-12)
        np.testing.assert_allclose(np.sum(half.times(x) ** 2, axis=0), np.einsum("ij,ij->j", x, dense @ x),
                                   rtol=1e-12)
        np.testing.assert_allclose(half.inverse(half.inverse_transpose(x)), np.linalg.solve(dense, x), rtol=1e-11)
        assert half.inverse_transpose_flops(3) > 0 and half.times_flops(3) > 0


def test_a_blown_up_run_stops_with_a_floating_point_error_that_a_study_records():
    """A blown-up run raises FloatingPointError (a failed run in a study), not scipy's ValueError (issue 32).

    A reduced run whose state overflowed reached a dense Cholesky solve with
    infinities, and scipy's ValueError stopped the study's job.
    """
    import pytest

    from reducedbasis.integrators import integrate_adaptive
    from reducedbasis.systems import SecondOrderSystem

    for matrix, spd in ((np.eye(2), True), (np.eye(2), False), (sp.identity(2, format="csr"), False)):
        with pytest.raises(FloatingPointError, match="not finite"):
            factorize(matrix, spd=spd).solve(np.array([1.0, np.inf]))
    # u'' = 10^6 u grows as e^(1000 t): it overflows near t = 0.7 s, inside solve_ivp
    growing = SecondOrderSystem(np.eye(2), -1e6 * np.eye(2), u0=np.array([1.0, 0.0]))
    with pytest.raises(FloatingPointError, match=r"solve_ivp \(DOP853\): .* not finite"), \
            np.errstate(over="ignore", invalid="ignore"):
        integrate_adaptive(growing, np.linspace(0.0, 1.0, 11))
