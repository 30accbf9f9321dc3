"""Proper orthogonal decomposition of a snapshot matrix: its left singular vectors.

The one POD of the package: :func:`reducedbasis.bases.pod` selects its
basis from these, and a global reduced model may take the leading columns
directly.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from . import flops
from .flops import FlopCounter

__all__ = ["pod_modes"]


def pod_modes(snapshot_matrix: np.ndarray, counter: FlopCounter | None = None,
              category: str = "basis") -> tuple[np.ndarray, np.ndarray]:
    """Left singular vectors and singular values of a snapshot matrix (not centred).

    Parameters
    ----------
    snapshot_matrix : ndarray, shape (n, k)
        Snapshots as columns (m).
    counter : FlopCounter, optional
        Charged the thin SVD under ``category``.

    Returns
    -------
    left : ndarray, shape (n, min(n, k))
    singular : ndarray, shape (min(n, k),)
        Descending.

    Examples
    --------
    >>> import numpy as np
    >>> left, singular = pod_modes(np.diag([3.0, 1.0, 2.0]))
    >>> singular.tolist()
    [3.0, 2.0, 1.0]
    """
    data = np.asarray(snapshot_matrix, dtype=float)
    left, singular, _ = la.svd(data, full_matrices=False)
    if counter is not None:
        counter.add(category, flops.thin_svd(*data.shape))
    return left, singular
