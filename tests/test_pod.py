"""POD by shape: the method of snapshots against the thin SVD, and when each runs."""

import numpy as np
import pytest
import scipy.linalg as la

from reducedbasis.bases import pod
from reducedbasis.flops import FlopCounter, thin_svd
from reducedbasis.pod import SNAPSHOTS_RATIO, SNAPSHOTS_RTOL, pod_modes
from reducedbasis.systems import SecondOrderSystem


def decaying(n: int, k: int, decay: float, seed: int = 0) -> np.ndarray:
    """An n x k matrix with singular values decay**i and random singular vectors."""
    rng = np.random.default_rng(seed)
    left = la.qr(rng.standard_normal((n, k)), mode="economic")[0]
    right = la.qr(rng.standard_normal((k, k)))[0]
    return (left * decay ** np.arange(k)) @ right.T


def same_up_to_sign(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest entry difference of each column pair, after matching signs."""
    signs = np.sign(np.sum(a * b, axis=0))
    return np.max(np.abs(a * signs - b), axis=0)


@pytest.mark.parametrize("order", ["C", "F"])
def test_the_method_of_snapshots_gives_the_svd_modes(order):
    data = np.asarray(decaying(600, 40, 0.7), order=order)  # sigma_12 / sigma_1 = 0.7^11 ~ 2e-2
    counter = FlopCounter()
    left, singular = pod_modes(data, counter, count=12)
    reference_left, reference_singular, _ = la.svd(data, full_matrices=False)
    assert left.shape == (600, 12) and singular.shape == (12,)
    np.testing.assert_allclose(singular, reference_singular[:12], rtol=1e-12)
    assert np.max(same_up_to_sign(left, reference_left[:, :12])) < 1e-10
    np.testing.assert_allclose(left.T @ left, np.eye(12), atol=1e-13)
    # Charged the Gram matrix, its eigendecomposition and 12 modes: under half the SVD's flops.
    assert 0 < counter["basis"] < thin_svd(600, 40) / 2


def test_modes_below_the_accuracy_of_the_gram_matrix_go_to_the_svd():
    data = decaying(600, 40, 0.1)  # sigma_8 / sigma_1 = 1e-7 < SNAPSHOTS_RTOL
    assert 0.1**7 < SNAPSHOTS_RTOL
    reference_left, reference_singular, _ = la.svd(data, full_matrices=False)
    counter = FlopCounter()
    left, singular = pod_modes(data, counter, count=8)
    np.testing.assert_array_equal(singular, reference_singular[:8])  # the SVD's own numbers
    np.testing.assert_array_equal(left, reference_left[:, :8])
    assert counter["basis"] == thin_svd(600, 40)
    few_left, _ = pod_modes(data, count=5)  # sigma_5 / sigma_1 = 1e-4: the method of snapshots
    assert np.max(same_up_to_sign(few_left, reference_left[:, :5])) < 1e-6


def test_wide_matrices_and_all_modes_take_the_svd():
    for rows in [30, SNAPSHOTS_RATIO * 40 - 1]:
        data = decaying(40, rows, 0.8).T  # rows x 40
        left, singular = pod_modes(data, count=3)
        reference_left, reference_singular, _ = la.svd(data, full_matrices=False)
        np.testing.assert_array_equal(left, reference_left[:, :3])
    left, singular = pod_modes(decaying(600, 40, 0.8))  # no count: every mode, by the SVD
    assert left.shape == (600, 40) and singular.shape == (40,)


@pytest.mark.parametrize("data", [np.zeros((5, 0)), np.zeros(5), np.zeros((0, 3))])
def test_an_empty_or_flat_snapshot_matrix_is_named(data):
    with pytest.raises(ValueError, match="snapshot_matrix must be a 2-D array"):
        pod_modes(data, count=1)


@pytest.mark.parametrize("count", [0, -1, 2.5, True, "3"])
def test_a_bad_count_is_named(count):
    with pytest.raises(ValueError, match="count must be an integer >= 1"):
        pod_modes(np.eye(3), count=count)


def test_the_pod_basis_spans_the_same_space_for_either_algorithm():
    n, k, m = 240, 30, 4
    data = decaying(n, k, 0.6, seed=3)
    system = SecondOrderSystem(np.eye(n), np.eye(n))
    tall = pod(system, m, snapshot_matrix=data).basis  # n >= k: method of snapshots
    reference = la.svd(data, full_matrices=False)[0][:, :m]
    # The same subspace: the projector difference is round-off.
    assert np.max(np.abs(tall @ tall.T - reference @ reference.T)) < 1e-12
    with pytest.raises(ValueError, match="m must be an integer"):
        pod(system, 0, snapshot_matrix=data)
