"""Hull geometry as a closed triangular panel mesh in the body frame (docs/theory.md §4.1-4.2).

Body frame (docs/ports.md §1): origin amidships (Lpp/2 forward of the aft perpendicular) on the
centreline at the waterline; x forward, y starboard, z down. So the keel lies at z = +T and the
deck at z = -(D - T).

Two sources of a hull:

- ``generate_hull``: a plausible closed hull from main particulars (docs/theory.md
  §4.1): transverse sections with a flat bottom and a bilge radius amidships, waterlines
  fined toward bow and stern, the length of the parallel middle body solved so that the
  displaced volume equals Cb L B T; a V-bow (flat bottom + plane sides, Pedersen 1994 Fig. 2)
  or a bulbous bow (half-sphere on a cylinder); a transom or a pointed stern.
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
from typing import Any

import numpy as np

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


class MeshFileError(ValueError):
    """A hull mesh file that cannot be used; the message names the file and the problem."""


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
        p0 = vertices[triangles[:, 0]]
        p1 = vertices[triangles[:, 1]]
        p2 = vertices[triangles[:, 2]]
        cross = np.cross(p1 - p0, p2 - p0)
        norm = np.linalg.norm(cross, axis=1)
        if np.any(norm <= 0.0):
            bad = np.flatnonzero(norm <= 0.0)
            raise ValueError(
                f"{name}: {len(bad)} degenerate (zero-area) triangle(s), first index {bad[0]}"
            )
        self.areas = 0.5 * norm
        self.normals = cross / norm[:, None]
        self.centroids = (p0 + p1 + p2) / 3.0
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

    def ray_hull(self, x: float, dy: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """Distance from the centre (0, zc) to the rounded-rectangle section along (dy, dz)."""
        b, r = self.section(x)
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
            cy = np.sign(dy[corner]) * (b - r)
            cz = T - r
            ox, oz = -cy, zc - cz
            ddy, ddz = dy[corner], dz[corner]
            bq = ox * ddy + oz * ddz
            cq = ox * ox + oz * oz - r * r
            t[corner] = -bq + np.sqrt(np.maximum(bq * bq - cq, 0.0))
        return t

    def ray(self, x: float, dy: np.ndarray, dz: np.ndarray, hull: bool = True) -> np.ndarray:
        t = self.ray_hull(x, dy, dz) if hull else np.zeros_like(dy)
        rb = self.bulb_radius_at(x)
        if rb > 0.0:
            # the bulb circle is centred on the section centre: distance = its radius
            t = np.maximum(t, rb)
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
    half = 0.5 * form.L
    rings = np.empty((len(xs), len(dy), 3))
    for i, x in enumerate(xs):
        t = form.ray(x, dy, dz, hull=x <= half + 1e-12)
        rings[i, :, 0] = x
        rings[i, :, 1] = t * dy
        rings[i, :, 2] = form.raked(x, form.zc + t * dz)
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
) -> HullMesh:
    """A closed hull panel mesh in the body frame from main particulars.

    ``length_pp``, ``breadth``, ``draught``, ``depth`` [m]: Lpp, B, T, D (deck at
    z = -(D - T)); ``block_coefficient`` [-]: Cb, met by the displaced volume (the length of
    the parallel middle body is solved for it); ``bilge_radius`` [m] amidships;
    ``bow_shape``: "v_bow" (straight waterlines = plane sides on a flat bottom) or "bulbous"
    (parabolic waterlines plus a cylinder of ``bulb_radius`` with a half-sphere nose, axis
    ``bulb_centre_height`` above the keel, nose ``bulb_length`` forward of the FP);
    ``stern_shape``: "transom" or "pointed"; ``resolution`` [m]: target panel size;
    ``stem_breadth_fraction`` [-]: breadth of the flat stem plate at the FP as a fraction of B;
    ``stem_rake`` [rad]: rake of the V-bow's stem from the vertical, in [0, 60 deg): a straight
    stem line from the FP at the waterline down to the keel ``T tan(stem_rake)`` aft of it.
    Raises ``ValueError`` naming the argument for inconsistent particulars.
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
    if stem_rake > 0.0 and bow_shape != "v_bow":
        raise ValueError(
            f"generate_hull: stem_rake = {stem_rake!r} rad needs bow_shape = 'v_bow' "
            f"(got {bow_shape!r}; a bulbous bow's stem is not modelled)"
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
    if bow_shape == "bulbous":
        if not (0.0 < bulb_radius):
            raise ValueError(f"generate_hull: bulb_radius = {bulb_radius!r} m must be > 0")
        if not (bulb_length >= bulb_radius):
            raise ValueError(
                f"generate_hull: bulb_length = {bulb_length!r} m must be >= bulb_radius = "
                f"{bulb_radius!r} m (the nose is a half-sphere on a cylinder)"
            )
        lo, hi = bulb_radius, depth - bulb_radius
        if not (lo < bulb_centre_height < hi) or bulb_radius >= 0.5 * breadth - bilge_radius:
            raise ValueError(
                f"generate_hull: bulb (radius {bulb_radius!r} m, centre height "
                f"{bulb_centre_height!r} m) must fit inside the midship section: centre height "
                f"in ({lo:g}, {hi:g}) m and radius < B/2 - bilge_radius = "
                f"{0.5 * breadth - bilge_radius:g} m"
            )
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

    from scipy.optimize import brentq

    base_fore, base_aft = form.n_fore, form.n_aft

    def volume_error(p: float, fullness: float = 1.0) -> float:
        form.parallel = p
        form.n_fore, form.n_aft = base_fore * fullness, base_aft * fullness
        return _underwater_volume(form) - target

    # first the parallel middle body; for a fine hull without one (Cb below the p = 0 value)
    # the waterline exponents are lowered toward hollow waterlines (down to 0.3 x)
    lo_err, hi_err = volume_error(0.0), volume_error(MAX_PARALLEL)
    if lo_err <= 0.0 <= hi_err:
        form.parallel = brentq(volume_error, 0.0, MAX_PARALLEL, xtol=1e-6)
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
        fullness = brentq(lambda s: volume_error(0.0, s), MIN_FULLNESS, 1.0, xtol=1e-6)
        volume_error(0.0, fullness)

    k = max(4 * int(math.ceil((2.0 * breadth + 2.0 * depth) / resolution / 4.0)), 16)
    dy, dz = _directions(form, k)
    xs = _stations(form, resolution)
    rings = _rings(form, xs, dy, dz)
    n_st = len(xs)
    vertices = [rings.reshape(-1, 3)]
    aft_centre = n_st * k
    fore_centre = aft_centre + 1
    vertices.append(np.array([[xs[0], 0.0, form.zc], [xs[-1], 0.0, form.raked(xs[-1], form.zc)]]))
    tris = []
    i = np.arange(n_st - 1)[:, None] * k
    j = np.arange(k)[None, :]
    j1 = (j + 1) % k
    a, b, c, d = i + j, i + j1, i + k + j, i + k + j1
    tris.append(np.stack([a, c, b], axis=-1).reshape(-1, 3))
    tris.append(np.stack([b, c, d], axis=-1).reshape(-1, 3))
    jj = np.arange(k)
    tris.append(np.stack([np.full(k, aft_centre), jj, (jj + 1) % k], axis=-1))
    last = (n_st - 1) * k
    tris.append(np.stack([np.full(k, fore_centre), last + (jj + 1) % k, last + jj], axis=-1))
    mesh = HullMesh(np.concatenate(vertices), np.concatenate(tris), name="generated hull")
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
#: and the corner, cross-product and norm temporaries of ``HullMesh``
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
