"""The planar adaptive space crane of Das, Utku & Wada (1990), linearised.

The model is the project's (``docs/models.md``): N triangular
truss sections hinged at the bottom nodes, one length-adjustable bar (LAB) per
section on the top chord, equal bar mass and stiffness, no gravity, no
damping. The section angles ``q(t)`` are prescribed; the flexible deflection
``u = x - x_r(q(t))`` obeys the lower partition (paper Eq. 35)

    M u'' + K(q(t)) u = p(t) := -M x_r''(t),   u(0) = 0,  u'(0) = 0,

and the LAB forces (the inverse-dynamics output) follow from ``u``.

Geometry and numbering (all lengths in m):

* nodes ``B_k = (k a, 0)`` and ``T_k = (k a, h)``, k = 0..N; ``B_0``, ``T_0``
  are fixed. Internally node ``B_k`` has index ``2k`` and ``T_k`` index
  ``2k + 1``.
* free DOF: nodes ``B_1, T_1, B_2, T_2, ...``, each ``(x, y)``; n = 4N. Free
  DOF ``i`` is global DOF ``i + 4``. The end node is ``T_N`` (the last two DOF).
* bars, four per section k = 1..N, in this order: ``B_{k-1}B_k`` (bottom),
  ``B_kT_k`` (vertical), ``B_{k-1}T_k`` (diagonal), ``T_{k-1}T_k`` (LAB k).

Time derivatives of ``K(q(t))`` and ``p(t)`` of any order are exact: the
angles are entire functions of time, and every quantity is propagated as a
truncated Taylor series (:mod:`reducedbasis.models.series`).

Examples
--------
>>> crane = Crane()
>>> crane.n, crane.n_sections, crane.mass.shape
(8, 2, (8, 8))
>>> system = crane.system()
>>> system.n, system.time_invariant
(8, False)
"""

from __future__ import annotations

from math import factorial

import numpy as np
import scipy.sparse as sp

from ..systems import SecondOrderSystem
from . import series
from .crane_affine import crane_affine_terms
from .crane_kinematics import MIN_SERIES_ORDER, RigidMotion
from .crane_parameters import CraneParameters, _as_order, _as_scalar_time, _as_time, angles

__all__ = [
    "CraneParameters",
    "Crane",
    "crane_system",
    "angles",
]

