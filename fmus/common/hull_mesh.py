"""Hull geometry as a closed triangular panel mesh in the body frame (docs/theory.md §4.1-4.2).

Body frame (docs/ports.md §1): origin amidships (Lpp/2 forward of the aft perpendicular) on the
centreline at the waterline; x forward, y starboard, z down. So the keel lies at z = +T and the
deck at z = -(D - T).

Two sources of a hull:

- ``generate_hull``: a plausible closed hull from main particulars (docs/theory.md
  §4.1): transverse sections with a flat bottom and a bilge radius amidships, waterlines
  fined toward bow and stern, the length of the parallel middle body solved so that the
  displaced volume equals Cb L B T; a V-bow (flat bottom + plane sides, Pedersen 1994 Fig. 2)
  or a bulbous bow (half-sphere on a cylinder); a transom or a pointed stern. Optionally
  (docs/theory.md §4.7) an LCB and a waterplane-coefficient target, a bulb on or below the
  keel line, elliptic or nabla bulb sections and a raked stem above a bulb.
- ``load_mesh``: an STL or OBJ file read with trimesh, checked (readable, non-empty, no
  degenerate panels, watertight, consistently wound, plausibly scaled and placed in the body
  frame) with errors that name the file and the problem.

Both return a ``HullMesh``: ``vertices (n, 3)``, ``triangles (m, 3)`` and the derived
``centroids``, unit outward ``normals``, ``areas`` and ``bounds``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .roots import brent_root

BOW_SHAPES = ("v_bow", "bulbous")
STERN_SHAPES = ("transom", "pointed")

#: half-breadth of the stem plate as a fraction of B/2 (a finite stem keeps every panel
#: non-degenerate; 2 % of B/2 is 0.32 m on the 32.2 m reference tanker)
STEM_HALF_BREADTH_FRACTION = 0.02
#: half-breadth of a transom stern as a fraction of B/2 (typical full-form tanker transom)
TRANSOM_HALF_BREADTH_FRACTION = 0.6
#: fining exponent of the waterlines: 1 = straight (plane sides, V-bow), 2 = parabolic
V_BOW_EXPONENT = 1.0
CURVED_EXPONENT = 2.0
#: largest stem rake from the vertical [rad] (60 deg; the stem line stays steeper than 30 deg)
MAX_STEM_RAKE = math.pi / 3.0
#: largest parallel middle body as a fraction of Lpp (entrance and run >= 5 % Lpp each)
MAX_PARALLEL = 0.9
#: smallest factor on the waterline exponents for fine hulls (0.3: clearly hollow entrance)
MIN_FULLNESS = 0.3
#: bulb cross-sections (docs/theory.md §4.7; Kracht 1978's O- and nabla-types)
BULB_SECTIONS = ("circle", "ellipse", "nabla")
#: bounds of the entrance share e = L_E / (L_E + L_R) of the non-parallel length when ``lcb`` is
#: solved for: entrance to run from 15:85 to 85:15 (docs/theory.md §4.7)
MIN_ENTRANCE_SHARE = 0.15
#: largest fineness q of the run's sections (docs/theory.md §4.7): the local fineness
#: phi = min(q xi, 2) is a V section (phi = 2) over the aft half of the run at q = 4
MAX_SECTION_FINENESS = 4.0
#: largest factor on the waterline exponents when a waterplane coefficient is solved for
#: (docs/theory.md §4.7): parabolic waterlines become 8th-order ones, nearly the full beam
#: over the ends
MAX_WATERLINE_FULLNESS = 4.0
#: root tolerance of the nested form solves on the solver's mesh (p, e, s, q are of order 1)
FORM_XTOL = 1e-7
#: resolution of the entrance share at the edge of the reachable lcb range (an error message's
#: range is good to about this times dLCB/de, ~0.1 Lpp: 1e-5 Lpp)
FEASIBLE_SHARE_TOLERANCE = 1e-4
#: the solver's mesh: at most this many stations along Lpp and rays round the midship girth
#: (about 2 500 panels, a millisecond an evaluation; docs/theory.md §4.7)
SOLVER_STATIONS = 48
SOLVER_RAYS = 32
#: Newton polish on the final mesh: targets met to this (Cb, Cwp, LCB / Lpp), finite-difference
#: step of the unknowns (all of order 1: rounding of the mesh integrals ~1e-15, so the
#: derivative is good to ~1e-9), most Broyden steps
POLISH_TOLERANCE = 1e-9
POLISH_STEP = 1e-6
POLISH_ITERATIONS = 12
#: Gauss-Seidel sweeps between the waterplane and the block-coefficient solves (they interact
#: only through the raked fore body, where a few sweeps converge to rounding)
FORM_SWEEPS = 12


class MeshFileError(ValueError):
    """A hull mesh file that cannot be used; the message names the file and the problem."""


#: panels per pass of ``panel_geometry``: its temporaries (about ten (n, 3) arrays) stay at a
#: few MiB; in one pass over the 601 008 panels of the soft examples' hull they peaked at
#: 90 MiB above the mesh
GEOMETRY_CHUNK = 1 << 15


def panel_geometry(
    vertices: np.ndarray, triangles: np.ndarray, name: str = "hull"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Areas (m,), unit normals (m, 3) by the right-hand rule of the corner order, and
    centroids (m, 3) of the triangles ``triangles`` (m, 3) of ``vertices``, computed in passes
    of ``GEOMETRY_CHUNK`` panels (each panel's values do not depend on the passes). Raises
    ValueError naming ``name`` for zero-area panels."""
    m = len(triangles)
    areas, normals, centroids = np.empty(m), np.empty((m, 3)), np.empty((m, 3))
    bad: list[np.ndarray] = []
    for lo in range(0, m, GEOMETRY_CHUNK):
        rows = triangles[lo : lo + GEOMETRY_CHUNK]
        hi = lo + len(rows)
        p0 = vertices[rows[:, 0]]
        p1 = vertices[rows[:, 1]]
        p2 = vertices[rows[:, 2]]
        cross = np.cross(p1 - p0, p2 - p0)
        norm = np.linalg.norm(cross, axis=1)
        if np.any(norm <= 0.0):
            bad.append(lo + np.flatnonzero(norm <= 0.0))
            continue
        areas[lo:hi] = 0.5 * norm
        normals[lo:hi] = cross / norm[:, None]
        centroids[lo:hi] = (p0 + p1 + p2) / 3.0
    if bad:
        first = np.concatenate(bad)
        raise ValueError(
            f"{name}: {len(first)} degenerate (zero-area) triangle(s), first index {first[0]}"
        )
    return areas, normals, centroids


