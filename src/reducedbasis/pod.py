"""Proper orthogonal decomposition of a snapshot matrix: its left singular vectors.

The one POD of the package: :func:`reducedbasis.bases.pod` selects its
basis from these, and a global reduced model may take the leading columns
directly.

The algorithm follows the shape of the ``n x k`` snapshot matrix ``X``:

* **thin SVD** (LAPACK ``gesdd``) in general: about ``4 n k^2 + 22 k^3`` flops;
* **method of snapshots** when ``n >= SNAPSHOTS_RATIO * k`` and only the
  leading ``count`` modes are asked for: the Gram matrix ``G = X^T X``
  (BLAS ``syrk``, ``n k^2``), its ``count`` largest eigenpairs
  ``G w_i = sigma_i^2 w_i`` (LAPACK ``syevr`` through ``scipy.linalg.eigh``,
  ``4/3 k^3 + 2 k^2 count``), then ``U_i = X w_i / sigma_i`` for the ``count`` modes only
  (``2 n k count``), orthonormalised once more by a Cholesky factor of
  ``U^T U`` (``2 n count^2``) where ``U^T U`` differs from ``I`` by more than
  ``ORTHONORMALITY_TOL``.

Forming ``G`` squares the condition number: a mode's singular value and
direction lose about ``eps (sigma_1 / sigma_i)^2`` relative accuracy. So the
method of snapshots is used only when every asked-for mode has
``sigma_i >= SNAPSHOTS_RTOL * sigma_1`` (then the loss is below ~2e-4 of a
direction, at 1e-6, and nothing for the usual few dominant modes); otherwise
the thin SVD runs. Either way the caller gets the same modes to that
accuracy, and the selector of :mod:`reducedbasis.selector` applies the same
rank rule to them.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
from scipy.linalg import blas

from . import flops
from .flops import FlopCounter
from .tolerances import ORTHONORMALITY_TOL, SNAPSHOTS_RTOL

__all__ = ["pod_modes", "SNAPSHOTS_RATIO", "SNAPSHOTS_RTOL"]

#: The method of snapshots runs for ``n >= SNAPSHOTS_RATIO * k``: at ``n = k`` its ``k^3 (1 + 4/3) + 4 k^2 count``
#: flops are a tenth of the SVD's ``26 k^3`` for ``count << k``, and the share falls as ``n`` grows.
SNAPSHOTS_RATIO = 1


def pod_modes(snapshot_matrix: np.ndarray, counter: FlopCounter | None = None,
              category: str = "basis", count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Left singular vectors and singular values of a snapshot matrix (not centred).

    Parameters
    ----------
    snapshot_matrix : ndarray, shape (n, k)
        Snapshots as columns (m).
    counter : FlopCounter, optional
        Charged the decomposition under ``category``.
    category : str
        The counter's category.
    count : int, optional
        Only the leading ``count`` modes (``1 <= count``; at most ``min(n, k)``
        are returned). With it, a matrix with ``n >= k`` is decomposed by the
        method of snapshots (module docstring); without it, every mode by the thin SVD.

    Returns
    -------
    left : ndarray, shape (n, r)
        Orthonormal columns; ``r = min(n, k)``, or ``min(count, n, k)``.
    singular : ndarray, shape (r,)
        Descending.

    Raises
    ------
    ValueError
        If ``snapshot_matrix`` is not a non-empty 2-D array, or ``count`` not an integer >= 1.

    Examples
    --------
    >>> import numpy as np
    >>> left, singular = pod_modes(np.diag([3.0, 1.0, 2.0]))
    >>> singular.tolist()
    [3.0, 2.0, 1.0]
    >>> tall = np.vander(np.linspace(0.0, 1.0, 400), 5)  # 400 x 5: the method of snapshots
    >>> left, singular = pod_modes(tall, count=2)
    >>> left.shape, bool(np.allclose(singular, np.linalg.svd(tall, compute_uv=False)[:2], rtol=1e-12))
    ((400, 2), True)
    """
    data = np.asarray(snapshot_matrix, dtype=float)
    if data.ndim != 2 or min(data.shape) < 1:
        raise ValueError(f"snapshot_matrix must be a 2-D array with at least one row and column, got shape "
                         f"{data.shape}")
    if count is not None and (isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1):
        raise ValueError(f"count must be an integer >= 1, got {count!r}")
    n, k = data.shape
    if count is not None and n >= SNAPSHOTS_RATIO * k:
        modes = _method_of_snapshots(data, min(int(count), k))
        if modes is not None:
            left, singular, work = modes
            if counter is not None:
                counter.add(category, work)
            return left, singular
    left, singular, _ = la.svd(data, full_matrices=False)
    if counter is not None:
        counter.add(category, flops.thin_svd(n, k))
    if count is not None:
        left, singular = left[:, :count], singular[:count]
    return left, singular


def _method_of_snapshots(data: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The leading ``count`` modes from the Gram matrix and their flops, or None if one is below ``SNAPSHOTS_RTOL``."""
    # syrk writes the upper triangle of G = X^T X; X's memory order decides the transpose flag.
    if data.flags.f_contiguous:
        gram = blas.dsyrk(1.0, data, trans=1)
    else:
        gram = blas.dsyrk(1.0, np.ascontiguousarray(data).T, trans=0)
    k = gram.shape[0]
    eigenvalues, vectors = la.eigh(gram, lower=False, subset_by_index=[k - count, k - 1])  # the largest only
    eigenvalues, vectors = eigenvalues[::-1], vectors[:, ::-1]
    largest = eigenvalues[0]
    if not largest > 0 or eigenvalues[-1] < (SNAPSHOTS_RTOL**2) * largest:
        return None
    singular = np.sqrt(eigenvalues)
    left = data @ (vectors / singular)
    n = data.shape[0]
    work = n * k * (k + 1) + flops.symmetric_eig_largest(k, count) + flops.dense_matmat(n, k, count)
    # The columns are orthonormal to eps (sigma_1 / sigma_i)^2: where that shows, one Cholesky
    # re-orthonormalisation brings them to round-off.
    gram_left = left.T @ left
    work += flops.dense_matmat(count, n, count)
    if np.max(np.abs(gram_left - np.eye(count))) > ORTHONORMALITY_TOL:
        factor = la.cholesky(gram_left, lower=False)
        left = la.solve_triangular(factor, left.T, trans="T", lower=False).T
        work += flops.dense_cholesky(count) + flops.dense_matmat(n, count, count)
    return left, singular, work
