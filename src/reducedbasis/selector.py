"""The rank-revealing selector every basis method goes through.

Every method of :mod:`reducedbasis.bases` produces candidate vectors in its
own order and hands them to :class:`IndependentSetSelector`, which keeps the
first ``m`` linearly independent ones by the rule of ``docs/methods.md`` ("Candidates and rank"):

- ``S`` is the largest candidate norm seen so far in this selection (the
  current candidate included);
- a candidate ``c`` is *zero* when ``||c|| <= tol * S``;
- it is *kept* when its residual after two-pass classical Gram-Schmidt
  against the kept vectors exceeds ``tol * S``, otherwise it is
  *dependent*;
- at most ``4 n`` candidates are tried; fewer than ``m`` kept is an error
  (:class:`BasisRankError`) naming the method and the window.

The recorded *residual ratio* of a candidate is ``||residual|| / S``, the
quantity the rule compares with ``tol`` (for a zero candidate, ``||c|| / S``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from . import flops
from .flops import FlopCounter
from .tolerances import SELECTOR_TOL

__all__ = [
    "BasisRankError",
    "BasisSelection",
    "IndependentSetSelector",
    "select_basis",
    "DEFAULT_TOL",
    "KEPT",
    "DEPENDENT",
    "ZERO",
]

DEFAULT_TOL = SELECTOR_TOL
KEPT, DEPENDENT, ZERO = "kept", "dependent", "zero"
# Norms whose square neither overflows nor underflows (with digits to spare) are
# computed directly; outside this range the vector is scaled by its largest entry.
_SMALLEST_SAFE_NORM, _LARGEST_SAFE_NORM = 1e-150, 1e150


class BasisRankError(ValueError):
    """Fewer than ``m`` independent candidates were found."""


@dataclass(frozen=True)
class BasisSelection:
    """A selected basis and how it was chosen.

    Attributes
    ----------
    basis : ndarray, shape (n, k)
        The kept vectors, orthonormal in the selector's inner product
        (Euclidean, or ``M`` when ``inner == "mass"``).
    inner : {"euclidean", "mass"}
        Inner product the basis is orthonormal in.
    statuses : tuple of str
        ``"kept"``, ``"dependent"`` or ``"zero"``, per candidate tried, in order.
    residual_ratios : ndarray, shape (tried,)
        ``||residual|| / S`` per candidate tried (see module docstring).
    method : str
        Name of the basis method.
    """

    basis: np.ndarray
    inner: str
    statuses: tuple[str, ...]
    residual_ratios: np.ndarray
    method: str

    @property
    def rank(self) -> int:
        """Number of kept vectors."""
        return self.basis.shape[1]

    @property
    def tried(self) -> int:
        """Number of candidates tried."""
        return len(self.statuses)

    @property
    def skipped(self) -> int:
        """Number of candidates not kept (zero or dependent)."""
        return self.tried - self.rank

    def orthonormal(self, counter: FlopCounter | None = None) -> np.ndarray:
        """A Euclidean-orthonormal basis of the same span (thin QR, charged under ``"basis"``)."""
        if self.inner == "euclidean":
            return self.basis
        if counter is not None:
            counter.add("basis", flops.thin_qr(*self.basis.shape))
        return la.qr(self.basis, mode="economic")[0]


class IndependentSetSelector:
    """Keeps the first ``m`` linearly independent candidates offered.

    Parameters
    ----------
    n : int
        Length of the candidate vectors.
    m : int
        Number of vectors wanted, ``1 <= m <= n``.
    tol : float
        Relative tolerance of the rule (default 1e-12).
    inner : matrix, optional
        Gram matrix of the inner product (``M`` for M-orthonormal bases);
        Euclidean when ``None``.
    max_candidates : int, optional
        Defaults to ``4 n``.
    method, context : str
        Used in error messages ("method snapshots, window 3 (t0 = 1.2 s)").
    counter : FlopCounter, optional
        Charged under ``"basis"``.
    """

    def __init__(self, n: int, m: int, tol: float = DEFAULT_TOL, inner=None,
                 max_candidates: int | None = None, method: str = "", context: str = "",
                 counter: FlopCounter | None = None) -> None:
        if isinstance(m, bool) or int(m) != m or not 1 <= m <= n:
            raise ValueError(f"m must be an integer with 1 <= m <= n = {n}, got {m}")
        if not (np.isfinite(tol) and 0 < tol < 1):
            raise ValueError(f"tol must be in (0, 1), got {tol}")
        self.n, self.m, self.tol = n, int(m), float(tol)
        self.inner = inner
        self.max_candidates = 4 * n if max_candidates is None else int(max_candidates)
        self.method, self.context = method, context
        self.counter = counter
        self._kept: list[np.ndarray] = []
        self._statuses: list[str] = []
        self._ratios: list[float] = []
        self._largest = 0.0

    @property
    def done(self) -> bool:
        """Whether ``m`` vectors are kept."""
        return len(self._kept) == self.m

    @property
    def exhausted(self) -> bool:
        """Whether the candidate budget is spent."""
        return len(self._statuses) >= self.max_candidates

    @property
    def kept(self) -> list[np.ndarray]:
        """The kept (orthonormalised) vectors so far."""
        return list(self._kept)

    def _norm(self, vector: np.ndarray) -> float:
        """Euclidean or ``inner`` norm, without overflow or underflow of the square."""
        with np.errstate(over="ignore", under="ignore"):
            norm = self._plain_norm(vector)
        if _SMALLEST_SAFE_NORM < norm < _LARGEST_SAFE_NORM:
            return norm
        scale = float(np.max(np.abs(vector)))
        if scale == 0.0:
            return 0.0
        return scale * self._plain_norm(vector / scale)

    def _plain_norm(self, vector: np.ndarray) -> float:
        if self.inner is None:
            return float(np.linalg.norm(vector))
        return float(np.sqrt(max(vector @ (self.inner @ vector), 0.0)))

    def _charge(self, amount: float) -> None:
        if self.counter is not None:
            self.counter.add("basis", amount)

    def offer(self, candidate) -> bool:
        """Test one candidate; return whether it was kept."""
        if self.done or self.exhausted:
            raise RuntimeError("the selection is complete; no more candidates are taken")
        vector = np.asarray(candidate, dtype=float).reshape(-1)
        if vector.shape != (self.n,) or not np.all(np.isfinite(vector)):
            raise ValueError(
                f"{self.method}: candidate {len(self._statuses)} must be a finite vector of "
                f"length {self.n} ({self.context})"
            )
        inner_cost = 0.0 if self.inner is None else flops.matvec(self.inner)
        norm = self._norm(vector)
        self._largest = max(self._largest, norm)
        threshold = self.tol * self._largest
        self._charge(flops.vector_op(self.n) + inner_cost)
        if norm <= threshold:
            self._record(ZERO, norm)
            return False
        residual = vector
        k = len(self._kept)
        if k:
            basis = np.column_stack(self._kept)
            weighted = basis if self.inner is None else self.inner @ basis
            for _ in range(2):  # classical Gram-Schmidt, twice
                residual = residual - basis @ (weighted.T @ residual)
            self._charge(2 * (2 * flops.dense_matvec(self.n, k))
                         + (0.0 if self.inner is None else flops.matvec(self.inner, k)))
        residual_norm = self._norm(residual)
        self._charge(flops.vector_op(self.n, 2) + inner_cost)
        if residual_norm > threshold:
            self._kept.append(residual / residual_norm)
            self._record(KEPT, residual_norm)
            return True
        self._record(DEPENDENT, residual_norm)
        return False

    def _record(self, status: str, size: float) -> None:
        self._statuses.append(status)
        self._ratios.append(size / self._largest if self._largest > 0 else 0.0)

    def result(self) -> BasisSelection:
        """The selection; raises :class:`BasisRankError` if fewer than ``m`` were kept."""
        if not self.done:
            raise BasisRankError(
                f"method {self.method}: only {len(self._kept)} linearly independent "
                f"candidates of the {self.m} requested after {len(self._statuses)} tried"
                f"{' (' + self.context + ')' if self.context else ''}"
            )
        return BasisSelection(
            basis=np.column_stack(self._kept),
            inner="euclidean" if self.inner is None else "mass",
            statuses=tuple(self._statuses),
            residual_ratios=np.array(self._ratios),
            method=self.method,
        )


def select_basis(candidates: Iterable[np.ndarray], n: int, m: int, **options) -> BasisSelection:
    """Offer ``candidates`` in order until ``m`` are kept or the budget is spent.

    ``candidates`` may be a lazy iterator: it is only advanced as far as
    needed -- never past the candidate that completes the selection or
    spends the budget, so a generator that integrates or differentiates on
    demand does no work (and charges no flops) for candidates never offered.
    ``options`` go to :class:`IndependentSetSelector`.
    """
    selector = IndependentSetSelector(n, m, **options)
    for candidate in candidates:
        selector.offer(candidate)
        if selector.done or selector.exhausted:
            break
    return selector.result()


# --------------------------------------------------------------------- methods
