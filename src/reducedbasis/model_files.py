"""A structure's matrices and vectors from files, checked before anything runs.

A user brings ``M``, ``K``, optionally ``C``, load vectors and initial states as
files written by another code. :func:`read_array` reads one array,
:func:`check_structure` checks what a
:class:`~reducedbasis.systems.SecondOrderSystem` needs of them (shapes, finite
values, ``M`` symmetric positive definite, ``K`` and ``C`` symmetric positive
semi-definite) with errors that name the file, the matrix and the defect,
:func:`rayleigh_damping` forms ``C = alpha M + beta K``, and
:func:`structure_system` builds the system with loads ``p(t) = sum_j P_j f_j(t)``
(:mod:`reducedbasis.time_functions`).

Formats, by suffix:

* ``.npy``: one array (no pickles);
* ``.npz``: a ``scipy.sparse.save_npz`` file, or ``numpy.savez`` arrays (``key`` names one
  when there are several);
* ``.mtx``: Matrix Market, dense (``array``) or sparse (``coordinate``);
* ``.mat``: MATLAB (v4 to v7.2, through ``scipy.io.loadmat``), dense or sparse; ``key``
  names the variable when there are several.
"""

from __future__ import annotations

import zipfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import scipy.io
import scipy.sparse as sp

from .affine_terms import AffineLoad
from .linalg import is_positive_definite, symmetry_defect
from .systems import SecondOrderSystem
from .time_functions import load_terms
from .tolerances import SEMIDEFINITE_RTOL, SYMMETRY_TOL

__all__ = ["FORMATS", "SEMIDEFINITE_RTOL", "read_array", "file_vector", "check_structure",
           "rayleigh_damping", "structure_system"]

#: The file suffixes :func:`read_array` reads.
FORMATS = (".npy", ".npz", ".mtx", ".mat")
_SPARSE_NPZ_KEYS = {"format", "shape", "data"}


def read_array(path, key: str | None = None, name: str | None = None):
    """The array in ``path``: a dense ndarray or a scipy.sparse CSR matrix, float64.

    Parameters
    ----------
    path : str or Path
        A file of one of :data:`FORMATS`.
    key : str, optional
        The array's name in an ``.npz`` or ``.mat`` file holding several.
    name : str, optional
        What the array is (``"mass"``), for the messages.

    Raises
    ------
    ValueError
        Naming the file (and ``name``): missing, of another format, unreadable,
        without ``key`` or with several arrays and no ``key``, not real numbers.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "K.npy")
    >>> np.save(path, np.eye(2))
    >>> read_array(path).tolist()
    [[1.0, 0.0], [0.0, 1.0]]
    """
    path = Path(path)
    label = f"{name} file {str(path)!r}" if name else f"file {str(path)!r}"
    if path.suffix.lower() not in FORMATS:
        raise ValueError(f"{label}: unknown format {path.suffix!r}; one of {FORMATS}")
    if not path.is_file():
        raise ValueError(f"{label}: no such file")
    try:
        array = _read(path, key, label)
    except _FileDefect:
        raise
    except Exception as error:  # a file another code wrote: say what failed, whatever the reader raised
        raise ValueError(f"{label}: cannot be read ({type(error).__name__}: {error})") from None
    return _real(array, label)


def _read(path: Path, key: str | None, label: str):
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return np.load(path, allow_pickle=False)
    if suffix == ".mtx":
        return scipy.io.mmread(path)
    if suffix == ".npz":
        with zipfile.ZipFile(path) as archive:
            names = {Path(member).stem for member in archive.namelist()}
        if _SPARSE_NPZ_KEYS <= names and key is None:
            return sp.load_npz(path)
        with np.load(path, allow_pickle=False) as arrays:
            return _pick(dict(arrays), key, label)
    variables = {k: v for k, v in scipy.io.loadmat(path).items() if not k.startswith("__")}
    return _pick(variables, key, label)


class _FileDefect(ValueError):
    """A readable file that does not hold what was asked (its message names the file)."""


def _pick(arrays: dict, key: str | None, label: str):
    if key is not None:
        if key not in arrays:
            raise _FileDefect(f"{label}: has no array {key!r}; it holds {sorted(arrays)}")
        return arrays[key]
    if len(arrays) != 1:
        raise _FileDefect(f"{label}: holds {len(arrays)} arrays {sorted(arrays)}; name one with 'key'")
    return next(iter(arrays.values()))


def _real(array, label: str):
    if sp.issparse(array):
        if not (np.issubdtype(array.dtype, np.number) and not np.issubdtype(array.dtype, np.complexfloating)):
            raise ValueError(f"{label}: entries must be real numbers, got dtype {array.dtype}")
        return sp.csr_matrix(array, dtype=float)
    array = np.asarray(array)
    if not (np.issubdtype(array.dtype, np.number) or array.dtype == bool) or np.iscomplexobj(array):
        raise ValueError(f"{label}: entries must be real numbers, got dtype {array.dtype}")
    return array.astype(float)


