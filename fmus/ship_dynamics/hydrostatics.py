"""Hydrostatics of a closed triangle mesh, FMI-free (docs/theory.md §9).

Works on plain arrays ``vertices (n, 3)`` and ``triangles (m, 3)`` of any closed, consistently
wound mesh with outward normals in the body frame (docs/ports.md §1: origin amidships on the
centreline at the design waterline, x forward, y starboard, z down); a
``fmus.common.hull_mesh.HullMesh`` has both attributes.

A pose is (heave, heel, trim) = (down of the body origin [m], roll phi [rad], pitch theta
[rad]), the ShipDynamics state components ``down``, ``roll``, ``pitch``; yaw, north and east
change nothing. Earth-aligned coordinates (X, Y, Z) of a body point p are R(phi, theta, 0) p +
(0, 0, heave) (``fmus.common.frames``); the free surface is Z = 0, water is Z >= 0.

- ``clip_below_waterplane``: the wetted part of the surface (one or two sub-triangles per cut
  panel) and the waterline segments, in earth-aligned coordinates;
- ``hydrostatics``: displaced volume, centre of buoyancy, waterplane area, centroid and second
  moments, metacentric radii and heights, waterplane coefficient;
- ``floating_equilibrium`` and ``loading_for_draughts``: pose from mass and G, and mass and
  G from draughts;
- ``restoring_load``, ``restoring_potential``, ``hydrostatic_stiffness``: the nonlinear
  restoring generalised force of ShipDynamics' g(eta), its potential, and its Jacobian;
- ``HullHydrostatics``: a mesh checked once, with a per-panel table that makes repeated
  evaluations (the restoring at every integration stage) several times cheaper;
- ``draughts_at_perpendiculars``: draught marks aft and forward of a pose.

Volumes and volume moments come from the wetted surface alone by the divergence theorem with
fields whose Z component vanishes on Z = 0, so the waterplane cap is never built; waterplane
integrals come from the waterline segments by Green's theorem (any number of loops).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..common.constants import GRAVITY, SEAWATER_DENSITY
from ..common.frames import rotation_body_to_earth
from ..common.roots import brent_root

#: largest heel the equilibrium search accepts [rad]: the range of ShipDynamics'
#: ``initial_roll`` ("short of capsize", fmus/ship_dynamics/parameters.py)
MAX_HEEL = 1.2
#: largest trim angle the equilibrium search accepts [rad]: the range of ``initial_pitch``
MAX_TRIM = 1.0
#: Newton stops at a residual below this fraction of the mass (force) and of mass x mesh size
#: (moments): a few hundred times the rounding of the volume sums (chosen here)
EQUILIBRIUM_TOLERANCE = 1e-12
#: largest change of heel or trim in one Newton step [rad] (keeps the linearisation honest on
#: a waterplane that changes shape; chosen here, about 6 deg)
MAX_ANGLE_STEP = 0.1
#: residual accepted when no Newton step reduces it further (rounding floor; chosen here)
ACCEPTABLE_RESIDUAL = 1e-9
_MAX_ITERATIONS = 60
_MAX_HALVINGS = 30

# Clipping table. Candidate points of a panel (a, b, c): 0, 1, 2 = a, b, c; 3, 4, 5 = the
# waterline crossings of the edges ab, bc, ca. The row index is the wet pattern
# wet(a) + 2 wet(b) + 4 wet(c) (wet: Z >= 0). _POLYGON lists the wetted polygon (padded to four
# points, repeating the last) in the panel's own winding, so outward normals are kept;
# _WATERLINE is its edge along the free surface, in the same winding (zero length where the
# panel is not cut).
_POLYGON = np.array(
    [
        (0, 0, 0, 0),  # dry
        (0, 3, 5, 5),  # a
        (1, 4, 3, 3),  # b
        (0, 1, 4, 5),  # a, b
        (2, 5, 4, 4),  # c
        (2, 0, 3, 4),  # a, c
        (1, 2, 5, 3),  # b, c
        (0, 1, 2, 2),  # all wet
    ],
    dtype=np.intp,
)
_WATERLINE = np.array(
    [(0, 0), (3, 5), (4, 3), (4, 5), (5, 4), (3, 4), (5, 3), (0, 0)], dtype=np.intp
)


class Pose(NamedTuple):
    """Rigid pose of the hull: the ShipDynamics ``down``, ``roll`` and ``pitch``."""

    heave: float = 0.0  # down of the body origin [m]
    heel: float = 0.0  # roll phi [rad], starboard down
    trim: float = 0.0  # pitch theta [rad], bow up (trim by the stern)


@dataclass(frozen=True)
class WettedSurface:
    """The part of a closed mesh below the free surface, earth-aligned coordinates.

    ``triangles (k, 3, 3)``: wetted sub-triangles (vertex coordinates), outward winding;
    ``waterline (s, 2, 2)``: waterline segments (X, Y of start and end) in the winding of the
    wetted surface, i.e. counterclockwise about +Z around the waterplane (clockwise around a
    hole in it); ``rotation``: R(heel, trim, 0) that maps body to earth-aligned axes.
    """

    triangles: np.ndarray
    waterline: np.ndarray
    rotation: np.ndarray
    heave: float


@dataclass(frozen=True)
class Hydrostatics:
    """Hydrostatic properties at a pose (``hydrostatics``).

    Volume quantities: ``volume`` [m3] (displaced volume), ``displacement`` [kg] (rho volume),
    ``centre_of_buoyancy`` (x_B, y_B, z_B) in the body frame [m], ``kb`` = z_keel - z_B [m]
    with ``z_keel`` the largest body z of the mesh (the baseline).

    Waterplane quantities, in earth-aligned horizontal axes through the vertical of the body
    origin (the body x, y axes when upright): ``waterplane_area`` A_wl [m2], centroid ``x_f``
    (LCF) and ``y_f`` [m], second moments ``i_t`` (about the longitudinal axis through the
    centroid) and ``i_l`` (about the transverse one) [m4], ``length_wl``, ``breadth_wl`` [m]
    (extents of the waterline), ``waterplane_coefficient`` A_wl / (L_wl B_wl); ``bm_t`` =
    I_T / volume, ``bm_l`` = I_L / volume [m].

    With a centre of gravity height ``z_g`` (body frame): ``kg`` = z_keel - z_g and
    ``gm_t`` = BM_T + Z_G - Z_B, ``gm_l`` likewise (Z earth-vertical, down), which upright is
    KB + BM - KG; None without ``z_g``.
    """

    pose: Pose
    volume: float
    displacement: float
    centre_of_buoyancy: tuple[float, float, float]
    z_keel: float
    kb: float
    waterplane_area: float
    x_f: float
    y_f: float
    i_t: float
    i_l: float
    bm_t: float
    bm_l: float
    length_wl: float
    breadth_wl: float
    waterplane_coefficient: float
    kg: float | None
    gm_t: float | None
    gm_l: float | None

    @property
    def x_b(self) -> float:
        return self.centre_of_buoyancy[0]

    @property
    def y_b(self) -> float:
        return self.centre_of_buoyancy[1]

    @property
    def z_b(self) -> float:
        return self.centre_of_buoyancy[2]


@dataclass(frozen=True)
class Equilibrium:
    """Floating equilibrium (``floating_equilibrium``).

    ``pose``; ``hydrostatics`` there (with GM for the given G); ``stiffness`` 3x3 Hessian of
    the hydrostatic potential in (heave, heel, trim) [N/m, N, N.m/rad] (``hydrostatic_stiffness``);
    ``stable``: the stiffness is positive definite; ``mean_draught`` and ``trim_by_stern`` [m]
    at the perpendiculars +-Lpp/2 (``draughts_at_perpendiculars``); ``residual``: (rho V - m)
    [kg], lateral and longitudinal moment imbalance / g [kg.m]; ``iterations``: Newton steps.
    """

    pose: Pose
    hydrostatics: Hydrostatics
    stiffness: np.ndarray
    stable: bool
    mean_draught: float
    trim_by_stern: float
    residual: tuple[float, float, float]
    iterations: int


@dataclass(frozen=True)
class Loading:
    """Mass and centre of gravity that float a hull at given draughts (``loading_for_draughts``)."""

    mass: float
    x_g: float
    y_g: float
    z_g: float
    pose: Pose


# --- clipping and integrals -------------------------------------------------------------------


def _pose(pose: Pose | tuple[float, float, float]) -> Pose:
    heave, heel, trim = (float(v) for v in pose)
    return Pose(heave, heel, trim)


def _to_earth(points: np.ndarray, rotation: np.ndarray, heave: float) -> np.ndarray:
    """Earth-aligned coordinates of body points (..., 3); yaw is irrelevant here, so 0."""
    earth = (points.reshape(-1, 3) @ rotation.T).reshape(points.shape)  # one 2-D product
    earth[..., 2] += heave
    return earth


def _wet_pattern(
    vertices: np.ndarray, triangles: np.ndarray, rotation: np.ndarray, heave: float
) -> np.ndarray:
    """Wet pattern wet(a) + 2 wet(b) + 4 wet(c) of every panel (wet: Z >= 0)."""
    z = vertices @ rotation[2]
    z += heave
    wet = (z >= 0.0)[triangles].view(np.uint8)
    return wet[:, 0] | (wet[:, 1] << 1) | (wet[:, 2] << 2)


def _clip(p: np.ndarray, code: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wetted sub-triangles (j, 3, 3) and waterline segments (k, 2, 2) of cut panels ``p``
    (k, 3, 3, earth-aligned) with wet patterns ``code`` (k,), none 0 or 7."""
    q = p[:, (1, 2, 0)]  # edge ends: ab, bc, ca
    zp, zq = p[:, :, 2], q[:, :, 2]
    crossing = (zp >= 0.0) != (zq >= 0.0)
    # only crossing edges are used; elsewhere t = 0 avoids a division by zero
    t = np.where(crossing, zp / np.where(crossing, zp - zq, 1.0), 0.0)
    cut = p + t[:, :, None] * (q - p)
    cut[:, :, 2] = np.where(crossing, 0.0, cut[:, :, 2])  # exactly on the surface
    cand = np.concatenate((p, cut), axis=1)  # (k, 6, 3)
    rows = np.arange(len(code))[:, None]
    poly = cand[rows, _POLYGON[code]]  # (k, 4, 3)
    two = np.flatnonzero((code == 3) | (code == 5) | (code == 6))  # a quadrilateral
    tris = np.concatenate((poly[:, (0, 1, 2)], poly[two][:, (0, 2, 3)]), axis=0)
    return tris, cand[rows, _WATERLINE[code], :2]


