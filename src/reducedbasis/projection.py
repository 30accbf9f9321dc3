"""Galerkin projection of ``M u'' + C u' + K(t) u = p(t)`` onto ``u ~ X c``.

Two forms (``docs/methods.md``, "Galerkin projection"), both for a basis ``X`` that is
orthonormalised first (the result depends only on ``span(X)``, and an
orthonormal basis avoids the raw ``(X^T X)^{-1}`` of nearly collinear
snapshots):

- ``"standard"`` (Eq. 5): ``(Q^T M Q) c'' + (Q^T C Q) c' + (Q^T K Q) c = Q^T p``;
- ``"mass_normalized"`` (Eq. 24), the projection of
  ``u'' + M^{-1} C u' + M^{-1} K u = M^{-1} p``:
  ``c'' + Q^T M^{-1} C Q c' + Q^T M^{-1} K Q c = Q^T M^{-1} p``.

Without damping the ``C`` terms are absent (the paper's equations).

Initial conditions (Eqs. 6, 25) are the Euclidean projection
``c0 = Q^T u0``, ``c0' = Q^T v0`` for every basis.

:func:`project` is the one entry point, for a
:class:`~reducedbasis.systems.SecondOrderSystem` (both forms) and for an
:class:`~reducedbasis.affine.AffineSystem` (standard form). It reads a system
through its interface -- ``mass``, ``affine_stiffness`` and ``affine_load``
(the terms of :mod:`reducedbasis.affine_terms`, projected once, offline, into
terms again), ``forms`` and ``with_operators`` (a reduced system of the same
kind) -- with no branch on its type.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from . import flops
from .choices import FORMS
from .flops import FlopCounter
from .interface import StructuralSystem
from .linalg import as_precision, symmetry_defect
from .systems import SecondOrderSystem, as_vector
from .tolerances import GROWTH_TOL, SYMMETRY_TOL

__all__ = ["GROWTH_TOL", "ReducedModel", "has_growing_modes", "project", "orthonormalize"]


def orthonormalize(basis, counter: FlopCounter | None = None) -> np.ndarray:
    """Euclidean-orthonormal basis of ``span(basis)`` (thin QR).

    Raises
    ------
    ValueError
        If ``basis`` is not a finite 2-D array of full column rank.
    """
    basis = np.asarray(basis, dtype=float)
    if basis.ndim != 2 or basis.shape[1] == 0 or basis.shape[1] > basis.shape[0]:
        raise ValueError(f"basis must be an (n, m) array with 1 <= m <= n, got shape {basis.shape}")
    if not np.all(np.isfinite(basis)):
        raise ValueError("basis must be finite")
    q, r = la.qr(basis, mode="economic")
    diagonal = np.abs(np.diag(r))
    if diagonal.min() <= 1e-13 * diagonal.max():
        raise ValueError("basis must have full column rank")
    if counter is not None:
        counter.add("solve", flops.thin_qr(*basis.shape))
    return q


@dataclass(frozen=True)
class ReducedModel:
    """A projected system and the basis it lives in.

    Attributes
    ----------
    system : SecondOrderSystem or AffineSystem
        The reduced ``m``-dimensional system, initial state projected; of
        the kind of the unreduced system (its ``with_operators``: a projected
        ``AffineSystem`` is a dense ``AffineSystem``).
    basis : ndarray, shape (n, m)
        Euclidean-orthonormal basis ``Q`` (dimensionless); ``u ~ Q c``.
    form : str
        ``"standard"`` or ``"mass_normalized"``.
    growing_modes : bool
        Whether the reduced pencil ``(K_r(t0), M_r)`` at the start time has a
        complex or negative eigenvalue, i.e. a mode that grows instead of
        oscillating. The standard form of a symmetric ``K`` never has one;
        the mass-normalised form (Eq. 24, ``K_r = Q^T M^{-1} K Q``, not
        symmetric) can. Checked at ``t0`` only (for a time-varying ``K`` the
        pencil moves within the window); a diagnostic, not charged to any
        counter. For a damped system: whether ``M_r c'' + C_r c' + K_r c = 0``
        has a growing solution (:func:`has_growing_modes`).
    """

    system: StructuralSystem
    basis: np.ndarray
    form: str
    growing_modes: bool = False

    def reconstruct(self, coordinates: np.ndarray) -> np.ndarray:
        """``Q c`` for one or many (columns) reduced vectors."""
        return self.basis @ coordinates


def project(system: StructuralSystem, basis, form: str = "standard", u0=None,
            v0=None, t0: float | None = None, counter: FlopCounter | None = None) -> ReducedModel:
    """Project ``system`` onto ``span(basis)``.

    Parameters
    ----------
    system : SecondOrderSystem or AffineSystem
        The unreduced system.
    basis : array_like, shape (n, m)
        Any basis of the subspace (dimensionless); orthonormalised here
        (unless it already is, to 1e-12), the QR charged to ``counter``.
    form : {"standard", "mass_normalized"}
        One of ``system.forms`` (``"standard"`` only for an ``AffineSystem``).
    u0, v0 : array_like, shape (n,), optional
        State to transfer (m, m/s; default: the system's), at ``t0`` (s;
        default: ``system.t0``).
    counter : FlopCounter, optional
        Charged under ``"solve"`` for the projection, and for every later
        evaluation of a reduced stiffness or load that is not affine
        (affine terms report those costs through their flop attributes).

    Returns
    -------
    ReducedModel
        ``system`` is of the unreduced system's kind; affine terms are
        projected into affine terms -- ``Q_l^T K_c Q``, ``Q_l^T A``,
        ``Q^T B``, the same ``k``, ``Q_l^T P`` and the same scalar functions
        of time (float64; cost ``O(nnz m + n m^2)``).

    Raises
    ------
    ValueError
        Naming the argument: an unknown ``form`` (or ``"mass_normalized"``
        for an ``AffineSystem``), a ``system`` of another type, a ``basis``
        of the wrong shape, not finite or rank deficient, a state of the
        wrong shape.

    Examples
    --------
    >>> import numpy as np
    >>> from reducedbasis.models.spring_mass import spring_mass_system
    >>> full = spring_mass_system()
    >>> reduced = project(full, np.eye(7)[:, :2])
    >>> reduced.system.n
    2
    """
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}, got {form!r}")
    forms = getattr(system, "forms", None)
    if forms is None or not callable(getattr(system, "with_operators", None)):
        raise ValueError(
            f"system must be a SecondOrderSystem or an AffineSystem, got {type(system).__name__}"
        )
    if form not in forms:
        raise ValueError(f"form must be one of {forms} for this {type(system).__name__}, got form={form!r}")
    basis = np.asarray(basis, dtype=float)
    if basis.ndim != 2 or basis.shape[0] != system.n or not 1 <= basis.shape[1] <= system.n:
        raise ValueError(
            f"basis must have {system.n} rows and 1 <= m <= {system.n} columns, got shape {basis.shape}"
        )
    q = basis if _is_orthonormal(basis) else orthonormalize(basis, counter)
    n, m = q.shape
    u0 = as_vector(system.u0 if u0 is None else u0, system.n, "u0")
    v0 = as_vector(system.v0 if v0 is None else v0, system.n, "v0")
    t0 = system.t0 if t0 is None else float(t0)

    def charge(amount: float) -> None:
        if counter is not None:
            counter.add("solve", amount)

    if form == "standard":
        left = q  # the reduced equations are Q^T (M u'' + K u - p)
        reduced_mass = q.T @ (as_precision(system.mass) @ q)
        charge(flops.matvec(system.mass, m) + flops.dense_matmat(m, n, m))
    else:
        left = system.mass_factor.solve(q)  # (M^{-1} Q): reduced equations Q^T M^{-1}(...)
        reduced_mass = q.T @ q
        charge(system.mass_factor.solve_flops(m) + flops.dense_matmat(m, n, m))
    reduced_mass = 0.5 * (reduced_mass + reduced_mass.T)
    damping = _project_damping(system, q, left, form, charge)
    if system.affine_stiffness is not None:
        return _project_terms(system, q, left, reduced_mass, form, u0, v0, t0, charge, damping)
    return _project_assembled(system, q, left, reduced_mass, form, u0, v0, t0, charge, damping)


def _project_assembled(system: SecondOrderSystem, q: np.ndarray, left: np.ndarray, reduced_mass: np.ndarray,
                       form: str, u0: np.ndarray, v0: np.ndarray, t0: float, charge, damping) -> ReducedModel:
    """:func:`project` of a system whose ``K(t)`` is assembled: ``Q_l^T K(t) Q`` and ``Q_l^T p(t)`` at each call."""
    n, m = q.shape
    stiffness_start = system.stiffness_at(t0)
    stiffness_cost = flops.matvec(stiffness_start, m) + flops.dense_matmat(m, n, m)

    def reduced_stiffness_at(t):
        charge(stiffness_cost)
        return left.T @ (system.stiffness_at(t) @ q)

    def reduced_load_at(t):
        charge(flops.dense_matvec(m, n))
        return left.T @ system.load_at(t)

    symmetric = symmetry_defect(stiffness_start) <= SYMMETRY_TOL
    if system.time_invariant:
        stiffness = reduced_stiffness_at(t0)
        if form == "standard" and symmetric:  # remove round-off only; a non-symmetric K is kept: Q^T K Q
            stiffness = 0.5 * (stiffness + stiffness.T)
    else:
        stiffness = reduced_stiffness_at
    if system.load_free:
        load = None
    elif system.load_constant:
        load = reduced_load_at(t0)
    else:
        load = reduced_load_at
    c0, c_dot0 = q.T @ u0, q.T @ v0
    charge(2 * flops.dense_matvec(m, n))
    reduced = system.with_operators(reduced_mass, stiffness, load, u0=c0, v0=c_dot0, t0=t0, damping=damping)
    growing = False
    if form == "mass_normalized" or not symmetric:
        reduced_start = stiffness if system.time_invariant else left.T @ (stiffness_start @ q)
        growing = has_growing_modes(reduced_start, reduced_mass, damping)
    return ReducedModel(reduced, q, form, growing)


def _project_damping(system: SecondOrderSystem, q: np.ndarray, left: np.ndarray, form: str,
                     charge) -> np.ndarray | None:
    """``left^T C Q`` (``Q^T C Q`` or ``Q^T M^{-1} C Q``), once; ``None`` for an undamped system."""
    if not system.damped:
        return None
    n, m = q.shape
    damping = left.T @ (system.damping @ q)
    charge(flops.matvec(system.damping, m) + flops.dense_matmat(m, n, m))
    if form == "standard" and symmetry_defect(system.damping) <= SYMMETRY_TOL:
        damping = 0.5 * (damping + damping.T)  # round-off only
    return damping


def _project_terms(system: SecondOrderSystem, q: np.ndarray, left: np.ndarray, reduced_mass: np.ndarray,
                   form: str, u0: np.ndarray, v0: np.ndarray, t0: float, charge,
                   damping: np.ndarray | None = None) -> ReducedModel:
    """The projection of a system with affine stiffness: affine terms, projected once.

    ``left^T K(t) Q`` keeps the rank-one structure (``left = Q`` in the
    standard form, ``M^{-1} Q`` in the mass-normalised one), so every later
    evaluation costs ``O(m^2 + m J d)`` and no ``n``-sized work.
    """
    n, m = q.shape
    stiffness, cost = system.affine_stiffness.project(left, q)
    charge(cost)
    if system.affine_load is not None:
        load, cost = system.affine_load.project(left)
        charge(cost)
    elif system.load_free:
        load = None
    elif system.load_constant:
        load = left.T @ system.load_at(t0)
        charge(flops.dense_matvec(m, n))
    else:
        def load(t):
            charge(flops.dense_matvec(m, n))
            return left.T @ system.load_at(t)
    c0, c_dot0 = q.T @ u0, q.T @ v0
    charge(2 * flops.dense_matvec(m, n))
    reduced = system.with_operators(reduced_mass, stiffness, load, u0=c0, v0=c_dot0, t0=t0, damping=damping)
    growing = not stiffness.symmetric and has_growing_modes(stiffness(t0), reduced_mass, damping)
    return ReducedModel(reduced, q, form, growing)


def has_growing_modes(stiffness: np.ndarray, mass: np.ndarray, damping: np.ndarray | None = None) -> bool:
    """Whether ``M u'' + C u' + K u = 0`` has a solution that grows in time.

    Undamped (``damping`` None): whether ``K x = lambda M x`` has a complex
    or a negative eigenvalue. A mode with ``lambda = omega^2 > 0``
    oscillates; any other ``lambda`` gives a solution that grows. Damped:
    whether an eigenvalue ``s`` of the first-order matrix
    ``[[0, I], [-M^{-1} K, -M^{-1} C]]`` has a positive real part. Parts
    below :data:`GROWTH_TOL` times the largest ``|lambda|`` (``|s|``) are
    round-off.

    Examples
    --------
    >>> import numpy as np
    >>> rotation = np.array([[1.0, 2.0], [-2.0, 1.0]])  # eigenvalues 1 +- 2i
    >>> has_growing_modes(np.diag([1.0, 4.0]), np.eye(2)), has_growing_modes(rotation, np.eye(2))
    (False, True)
    >>> has_growing_modes(np.diag([1.0, 4.0]), np.eye(2), damping=-0.1 * np.eye(2))  # negative damping
    True
    """
    stiffness = np.asarray(stiffness, dtype=float)
    mass = np.asarray(mass, dtype=float)
    if damping is not None:
        n = mass.shape[0]
        coupling = -la.solve(mass, np.hstack([stiffness, np.asarray(damping, dtype=float)]))
        first_order = np.block([[np.zeros((n, n)), np.eye(n)], [coupling]])
        rates = la.eigvals(first_order)
        if not np.all(np.isfinite(rates)):
            return True
        size = float(np.max(np.abs(rates))) if rates.size else 0.0
        return bool(np.any(rates.real > GROWTH_TOL * size))
    eigenvalues = la.eigvals(stiffness, mass)
    size = float(np.max(np.abs(eigenvalues))) if eigenvalues.size else 0.0
    if not np.all(np.isfinite(eigenvalues)):
        return True
    limit = GROWTH_TOL * size
    return bool(np.any(np.abs(eigenvalues.imag) > limit) or np.any(eigenvalues.real < -limit))


def _is_orthonormal(basis: np.ndarray) -> bool:
    gram = basis.T @ basis
    return bool(np.max(np.abs(gram - np.eye(basis.shape[1]))) <= 1e-12)