def file_vector(value, n: int, label: str) -> np.ndarray:
    """A finite length-``n`` vector from an (n,), (n, 1) or (1, n) array read from a file.

    Raises
    ------
    ValueError
        Naming ``label``: another shape, or entries that are not finite.
    """
    dense = value.toarray() if sp.issparse(value) else np.asarray(value, dtype=float)
    if dense.ndim == 2 and 1 in dense.shape:
        dense = dense.ravel()
    if dense.shape != (n,):
        raise ValueError(f"{label}: must be a vector of length n = {n}, got shape {np.shape(value)}")
    if not np.all(np.isfinite(dense)):
        raise ValueError(f"{label}: has {int(np.sum(~np.isfinite(dense)))} entries that are not finite")
    return dense


def _square(value, label: str, n: int | None = None):
    shape = value.shape
    if len(shape) != 2 or shape[0] != shape[1]:
        raise ValueError(f"{label}: must be a square matrix, got shape {shape}")
    if n is not None and shape[0] != n:
        raise ValueError(f"{label}: must be {n} x {n} like the mass matrix, got shape {shape}")
    data = value.data if sp.issparse(value) else value
    bad = int(np.sum(~np.isfinite(data)))
    if bad:
        raise ValueError(f"{label}: has {bad} entries that are not finite")


def check_structure(mass, stiffness, labels: Sequence[str] = ("mass", "stiffness"), damping=None,
                    damping_label: str = "damping", symmetric: bool = True) -> None:
    """Check ``M`` (symmetric positive definite), ``K`` and ``C`` (symmetric positive semi-definite).

    Parameters
    ----------
    mass, stiffness : ndarray or scipy.sparse matrix
    labels : (str, str)
        How the messages name them (e.g. ``"mass file 'M.mtx'"``).
    damping : ndarray or scipy.sparse matrix, optional
        ``C``, checked like ``K`` (semi-definiteness relative to ``max C_ii / max M_ii``).
    damping_label : str
        How the messages name ``C``.
    symmetric : bool
        False: ``K`` and ``C`` need not be symmetric (a companion form, follower
        forces); they are then checked to be square and finite only.

    Raises
    ------
    ValueError
        Naming the matrix and the defect: not square, sizes differ, entries
        not finite, asymmetry above :data:`~reducedbasis.tolerances.SYMMETRY_TOL`
        (relative), ``M`` not positive definite, ``K`` with an eigenvalue of
        ``(K, M)`` below ``-SEMIDEFINITE_RTOL max K_ii / max M_ii``.

    Examples
    --------
    >>> import numpy as np
    >>> check_structure(np.eye(2), np.array([[1.0, -1.0], [-1.0, 1.0]]))  # a free pair: semi-definite
    >>> check_structure(np.eye(2), np.array([[1.0, 2.0], [2.0, 1.0]]))
    Traceback (most recent call last):
    ...
    ValueError: stiffness: not positive semi-definite (K + sigma M is indefinite for sigma = 1e-10)
    """
    mass_label, stiffness_label = labels
    _square(mass, mass_label)
    _square(stiffness, stiffness_label, mass.shape[0])
    checked = [(mass, mass_label), (stiffness, stiffness_label)]
    if damping is not None:
        _square(damping, damping_label, mass.shape[0])
        checked.append((damping, damping_label))
    for index, (matrix, label) in enumerate(checked):
        defect = symmetry_defect(matrix)
        if defect > SYMMETRY_TOL and (symmetric or index == 0):
            switch = "" if index == 0 else (
                "; a model that is not symmetric by design is read with symmetric=False (the workflow's "
                "models.<name>.symmetric: false)")
            raise ValueError(f"{label}: not symmetric (max |A - A^T| / max |A| = {defect:.2e} > {SYMMETRY_TOL:g})"
                             + switch)
    if not is_positive_definite(mass):
        raise ValueError(f"{mass_label}: not positive definite")
    if symmetric:
        for (matrix, label), letter in zip(checked[1:], "KC"):
            _check_semidefinite(matrix, mass, label, letter)


def _check_semidefinite(matrix, mass, label: str, letter: str) -> None:
    """``ValueError`` naming ``label`` unless ``matrix + sigma M`` is definite (``sigma`` relative)."""
    scale = float(np.max(matrix.diagonal())) / float(np.max(mass.diagonal()))
    if scale < 0:
        raise ValueError(f"{label}: not positive semi-definite (a diagonal entry is negative)")
    sigma = SEMIDEFINITE_RTOL * scale if scale > 0 else 1.0
    if not is_positive_definite(matrix + sigma * mass):
        raise ValueError(f"{label}: not positive semi-definite ({letter} + sigma M is indefinite for "
                         f"sigma = {sigma:.3g})")


