"""A ship resting with its bow on a 1:12 slope: static equilibrium of weight, buoyancy and soil.

The equilibrium heave and trim are solved with the linear hydrostatic restoring of docs/theory.md
§3.4 (Pedersen 1994 eq. 17: heave rho g A_wl, coupling -rho g A_wl x_F, pitch rho g Vol GM_L +
rho g A_wl x_F^2) plus the soil reaction. The check is independent of that linearisation: the
weight (rho g Vol_0 at G) and the buoyancy of the hull mesh clipped at the actual waterline
(divergence theorem over the clipped panels) must balance the soil reaction to within 1 % of
that reaction, in vertical force and in pitch moment. The resting ship must also be holdable
by static friction: reaction tangential to the slope below mu times the normal one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.common.constants import GRAVITY, SEAWATER_DENSITY
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.seabed.soft_soil import SoftSeabed
from scipy.optimize import fsolve

RHO_G = SEAWATER_DENSITY * GRAVITY
SLOPE = 1.0 / 12.0
Z_G = -1.0  # centre of gravity 1 m above the waterline
AT_REST = np.zeros(6)


def _clip_below(tri: np.ndarray) -> list[np.ndarray]:
    """The part z >= 0 of a triangle, as a polygon."""
    out = []
    for i in range(3):
        a, b = tri[i], tri[(i + 1) % 3]
        if a[2] >= 0.0:
            out.append(a)
        if (a[2] >= 0.0) != (b[2] >= 0.0):
            out.append(a + a[2] / (a[2] - b[2]) * (b - a))
    return out


def submerged_volume(vertices: np.ndarray, triangles: np.ndarray) -> tuple[float, np.ndarray]:
    """Volume and centroid of a closed mesh below z = 0 (z down), by the divergence theorem
    with the fields (0,0,z), (0,0,xz), (0,0,z^2/2): the cut face z = 0 contributes nothing.
    The edge-midpoint rule is exact for these quadratic integrands."""
    vol = mx = mz = 0.0
    for tri in vertices[triangles]:
        if tri[:, 2].max() <= 0.0:
            continue
        poly = _clip_below(tri)
        for j in range(1, len(poly) - 1):
            p0, p1, p2 = poly[0], poly[j], poly[j + 1]
            area_z = 0.5 * np.cross(p1 - p0, p2 - p0)[2]
            mids = np.array((p0 + p1, p1 + p2, p2 + p0)) * 0.5
            vol += area_z * mids[:, 2].mean()
            mx += area_z * (mids[:, 0] * mids[:, 2]).mean()
            mz += area_z * (0.5 * mids[:, 2] ** 2).mean()
    return vol, np.array((mx / vol, 0.0, mz / vol))


def waterplane(mesh) -> tuple[float, float, float]:
    """Area, x of its centroid, second moment about the transverse axis through it, of the
    section z = 0 (Green's theorem over the cut segments, oriented by the panel normals)."""
    area = sx = ixx = 0.0
    for tri, n in zip(mesh.vertices[mesh.triangles], mesh.normals):
        wet = tri[:, 2] >= 0.0
        if wet.all() or not wet.any():
            continue
        pts = [
            a + a[2] / (a[2] - b[2]) * (b - a)
            for a, b in ((tri[i], tri[(i + 1) % 3]) for i in range(3))
            if (a[2] >= 0.0) != (b[2] >= 0.0)
        ]
        p, q = pts
        if np.dot(q - p, np.cross(n, (0.0, 0.0, 1.0))) < 0.0:
            p, q = q, p
        cr = p[0] * q[1] - q[0] * p[1]
        area += 0.5 * cr
        sx += cr * (p[0] + q[0]) / 6.0
        ixx += cr * (p[0] ** 2 + p[0] * q[0] + q[0] ** 2) / 12.0
    x_f = sx / area
    return abs(area), x_f, abs(ixx) - abs(area) * x_f**2


@pytest.fixture(scope="module")
def resting_ship():
    # the large-scale test vessel of Pedersen (1994), Table 1 (V-bow; docs/reference_cases.md §2)
    hull = generate_hull(29.55, 6.6, 2.67, 0.66, 4.0, 0.5, "v_bow", "transom", resolution=0.3)
    vol0, centre0 = submerged_volume(hull.vertices, hull.triangles)
    a_wl, x_f, i_f = waterplane(hull)
    gm_l = i_f / vol0 + Z_G - centre0[2]  # KB + BM_L - KG with z down
    g_body = np.array((centre0[0], 0.0, Z_G))  # floats level at zero heave and trim
    # the bed rises north at 1:12; at zero heave and trim it would stand 1.0 m above the keel
    # 14 m forward of midships
    toe_depth = 30.0
    north = (toe_depth - (2.67 - 1.0)) / SLOPE - 100.0 - 14.0
    soil = SoftSeabed(
        {
            "seabed_toe_north": -100.0,
            "seabed_toe_depth": toe_depth,
            "seabed_break_depth": -5.0,
            "seabed_slope_lower": SLOPE,
            "seabed_slope_upper": SLOPE,
        },
        hull,
    )
    weight = RHO_G * vol0

    def soil_earth(heave: float, trim: float):
        r = rotation_body_to_earth(0.0, trim, 0.0)
        f, m, *_ = soil.evaluate(r, np.array((north, 0.0, heave)), AT_REST, AT_REST)
        return r @ f, r @ m

    def residual(x):
        heave, trim = x
        f, m = soil_earth(heave, trim)
        fz = -RHO_G * a_wl * heave + RHO_G * a_wl * x_f * trim + f[2]
        my = RHO_G * a_wl * x_f * heave - (RHO_G * vol0 * gm_l + RHO_G * a_wl * x_f**2) * trim
        return (fz / weight, (my + m[1]) / (weight * 29.55))

    (heave, trim), _, ier, msg = fsolve(residual, (0.0, 0.0), full_output=True)
    assert ier == 1, msg
    return hull, soil, weight, g_body, heave, trim, soil_earth(heave, trim), north


def test_vertical_force_balance_within_one_percent(resting_ship):
    hull, _, weight, _, heave, trim, (f_soil, _), _ = resting_ship
    r = rotation_body_to_earth(0.0, trim, 0.0)
    vertices = hull.vertices @ r.T + (0.0, 0.0, heave)
    vol, _ = submerged_volume(vertices, hull.triangles)
    buoyancy = RHO_G * vol
    assert -f_soil[2] > 0.03 * weight  # the soil carries a real share of the weight
    assert abs(weight - buoyancy + f_soil[2]) < 0.01 * abs(f_soil[2])


def test_pitch_moment_balance_within_one_percent(resting_ship):
    hull, _, weight, g_body, heave, trim, (_, m_soil), _ = resting_ship
    r = rotation_body_to_earth(0.0, trim, 0.0)
    vertices = hull.vertices @ r.T + (0.0, 0.0, heave)
    vol, centre = submerged_volume(vertices, hull.triangles)
    g_earth = r @ g_body + (0.0, 0.0, heave)
    # moments about the body origin, earth axes: M_y = z F_x - x F_z
    m_weight = -g_earth[0] * weight
    m_buoyancy = centre[0] * RHO_G * vol
    assert trim > math.radians(1.0)  # the bow is lifted by the slope
    assert abs(m_weight + m_buoyancy + m_soil[1]) < 0.01 * abs(m_soil[1])


def test_resting_ship_is_held_by_static_friction(resting_ship):
    _, soil, *_, (f_soil, _), _ = resting_ship
    incl = math.atan(SLOPE)
    tangent = np.array((math.cos(incl), 0.0, -math.sin(incl)))
    normal = np.array((-math.sin(incl), 0.0, -math.cos(incl)))
    assert f_soil @ normal > 0.0
    assert abs(f_soil @ tangent) < soil.mu * (f_soil @ normal)
