"""Stiffness and load whose time dependence is a few scalar functions.

A :class:`~reducedbasis.systems.SecondOrderSystem` may be given, in place of
the callables ``t -> K(t)`` and ``t -> p(t)``, the affine terms

    K(t) = K_c + sum_j k_j (A_j g_j(t)) (B_j g_j(t))^T,     p(t) = P phi(t),

``K_c`` a constant matrix, ``A_j``, ``B_j`` fixed ``n x d`` blocks (``B = A``
for a symmetric stiffness; for a truss, ``A_j = B_j = R_j`` the incidence of
bar ``j`` and ``g_j`` its unit direction, ``d = 2``), ``k_j`` weights (N/m) and
``P`` a fixed ``n x L`` matrix. Where many bars turn together, the stiffness
may also hold matrix terms ``sum_i theta_i(t) K_i``
(:class:`~reducedbasis.affine_matrices.MatrixTerms`): fixed sparse ``K_i``
whose projections are again formed once. Everything that changes in time is
the ``J d + I + L`` numbers ``g(t)``, ``theta(t)``, ``phi(t)``; so

* ``K(t) u`` costs one product with ``K_c`` and ``O(|A| J d)`` on the few
  *active* rows (those where ``A`` or ``B`` is non-zero), without assembling
  ``K(t)`` (:meth:`AffineStiffness.apply`);
* a Galerkin projection ``W^T K(t) V`` is again affine, with ``W^T K_c V``,
  ``W^T A`` and ``V^T B``, computed once (:meth:`AffineStiffness.project`):
  each reduced evaluation then costs ``O(m^2 + m J d)``, independent of ``n``;
* the time derivatives are those of the scalar functions:
  ``K^(i)(t) = sum_j k_j A_j S_j^(i)(t) B_j^T`` with ``S_j = g_j g_j^T``, and
  ``p^(i)(t) = P phi^(i)(t)``, from their Taylor series when the model gives
  them (``outer_series``, ``weight_series``).

These two classes are the package's one representation of an affine
``K(t)`` and ``p(t)``: a :class:`~reducedbasis.systems.SecondOrderSystem`
holds them when given them, and :class:`~reducedbasis.affine.AffineSystem`
(one factorisation for a whole fixed-step run, extended precision) is built
from them; both expose them as ``affine_stiffness`` and ``affine_load``.
"""

from __future__ import annotations

from collections.abc import Callable
from math import factorial

import numpy as np
import scipy.sparse as sp

from . import flops
from .affine_matrices import MatrixTerms, as_matrix_terms
from .linalg import symmetry_defect
from .models.series import derivatives
from .tolerances import SYMMETRY_TOL

__all__ = ["AffineStiffness", "AffineLoad", "AffineAcceleration", "rank_one_apply", "active_pattern",
           "block_index"]


def _at_times(many: Callable | None, single: Callable, times, shape: tuple[int, ...], name: str) -> np.ndarray:
    """A model's scalar function at every time of ``times``: ``many(times)``, or ``single(t)`` time by time.

    Raises ``ValueError`` (naming ``name``) unless the result has shape ``(T, *shape)``.
    """
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        return np.empty((0, *shape))
    if many is not None:
        values = np.asarray(many(times), dtype=float)
    else:
        values = np.array([np.asarray(single(float(t)), dtype=float) for t in times])
    if values.shape != (times.size, *shape):
        raise ValueError(f"{name} at {times.size} times returned shape {values.shape}; "
                         f"expected {(times.size, *shape)}")
    return values


def _dense(matrix, dtype=np.float64) -> np.ndarray:
    return np.asarray(matrix.toarray() if sp.issparse(matrix) else matrix, dtype=dtype)