def rayleigh_damping(mass, stiffness, alpha: float, beta: float):
    """``C = alpha M + beta K`` (N s/m), of the storage of ``M`` and ``K``.

    Parameters
    ----------
    mass, stiffness : ndarray or scipy.sparse matrix
        ``M`` (kg) and ``K`` (N/m).
    alpha : float
        Mass-proportional coefficient (1/s), >= 0.
    beta : float
        Stiffness-proportional coefficient (s), >= 0.

    Raises
    ------
    ValueError
        Naming ``alpha`` or ``beta`` if negative or not finite (they would
        make ``C`` indefinite: energy would be fed in).

    Examples
    --------
    >>> import numpy as np
    >>> rayleigh_damping(np.eye(2), np.diag([4.0, 9.0]), 0.1, 0.01).diagonal().tolist()
    [0.14, 0.19]
    """
    for name, value in (("alpha", alpha), ("beta", beta)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
            raise ValueError(f"{name} = {value!r}: a Rayleigh coefficient must be a finite number >= 0")
    if sp.issparse(mass) or sp.issparse(stiffness):
        return float(alpha) * sp.csr_matrix(mass) + float(beta) * sp.csr_matrix(stiffness)
    return float(alpha) * np.asarray(mass, dtype=float) + float(beta) * np.asarray(stiffness, dtype=float)


def structure_system(mass, stiffness, loads: Sequence[tuple] = (), u0=None, v0=None,
                     labels: Sequence[str] = ("mass", "stiffness", "u0", "v0"), damping=None,
                     damping_label: str = "damping", rayleigh: Sequence[float] | None = None,
                     symmetric: bool = True) -> SecondOrderSystem:
    """``M u'' + C u' + K u = sum_j P_j f_j(t)`` from checked arrays.

    Parameters
    ----------
    mass, stiffness : ndarray or scipy.sparse matrix, shape (n, n)
        ``M`` (kg) and ``K`` (N/m), checked by :func:`check_structure`.
    damping : ndarray or scipy.sparse matrix, shape (n, n), optional
        ``C`` (N s/m), checked likewise; ``None`` for an undamped structure.
    damping_label : str
        How the messages name ``C``.
    rayleigh : (float, float), optional
        ``(alpha, beta)`` instead of ``damping``: ``C = alpha M + beta K``
        (:func:`rayleigh_damping`), formed once ``M`` and ``K`` are checked.
    loads : sequence of (vector, function) or (vector, function, label)
        Load vectors ``P_j`` (N; (n,), (n, 1) or (1, n)) and their time
        functions (dimensionless weights with a ``taylor`` method, as in
        :mod:`reducedbasis.time_functions`), and how messages name the vector
        (``"load <j>"`` by default); empty for free vibration.
    u0, v0 : array_like, optional
        Initial displacement (m) and velocity (m/s); zero by default.
    labels : sequence of str
        How the messages name the mass, stiffness, u0 and v0.
    symmetric : bool
        False accepts a ``K`` and ``C`` that are not symmetric (:func:`check_structure`).

    Raises
    ------
    ValueError
        From :func:`check_structure`, or naming a vector of the wrong length or not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from reducedbasis.time_functions import Sine
    >>> system = structure_system(np.eye(2), 2 * np.eye(2), [(np.ones(2), Sine(1.0, 3.0))])
    >>> system.load_at(np.pi / 6).tolist()
    [1.0, 1.0]
    """
    mass_label, stiffness_label, u0_label, v0_label = labels
    if damping is not None and rayleigh is not None:
        raise ValueError("give damping or rayleigh, not both")
    check_structure(mass, stiffness, (mass_label, stiffness_label), damping, damping_label, symmetric)
    if rayleigh is not None:
        if len(rayleigh) != 2:
            raise ValueError(f"rayleigh = {rayleigh!r}: must be (alpha, beta)")
        damping = rayleigh_damping(mass, stiffness, *rayleigh)
    n = mass.shape[0]
    u0 = None if u0 is None else file_vector(u0, n, u0_label)
    v0 = None if v0 is None else file_vector(v0, n, v0_label)
    load = None
    if loads:
        vectors = np.column_stack([file_vector(load[0], n, load[2] if len(load) > 2 else f"load {j}")
                                   for j, load in enumerate(loads)])
        weights, weight_series = load_terms([load[1] for load in loads])
        load = AffineLoad(vectors, weights, weight_series=weight_series)
    return SecondOrderSystem(mass, stiffness, load, u0=u0, v0=v0, damping=damping)
