"""The crane's rigid motion: node positions ``x_r(q(t))``, their derivatives and the joint Jacobian.

:class:`RigidMotion` is the kinematics half of
:class:`~reducedbasis.models.crane.Crane` (which sets the geometry it reads:
``n``, ``n_sections``, ``parameters`` and the private ``_a``,
``_offset_top``, ``_alpha``, ``_alpha_cumulative``, ``_series_cache``).
Node coordinates are complex numbers ``x + i y``; node ``B_k`` is row
``2k``, ``T_k`` row ``2k + 1``.
"""

from __future__ import annotations

from math import factorial

import numpy as np

from . import series
from .crane_parameters import _as_order, _as_scalar_time, _as_time, _cos_shift, angles

__all__ = ["MIN_SERIES_ORDER", "RigidMotion"]

#: Least number of Taylor terms the crane's series are cached with.
MIN_SERIES_ORDER = 12


class RigidMotion:
    """The rigid motion of the crane's sections (module docstring)."""

    # ----------------------------------------------------------- kinematics
    def section_rotations(self, t, order: int = 0) -> np.ndarray:
        """Absolute section rotations ``theta_k = sum_{i<=k} (pi/2 - q_i)`` (rad).

        Parameters
        ----------
        t : float or array_like, shape (n_t,)
            Time (s).
        order : int
            Time-derivative order (rad/s^order).

        Returns
        -------
        ndarray, shape (N,) or (N, n_t)
        """
        t = _as_time(t)
        order = _as_order(order)
        cumulative = self._alpha_cumulative.reshape((-1,) + (1,) * t.ndim)
        if order == 0:
            return -cumulative * (1.0 - np.cos(np.pi * t))
        return cumulative * np.pi**order * _cos_shift(np.pi * t, order)

    def angles(self, t, order: int = 0) -> np.ndarray:
        """Prescribed joint angles ``q(t)`` or their derivatives; see :func:`angles`."""
        return angles(t, self._alpha, order)

    def _rigid_nodes(self, t: np.ndarray, order: int, straight: bool = False) -> np.ndarray:
        """Complex node coordinates ``x + i y`` of all 2N + 2 nodes, or a time derivative of them.

        ``order`` 0, 1 or 2: the coordinates or their first or second time derivative, by the
        rigid-rotation recursion.

        Shape (2N + 2,) + t.shape; node ``B_k`` is row ``2k``, ``T_k`` row ``2k+1``.
        """
        n_sections = self.n_sections
        tshape = t.shape
        cumulative = self._alpha_cumulative.reshape((-1,) + (1,) * t.ndim)
        if straight:
            unit = np.ones((n_sections,) + tshape, dtype=complex)
        else:
            cos_pi_t = np.cos(np.pi * t)
            unit = np.exp(-1j * cumulative * (1.0 - cos_pi_t))  # e^{i theta_k}
        if order == 0:
            factor = 1.0
        elif order == 1:
            factor = -1j * np.pi * cumulative * np.sin(np.pi * t)  # i theta'
        elif order == 2:
            rate = -np.pi * cumulative * np.sin(np.pi * t)  # theta'
            factor = -1j * np.pi**2 * cumulative * cos_pi_t - rate**2  # i theta'' - theta'^2
        else:  # pragma: no cover - internal use only
            raise ValueError(f"order must be 0, 1 or 2, got {order}")
        rotating = factor * unit  # d^order/dt^order of e^{i theta_k}
        nodes = np.zeros((2 * n_sections + 2,) + tshape, dtype=complex)
        bottom = np.cumsum(self._a * rotating, axis=0)
        nodes[2::2] = bottom
        nodes[3::2] = self._offset_top * rotating
        nodes[5::2] += bottom[:-1]
        if order == 0:
            nodes[1] = 1j * self.parameters.depth
        return nodes

    def _node_dofs(self, nodes: np.ndarray) -> np.ndarray:
        """Free DOF vector (n, ...) from complex nodes (2N + 2, ...)."""
        free = nodes[2:]
        out = np.empty((self.n,) + free.shape[1:])
        out[0::2] = free.real
        out[1::2] = free.imag
        return out

    def _dof_nodes(self, vector: np.ndarray) -> np.ndarray:
        """Complex free-node values (2N, ...) from a DOF vector (n, ...)."""
        return vector[0::2] + 1j * vector[1::2]

    def rigid_positions(self, t) -> np.ndarray:
        """Rigid configuration ``x_r(q(t))`` (m), free DOF.

        Parameters
        ----------
        t : float or array_like, shape (n_t,)
            Time (s).

        Returns
        -------
        ndarray, shape (n,) or (n, n_t)
        """
        return self._node_dofs(self._rigid_nodes(_as_time(t), 0))

    def rigid_velocities(self, t) -> np.ndarray:
        """Rigid velocities ``dx_r/dt`` (m/s), by the rigid-rotation recursion.

        ``v_node = v_joint + theta'_k J r`` with r the offset from the section's
        joint and J the 90 degree counter-clockwise rotation. Shapes as
        :meth:`rigid_positions`.
        """
        return self._node_dofs(self._rigid_nodes(_as_time(t), 1))

    def rigid_accelerations(self, t) -> np.ndarray:
        """Rigid accelerations ``d^2x_r/dt^2`` (m/s^2).

        Computed by the recursion ``a_node = a_joint + theta''_k J r - theta'_k^2 r``.
        Shapes as :meth:`rigid_positions`.
        """
        return self._node_dofs(self._rigid_nodes(_as_time(t), 2))

    def _rigid_series(self, t: float, order: int) -> np.ndarray:
        """Normalised Taylor coefficients of the complex node coordinates about ``t``.

        Shape (order + 1, 2N + 2).
        """
        cached = self._series_cache.get("nodes")
        if cached is not None and cached[0] == t and cached[1] >= order:
            return cached[2][: order + 1]
        terms = max(order, MIN_SERIES_ORDER + 2)
        cosine = series.cos_pi_series(t, terms)
        theta = self._alpha_cumulative[None, :] * cosine[:, None]
        theta[0] = -self._alpha_cumulative * (1.0 - cosine[0])
        unit = series.exp(1j * theta)  # (terms + 1, N)
        nodes = np.zeros((terms + 1, 2 * self.n_sections + 2), dtype=complex)
        bottom = np.cumsum(self._a * unit, axis=1)
        nodes[:, 2::2] = bottom
        nodes[:, 3::2] = self._offset_top * unit
        nodes[:, 5::2] += bottom[:, :-1]
        nodes[0, 1] = 1j * self.parameters.depth
        nodes.setflags(write=False)
        self._series_cache["nodes"] = (t, terms, nodes)
        return nodes[: order + 1]

    def rigid_derivative(self, t: float, order: int) -> np.ndarray:
        """``d^order x_r / dt^order`` at ``t`` (m/s^order), exact, any order.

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
        t = _as_scalar_time(t)
        order = _as_order(order)
        coefficient = self._rigid_series(t, order)[order] * float(factorial(order))
        return self._node_dofs(coefficient)

    def rigid_jacobian(self, t: float) -> np.ndarray:
        """``R = dx_r/dq`` at ``q(t)``, shape (n, N), dense (m/rad).

        Column i is the rigid rotation of the sections outboard of joint i
        (``B_{i-1}``) about that joint, by ``-1`` rad (``theta`` decreases as
        ``q_i`` increases).
        """
        t = np.asarray(_as_scalar_time(t))
        nodes = self._rigid_nodes(t, 0)
        free = nodes[2:]
        joints = nodes[0 : 2 * self.n_sections : 2]  # B_0 .. B_{N-1}
        section_of_node = np.arange(2 * self.n_sections) // 2  # 0-based section
        outboard = section_of_node[:, None] >= np.arange(self.n_sections)[None, :]
        column = np.where(outboard, -1j * (free[:, None] - joints[None, :]), 0.0)
        jacobian = np.empty((self.n, self.n_sections))
        jacobian[0::2] = column.real
        jacobian[1::2] = column.imag
        return jacobian

    def _jacobian_transpose_apply(self, nodes: np.ndarray, force: np.ndarray) -> np.ndarray:
        """``R^T f`` without forming R.

        Minus the moments about each joint of the forces on the outboard nodes.
        ``nodes`` complex (2N+2, ...), ``force`` DOF array (n, ...); returns (N, ...).
        """
        f = self._dof_nodes(force)
        z = nodes[2:]
        moment = np.imag(np.conj(z) * f)
        section_moment = moment[0::2] + moment[1::2]
        section_force = f[0::2] + f[1::2]
        outboard_moment = np.cumsum(section_moment[::-1], axis=0)[::-1]
        outboard_force = np.cumsum(section_force[::-1], axis=0)[::-1]
        joints = nodes[0 : 2 * self.n_sections : 2]
        return -(outboard_moment - np.imag(np.conj(joints) * outboard_force))

