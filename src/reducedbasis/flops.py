"""The floating-point operation model, written down once.

Every operation count the package reports comes from the functions of this
module, so that all methods are charged by the same rules
(``docs/flops.md``):

===============================================  ==================
operation                                        flops
===============================================  ==================
dense matrix-vector product, r x c               2 r c
dense matrix-matrix product, (r x k)(k x c)      2 r k c
dense LU of order n                              (2/3) n^3
dense Cholesky of order n                        (1/3) n^3
solve with dense factors, per right-hand side    2 n^2
symmetric eigendecomposition with vectors        9 n^3
thin QR of an r x c matrix (Householder)         2 r c^2
thin SVD of an r x c matrix, r >= c              4 r c^2 + 22 c^3
matrix exponential of order n (Pade 13)          12 dense products
                                                 + one dense LU
sparse matrix-vector product                     2 nnz
sparse (banded) factorisation, half-bandwidth w  2 n w^2
solve with sparse (banded) factors, per rhs      4 n w
vector operations (axpy, dot, norm), length n    2 n
complex arithmetic (a complex LU, solve, ...)    4 x the real count
adaptive ODE step                                its right-hand-side
                                                 evaluations
===============================================  ==================

It is a rough model applied the same way to every method; the point is the
comparison, not the absolute number.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

__all__ = [
    "FlopCounter",
    "dense_matvec",
    "dense_matmat",
    "dense_lu",
    "dense_cholesky",
    "dense_solve",
    "symmetric_eig",
    "thin_qr",
    "thin_svd",
    "matrix_exponential",
    "sparse_matvec",
    "banded_factor",
    "banded_solve",
    "vector_op",
    "complex_op",
    "matvec",
    "half_bandwidth",
]


def dense_matvec(rows: int, cols: int) -> float:
    """Flops of a dense ``rows x cols`` matrix times a vector."""
    return 2.0 * rows * cols


def dense_matmat(rows: int, inner: int, cols: int) -> float:
    """Flops of a dense ``(rows x inner) @ (inner x cols)`` product."""
    return 2.0 * rows * inner * cols


def dense_lu(n: int) -> float:
    """Flops of a dense LU factorisation of order ``n``."""
    return 2.0 / 3.0 * n**3


def dense_cholesky(n: int) -> float:
    """Flops of a dense Cholesky factorisation of order ``n``."""
    return 1.0 / 3.0 * n**3


def dense_solve(n: int, nrhs: int = 1) -> float:
    """Flops of a solve with dense factors of order ``n``, ``nrhs`` right-hand sides."""
    return 2.0 * n**2 * nrhs


def symmetric_eig(n: int) -> float:
    """Flops of a symmetric (generalised) eigendecomposition with vectors."""
    return 9.0 * n**3


def symmetric_eig_largest(n: int, count: int) -> float:
    """Flops of the ``count`` extreme eigenpairs of a symmetric matrix (tridiagonal reduction, back-transformation)."""
    return 4.0 / 3.0 * n**3 + 2.0 * n**2 * count


def thin_qr(rows: int, cols: int) -> float:
    """Flops of a thin Householder QR of a ``rows x cols`` matrix."""
    return 2.0 * rows * cols**2


def thin_svd(rows: int, cols: int) -> float:
    """Flops of a thin SVD of a ``rows x cols`` matrix (Golub & Van Loan, R-SVD)."""
    big, small = max(rows, cols), min(rows, cols)
    return 4.0 * big * small**2 + 22.0 * small**3


def matrix_exponential(n: int) -> float:
    """Flops of ``expm`` of order ``n`` (scaling and squaring, Pade degree 13)."""
    return 12.0 * dense_matmat(n, n, n) + dense_lu(n)


def sparse_matvec(nnz: int) -> float:
    """Flops of a sparse matrix-vector product with ``nnz`` stored entries."""
    return 2.0 * nnz


def banded_factor(n: int, half_band: int) -> float:
    """Flops of a sparse factorisation modelled as banded, half-bandwidth ``half_band``."""
    return 2.0 * n * half_band**2


def banded_solve(n: int, half_band: int, nrhs: int = 1) -> float:
    """Flops of a solve with banded factors, per right-hand side."""
    return 4.0 * n * half_band * nrhs


def vector_op(n: int, count: int = 1) -> float:
    """Flops of ``count`` vector operations (axpy, dot, norm) of length ``n``."""
    return 2.0 * n * count


def complex_op(real_flops: float) -> float:
    """Flops of an operation in complex arithmetic whose real version costs ``real_flops``."""
    return 4.0 * real_flops


def matvec(matrix, nvec: int = 1) -> float:
    """Flops of ``matrix @ x`` for ``nvec`` vectors, dense or sparse."""
    if sp.issparse(matrix):
        return sparse_matvec(matrix.nnz) * nvec
    rows, cols = np.shape(matrix)
    return dense_matvec(rows, cols) * nvec


def half_bandwidth(matrix) -> int:
    """Half-bandwidth ``max |i - j|`` over the stored non-zeros (at least 1)."""
    if sp.issparse(matrix):
        coo = matrix.tocoo()
        rows, cols = coo.row, coo.col
    else:
        rows, cols = np.nonzero(np.asarray(matrix))
    if rows.size == 0:
        return 1
    return max(1, int(np.max(np.abs(rows.astype(np.int64) - cols))))


@dataclass
class FlopCounter:
    """Accumulates flops by category (``"basis"``, ``"solve"``, ``"full"``, ...).

    Examples
    --------
    >>> counter = FlopCounter()
    >>> counter.add("basis", dense_matvec(3, 3))
    >>> counter["basis"]
    18.0
    """

    totals: dict[str, float] = field(default_factory=dict)

    def add(self, category: str, flops: float) -> None:
        """Add ``flops`` to ``category``."""
        self.totals[category] = self.totals.get(category, 0.0) + float(flops)

    def __getitem__(self, category: str) -> float:
        return self.totals.get(category, 0.0)

    def merge(self, other: "FlopCounter") -> None:
        """Add every category of ``other`` to this counter."""
        for category, flops in other.totals.items():
            self.add(category, flops)
