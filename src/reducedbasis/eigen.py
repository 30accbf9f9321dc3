"""The lowest modes of ``K phi = lambda M phi``: dense for small models, shift-invert for large sparse ones.

A dense generalised eigensolver costs ``O(n^3)`` and ``n^2`` memory: fine up
to a few thousand DOF, out of reach for a finite-element model of ``10^5``.
Above :data:`DENSE_EIGEN_MAX_N` DOF a sparse model is solved by ARPACK
(``scipy.sparse.linalg.eigsh``) in shift-invert mode about a small negative
shift, so that ``K - sigma M`` is definite even when ``K`` is singular (a free
structure's rigid-body modes); the cost is one sparse factorisation and a
few solves per wanted mode.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import flops
from .linalg import FIXED_ORDER_MIN_N, as_dense, factorize, symmetric_order
from .tolerances import SHIFT_RTOL

__all__ = ["DENSE_EIGEN_MAX_N", "SHIFT_RTOL", "ARPACK_SEED", "arpack_start", "lowest_modes", "uses_shift_invert"]

#: Largest model solved by the dense eigensolver (DOF); sparse models above it use ``eigsh``.
DENSE_EIGEN_MAX_N = 2000
#: The seed of ``eigsh``'s start vector (:func:`arpack_start`), the same at every call. Without a
#: start vector scipy draws one from fresh entropy, and the eigenvectors differ from run to run in
#: their last digits (a reduced run of the space crane at n = 10 503: its LAB forces by 2e-9 of their peak).
ARPACK_SEED = 0


def arpack_start(n: int) -> np.ndarray:
    """``eigsh``'s start vector ``v0`` for ``n`` unknowns: uniform in [-1, 1], from :data:`ARPACK_SEED`."""
    return np.random.default_rng(ARPACK_SEED).uniform(-1.0, 1.0, int(n))


def uses_shift_invert(stiffness, mass) -> bool:
    """Whether :func:`lowest_modes` solves this pencil by ``eigsh`` (sparse and above the dense limit)."""
    return sp.issparse(stiffness) and sp.issparse(mass) and mass.shape[0] > DENSE_EIGEN_MAX_N


def lowest_modes(stiffness, mass, count: int, vectors: bool = True, work: list | None = None):
    """The ``count`` lowest eigenpairs of ``K phi = lambda M phi``, ascending.

    Parameters
    ----------
    stiffness, mass : ndarray or scipy.sparse matrix, shape (n, n)
        ``K`` (N/m, symmetric; symmetrised here) and ``M`` (kg, symmetric
        positive definite).
    count : int
        Number of modes, ``1 <= count <= n`` (``count < n`` for the sparse path).
    vectors : bool
        Whether to return the mode shapes too.
    work : list, optional
        Gets the flops appended: ``flops.symmetric_eig(n)`` for the dense
        solver; for ``eigsh``, the factorisation of ``K - sigma M`` and every
        solve and product with ``M`` ARPACK asked for (counted as it runs).

    Returns
    -------
    values : ndarray, shape (count,)
        ``lambda = omega^2`` (rad^2/s^2), ascending.
    modes : ndarray, shape (n, count)
        M-orthonormal mode shapes (only if ``vectors``).

    Examples
    --------
    >>> import numpy as np
    >>> lowest_modes(np.diag([4.0, 1.0, 9.0]), np.eye(3), 2, vectors=False).tolist()
    [1.0, 4.0]
    """
    n = mass.shape[0]
    count = int(count)
    if not 1 <= count <= n:
        raise ValueError(f"count must be an integer with 1 <= count <= n = {n}, got {count}")
    if not uses_shift_invert(stiffness, mass):
        dense = as_dense(stiffness)
        result = la.eigh(0.5 * (dense + dense.T), as_dense(mass), subset_by_index=[0, count - 1],
                         eigvals_only=not vectors)
        if work is not None:
            work.append(flops.symmetric_eig(n))
        return result
    if count >= n:
        raise ValueError(f"count must be below n = {n} for the shift-invert solver (eigsh), got {count}")
    symmetric = sp.csc_matrix(0.5 * (stiffness + stiffness.T))
    mass = sp.csc_matrix(mass)
    sigma = -SHIFT_RTOL * float(np.max(symmetric.diagonal()) / np.max(mass.diagonal()))
    shifted = symmetric - sigma * mass  # symmetric positive definite: large ones in a bandwidth-reducing order
    factor = factorize(shifted, order=symmetric_order(shifted) if n >= FIXED_ORDER_MIN_N else None)
    counts = {"solves": 0, "products": 0}

    def shifted_solve(x):
        counts["solves"] += 1
        return factor.solve(x)

    def mass_product(x):
        counts["products"] += 1
        return mass @ x

    result = spla.eigsh(spla.LinearOperator(symmetric.shape, matvec=symmetric.__matmul__), k=count,
                        M=spla.LinearOperator(mass.shape, matvec=mass_product), sigma=sigma, which="LM",
                        OPinv=spla.LinearOperator(mass.shape, matvec=shifted_solve),
                        return_eigenvectors=vectors, v0=arpack_start(n))
    if work is not None:
        work.append(factor.factor_flops + counts["solves"] * factor.solve_flops()
                    + counts["products"] * flops.matvec(mass))
    if not vectors:
        return np.sort(result)
    values, modes = result
    order = np.argsort(values)
    return values[order], modes[:, order]