class HullMesh:
    """A closed, consistently oriented triangular panel mesh in the body frame.

    Attributes (numpy arrays): ``vertices (n, 3) float``, ``triangles (m, 3) int``,
    ``centroids (m, 3)``, ``normals (m, 3)`` (unit, outward), ``areas (m,)``,
    ``bounds (2, 3)`` (min and max corner), ``volume`` [m3] (enclosed volume, > 0).
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, name: str = "hull") -> None:
        vertices = np.ascontiguousarray(vertices, dtype=float)
        triangles = np.ascontiguousarray(triangles, dtype=np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 4:
            raise ValueError(f"{name}: vertices must be an (n >= 4, 3) array, got {vertices.shape}")
        if triangles.ndim != 2 or triangles.shape[1] != 3 or len(triangles) < 4:
            raise ValueError(
                f"{name}: triangles must be an (m >= 4, 3) array, got {triangles.shape}"
            )
        if not np.all(np.isfinite(vertices)):
            raise ValueError(f"{name}: vertices contain NaN or inf")
        if triangles.min() < 0 or triangles.max() >= len(vertices):
            raise ValueError(f"{name}: triangle vertex index out of range [0, {len(vertices)})")
        self.name = name
        self.vertices = vertices
        self.triangles = triangles
        self.areas, self.normals, self.centroids = panel_geometry(vertices, triangles, name)
        self.bounds = np.array([vertices.min(axis=0), vertices.max(axis=0)])
        # divergence theorem: V = sum over panels of (centroid . n) A / 3
        self.volume = float(
            np.sum(np.einsum("ij,ij->i", self.centroids, self.normals) * self.areas) / 3.0
        )

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    def flipped(self) -> HullMesh:
        """The same surface with reversed winding (normals pointing the other way)."""
        return HullMesh(self.vertices, self.triangles[:, ::-1], self.name)

    def __repr__(self) -> str:
        lo, hi = self.bounds
        return (
            f"HullMesh({self.name!r}, {self.n_triangles} panels, x [{lo[0]:.2f}, {hi[0]:.2f}], "
            f"y [{lo[1]:.2f}, {hi[1]:.2f}], z [{lo[2]:.2f}, {hi[2]:.2f}] m)"
        )


# --- generated hull -------------------------------------------------------------------------


class _HullForm:
    """Analytic description of the generated hull: sections as convex shapes seen from a
    common centre on the centreline, sampled along fixed directions (a structured loft)."""

    def __init__(
        self,
        length_pp: float,
        breadth: float,
        draught: float,
        depth: float,
        bilge_radius: float,
        bow_shape: str,
        stern_shape: str,
        bulb_radius: float,
        bulb_length: float,
        bulb_centre_height: float,
        stem_fraction: float = STEM_HALF_BREADTH_FRACTION,
        stem_rake: float = 0.0,
    ) -> None:
        self.L, self.B, self.T, self.D = length_pp, breadth, draught, depth
        # raked stem: the keel line runs straight from the forefoot x_foot up to the FP at the
        # waterline; forward of x_foot the sections are compressed vertically onto it
        self.stem_rake = stem_rake
        self.x_foot = 0.5 * length_pp - draught * math.tan(stem_rake)
        self.r0 = bilge_radius
        self.z_deck = -(depth - draught)
        self.bow_shape, self.stern_shape = bow_shape, stern_shape
        self.bulb = bow_shape == "bulbous"
        self.Rb = bulb_radius
        self.zb = draught - bulb_centre_height  # body frame z of the bulb axis
        self.x_tip = 0.5 * length_pp + bulb_length
        self.x_sphere = self.x_tip - bulb_radius  # centre of the half-sphere
        # common section centre: the bulb axis for a bulbous bow, else mid-height
        self.zc = self.zb if self.bulb else 0.5 * (self.z_deck + draught)
        self.n_fore = V_BOW_EXPONENT if bow_shape == "v_bow" else CURVED_EXPONENT
        self.n_aft = CURVED_EXPONENT
        self.f_stem = stem_fraction
        self.f_stern = (
            TRANSOM_HALF_BREADTH_FRACTION
            if stern_shape == "transom"
            else STEM_HALF_BREADTH_FRACTION
        )
        self.parallel = 0.5  # fraction of Lpp/2 that is parallel middle body (solved later)

    # planform: half-breadth b(x) and bilge radius r(x)
    def section(self, x: float) -> tuple[float, float]:
        half = 0.5 * self.L
        xp = self.parallel * half
        if x >= xp:
            xi = min((x - xp) / (half - xp), 1.0) if half > xp else 1.0
            f = 1.0 - (1.0 - self.f_stem) * xi**self.n_fore
        elif x <= -xp:
            xi = min((-xp - x) / (half - xp), 1.0) if half > xp else 1.0
            f = 1.0 - (1.0 - self.f_stern) * xi**self.n_aft
        else:
            xi, f = 0.0, 1.0
        b = 0.5 * self.B * f
        if x > 0.0 and self.bow_shape == "v_bow":
            # Pedersen's V-bow: flat bottom and plane sides, the bilge radius kept
            return b, min(self.r0, b, self.T)
        r_end = min(b, self.T)
        r = self.r0 + (max(r_end, self.r0) - self.r0) * xi
        return b, min(r, b, self.T)

    def raked(self, x: float, z: np.ndarray | float) -> np.ndarray | float:
        """Section heights ``z`` at station ``x`` scaled vertically about the deck so that the
        keel (z = T) lands on the straight raked stem line, which meets the waterline (z = 0)
        at the FP; unchanged aft of the forefoot or for a vertical stem."""
        if self.stem_rake <= 0.0 or x <= self.x_foot:
            return z
        keel = self.T * max(0.5 * self.L - x, 0.0) / (0.5 * self.L - self.x_foot)
        scale = (keel - self.z_deck) / (self.T - self.z_deck)
        return self.z_deck + (z - self.z_deck) * scale

    def bulb_radius_at(self, x: float) -> float:
        if not self.bulb or x < 0.0 or x > self.x_tip:
            return 0.0
        if x <= self.x_sphere:
            return self.Rb
        return math.sqrt(max(self.Rb**2 - (x - self.x_sphere) ** 2, 0.0))

    def ray_hull(self, xs: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """Distance from the centre (0, zc) to the rounded-rectangle section along (dy, dz),
        one row per station of ``xs`` (all stations in one array pass: a loop over stations
        cost most of the hull generation)."""
        sections = [self.section(float(x)) for x in xs]
        b = np.array([bs for bs, _ in sections])[:, None]
        r = np.array([rs for _, rs in sections])[:, None]
        zc, T = self.zc, self.T
        with np.errstate(divide="ignore", invalid="ignore"):
            ty = np.where(np.abs(dy) > 1e-15, b / np.abs(dy), np.inf)
            tz = np.where(
                dz > 1e-15, (T - zc) / dz, np.where(dz < -1e-15, (self.z_deck - zc) / dz, np.inf)
            )
        t = np.minimum(ty, tz)
        y = t * dy
        z = zc + t * dz
        corner = (np.abs(y) > b - r) & (z > T - r)
        if np.any(corner):
            # exit of the ray from the bilge circle centred at (+-(b - r), T - r)
            rows = np.nonzero(corner)[0]
            ddy, ddz = np.broadcast_to(dy, t.shape)[corner], np.broadcast_to(dz, t.shape)[corner]
            rc = r[rows, 0]
            cy = np.sign(ddy) * (b[rows, 0] - rc)
            cz = T - rc
            ox, oz = -cy, zc - cz
            bq = ox * ddy + oz * ddz
            cq = ox * ox + oz * oz - rc * rc
            t[corner] = -bq + np.sqrt(np.maximum(bq * bq - cq, 0.0))
        return t

    def rays(self, xs: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """Distance from the section centre to the surface along (dy, dz) at each station of
        ``xs`` (rows): the hull section aft of the FP, at least the bulb's radius on it."""
        t = np.zeros((len(xs), len(dy)))
        hull = xs <= 0.5 * self.L + 1e-12
        if hull.any():
            t[hull] = self.ray_hull(xs[hull], dy, dz)
        rb = np.array([self.bulb_radius_at(float(x)) for x in xs])
        bulb = rb > 0.0
        if bulb.any():
            # the bulb circle is centred on the section centre: distance = its radius
            t[bulb] = np.maximum(t[bulb], rb[bulb, None])
        return t