# ------------------------------------------------------------------- model
class Crane(RigidMotion):
    """The linearised planar crane: geometry, matrices, loads, LAB forces.

    Its rigid motion ``x_r(q(t))`` and the joint Jacobian are those of
    :class:`~reducedbasis.models.crane_kinematics.RigidMotion`.

    Parameters
    ----------
    parameters : CraneParameters, optional
        Model parameters; the paper case by default.

    Attributes
    ----------
    parameters : CraneParameters
    n_sections : int
        N.
    n : int
        Number of free DOF, 4N.
    n_bars : int
        4N bars (LABs included).
    bar_nodes : ndarray of int, shape (n_bars, 2)
        Start and end node of each bar (node ``B_k`` = ``2k``, ``T_k`` = ``2k+1``).
    lab_bars : ndarray of int, shape (N,)
        Bar index of LAB k (k = 1..N).
    reference_lengths : ndarray, shape (n_bars,)
        Bar lengths in the straight reference configuration (m).
    reference_positions : ndarray, shape (n,)
        Free nodal coordinates of the straight configuration (m).
    incidence : scipy.sparse.csr_matrix, shape (n, 2 n_bars)
        Maps bar b's unit vector ``(g_x, g_y)`` (columns ``2b, 2b+1``) to the
        gradient of its length, ``dl_b/dx = incidence[:, 2b:2b+2] @ g``.
    mass : scipy.sparse.csr_matrix, shape (n, n)
        Constant consistent mass matrix ``M`` (kg).
    """

    def __init__(self, parameters: CraneParameters | None = None) -> None:
        if parameters is None:
            parameters = CraneParameters()
        if not isinstance(parameters, CraneParameters):
            raise ValueError(
                f"parameters must be a CraneParameters instance, got {type(parameters).__name__}"
            )
        self.parameters = parameters
        n_sections = parameters.n_sections
        self.n_sections = n_sections
        self.n = 4 * n_sections
        self.n_bars = 4 * n_sections
        a, h = parameters.bay_length, parameters.depth
        self._a = a
        self._offset_top = complex(a, h)
        self._alpha = np.asarray(parameters.amplitudes, dtype=float)
        self._alpha_cumulative = np.cumsum(self._alpha)

        k = np.arange(1, n_sections + 1)
        b_prev, b_k, t_prev, t_k = 2 * (k - 1), 2 * k, 2 * (k - 1) + 1, 2 * k + 1
        self.bar_nodes = np.stack(
            [
                np.stack([b_prev, b_k], axis=1),
                np.stack([b_k, t_k], axis=1),
                np.stack([b_prev, t_k], axis=1),
                np.stack([t_prev, t_k], axis=1),
            ],
            axis=1,
        ).reshape(-1, 2)
        self.lab_bars = 4 * (k - 1) + 3
        self._bar_start = self.bar_nodes[:, 0]
        self._bar_end = self.bar_nodes[:, 1]

        straight = self._rigid_nodes(np.asarray(0.0), 0, straight=True)
        self.reference_positions = self._node_dofs(straight)
        self.reference_lengths = np.abs(
            straight[self._bar_end] - straight[self._bar_start]
        )
        self._build_patterns()
        self._series_cache: dict[str, tuple[float, int, np.ndarray]] = {}

    # ------------------------------------------------------------- assembly
    def _bar_dofs(self) -> np.ndarray:
        """Free DOF of each bar's ends, shape (n_bars, 4); -1 marks fixed."""
        start, end = self._bar_start, self._bar_end
        dofs = np.stack([2 * start, 2 * start + 1, 2 * end, 2 * end + 1], axis=1) - 4
        return np.where(dofs >= 0, dofs, -1)

    def _build_patterns(self) -> None:
        n, n_bars = self.n, self.n_bars
        dofs = self._bar_dofs()
        local_row, local_col = (x.ravel() for x in np.meshgrid(range(4), range(4), indexing="ij"))
        rows = dofs[:, local_row]
        cols = dofs[:, local_col]
        keep = (rows >= 0) & (cols >= 0)
        same_end = (local_row // 2) == (local_col // 2)
        same_component = (local_row % 2) == (local_col % 2)
        bar = np.broadcast_to(np.arange(n_bars)[:, None], rows.shape)

        # Stiffness: k_b * [[S, -S], [-S, S]], S = [[gx^2, gx gy], [gx gy, gy^2]].
        kind = (local_row % 2) + (local_col % 2)  # 0: xx, 1: xy, 2: yy
        sign = np.where(same_end, 1.0, -1.0)
        keys = rows[keep].astype(np.int64) * n + cols[keep]
        unique_keys, position = np.unique(keys, return_inverse=True)
        self._k_indices = (unique_keys % n).astype(np.int32)
        row_counts = np.bincount(unique_keys // n, minlength=n)
        self._k_indptr = np.concatenate([[0], np.cumsum(row_counts)]).astype(np.int32)
        value_index = (3 * bar + kind[None, :])[keep]
        weights = np.broadcast_to(sign * self.parameters.bar_stiffness, rows.shape)[keep]
        self._k_scatter = sp.csr_matrix(
            (weights, (position, value_index)), shape=(unique_keys.size, 3 * n_bars)
        )

        # Consistent mass: (m_b / 6) [[2I, I], [I, 2I]], orientation-free.
        mass_keep = keep & same_component[None, :]
        mass_values = np.broadcast_to(
            np.where(same_end, 2.0, 1.0) * self.parameters.bar_mass / 6.0, rows.shape
        )[mass_keep]
        mass = sp.coo_matrix(
            (mass_values, (rows[mass_keep], cols[mass_keep])), shape=(n, n)
        ).tocsr()
        mass.sum_duplicates()
        mass.sort_indices()
        self.mass = mass

        # Incidence: dl_b/dx = -g at the start node, +g at the end node.
        inc_rows = dofs.ravel()
        inc_cols = (2 * np.arange(n_bars)[:, None] + np.array([0, 1, 0, 1])[None, :]).ravel()
        inc_vals = np.tile([-1.0, -1.0, 1.0, 1.0], n_bars)
        inc_keep = inc_rows >= 0
        self.incidence = sp.csr_matrix(
            (inc_vals[inc_keep], (inc_rows[inc_keep], inc_cols[inc_keep])),
            shape=(n, 2 * n_bars),
        )

        # LAB rows of the compatibility matrix (pattern; values depend on t).
        lab_dofs = dofs[self.lab_bars]  # (N, 4)
        lab_keep = lab_dofs >= 0
        self._g_rows = np.broadcast_to(np.arange(self.n_sections)[:, None], lab_dofs.shape)[lab_keep]
        self._g_cols = lab_dofs[lab_keep]
        self._g_keep = lab_keep
        self._g_sign = np.array([-1.0, -1.0, 1.0, 1.0])

    # --------------------------------------------------------- bar geometry
    def bar_vectors(self, positions) -> np.ndarray:
        """Complex bar vectors ``x_end - x_start`` for free-DOF positions.

        Parameters
        ----------
        positions : array_like, shape (n,) or (n, n_t)
            Absolute free nodal coordinates (m).

        Returns
        -------
        ndarray of complex, shape (n_bars,) or (n_bars, n_t)
        """
        positions = np.asarray(positions, dtype=float)
        if positions.shape[:1] != (self.n,) or positions.ndim > 2:
            raise ValueError(
                f"positions must have shape ({self.n},) or ({self.n}, n_t), got {positions.shape}"
            )
        nodes = np.empty((2 * self.n_sections + 2,) + positions.shape[1:], dtype=complex)
        nodes[0] = 0.0
        nodes[1] = 1j * self.parameters.depth
        nodes[2:] = self._dof_nodes(positions)
        return nodes[self._bar_end] - nodes[self._bar_start]

    def rigid_lab_lengths(self, t) -> np.ndarray:
        """LAB lengths ``l_k(x_r(q(t)))`` (m), shape (N,) or (N, n_t)."""
        nodes = self._rigid_nodes(_as_time(t), 0)
        return np.abs(nodes[3::2] - nodes[1:-1:2])

    # ------------------------------------------------------------ stiffness
    def _stiffness_from_values(self, values: np.ndarray) -> sp.csr_matrix:
        data = self._k_scatter @ values.reshape(-1)
        return sp.csr_matrix(
            (data, self._k_indices.copy(), self._k_indptr.copy()), shape=(self.n, self.n)
        )

    def stiffness(self, t: float) -> sp.csr_matrix:
        """``K(q(t)) = sum_b k_b g_b g_b^T`` on the free DOF (N/m), sparse CSR.

        Parameters
        ----------
        t : float
            Time (s).
        """
        t = np.asarray(_as_scalar_time(t))
        nodes = self._rigid_nodes(t, 0)
        d = nodes[self._bar_end] - nodes[self._bar_start]
        g = d / np.abs(d)
        values = np.stack([g.real**2, g.real * g.imag, g.imag**2], axis=1)
        return self._stiffness_from_values(values)

    def _stiffness_series(self, t: float, order: int) -> np.ndarray:
        """Taylor coefficients of the CSR data of K about ``t``, (order+1, nnz)."""
        cached = self._series_cache.get("stiffness")
        if cached is not None and cached[0] == t and cached[1] >= order:
            return cached[2][: order + 1]
        terms = max(order, MIN_SERIES_ORDER)
        nodes = self._rigid_series(t, terms)
        d = nodes[:, self._bar_end] - nodes[:, self._bar_start]
        # g g^T from w = g^2 = d / conj(d) (complex):  gx^2 = (1 + Re w)/2,
        # gx gy = Im w / 2, gy^2 = (1 - Re w)/2; conj(d) is the series of the
        # conjugate because x and y are real functions of real t.
        w = series.div(d, np.conj(d))
        values = np.empty((terms + 1, self.n_bars, 3))
        values[:, :, 0] = 0.5 * w.real
        values[:, :, 1] = 0.5 * w.imag
        values[:, :, 2] = -0.5 * w.real
        values[0, :, 0] += 0.5
        values[0, :, 2] += 0.5
        data = (self._k_scatter @ values.reshape(terms + 1, -1).T).T
        data.setflags(write=False)
        self._series_cache["stiffness"] = (t, terms, data)
        return data

    def stiffness_derivative(self, t: float, order: int) -> sp.csr_matrix:
        """Exact ``d^order K(q(t)) / dt^order`` (N/(m s^order)), sparse CSR.

        Computed from the truncated Taylor series of the assembly about ``t``
        (cached per ``t``, so successive orders at one time are cheap); same
        sparsity pattern as :meth:`stiffness`.

        Parameters
        ----------
        t : float
            Time (s).
        order : int
            Derivative order >= 0 (0 returns ``K(t)``).
        """
        t = np.asarray(_as_scalar_time(t))
        order = _as_order(order)
        if order == 0:
            return self.stiffness(t)
        data = self._stiffness_series(float(t), order)[order] * float(factorial(order))
        return sp.csr_matrix(
            (data, self._k_indices.copy(), self._k_indptr.copy()), shape=(self.n, self.n)
        )

    def stiffness_taylor(self, t: float, order: int) -> list[sp.csr_matrix]:
        """Normalised Taylor coefficients ``K^(j)(t) / j!``, j = 0..order."""
        t = _as_scalar_time(t)
        order = _as_order(order)
        data = self._stiffness_series(t, order)
        return [
            sp.csr_matrix(
                (data[j].copy(), self._k_indices.copy(), self._k_indptr.copy()),
                shape=(self.n, self.n),
            )
            for j in range(order + 1)
        ]

    # ------------------------------------------------------------------ load
    def load(self, t) -> np.ndarray:
        """``p(t) = -M x_r''(t)`` (N).

        Parameters
        ----------
        t : float or array_like, shape (n_t,)
            Time (s).

        Returns
        -------
        ndarray, shape (n,) or (n, n_t)
        """
        return -(self.mass @ self.rigid_accelerations(t))

    def load_derivative(self, t: float, order: int) -> np.ndarray:
        """Exact ``d^order p / dt^order = -M x_r^(order + 2)`` (N/s^order).

        Parameters
        ----------
        t : float
            Time (s).
        order : int
            Derivative order >= 0.

        Returns
        -------
        ndarray, shape (n,)
        """
        t = np.asarray(_as_scalar_time(t))
        order = _as_order(order)
        if order == 0:
            return self.load(t)
        return -(self.mass @ self.rigid_derivative(float(t), order + 2))

    # ------------------------------------------------------------ LAB forces
    def lab_matrix(self, t: float) -> sp.csr_matrix:
        """``G``: the LAB rows ``g_{LAB k}^T`` of the compatibility matrix.

        Shape (N, n), sparse CSR (dimensionless).
        """
        t = np.asarray(_as_scalar_time(t))
        nodes = self._rigid_nodes(t, 0)
        d = nodes[self._bar_end[self.lab_bars]] - nodes[self._bar_start[self.lab_bars]]
        g = d / np.abs(d)
        values = np.stack([g.real, g.imag, g.real, g.imag], axis=1) * self._g_sign
        return sp.csr_matrix(
            (values[self._g_keep], (self._g_rows, self._g_cols)), shape=(self.n_sections, self.n)
        )

    def _time_and_columns(self, t, array: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
        array = np.asarray(array, dtype=float)
        if array.ndim not in (1, 2) or array.shape[0] != self.n:
            raise ValueError(
                f"{name} must have shape ({self.n},) or ({self.n}, n_t), got {array.shape}"
            )
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name} must be finite")
        t = _as_time(t)
        if array.ndim == 1:
            if t.ndim != 0:
                raise ValueError(f"t must be a scalar for a single {name} vector, got shape {t.shape}")
        else:
            if t.ndim == 0:
                t = np.full(array.shape[1], float(t))
            elif t.shape != array.shape[1:]:
                raise ValueError(
                    f"t must have shape ({array.shape[1]},) to match {name}, got {t.shape}"
                )
        return t, array

    def lab_forces(self, t, u) -> np.ndarray:
        """Constitutive LAB forces ``tau = k_b G(q(t)) u`` (N, tension positive).

        Parameters
        ----------
        t : float or array_like, shape (n_t,)
            Time(s) of the deflections (a scalar applies to every column).
        u : array_like, shape (n,) or (n, n_t)
            Flexible deflections (m), time as the last axis.

        Returns
        -------
        ndarray, shape (N,) or (N, n_t)
        """
        t, u = self._time_and_columns(t, u, "u")
        nodes = self._rigid_nodes(t, 0)
        top = nodes[1::2]
        d = top[1:] - top[:-1]
        g = d / np.abs(d)
        u_top = np.zeros(top.shape, dtype=complex)
        u_top[1:] = self._dof_nodes(u)[1::2]
        stretch = np.real(np.conj(g) * (u_top[1:] - u_top[:-1]))
        return self.parameters.bar_stiffness * stretch

    def lab_forces_from_upper(self, t, acceleration) -> np.ndarray:
        """LAB forces from the upper partition (moment balance about the joints).

        Solves ``(G R)^T tau = -R^T M (u'' + x_r'')``, G R diagonal (N).

        Parameters
        ----------
        t : float or array_like, shape (n_t,)
            Time(s) (s); a scalar applies to every column.
        acceleration : array_like, shape (n,) or (n, n_t)
            Flexible accelerations ``u''`` (m/s^2), time as the last axis.

        Returns
        -------
        ndarray, shape (N,) or (N, n_t)
        """
        t, acceleration = self._time_and_columns(t, acceleration, "acceleration")
        nodes = self._rigid_nodes(t, 0)
        force = self.mass @ (acceleration + self.rigid_accelerations(t))
        rhs = -self._jacobian_transpose_apply(nodes, force)
        top = nodes[1::2]
        d = top[1:] - top[:-1]
        g = d / np.abs(d)
        lever = nodes[3::2] - nodes[0:-2:2]  # T_k - B_{k-1}
        diagonal = np.real(np.conj(g) * (-1j * lever))  # (G R)_kk
        return rhs / diagonal

    # -------------------------------------------------------------- outputs
    def tip_displacement(self, u) -> np.ndarray | float:
        """Tip displacement ``||u_{T_N}||`` (m).

        Parameters
        ----------
        u : array_like, shape (n,) or (n, n_t)

        Returns
        -------
        float or ndarray, shape (n_t,)
        """
        u = np.asarray(u, dtype=float)
        if u.ndim not in (1, 2) or u.shape[0] != self.n:
            raise ValueError(f"u must have shape ({self.n},) or ({self.n}, n_t), got {u.shape}")
        tip = np.hypot(u[-2], u[-1])
        return float(tip) if u.ndim == 1 else tip

    def tip_rows(self) -> np.ndarray:
        """The rows ``Y`` (2, n) of the tip node: :meth:`tip_displacement` is ``||Y u||``."""
        rows = np.zeros((2, self.n))
        rows[0, -2] = rows[1, -1] = 1.0
        return rows

    def system(self) -> SecondOrderSystem:
        """The lower-partition system ``M u'' + K(q(t)) u = p(t)``, at rest at t = 0.

        ``K(q(t))`` and ``p(t)`` are evaluated through their affine
        decomposition (:func:`~reducedbasis.models.crane_affine.crane_affine_terms`):
        a right-hand side costs ``O(nnz + changing bars)`` and a projection
        is computed once per basis. :meth:`stiffness` and :meth:`load`, the
        bar-by-bar assembly, are the independent check.
        """
        stiffness, load = crane_affine_terms(self)
        return SecondOrderSystem(mass=self.mass, stiffness=stiffness, load=load,
                                 u0=np.zeros(self.n), v0=np.zeros(self.n), t0=0.0)

    def __repr__(self) -> str:
        return f"Crane(n_sections={self.n_sections}, n={self.n})"


def crane_system(parameters: CraneParameters | None = None) -> SecondOrderSystem:
    """The lower-partition :class:`~reducedbasis.systems.SecondOrderSystem` of the crane.

    The crane has ``parameters`` (the paper case by default).

    Use :class:`Crane` directly to also get LAB forces and tip displacements.
    """
    return Crane(parameters).system()
