"""Tabulated nonlinear hydrostatic restoring for ShipDynamics' hot path (docs/theory.md §9.10).

The exact restoring of a hull mesh (``HullHydrostatics.restoring_load``) clips the mesh at every
call, about 0.6 ms on the 9,464-panel reference hull, and the model needs it at every RK4 stage.
This module tabulates once the potential of weight and buoyancy about the floating equilibrium,

    PE(down, roll, pitch) - PE(equilibrium),

on a tensor grid in all three pose coordinates and interpolates it by a tricubic Hermite
polynomial per cell, from the exact value, gradient and Hessian at the nodes (one clipping per
node). The load (F_z, M_phi, M_theta) is the analytic gradient of that same piecewise
polynomial, so the restoring is conservative by construction and the model's energy balance
closes to integration accuracy; the interpolant is C1, so the load is continuous across cells.
All heave-heel-trim coupling is kept. Outside the grid every 1-D basis function is continued by
its second-order Taylor polynomial at the edge (edge value, slope and curvature): C1, still a
gradient, and nothing in the hot path raises.

The hot path (``evaluate``, ``load``, ``potential``) is scalar Python on floats, no numpy: a
``bisect`` per axis and the contraction of the cell's 64 coefficients.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..common.constants import GRAVITY, SEAWATER_DENSITY
from .hydrostatics import HullHydrostatics, Pose, _generalised, _stiffness

#: default half-range of heave about the equilibrium, as a fraction of the draught z_keel; with
#: roll and pitch below: what groundings reach with margin. The largest excursions recorded in
#: docs/validation.md are 7.3 deg of roll (secondary impact), a 1.55 m bow rise and 4.2 deg of
#: trim (large-scale soft-grounding test 2); 0.6 T lifts the reference tanker by 6.6 m.
DOWN_RANGE_DRAUGHTS = 0.6
#: default half-range of roll [rad]: 20 deg
ROLL_RANGE = 0.35
#: default half-range of pitch [rad]: 5.7 deg, 8.7 m at the ends of a 174 m ship
PITCH_RANGE = 0.1
#: default node positions on each side of the equilibrium, fractions of the half-range. Cells
#: grow away from the equilibrium: the first cell sets the small-motion stiffness, since a cubic
#: Hermite's one-sided curvature at a node is off by f'''' h^2 / 12; in roll f'''' = 3 rho g V
#: BM_T (wall-sided formula), so h = 0.035 rad gives 3e-4 BM_T / GM_T relative (§9.10).
DOWN_FRACTIONS = (0.1, 0.3, 0.6, 1.0)
ROLL_FRACTIONS = (0.1, 0.3, 0.6, 1.0)
#: pitch: f'''' = 3 rho g V BM_L with BM_L ~ GM_L, so a first cell of 0.015 rad is ample; seven
#: nodes, not nine, keep the build at 567 evaluations (about 0.4 s on the reference hull)
PITCH_FRACTIONS = (0.15, 0.5, 1.0)

_STATE_VERSION = 1

# Cubic Hermite on [0, 1] in powers of t: (a0, a1, a2, a3) = _HERMITE @ (f0, f0', f1, f1'),
# with the derivatives scaled by the cell width
_HERMITE = np.array(
    ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (-3.0, -2.0, 3.0, -1.0), (2.0, 1.0, -2.0, 1.0))
)

Cell = tuple[tuple[float, float, float, float], ...]


def _axis_nodes(
    centre: float, half_range: float, fractions: Sequence[float], name: str
) -> np.ndarray:
    fr = np.asarray(fractions, dtype=float)
    if fr.ndim != 1 or len(fr) == 0 or not np.all(np.isfinite(fr)) or fr[0] <= 0.0:
        raise ValueError(f"RestoringTable: {name} fractions {fractions!r} must be positive numbers")
    if np.any(np.diff(fr) <= 0.0):
        raise ValueError(f"RestoringTable: {name} fractions {fractions!r} must increase")
    if not (math.isfinite(half_range) and half_range > 0.0):
        raise ValueError(f"RestoringTable: {name} range {half_range!r} must be positive and finite")
    offsets = half_range * fr / fr[-1]
    return centre + np.concatenate((-offsets[::-1], [0.0], offsets))


def _third_mixed(data: np.ndarray, axes: Sequence[np.ndarray]) -> np.ndarray:
    """f_{d phi theta} at the nodes: the mean of the three second-order finite-difference
    routes through the exact mixed second derivatives. The Hessian carries no third
    derivative; any value keeps the interpolant C1 and a gradient, and on the reference hull
    this one changes the errors by under 1 % against zero."""
    d_ax, r_ax, p_ax = axes
    return (
        np.gradient(data[..., 1, 1, 0], p_ax, axis=2, edge_order=2)
        + np.gradient(data[..., 1, 0, 1], r_ax, axis=1, edge_order=2)
        + np.gradient(data[..., 0, 1, 1], d_ax, axis=0, edge_order=2)
    ) / 3.0


def _cell_coefficients(data: np.ndarray, axes: Sequence[np.ndarray]) -> list[Cell]:
    """Per cell (flattened (i, j, k) row-major) 16 groups (a0, a1, a2, a3) of the power
    coefficients in the local down coordinate t; group 4 r + q multiplies u^q v^r (u, v the
    local roll and pitch coordinates)."""
    hd, hr, hp = (np.diff(a) for a in axes)
    nd, nr, np_ = (len(a) - 1 for a in axes)
    widths = (hd[:, None, None], hr[None, :, None], hp[None, None, :])
    # g[i, j, k, p, q, r]: Hermite data of cell (i, j, k); index 2 corner + derivative order
    g = np.empty((nd, nr, np_, 4, 4, 4))
    for ci in (0, 1):
        for cj in (0, 1):
            for ck in (0, 1):
                corner = data[ci : ci + nd, cj : cj + nr, ck : ck + np_]
                for a in (0, 1):
                    for b in (0, 1):
                        for c in (0, 1):
                            scale = 1.0
                            for order, width in zip((a, b, c), widths):
                                if order:
                                    scale = scale * width
                            g[..., 2 * ci + a, 2 * cj + b, 2 * ck + c] = (
                                corner[..., a, b, c] * scale
                            )
    coef = np.einsum("xp,yq,zr,ijkpqr->ijkxyz", _HERMITE, _HERMITE, _HERMITE, g, optimize=True)
    grouped = coef.transpose(0, 1, 2, 5, 4, 3).reshape(nd * nr * np_, 16, 4)
    return [tuple(tuple(float(v) for v in group) for group in cell) for cell in grouped]


@dataclass(frozen=True)
class _Axis:
    nodes: tuple[float, ...]
    inner: tuple[float, ...]  # interior nodes: the bisect keys
    inverse_width: tuple[float, ...]


def _make_axis(nodes: np.ndarray) -> _Axis:
    as_tuple = tuple(float(v) for v in nodes)
    return _Axis(as_tuple, as_tuple[1:-1], tuple(1.0 / float(h) for h in np.diff(nodes)))


class RestoringTable:
    """Tricubic Hermite table of the hydrostatic potential about a floating equilibrium.

    Build with ``RestoringTable.build``. ``evaluate(down, roll, pitch)`` -> (PE - PE_eq, F_z,
    M_phi, M_theta); ``load`` and ``potential`` return the parts. Attributes: ``axes`` (node
    coordinates down [m], roll, pitch [rad], absolute, equilibrium in the middle), ``data``
    (nd, nr, np, 2, 2, 2): at each node the derivatives of order (a, b, c) in (down, roll,
    pitch) for a, b, c in {0, 1}; ``equilibrium``; ``evaluations`` (exact hydrostatic
    evaluations of the build); ``mass``, ``g_centre``, ``rho``, ``g`` (what it was built for).
    ``to_state`` / ``from_state`` round-trip it through JSON-able lists.
    """

    def __init__(
        self,
        axes: Sequence[Sequence[float]],
        data: np.ndarray,
        equilibrium: Sequence[float],
        evaluations: int,
        mass: float,
        g_centre: Sequence[float],
        rho: float,
        g: float,
    ) -> None:
        self.axes = tuple(np.array(a, dtype=float) for a in axes)
        self.data = np.array(data, dtype=float)
        if len(self.axes) != 3 or any(
            a.ndim != 1 or len(a) < 2 or not np.all(np.diff(a) > 0.0) for a in self.axes
        ):
            raise ValueError("RestoringTable: need three increasing axes of at least two nodes")
        if self.data.shape != (*(len(a) for a in self.axes), 2, 2, 2):
            raise ValueError(f"RestoringTable: data shape {self.data.shape} does not fit the axes")
        if not (np.all(np.isfinite(self.data)) and all(np.all(np.isfinite(a)) for a in self.axes)):
            raise ValueError("RestoringTable: axes and data must be finite")
        self.equilibrium = tuple(float(v) for v in equilibrium)
        self.evaluations = int(evaluations)
        self.mass = float(mass)
        self.g_centre = tuple(float(v) for v in g_centre)
        self.rho = float(rho)
        self.g = float(g)
        self._down, self._roll, self._pitch = (_make_axis(a) for a in self.axes)
        self._cells = _cell_coefficients(self.data, self.axes)
        n_roll, n_pitch = len(self.axes[1]) - 1, len(self.axes[2]) - 1
        self._strides = (n_roll * n_pitch, n_pitch)

    # --- build ----------------------------------------------------------------------------

    @classmethod
    def build(
        cls,
        hull: HullHydrostatics,
        mass: float,
        g_centre: Sequence[float],
        equilibrium_pose: Pose | Sequence[float],
        ranges: Sequence[float] | None = None,
        rho: float = SEAWATER_DENSITY,
        g: float = GRAVITY,
        fractions: Sequence[Sequence[float]] | None = None,
    ) -> RestoringTable:
        """Tabulate PE - PE(equilibrium) of ``mass`` [kg] at ``g_centre`` (body frame [m]) and
        the buoyancy of ``hull`` about ``equilibrium_pose`` (down [m], roll, pitch [rad]).

        ``ranges``: half-ranges (down [m], roll [rad], pitch [rad]) about the equilibrium,
        default (``DOWN_RANGE_DRAUGHTS`` z_keel, ``ROLL_RANGE``, ``PITCH_RANGE``);
        ``fractions``: node positions per axis on each side of the equilibrium, increasing
        fractions of the half-range, scaled so that the last is the edge (default
        ``DOWN_FRACTIONS``, ``ROLL_FRACTIONS``, ``PITCH_FRACTIONS``); ``rho`` [kg/m3], ``g``
        [m/s2]. One exact evaluation (value, gradient and Hessian from one clipping) per node.
        Raises ValueError for a mass that is not positive, a G or pose that is not three finite
        numbers, or bad ranges and fractions.
        """
        eq = tuple(float(v) for v in equilibrium_pose)
        mass = float(mass)
        g_body = np.asarray(g_centre, dtype=float).reshape(-1)
        if not (math.isfinite(mass) and mass > 0.0):
            raise ValueError(f"RestoringTable.build: mass = {mass!r} kg must be positive")
        if g_body.shape != (3,) or not np.all(np.isfinite(g_body)):
            raise ValueError(
                f"RestoringTable.build: g_centre = {g_centre!r} must be three finite numbers (m)"
            )
        if len(eq) != 3 or not all(math.isfinite(v) for v in eq):
            raise ValueError(
                f"RestoringTable.build: equilibrium_pose = {equilibrium_pose!r} must be three finite numbers"
            )
        if ranges is None:
            ranges = (DOWN_RANGE_DRAUGHTS * hull.z_keel, ROLL_RANGE, PITCH_RANGE)
        if fractions is None:
            fractions = (DOWN_FRACTIONS, ROLL_FRACTIONS, PITCH_FRACTIONS)
        axes = tuple(
            _axis_nodes(c, float(h), f, name)
            for c, h, f, name in zip(eq, ranges, fractions, ("down", "roll", "pitch"), strict=True)
        )
        data = np.zeros((*(len(a) for a in axes), 2, 2, 2))
        evaluations = 0
        for i, down in enumerate(axes[0]):
            for j, roll in enumerate(axes[1]):
                for k, pitch in enumerate(axes[2]):
                    pose = Pose(float(down), float(roll), float(pitch))
                    # one clipping gives the residual, its Jacobian and the potential
                    r, jac, potential = hull._balance(pose, g_body, mass, rho, True)
                    evaluations += 1
                    hess = _stiffness(r, jac, pose, g)
                    hess = 0.5 * (hess + hess.T)  # a Hessian: symmetric up to rounding
                    node = data[i, j, k]
                    node[0, 0, 0] = g * potential
                    node[1, 0, 0], node[0, 1, 0], node[0, 0, 1] = _generalised(r, pose, g)
                    node[1, 1, 0], node[1, 0, 1], node[0, 1, 1] = hess[0, 1], hess[0, 2], hess[1, 2]
        centre = tuple(len(a) // 2 for a in axes)  # the equilibrium node
        data[..., 0, 0, 0] -= data[centre][0, 0, 0]
        data[..., 1, 1, 1] = _third_mixed(data, axes)
        return cls(axes, data, eq, evaluations, mass, g_body, rho, g)

    # --- hot path -------------------------------------------------------------------------

    def evaluate(self, down: float, roll: float, pitch: float) -> tuple[float, float, float, float]:
        """(PE - PE_eq [J], F_z [N], M_phi [N.m], M_theta [N.m]) at the pose (down [m], roll,
        pitch [rad]). The last three are the exact gradient of the first, in the convention of
        ``HullHydrostatics.restoring_load`` (ShipDynamics' g(eta) before its R^T, T^T mapping)."""
        i, t1, t2, t3, s2, s3, w0 = _basis(down, self._down)
        j, u1, u2, u3, r2, r3, w1 = _basis(roll, self._roll)
        k, v1, v2, v3, q2, q3, w2 = _basis(pitch, self._pitch)
        sa, sb = self._strides
        cell = self._cells[i * sa + j * sb + k]
        # along down: value c_qr and d/dt d_qr of each (roll power q, pitch power r) group
        c = [a0 + a1 * t1 + a2 * t2 + a3 * t3 for a0, a1, a2, a3 in cell]
        cd = [a1 + a2 * s2 + a3 * s3 for _, a1, a2, a3 in cell]
        # along roll, for each pitch power r: value e_r, d/dt g_r and d/du h_r
        (c00, c10, c20, c30, c01, c11, c21, c31, c02, c12, c22, c32, c03, c13, c23, c33) = c
        (d00, d10, d20, d30, d01, d11, d21, d31, d02, d12, d22, d32, d03, d13, d23, d33) = cd
        e0 = c00 + c10 * u1 + c20 * u2 + c30 * u3
        e1 = c01 + c11 * u1 + c21 * u2 + c31 * u3
        e2 = c02 + c12 * u1 + c22 * u2 + c32 * u3
        e3 = c03 + c13 * u1 + c23 * u2 + c33 * u3
        g0 = d00 + d10 * u1 + d20 * u2 + d30 * u3
        g1 = d01 + d11 * u1 + d21 * u2 + d31 * u3
        g2 = d02 + d12 * u1 + d22 * u2 + d32 * u3
        g3 = d03 + d13 * u1 + d23 * u2 + d33 * u3
        h0 = c10 + c20 * r2 + c30 * r3
        h1 = c11 + c21 * r2 + c31 * r3
        h2 = c12 + c22 * r2 + c32 * r3
        h3 = c13 + c23 * r2 + c33 * r3
        # along pitch; local derivatives back to physical units by 1 / cell width
        value = e0 + e1 * v1 + e2 * v2 + e3 * v3
        f_down = (g0 + g1 * v1 + g2 * v2 + g3 * v3) * w0
        f_roll = (h0 + h1 * v1 + h2 * v2 + h3 * v3) * w1
        f_pitch = (e1 + e2 * q2 + e3 * q3) * w2
        return value, f_down, f_roll, f_pitch

    def load(self, down: float, roll: float, pitch: float) -> tuple[float, float, float]:
        """(F_z [N], M_phi [N.m], M_theta [N.m]) = grad PE at the pose (see ``evaluate``)."""
        _, fz, mphi, mth = self.evaluate(down, roll, pitch)
        return fz, mphi, mth

    def potential(self, down: float, roll: float, pitch: float) -> float:
        """PE - PE(equilibrium) [J] at the pose."""
        return self.evaluate(down, roll, pitch)[0]

    def contains(self, down: float, roll: float, pitch: float) -> bool:
        """Whether the pose lies in the tabulated box (outside it the table extrapolates)."""
        return all(
            a.nodes[0] <= x <= a.nodes[-1]
            for x, a in ((down, self._down), (roll, self._roll), (pitch, self._pitch))
        )

    # --- serialisation --------------------------------------------------------------------

    def to_state(self) -> dict[str, Any]:
        """Plain lists and numbers (JSON-able); ``from_state`` rebuilds the identical table."""
        return {
            "version": _STATE_VERSION,
            "axes": [a.tolist() for a in self.axes],
            "data": self.data.tolist(),
            "equilibrium": list(self.equilibrium),
            "evaluations": self.evaluations,
            "mass": self.mass,
            "g_centre": list(self.g_centre),
            "rho": self.rho,
            "g": self.g,
        }

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> RestoringTable:
        """The table of ``to_state``; ValueError for another version or inconsistent arrays."""
        if state.get("version") != _STATE_VERSION:
            raise ValueError(
                f"RestoringTable.from_state: version {state.get('version')!r}, expected {_STATE_VERSION}"
            )
        return cls(
            state["axes"],
            np.array(state["data"], dtype=float),
            state["equilibrium"],
            state["evaluations"],
            state["mass"],
            state["g_centre"],
            state["rho"],
            state["g"],
        )


def _basis(x: float, axis: _Axis) -> tuple[int, float, float, float, float, float, float]:
    """Cell index; the local coordinate t with t^2, t^3 and d/dt of the last two; 1 / width.

    Beyond the first or last node each power is continued by its second-order Taylor
    polynomial at that edge (t^3 -> 0 below t = 0, -> 3t^2 - 3t + 1 above t = 1; 1, t, t^2
    are their own), so the interpolant continues with its edge value, slope and curvature:
    C1 and still a gradient. A NaN falls through the comparisons into the last cell and gives
    NaN, no exception.
    """
    i = bisect_right(axis.inner, x)
    w = axis.inverse_width[i]
    t = (x - axis.nodes[i]) * w
    t2 = t * t
    if t < 0.0:
        return i, t, t2, 0.0, 2.0 * t, 0.0, w
    if t > 1.0:
        return i, t, t2, 3.0 * t2 - 3.0 * t + 1.0, 2.0 * t, 6.0 * t - 3.0, w
    return i, t, t2, t2 * t, 2.0 * t, 3.0 * t2, w
