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


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of 3-vectors or of rows (n, 3) (numpy's ``cross`` costs ~10 us a call)."""
    if a.ndim == 1 and b.ndim == 1:
        a0, a1, a2 = a.tolist()
        b0, b1, b2 = b.tolist()
        return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def _next(v: np.ndarray) -> np.ndarray:
    """The next vertex of each vertex of a polygon (rows, cyclic)."""
    return np.concatenate((v[1:], v[:1]))


# --- closed-form geometry -----------------------------------------------------------------
def clip_polygon(points: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The part of a convex polygon where a linear function is >= 0 (Sutherland-Hodgman with
    one plane). ``points``: (n, 3) vertices in order; ``values``: the function at them.
    Returns the clipped vertices (m, 3), m = 0 when nothing remains."""
    out = []
    n = len(points)
    for i in range(n):
        j = (i + 1) % n
        fi, fj = values[i], values[j]
        if fi >= 0.0:
            out.append(points[i])
        if (fi >= 0.0) != (fj >= 0.0):
            t = fi / (fi - fj)
            out.append(points[i] + t * (points[j] - points[i]))
    if len(out) < 3:
        return np.zeros((0, 3))
    return np.array(out)


def polygon_area_centroid(points: np.ndarray, normal: np.ndarray) -> tuple[float, np.ndarray]:
    """Area and centroid of a plane polygon (n, 3) with unit ``normal`` (fan triangulation)."""
    p0 = points[0]
    a = points[1:-1] - p0
    b = points[2:] - p0
    cross = _cross(a, b)
    areas = 0.5 * (cross @ normal)
    area = float(areas.sum())
    if area == 0.0:
        return 0.0, points.mean(axis=0)
    centres = p0 + (a + b) / 3.0
    return abs(area), (areas @ centres) / area


def polygon_second_moments(points: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """(I_11, I_22, I_12) = integrals of s1^2, s2^2, s1 s2 dA of a plane polygon in the in-plane
    coordinates s1 = p . u1, s2 = p . u2 (about the origin; exact, shoelace formulas)."""
    x = points @ u1
    y = points @ u2
    xn, yn = _next(x), _next(y)
    c = x * yn - xn * y
    sign = 1.0 if c.sum() >= 0.0 else -1.0
    i_yy = (c * (x * x + x * xn + xn * xn)).sum() / 12.0  # integral of s1^2
    i_xx = (c * (y * y + y * yn + yn * yn)).sum() / 12.0  # integral of s2^2
    i_xy = (c * (x * yn + 2.0 * x * y + 2.0 * xn * yn + xn * y)).sum() / 24.0
    return sign * np.array((i_yy, i_xx, i_xy))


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


def width_integrals(points: np.ndarray) -> tuple[float, float, float, float]:
    """For a convex polygon in a plane z = const (body x, y of ``points``): the integrals of
    B(x)^2 dx and x B(x)^2 dx over its x-extent, B(x) its y-width at x, its largest width
    B_max and its x-extent L_max (exact: B is linear between the vertices' x)."""
    x, y = points[:, 0], points[:, 1]
    xs = np.unique(x)
    if xs.size < 2:
        return 0.0, 0.0, 0.0, 0.0
    xn, yn = _next(x), _next(y)
    widths = []
    for xv in xs:
        lo, hi = math.inf, -math.inf
        for x0, y0, x1, y1 in zip(x, y, xn, yn):
            if min(x0, x1) <= xv <= max(x0, x1):
                if x1 == x0:
                    cand = (y0, y1)
                else:
                    t = (xv - x0) / (x1 - x0)
                    cand = (y0 + t * (y1 - y0),)
                for c in cand:
                    lo, hi = min(lo, c), max(hi, c)
        widths.append(hi - lo)
    w = np.array(widths)
    dx = np.diff(xs)
    wm = 0.5 * (w[:-1] + w[1:])
    xm = 0.5 * (xs[:-1] + xs[1:])
    # Simpson's rule: exact for the quadratic B^2 and the cubic x B^2 on each interval
    i2 = float((dx / 6.0 * (w[:-1] ** 2 + 4.0 * wm**2 + w[1:] ** 2)).sum())
    ix = float((dx / 6.0 * (xs[:-1] * w[:-1] ** 2 + 4.0 * xm * wm**2 + xs[1:] * w[1:] ** 2)).sum())
    return i2, ix, float(w.max()), float(xs[-1] - xs[0])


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
        self._upslope = np.array((bed.cos_az, bed.sin_az, 0.0))
        #: plastic offset U_p [m] of the bottom's loading/unloading law (the model's history)
        self.plastic = 0.0
        self._last: tuple[bytes, dict[str, Any] | None] | None = None
        self._bases = {face[0]: face[4] for face in self.bow.faces}

    # --- geometry at a pose -------------------------------------------------------------
    def _pieces(self, r: np.ndarray, position: np.ndarray) -> tuple[list[dict[str, Any]], float]:
        """Buried parts of every face at a pose (one per face and bed segment), and the smallest
        vertical gap of the faces above the bed (negative in contact)."""
        g_s = r.T @ self._upslope  # s(p) = g_s . p + c_s, body point p
        c_s = float(position @ self._upslope) - self._s0
        g_z, c_z = r[2], float(position[2])
        s_break = self.bed.s_break
        gap = math.inf
        pieces = []
        for name, kind, points, normal, _ in self.bow.faces:
            s = points @ g_s + c_s
            for k, (d_k, t_k) in enumerate(self._planes):
                lo = -math.inf if k == 0 else (0.0 if k == 1 else s_break)
                hi = 0.0 if k == 0 else (s_break if k == 1 else math.inf)
                if s.max() <= lo or s.min() > hi:
                    continue
                grad = g_z + t_k * g_s  # f = z_earth - depth_k(s): vertical depth below bed
                offset = c_z - d_k + t_k * c_s
                f_face = points @ grad + offset
                if f_face.max() <= 0.0:  # the whole face above this plane: nothing buried
                    gap = min(gap, float(-f_face.max()))
                    continue
                poly = points
                if lo > -math.inf:
                    poly = clip_polygon(poly, poly @ g_s + c_s - lo)
                if hi < math.inf and len(poly):
                    poly = clip_polygon(poly, hi - (poly @ g_s + c_s))
                if not len(poly):
                    continue
                f = poly @ grad + offset
                gap = min(gap, float(-f.max()))
                if f.max() <= 0.0:
                    continue
                buried = clip_polygon(poly, f)
                if not len(buried):
                    continue
                area, centroid = polygon_area_centroid(buried, normal)
                if area <= 0.0:
                    continue
                cos_beta = -float(self._bed_normals[k][2])
                pieces.append(
                    {
                        "face": name,
                        "kind": kind,
                        "normal": normal,
                        "points": buried,
                        "area": area,
                        "centroid": centroid,
                        "depth": float(centroid @ grad + offset),  # vertical, at the centroid
                        "max_depth": float((buried @ grad + offset).max()),
                        "cos_beta": cos_beta,
                        "into_soil": -(r.T @ self._bed_normals[k]),  # e, body frame
                    }
                )
        return pieces, gap

    def _contact(self, r: np.ndarray, position: np.ndarray) -> dict[str, Any]:
        key = r.tobytes() + position.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        pieces, gap = self._pieces(r, position)
        faces: dict[str, dict[str, Any]] = {}
        for piece in pieces:
            faces.setdefault(piece["face"], []).append(piece)
        merged = {}
        for name, parts in faces.items():
            normal = parts[0]["normal"]
            area = sum(q["area"] for q in parts)
            centroid = sum(q["area"] * q["centroid"] for q in parts) / area
            largest = max(parts, key=lambda q: q["area"])
            # the inertia ellipse of the buried part about its centroid (in-plane basis)
            u1, u2 = self._bases[name]
            moments = sum(polygon_second_moments(q["points"] - centroid, u1, u2) for q in parts)
            i11, i22, i12 = moments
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
                "into_soil": largest["into_soil"],
                "added_volume": elliptic_plate_added_volume(area, aspect),
                "aspect": aspect,
            }
            if parts[0]["kind"] == "bottom":
                i2 = ix = b_max = 0.0
                x_lo, x_hi = math.inf, -math.inf
                for q in parts:
                    a2, ax, bq, _ = width_integrals(q["points"])
                    i2, ix, b_max = i2 + a2, ix + ax, max(b_max, bq)
                    x_lo = min(x_lo, float(q["points"][:, 0].min()))
                    x_hi = max(x_hi, float(q["points"][:, 0].max()))
                face.update(
                    width_squared=i2,
                    width_squared_x=ix / i2 if i2 > 0.0 else float(centroid[0]),
                    b_max=b_max,
                    l_max=x_hi - x_lo,
                )
            merged[name] = face
        geo = {"faces": merged, "gap": gap} if merged else {"faces": {}, "gap": gap}
        self._last = (key, geo)
        return geo

    # --- forces -------------------------------------------------------------------------
    def _reaction(
        self, rotation: np.ndarray, position: np.ndarray, nu: np.ndarray, nu_dot: np.ndarray
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        r = np.asarray(rotation, dtype=float)
        geo = self._contact(r, np.asarray(position, dtype=float))
        nu = np.asarray(nu, dtype=float)
        nu_dot = np.asarray(nu_dot, dtype=float)
        v, w = nu[:3], nu[3:]
        vd, wd = nu_dot[:3], nu_dot[3:]
        terms = {}
        for name, face in geo["faces"].items():
            n, c = face["normal"], face["centroid"]
            vel = v + _cross(w, c)
            acc = vd + _cross(wd, c) + _cross(w, vel)
            v_normal = float(vel @ n)
            # pore water, eq. 12 with kappa of eq. 10 and 1/k_e of eq. 6
            if face["kind"] in self.plane_normal_kinds:
                vn, an = v_normal, float(acc @ n)
            else:
                e = face["into_soil"]
                cos_a = float(n @ e)
                vn, an = (cos_a * float(vel @ e), cos_a * float(acc @ e)) if cos_a > 0 else (0, 0)
            flow = self.engelund_fraction * max(vn, 0.0)
            drag = self.rho_g * (1.0 / self.permeability + self.nonlinear_factor * flow)
            kappa = self.pore_inertia * an + drag * vn
            pore = max(0.5 * face["added_volume"] * kappa, 0.0)
            # drained rupture
            point = c
            if face["kind"] == "bottom":
                s_gamma = shape_factor(face["b_max"], face["l_max"])
                q_max = s_gamma * 0.5 * self.gamma * self.n_gamma * face["width_squared"]
                yield_distance = self.mobilisation * face["b_max"]
                compression = face["max_depth_normal"] - self.plastic
                mobilised = min(max(compression / yield_distance, 0.0), 1.0)
                drained = q_max * mobilised
                # the bearing load per unit length grows as B(x)^2: its centre
                point_drained = np.array((face["width_squared_x"], c[1], c[2]))
            else:
                release = min(max(1.0 + v_normal / self.v_reg, 0.0), 1.0)
                drained = self.gamma * self.k_gamma * face["depth_integral"] * release
                s_gamma = math.nan
                point_drained = c
            tangential = vel - v_normal * n
            slip = tangential / math.sqrt(float(tangential @ tangential) + self.v_reg**2)
            terms[name] = {
                "pore": -pore * n,
                "drained": -drained * n,
                "friction": -self.mu * (pore + drained) * slip,
                "point": point,
                "point_drained": point_drained,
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
        geo, terms = self._reaction(rotation, position_earth, nu, nu_dot)
        if not terms:
            return np.zeros(3), np.zeros(3), 0.0, np.zeros(3), False
        force, moment = np.zeros(3), np.zeros(3)
        area, point = 0.0, np.zeros(3)
        for t in terms.values():
            f_point = t["pore"] + t["friction"]
            force += f_point + t["drained"]
            moment += _cross(t["point"], f_point) + _cross(t["point_drained"], t["drained"])
            area += t["area"]
            point += t["area"] * t["point"]
        penetration = max(f["max_depth"] for f in geo["faces"].values())
        return force, moment, float(penetration), point / area, True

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
