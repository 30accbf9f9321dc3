"""The space crane of the paper's Fig. 1: a 3-D articulated truss crane, linearised about its prescribed motion.

N booms of L triangular truss bays (:mod:`~reducedbasis.models.space_crane_geometry`),
hinged on shared frame edges, each joint angle set by a length-adjustable bar
(LAB), a payload at the end effector (``docs/models.md``, "The space crane").
As for the planar crane, the flexible deflection ``u = x - x_r(q(t))`` (global
components, 3 per free node) obeys

    M u'' + K(q(t)) u = p(t) := -M x_r''(t),   u(0) = 0,  u'(0) = 0,

with the consistent bar masses and the payload in ``M``, the bars' axial
stiffness ``sum_b k_b g_b g_b^T`` and the subdivided struts' bending springs in
``K`` (the springs are isotropic, so they do not turn with the booms), and the
inertial load of the rigid motion (:mod:`~reducedbasis.models.space_crane_motion`),
affine in ``12 N`` numbers of time: ``p(t) = P phi''(t)``, ``P = -M Phi``.
Time derivatives of ``K`` and ``p`` of any order are exact (Taylor series).

Examples
--------
>>> crane = SpaceCrane()
>>> crane.n, crane.geometry.n_bars, crane.mass.shape
(54, 54, (54, 54))
"""

from __future__ import annotations

from math import factorial

import numpy as np
import scipy.sparse as sp

from ..affine_terms import AffineLoad, AffineStiffness
from ..eigen import lowest_modes
from ..systems import SecondOrderSystem
from . import series, space_crane_stiffness
from .crane_parameters import _as_order, _as_scalar_time, _as_time
from .space_crane_geometry import LAB, SpaceCraneGeometry
from .space_crane_motion import body_numbers, body_series, body_shapes, joint_rates
from .space_crane_parameters import SpaceCraneParameters

__all__ = ["SpaceCrane", "SpaceCraneParameters"]

#: Least number of Taylor terms the series are cached with when derivatives are asked (as the planar
#: crane's), so that path derivatives of growing order at one time reuse one expansion.
MIN_SERIES_ORDER = 12
#: Orders up to this one (a time step's K and p = P phi'', one expansion for both) are expanded to it only.
STEPPING_ORDER = 2