class AffineStiffness:
    """``K(t) = K_c + sum_j k_j (A_j g_j(t)) (B_j g_j(t))^T [+ sum_i theta_i(t) K_i]`` (N/m).

    Parameters
    ----------
    constant : ndarray or sparse matrix, shape (n, n)
        ``K_c`` (N/m).
    vectors : ndarray or sparse matrix, shape (n, J d)
        ``A`` (dimensionless); columns ``j d ... j d + d - 1`` are ``A_j``.
    weights : array_like, shape (J,)
        ``k_j`` (N/m), finite.
    directions : callable
        ``t -> g(t)``, shape (J, d) (dimensionless).
    right_vectors : ndarray or sparse matrix, shape (n, J d), optional
        ``B``; ``A`` by default (a symmetric ``K``).
    outer_series : callable, optional
        ``(t, order) -> S``, shape (order + 1, J, d, d): the normalised
        Taylor coefficients of ``g_j g_j^T`` about ``t``
        (:mod:`reducedbasis.models.series`); needed for :meth:`derivative`.
    directions_flops : float
        Flops of one evaluation of ``directions``.
    directions_many : callable, optional
        ``times -> g``, shape (T, J, d): ``directions`` at many times in one
        call (what :meth:`directions_for` uses; without it, one call per time).
    dtype : numpy dtype
        Precision of every array and of ``g(t)``: ``np.float64`` (default) or
        ``np.longdouble`` (extended precision, for
        :class:`~reducedbasis.affine.AffineSystem`); projections and
        derivatives are float64.
    matrix_terms : MatrixTerms, optional
        ``sum_i theta_i(t) K_i``, of order ``n`` and stored as ``K_c``
        (sparse or dense), converted to ``dtype``.

    Attributes
    ----------
    n, n_terms, d : int
    active : ndarray of int
        Rows where ``A`` or ``B`` has a non-zero entry.
    left_active, right_active : ndarray, shape (|A|, J, d)
        ``A_j`` and ``B_j`` on the active rows (the same array when ``B = A``).
    apply_flops : float
        Flops of one :meth:`apply` to a vector (products with the pieces; the
        model's ``directions`` themselves are ``directions_flops``, not included).

    Examples
    --------
    >>> import numpy as np
    >>> k = AffineStiffness(np.diag([1.0, 0.0]), np.eye(2), [2.0],
    ...                     lambda t: np.array([[np.cos(t), np.sin(t)]]))
    >>> k(0.0)
    array([[3., 0.],
           [0., 0.]])
    >>> k.apply(0.0, np.array([1.0, 1.0]))
    array([3., 0.])
    """

    def __init__(self, constant, vectors, weights, directions: Callable, *, right_vectors=None,
                 outer_series: Callable | None = None, directions_flops: float = 0.0,
                 directions_many: Callable | None = None, dtype=np.float64,
                 matrix_terms: MatrixTerms | None = None) -> None:
        self.dtype = np.dtype(dtype)
        self.sparse = sp.issparse(constant)
        if self.sparse:
            self.constant = sp.csr_matrix(constant, dtype=self.dtype)
        else:
            self.constant = _dense(constant, self.dtype)
        n = self.constant.shape[0]
        if self.constant.shape != (n, n):
            raise ValueError(f"constant must be square, got shape {self.constant.shape}")
        self.n = n
        weights = np.asarray(weights, dtype=self.dtype).reshape(-1)
        if not np.all(np.isfinite(weights)):
            raise ValueError(f"weights must be finite, got {weights}")
        self.weights = weights
        left = _dense(vectors, self.dtype)
        right = left if right_vectors is None else _dense(right_vectors, self.dtype)
        for name, array in (("vectors", left), ("right_vectors", right)):
            if array.ndim != 2 or array.shape[0] != n or (weights.size and array.shape[1] % weights.size):
                raise ValueError(f"{name} must have shape ({n}, J d) with J = {weights.size}, "
                                 f"got {array.shape}")
        if right.shape != left.shape:
            raise ValueError(f"right_vectors must have the shape of vectors {left.shape}, got {right.shape}")
        matrix_terms = as_matrix_terms(matrix_terms)
        if matrix_terms is not None:
            if matrix_terms.n != n or matrix_terms.sparse != self.sparse:
                raise ValueError(f"matrix_terms must be {'sparse' if self.sparse else 'dense'} of order {n}, "
                                 f"got {matrix_terms!r}")
            matrix_terms = matrix_terms if matrix_terms.dtype == self.dtype else matrix_terms.astype(self.dtype)
        self.matrix_terms = matrix_terms
        #: B = A, symmetric K_c and K_i: K(t) is symmetric (a projection W = V keeps it so).
        self.symmetric = (right_vectors is None and symmetry_defect(self.constant) <= SYMMETRY_TOL
                          and (matrix_terms is None or matrix_terms.symmetric))
        self.d = left.shape[1] // weights.size if weights.size else 0
        self.active = np.flatnonzero(np.any(left != 0, axis=1) | np.any(right != 0, axis=1))
        j, d = weights.size, self.d
        self.left_active = np.ascontiguousarray(left[self.active].reshape(self.active.size, j, d))
        self.right_active = self.left_active if right_vectors is None else np.ascontiguousarray(
            right[self.active].reshape(self.active.size, j, d))
        self._all_rows = self.active.size == n
        self.directions = directions
        self.directions_many = directions_many
        self.outer_series = outer_series
        self.directions_flops = float(directions_flops)
        self._cache: tuple = (None, None)  # (t, g(t)) of the last time asked
        self._pattern: tuple | None = None
        self._block_pattern: tuple | None = None
        n_a = self.active.size
        self.apply_flops = (flops.matvec(self.constant) + 2 * flops.dense_matvec(n_a, j * d)
                            + flops.vector_op(j * d, 2))
        if matrix_terms is not None:
            self.apply_flops += matrix_terms.apply_flops + flops.vector_op(n)

    # ------------------------------------------------------------- structure
    @property
    def n_terms(self) -> int:
        """Number ``J`` of rank-one terms."""
        return int(self.weights.size)

    def clear_cache(self) -> None:
        """Forget the ``g(t)`` and ``theta(t)`` kept for the last time (the next evaluation is made, and counted)."""
        self._cache = (None, None)
        if self.matrix_terms is not None:
            self.matrix_terms.clear_cache()

    def with_functions(self, directions: Callable | None = None,
                       outer_series: Callable | None = None,
                       directions_many: Callable | None = None,
                       coefficients: Callable | None = None,
                       coefficient_series: Callable | None = None) -> "AffineStiffness":
        """The same matrices with other scalar functions (e.g. counting wrappers)."""
        copy = object.__new__(AffineStiffness)
        copy.__dict__.update(self.__dict__)
        copy.directions = self.directions if directions is None else directions
        copy.outer_series = self.outer_series if outer_series is None else outer_series
        copy.directions_many = self.directions_many if directions_many is None else directions_many
        if self.matrix_terms is not None:
            copy.matrix_terms = self.matrix_terms.with_functions(coefficients, coefficient_series)
        copy._cache = (None, None)
        return copy

    def full_vectors(self) -> tuple[np.ndarray, np.ndarray]:
        """``A`` and ``B`` on every row, each (n, J, d): zero off the active rows."""
        shape = (self.n, self.n_terms, self.d)
        left, right = np.zeros(shape, dtype=self.dtype), np.zeros(shape, dtype=self.dtype)
        left[self.active], right[self.active] = self.left_active, self.right_active
        return left, right

    def astype(self, dtype) -> "AffineStiffness":
        """The same terms with every array in precision ``dtype``, the same functions.

        ``g(t)`` is converted to ``dtype`` when evaluated.
        """
        copy = object.__new__(AffineStiffness)
        copy.__dict__.update(self.__dict__)
        copy.dtype = np.dtype(dtype)
        copy.constant = self.constant.astype(copy.dtype)
        copy.weights = self.weights.astype(copy.dtype)
        copy.left_active = self.left_active.astype(copy.dtype)
        copy.right_active = (copy.left_active if self.right_active is self.left_active
                             else self.right_active.astype(copy.dtype))
        if self.matrix_terms is not None:
            copy.matrix_terms = self.matrix_terms.astype(copy.dtype)
        copy._cache, copy._pattern, copy._block_pattern = (None, None), None, None
        return copy

    # ------------------------------------------------------------ evaluation
    def rank_one_vectors(self, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``A_j g_j`` and ``B_j g_j`` on the active rows, each (|A|, J), for the directions ``g`` (J, d)."""
        left = np.einsum("ajc,jc->aj", self.left_active, g)
        right = left if self.right_active is self.left_active else np.einsum("ajc,jc->aj", self.right_active, g)
        return left, right

    def apply(self, t, u: np.ndarray) -> np.ndarray:
        """``K(t) u`` (N) for ``u`` (m), shape (n,) or (n, k), without assembling ``K(t)``.

        ``K_c u + sum_j k_j (A_j g_j)(g_j . B_j^T u)``: products with the
        fixed ``A``, ``B`` on the active rows and ``O(J d)`` work with ``g(t)``.
        """
        out = self.constant @ u
        if self.n_terms:
            g = self.directions_at(t)
            part = u if self._all_rows else u[self.active]
            out_part = rank_one_apply(self.left_active, self.right_active, self.weights, g, part)
            if self._all_rows:
                out += out_part
            else:
                out[self.active] += out_part
        if self.matrix_terms is not None:
            out += self.matrix_terms.apply(t, u)
        return out

    def directions_at(self, t) -> np.ndarray:
        """``g(t)``, shape (J, d), kept for the last ``t`` asked."""
        cached_t, g = self._cache
        if cached_t is None or cached_t != t:
            g = np.asarray(self.directions(t), dtype=self.dtype)
            if g.shape != (self.n_terms, self.d):
                raise ValueError(f"directions(t) at t = {float(t):.10g} s returned shape {g.shape}; "
                                 f"expected ({self.n_terms}, {self.d})")
            self._cache = (t, g)
        return g

    def directions_for(self, times: np.ndarray) -> np.ndarray:
        """``g`` at every time of ``times`` (s), shape (T, J, d), by ``directions_many`` if the model gives it."""
        return _at_times(self.directions_many, self.directions, times, (self.n_terms, self.d), "directions")

    def __call__(self, t):
        """``K(t)`` (N/m): sparse CSR for a sparse ``K_c``, else a dense array."""
        out = self.matrix_at(self.directions_at(t)) if self.n_terms else self.constant.copy()
        if self.matrix_terms is not None:
            out = out + self.matrix_terms.matrix(self.matrix_terms.coefficients_at(t))
        return out

    def matrix_at(self, g: np.ndarray):
        """``K_c`` plus the rank-one terms (N/m) for the directions ``g`` (J, d), stored as :meth:`__call__`'s.

        The matrix terms are not included (they depend on ``theta``, not on ``g``).
        """
        left, right = self.rank_one_vectors(g)
        return self._matrix((left * self.weights) @ right.T, with_constant=True)

    def _matrix(self, block: np.ndarray, with_constant: bool):
        """``K_c`` (or zero) plus ``block`` on the active rows and columns."""
        if not self.sparse:
            out = np.array(self.constant) if with_constant else np.zeros((self.n, self.n), dtype=self.dtype)
            if self._all_rows:
                out += block
            else:
                out[np.ix_(self.active, self.active)] += block
            return out
        if self._pattern is None:
            self._pattern = active_pattern(self.constant, self.active, self.dtype)
        indices, indptr, data, positions = self._pattern
        values = data.copy() if with_constant else np.zeros_like(data)
        values[positions] += block.ravel()
        return sp.csr_matrix((values, indices.copy(), indptr.copy()), shape=(self.n, self.n))

    def derivative(self, t, order: int):
        """``d^order K / dt^order`` at ``t`` (N/(m s^order)), exact, from ``outer_series``.

        Same storage as :meth:`__call__`; when sparse, only the active block
        is stored (``K_c`` does not vary), so a product with it costs ``O(|A|^2)``.
        """
        if order == 0:
            return self(t)
        out = self._rank_one_derivative(t, order) if self.n_terms else None
        if self.matrix_terms is not None:
            part = self.matrix_terms.derivative(t, order)
            out = part if out is None else out + part
        if out is None:
            return sp.csr_matrix((self.n, self.n)) if self.sparse else np.zeros((self.n, self.n))
        return out

    def active_block(self, t, order: int = 0) -> np.ndarray:
        """The rank-one terms' part of ``d^order K / dt^order`` at ``t`` on the active DOF, dense (|A|, |A|).

        ``K_c`` and the matrix terms are not included; derivatives (``order >= 1``) are exact, from ``outer_series``.
        """
        if order == 0:
            left, right = self.rank_one_vectors(self.directions_at(t))
            return (left * self.weights) @ right.T
        if self.outer_series is None:
            raise ValueError("outer_series is required for derivatives of an affine stiffness")
        coefficient = np.asarray(self.outer_series(t, order), dtype=float)[order] * float(factorial(order))
        return np.einsum("ajc,jcd,bjd->ab", self.left_active, coefficient * self.weights[:, None, None],
                         self.right_active)

    def outer_derivatives(self, times: np.ndarray, order: int) -> np.ndarray:
        """``d^l (g_j g_j^T) / dt^l`` for ``l = 0 ... order`` at each of ``times``, shape (order + 1, k, J, d, d).

        ``order = 0``: from the directions (``directions_for``); else from one
        ``outer_series(t, order)`` per time.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if order == 0:
            g = np.asarray(self.directions_for(times), dtype=float)
            return np.einsum("kjc,kjd->kjcd", g, g)[None]
        if self.outer_series is None:
            raise ValueError("outer_series is required for derivatives of an affine stiffness")
        return _derivatives_from_series(
            np.array([np.asarray(self.outer_series(float(t), order), dtype=float)[:order + 1] for t in times]))

    def active_blocks(self, outer: np.ndarray) -> np.ndarray:
        """``sum_j k_j A_j O_j B_j^T`` on the active DOF for each ``O`` of ``outer`` (o, k, J, d, d).

        Shape (o, k, |A|, |A|): with :meth:`outer_derivatives`, the rank-one part of ``K^(l)(t)`` at each time.
        """
        return np.einsum("ajc,okjcd,bjd->okab", self.left_active, outer * self.weights[None, None, :, None, None],
                         self.right_active)

    def _rank_one_derivative(self, t, order: int):
        """The rank-one terms' part of :meth:`derivative` (``order >= 1``)."""
        block = self.active_block(t, order)
        if self.sparse:
            if self._block_pattern is None:  # the CSR index arrays of the active block, row-major
                counts = np.zeros(self.n + 1, dtype=np.int32)
                counts[self.active + 1] = self.active.size
                self._block_pattern = (np.tile(self.active, self.active.size).astype(np.int32),
                                       np.cumsum(counts, dtype=np.int32))
            indices, indptr = self._block_pattern
            return sp.csr_matrix((block.ravel(), indices.copy(), indptr.copy()), shape=(self.n, self.n))
        return self._matrix(block, with_constant=False)

    # ------------------------------------------------------------ projection
    def project(self, left_basis: np.ndarray, right_basis: np.ndarray) -> tuple["AffineStiffness", float]:
        """``W^T K(t) V`` as a dense affine stiffness (``W`` = ``left_basis``, ``V`` = ``right_basis``).

        Returns the reduced terms and the flops of computing them once.
        """
        w = np.asarray(left_basis, dtype=float)
        v = np.asarray(right_basis, dtype=float)
        m = v.shape[1]
        terms = self if self.dtype == np.float64 else self.astype(np.float64)
        constant = w.T @ (terms.constant @ v)
        j, d = self.n_terms, self.d
        left = w[self.active].T @ terms.left_active.reshape(self.active.size, j * d)
        same = self.right_active is self.left_active and (w is v or np.array_equal(w, v))
        right = None if same else v[self.active].T @ terms.right_active.reshape(self.active.size, j * d)
        if same and self.symmetric:  # remove round-off only; a non-symmetric K_c is kept
            constant = 0.5 * (constant + constant.T)
        cost = (flops.matvec(self.constant, m) + flops.dense_matmat(m, self.n, m)
                + flops.dense_matmat(m, self.active.size, j * d) * (1 if same else 2))
        matrix_terms = None
        if self.matrix_terms is not None:
            matrix_terms, matrix_cost = terms.matrix_terms.project(w, v, symmetrize=same and self.symmetric)
            cost += matrix_cost
        reduced = AffineStiffness(constant, left, terms.weights, self.directions, right_vectors=right,
                                  outer_series=self.outer_series, directions_flops=self.directions_flops,
                                  directions_many=self.directions_many, matrix_terms=matrix_terms)
        return reduced, cost

    def __repr__(self) -> str:
        kind = "sparse" if self.sparse else "dense"
        matrices = "" if self.matrix_terms is None else f", I={self.matrix_terms.count}"
        return f"AffineStiffness(n={self.n}, {kind}, J={self.n_terms}, active={self.active.size}{matrices})"


class AffineLoad:
    """``p(t) = P phi(t)`` (N).

    Parameters
    ----------
    vectors : ndarray or sparse matrix, shape (n, L)
        ``P`` (N per unit weight).
    weights : callable
        ``t -> phi(t)``, shape (L,).
    weight_series : callable, optional
        ``(t, order) -> c``, shape (order + 1, L): normalised Taylor
        coefficients of ``phi`` about ``t``; needed for :meth:`derivative`.
    weights_flops : float
        Flops of one evaluation of ``weights``.
    weights_many : callable, optional
        ``times -> phi``, shape (T, L): ``weights`` at many times in one call
        (what :meth:`weights_for` uses; without it, one call per time).
    tabulate : callable, optional
        ``times -> None``: the model prepares its scalar functions of time
        (these weights, and its stiffness's where it shares them) at every
        time of ``times`` at once, so that later evaluations there are
        look-ups of the same numbers. :meth:`SecondOrderSystem.tabulate
        <reducedbasis.systems.SecondOrderSystem.tabulate>` calls it with an
        integrator's step times; a projection keeps it.
    dtype : numpy dtype
        Precision of ``P`` and of ``phi(t)``, as for :class:`AffineStiffness`.

    Examples
    --------
    >>> import numpy as np
    >>> p = AffineLoad(np.ones((3, 1)), lambda t: np.array([t]))
    >>> p(2.0)
    array([2., 2., 2.])
    """

    def __init__(self, vectors, weights: Callable, *, weight_series: Callable | None = None,
                 weights_flops: float = 0.0, weights_many: Callable | None = None,
                 tabulate: Callable | None = None, dtype=np.float64) -> None:
        self.dtype = np.dtype(dtype)
        self.vectors = _dense(vectors, self.dtype)
        if self.vectors.ndim != 2:
            raise ValueError(f"vectors must have shape (n, L), got {self.vectors.shape}")
        self.n = self.vectors.shape[0]
        self.weights = weights
        self.weights_many = weights_many
        self.tabulate = tabulate
        self.weight_series = weight_series
        self.weights_flops = float(weights_flops)
        self._cache: tuple = (None, None)
        #: Flops of ``P phi`` (the model's ``weights`` themselves are ``weights_flops``).
        self.evaluate_flops = flops.dense_matvec(*self.vectors.shape)

    def clear_cache(self) -> None:
        """Forget the ``phi(t)`` kept for the last time."""
        self._cache = (None, None)

    def with_functions(self, weights: Callable | None = None,
                       weight_series: Callable | None = None,
                       weights_many: Callable | None = None) -> "AffineLoad":
        """The same vectors with other scalar functions (e.g. counting wrappers)."""
        copy = object.__new__(AffineLoad)
        copy.__dict__.update(self.__dict__)
        copy.weights_many = self.weights_many if weights_many is None else weights_many
        copy.weights = self.weights if weights is None else weights
        copy.weight_series = self.weight_series if weight_series is None else weight_series
        copy._cache = (None, None)
        return copy

    def astype(self, dtype) -> "AffineLoad":
        """The same load with ``P`` in precision ``dtype``, the same functions (``phi(t)`` converted)."""
        copy = self.with_functions()
        copy.dtype = np.dtype(dtype)
        copy.vectors = self.vectors.astype(copy.dtype)
        return copy

    def _phi(self, t) -> np.ndarray:
        """``phi(t)``, kept for the last ``t`` asked."""
        if self._cache[0] is not None and self._cache[0] == t:
            return self._cache[1]
        phi = np.asarray(self.weights(t), dtype=self.dtype)
        if phi.shape != (self.vectors.shape[1],):
            raise ValueError(f"weights(t) at t = {float(t):.10g} s returned shape {phi.shape}; "
                             f"expected ({self.vectors.shape[1]},)")
        self._cache = (t, phi)
        return phi

    def __call__(self, t) -> np.ndarray:
        """``p(t)`` (N)."""
        return self.vectors @ self._phi(t)

    def weights_for(self, times: np.ndarray) -> np.ndarray:
        """``phi`` at every time of ``times`` (s), shape (T, L), by ``weights_many`` if the model gives it."""
        return _at_times(self.weights_many, self.weights, times, (self.vectors.shape[1],), "weights")

    def derivative(self, t, order: int) -> np.ndarray:
        """``d^order p / dt^order`` at ``t`` (N/s^order), exact, from ``weight_series``."""
        if order == 0:
            return self(t)
        if self.weight_series is None:
            raise ValueError("weight_series is required for derivatives of an affine load")
        coefficient = np.asarray(self.weight_series(t, order), dtype=float)[order]
        return self.vectors @ (coefficient * float(factorial(order)))

    def weight_derivatives(self, times: np.ndarray, order: int) -> np.ndarray:
        """``d^l phi / dt^l`` for ``l = 0 ... order`` at each of ``times``, shape (order + 1, L, k).

        ``order = 0``: from the weights (``weights_for``); else from one ``weight_series(t, order)`` per time.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if order == 0:
            return self.weights_for(times).T[None]
        if self.weight_series is None:
            raise ValueError("weight_series is required for derivatives of an affine load")
        series = np.array([np.asarray(self.weight_series(float(t), order), dtype=float)[:order + 1] for t in times])
        return np.moveaxis(_derivatives_from_series(series), 1, -1)

    def project(self, left_basis: np.ndarray) -> tuple["AffineLoad", float]:
        """``W^T p(t)`` as an affine load, and the flops of computing it once."""
        w = np.asarray(left_basis, dtype=float)
        reduced = AffineLoad(w.T @ np.asarray(self.vectors, dtype=float), self.weights,
                             weight_series=self.weight_series, weights_flops=self.weights_flops,
                             weights_many=self.weights_many, tabulate=self.tabulate)
        return reduced, flops.dense_matmat(w.shape[1], self.n, self.vectors.shape[1])

    def __repr__(self) -> str:
        return f"AffineLoad(n={self.n}, L={self.vectors.shape[1]})"


def _derivatives_from_series(series: np.ndarray) -> np.ndarray:
    """Normalised Taylor coefficients, shape (k, o, ...) over ``k`` times, to derivatives, shape (o, k, ...)."""
    return derivatives(np.moveaxis(series, 1, 0))


def rank_one_apply(left: np.ndarray, right: np.ndarray, weights: np.ndarray, g: np.ndarray,
                   u: np.ndarray) -> np.ndarray:
    """``sum_j k_j (L_j g_j)(g_j . R_j^T u)`` for ``L``, ``R`` of shape (rows, J, d), ``u`` (rows,) or (rows, k)."""
    rows, j, d = right.shape
    projected = right.reshape(rows, j * d).T @ u                   # R_j^T u, stacked
    if u.ndim == 1:
        coefficients = weights * np.sum(projected.reshape(j, d) * g, axis=1)
        return left.reshape(left.shape[0], j * d) @ (g * coefficients[:, None]).ravel()
    coefficients = weights[:, None] * np.sum(projected.reshape(j, d, -1) * g[:, :, None], axis=1)
    return left.reshape(left.shape[0], j * d) @ (g[:, :, None] * coefficients[:, None, :]).reshape(j * d, -1)


class AffineAcceleration:
    """``u -> M^{-1}(p(t) - K(t) u)`` with ``M^{-1}`` applied once to the affine pieces.

    ``M^{-1} K_c``, ``M^{-1} A`` and ``M^{-1} P`` are dense ``n``-row arrays,
    computed at construction (``O(n^2 (n + J d + L))``): meant for reduced
    systems and small unreduced ones. Each call then costs three dense
    products and ``O(n J d)`` with ``g(t)``, ``phi(t)``.

    Parameters
    ----------
    mass_solve : callable
        ``X -> M^{-1} X`` for an (n, k) array.
    stiffness : AffineStiffness
    load : AffineLoad, ndarray of shape (n,), or None
        Affine, constant or no load.
    """

    def __init__(self, mass_solve: Callable, stiffness: AffineStiffness, load) -> None:
        if stiffness.matrix_terms is not None:
            raise ValueError(f"stiffness must have rank-one terms only, got {stiffness.matrix_terms!r}")
        n, j, d = stiffness.n, stiffness.n_terms, stiffness.d
        self.stiffness = stiffness
        self._constant = np.asarray(mass_solve(_dense(stiffness.constant)))
        left, right = (vectors.reshape(n, j * d) for vectors in stiffness.full_vectors())
        self._left = np.asarray(mass_solve(left)).reshape(n, j, d)
        self._right = right.reshape(n, j, d)
        # g(t) as a block-diagonal (J d, J) matrix: k_j M^{-1} A_j g_j and B_j g_j, stacked,
        # in one product (one call per new time: at this size the calls, not the flops, cost).
        self._has_terms = j > 0
        weighted = (self._left * stiffness.weights[None, :, None]).reshape(n, j * d)
        self._stacked = np.vstack([weighted, right])
        self._directions = np.zeros((j * d, j))
        self._block_rows, self._block_cols = np.arange(j * d), np.repeat(np.arange(j), d)
        self._z_cache: tuple = (None, None, None)
        self.load = load if isinstance(load, AffineLoad) else None
        if self.load is not None:
            self._load = np.asarray(mass_solve(self.load.vectors))
        else:
            self._load = None if load is None else np.asarray(mass_solve(np.asarray(load)[:, None]))[:, 0]
        #: Flops of one call for one state (the model's ``g``, ``phi`` not included).
        self.flops = (flops.dense_matvec(n, n) + 2 * flops.dense_matvec(n, j * d)
                      + flops.vector_op(j * d, 2) + flops.vector_op(n))
        if self.load is not None:
            self.flops += flops.dense_matvec(n, self._load.shape[1])

    def __call__(self, t, u: np.ndarray) -> np.ndarray:
        """``M^{-1}(p(t) - K(t) u)`` (m/s^2) for ``u`` (m), shape (n,) or (n, k)."""
        out = -(self._constant @ u)
        if self._has_terms:
            if u.ndim == 1:
                left, right = self._z(t)  # left carries the weights k_j
                out -= left @ (u @ right)
            else:
                g = self.stiffness.directions_at(t)
                out -= rank_one_apply(self._left, self._right, self.stiffness.weights, g, u)
        if self.load is not None:
            force = self._load @ self.load._phi(t)
            out += force if u.ndim == 1 else force[:, None]
        elif self._load is not None:
            out += self._load if u.ndim == 1 else self._load[:, None]
        return out

    def _z(self, t) -> tuple[np.ndarray, np.ndarray]:
        """``k_j M^{-1} A_j g_j`` and ``B_j g_j`` at ``t``, each (n, J), by one block product."""
        g = self.stiffness.directions_at(t)  # the terms' own one-time cache decides what is evaluated
        if self._z_cache[0] is not g:
            self._directions[self._block_rows, self._block_cols] = g.ravel()
            both = self._stacked @ self._directions
            n = both.shape[0] // 2
            self._z_cache = (g, both[:n], both[n:])
        return self._z_cache[1], self._z_cache[2]


def block_index(active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of the ``|A| x |A|`` block on the rows and columns ``active``, row-major."""
    return np.repeat(active, active.size), np.tile(active, active.size)


def active_pattern(constant, active: np.ndarray, dtype=np.float64) -> tuple:
    """The CSR pattern of ``K_c`` plus the active block, built once for every ``K(t)``.

    Returns ``(indices, indptr, data, positions)``: ``data`` holds ``K_c``'s
    values on the pattern (precision ``dtype``) and ``positions`` the places of
    the block's entries (row-major), so that ``K(t)`` is ``data`` plus the
    block scattered at ``positions``. Stored zeros of ``K_c`` are dropped.
    """
    constant = sp.csr_matrix(constant, dtype=dtype, copy=True)
    constant.sum_duplicates()
    constant.eliminate_zeros()
    rows, cols = block_index(active)
    marker = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=constant.shape)
    base = (abs(constant).astype(float) + marker).tocsr()
    base.sort_indices()
    coo = constant.tocoo()
    data = np.zeros(base.nnz, dtype=dtype)
    data[_positions(base, coo.row, coo.col)] = coo.data
    return base.indices, base.indptr, data, _positions(base, rows, cols)


def _positions(matrix: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Indices into ``matrix.data`` (sorted CSR) of the entries ``(rows, cols)``."""
    n = np.int64(matrix.shape[1])
    stored = np.repeat(np.arange(matrix.shape[0], dtype=np.int64), np.diff(matrix.indptr)) * n + matrix.indices
    return np.searchsorted(stored, np.asarray(rows, dtype=np.int64) * n + np.asarray(cols, dtype=np.int64))
