"""The paper's spring-mass chain (Fig. 3, Eqs. 28-32).

``n`` masses in a chain; spring 1 ties mass 1 to the inertial base, spring
``i`` ties mass ``i - 1`` to mass ``i``. The stiffness, with the signs the
OCR lost restored (``docs/models.md``, "Study 1")::

    k_ii = K_i + K_{i+1}   (i < n),    k_nn = K_n,
    k_{i,i+1} = k_{i+1,i} = -K_{i+1}.

Free vibration from ``u0 = e1``, ``v0 = e3`` (Eq. 29).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..systems import SecondOrderSystem

__all__ = ["spring_mass_matrices", "spring_mass_system"]


def _per_mass(value, n: int, name: str) -> np.ndarray:
    array = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy() if np.ndim(value) == 0 \
        else np.asarray(value, dtype=float)
    if array.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {array.shape}")
    if not np.all(np.isfinite(array)) or np.any(array <= 0):
        raise ValueError(f"{name} must be positive and finite, got {array}")
    return array


def spring_mass_matrices(n: int = 7, mass=1.0, spring=50.0, sparse: bool = False):
    """Mass and stiffness matrices of the chain.

    Parameters
    ----------
    n : int
        Number of masses, >= 1.
    mass : float or array_like, shape (n,)
        Masses ``M_i`` (kg), positive.
    spring : float or array_like, shape (n,)
        Spring stiffnesses ``K_i`` (N/m), positive; ``K_1`` ties mass 1 to
        the base.
    sparse : bool
        Return scipy.sparse CSR matrices (for long chains) instead of arrays.

    Returns
    -------
    M, K : ndarray or scipy.sparse.csr_matrix, shape (n, n)
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n}")
    n = int(n)
    masses = _per_mass(mass, n, "mass")
    springs = _per_mass(spring, n, "spring")
    main = springs + np.append(springs[1:], 0.0)  # k_ii = K_i + K_{i+1}, k_nn = K_n
    off = -springs[1:]  # k_{i,i+1} = -K_{i+1}
    stiffness = sp.diags([off, main, off], [-1, 0, 1], format="csr")
    mass_matrix = sp.diags(masses, format="csr")
    if sparse:
        return mass_matrix, stiffness
    return mass_matrix.toarray(), stiffness.toarray()


def spring_mass_system(n: int = 7, mass=1.0, spring=50.0, u0=None, v0=None,
                       sparse: bool = False) -> SecondOrderSystem:
    """The paper's free-vibration problem, ``u0 = e1``, ``v0 = e3`` by default.

    Examples
    --------
    >>> system = spring_mass_system()
    >>> system.n, float(system.u0[0]), float(system.v0[2])
    (7, 1.0, 1.0)
    """
    M, K = spring_mass_matrices(n, mass, spring, sparse=sparse)
    if u0 is None:
        u0 = np.zeros(n)
        u0[0] = 1.0
    if v0 is None:
        v0 = np.zeros(n)
        v0[min(2, n - 1)] = 1.0
    return SecondOrderSystem(M, K, u0=u0, v0=v0)