class SpaceCrane:
    """The linearised space crane: geometry, matrices, load, LAB forces (module docstring).

    Parameters
    ----------
    parameters : SpaceCraneParameters, optional
        The defaults (``docs/models.md``) if not given.

    Attributes
    ----------
    parameters : SpaceCraneParameters
    geometry : SpaceCraneGeometry
        Nodes, DOF numbering, bars, LABs, bending springs and joints.
    n : int
        Number of free DOF.
    n_booms : int
        N, also the number of joints and of LABs.
    mass : scipy.sparse.csr_matrix, shape (n, n)
        Consistent bar masses and the payload (kg), constant.
    shapes : scipy.sparse.csr_matrix, shape (n, 12 N)
        ``Phi``: the rigid positions are ``Phi phi(t)``.
    load_vectors : ndarray, shape (n, 12 N)
        ``P = -M Phi`` (kg m): ``p(t) = P phi''(t)``.
    reference_directions : ndarray, shape (n_bars, 3)
        Every bar's unit direction in the straight configuration.
    """

    def __init__(self, parameters: SpaceCraneParameters | None = None) -> None:
        parameters = SpaceCraneParameters() if parameters is None else parameters
        if not isinstance(parameters, SpaceCraneParameters):
            raise ValueError(f"parameters must be a SpaceCraneParameters, got {type(parameters).__name__}")
        self.parameters = parameters
        self.geometry = geometry = SpaceCraneGeometry(parameters)
        self.n, self.n_booms = geometry.n, parameters.n_booms
        self.shapes = body_shapes(geometry)
        self.mass = self._mass()
        self.load_vectors = -(self.mass @ self.shapes).toarray()
        self._rigid_mass = -(self.shapes.T @ self.load_vectors)            # Phi^T M Phi (12 N x 12 N)
        self._build_stiffness_pattern()
        reference = geometry.reference
        bars = geometry.bars
        offsets = reference[bars[:, 1]] - reference[bars[:, 0]]
        self.reference_directions = offsets / np.linalg.norm(offsets, axis=1)[:, None]
        self._boom_bars = np.flatnonzero(geometry.bar_kind != LAB)
        self._lab_dofs = geometry.element_dofs(geometry.bars[geometry.labs])   # (N, 2, 3): start, end; -1 fixed
        self._lab_shapes = self._lab_shape_differences()
        self._series_cache: tuple = (None, -1, None, None)
        self._series_table: tuple = ({}, None, None, None)  # (index by time, rotations, translations, numbers)
        self._affine_stiffness: AffineStiffness | None = None

    # ------------------------------------------------------------- assembly
    def _mass(self) -> sp.csr_matrix:
        """``(m_e/6) [[2I, I], [I, 2I]]`` per element (lumped: ``(m_e/2) I`` at each end), the payload's share.

        The payload adds ``payload/3 I`` at each end node.
        """
        geometry = self.geometry
        start, end = (geometry.element_dofs(geometry.bars[:, side]) for side in (0, 1))
        weight = geometry.bar_mass[:, None] / 6.0 * np.ones(3)
        shares = (2, 2, 1, 1) if self.parameters.mass_matrix == "consistent" else (3, 3, 0, 0)
        rows, cols, values = [], [], []
        for first, second, share in zip((start, end, start, end), (start, end, end, start), shares):
            keep = (first >= 0) & (second >= 0)
            rows.append(first[keep])
            cols.append(second[keep])
            values.append((share * weight)[keep])
        payload = geometry.element_dofs(geometry.end_nodes).ravel()
        rows.append(payload)
        cols.append(payload)
        values.append(np.full(payload.size, self.parameters.payload / 3.0))
        mass = sp.coo_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(self.n, self.n)).tocsr()
        mass.sum_duplicates()
        mass.eliminate_zeros()  # (the lumped mass's couplings)
        return mass

    def _build_stiffness_pattern(self) -> None:
        """The CSR pattern of ``K``, the map from the bars' ``k_b g g^T`` entries to it, and the springs' part."""
        geometry, n = self.geometry, self.n
        # Bars: block (p, q) of bar b is sign * k_b G_b, G_b = g_b g_b^T; value index 9 b + 3 a + c.
        dofs = geometry.element_dofs(geometry.bars)                            # (n_bars, 2, 3)
        p, q, a, c = (x.ravel() for x in np.meshgrid(range(2), range(2), range(3), range(3), indexing="ij"))
        rows, cols = dofs[:, p, a], dofs[:, q, c]
        weights = np.where(p == q, 1.0, -1.0)[None, :] * geometry.bar_stiffness[:, None]
        value_index = 9 * np.arange(geometry.n_bars)[:, None] + (3 * a + c)[None, :]
        # Bending springs: block (p, q) of spring s is EI/h^3 d_p d_q I, d = (1, -2, 1).
        spring_dofs = geometry.element_dofs(geometry.bends)                    # (n_bends, 3, 3)
        d = np.array([1.0, -2.0, 1.0])
        p3, q3, a3 = (x.ravel() for x in np.meshgrid(range(3), range(3), range(3), indexing="ij"))
        spring_rows, spring_cols = spring_dofs[:, p3, a3], spring_dofs[:, q3, a3]
        spring_values = geometry.bend_stiffness[:, None] * (d[p3] * d[q3])[None, :]
        all_rows = np.concatenate([rows.ravel(), spring_rows.ravel()])
        all_cols = np.concatenate([cols.ravel(), spring_cols.ravel()])
        keep = (all_rows >= 0) & (all_cols >= 0)
        keys = all_rows[keep] * n + all_cols[keep]
        unique, position = np.unique(keys, return_inverse=True)
        self._k_indices = (unique % n).astype(np.int32)
        self._k_indptr = np.concatenate([[0], np.cumsum(np.bincount(unique // n, minlength=n))]).astype(np.int32)
        bar_entries = rows.size
        bar_keep, spring_keep = keep[:bar_entries], keep[bar_entries:]
        bar_position = position[: int(bar_keep.sum())]
        self._k_scatter = sp.csr_matrix((weights.ravel()[bar_keep], (bar_position, value_index.ravel()[bar_keep])),
                                        shape=(unique.size, 9 * geometry.n_bars))
        self._k_springs = np.bincount(position[int(bar_keep.sum()):], weights=spring_values.ravel()[spring_keep],
                                      minlength=unique.size)

    def spring_stiffness(self) -> sp.csr_matrix:
        """The bending springs' part of ``K`` (N/m): constant, on ``K``'s pattern."""
        return self._stiffness_from(np.zeros((self.geometry.n_bars, 3, 3)))

    def _stiffness_from(self, outer: np.ndarray, springs: bool = True) -> sp.csr_matrix:
        """``K`` from the bars' ``g g^T`` (n_bars, 3, 3), with the springs' constant part or without."""
        data = self._k_scatter @ outer.reshape(-1)
        if springs:
            data = data + self._k_springs
        return sp.csr_matrix((data, self._k_indices.copy(), self._k_indptr.copy()), shape=(self.n, self.n))

    # ------------------------------------------------------ rigid motion
    def body_numbers_series(self, t: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Normalised Taylor coefficients about ``t`` of the bodies and of ``phi``, cached per ``t``.

        Read from the table of :meth:`tabulate` where ``t`` is one of its times and
        ``order <= STEPPING_ORDER``; else computed, and kept for the last ``t``.

        Returns ``rotations`` (order + 1, N + 1, 3, 3), ``translations``
        (order + 1, N + 1, 3) and ``phi`` (order + 1, 12 N), read-only views of the cache.
        """
        t, order = _as_scalar_time(t), _as_order(order)
        index, rotations, translations, tabulated = self._series_table
        if order <= STEPPING_ORDER and t in index:
            j = index[t]
            return rotations[: order + 1, j], translations[: order + 1, j], tabulated[: order + 1, j]
        cached_t, cached_order, bodies, numbers = self._series_cache
        if cached_t != t or cached_order < order:
            terms = STEPPING_ORDER if order <= STEPPING_ORDER else max(order, MIN_SERIES_ORDER)
            rotations, translations = body_series(self.geometry, t, terms)
            bodies = (rotations[:, 0], translations[:, 0])
            numbers = body_numbers(*bodies)
            for array in (*bodies, numbers):  # handed out by reference: callers must not change them
                array.setflags(write=False)
            self._series_cache = (t, terms, bodies, numbers)
        return bodies[0][: order + 1], bodies[1][: order + 1], numbers[: order + 1]

    def tabulate(self, times) -> None:
        """Compute the bodies' series at every time of ``times`` in one call, for :meth:`body_numbers_series`.

        The series go to :data:`STEPPING_ORDER`, the same numbers bit for bit as
        one time at a time. An integrator asks for them (through its system's ``tabulate``) with its
        step times before stepping: vectorised over the times they cost about a
        thirtieth of one evaluation per time. The table holds the last call's times.

        Parameters
        ----------
        times : float or 1-D array
            Times (s), finite.
        """
        times = np.atleast_1d(_as_time(times, "times"))
        rotations, translations = body_series(self.geometry, times, STEPPING_ORDER)
        numbers = body_numbers(rotations, translations)
        for array in (rotations, translations, numbers):  # handed out by reference: callers must not change them
            array.setflags(write=False)
        self._series_table = ({float(t): j for j, t in enumerate(times)}, rotations, translations, numbers)

    def _phi(self, t, order: int) -> np.ndarray:
        """``phi^(order)`` at every time of ``t``: (12 N,) for a scalar, (n_t, 12 N) for an array."""
        times = _as_time(t)
        rotations, translations = body_series(self.geometry, times.ravel(), order)
        values = body_numbers(rotations[order], translations[order]) * float(factorial(order))
        return values[0] if times.ndim == 0 else values

    def rigid_positions(self, t) -> np.ndarray:
        """``x_r(q(t))`` of the free DOF (m): (n,) or (n, n_t)."""
        return self.shapes @ self._phi(t, 0).T

    def rigid_velocities(self, t) -> np.ndarray:
        """``x_r'(t)`` (m/s): (n,) or (n, n_t)."""
        return self.shapes @ self._phi(t, 1).T

    def rigid_accelerations(self, t) -> np.ndarray:
        """``x_r''(t)`` (m/s^2): (n,) or (n, n_t)."""
        return self.shapes @ self._phi(t, 2).T

    def rigid_jacobian(self, t: float) -> np.ndarray:
        """``R = d x_r / d theta`` at ``t`` (m/rad), shape (n, N): column k turns bodies k .. N about joint k."""
        rotations, translations, _ = self.body_numbers_series(t, 0)
        return self.shapes @ joint_rates(self.geometry, rotations[0], translations[0])

    def _node_positions(self, rotations: np.ndarray, translations: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """Positions (..., len(nodes), 3) of ``nodes`` for bodies (..., N + 1, 3, 3) and (..., N + 1, 3).

        Linear in the bodies, so Taylor coefficients of the bodies give those of the positions.
        """
        owner = self.geometry.owner[nodes]
        return translations[..., owner, :] + np.einsum("...nab,nb->...na", rotations[..., owner, :, :],
                                                       self.geometry.reference[nodes])

    # ------------------------------------------------------------ stiffness
    def _direction_series(self, t: float, order: int) -> np.ndarray:
        """Taylor coefficients of every bar's unit direction ``g_b`` about ``t``: (order + 1, n_bars, 3).

        A boom's bar turns with its boom, ``g = R_k g_ref``; a LAB's is ``d / |d|`` of its end nodes.
        """
        geometry = self.geometry
        rotations, _, _ = self.body_numbers_series(t, order)
        g = np.empty((order + 1, geometry.n_bars, 3))
        boom = self._boom_bars
        g[:, boom] = np.einsum("jnab,nb->jna", rotations[:, geometry.bar_owner[boom]],
                               self.reference_directions[boom])
        g[:, geometry.labs] = self.lab_direction_series(t, order)
        return g

    def lab_direction_series(self, t: float, order: int) -> np.ndarray:
        """Taylor coefficients of the LABs' unit directions ``d / |d|`` about ``t``: (order + 1, N, 3).

        ``d`` is a LAB's end node minus its start node, each on its own body.
        """
        geometry = self.geometry
        rotations, translations, _ = self.body_numbers_series(t, order)
        labs = geometry.labs
        d = (self._node_positions(rotations, translations, geometry.bars[labs, 1])
             - self._node_positions(rotations, translations, geometry.bars[labs, 0]))
        length = series.sqrt(np.sum(series.mul(d, d), axis=-1))
        return series.div(d, length[..., None])

    def stiffness(self, t: float) -> sp.csr_matrix:
        """``K(q(t))`` (N/m), sparse CSR, on the free DOF."""
        g = self._direction_series(_as_scalar_time(t), 0)[0]
        return self._stiffness_from(g[:, :, None] * g[:, None, :])

    def stiffness_derivative(self, t: float, order: int) -> sp.csr_matrix:
        """Exact ``d^order K / dt^order`` at ``t`` (N/(m s^order)), sparse CSR (the pattern of :meth:`stiffness`)."""
        t, order = _as_scalar_time(t), _as_order(order)
        if order == 0:
            return self.stiffness(t)
        g = self._direction_series(t, order)
        outer = series.mul(g[:, :, :, None], g[:, :, None, :])[order] * float(factorial(order))
        return self._stiffness_from(outer, springs=False)

    # ------------------------------------------------------------------ load
    def load(self, t) -> np.ndarray:
        """``p(t) = -M x_r''(t) = P phi''(t)`` (N): (n,) or (n, n_t)."""
        return self.load_vectors @ self._phi(t, 2).T

    def _load_weight_series(self, t, order: int) -> np.ndarray:
        """Normalised Taylor coefficients of ``phi''`` about ``t``: (order + 1, 12 N)."""
        _, _, numbers = self.body_numbers_series(t, order + 2)
        j = np.arange(order + 1)[:, None]
        return (j + 2) * (j + 1) * numbers[2:]

    def load_derivative(self, t: float, order: int) -> np.ndarray:
        """Exact ``d^order p / dt^order = P phi^(order + 2)`` (N/s^order)."""
        t, order = _as_scalar_time(t), _as_order(order)
        return self.load_vectors @ (self._load_weight_series(t, order)[order] * float(factorial(order)))

    # ------------------------------------------------------------ LAB forces
    def rigid_lab_vectors(self, t) -> np.ndarray:
        """LAB k's end minus its start in the rigid configuration (m), at each time of ``t``: (n_t, N, 3).

        Their lengths are the commanded LAB lengths, at which the rigid configuration is stress-free.
        """
        rotations, translations = body_series(self.geometry, np.atleast_1d(_as_time(t)), 0)
        return self._lab_vectors_of(rotations[0], translations[0])

    def _lab_vectors_of(self, rotations: np.ndarray, translations: np.ndarray) -> np.ndarray:
        """LAB k's end minus its start (m) for bodies (n_t, N + 1, 3, 3), (n_t, N + 1, 3): (n_t, N, 3)."""
        bars = self.geometry.bars[self.geometry.labs]
        return (self._node_positions(rotations, translations, bars[:, 1])
                - self._node_positions(rotations, translations, bars[:, 0]))

    def _lab_directions(self, t) -> np.ndarray:
        """Unit directions of the LABs at each time of ``t``: (n_t, N, 3)."""
        rotations, translations = body_series(self.geometry, np.atleast_1d(_as_time(t)), 0)
        return self._lab_directions_of(rotations[0], translations[0])

    def _lab_directions_of(self, rotations: np.ndarray, translations: np.ndarray) -> np.ndarray:
        """Unit directions of the LABs for bodies as in :meth:`_lab_vectors_of`: (n_t, N, 3)."""
        d = self._lab_vectors_of(rotations, translations)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def _lab_shape_differences(self) -> np.ndarray:
        """``Phi``'s rows at each LAB's end node minus those at its start node: (N, 3, 12 N).

        ``G Phi`` row k is ``g_k^T`` times block k (a fixed node's rows are zero).
        """
        dofs = self._lab_dofs
        rows = np.zeros(dofs.shape + (self.shapes.shape[1],))
        keep = dofs >= 0
        rows[keep] = self.shapes[dofs[keep]].toarray()
        return rows[:, 1] - rows[:, 0]

    def lab_matrix(self, t: float) -> sp.csr_matrix:
        """``G`` (N, n): row k is LAB k's length gradient ``g^T`` at its end node, ``-g^T`` at its start."""
        g = self._lab_directions(_as_scalar_time(t))[0]
        dofs = self._lab_dofs
        values = np.stack([-g, g], axis=1)
        rows = np.broadcast_to(np.arange(self.n_booms)[:, None, None], dofs.shape)
        keep = dofs >= 0
        return sp.csr_matrix((values[keep], (rows[keep], dofs[keep])), shape=(self.n_booms, self.n))

    def _columns(self, t, array, name: str, rows: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``t`` as one time per column of ``array`` (rows,) or (rows, n_t), both checked (rows: n by default)."""
        rows = self.n if rows is None else rows
        array = np.asarray(array, dtype=float)
        if array.ndim not in (1, 2) or array.shape[0] != rows or not np.all(np.isfinite(array)):
            raise ValueError(f"{name} must be a finite array of shape ({rows},) or ({rows}, n_t), "
                             f"got shape {array.shape}")
        columns = array.reshape(rows, -1)
        times = np.broadcast_to(np.asarray(t, dtype=float), (columns.shape[1],)) if np.ndim(t) == 0 \
            else np.asarray(t, dtype=float)
        if times.shape != (columns.shape[1],) or not np.all(np.isfinite(times)):
            raise ValueError(f"t must be a finite time or one per column of {name} ({columns.shape[1]}), got {t!r}")
        return times, columns

    def lab_forces(self, t, u) -> np.ndarray:
        """Constitutive LAB forces ``tau_k = k_LAB g_k . (u_end - u_start)`` (N, tension positive).

        ``u`` (m): (n,) with a scalar ``t``, or (n, n_t) with one time per column (or one for all).
        """
        times, columns = self._columns(t, u, "u")
        g = self._lab_directions(times)                                                   # (n_t, N, 3)
        dofs = self._lab_dofs
        padded = np.vstack([columns, np.zeros((1, columns.shape[1]))])                    # row -1: a fixed node
        stretch = padded[dofs[:, 1]] - padded[dofs[:, 0]]                                 # (N, 3, n_t)
        tau = self.geometry.bar_stiffness[self.geometry.labs][:, None] * np.einsum("tka,kat->kt", g, stretch)
        return tau[:, 0] if np.ndim(u) == 1 else tau

    def lab_forces_from_upper(self, t, acceleration, basis=None) -> np.ndarray:
        """LAB forces from the upper partition: ``(G R)^T tau = -R^T M (u'' + x_r'')``, ``G R`` diagonal.

        ``acceleration`` is the flexible ``u''`` (m/s^2), shaped as ``u`` of
        :meth:`lab_forces`; with ``basis`` ``Q`` (n, m) it is reduced, ``c''``
        (m,) or (m, n_t) with ``u'' = Q c''``. ``R = Phi J(t)`` with
        ``J = d phi / d theta`` (12 N x N) and ``Phi^T M = -P^T``, so only
        ``P^T Q`` (or ``P^T u''``) is n-sized, formed once per call: the
        reduced route costs ``O(m N)`` per time.
        """
        rows = self.n if basis is None else np.shape(basis)[1]
        times, columns = self._columns(t, acceleration, "acceleration", rows=rows)
        projected = self.load_vectors.T if basis is None else self.load_vectors.T @ np.asarray(basis, dtype=float)
        body_inertia = -(projected @ columns)                            # Phi^T M u'', (12 N, n_t)
        rigid_inertia = self._rigid_mass @ self._phi(times, 2).T         # Phi^T M x_r''
        rotations, translations = body_series(self.geometry, times, 0)
        rates = joint_rates(self.geometry, rotations[0], translations[0])                 # J (n_t, 12 N, N)
        rhs = -np.einsum("tbk,bt->kt", rates, body_inertia + rigid_inertia)
        g = self._lab_directions_of(rotations[0], translations[0])
        lever = np.einsum("tka,kab,tbk->kt", g, self._lab_shapes, rates)                  # diag(G R)
        tau = rhs / lever
        return tau[:, 0] if np.ndim(acceleration) == 1 else tau

    # -------------------------------------------------------------- outputs
    def tip_rows(self) -> np.ndarray:
        """``Y`` (3, n): the end effector's deflection, the mean of the last frame's three nodes' (m)."""
        rows = np.zeros((3, self.n))
        dofs = self.geometry.element_dofs(self.geometry.end_nodes)                       # (3 nodes, 3)
        for a in range(3):
            rows[a, dofs[:, a]] = 1.0 / 3.0
        return rows

    def tip_displacement(self, u) -> np.ndarray | float:
        """``||Y u||`` (m) for ``u`` (n,) or (n, n_t)."""
        u = np.asarray(u, dtype=float)
        if u.ndim not in (1, 2) or u.shape[0] != self.n or not np.all(np.isfinite(u)):
            raise ValueError(f"u must be a finite array of shape ({self.n},) or ({self.n}, n_t), got shape {u.shape}")
        tip = np.linalg.norm(self.tip_rows() @ u, axis=0)
        return float(tip) if u.ndim == 1 else tip

    def first_period(self) -> float:
        """The period ``2 pi / omega_1`` (s) of the lowest mode of the straight crane (``K(0)``, ``M``)."""
        eigenvalues = lowest_modes(self.stiffness(0.0), self.mass, 1, vectors=False)
        return float(2 * np.pi / np.sqrt(eigenvalues[0]))

    # --------------------------------------------------------------- system
    def affine_load(self) -> AffineLoad:
        """``p(t) = P phi''(t)`` as affine terms, with the exact series of ``phi''``."""
        def weights(t):
            return self._load_weight_series(t, 0)[0]

        def many(times):
            return self._phi(np.asarray(times, dtype=float), 2)

        return AffineLoad(self.load_vectors, weights, weight_series=self._load_weight_series, weights_many=many,
                          tabulate=self.tabulate)

    def affine_stiffness(self) -> AffineStiffness:
        """``K(q(t))`` as affine terms: 45 per boom turning with it, one per LAB, the springs constant.

        Its projections cost ``O(m^2)`` per evaluation, nothing of ``n``
        (:mod:`~reducedbasis.models.space_crane_stiffness`). The matrices are
        built once per crane; each call hands out a copy with caches of its own.
        """
        if self._affine_stiffness is None:
            self._affine_stiffness = space_crane_stiffness.affine_stiffness(self)
        return self._affine_stiffness.with_functions()

    def system(self) -> SecondOrderSystem:
        """``M u'' + K(q(t)) u = p(t)`` at rest at ``t = 0``: the affine ``K`` and ``p``, their exact derivatives."""
        return SecondOrderSystem(self.mass, self.affine_stiffness(), self.affine_load())

    def __repr__(self) -> str:
        p = self.parameters
        return f"SpaceCrane(n_booms={p.n_booms}, bays={p.bays}, segments={p.segments}, n={self.n})"
