"""Pedersen's (1994) own soil model: his idealised V-bow and closed-form soil forces.

The second soil model of the soft sea bed (``soil_model = "pedersen1994"``), next to the panel
model of ``soft_soil.py``. P. Terndrup Pedersen, "Analysis of ship groundings on soft sea
beds" (1994), writes the soil reaction for an idealised bow (his section 3.1, Fig. 2): the
flat ship bottom and plane sides through the points A, B, C. Here:

- A: the forefoot, where the stem meets the keel plane, body (x_A, +-b_A, T); B: the stem head
  at the deck, (x_A + (T - z_deck) tan(rake), +-b_A, z_deck); C: where the bottom edge from A
  reaches the flat bottom's half-breadth b_C, (x_A - (b_C - b_A)/tan(alpha), +-b_C, T).
  Faces (convex plane polygons, body frame, z down): the flat bottom z = T from A to the aft
  perpendicular (its planform the wedge A-C-C'-A' and the parallel part aft of C), the two
  plane sides A-C-(C + B - A)-B, and, for b_A > 0, a flat stem plate between the two stem lines;
- the part of each face below the bilinear bed is clipped exactly (plane faces, plane bed
  segments: convex polygons), so area, centroid, depths, widths and extents are closed form;
- pore-water pressure (eq. 12): F_p = 1/2 C_m V_R kappa per face, C_m V_R the added-mass volume
  of the flat elliptic plate with the buried part's area and inertia-ellipse aspect moving normal
  to itself ((4/3) pi a b^2 / E(1 - b^2/a^2), a >= b), kappa of eq. 10 from the face's normal
  motion (``pedersen_pore_pressure_drive``: its whole normal velocity, its penetration normal
  to the bed, or the first for the sides and the second for the bottom), 1/k_e = 1/k + b |w_a| (eq. 6), |w_a| = max(v_n, 0)
  or a fraction of it (``pedersen_engelund_velocity``); compressive only;
- drained rupture: bottom Q_max = s_gamma integral 1/2 gamma' N_gamma B(x)^2 dx (eq. 14, B(x)
  the width of the buried bottom, s_gamma = 1 - 0.4 B_max/L_max), mobilised linearly over
  delta B_max of compression and unloaded over the same distance (delta = 0.03, the plastic
  offset is the model's history); sides and stem e_s = gamma' d_p K_gamma (eq. 13);
- Coulomb friction mu times each face's normal force against its sliding velocity.

Every formula shared with the panel model is imported from ``soft_soil`` (Engelund's k and b,
Rankine's K_p, Vesic's N_gamma, s_gamma, the sand parameters, the bed geometry). FMI-free;
``SeabedModel`` dispatches to it. Derivations and choices: docs/theory.md §5.9.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..common.constants import GRAVITY
from ..common.variables import (
    SHIP_BREADTH_MAX,
    SHIP_LENGTH_MAX,
    ParameterError,
    Variable,
    parameter,
)
from .bathymetry import BilinearSlope
from .soft_soil import (
    GRAIN_SHAPES,
    engelund_nonlinear_factor,
    engelund_permeability,
    rankine_passive_coefficient,
    shape_factor,
    vesic_bearing_factor,
)

SOIL_MODELS = ("panel", "pedersen1994")
PORE_DRIVES = ("bed_normal", "plane_normal", "sides_plane_bottom_bed")
#: readings of the "average relative flow velocity" |w_a| of Engelund's term (eq. 6), as a
#: fraction of the face's normal velocity: the face's own (1), the power-equivalent mean over
#: the flow of Pedersen's circle (Fig. 1, 1/2) and of the flat plate (4/pi), or Darcy's law
#: alone (eq. 5, 0); docs/theory.md section 5.9
ENGELUND_VELOCITIES = {
    "face_normal": 1.0,
    "circle_mean": 0.5,
    "plate_mean": 4.0 / math.pi,
    "none": 0.0,
}

_DEG = math.pi / 180.0

PEDERSEN1994_PARAMETERS: tuple[Variable, ...] = (
    parameter(
        "soil_model",
        "panel",
        "1",
        "Soft sea bed: soil model. 'panel' = Pedersen's soil physics integrated over every "
        "buried hull panel (docs/theory.md §5.2-5.5); 'pedersen1994' = Pedersen's own idealised "
        "bow (flat bottom, plane sides through A, B, C) with his closed-form forces (§5.9)",
        choices=SOIL_MODELS,
    ),
    parameter(
        "pedersen_forefoot_x",
        math.nan,
        "m",
        "pedersen1994: body x of the forefoot A (stem meets keel plane); NaN = Lpp/2 - T "
        "tan(pedersen_stem_rake), so that the stem meets the waterline at the FP",
        minimum=-SHIP_LENGTH_MAX,
        maximum=SHIP_LENGTH_MAX,
        auto=True,
    ),
    parameter(
        "pedersen_entrance_half_angle",
        10.0 * _DEG,
        "rad",
        "pedersen1994: plan angle alpha between the bottom edge A-C (foot of a plane side) and "
        "the centreline",
        minimum=1.0 * _DEG,
        maximum=80.0 * _DEG,
    ),
    parameter(
        "pedersen_bottom_half_breadth",
        math.nan,
        "m",
        "pedersen1994: half-breadth b_C of the flat bottom aft of C; NaN = B/2 (a wall-sided "
        "section without bilge rounding)",
        minimum=0.0,
        min_exclusive=True,
        maximum=0.5 * SHIP_BREADTH_MAX,
        auto=True,
    ),
    parameter(
        "pedersen_stem_half_breadth",
        0.0,
        "m",
        "pedersen1994: half-breadth b_A of the bottom at the forefoot; 0 = the plane sides meet "
        "in a sharp stem, > 0 = a flat stem plate of breadth 2 b_A between them",
        minimum=0.0,
        maximum=0.5 * SHIP_BREADTH_MAX,
    ),
    parameter(
        "pedersen_stem_rake",
        0.0,
        "rad",
        "pedersen1994: rake of the stem line A-B from the vertical (0 = vertical stem, plane "
        "sides vertical)",
        minimum=0.0,
        maximum=60.0 * _DEG,
        max_exclusive=True,
    ),
    parameter(
        "pedersen_pore_pressure_drive",
        "plane_normal",
        "1",
        "pedersen1994: motion that drives the pore-water flow at a face (eq. 10): 'bed_normal' "
        "= the face's penetration normal to the bed, (n . e)(v . e), e into the bed; "
        "'plane_normal' = the face's whole normal velocity v . n relative to the soil at rest; "
        "'sides_plane_bottom_bed' = the sides and stem as 'plane_normal', the bottom as "
        "'bed_normal'",
        choices=PORE_DRIVES,
    ),
    parameter(
        "pedersen_engelund_velocity",
        "face_normal",
        "1",
        "pedersen1994: the average relative flow velocity |w_a| of Engelund's term b |w_a| "
        "(eq. 6): 'face_normal' = the face's normal velocity max(v_n, 0); 'circle_mean' = "
        "v_n/2 and 'plate_mean' = 4 v_n/pi, the flow's power-equivalent mean around Pedersen's "
        "circle (Fig. 1) and around a flat plate; 'none' = Darcy's law alone (eq. 5)",
        choices=tuple(ENGELUND_VELOCITIES),
    ),
)

PEDERSEN1994_PARAMETER_NAMES = tuple(v.name for v in PEDERSEN1994_PARAMETERS)


def complete_elliptic_e(m: float) -> float:
    """E(m), the complete elliptic integral of the second kind of parameter m = k^2 in [0, 1],
    by the arithmetic-geometric mean (Abramowitz & Stegun 1964, 17.6.3-17.6.4):
    E = K (1 - sum 2^(n-1) c_n^2), K = pi / (2 a_N), c_0^2 = m, c_(n+1) = (a_n - b_n)/2.
    Converges quadratically: machine precision in at most six steps below m = 1 - 1e-12.
    Written out here so that the FMU needs no scipy (scipy.special costs 0.3 s to import)."""
    if not 0.0 <= m <= 1.0:
        raise ValueError(f"complete_elliptic_e: m = {m!r} outside [0, 1]")
    if m == 1.0:
        return 1.0
    a, b = 1.0, math.sqrt(1.0 - m)
    total, power = 0.5 * m, 0.5  # the n = 0 term 2^(-1) c_0^2
    for _ in range(64):  # at most six steps do the work; the cap guards a last-ulp cycle
        if a - b <= 4e-16 * a:
            break
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        power *= 2.0
        total += power * c * c
    return 0.5 * math.pi / a * (1.0 - total)


def elliptic_plate_added_volume(area: float, aspect: float) -> float:
    """C_m V_R [m3] of a flat elliptic plate moving normal to itself in unbounded fluid: the
    added mass / density (4/3) pi a b^2 / E(m), m = 1 - (b/a)^2 (Lamb 1932, §373; E the
    complete elliptic integral of the second kind), for the plate of given ``area`` = pi a b
    and ``aspect`` = a/b >= 1. A disc of radius R gives (8/3) R^3; a long plate (pi/6) L B^2."""
    if area <= 0.0:
        return 0.0
    aspect = max(aspect, 1.0)
    b = math.sqrt(area / (math.pi * aspect))
    return 4.0 / 3.0 * math.pi * aspect * b**3 / complete_elliptic_e(1.0 - 1.0 / (aspect * aspect))


def clip_polygon(points: list[tuple[float, float, float]], values: list[float]) -> list:
    """The part of a convex polygon (vertices in order, float triples) where a linear
    function, ``values`` at the vertices, is >= 0 (Sutherland-Hodgman with one plane); []
    when nothing remains."""
    out = []
    n = len(points)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        fi, fj = values[i], values[j]
        if fi >= 0.0:
            out.append(points[i])
        if (fi >= 0.0) != (fj >= 0.0):
            t = fi / (fi - fj)
            (xi, yi, zi), (xj, yj, zj) = points[i], points[j]
            out.append((xi + t * (xj - xi), yi + t * (yj - yi), zi + t * (zj - zi)))
    return out if len(out) >= 3 else []


def polygon_area_centroid(
    points: list[tuple[float, float, float]], normal: tuple[float, float, float]
) -> tuple[float, tuple[float, float, float]]:
    """Area and centroid of a plane polygon (float triples) with unit ``normal`` (fan
    triangulation)."""
    nx, ny, nz = normal
    x0, y0, z0 = points[0]
    area = sx = sy = sz = 0.0
    for i in range(1, len(points) - 1):
        ax, ay, az = points[i][0] - x0, points[i][1] - y0, points[i][2] - z0
        bx, by, bz = points[i + 1][0] - x0, points[i + 1][1] - y0, points[i + 1][2] - z0
        a = 0.5 * ((ay * bz - az * by) * nx + (az * bx - ax * bz) * ny + (ax * by - ay * bx) * nz)
        area += a
        sx += a * (x0 + (ax + bx) / 3.0)
        sy += a * (y0 + (ay + by) / 3.0)
        sz += a * (z0 + (az + bz) / 3.0)
    if area == 0.0:
        n = len(points)
        return 0.0, (sum(p[0] for p in points) / n, sum(p[1] for p in points) / n,
                     sum(p[2] for p in points) / n)  # fmt: skip
    return abs(area), (sx / area, sy / area, sz / area)


def polygon_second_moments(
    points: list[tuple[float, float, float]],
    origin: tuple[float, float, float],
    u1: tuple[float, float, float],
    u2: tuple[float, float, float],
) -> tuple[float, float, float]:
    """(I_11, I_22, I_12) = integrals of s1^2, s2^2, s1 s2 dA of a plane polygon (float
    triples) about ``origin``, s1 = (p - origin) . u1, s2 = (p - origin) . u2 (exact, shoelace
    formulas)."""
    ox, oy, oz = origin
    xs = [(x - ox) * u1[0] + (y - oy) * u1[1] + (z - oz) * u1[2] for x, y, z in points]
    ys = [(x - ox) * u2[0] + (y - oy) * u2[1] + (z - oz) * u2[2] for x, y, z in points]
    n = len(xs)
    c_sum = i_yy = i_xx = i_xy = 0.0
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        x, y, xn, yn = xs[i], ys[i], xs[j], ys[j]
        c = x * yn - xn * y
        c_sum += c
        i_yy += c * (x * x + x * xn + xn * xn)
        i_xx += c * (y * y + y * yn + yn * yn)
        i_xy += c * (x * yn + 2.0 * x * y + 2.0 * xn * yn + xn * y)
    sign = 1.0 if c_sum >= 0.0 else -1.0
    return sign * i_yy / 12.0, sign * i_xx / 12.0, sign * i_xy / 24.0


def width_integrals(points: list[tuple[float, float, float]]) -> tuple[float, float, float]:
    """For a convex polygon in a plane z = const (body x, y of ``points``): the integrals of
    B(x)^2 dx and x B(x)^2 dx over its x-extent, B(x) its y-width at x, and its largest
    width B_max (exact: B is linear between the vertices' x)."""
    xs = sorted({p[0] for p in points})
    if len(xs) < 2:
        return 0.0, 0.0, 0.0
    n = len(points)
    edges = [(points[i][0], points[i][1], points[(i + 1) % n][0], points[(i + 1) % n][1])
             for i in range(n)]  # fmt: skip
    widths = []
    for xv in xs:
        lo, hi = math.inf, -math.inf
        for x0, y0, x1, y1 in edges:
            if min(x0, x1) <= xv <= max(x0, x1):
                if x1 == x0:
                    lo, hi = min(lo, y0, y1), max(hi, y0, y1)
                else:
                    c = y0 + (xv - x0) / (x1 - x0) * (y1 - y0)
                    lo, hi = min(lo, c), max(hi, c)
        widths.append(hi - lo)
    i2 = ix = 0.0
    for k in range(len(xs) - 1):
        xa, xb, wa, wb = xs[k], xs[k + 1], widths[k], widths[k + 1]
        dx, wm, xm = xb - xa, 0.5 * (wa + wb), 0.5 * (xa + xb)
        # Simpson's rule: exact for the quadratic B^2 and the cubic x B^2 on each interval
        i2 += dx / 6.0 * (wa * wa + 4.0 * wm * wm + wb * wb)
        ix += dx / 6.0 * (xa * wa * wa + 4.0 * xm * wm * wm + xb * wb * wb)
    return i2, ix, max(widths)


class IdealisedBow:
    """Pedersen's Fig. 2 V-bow as plane faces in the body frame (x forward, y starboard, z down,
    keel at z = T); see the module docstring for the points A, B, C."""

    def __init__(
        self,
        length_pp: float,
        draught: float,
        depth: float,
        forefoot_x: float,
        entrance_half_angle: float,
        bottom_half_breadth: float,
        stem_half_breadth: float,
        stem_rake: float,
    ) -> None:
        t, z_deck = draught, -(depth - draught)
        b_a, b_c = stem_half_breadth, bottom_half_breadth
        if not b_a < b_c:
            from ..common.variables import ParameterError

            raise ParameterError(
                "pedersen_stem_half_breadth",
                b_a,
                f"less than the flat bottom's half-breadth b_C = {b_c:g} m",
                "m",
            )
        x_a = forefoot_x
        x_c = x_a - (b_c - b_a) / math.tan(entrance_half_angle)
        x_aft = min(-0.5 * length_pp, x_c)
        x_b = x_a + (t - z_deck) * math.tan(stem_rake)
        self.points = {
            "A": (x_a, b_a, t),
            "B": (x_b, b_a, z_deck),
            "C": (x_c, b_c, t),
        }
        self.draught, self.x_aft = t, x_aft
        faces: list[tuple[str, str, np.ndarray, np.ndarray]] = []
        bottom = [(x_a, b_a), (x_c, b_c), (x_aft, b_c), (x_aft, -b_c), (x_c, -b_c), (x_a, -b_a)]
        if b_a == 0.0:
            bottom = bottom[:-1]
        faces.append(
            (
                "bottom",
                "bottom",
                np.array([(x, y, t) for x, y in bottom]),
                np.array((0.0, 0.0, 1.0)),
            )
        )
        for side, sign in (("starboard", 1.0), ("port", -1.0)):
            a = np.array((x_a, sign * b_a, t))
            c = np.array((x_c, sign * b_c, t))
            b = np.array((x_b, sign * b_a, z_deck))
            n = np.cross(c - a, b - a)
            n /= np.linalg.norm(n)
            if n[1] * sign < 0.0:
                n = -n
            faces.append((side, "side", np.array((a, c, c + b - a, b)), n))
        if b_a > 0.0:
            n = np.array((1.0, 0.0, math.tan(stem_rake)))
            faces.append(
                (
                    "stem",
                    "side",
                    np.array(
                        ((x_a, -b_a, t), (x_a, b_a, t), (x_b, b_a, z_deck), (x_b, -b_a, z_deck))
                    ),
                    n / np.linalg.norm(n),
                )
            )
        #: (name, kind, vertices (n, 3), outward unit normal, in-plane orthonormal basis)
        self.faces = []
        for name, kind, points, normal in faces:
            u1 = np.cross(normal, (0.0, 1.0, 0.0) if abs(normal[1]) < 0.9 else (1.0, 0.0, 0.0))
            u1 /= np.linalg.norm(u1)
            self.faces.append((name, kind, points, normal, (u1, np.cross(normal, u1))))


class Pedersen1994Soil:
    """Pedersen's closed-form soil reaction on his idealised bow; the same interface as
    ``soft_soil.SoftSeabed`` (evaluate, clearance, components, commit, get_state, set_state).

    ``parameters``: the checked Seabed parameters (hull particulars, the sand of
    ``SOIL_PARAMETERS``, the ``pedersen_*`` geometry)."""

    def __init__(self, parameters: Mapping[str, Any]) -> None:
        p = parameters
        self.parameters = p
        if p.get("bathymetry_file"):
            raise ParameterError(
                "bathymetry_file",
                p["bathymetry_file"],
                "empty with soil_model = 'pedersen1994' (its closed form integrates over the "
                "bilinear slope's planes; a chart needs soil_model = 'panel')",
            )
        self.bed = BilinearSlope(p)
        alpha, beta = GRAIN_SHAPES[p["soil_grain_shape"]]
        e = float(p["soil_void_ratio"])
        d = float(p["soil_grain_diameter"])
        k = float(p["soil_permeability"])
        if math.isnan(k):
            k = engelund_permeability(d, e, alpha, float(p["soil_pore_water_viscosity"]))
        self.permeability = k
        self.nonlinear_factor = engelund_nonlinear_factor(d, e, beta)
        #: |w_a| / v_n of eq. 6 (``pedersen_engelund_velocity``)
        self.engelund_fraction = ENGELUND_VELOCITIES[p["pedersen_engelund_velocity"]]
        self.rho_w = float(p["soil_pore_water_density"])
        self.rho_g = self.rho_w * GRAVITY
        #: rho_w (1+e)/e of eq. 10: pore water accelerated through the skeleton
        self.pore_inertia = self.rho_w * (1.0 + e) / e
        self.gamma = float(p["soil_submerged_unit_weight"])
        phi = float(p["soil_friction_angle"])
        self.k_gamma = rankine_passive_coefficient(phi)
        self.n_gamma = vesic_bearing_factor(phi)
        self.mu = float(p["steel_soil_friction"])
        self.mobilisation = float(p["soil_mobilisation_fraction"])
        self.v_reg = float(p["soil_regularisation_velocity"])
        drive = p["pedersen_pore_pressure_drive"]
        #: face kinds whose pore flow is driven by their whole normal velocity (the others:
        #: by their penetration normal to the bed)
        self.plane_normal_kinds = {
            "plane_normal": ("bottom", "side"),
            "bed_normal": (),
            "sides_plane_bottom_bed": ("side",),
        }[drive]
        length, breadth, draught = float(p["length_pp"]), float(p["breadth"]), float(p["draught"])
        rake = float(p["pedersen_stem_rake"])
        x_a = float(p["pedersen_forefoot_x"])
        if math.isnan(x_a):
            x_a = 0.5 * length - draught * math.tan(rake)
        b_c = float(p["pedersen_bottom_half_breadth"])
        if math.isnan(b_c):
            b_c = 0.5 * breadth
        self.bow = IdealisedBow(
            length,
            draught,
            float(p["depth"]),
            x_a,
            float(p["pedersen_entrance_half_angle"]),
            b_c,
            float(p["pedersen_stem_half_breadth"]),
            rake,
        )
        bed = self.bed
        #: the three bed planes: depth = d_k - t_k s (s upslope distance from the toe)
        self._planes = (
            (bed.toe_depth, 0.0),
            (bed.toe_depth, bed.slope_lower),
            (bed.break_depth + bed.slope_upper * bed.s_break, bed.slope_upper),
        )
        self._bed_normals = np.array(bed._normals)  # outward (into the water), NED
        self._s0 = bed.toe_north * bed.cos_az + bed.toe_east * bed.sin_az
        self._upslope = (bed.cos_az, bed.sin_az, 0.0)
        self._last: tuple[bytes, dict[str, Any] | None] | None = None
        self._last_terms: tuple[bytes, Any] | None = None
        self.plastic = 0.0
        # the faces as plain floats for the evaluation (see _pieces)
        self._faces = [
            (name, kind, [tuple(v) for v in points.tolist()], tuple(normal.tolist()))
            for name, kind, points, normal, _ in self.bow.faces
        ]
        self._normals = {face[0]: face[3] for face in self._faces}
        self._bases = {
            name: (tuple(u1.tolist()), tuple(u2.tolist()))
            for name, _, _, _, (u1, u2) in self.bow.faces
        }
        self._cos_beta = tuple(-float(n[2]) for n in self._bed_normals)

    @property
    def plastic(self) -> float:
        """Plastic offset U_p [m] of the bottom's loading/unloading law (the model's history)."""
        return self._plastic

    @plastic.setter
    def plastic(self, value: float) -> None:
        self._plastic = float(value)
        self._last_terms = None  # the bottom's bearing depends on U_p

    # --- geometry at a pose -------------------------------------------------------------
    # Plain-float geometry: a face has at most six vertices, where numpy's per-call cost
    # (1-2 us) would be most of the work.
    def _pieces(self, r: np.ndarray, position: np.ndarray) -> tuple[list[dict[str, Any]], float]:
        """Buried parts of every face at a pose (one per face and bed segment), and the smallest
        vertical gap of the faces above the bed (negative in contact)."""
        ux, uy, uz = self._upslope
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r.tolist()
        px, py, pz = position.tolist()
        # s(p) = g_s . p + c_s (upslope distance of a body point), z(p) = g_z . p + c_z
        gs = (r00 * ux + r10 * uy + r20 * uz, r01 * ux + r11 * uy + r21 * uz,
              r02 * ux + r12 * uy + r22 * uz)  # fmt: skip
        c_s = px * ux + py * uy + pz * uz - self._s0
        gz = (r20, r21, r22)
        c_z = pz
        s_break = self.bed.s_break
        gap = math.inf
        pieces = []
        cos_beta_k = self._cos_beta
        for name, kind, points, normal in self._faces:
            s = [x * gs[0] + y * gs[1] + z * gs[2] + c_s for x, y, z in points]
            s_min, s_max = min(s), max(s)
            for k, (d_k, t_k) in enumerate(self._planes):
                lo = -math.inf if k == 0 else (0.0 if k == 1 else s_break)
                hi = 0.0 if k == 0 else (s_break if k == 1 else math.inf)
                if s_max <= lo or s_min > hi:
                    continue
                # f = z_earth - depth_k(s): the vertical depth of a point below this plane
                g0, g1, g2 = gz[0] + t_k * gs[0], gz[1] + t_k * gs[1], gz[2] + t_k * gs[2]
                offset = c_z - d_k + t_k * c_s
                f_face = [x * g0 + y * g1 + z * g2 + offset for x, y, z in points]
                if max(f_face) <= 0.0:  # the whole face above this plane: nothing buried
                    gap = min(gap, -max(f_face))
                    continue
                poly = points
                if lo > -math.inf:
                    poly = clip_polygon(poly, [x * gs[0] + y * gs[1] + z * gs[2] + c_s - lo
                                        for x, y, z in poly])  # fmt: skip
                if hi < math.inf and poly:
                    poly = clip_polygon(poly, [hi - (x * gs[0] + y * gs[1] + z * gs[2] + c_s)
                                        for x, y, z in poly])  # fmt: skip
                if not poly:
                    continue
                f = [x * g0 + y * g1 + z * g2 + offset for x, y, z in poly]
                f_max = max(f)
                gap = min(gap, -f_max)
                if f_max <= 0.0:
                    continue
                buried = clip_polygon(poly, f)
                if not buried:
                    continue
                area, centroid = polygon_area_centroid(buried, normal)
                if area <= 0.0:
                    continue
                cx, cy, cz = centroid
                pieces.append(
                    {
                        "face": name,
                        "kind": kind,
                        "points": buried,
                        "area": area,
                        "centroid": centroid,
                        "depth": cx * g0 + cy * g1 + cz * g2 + offset,  # vertical, at the centroid
                        "max_depth": max(x * g0 + y * g1 + z * g2 + offset for x, y, z in buried),
                        "cos_beta": cos_beta_k[k],
                        "into_soil": k,  # the bed plane: its normal at this pose, _contact
                    }
                )
        return pieces, gap

    def _contact(self, r: np.ndarray, position: np.ndarray) -> dict[str, Any]:
        key = r.tobytes() + position.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        # the bed normals in the body frame (e, into the soil) at this attitude
        into_soil = [tuple((-(r.T @ n)).tolist()) for n in self._bed_normals]
        pieces, gap = self._pieces(r, position)
        faces: dict[str, list[dict[str, Any]]] = {}
        for piece in pieces:
            faces.setdefault(piece["face"], []).append(piece)
        merged = {}
        for name, parts in faces.items():
            normal = self._normals[name]
            area = sum(q["area"] for q in parts)
            cx = sum(q["area"] * q["centroid"][0] for q in parts) / area
            cy = sum(q["area"] * q["centroid"][1] for q in parts) / area
            cz = sum(q["area"] * q["centroid"][2] for q in parts) / area
            centroid = (cx, cy, cz)
            largest = max(parts, key=lambda q: q["area"])
            # the inertia ellipse of the buried part about its centroid (in-plane basis)
            u1, u2 = self._bases[name]
            i11 = i22 = i12 = 0.0
            for q in parts:
                m11, m22, m12 = polygon_second_moments(q["points"], centroid, u1, u2)
                i11, i22, i12 = i11 + m11, i22 + m22, i12 + m12
            mean, half = 0.5 * (i11 + i22), math.hypot(0.5 * (i11 - i22), i12)
            aspect = math.sqrt((mean + half) / max(mean - half, 1e-12 * (mean + half), 1e-300))
            face = {
                "kind": parts[0]["kind"],
                "normal": normal,
                "area": area,
                "centroid": centroid,
                "depth_integral": sum(q["area"] * q["depth"] for q in parts),
                "max_depth": max(q["max_depth"] for q in parts),
                "max_depth_normal": max(q["max_depth"] * q["cos_beta"] for q in parts),
                "into_soil": into_soil[largest["into_soil"]],
                "added_volume": elliptic_plate_added_volume(area, aspect),
                "aspect": aspect,
            }
            if parts[0]["kind"] == "bottom":
                i2 = ix = b_max = 0.0
                x_lo, x_hi = math.inf, -math.inf
                for q in parts:
                    a2, ax, bq = width_integrals(q["points"])
                    i2, ix, b_max = i2 + a2, ix + ax, max(b_max, bq)
                    x_lo = min(x_lo, min(pt[0] for pt in q["points"]))
                    x_hi = max(x_hi, max(pt[0] for pt in q["points"]))
                face.update(
                    width_squared=i2,
                    width_squared_x=ix / i2 if i2 > 0.0 else cx,
                    b_max=b_max,
                    l_max=x_hi - x_lo,
                )
            merged[name] = face
        geo = {"faces": merged, "gap": gap}
        self._last = (key, geo)
        return geo

    # --- forces -------------------------------------------------------------------------
    def _face_terms(
        self, rotation: np.ndarray, position: np.ndarray, nu: np.ndarray, nu_dot: np.ndarray
    ) -> tuple[dict[str, Any], list[tuple[Any, ...]]]:
        """The force terms of every buried face at a state, as plain floats (cached for the
        last state: evaluate, commit and the Jacobian ask for the same one). Per face:
        (name, face, velocity of its centroid, v_normal, the pore drive's v_n and its d v_n /
        d vel direction, pore force, drained force, s_gamma, the drained force's point)."""
        r = np.asarray(rotation, dtype=float)
        position = np.asarray(position, dtype=float)
        nu = np.asarray(nu, dtype=float)
        nu_dot = np.asarray(nu_dot, dtype=float)
        key = r.tobytes() + position.tobytes() + nu.tobytes() + nu_dot.tobytes()
        if self._last_terms is not None and self._last_terms[0] == key:
            return self._last_terms[1]
        geo = self._contact(r, position)
        u, v, w, p, q, rr = nu.tolist()
        ud, vd, wd, pd, qd, rd = nu_dot.tolist()
        records = []
        for name, face in geo["faces"].items():
            (nx, ny, nz), (cx, cy, cz) = face["normal"], face["centroid"]
            # velocity and acceleration of the centroid: v + w x c, a + w' x c + w x (v + w x c)
            vx, vy, vz = u + q * cz - rr * cy, v + rr * cx - p * cz, w + p * cy - q * cx
            ax = ud + qd * cz - rd * cy + q * vz - rr * vy
            ay = vd + rd * cx - pd * cz + rr * vx - p * vz
            az = wd + pd * cy - qd * cx + p * vy - q * vx
            v_normal = vx * nx + vy * ny + vz * nz
            # pore water, eq. 12 with kappa of eq. 10 and 1/k_e of eq. 6
            if face["kind"] in self.plane_normal_kinds:
                vn, an, drive = v_normal, ax * nx + ay * ny + az * nz, (nx, ny, nz)
            else:
                ex, ey, ez = face["into_soil"]
                cos_a = nx * ex + ny * ey + nz * ez
                if cos_a > 0.0:
                    vn = cos_a * (vx * ex + vy * ey + vz * ez)
                    an = cos_a * (ax * ex + ay * ey + az * ez)
                    drive = (cos_a * ex, cos_a * ey, cos_a * ez)
                else:
                    vn = an = 0.0
                    drive = (0.0, 0.0, 0.0)
            flow = self.engelund_fraction * max(vn, 0.0)
            drag = self.rho_g * (1.0 / self.permeability + self.nonlinear_factor * flow)
            kappa = self.pore_inertia * an + drag * vn
            pore = max(0.5 * face["added_volume"] * kappa, 0.0)
            # drained rupture
            if face["kind"] == "bottom":
                s_gamma = shape_factor(face["b_max"], face["l_max"])
                q_max = s_gamma * 0.5 * self.gamma * self.n_gamma * face["width_squared"]
                yield_distance = self.mobilisation * face["b_max"]
                compression = face["max_depth_normal"] - self.plastic
                mobilised = min(max(compression / yield_distance, 0.0), 1.0)
                drained = q_max * mobilised
                # the bearing load per unit length grows as B(x)^2: its centre
                point_drained = (face["width_squared_x"], cy, cz)
            else:
                release = min(max(1.0 + v_normal / self.v_reg, 0.0), 1.0)
                drained = self.gamma * self.k_gamma * face["depth_integral"] * release
                s_gamma = math.nan
                point_drained = (cx, cy, cz)
            records.append(
                (name, face, (vx, vy, vz), v_normal, vn, drive, pore, drained, s_gamma,
                 point_drained)
            )  # fmt: skip
        self._last_terms = (key, (geo, records))
        return geo, records

    def _friction(
        self, face: dict[str, Any], vel: tuple[float, float, float], v_normal: float, load: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], float]:
        """Coulomb friction mu ``load`` against the centroid's sliding velocity t (regularised,
        §5.5): (force, t, |t|_reg)."""
        nx, ny, nz = face["normal"]
        tx, ty, tz = vel[0] - v_normal * nx, vel[1] - v_normal * ny, vel[2] - v_normal * nz
        norm = math.sqrt(tx * tx + ty * ty + tz * tz + self.v_reg * self.v_reg)
        k = -self.mu * load / norm
        return (k * tx, k * ty, k * tz), (tx, ty, tz), norm

    def _reaction(
        self, rotation: np.ndarray, position: np.ndarray, nu: np.ndarray, nu_dot: np.ndarray
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """Per face (body frame, numpy): the ``pore``, ``drained`` and ``friction`` forces,
        their ``point`` and ``point_drained``, ``area``, ``s_gamma`` and the magnitudes."""
        geo, records = self._face_terms(rotation, position, nu, nu_dot)
        terms = {}
        for name, face, vel, v_normal, _, _, pore, drained, s_gamma, point_drained in records:
            n = np.array(face["normal"])
            friction, _, _ = self._friction(face, vel, v_normal, pore + drained)
            terms[name] = {
                "pore": -pore * n,
                "drained": -drained * n,
                "friction": np.array(friction),
                "point": np.array(face["centroid"]),
                "point_drained": np.array(point_drained),
                "area": face["area"],
                "s_gamma": s_gamma,
                "pore_magnitude": pore,
                "drained_magnitude": drained,
            }
        return geo, terms

    def evaluate(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, bool]:
        """Soil reaction at a pose; no state change. Same returns as ``SoftSeabed.evaluate``:
        (force_body [N], moment_body about the origin [N m], penetration [m] (largest vertical
        depth of the bow below the bed), contact point [m] (centroid of the buried area),
        in_contact)."""
        geo, records = self._face_terms(rotation, position_earth, nu, nu_dot)
        if not records:
            return np.zeros(3), np.zeros(3), 0.0, np.zeros(3), False
        fx = fy = fz = mx = my = mz = 0.0
        area = px = py = pz = 0.0
        for _, face, vel, v_normal, _, _, pore, drained, _, point_drained in records:
            nx, ny, nz = face["normal"]
            cx, cy, cz = face["centroid"]
            (gx, gy, gz), _, _ = self._friction(face, vel, v_normal, pore + drained)
            # pore pressure and friction at the centroid, the drained force at its own point
            ax, ay, az = gx - pore * nx, gy - pore * ny, gz - pore * nz
            bx, by, bz = -drained * nx, -drained * ny, -drained * nz
            dx, dy, dz = point_drained
            fx, fy, fz = fx + ax + bx, fy + ay + by, fz + az + bz
            mx += (cy * az - cz * ay) + (dy * bz - dz * by)
            my += (cz * ax - cx * az) + (dz * bx - dx * bz)
            mz += (cx * ay - cy * ax) + (dx * by - dy * bx)
            a = face["area"]
            area, px, py, pz = area + a, px + a * cx, py + a * cy, pz + a * cz
        penetration = max(f["max_depth"] for f in geo["faces"].values())
        return (
            np.array((fx, fy, fz)),
            np.array((mx, my, mz)),
            float(penetration),
            np.array((px / area, py / area, pz / area)),
            True,
        )

    def velocity_jacobian(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> np.ndarray:
        """C = -d(force, moment)/d(nu) of ``evaluate`` at a pose (6 x 6, rows Fx Fy Fz Mx My
        Mz, columns u v w p q r; no state change): the soil reaction's damping, for a ship that
        integrates it implicitly (docs/theory.md §5.5, §5.9). Per face, with the velocity of
        its centroid vel = v + omega x c (d vel/d nu = [I | -[c]x]): the pore force's
        d kappa/d v_n = rho g (1/k + 2 b f v_n) along the drive's direction (n, or
        (n . e) e for a bed-normal drive; Engelund's term is b f max(v_n, 0) v_n), the side
        pressure's release over (-v_reg, 0), and Coulomb friction mu N t/|t|_reg, t the
        centroid's sliding velocity. The acceleration term of kappa and the switches (a face
        whose pore force is clipped at 0) contribute nothing. Zero out of contact."""
        _, records = self._face_terms(rotation, position_earth, nu, nu_dot)
        if not records:
            return np.zeros((6, 6))
        darcy = self.rho_g / self.permeability
        resistivity = self.rho_g * self.nonlinear_factor * self.engelund_fraction
        rows = []  # per face: n, slip, d N/d vel, centroid, mu N/|t|
        for _, face, vel, v_normal, vn, drive, pore, drained, _, _ in records:
            nx, ny, nz = face["normal"]
            # d N/d vel of the face's normal force N = pore + drained (each >= 0)
            dx = dy = dz = 0.0
            if pore > 0.0:
                k = 0.5 * face["added_volume"] * (darcy + 2.0 * resistivity * max(vn, 0.0))
                dx, dy, dz = k * drive[0], k * drive[1], k * drive[2]
            if face["kind"] != "bottom" and 0.0 < 1.0 + v_normal / self.v_reg < 1.0:
                k = self.gamma * self.k_gamma * face["depth_integral"] / self.v_reg
                dx, dy, dz = dx + k * nx, dy + k * ny, dz + k * nz
            _, (tx, ty, tz), norm = self._friction(face, vel, v_normal, 0.0)
            rows.append(
                (nx, ny, nz, tx / norm, ty / norm, tz / norm, dx, dy, dz, *face["centroid"],
                 self.mu * (pore + drained) / norm)
            )  # fmt: skip
        a = np.array(rows)
        n, slip, d_normal, c, k = a[:, 0:3], a[:, 3:6], a[:, 6:9], a[:, 9:12], a[:, 12]
        # f = -N n - mu N slip at the centroid (the bottom's drained force, a function of the
        # pose alone, has no velocity derivative); d slip/d vel = (P - slip slip^T)/|t|:
        # d f/d vel = -(n + mu slip) d_normal^T - k (I - n n^T - slip slip^T), per face
        lead = n + self.mu * slip
        d_force = -lead[:, :, None] * d_normal[:, None, :] + k[:, None, None] * (
            n[:, :, None] * n[:, None, :] + slip[:, :, None] * slip[:, None, :]
        )
        d_force[:, (0, 1, 2), (0, 1, 2)] -= k[:, None]
        # d/d nu = d/d vel [I | -[c]x]; the moment is c x f
        skew = np.zeros((len(rows), 3, 3))
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -c[:, 2], c[:, 1], -c[:, 0]
        skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = c[:, 2], -c[:, 1], c[:, 0]
        f_skew = d_force @ skew
        jac = np.empty((6, 6))
        jac[0:3, 0:3] = d_force.sum(axis=0)
        jac[0:3, 3:6] = -f_skew.sum(axis=0)
        jac[3:6, 0:3] = (skew @ d_force).sum(axis=0)
        jac[3:6, 3:6] = -(skew @ f_skew).sum(axis=0)
        return -jac

    def clearance(self, rotation: np.ndarray, position_earth: np.ndarray, cap: float) -> float:
        """Smallest vertical gap [m] between the idealised bow and the bed, in [0, cap]."""
        geo = self._contact(np.asarray(rotation, float), np.asarray(position_earth, float))
        return min(max(geo["gap"], 0.0), cap)

    def components(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> dict[str, Any]:
        """Breakdown (body frame, N): ``pore``, ``drained``, ``friction``, ``total``, and per face
        (``faces``: name -> the same three plus ``area``); ``contact_width`` (B_max) and
        ``contact_length`` (L_max) of the buried bottom and its ``shape_factor``."""
        geo, terms = self._reaction(rotation, position_earth, nu, nu_dot)
        zero = np.zeros(3)
        out: dict[str, Any] = {
            "pore": sum((t["pore"] for t in terms.values()), zero),
            "drained": sum((t["drained"] for t in terms.values()), zero),
            "friction": sum((t["friction"] for t in terms.values()), zero),
            "faces": {
                k: {key: t[key] for key in ("pore", "drained", "friction", "area")}
                for k, t in terms.items()
            },
        }
        out["total"] = out["pore"] + out["drained"] + out["friction"]
        bottom = geo["faces"].get("bottom")
        out["contact_width"] = bottom["b_max"] if bottom else 0.0
        out["contact_length"] = bottom["l_max"] if bottom else 0.0
        out["shape_factor"] = terms["bottom"]["s_gamma"] if bottom else 1.0
        out["n_faces"] = len(terms)
        return out

    # --- history ------------------------------------------------------------------------
    def commit(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
        dt: float,
    ) -> None:
        """Accept the pose at the end of a step: a bottom compressed beyond U_p + delta B_max
        flows plastically (U_p = U_b - delta B_max), so the bearing stays at Q_max while it
        penetrates and unloads linearly over delta B_max when it rises (P94 §2.3)."""
        geo = self._contact(np.asarray(rotation, float), np.asarray(position_earth, float))
        bottom = geo["faces"].get("bottom")
        if bottom is None:
            return
        yield_distance = self.mobilisation * bottom["b_max"]
        depth = bottom["max_depth_normal"]
        if depth - self.plastic > yield_distance:
            self.plastic = depth - yield_distance

    def get_state(self) -> dict[str, Any]:
        """JSON-safe history: the bottom's plastic offset U_p [m]."""
        return {"plastic_offset": float(self.plastic)}

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore exactly what ``get_state`` returned."""
        self.plastic = float(state["plastic_offset"])