def _directions(form: _HullForm, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``k`` directions from the section centre through points spread evenly by arc length
    over the midship section (flat bottom, bilge arcs, sides, deck), starting at the keel on
    the centreline (mirror-symmetric), so the bilge is resolved at the panel size."""
    hb, r = 0.5 * form.B, form.r0
    top, bot = form.z_deck - form.zc, form.T - form.zc
    arc = np.linspace(0.0, 0.5 * math.pi, 65)
    # starboard half from the keel centre to the deck centre, then mirrored
    y = np.concatenate([[0.0], hb - r + r * np.sin(arc), [hb, 0.0]])
    z = np.concatenate([[bot], bot - r + r * np.cos(arc), [top, top]])
    y = np.concatenate([y, -y[-2::-1]])
    z = np.concatenate([z, z[-2::-1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))])
    samples = np.arange(k) / k * s[-1]
    py, pz = np.interp(samples, s, y), np.interp(samples, s, z)
    norm = np.hypot(py, pz)
    return py / norm, pz / norm


def _stations(form: _HullForm, resolution: float) -> np.ndarray:
    half = 0.5 * form.L
    x_end = form.x_tip if form.bulb else half
    n = max(int(math.ceil(form.L / resolution)), 8)
    xs = set(np.linspace(-half, half, n + 1).tolist())
    xp = form.parallel * half
    xs.update((-xp, xp, 0.0))
    if form.stem_rake > 0.0:
        xs.add(form.x_foot)  # the knuckle between the flat keel and the raked stem
    if form.bulb:
        # bulb stations: cylinder forward of the FP, then the half-sphere in equal angles
        gap = min(0.01 * resolution, 0.01 * form.Rb)
        m = max(int(math.ceil((form.x_sphere - half) / resolution)), 1)
        xs.update(np.linspace(half + gap, form.x_sphere, m + 1).tolist())
        n_sphere = max(int(math.ceil(0.5 * math.pi * form.Rb / resolution)), 3)
        angles = np.linspace(0.0, 0.45 * math.pi, n_sphere)  # stop at sin(81 deg): cap is small
        xs.update((form.x_sphere + form.Rb * np.sin(angles)).tolist())
    return np.array(sorted(x for x in xs if -half <= x <= x_end))


def _rings(form: _HullForm, xs: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> np.ndarray:
    rings = np.empty((len(xs), len(dy), 3))
    t = form.rays(xs, dy, dz)
    rings[:, :, 0] = xs[:, None]
    rings[:, :, 1] = t * dy
    z = form.zc + t * dz
    if form.stem_rake > 0.0:
        for i in np.flatnonzero(xs > form.x_foot):
            z[i] = form.raked(float(xs[i]), z[i])
    rings[:, :, 2] = z
    return rings


def _underwater_volume(form: _HullForm, n_x: int = 241, k: int = 256) -> float:
    """Displaced volume (z >= 0 part) by sections: area of each section polygon clipped at
    the waterline, integrated along x with the trapezoidal rule."""
    dy, dz = _directions(form, k)
    x_end = form.x_tip if form.bulb else 0.5 * form.L
    xs = np.unique(np.concatenate([np.linspace(-0.5 * form.L, x_end, n_x), [0.5 * form.L]]))
    rings = _rings(form, xs, dy, dz)
    areas = _clipped_areas(rings[:, :, 1], rings[:, :, 2])
    return float(np.sum(0.5 * (areas[1:] + areas[:-1]) * np.diff(xs)))


def _clipped_areas(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Areas of closed polygons (rows of ``y``, ``z``) restricted to z >= 0.

    Shoelace sum over the edges clipped to z >= 0; the closing segments along the waterline
    have z = 0 at both ends and add nothing to the sum, so they need no construction."""
    y1, z1 = np.roll(y, -1, axis=1), np.roll(z, -1, axis=1)
    in0, in1 = z >= 0.0, z1 >= 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(in0 != in1, z / (z - z1), 0.0)
    yc = y + s * (y1 - y)  # waterline crossing of the edge (z = 0)
    ay, az = np.where(in0, y, yc), np.where(in0, z, 0.0)
    by, bz = np.where(in1, y1, yc), np.where(in1, z1, 0.0)
    contribution = np.where(in0 | in1, ay * bz - by * az, 0.0)
    return 0.5 * np.abs(contribution.sum(axis=1))


def _loft(
    rings: np.ndarray,
    aft_centre: tuple[float, float, float],
    fore_centre: tuple[float, float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of the structured loft through ``rings`` (stations x directions
    x 3): two triangles per quad between neighbouring stations, each end closed by a fan to
    its centre point."""
    n_st, k = rings.shape[:2]
    vertices = [rings.reshape(-1, 3)]
    aft = n_st * k
    fore = aft + 1
    vertices.append(np.array([aft_centre, fore_centre]))
    tris = []
    i = np.arange(n_st - 1)[:, None] * k
    j = np.arange(k)[None, :]
    j1 = (j + 1) % k
    a, b, c, d = i + j, i + j1, i + k + j, i + k + j1
    tris.append(np.stack([a, c, b], axis=-1).reshape(-1, 3))
    tris.append(np.stack([b, c, d], axis=-1).reshape(-1, 3))
    jj = np.arange(k)
    tris.append(np.stack([np.full(k, aft), jj, (jj + 1) % k], axis=-1))
    last = (n_st - 1) * k
    tris.append(np.stack([np.full(k, fore), last + (jj + 1) % k, last + jj], axis=-1))
    return np.concatenate(vertices), np.concatenate(tris)


# --- generated hull with form targets and the newer bow options (docs/theory.md §4.7) --------


def _given(value: float | None) -> bool:
    """An optional number is given unless None or NaN (NaN: "not set" of an FMU parameter)."""
    return value is not None and not (isinstance(value, float) and math.isnan(value))


def _section_distance(
    b: np.ndarray,
    a_y: np.ndarray,
    a_z: np.ndarray,
    z_top: float,
    z_bot: np.ndarray,
    zc: np.ndarray,
    dy: np.ndarray,
    dz: np.ndarray,
    chine: np.ndarray | float = math.sqrt(2.0),
) -> np.ndarray:
    """Distance from (0, zc) along the unit directions (dy, dz) to the boundary of the section
    |y| <= b, z_top <= z <= z_bot whose two bottom corners are quarter ellipses of semi-axes
    a_y (across) and a_z (vertical), cut by the chine u + v <= ``chine`` in the corner's
    coordinates u, v scaled by the semi-axes (sqrt 2: tangent, no cut; 1: the chord, a plain
    chamfer); zc in [z_top, z_bot]. Arrays broadcast (stations, rays)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ty = np.where(np.abs(dy) > 1e-15, b / np.abs(dy), np.inf)
        tz = np.where(
            dz > 1e-15, (z_bot - zc) / dz, np.where(dz < -1e-15, (z_top - zc) / dz, np.inf)
        )
    t = np.minimum(ty, tz)
    y, z = t * dy, zc + t * dz
    corner = (np.abs(y) > b - a_y) & (z > z_bot - a_z) & (a_y > 0.0) & (a_z > 0.0)
    if np.any(corner):

        def at(v: np.ndarray | float) -> np.ndarray:
            return np.broadcast_to(v, t.shape)[corner]

        ay, az, ddy, ddz = at(a_y), at(a_z), at(dy), at(dz)
        # exit from the ellipse centred at (+-(b - a_y), z_bot - a_z), in coordinates scaled
        # by its semi-axes (where it is the unit circle)
        oy = -np.sign(ddy) * (at(b) - ay) / ay
        oz = (at(zc) - at(z_bot) + az) / az
        uy, uz = ddy / ay, ddz / az
        qa = uy * uy + uz * uz
        qb = oy * uy + oz * uz
        qc = oy * oy + oz * oz - 1.0
        t[corner] = (-qb + np.sqrt(np.maximum(qb * qb - qa * qc, 0.0))) / qa
    with np.errstate(divide="ignore", invalid="ignore"):
        # the chine line |y|/a_y + z/a_z = chine + (b - a_y)/a_y + (z_bot - a_z)/a_z
        slope = np.abs(dy) / a_y + dz / a_z
        reach = chine + (b - a_y) / a_y + (z_bot - a_z - zc) / a_z
        t_chine = np.where((slope > 0.0) & (a_y > 0.0) & (a_z > 0.0), reach / slope, np.inf)
    return np.minimum(t, t_chine)


class _TargetForm:
    """The generated hull with the options of docs/theory.md §4.7: the sections, planform and
    loft of ``_HullForm``, evaluated for all stations at once, with the parallel middle body
    placed by the entrance share ``e``, the run's sections made finer below the waterline by
    ``q``, a bulb of any ``BULB_SECTIONS`` shape that may reach below the keel line, and a raked
    stem above a bulb."""

    def __init__(
        self,
        length_pp: float,
        breadth: float,
        draught: float,
        depth: float,
        bilge_radius: float,
        bow_shape: str,
        stern_shape: str,
        bulb_section: str,
        bulb_half_breadth: float,
        bulb_half_height: float,
        bulb_length: float,
        bulb_centre_height: float,
        stem_fraction: float,
        stem_rake: float,
    ) -> None:
        self.L, self.B, self.T, self.D = length_pp, breadth, draught, depth
        half = 0.5 * length_pp
        self.r0 = bilge_radius
        self.z_deck = -(depth - draught)
        self.bow_shape, self.stern_shape = bow_shape, stern_shape
        self.bulb = bow_shape == "bulbous"
        self.bulb_section = bulb_section
        self.a, self.c = bulb_half_breadth, bulb_half_height
        self.zb = draught - bulb_centre_height  # body frame z of the bulb axis
        self.x_tip = half + bulb_length
        self.x_nose = self.x_tip - bulb_half_breadth  # start of the ellipsoidal nose
        # below the keel line the bulb is faired into the keel over bulb_length aft of the FP
        self.protrusion = max(self.zb + bulb_half_height - draught, 0.0) if self.bulb else 0.0
        self.x_fair = max(half - bulb_length, 0.0)
        self.stem_rake = stem_rake
        self.x_foot = half - draught * math.tan(stem_rake)
        # reference section centre: the bulb axis for a bulbous bow, else mid-height
        self.zc = self.zb if self.bulb else 0.5 * (self.z_deck + draught)
        self.n_fore = V_BOW_EXPONENT if bow_shape == "v_bow" else CURVED_EXPONENT
        self.n_aft = CURVED_EXPONENT
        self.f_stem = stem_fraction
        self.f_stern = (
            TRANSOM_HALF_BREADTH_FRACTION
            if stern_shape == "transom"
            else STEM_HALF_BREADTH_FRACTION
        )
        # the unknowns of the form solve (docs/theory.md §4.7)
        self.p = 0.5  # parallel middle body / Lpp
        self.e = 0.5  # entrance share of the non-parallel length
        self.s = 1.0  # factor on the waterline exponents
        self.q = 0.0  # fineness of the run's sections below the waterline

    def parallel_ends(self) -> tuple[float, float]:
        """x of the aft and fore ends of the parallel middle body."""
        half = 0.5 * self.L
        rest = (1.0 - self.p) * self.L
        return -half + (1.0 - self.e) * rest, half - self.e * rest

    def stations(self, resolution: float) -> np.ndarray:
        half = 0.5 * self.L
        n = max(int(math.ceil(self.L / resolution)), 8)
        x_aft, x_fore = self.parallel_ends()
        parts = [np.linspace(-half, half, n + 1), np.array([x_aft, x_fore, 0.0])]
        if self.stem_rake > 0.0:
            parts.append(np.array([self.x_foot]))  # knuckle between flat keel and stem
            if self.bulb and 0.0 < self.zb < self.T:
                # knuckle where the stem line meets the bulb axis (the keel stays there)
                parts.append(np.array([half - (half - self.x_foot) * self.zb / self.T]))
        if self.protrusion > 0.0:
            parts.append(np.array([self.x_fair]))  # the bulb's fairing into the keel ends
        if self.bulb:
            # as _stations: the bulb forward of the FP, then the nose in equal angles
            gap = min(0.01 * resolution, 0.01 * self.a)
            m = max(int(math.ceil((self.x_nose - half) / resolution)), 1)
            parts.append(np.linspace(half + gap, self.x_nose, m + 1))
            n_nose = max(int(math.ceil(0.5 * math.pi * self.a / resolution)), 3)
            angles = np.linspace(0.0, 0.45 * math.pi, n_nose)
            parts.append(self.x_nose + self.a * np.sin(angles))
        xs = np.sort(np.concatenate(parts))
        xs = xs[(xs >= -half) & (xs <= (self.x_tip if self.bulb else half))]
        # a solved parallel-body end can land within rounding of a grid station: keep one
        return xs[np.concatenate([[True], np.diff(xs) > 1e-9 * self.L])]

    def sections(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """(b, a_y, a_z, chine, z_bot, zc) of the hull sections at stations ``x``: half-breadth,
        bilge semi-axes and chine (``_section_distance``), keel z and ray centre z."""
        half = 0.5 * self.L
        x_aft, x_fore = self.parallel_ends()
        fore, aft = x >= x_fore, x <= x_aft
        xi = np.where(fore, np.clip((x - x_fore) / (half - x_fore), 0.0, 1.0), 0.0)
        xi = np.where(aft, np.clip((x_aft - x) / (x_aft + half), 0.0, 1.0), xi)
        f_fore = 1.0 - (1.0 - self.f_stem) * xi ** (self.n_fore * self.s)
        f_aft = 1.0 - (1.0 - self.f_stern) * xi ** (self.n_aft * self.s)
        b = 0.5 * self.B * np.where(fore, f_fore, np.where(aft, f_aft, 1.0))
        r_end = np.maximum(np.minimum(b, self.T), self.r0)
        r = np.minimum(np.minimum(self.r0 + (r_end - self.r0) * xi, b), self.T)
        # only the run is fined below its waterline (docs/theory.md §4.7): the local fineness
        # phi = min(q xi, 2) grows the bilge ellipses to the full section by phi = 1 and
        # flattens them into a straight chine by phi = 2 (a V section), both with zero slope
        # at their ends, so that the volume is smooth in q
        phi = np.where(aft, np.minimum(self.q * xi, 2.0), 0.0)
        w = 1.0 - (1.0 - np.minimum(phi, 1.0)) ** 2
        t = 0.5 * phi
        chine = math.sqrt(2.0) - (math.sqrt(2.0) - 1.0) * t * t * (3.0 - 2.0 * t)
        if self.bow_shape == "v_bow":
            # Pedersen's V-bow keeps its plane sides on a flat bottom (as _HullForm, whose
            # entrance starts at or forward of amidships)
            r = np.where(fore, np.minimum(np.minimum(self.r0, b), self.T), r)
        a_y = r + (b - r) * w
        a_z = r + (self.T - r) * w
        z_bot = np.full_like(x, self.T)
        if self.stem_rake > 0.0:
            keel = self.T * np.maximum(half - x, 0.0) / (half - self.x_foot)
            z_bot = np.where(x > self.x_foot, keel, z_bot)
            if self.bulb:
                # the keel follows the stem line up to the bulb axis, so every section still
                # contains the axis (the centre its rays start from)
                z_bot = np.maximum(z_bot, self.zb)
        # forward of the forefoot the section is compressed vertically about the deck
        scale = (z_bot - self.z_deck) / (self.T - self.z_deck)
        a_z = a_z * scale
        if self.bulb:
            zc = np.full_like(x, self.zb)
        else:
            zc = self.z_deck + (self.zc - self.z_deck) * scale
        return b, a_y, a_z, chine, z_bot, zc

    def bulb_distance(self, x: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """Distance from the bulb axis to the bulb surface along (dy, dz) at stations ``x``
        (stations, rays); 0 where there is no bulb."""
        half = 0.5 * self.L
        with np.errstate(invalid="ignore"):
            nose = np.sqrt(np.maximum(1.0 - ((x - self.x_nose) / self.a) ** 2, 0.0))
        sigma = np.where(x <= self.x_nose, 1.0, nose)
        sigma = np.where((x < 0.0) | (x > self.x_tip), 0.0, sigma)
        a, c = self.a, self.c
        if self.bulb_section == "circle":
            rho = np.full(np.broadcast_shapes(x.shape, dy.shape), a)
        else:
            ellipse = 1.0 / np.sqrt((dy / a) ** 2 + (dz / c) ** 2)
            if self.bulb_section == "ellipse":
                rho = ellipse
            else:  # nabla: the upper half-ellipse on the triangle inscribed in the lower half
                with np.errstate(divide="ignore"):
                    rho = np.where(dz > 0.0, 1.0 / (np.abs(dy) / a + np.abs(dz) / c), ellipse)
        rho = sigma * rho
        if self.protrusion > 0.0:
            # aft of the FP the part below the line from the bulb bottom (FP) to the keel
            # (x_fair) is cut off, so the bulb fairs into the keel instead of running below it
            rise = np.clip((x - self.x_fair) / (half - self.x_fair), 0.0, 1.0)
            z_cut = np.where(x > half, np.inf, self.T + self.protrusion * rise)
            with np.errstate(divide="ignore", invalid="ignore"):
                rho = np.minimum(rho, np.where(dz > 1e-15, (z_cut - self.zb) / dz, np.inf))
        return rho

    def rings(self, xs: np.ndarray, dy: np.ndarray, dz: np.ndarray) -> tuple[np.ndarray, ...]:
        """Ring vertices (stations, rays, 3) and the ray centre z of every station."""
        x = xs[:, None]
        b, a_y, a_z, chine, z_bot, zc = self.sections(x)
        t = _section_distance(b, a_y, a_z, self.z_deck, z_bot, zc, dy[None, :], dz[None, :], chine)
        t = np.where(x <= 0.5 * self.L + 1e-12, t, 0.0)  # forward of the FP only the bulb
        if self.bulb:
            t = np.maximum(t, self.bulb_distance(x, dy[None, :], dz[None, :]))
        rings = np.empty((len(xs), len(dy), 3))
        rings[:, :, 0] = x
        rings[:, :, 1] = t * dy
        rings[:, :, 2] = zc + t * dz
        return rings, zc[:, 0]

    def mesh_arrays(
        self, resolution: float, dy: np.ndarray, dz: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        xs = self.stations(resolution)
        rings, zc = self.rings(xs, dy, dz)
        return _loft(rings, (xs[0], 0.0, zc[0]), (xs[-1], 0.0, zc[-1]))


def _wet_form(vertices: np.ndarray, triangles: np.ndarray) -> tuple[float, ...]:
    """(V, int x dV, A_wl, L_wl, B_wl) of the part of a closed, outward mesh at z >= 0 (below
    the waterline, z down): the panels cut at z = 0, then the divergence theorem with fields
    that vanish on z = 0 (docs/theory.md §9.2; the waterplane cap is never built)."""
    p = vertices[triangles]
    wet = p[:, :, 2] >= 0.0
    n_wet = wet.sum(axis=1)
    cut = (n_wet == 1) | (n_wet == 2)
    pc, one = p[cut], n_wet[cut] == 1
    # rotate each cut panel (keeping its winding) so its vertex 0 is the odd one out
    odd = np.where(one[:, None], wet[cut], ~wet[cut])
    order = (np.argmax(odd, axis=1)[:, None] + np.arange(3)) % 3
    pc = np.take_along_axis(pc, order[:, :, None], axis=1)
    a, b, c = pc[:, 0], pc[:, 1], pc[:, 2]
    ab = a + (a[:, 2] / (a[:, 2] - b[:, 2]))[:, None] * (b - a)
    ca = a + (a[:, 2] / (a[:, 2] - c[:, 2]))[:, None] * (c - a)
    ab[:, 2] = ca[:, 2] = 0.0
    q = np.concatenate(
        (
            p[n_wet == 3],
            np.stack((a, ab, ca), axis=1)[one],  # one wet vertex: a triangle
            np.stack((ab, b, c), axis=1)[~one],  # two: a quadrilateral, two triangles
            np.stack((ab, c, ca), axis=1)[~one],
        )
    )
    x, y, z = q[:, :, 0], q[:, :, 1], q[:, :, 2]
    # n_z dA of each panel is its projected area; int x z dA exact for linear x, z
    s_z = 0.5 * (
        (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (y[:, 1] - y[:, 0]) * (x[:, 2] - x[:, 0])
    )
    sum_z = z.sum(axis=1)
    volume = float(s_z @ sum_z) / 3.0
    moment_x = float(s_z @ ((x * z).sum(axis=1) + x.sum(axis=1) * sum_z)) / 12.0
    line = np.concatenate((ab, ca))  # the waterline's points
    return (
        volume,
        moment_x,
        float(s_z.sum()),  # = the cap's area: the flux of (0, 0, 1) through the closed part
        float(np.ptp(line[:, 0])) if len(line) else 0.0,
        float(np.ptp(line[:, 1])) if len(line) else 0.0,
    )


class _FormValues(NamedTuple):
    cb: float  # V / (Lpp B T)
    lcb: float  # x_B [m]
    cwp: float  # A_wl / (L_wl B_wl)


class _FormSolver:
    """Solves the unknowns (p, e, s, q) of a ``_TargetForm`` for the targets, each value
    measured on the mesh at the requested resolution (docs/theory.md §4.7)."""

    def __init__(
        self,
        form: _TargetForm,
        resolution: float,
        block_coefficient: float,
        lcb: float | None,
        waterplane_coefficient: float | None,
    ) -> None:
        self.form = form
        self.resolution = resolution
        self.cb, self.lcb, self.cwp = block_coefficient, lcb, waterplane_coefficient
        k = max(4 * int(math.ceil((2.0 * form.B + 2.0 * form.D) / resolution / 4.0)), 16)
        self.dy, self.dz = _directions(form, k)
        self._values: dict[tuple[float, ...], _FormValues] = {}
        self._inner: dict[float, tuple[tuple[float, ...], str | None]] = {}

    def values(self, p: float, e: float, s: float, q: float) -> _FormValues:
        key = (p, e, s, q)
        if key not in self._values:
            form = self.form
            form.p, form.e, form.s, form.q = key
            volume, moment_x, area, l_wl, b_wl = _wet_form(
                *form.mesh_arrays(self.resolution, self.dy, self.dz)
            )
            self._values[key] = _FormValues(
                volume / (form.L * form.B * form.T),
                moment_x / volume,
                area / (l_wl * b_wl) if area > 0.0 else math.nan,
            )
        return self._values[key]

    def _planform(self, name: str, target: float, e: float, q: float) -> tuple[float, ...]:
        """(p, s, met, lowest, highest): the parallel middle body, else (p = 0) the exponent
        factor, that gives ``name`` = ``target``; out of reach the nearer end."""

        def error(p: float, s: float) -> float:
            return getattr(self.values(p, e, s, q), name) - target

        lo, hi = error(0.0, 1.0), error(MAX_PARALLEL, 1.0)
        if lo <= 0.0 <= hi:
            p = brent_root(lambda p: error(p, 1.0), 0.0, MAX_PARALLEL, xtol=FORM_XTOL)
            return p, 1.0, True, math.nan, math.nan
        finest = error(0.0, MIN_FULLNESS)
        if finest <= 0.0 <= lo:
            s = brent_root(lambda s: error(0.0, s), MIN_FULLNESS, 1.0, xtol=FORM_XTOL)
            return 0.0, s, True, math.nan, math.nan
        p, s = (MAX_PARALLEL, 1.0) if hi < 0.0 else (0.0, MIN_FULLNESS)
        return p, s, False, finest + target, hi + target

    def inner(self, e: float) -> tuple[tuple[float, ...], str | None]:
        """((p, e, s, q), None) meeting the block and waterplane coefficients at entrance share
        ``e``, or the nearest reachable unknowns and the error message.

        p (and s for a fine hull) as the original generator chooses them for Cb with the
        fullest sections (q = 0); then, for a waterplane target, the waterlines are made
        fuller or finer by s (which raises or lowers Cb with Cwp) and the run's sections are
        fined by q (which lowers Cb and leaves the waterplane) until both are met."""
        if e in self._inner:
            return self._inner[e]
        form = self.form
        what = f"{form.bow_shape}, {form.stern_shape}, bilge radius {form.r0:g} m"
        p, s, met, lo, hi = self._planform("cb", self.cb, e, 0.0)
        q, problem = 0.0, None
        if not met and self.cwp is not None and self.cb < lo:
            # finer than the finest planform with the fullest sections: the run's sections
            # (q) can still reach it under the waterlines the waterplane target sets
            p, s, met = 0.0, MIN_FULLNESS, True
        if not met:
            problem = (
                f"generate_hull: block_coefficient = {self.cb!r} cannot be met by this hull "
                f"form ({what}): allowed [{lo:.3f}, {hi:.3f}]"
            )
        elif self.cwp is not None:
            s_lo = s  # finer waterlines than these would need fuller than the fullest sections
            for _ in range(FORM_SWEEPS):
                wp_lo = self.values(p, e, s_lo, q).cwp
                wp_hi = self.values(p, e, MAX_WATERLINE_FULLNESS, q).cwp
                if not wp_lo <= self.cwp <= wp_hi:
                    s = s_lo if self.cwp < wp_lo else MAX_WATERLINE_FULLNESS
                    problem = (
                        f"generate_hull: waterplane_coefficient = {self.cwp!r} cannot be met "
                        f"with block_coefficient = {self.cb!r} by this hull form ({what}, "
                        f"entrance share {e:.3f}): allowed [{wp_lo:.4f}, {wp_hi:.4f}] (the "
                        "fullest sections to the fullest waterlines)"
                    )
                    break
                s = brent_root(
                    lambda s, q=q: self.values(p, e, s, q).cwp - self.cwp,
                    s_lo,
                    MAX_WATERLINE_FULLNESS,
                    xtol=FORM_XTOL,
                )
                cb_max = self.values(p, e, s, 0.0).cb
                cb_min = self.values(p, e, s, MAX_SECTION_FINENESS).cb
                if not cb_min <= self.cb <= cb_max:
                    q = 0.0 if self.cb > cb_max else MAX_SECTION_FINENESS
                    problem = (
                        f"generate_hull: block_coefficient = {self.cb!r} cannot be met with "
                        f"waterplane_coefficient = {self.cwp!r} by this hull form ({what}, "
                        f"entrance share {e:.3f}): allowed [{cb_min:.4f}, {cb_max:.4f}] (V- to "
                        "rounded-rectangle run sections)"
                    )
                    break
                q = brent_root(
                    lambda q, s=s: self.values(p, e, s, q).cb - self.cb,
                    0.0,
                    MAX_SECTION_FINENESS,
                    xtol=FORM_XTOL,
                )
                # the waterplane depends on q only through a raked fore body
                if abs(self.values(p, e, s, q).cwp - self.cwp) <= 1e-9:
                    break
        result = ((p, e, s, q), problem)
        self._inner[e] = result
        return result

    def nested(self) -> tuple[float, ...]:
        """(p, e, s, q) meeting every target on this solver's mesh (nested one-dimensional
        solves, ``inner`` inside the lcb solve), or ValueError naming the target that cannot
        be met and its reachable range."""
        unknowns, problem = self.inner(0.5)
        if problem is None and self.lcb is not None:
            L = self.form.L
            given = f"block_coefficient = {self.cb!r}"
            if self.cwp is not None:
                given += f" and waterplane_coefficient = {self.cwp!r}"

            def lcb_error(e: float) -> float:
                return self.values(*self.inner(e)[0]).lcb - self.lcb

            e_lo, e_hi = MIN_ENTRANCE_SHARE, 1.0 - MIN_ENTRANCE_SHARE
            err_lo, err_hi = lcb_error(e_lo), lcb_error(e_hi)
            e = None
            if (err_lo > 0.0) != (err_hi > 0.0) or err_lo == 0.0 or err_hi == 0.0:
                e = brent_root(lcb_error, e_lo, e_hi, xtol=FORM_XTOL)
                unknowns, problem = self.inner(e)
            if e is None or problem is not None:
                # the range over the entrance shares at which Cb and Cwp can still be met
                e_lo, e_hi = self._feasible_share(e_lo), self._feasible_share(e_hi)
                x_lo, x_hi = sorted((lcb_error(e_lo) + self.lcb, lcb_error(e_hi) + self.lcb))
                raise ValueError(
                    f"generate_hull: lcb = {self.lcb!r} m ({100.0 * self.lcb / L:+.2f} % Lpp) "
                    f"cannot be met with {given}: allowed [{x_lo:.3f}, {x_hi:.3f}] m "
                    f"([{100.0 * x_lo / L:+.2f}, {100.0 * x_hi / L:+.2f}] % Lpp; entrance share "
                    f"{e_hi:.3g} to {e_lo:.3g} of the non-parallel length)"
                )
        if problem is not None:
            raise ValueError(problem)
        return unknowns

    def _feasible_share(self, end: float) -> float:
        """The entrance share nearest ``end`` (between 0.5 and it) at which Cb and Cwp can be
        met, by bisection to ``FEASIBLE_SHARE_TOLERANCE`` (``inner`` at 0.5 meets them)."""
        good, bad = 0.5, end
        if self.inner(end)[1] is None:
            return end
        while abs(bad - good) > FEASIBLE_SHARE_TOLERANCE:
            middle = 0.5 * (good + bad)
            good, bad = (middle, bad) if self.inner(middle)[1] is None else (good, middle)
        return good

    def polish(self, start: tuple[float, ...]) -> tuple[float, ...]:
        """(p, e, s, q) meeting every target on this solver's mesh to ``POLISH_TOLERANCE``,
        by Newton's method (a finite-difference Jacobian, then Broyden's updates) from ``start``,
        the solution on a coarser mesh. The unknowns are those ``inner`` and ``nested``
        solve: the planform fullness u (p, or s at p = 0) for Cb, or s and q with p held when
        a waterplane coefficient is given; e for an lcb."""
        p0, e0, s0, q0 = start
        L = self.form.L
        names, lo, hi, x = [], [], [], []
        if self.cwp is None:
            # one coordinate for the original rule: p, then below p = 0 the exponents
            u = p0 / MAX_PARALLEL if p0 > 0.0 else (s0 - 1.0) / (1.0 - MIN_FULLNESS)
            names.append("u"), lo.append(-1.0), hi.append(1.0), x.append(u)
        else:
            names += ["s", "q"]
            lo += [MIN_FULLNESS, 0.0]
            hi += [MAX_WATERLINE_FULLNESS, MAX_SECTION_FINENESS]
            x += [s0, q0]
        if self.lcb is not None:
            names.append("e"), lo.append(MIN_ENTRANCE_SHARE)
            hi.append(1.0 - MIN_ENTRANCE_SHARE), x.append(e0)
        lo_a, hi_a = np.array(lo), np.array(hi)

        def unknowns(x: np.ndarray) -> tuple[float, ...]:
            v = dict(zip(names, (float(c) for c in x)))
            p, e, s, q = p0, v.get("e", e0), v.get("s", s0), v.get("q", q0)
            if "u" in v:
                u = v["u"]
                p, s = (u * MAX_PARALLEL, 1.0) if u >= 0.0 else (0.0, 1.0 + u * (1 - MIN_FULLNESS))
            return p, e, s, q

        def residual(x: np.ndarray) -> np.ndarray:
            v = self.values(*unknowns(x))
            r = [v.cb - self.cb]
            if self.cwp is not None:
                r.append(v.cwp - self.cwp)
            if self.lcb is not None:
                r.append((v.lcb - self.lcb) / L)
            return np.array(r)

        x = np.array(x)
        r = residual(x)
        jacobian = np.empty((len(x), len(x)))
        for i in range(len(x)):
            step = np.zeros(len(x))
            step[i] = POLISH_STEP if x[i] + POLISH_STEP <= hi_a[i] else -POLISH_STEP
            jacobian[:, i] = (residual(x + step) - r) / step[i]
        for _ in range(POLISH_ITERATIONS):
            if np.max(np.abs(r)) <= POLISH_TOLERANCE:
                return unknowns(x)
            x_new = np.clip(x - np.linalg.solve(jacobian, r), lo_a, hi_a)
            r_new = residual(x_new)
            dx, dr = x_new - x, r_new - r
            if dx @ dx > 0.0:  # Broyden's update: the Jacobian along the step just taken
                jacobian += np.outer(dr - jacobian @ dx, dx) / (dx @ dx)
            x, r = x_new, r_new
        if np.max(np.abs(r)) <= POLISH_TOLERANCE:
            return unknowns(x)
        targets = ["block_coefficient", "waterplane_coefficient", "lcb"]
        given = [self.cb, self.cwp, self.lcb]
        text = ", ".join(f"{n} = {g!r}" for n, g in zip(targets, given) if g is not None)
        raise ValueError(
            f"generate_hull: {text} cannot all be met on the mesh at resolution "
            f"{self.resolution:g} m (residuals {', '.join(f'{c:.2e}' for c in r)}; met on the "
            "solver's coarser mesh): a target is at the edge of its reachable range"
        )


def generate_hull(
    length_pp: float = 174.0,
    breadth: float = 32.2,
    draught: float = 11.0,
    block_coefficient: float = 0.80,
    depth: float = 17.0,
    bilge_radius: float = 2.0,
    bow_shape: str = "v_bow",
    stern_shape: str = "transom",
    bulb_radius: float = 2.5,
    bulb_length: float = 5.0,
    bulb_centre_height: float = 5.0,
    resolution: float = 2.0,
    stem_breadth_fraction: float = STEM_HALF_BREADTH_FRACTION,
    stem_rake: float = 0.0,
    *,
    lcb: float | None = None,
    waterplane_coefficient: float | None = None,
    bulb_section: str = "circle",
    bulb_half_breadth: float | None = None,
    bulb_height: float | None = None,
) -> HullMesh:
    """A closed hull panel mesh in the body frame from main particulars.

    ``length_pp``, ``breadth``, ``draught``, ``depth`` [m]: Lpp, B, T, D (deck at
    z = -(D - T); T is the draught at the keel line, whatever a bulb does below it);
    ``block_coefficient`` [-]: Cb, met by the displaced volume (the length of the parallel
    middle body is solved for it); ``bilge_radius`` [m] amidships;
    ``bow_shape``: "v_bow" (straight waterlines = plane sides on a flat bottom) or "bulbous"
    (parabolic waterlines plus a bulb with its axis ``bulb_centre_height`` above the keel line,
    nose ``bulb_length`` forward of the FP);
    ``stern_shape``: "transom" or "pointed"; ``resolution`` [m]: target panel size;
    ``stem_breadth_fraction`` [-]: breadth of the flat stem plate at the FP as a fraction of B;
    ``stem_rake`` [rad]: rake of the stem from the vertical, in [0, 60 deg): a straight stem
    line from the FP at the waterline down to the keel ``T tan(stem_rake)`` aft of it (with a
    bulb, down to the bulb axis, docs/theory.md §4.7).

    Keyword-only (docs/theory.md §4.7; None, or NaN, is "not given"):
    ``lcb`` [m]: longitudinal centre of buoyancy, body x (forward of amidships positive);
    ``waterplane_coefficient`` [-]: A_wl / (L_wl B_wl) at the design waterline; both are met on
    the mesh with Cb by placing the parallel middle body (entrance against run), filling the
    waterlines and fining the run's sections below the waterline. ``bulb_section``: "circle" (radius ``bulb_radius``, half-sphere nose),
    "ellipse" or "nabla" (``bulb_half_breadth`` and ``bulb_height`` [m], ``bulb_radius`` unused;
    nose an ellipsoid of length ``bulb_half_breadth``). The bulb axis may lie at or below
    ``bulb_height``/2 (``bulb_radius`` for a circle) above the keel line: the bulb then reaches
    down to or below it, and the hull's lowest point is the bulb bottom.

    With every keyword-only argument at its default and the bulb above the keel line (or no
    bulb) the mesh is that of the original generator, bit for bit. Raises ``ValueError`` naming
    the argument for inconsistent particulars and for a target out of reach (with its range).
    """
    for name, value in (
        ("length_pp", length_pp),
        ("breadth", breadth),
        ("draught", draught),
        ("depth", depth),
        ("resolution", resolution),
    ):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"generate_hull: {name} = {value!r} m is invalid: allowed (0, inf) m")
    if not (0.0 < stem_breadth_fraction <= 0.5):
        raise ValueError(
            f"generate_hull: stem_breadth_fraction = {stem_breadth_fraction!r} is invalid: "
            "allowed (0, 0.5]"
        )
    if not (math.isfinite(stem_rake) and 0.0 <= stem_rake < MAX_STEM_RAKE):
        raise ValueError(
            f"generate_hull: stem_rake = {stem_rake!r} rad is invalid: allowed "
            f"[0, {MAX_STEM_RAKE:.6f}) rad (0 to 60 deg)"
        )
    if draught * math.tan(stem_rake) >= 0.5 * length_pp:
        raise ValueError(
            f"generate_hull: stem_rake = {stem_rake!r} rad puts the forefoot T tan(rake) = "
            f"{draught * math.tan(stem_rake):g} m aft of the FP, at or behind amidships: allowed "
            f"below atan(Lpp / (2 T)) = {math.atan(0.5 * length_pp / draught):.6f} rad"
        )
    if bow_shape not in BOW_SHAPES:
        raise ValueError(f"generate_hull: bow_shape = {bow_shape!r}: allowed one of {BOW_SHAPES}")
    if stern_shape not in STERN_SHAPES:
        raise ValueError(
            f"generate_hull: stern_shape = {stern_shape!r}: allowed one of {STERN_SHAPES}"
        )
    if not depth > draught:
        raise ValueError(
            f"generate_hull: depth = {depth!r} m must exceed draught = {draught!r} m "
            "(the deck must be above the waterline)"
        )
    if not (0.0 < bilge_radius <= min(0.5 * breadth, draught)):
        raise ValueError(
            f"generate_hull: bilge_radius = {bilge_radius!r} m is invalid: allowed "
            f"(0, {min(0.5 * breadth, draught):g}] m (min of B/2 and T)"
        )
    lcb = float(lcb) if _given(lcb) else None
    cwp = float(waterplane_coefficient) if _given(waterplane_coefficient) else None
    if lcb is not None and not (math.isfinite(lcb) and abs(lcb) < 0.5 * length_pp):
        raise ValueError(
            f"generate_hull: lcb = {lcb!r} m is invalid: allowed (-Lpp/2, Lpp/2) = "
            f"({-0.5 * length_pp:g}, {0.5 * length_pp:g}) m (body x, forward positive)"
        )
    if cwp is not None and not (0.0 < cwp <= 1.0):
        raise ValueError(
            f"generate_hull: waterplane_coefficient = {cwp!r} is invalid: allowed (0, 1]"
        )
    if bulb_section not in BULB_SECTIONS:
        raise ValueError(
            f"generate_hull: bulb_section = {bulb_section!r}: allowed one of {BULB_SECTIONS}"
        )
    half_breadth, half_height = bulb_radius, bulb_radius
    if bulb_section == "circle":
        for name, value in (("bulb_half_breadth", bulb_half_breadth), ("bulb_height", bulb_height)):
            if _given(value):
                raise ValueError(
                    f"generate_hull: {name} = {value!r} m applies to bulb_section 'ellipse' or "
                    "'nabla'; a 'circle' bulb has bulb_radius"
                )
    elif bow_shape == "bulbous":
        for name, value in (("bulb_half_breadth", bulb_half_breadth), ("bulb_height", bulb_height)):
            if not (_given(value) and math.isfinite(value) and value > 0.0):
                raise ValueError(
                    f"generate_hull: {name} = {value!r} m is invalid for bulb_section = "
                    f"{bulb_section!r}: allowed (0, inf) m"
                )
        half_breadth, half_height = float(bulb_half_breadth), 0.5 * float(bulb_height)
    if bow_shape == "bulbous":
        size = (
            f"radius {bulb_radius!r} m"
            if bulb_section == "circle"
            else f"half-breadth {half_breadth!r} m, height {2.0 * half_height!r} m"
        )
        if not (0.0 < half_breadth and 0.0 < half_height):
            raise ValueError(f"generate_hull: bulb_radius = {bulb_radius!r} m must be > 0")
        if not (bulb_length >= half_breadth):
            raise ValueError(
                f"generate_hull: bulb_length = {bulb_length!r} m must be >= "
                f"{'bulb_radius' if bulb_section == 'circle' else 'bulb_half_breadth'} = "
                f"{half_breadth!r} m (the nose is a half-sphere or half-ellipsoid on a cylinder)"
            )
        # the axis must lie inside the hull's midship section (the rays of every section start
        # there); the bulb may reach below the keel line, not above the deck
        lo, hi = 0.0, depth - half_height
        if not (lo < bulb_centre_height < hi) or half_breadth >= 0.5 * breadth - bilge_radius:
            raise ValueError(
                f"generate_hull: bulb ({size}, centre height {bulb_centre_height!r} m) must fit "
                f"inside the midship section: centre height in ({lo:g}, {hi:g}) m and "
                f"half-breadth < B/2 - bilge_radius = {0.5 * breadth - bilge_radius:g} m"
            )
    extended = (
        lcb is not None
        or cwp is not None
        or bulb_section != "circle"
        or (bow_shape == "bulbous" and (bulb_centre_height <= bulb_radius or stem_rake > 0.0))
    )
    if extended:
        target_form = _TargetForm(
            length_pp,
            breadth,
            draught,
            depth,
            bilge_radius,
            bow_shape,
            stern_shape,
            bulb_section,
            half_breadth,
            half_height,
            bulb_length,
            bulb_centre_height,
            stem_breadth_fraction,
            stem_rake,
        )
        # solve on a coarse mesh, then polish on the mesh itself (docs/theory.md §4.7)
        coarse = max(
            resolution,
            length_pp / SOLVER_STATIONS,
            (2.0 * breadth + 2.0 * depth) / SOLVER_RAYS,
        )
        start = _FormSolver(target_form, coarse, block_coefficient, lcb, cwp).nested()
        solver = _FormSolver(target_form, resolution, block_coefficient, lcb, cwp)
        target_form.p, target_form.e, target_form.s, target_form.q = solver.polish(start)
        vertices, triangles = target_form.mesh_arrays(resolution, solver.dy, solver.dz)
        mesh = HullMesh(vertices, triangles, name="generated hull")
        return mesh.flipped() if mesh.volume < 0.0 else mesh

    form = _HullForm(
        length_pp,
        breadth,
        draught,
        depth,
        bilge_radius,
        bow_shape,
        stern_shape,
        bulb_radius,
        bulb_length,
        bulb_centre_height,
        stem_breadth_fraction,
        stem_rake,
    )
    target = block_coefficient * length_pp * breadth * draught

    base_fore, base_aft = form.n_fore, form.n_aft

    def volume_error(p: float, fullness: float = 1.0) -> float:
        form.parallel = p
        form.n_fore, form.n_aft = base_fore * fullness, base_aft * fullness
        return _underwater_volume(form) - target

    # first the parallel middle body; for a fine hull without one (Cb below the p = 0 value)
    # the waterline exponents are lowered toward hollow waterlines (down to 0.3 x)
    lo_err, hi_err = volume_error(0.0), volume_error(MAX_PARALLEL)
    if lo_err <= 0.0 <= hi_err:
        form.parallel = brent_root(volume_error, 0.0, MAX_PARALLEL, xtol=1e-6)
        volume_error(form.parallel)
    else:
        finest = volume_error(0.0, MIN_FULLNESS)
        if not (finest <= 0.0 <= hi_err):
            unit = length_pp * breadth * draught
            raise ValueError(
                f"generate_hull: block_coefficient = {block_coefficient!r} cannot be met by this "
                f"hull form ({bow_shape}, {stern_shape}, bilge radius {bilge_radius:g} m): "
                f"allowed [{(finest + target) / unit:.3f}, {(hi_err + target) / unit:.3f}]"
            )
        fullness = brent_root(lambda s: volume_error(0.0, s), MIN_FULLNESS, 1.0, xtol=1e-6)
        volume_error(0.0, fullness)

    k = max(4 * int(math.ceil((2.0 * breadth + 2.0 * depth) / resolution / 4.0)), 16)
    dy, dz = _directions(form, k)
    xs = _stations(form, resolution)
    rings = _rings(form, xs, dy, dz)
    vertices, triangles = _loft(
        rings, (xs[0], 0.0, form.zc), (xs[-1], 0.0, form.raked(xs[-1], form.zc))
    )
    mesh = HullMesh(vertices, triangles, name="generated hull")
    if mesh.volume < 0.0:
        mesh = mesh.flipped()
    return mesh


# --- loaded hull ----------------------------------------------------------------------------

_SCALE_HINTS = (
    (1000.0, "millimetres", 0.001),
    (100.0, "centimetres", 0.01),
    (1.0 / 0.3048, "feet", 0.3048),
    (39.37, "inches", 0.0254),
)


def load_mesh(
    path: str | Path,
    scale: float = 1.0,
    *,
    length_pp: float | None = None,
    breadth: float | None = None,
    draught: float | None = None,
    tolerance: float = 0.2,
) -> HullMesh:
    """Read a hull panel mesh (STL or OBJ, body frame, metres after ``scale``) and check it.

    With ``length_pp``, ``breadth`` and ``draught`` given, the extents must match them
    (x extent within [1 - tol, 1 + 2 tol] Lpp for a bulb or rudder overhang, y extent within
    tol of B, keel z within tol of T): a mesh in millimetres, centimetres, feet or inches is
    recognised and named. Raises ``MeshFileError`` naming the file and the problem.
    """
    import trimesh

    path = Path(path)
    where = f"hull mesh file '{path}'"
    if not path.is_file():
        raise MeshFileError(f"{where}: no such file")
    suffix = path.suffix.lower()
    if suffix not in (".stl", ".obj"):
        raise MeshFileError(f"{where}: unsupported format {suffix!r}; allowed .stl and .obj")
    if not (math.isfinite(scale) and scale > 0.0):
        raise MeshFileError(f"{where}: scale = {scale!r} is invalid: allowed (0, inf)")
    if path.stat().st_size == 0:
        raise MeshFileError(f"{where}: the file is empty")
    try:
        loaded = trimesh.load(str(path), file_type=suffix[1:], force="mesh", process=True)
    except Exception as error:  # trimesh raises many types for a malformed file
        raise MeshFileError(
            f"{where}: unreadable or malformed ({type(error).__name__}: {error})"
        ) from None
    faces = getattr(loaded, "faces", None)
    if faces is None or len(faces) == 0:
        raise MeshFileError(f"{where}: contains no triangles (empty or malformed mesh)")
    vertices = np.asarray(loaded.vertices, dtype=float) * scale
    faces = np.asarray(faces, dtype=np.int64)
    if not np.all(np.isfinite(vertices)):
        raise MeshFileError(f"{where}: vertex coordinates contain NaN or inf")
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    size = float(extent.max())
    p0, p1, p2 = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    area2 = np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1)
    degenerate = np.flatnonzero(area2 <= 1e-12 * size * size)
    if len(degenerate):
        raise MeshFileError(
            f"{where}: {len(degenerate)} degenerate (zero-area) triangle(s), first is face "
            f"{int(degenerate[0])}; repair the mesh (e.g. merge vertices, remove slivers)"
        )
    if not loaded.is_watertight:
        raise MeshFileError(
            f"{where}: the mesh is not closed (watertight): the inside/outside test of the "
            "contact search needs a closed hull surface with every edge shared by two panels"
        )
    if not loaded.is_winding_consistent:
        raise MeshFileError(
            f"{where}: inconsistent triangle winding (neighbouring panels face opposite ways); "
            "outward normals cannot be defined"
        )
    _check_extent(where, vertices, length_pp, breadth, draught, tolerance, scale)
    mesh = HullMesh(vertices, faces, name=str(path))
    if mesh.volume < 0.0:  # consistently wound but inward: flip to outward normals
        mesh = mesh.flipped()
    return mesh


def _check_extent(
    where: str,
    vertices: np.ndarray,
    length_pp: float | None,
    breadth: float | None,
    draught: float | None,
    tolerance: float,
    scale: float,
) -> None:
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    extent = hi - lo
    checks = []
    if length_pp is not None:
        checks.append(
            ("x extent", extent[0], length_pp, "Lpp", 1.0 - tolerance, 1.0 + 2 * tolerance)
        )
    if breadth is not None:
        checks.append(("y extent", extent[1], breadth, "B", 1.0 - tolerance, 1.0 + tolerance))
    for label, value, expected, what, rlo, rhi in checks:
        ratio = value / expected
        if rlo <= ratio <= rhi:
            continue
        for factor, unit, fix in _SCALE_HINTS:
            if rlo <= ratio / factor <= rhi:
                raise MeshFileError(
                    f"{where}: {label} {value:g} m vs {what} = {expected:g} m: looks like "
                    f"{unit}; use scale (FMU parameter mesh_scale) = {fix * scale:g}"
                )
        raise MeshFileError(
            f"{where}: {label} {value:g} m does not match {what} = {expected:g} m "
            f"(allowed ratio [{rlo:g}, {rhi:g}]); wrong scale or wrong ship?"
        )
    if length_pp is not None and abs(0.5 * (lo[0] + hi[0])) > 0.25 * length_pp:
        raise MeshFileError(
            f"{where}: x range [{lo[0]:g}, {hi[0]:g}] m is not centred amidships: the body "
            "frame origin is at Lpp/2 forward of the aft perpendicular"
        )
    if breadth is not None and abs(0.5 * (lo[1] + hi[1])) > 0.1 * breadth:
        raise MeshFileError(
            f"{where}: y range [{lo[1]:g}, {hi[1]:g}] m is not centred on the centreline"
        )
    if draught is not None and abs(hi[2] - draught) > tolerance * draught:
        raise MeshFileError(
            f"{where}: keel at z = {hi[2]:g} m but draught = {draught:g} m: the body frame has "
            "its origin at the waterline with z down (is the mesh z-up or based at the keel?)"
        )


# --- memory estimate ------------------------------------------------------------------------
# What a hull mesh costs in memory before it is built, so a scenario can be refused up front
# (``fmus.seabed.parameters.estimated_mesh_bytes`` adds what the Seabed builds on it). Bytes
# measured with tracemalloc (numpy 2, 64-bit) on generated hulls of the reference ship from
# 35 000 to 550 000 panels and on STL and OBJ files of them.

#: kept per panel of a built mesh: vertices, triangles, centroids, normals, areas
MESH_BYTES_PER_PANEL = 92
#: peak per panel while a hull is generated: the section rings, the index arrays of the loft
#: and the corner, cross-product and norm temporaries of ``HullMesh`` (290 measured at 35 000
#: panels; 158 at 140 000 and 124 at 390 000 since ``panel_geometry`` works in passes: an
#: upper bound for large hulls)
GENERATED_PEAK_BYTES_PER_PANEL = 290
#: least peak of a generation, whatever the resolution: the sections of the block-coefficient
#: solve (``_underwater_volume``), which exceed the mesh's own below about 25 000 panels
GENERATED_PEAK_MIN_BYTES = int(6.5 * 2**20)
#: peak per panel while a mesh file is read and checked by trimesh (text parsing, merged
#: vertices, edge adjacency of the watertightness test), by format
LOADED_PEAK_BYTES_PER_PANEL = {"binary stl": 600, "ascii stl": 1400, "obj": 550}
#: kept per panel of a read mesh while the contact structures are built: the mesh and the part
#: of trimesh's cyclic garbage the collector has not freed yet (92 to 360 measured)
LOADED_KEPT_BYTES_PER_PANEL = 250
#: typical file bytes per triangle of a text mesh (ASCII STL about 195, OBJ about 38 as trimesh
#: writes them); a binary STL file states its triangle count in its header
TEXT_FILE_BYTES_PER_PANEL = {"ascii stl": 190, "obj": 36}


def generated_panel_count(
    length_pp: float,
    breadth: float,
    depth: float,
    resolution: float,
    bow_shape: str = "v_bow",
    bulb_radius: float = 2.5,
    bulb_length: float = 5.0,
    stem_rake: float = 0.0,
) -> int:
    """Triangles of ``generate_hull`` at ``resolution``, from the loft's structure (stations x
    ring directions x 2) without building it; high by at most a few stations (those that
    coincide with the station grid are counted apart)."""
    stations = max(int(math.ceil(length_pp / resolution)), 8) + 1 + 3  # + parallel ends, midship
    if stem_rake > 0.0:
        stations += 1  # the forefoot knuckle
    if bow_shape == "bulbous":
        stations += max(int(math.ceil((bulb_length - bulb_radius) / resolution)), 1) + 1
        stations += max(int(math.ceil(0.5 * math.pi * bulb_radius / resolution)), 3)
    k = max(4 * int(math.ceil((2.0 * breadth + 2.0 * depth) / resolution / 4.0)), 16)
    return 2 * k * stations  # two triangles per ring quad, and the two end fans


def hull_surface_area(
    length_pp: float, breadth: float, depth: float, block_coefficient: float
) -> float:
    """Approximate total surface [m2] of the generated hull (bottom, sides, deck, ends): the
    girth 2 (B + D) times Lpp, times 0.3 + 0.72 Cb for the fining toward the ends (within 4 %
    of the generated hulls for Cb 0.5 to 0.95)."""
    return 2.0 * (breadth + depth) * length_pp * (0.3 + 0.72 * block_coefficient)


def mesh_file_panels(path: str | Path) -> tuple[int, str]:
    """(triangles, format) of a mesh file without reading it whole: a binary STL's header
    count, else the file size over the typical bytes per triangle of its text format."""
    path = Path(path)
    size = path.stat().st_size
    if path.suffix.lower() == ".stl":
        with open(path, "rb") as f:
            header = f.read(84)
        if len(header) == 84:
            count = int.from_bytes(header[80:84], "little")
            if size == 84 + 50 * count:
                return count, "binary stl"
        return int(size / TEXT_FILE_BYTES_PER_PANEL["ascii stl"]) + 1, "ascii stl"
    return int(size / TEXT_FILE_BYTES_PER_PANEL["obj"]) + 1, "obj"


def hull_mesh_bytes(parameters: Mapping[str, Any]) -> tuple[int, float, float]:
    """(panels, peak bytes while the mesh is generated or read, bytes it keeps) of the hull the
    Seabed ``parameters`` describe: the file of ``hull_mesh_file``, else the generated hull."""
    p = parameters
    path = str(p.get("hull_mesh_file") or "")
    if path and Path(path).is_file():
        panels, fmt = mesh_file_panels(path)
        return (
            panels,
            float(LOADED_PEAK_BYTES_PER_PANEL[fmt] * panels),
            float(LOADED_KEPT_BYTES_PER_PANEL * panels),
        )
    panels = generated_panel_count(
        float(p["length_pp"]),
        float(p["breadth"]),
        float(p["depth"]),
        float(p["mesh_resolution"]),
        bow_shape=str(p.get("bow_shape", "v_bow")),
        bulb_radius=float(p.get("bulb_radius", 2.5)),
        bulb_length=float(p.get("bulb_length", 5.0)),
        stem_rake=float(p.get("stem_rake_angle", 0.0)),
    )
    peak = max(GENERATED_PEAK_MIN_BYTES, GENERATED_PEAK_BYTES_PER_PANEL * panels)
    return panels, float(peak), float(MESH_BYTES_PER_PANEL * panels)