def _triangle_moments(p: np.ndarray) -> np.ndarray:
    """(V, int X dV, int Y dV, int Z dV) contributed by triangles ``p`` (k, 3, 3).

    Divergence theorem with F = (0, 0, f Z^k): V = sum int Z n_Z dA, int X dV = sum int X Z
    n_Z dA, int Y dV likewise, int Z dV = sum int Z^2/2 n_Z dA; F vanishes on the cap Z = 0,
    so the cap adds nothing. On a triangle n_Z dA is the constant projected area s_Z, and
    int u v dA / A = (sum u_i v_i + sum u_i sum v_i) / 12 for linear u, v (exact).
    """
    x, y, z = p[:, :, 0], p[:, :, 1], p[:, :, 2]
    s_z = 0.5 * (
        (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (y[:, 1] - y[:, 0]) * (x[:, 2] - x[:, 0])
    )
    sum_z = z.sum(axis=1)
    return np.array(
        (
            s_z @ sum_z / 3.0,
            s_z @ ((x * z).sum(axis=1) + x.sum(axis=1) * sum_z) / 12.0,
            s_z @ ((y * z).sum(axis=1) + y.sum(axis=1) * sum_z) / 12.0,
            s_z @ ((z * z).sum(axis=1) + sum_z * sum_z) / 24.0,
        )
    )


def _panel_table(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Per panel (m, 39): vector area s (3), s (x) centroid (9), s (x) mean(p p^T) (27), body frame.

    With earth coordinates X = a.p, Y = b.p, Z = h.p + heave (a, b, h the rows of R) the
    integrals of ``_triangle_moments`` over a wholly wet panel are polynomials in a, b, h and
    heave whose coefficients are these tensors, so a sum over the wet panels is one
    matrix-vector product (``_table_moments``).
    """
    p0, p1, p2 = (vertices[triangles[:, i]] for i in range(3))
    s = 0.5 * np.cross(p1 - p0, p2 - p0)
    total = p0 + p1 + p2
    mean_ppt = (
        np.einsum("ki,kj->kij", p0, p0)
        + np.einsum("ki,kj->kij", p1, p1)
        + np.einsum("ki,kj->kij", p2, p2)
        + np.einsum("ki,kj->kij", total, total)
    ) / 12.0
    return np.concatenate(
        (
            s,
            np.einsum("ki,kj->kij", s, total / 3.0).reshape(-1, 9),
            np.einsum("ki,kjl->kijl", s, mean_ppt).reshape(-1, 27),
        ),
        axis=1,
    )


def _table_moments(sums: np.ndarray, rotation: np.ndarray, heave: float) -> np.ndarray:
    """``_triangle_moments`` of the panels whose table rows add up to ``sums`` (39,)."""
    a, b, h = rotation
    s0 = sums[0:3]
    s1 = sums[3:12].reshape(3, 3)
    w = sums[12:39].reshape(3, 3, 3)
    # n_Z dA = h.s; Z = h.p + heave; X = a.p; Y = b.p
    v = np.tensordot(h, w, axes=(0, 0)) @ h  # v_j = sum h_i W_ijk h_k
    hs1 = h @ s1
    hs1h = hs1 @ h
    hs0 = h @ s0
    return np.array(
        (
            hs1h + heave * hs0,
            v @ a + heave * (hs1 @ a),
            v @ b + heave * (hs1 @ b),
            0.5 * (v @ h) + heave * hs1h + 0.5 * heave * heave * hs0,
        )
    )


def _submerged(
    vertices: np.ndarray,
    triangles: np.ndarray,
    pose: Pose,
    table: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(V, int X dV, int Y dV, int Z dV) of the wetted volume (earth-aligned), the waterline
    segments and R. Wholly wet panels come from ``table`` when given (the fast path), else
    from their vertices; cut panels are clipped."""
    rotation = rotation_body_to_earth(pose.heel, pose.trim, 0.0)
    code = _wet_pattern(vertices, triangles, rotation, pose.heave)
    cut = np.flatnonzero((code != 0) & (code != 7))
    sub, segments = _clip(_to_earth(vertices[triangles[cut]], rotation, pose.heave), code[cut])
    moments = _triangle_moments(sub)
    full = code == 7
    if table is None:
        moments += _triangle_moments(_to_earth(vertices[triangles[full]], rotation, pose.heave))
    else:
        moments += _table_moments(full.astype(float) @ table, rotation, pose.heave)
    return moments, segments, rotation


def clip_below_waterplane(
    vertices: np.ndarray, triangles: np.ndarray, pose: Pose | tuple[float, float, float] = Pose()
) -> WettedSurface:
    """The wetted part of a closed mesh at ``pose`` (heave [m, down], heel, trim [rad]).

    Each panel with vertices on both sides of Z = 0 is cut along the straight line where its
    plane meets the free surface: one wet vertex leaves a triangle, two leave a quadrilateral
    (two triangles). A vertex exactly on the surface counts as wet; the rule is per vertex, so
    the two panels of an edge always agree on its wetted part and the clipped surface stays
    conforming. No cap is built (see the module docstring).
    """
    pose = _pose(pose)
    vertices = np.asarray(vertices, dtype=float)
    triangles = np.asarray(triangles, dtype=np.intp)
    rotation = rotation_body_to_earth(pose.heel, pose.trim, 0.0)
    code = _wet_pattern(vertices, triangles, rotation, pose.heave)
    cut = np.flatnonzero((code != 0) & (code != 7))
    sub, segments = _clip(_to_earth(vertices[triangles[cut]], rotation, pose.heave), code[cut])
    full = _to_earth(vertices[triangles[code == 7]], rotation, pose.heave)
    return WettedSurface(np.concatenate((full, sub)), segments, rotation, pose.heave)


def _waterplane_moments(segments: np.ndarray) -> tuple[float, ...]:
    """(A, int X dA, int Y dA, int X^2 dA, int Y^2 dA, int XY dA) by Green's theorem.

    Shoelace sums over the oriented waterline segments: each term is exact for the straight
    segment, and a segment sum needs no chaining into loops, so several loops (twin hulls) and
    holes (a moonpool, wound the other way) need nothing special.
    """
    x0, y0 = segments[:, 0, 0], segments[:, 0, 1]
    x1, y1 = segments[:, 1, 0], segments[:, 1, 1]
    c = x0 * y1 - x1 * y0
    area = 0.5 * float(c.sum())
    s_x = float(c @ (x0 + x1)) / 6.0
    s_y = float(c @ (y0 + y1)) / 6.0
    i_xx = float(c @ (x0 * x0 + x0 * x1 + x1 * x1)) / 12.0
    i_yy = float(c @ (y0 * y0 + y0 * y1 + y1 * y1)) / 12.0
    i_xy = float(c @ (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0)) / 24.0
    return area, s_x, s_y, i_xx, i_yy, i_xy


# --- checks -------------------------------------------------------------------------------------


def _checked_mesh(vertices: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arrays of a closed, consistently wound mesh with outward normals, or ValueError."""
    vertices = np.ascontiguousarray(vertices, dtype=float)
    triangles = np.ascontiguousarray(triangles, dtype=np.intp)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
        raise ValueError(
            f"hydrostatics: vertices must be a finite (n, 3) array, got shape {vertices.shape}"
        )
    if triangles.ndim != 2 or triangles.shape[1] != 3 or len(triangles) < 4:
        raise ValueError(
            f"hydrostatics: triangles must be an (m >= 4, 3) array, got shape {triangles.shape}"
        )
    if triangles.min() < 0 or triangles.max() >= len(vertices):
        raise ValueError(f"hydrostatics: triangle vertex index out of range [0, {len(vertices)})")
    # closed and consistently wound <=> every directed edge appears once and its reverse once
    n = len(vertices)
    start = triangles.ravel()
    end = triangles[:, (1, 2, 0)].ravel()
    forward = start * n + end
    unique, counts = np.unique(forward, return_counts=True)
    open_edges = ~np.isin(end * n + start, unique)
    n_open, n_twice = int(open_edges.sum()), int((counts > 1).sum())
    if n_open or n_twice:
        if n_open:
            k = int(np.flatnonzero(open_edges)[0])
            first = f"first from vertex {int(start[k])} to {int(end[k])}"
        else:
            edge = int(unique[np.flatnonzero(counts > 1)[0]])
            first = f"first from vertex {edge // n} to {edge % n}"
        raise ValueError(
            f"hydrostatics: the mesh is not closed: {n_open} edge(s) without an opposite twin "
            f"and {n_twice} edge(s) used twice in the same direction ({first}); the divergence "
            "theorem needs a closed, consistently wound surface"
        )
    enclosed = _enclosed_volume(vertices, triangles)
    if not enclosed > 0.0:
        raise ValueError(
            f"hydrostatics: enclosed volume = {enclosed!r} m3 is not positive: the normals point "
            "inward (reverse the winding) or the mesh is flat"
        )
    return vertices, triangles


def _enclosed_volume(vertices: np.ndarray, triangles: np.ndarray) -> float:
    """Divergence theorem with F = p / 3 over the whole closed surface."""
    p0, p1, p2 = (vertices[triangles[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->", p0, np.cross(p1, p2))) / 6.0


def _g_centre(g_centre: np.ndarray | tuple[float, float, float]) -> np.ndarray:
    g_body = np.asarray(g_centre, dtype=float).reshape(-1)
    if g_body.shape != (3,) or not np.all(np.isfinite(g_body)):
        raise ValueError(f"hydrostatics: g_centre = {g_centre!r} must be three finite numbers (m)")
    return g_body


# --- hydrostatic properties ------------------------------------------------------------------


def hydrostatics(
    vertices: np.ndarray,
    triangles: np.ndarray,
    pose: Pose | tuple[float, float, float] = Pose(),
    z_g: float | None = None,
    rho: float = SEAWATER_DENSITY,
) -> Hydrostatics:
    """Hydrostatic properties of a closed mesh at ``pose`` (default: upright at the design
    waterline); see ``Hydrostatics`` for the quantities and their axes. ``z_g`` [m, body z,
    down] gives KG and the metacentric heights (G taken on the body z axis, which only matters
    for an inclined pose); ``rho`` [kg/m3] the displacement.

    Raises ValueError for an open or inward mesh and for a pose with no displaced volume.
    """
    vertices, triangles = _checked_mesh(vertices, triangles)
    g_body = None if z_g is None else np.array((0.0, 0.0, float(z_g)))
    return _hydrostatics(vertices, triangles, None, _pose(pose), g_body, rho)


def _hydrostatics(
    vertices: np.ndarray,
    triangles: np.ndarray,
    table: np.ndarray | None,
    pose: Pose,
    g_body: np.ndarray | None,
    rho: float,
) -> Hydrostatics:
    moments, segments, rotation = _submerged(vertices, triangles, pose, table)
    volume = float(moments[0])
    if not volume > 0.0:
        raise ValueError(
            f"hydrostatics: displaced volume = {volume!r} m3 at heave = {pose.heave!r} m, "
            f"heel = {pose.heel!r} rad, trim = {pose.trim!r} rad: the hull is out of the water"
        )
    area, s_x, s_y, i_xx, i_yy, _ = _waterplane_moments(segments)
    centroid = moments[1:] / volume  # earth-aligned
    x_b, y_b, z_b = (float(v) for v in rotation.T @ (centroid - (0.0, 0.0, pose.heave)))
    z_keel = float(vertices[:, 2].max())
    if area > 0.0:
        x_f, y_f = s_x / area, s_y / area
        i_l = i_xx - area * x_f * x_f  # parallel-axis theorem to the centroid axes
        i_t = i_yy - area * y_f * y_f
        ends = segments.reshape(-1, 2)
        length_wl = float(np.ptp(ends[:, 0]))
        breadth_wl = float(np.ptp(ends[:, 1]))
        cwp = area / (length_wl * breadth_wl)
    else:  # fully submerged: no waterplane
        x_f = y_f = cwp = math.nan
        i_l = i_t = length_wl = breadth_wl = 0.0
    bm_t, bm_l = i_t / volume, i_l / volume
    kg = gm_t = gm_l = None
    if g_body is not None:
        kg = z_keel - float(g_body[2])
        # earth-vertical separation of G and B (upright: z_g - z_B, so GM = KB + BM - KG)
        separation = float(rotation[2] @ g_body) + pose.heave - float(centroid[2])
        gm_t, gm_l = bm_t + separation, bm_l + separation
    return Hydrostatics(
        pose=pose,
        volume=volume,
        displacement=rho * volume,
        centre_of_buoyancy=(x_b, y_b, z_b),
        z_keel=z_keel,
        kb=z_keel - z_b,
        waterplane_area=area,
        x_f=x_f,
        y_f=y_f,
        i_t=i_t,
        i_l=i_l,
        bm_t=bm_t,
        bm_l=bm_l,
        length_wl=length_wl,
        breadth_wl=breadth_wl,
        waterplane_coefficient=cwp,
        kg=kg,
        gm_t=gm_t,
        gm_l=gm_l,
    )


# --- restoring: residual, generalised force, potential, stiffness ----------------------------


def _balance(
    vertices: np.ndarray,
    triangles: np.ndarray,
    table: np.ndarray | None,
    pose: Pose,
    g_body: np.ndarray,
    mass: float,
    rho: float,
    jacobian: bool,
) -> tuple[np.ndarray, np.ndarray | None, float]:
    """Residual r = (rho V - m, rho int Y dV - m Y_G, rho int X dV - m X_G) [kg, kg.m], its exact
    Jacobian in (heave, heel, trim) when asked, and rho int Z dV - m Z_G [kg.m] (potential / g).

    Derivatives (docs/theory.md §9.4): a small rigid motion dp = t + w x (p - O) about the body
    origin O = (0, 0, heave), with t = (0, 0, dh) and
    w = dphi (cos theta, 0, -sin theta) + dtheta (0, 1, 0), changes a volume integral of f by
    int grad f . dp dV + int_waterplane f dp_Z dA.
    """
    (volume, m_x, m_y, m_z), segments, rotation = _submerged(vertices, triangles, pose, table)
    gx, gy, gz = rotation @ g_body
    gz += pose.heave
    r = np.array((rho * volume - mass, rho * m_y - mass * gy, rho * m_x - mass * gx))
    potential = float(rho * m_z - mass * gz)
    if not jacobian:
        return r, None, potential
    area, s_x, s_y, i_xx, i_yy, i_xy = _waterplane_moments(segments)
    c, s = math.cos(pose.trim), math.sin(pose.trim)
    # the rotations turn about the body origin, at Z = heave: heights relative to it
    m_z0 = m_z - pose.heave * volume
    gz0 = gz - pose.heave
    # columns: d/dheave, d/dheel, d/dtrim
    d_volume = (area, s_y * c, -s_x)
    d_mx = (s_x, i_xy * c + m_y * s, m_z0 - i_xx)
    d_my = (s_y, i_yy * c - m_x * s - m_z0 * c, -i_xy)
    d_gx = (0.0, gy * s, gz0)
    d_gy = (0.0, -gx * s - gz0 * c, 0.0)
    jac = np.array(
        [
            [rho * d for d in d_volume],
            [rho * u - mass * w for u, w in zip(d_my, d_gy)],
            [rho * u - mass * w for u, w in zip(d_mx, d_gx)],
        ]
    )
    return r, jac, potential


def _generalised(r: np.ndarray, pose: Pose, g: float) -> tuple[float, float, float]:
    # Q = grad PE: d/dheave = g r1; d/dheel = -(moment about O) . (roll axis) = g cos(theta) r2;
    # d/dtrim = -(moment about the earth Y axis through O) = -g r3
    return (g * float(r[0]), g * math.cos(pose.trim) * float(r[1]), -g * float(r[2]))


def _stiffness(r: np.ndarray, jac: np.ndarray, pose: Pose, g: float) -> np.ndarray:
    c, s = math.cos(pose.trim), math.sin(pose.trim)
    k = np.empty((3, 3))
    k[0] = g * jac[0]
    k[1] = g * c * jac[1]
    k[1, 2] -= g * s * r[1]  # d(cos theta)/dtheta of Q_phi = g cos(theta) r2
    k[2] = -g * jac[2]
    return k


def restoring_load(
    vertices: np.ndarray,
    triangles: np.ndarray,
    pose: Pose | tuple[float, float, float],
    g_centre: np.ndarray | tuple[float, float, float],
    mass: float,
    rho: float = SEAWATER_DENSITY,
    g: float = GRAVITY,
) -> tuple[float, float, float]:
    """Nonlinear hydrostatic restoring (F_z [N], M_phi [N.m], M_theta [N.m]) at ``pose``.

    The generalised force of gravity (``mass`` [kg] at ``g_centre``, body frame [m]) and of the
    buoyancy of the instantaneous wetted volume, in the convention of ShipDynamics' g(eta)
    (fmus/ship_dynamics/model.py, docs/theory.md §3.4): the gradient of the potential
    (``restoring_potential``) in (down, roll, pitch) of the body origin, which the model
    subtracts from the loads. F_z = g (rho V - m) is the net upward force; M_phi, M_theta are
    the moments of buoyancy and weight about the body origin on the roll and pitch axes of the
    Euler angles, of the restoring sign (M_phi > 0 resists a starboard-down heel); when
    rho V = m they are the moments about G too. For small motions about an equilibrium at
    eta = 0 they tend to C (down, roll, pitch) with ShipDynamics' C33, C35, C44, C55.

    Hot path: the mesh is not checked here (``hydrostatics`` is); for many calls on one mesh
    ``HullHydrostatics.restoring_load`` is faster (wet panels from a precomputed table).
    """
    return HullHydrostatics.unprepared(vertices, triangles).restoring_load(
        pose, g_centre, mass, rho, g
    )


def restoring_potential(
    vertices: np.ndarray,
    triangles: np.ndarray,
    pose: Pose | tuple[float, float, float],
    g_centre: np.ndarray | tuple[float, float, float],
    mass: float,
    rho: float = SEAWATER_DENSITY,
    g: float = GRAVITY,
) -> float:
    """Potential energy [J] of weight and buoyancy, g (rho int_wet Z dV - m Z_G), up to a constant.

    ``restoring_load`` is its exact gradient; ShipDynamics' ``potential_energy`` would be this
    minus its value at eta = 0.
    """
    return HullHydrostatics.unprepared(vertices, triangles).restoring_potential(
        pose, g_centre, mass, rho, g
    )


def hydrostatic_stiffness(
    vertices: np.ndarray,
    triangles: np.ndarray,
    pose: Pose | tuple[float, float, float],
    g_centre: np.ndarray | tuple[float, float, float],
    mass: float,
    rho: float = SEAWATER_DENSITY,
    g: float = GRAVITY,
) -> np.ndarray:
    """Jacobian (3x3) of ``restoring_load`` in (heave, heel, trim), exact for the mesh.

    At an equilibrium at eta = 0 it is ShipDynamics' linear restoring block
    [[C33, 0, C35], [0, C44, 0], [C35, 0, C55]] (symmetric hull) with A_wl, x_F, GM of the mesh.
    """
    hull = HullHydrostatics.unprepared(*_checked_mesh(vertices, triangles))
    return hull.stiffness(pose, _g_centre(g_centre), mass, rho, g)


class HullHydrostatics:
    """A closed mesh checked once and prepared for many hydrostatic evaluations.

    The wholly wet panels' integrals come from a per-panel table (``_panel_table``) by one
    matrix-vector product, so only the few panels cut by the waterline are clipped per call;
    the results equal the module functions' to rounding.
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        self.vertices, self.triangles = _checked_mesh(vertices, triangles)
        self.table: np.ndarray | None = _panel_table(self.vertices, self.triangles)
        self.enclosed_volume = _enclosed_volume(self.vertices, self.triangles)
        self.z_keel = float(self.vertices[:, 2].max())

    @classmethod
    def unprepared(cls, vertices: np.ndarray, triangles: np.ndarray) -> HullHydrostatics:
        """The mesh as given, neither checked nor tabulated: for the module functions' one-off
        evaluations (every panel clipped; ``restoring_load``, ``restoring_potential``,
        ``hydrostatic_stiffness``). Only the restoring methods may be called on it."""
        hull = cls.__new__(cls)
        hull.vertices = np.asarray(vertices, dtype=float)
        hull.triangles = np.asarray(triangles, dtype=np.intp)
        hull.table = None
        return hull

    def properties(
        self,
        pose: Pose | tuple[float, float, float] = Pose(),
        z_g: float | None = None,
        rho: float = SEAWATER_DENSITY,
    ) -> Hydrostatics:
        """As ``hydrostatics``."""
        g_body = None if z_g is None else np.array((0.0, 0.0, float(z_g)))
        return _hydrostatics(self.vertices, self.triangles, self.table, _pose(pose), g_body, rho)

    def restoring_load(
        self,
        pose: Pose | tuple[float, float, float],
        g_centre: np.ndarray | tuple[float, float, float],
        mass: float,
        rho: float = SEAWATER_DENSITY,
        g: float = GRAVITY,
    ) -> tuple[float, float, float]:
        """As the module's ``restoring_load``."""
        pose = _pose(pose)
        r, _, _ = self._balance(pose, g_centre, mass, rho, False)
        return _generalised(r, pose, g)

    def restoring_potential(
        self,
        pose: Pose | tuple[float, float, float],
        g_centre: np.ndarray | tuple[float, float, float],
        mass: float,
        rho: float = SEAWATER_DENSITY,
        g: float = GRAVITY,
    ) -> float:
        """As the module's ``restoring_potential``."""
        return g * self._balance(_pose(pose), g_centre, mass, rho, False)[2]

    def stiffness(
        self,
        pose: Pose | tuple[float, float, float],
        g_centre: np.ndarray | tuple[float, float, float],
        mass: float,
        rho: float = SEAWATER_DENSITY,
        g: float = GRAVITY,
    ) -> np.ndarray:
        """As ``hydrostatic_stiffness``."""
        pose = _pose(pose)
        r, jac, _ = self._balance(pose, g_centre, mass, rho, True)
        return _stiffness(r, jac, pose, g)

    def equilibrium(
        self,
        mass: float,
        g_centre: np.ndarray | tuple[float, float, float],
        rho: float = SEAWATER_DENSITY,
        *,
        length_pp: float | None = None,
        initial_pose: Pose | tuple[float, float, float] | None = None,
    ) -> Equilibrium:
        """As ``floating_equilibrium``."""
        return _equilibrium(self, mass, g_centre, rho, length_pp, initial_pose)

    def _balance(
        self,
        pose: Pose,
        g_centre: np.ndarray | tuple[float, float, float],
        mass: float,
        rho: float,
        jacobian: bool,
    ) -> tuple[np.ndarray, np.ndarray | None, float]:
        return _balance(
            self.vertices,
            self.triangles,
            self.table,
            pose,
            np.asarray(g_centre, dtype=float),
            float(mass),
            rho,
            jacobian,
        )


# --- equilibrium --------------------------------------------------------------------------------


def _solve_heave(
    hull: HullHydrostatics, heel: float, trim: float, mass: float, rho: float
) -> float:
    """Heave at which rho V = mass for fixed heel and trim: V rises monotonically with heave
    from 0 (lowest point at the surface) to the enclosed volume (highest point at the
    surface), so Brent's method on that bracket cannot fail."""

    rotation = rotation_body_to_earth(heel, trim, 0.0)
    z = hull.vertices @ rotation[2]
    lo, hi = -float(z.max()), -float(z.min())

    def excess(heave: float) -> float:
        moments, _, _ = _submerged(
            hull.vertices, hull.triangles, Pose(heave, heel, trim), hull.table
        )
        return rho * float(moments[0]) - mass

    return brent_root(excess, lo, hi, xtol=1e-14 * (hi - lo))


def draughts_at_perpendiculars(
    pose: Pose | tuple[float, float, float], length_pp: float, z_keel: float
) -> tuple[float, float]:
    """(aft, forward) draughts [m] at x = -+Lpp/2: keel (body z = ``z_keel``) to the free
    surface along the body z axis, as read on draught marks. Heel is ignored (centreline)."""
    pose = _pose(pose)
    c, s = math.cos(pose.trim), math.sin(pose.trim)
    half = 0.5 * length_pp
    # on the centreline a body point (x, 0, z) is at Z = heave - x sin(theta) + z cos(theta)
    aft = z_keel + (pose.heave + half * s) / c
    fore = z_keel + (pose.heave - half * s) / c
    return aft, fore


def floating_equilibrium(
    vertices: np.ndarray,
    triangles: np.ndarray,
    mass: float,
    g_centre: np.ndarray | tuple[float, float, float],
    rho: float = SEAWATER_DENSITY,
    *,
    length_pp: float | None = None,
    initial_pose: Pose | tuple[float, float, float] | None = None,
) -> Equilibrium:
    """Heave, heel and trim at which the hull floats freely: rho V = ``mass`` [kg] and B on the
    vertical through G (``g_centre`` = (x_g, y_g, z_g), body frame [m]); ``rho`` [kg/m3].

    Newton's method on the restoring load with the exact hydrostatic stiffness as the
    Jacobian, steps limited to ``MAX_ANGLE_STEP`` in angle and halved until the residual falls;
    where the stiffness is not positive definite, its eigenvalues are taken by magnitude and
    the step must lower the potential, so the search heads for a stable equilibrium (an
    unstable one is only returned from a start on it, e.g. upright with G high and on the
    centreline; ``stable`` says so). Where no step helps, the heave is re-solved by
    bracketing at the current angles (``_solve_heave``), which is also the start (upright)
    unless ``initial_pose`` is given.
    ``length_pp`` [m] (default: the x extent of the mesh) places the perpendiculars for the
    draughts. Raises ValueError naming the quantity for a mass that sinks the hull
    (mass >= rho x enclosed volume), a non-positive mass, an open or inward mesh, or no
    equilibrium within heel +-``MAX_HEEL`` and trim +-``MAX_TRIM``.
    """
    return _equilibrium(
        HullHydrostatics(vertices, triangles), mass, g_centre, rho, length_pp, initial_pose
    )


def _equilibrium(
    hull: HullHydrostatics,
    mass: float,
    g_centre: np.ndarray | tuple[float, float, float],
    rho: float,
    length_pp: float | None,
    initial_pose: Pose | tuple[float, float, float] | None,
) -> Equilibrium:
    g_body = _g_centre(g_centre)
    mass = float(mass)
    if not (math.isfinite(mass) and mass > 0.0):
        raise ValueError(f"floating_equilibrium: mass = {mass!r} kg must be positive")
    if mass >= rho * hull.enclosed_volume:
        raise ValueError(
            f"floating_equilibrium: mass = {mass!r} kg sinks the hull: it is at least the mass of "
            f"water in the enclosed volume, rho x {hull.enclosed_volume:.6g} m3 = "
            f"{rho * hull.enclosed_volume:.6g} kg"
        )
    extent = np.ptp(hull.vertices, axis=0)
    size = float(extent.max())
    lpp = float(extent[0]) if length_pp is None else float(length_pp)
    scale = np.array((mass, mass * size, mass * size))

    if initial_pose is None:
        x = np.array((_solve_heave(hull, 0.0, 0.0, mass, rho), 0.0, 0.0))
    else:
        x = np.array(_pose(initial_pose), dtype=float)

    # heave in units of the mesh size, so that the stiffness has one unit (N.m) throughout
    unit = np.array((size, 1.0, 1.0))

    def evaluate(state: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
        r, jac, potential = hull._balance(Pose(*state), g_body, mass, rho, True)
        return r, jac, potential, float(np.max(np.abs(r / scale)))

    r, jac, potential, norm = evaluate(x)
    iterations = 0
    while norm > EQUILIBRIUM_TOLERANCE:
        iterations += 1
        if iterations > _MAX_ITERATIONS or abs(x[1]) > MAX_HEEL or abs(x[2]) > MAX_TRIM:
            raise ValueError(
                f"floating_equilibrium: no equilibrium found for g_centre = {tuple(float(v) for v in g_body)} m "
                f"and mass = {mass!r} kg within heel +-{MAX_HEEL} rad and trim +-{MAX_TRIM} rad "
                f"(last heel {x[1]:.4g} rad, trim {x[2]:.4g} rad, residual {norm:.3g}): "
                "G too far off the centreline or too high (capsize)?"
            )
        # Newton on the gradient of the potential (restoring load / g) with its Hessian; where
        # the Hessian is not positive definite (near a capsizing or unstable position) its
        # eigenvalues are taken by magnitude, which gives a descent direction of the potential,
        # so the search moves toward a stable equilibrium, not to any stationary point
        pose = Pose(*x)
        gradient = np.array(_generalised(r, pose, 1.0))
        hessian = unit[:, None] * _stiffness(r, jac, pose, 1.0) * unit[None, :]
        eigenvalues, vectors = np.linalg.eigh(0.5 * (hessian + hessian.T))
        convex = eigenvalues.min() > 0.0
        biggest = float(np.abs(eigenvalues).max())
        step = None
        if biggest > 0.0 and np.all(np.isfinite(eigenvalues)):
            modified = np.maximum(np.abs(eigenvalues), 1e-9 * biggest)
            step = -unit * (vectors @ ((vectors.T @ (unit * gradient)) / modified))
        accepted = False
        if step is not None and np.all(np.isfinite(step)):
            # limit the step: angles to MAX_ANGLE_STEP, heave to the mesh size
            factor = min(
                1.0,
                MAX_ANGLE_STEP / max(abs(step[1]), abs(step[2]), 1e-300),
                size / max(abs(step[0]), 1e-300),
            )
            slope = float(gradient @ step)  # < 0: a descent direction
            for _ in range(_MAX_HALVINGS):
                trial = x + factor * step
                r_t, jac_t, potential_t, norm_t = evaluate(trial)
                # convex: any fall of the residual; else the potential must fall (Armijo)
                if norm_t < norm if convex else potential_t <= potential + 1e-4 * factor * slope:
                    x, r, jac, potential, norm = trial, r_t, jac_t, potential_t, norm_t
                    accepted = True
                    break
                factor *= 0.5
        if accepted:
            continue
        if norm < ACCEPTABLE_RESIDUAL:
            break  # at the rounding floor of the volume sums: no step can improve it
        # fallback: the heave that balances the weight at these angles always exists
        x[0] = _solve_heave(hull, x[1], x[2], mass, rho)
        r, jac, potential, norm = evaluate(x)
    pose = Pose(*(float(v) for v in x))
    stiffness = _stiffness(r, jac, pose, GRAVITY)
    stable = bool(np.linalg.eigvalsh(0.5 * (stiffness + stiffness.T)).min() > 0.0)
    props = _hydrostatics(hull.vertices, hull.triangles, hull.table, pose, g_body, rho)
    aft, fore = draughts_at_perpendiculars(pose, lpp, hull.z_keel)
    return Equilibrium(
        pose=pose,
        hydrostatics=props,
        stiffness=stiffness,
        stable=stable,
        mean_draught=0.5 * (aft + fore),
        trim_by_stern=aft - fore,
        residual=(float(r[0]), float(r[1]), float(r[2])),
        iterations=iterations,
    )


def loading_for_draughts(
    vertices: np.ndarray,
    triangles: np.ndarray,
    mean_draught: float,
    trim: float,
    z_g: float,
    rho: float = SEAWATER_DENSITY,
    *,
    length_pp: float | None = None,
) -> Loading:
    """Mass and centre of gravity that float the hull upright in heel at ``mean_draught`` [m]
    with ``trim`` [m] by the stern (draught aft - draught forward at the perpendiculars
    +-Lpp/2, from the baseline, the largest body z of the mesh) and G at height ``z_g`` [m,
    body z].

    theta = atan(trim / Lpp) and heave = (T_mean - z_keel) cos(theta) (the inverse of
    ``draughts_at_perpendiculars``); mass = rho V there, and (x_g, y_g) put G on the vertical
    through B. ``length_pp`` [m] defaults to the x extent of the mesh.
    """
    vertices, triangles = _checked_mesh(vertices, triangles)
    lpp = float(np.ptp(vertices[:, 0])) if length_pp is None else float(length_pp)
    for name, value in (("mean_draught", mean_draught), ("trim", trim), ("z_g", z_g)):
        if not math.isfinite(value):
            raise ValueError(f"loading_for_draughts: {name} = {value!r} m must be finite")
    z_keel = float(vertices[:, 2].max())
    theta = math.atan(trim / lpp)
    pose = Pose((mean_draught - z_keel) * math.cos(theta), 0.0, theta)
    props = _hydrostatics(vertices, triangles, None, pose, None, rho)
    x_b, y_b, z_b = props.centre_of_buoyancy
    c, s = math.cos(theta), math.sin(theta)
    # upright in heel: X = x cos(theta) + z sin(theta) and Y = y; equal X and Y of B and G
    x_g = (x_b * c + z_b * s - z_g * s) / c
    return Loading(mass=props.displacement, x_g=x_g, y_g=y_b, z_g=float(z_g), pose=pose)
