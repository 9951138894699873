"""Rock-hull contact search of Taimuri et al. (2022, section 4, steps a-e).

Built once (``ContactGrid(mesh, block_size)``): a cartesian grid of equal cubic sub-blocks
around the hull (the hull's bounding box padded by one block), every panel stored in each block
that its (slightly padded) bounding box overlaps. Per query: the rock tip and the Earth-vertical
are expressed in the body frame; the vertical ray from the tip is clipped to the grid and
marched block by block (3-D DDA, Amanatides & Woo 1987) testing only the panels of the visited
blocks (Moller & Trumbore 1997 ray-triangle test) until the nearest hit is certain.

Contact logic (``vertical_contact``): cast the ray downward (+Earth z) from the tip. If the
nearest panel hit faces outward-down (n . d > 0), the ray is leaving the closed hull, so the tip
is inside: penetration = distance to that panel, contact point = the intersection. Otherwise
cast upward: clearance = distance to the first panel above (``CLEARANCE_NO_HULL`` when no hull
lies on the vertical), penetration 0.

``brute_force_ray`` tests every panel with the same arithmetic: the reference of the tests.
Ties (a ray through a shared edge) go to the lowest panel index in both, so the two agree
exactly.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from ..common.height_field import HeightField, height_field
from ..common.hull_mesh import HullMesh

#: clearance reported when no hull panel lies on the vertical through the rock tip [m]
#: (a finite reporting cap: FMU outputs must stay finite)
CLEARANCE_NO_HULL = 1000.0
#: default number of mean panel edge lengths per block edge (docs/theory.md §4.4)
BLOCK_EDGES_PER_PANEL = 3.0
#: most blocks of an automatic grid (bounds memory for very fine meshes of large bounding boxes)
MAX_AUTO_BLOCKS = 2_000_000

_MISS = (math.inf, -1)


class _PanelTable:
    """What the ray test needs of every panel of a mesh, computed once in array passes:
    bounding spheres (centre, padded squared radius) and corner + edge vectors (``rows``,
    (n, 9): a block turns its own into Python tuples on its first test, as most blocks of a
    grid are never visited)."""

    def __init__(self, mesh: HullMesh, corners: tuple[np.ndarray, ...] | None = None) -> None:
        # per corner, not as an (n, 3, 3) array: numpy's reductions over a short middle axis
        # cost 10-20x the same sums written out (the same operations in the same order)
        v0, v1, v2 = corners = corners or panel_corners(mesh)
        centre = (v0 + v1 + v2) / 3.0
        squared = []
        for v in corners:
            d = v - centre
            d *= d
            squared.append(d[:, 0] + d[:, 1] + d[:, 2])
        radius = np.sqrt(np.maximum(np.maximum(squared[0], squared[1]), squared[2]))
        self.centre = centre
        # padded so that round-off in the sphere test can never drop a panel the exact test hits
        self.radius2 = (radius * (1.0 + 1e-7) + 1e-9) ** 2
        self.rows = np.hstack((v0, v1 - v0, v2 - v0))


def panel_corners(mesh: HullMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three corners of every panel of ``mesh``, each as an (n, 3) array."""
    vertices, triangles = mesh.vertices, mesh.triangles
    return vertices[triangles[:, 0]], vertices[triangles[:, 1]], vertices[triangles[:, 2]]


def _line_projection(
    ox: float, oy: float, oz: float, dx: float, dy: float, dz: float
) -> tuple[np.ndarray, float]:
    """(P, pad) for the line o + t d: a (4, 2) matrix whose product with a row
    (x, y, z, 1) gives that point's two coordinates across the line (an orthonormal pair
    e1, e2 perpendicular to d, measured from o), so the squared distance of a point from the
    line is the sum of their squares; and a bound of the round-off of that sum that does not
    depend on the point's distance (``_Panels.nearest`` adds it to the test)."""
    inv = 1.0 / math.sqrt(dx * dx + dy * dy + dz * dz)
    nx, ny, nz = dx * inv, dy * inv, dz * inv
    # e1 = n x a / |n x a| with a the axis least aligned with n; e2 = n x e1
    ax, ay, az = abs(nx), abs(ny), abs(nz)
    if ax <= ay and ax <= az:
        ux, uy, uz = 0.0, nz, -ny  # n x (1, 0, 0)
    elif ay <= az:
        ux, uy, uz = -nz, 0.0, nx  # n x (0, 1, 0)
    else:
        ux, uy, uz = ny, -nx, 0.0  # n x (0, 0, 1)
    k = 1.0 / math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux * k, uy * k, uz * k
    vx, vy, vz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
    projection = np.array(
        (ux, vx, uy, vy, uz, vz, -(ox * ux + oy * uy + oz * uz), -(ox * vx + oy * vy + oz * vz))
    ).reshape(4, 2)
    return projection, 1e-12 * (ox * ox + oy * oy + oz * oz)


class _Panels:
    """A panel set for the ray test: each panel's bounding sphere (one array pass finds the
    few panels a ray can hit) and its corner and edge vectors for the exact test. Built on
    its first test (most blocks of a grid are never visited by a ray)."""

    __slots__ = ("_table", "index", "_ids", "centre", "radius2", "corners")

    def __init__(self, table: _PanelTable, index: np.ndarray) -> None:
        self._table, self.index = table, index  #: mesh panel indices, ascending
        self.centre = None

    def _build(self) -> None:
        table, index = self._table, self.index
        self._ids = [int(k) for k in index]
        centre = table.centre[index]
        #: sphere centres as rows (x, y, z, 1), for ``_line_projection``'s matrix
        self.centre = np.hstack((centre, np.ones((len(index), 1))))
        # the sphere test's allowance for round-off: a projected coordinate (about 5 terms of
        # at most |c| + |o|) is off by well under 1e-15 (|c| + |o|), its square by twice that
        # times the distance; 1e-12 (|c|^2 + |o|^2) bounds it for distances up to 100 m, and
        # beyond the radius (a few panel edges) no panel is kept anyway. |o|^2 comes per ray.
        self.radius2 = table.radius2[index] + 1e-12 * np.einsum("ij,ij->i", centre, centre)
        self.corners = list(map(tuple, table.rows[index].tolist()))

    def nearest(
        self, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float
    ) -> tuple[float, int]:
        """Nearest hit (t >= 0, edges inclusive) as (t, panel index); (inf, -1) if none.

        Only the panels whose bounding sphere the ray's line meets get the exact test
        (Moller & Trumbore 1997), in scalar arithmetic that is the same for a panel in any
        subset, so the grid and the brute-force search agree bit for bit; ties go to the
        lowest panel index (the index is sorted). The sphere test only selects: it keeps
        every panel the exact test can hit (its bounds are padded), so which others it keeps
        changes no result."""
        if self.centre is None:
            self._build()
        projection, pad = _line_projection(ox, oy, oz, dx, dy, dz)
        across = self.centre @ projection  # (n, 2): the centres' coordinates across the line
        across *= across
        near = (across @ _PAIR <= self.radius2 + pad).nonzero()[0]
        best_t, best_k = _MISS
        corners, index = self.corners, self._ids
        for j in near.tolist():
            v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z = corners[j]
            px = dy * e2z - dz * e2y
            py = dz * e2x - dx * e2z
            pz = dx * e2y - dy * e2x
            det = e1x * px + e1y * py + e1z * pz
            if det == 0.0:
                continue
            inv = 1.0 / det
            tx = ox - v0x
            ty = oy - v0y
            tz = oz - v0z
            u = (tx * px + ty * py + tz * pz) * inv
            if u < 0.0 or u > 1.0:
                continue
            qx = ty * e1z - tz * e1y
            qy = tz * e1x - tx * e1z
            qz = tx * e1y - ty * e1x
            v = (dx * qx + dy * qy + dz * qz) * inv
            if v < 0.0 or u + v > 1.0:
                continue
            t = (e2x * qx + e2y * qy + e2z * qz) * inv
            if t >= 0.0 and t < best_t:  # strict: the first (lowest index) of equal t's stays
                best_t, best_k = t, index[j]
        return best_t, best_k


#: sums the two squared coordinates of ``_Panels.nearest``'s projection
_PAIR = np.ones(2)


_ALL_PANELS: weakref.WeakKeyDictionary[HullMesh, _Panels] = weakref.WeakKeyDictionary()


def _all_panels(mesh: HullMesh) -> _Panels:
    """Every panel of ``mesh`` as one set (kept per mesh: the references are called often)."""
    panels = _ALL_PANELS.get(mesh)
    if panels is None:
        panels = _ALL_PANELS[mesh] = _Panels(_PanelTable(mesh), np.arange(mesh.n_triangles))
    return panels


def brute_force_ray(mesh: HullMesh, origin: np.ndarray, direction: np.ndarray) -> tuple[float, int]:
    """Nearest intersection of the ray ``origin + t direction`` (t >= 0) with any panel of
    ``mesh``: (t, panel index), or (inf, -1). Tests every panel (the reference)."""
    return _all_panels(mesh).nearest(*map(float, origin), *map(float, direction))


@dataclass(frozen=True)
class ContactResult:
    """Result of the vertical search from the rock tip (body frame)."""

    penetration: float  #: [m] >= 0
    clearance: float  #: [m] >= 0, 0 in contact
    point: tuple[float, float, float]  #: [m] contact point (or hull point above, or the tip)
    in_contact: bool
    panel: int  #: index of the panel hit (-1 when none)


def vertical_contact(
    cast, tip: tuple[float, float, float], down: tuple[float, float, float], normals: np.ndarray
) -> ContactResult:
    """Penetration/clearance logic shared by the grid search and the brute-force reference.

    ``cast(origin, direction) -> (t, panel)``; ``tip`` and ``down`` (unit Earth-vertical) in the
    body frame; ``normals`` the mesh's outward normals."""
    tx, ty, tz = tip
    dx, dy, dz = down
    t, k = cast(tx, ty, tz, dx, dy, dz)
    if k >= 0:
        n = normals[k]
        if n[0] * dx + n[1] * dy + n[2] * dz > 0.0:
            return ContactResult(t, 0.0, (tx + t * dx, ty + t * dy, tz + t * dz), True, k)
    t, k = cast(tx, ty, tz, -dx, -dy, -dz)
    if k >= 0:
        return ContactResult(0.0, t, (tx - t * dx, ty - t * dy, tz - t * dz), False, k)
    return ContactResult(0.0, CLEARANCE_NO_HULL, (tx, ty, tz), False, -1)


def auto_block_size(mesh: HullMesh) -> float:
    """Block edge [m]: ``BLOCK_EDGES_PER_PANEL`` mean panel edge lengths (so the panels per
    block stay about constant when the mesh is refined), enlarged if the grid would exceed
    ``MAX_AUTO_BLOCKS`` blocks."""
    edge = math.sqrt(2.0 * float(np.mean(mesh.areas)))  # right-isosceles triangle leg
    size = BLOCK_EDGES_PER_PANEL * edge
    extent = mesh.bounds[1] - mesh.bounds[0]
    while np.prod(np.ceil(extent / size) + 2) > MAX_AUTO_BLOCKS:
        size *= 1.25
    return size


class ContactGrid:
    """Taimuri's cartesian sub-block grid over a hull mesh, built once.

    ``block_size`` [m]: edge of the cubic blocks (None or NaN = ``auto_block_size``).
    Attributes: ``origin`` (3,), ``shape`` (nx, ny, nz), ``block_size``, ``n_blocks_used``.
    """

    def __init__(self, mesh: HullMesh, block_size: float | None = None) -> None:
        if block_size is None or not math.isfinite(block_size):
            block_size = auto_block_size(mesh)
        if not block_size > 0.0:
            raise ValueError(
                f"contact block_size = {block_size!r} m is invalid: allowed (0, inf) m"
            )
        self.mesh = mesh
        self.normals = mesh.normals
        h = float(block_size)
        lo = mesh.bounds[0] - h
        hi = mesh.bounds[1] + h
        shape = np.maximum(np.ceil((hi - lo) / h).astype(np.int64), 1)
        self.block_size = h
        self.origin = lo
        self.shape = tuple(int(s) for s in shape)
        self.upper = lo + shape * h
        self._lo = tuple(float(c) for c in lo)
        self._hi = tuple(float(c) for c in self.upper)
        nx, ny, nz = self.shape
        # bin each panel into every block its bounding box (padded by a tiny margin) overlaps
        v0, v1, v2 = corners = panel_corners(mesh)
        pad = 1e-9 * float(np.max(hi - lo))
        bmin = np.floor((np.minimum(np.minimum(v0, v1), v2) - pad - lo) / h).astype(np.int64)
        bmax = np.floor((np.maximum(np.maximum(v0, v1), v2) + pad - lo) / h).astype(np.int64)
        bmin = np.clip(bmin, 0, shape - 1)
        bmax = np.clip(bmax, 0, shape - 1)
        extent = bmax - bmin + 1
        counts = extent[:, 0] * extent[:, 1] * extent[:, 2]
        owner = np.repeat(np.arange(len(v0)), counts)
        # enumerate the blocks of each box: offsets within the box in C order
        start = np.repeat(np.cumsum(counts) - counts, counts)
        local = np.arange(len(owner)) - start
        span = (bmax - bmin + 1)[owner]
        iz = local % span[:, 2]
        iy = (local // span[:, 2]) % span[:, 1]
        ix = local // (span[:, 2] * span[:, 1])
        flat = ((bmin[owner, 0] + ix) * ny + (bmin[owner, 1] + iy)) * nz + bmin[owner, 2] + iz
        order = np.lexsort((owner, flat))  # by block, then panel index ascending
        flat, owner = flat[order], owner[order]
        keys, first = np.unique(flat, return_index=True)
        bounds = np.append(first, len(flat))
        table = _PanelTable(mesh, corners)
        self._blocks: dict[int, _Panels] = {
            int(key): _Panels(table, owner[bounds[i] : bounds[i + 1]]) for i, key in enumerate(keys)
        }
        self.n_blocks_used = len(self._blocks)
        self.mean_panels_per_block = float(len(flat) / max(len(keys), 1))

    def contains(self, point: tuple[float, float, float]) -> bool:
        """Whether a body-frame point lies inside the grid (Taimuri step d)."""
        lo, hi = self._lo, self._hi
        return all(lo[i] <= point[i] <= hi[i] for i in range(3))

    def cast(
        self, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float
    ) -> tuple[float, int]:
        """Nearest panel hit of the ray o + t d (t >= 0) by marching the blocks it crosses.

        Written out per axis (x, y, z) in scalar arithmetic: the same operations in the same
        order as a loop over the axes, without its tuple and list building (half the cost of
        a cast of the rock case, which visits two blocks on average)."""
        (lox, loy, loz), (hix, hiy, hiz), h = self._lo, self._hi, self.block_size
        ox, oy, oz = float(ox), float(oy), float(oz)
        # a direction component below 1e-12 (unit ray) is treated as parallel to that slab:
        # the drift over the grid (< 1e-9 m per km) stays inside the panels' padding
        ddx = 0.0 if abs(dx) < 1e-12 else float(dx)
        ddy = 0.0 if abs(dy) < 1e-12 else float(dy)
        ddz = 0.0 if abs(dz) < 1e-12 else float(dz)
        # the ray's parameter range inside the grid (slabs x, y, z in turn)
        t0, t1 = 0.0, math.inf
        if ddx == 0.0:
            if ox < lox or ox > hix:
                return _MISS
        else:
            ta = (lox - ox) / ddx
            tb = (hix - ox) / ddx
            if ta > tb:
                ta, tb = tb, ta
            if ta > t0:
                t0 = ta
            if tb < t1:
                t1 = tb
        if ddy == 0.0:
            if oy < loy or oy > hiy:
                return _MISS
        else:
            ta = (loy - oy) / ddy
            tb = (hiy - oy) / ddy
            if ta > tb:
                ta, tb = tb, ta
            if ta > t0:
                t0 = ta
            if tb < t1:
                t1 = tb
        if ddz == 0.0:
            if oz < loz or oz > hiz:
                return _MISS
        else:
            ta = (loz - oz) / ddz
            tb = (hiz - oz) / ddz
            if ta > tb:
                ta, tb = tb, ta
            if ta > t0:
                t0 = ta
            if tb < t1:
                t1 = tb
        if t0 > t1:
            return _MISS
        nx, ny, nz = self.shape
        floor, inf = math.floor, math.inf
        # the entry block and, per axis, the step, the next boundary and the boundary spacing
        cx = min(max(int(floor((ox + t0 * ddx - lox) / h)), 0), nx - 1)
        sx, tnx, tdx = 0, inf, inf
        if ddx > 0.0:
            sx, tnx, tdx = 1, (lox + (cx + 1) * h - ox) / ddx, h / ddx
        elif ddx < 0.0:
            sx, tnx, tdx = -1, (lox + cx * h - ox) / ddx, -h / ddx
        cy = min(max(int(floor((oy + t0 * ddy - loy) / h)), 0), ny - 1)
        sy, tny, tdy = 0, inf, inf
        if ddy > 0.0:
            sy, tny, tdy = 1, (loy + (cy + 1) * h - oy) / ddy, h / ddy
        elif ddy < 0.0:
            sy, tny, tdy = -1, (loy + cy * h - oy) / ddy, -h / ddy
        cz = min(max(int(floor((oz + t0 * ddz - loz) / h)), 0), nz - 1)
        sz, tnz, tdz = 0, inf, inf
        if ddz > 0.0:
            sz, tnz, tdz = 1, (loz + (cz + 1) * h - oz) / ddz, h / ddz
        elif ddz < 0.0:
            sz, tnz, tdz = -1, (loz + cz * h - oz) / ddz, -h / ddz
        blocks = self._blocks
        best_t, best_k = _MISS
        while True:
            panels = blocks.get((cx * ny + cy) * nz + cz)
            if panels is not None:
                t, k = panels.nearest(ox, oy, oz, dx, dy, dz)
                if k >= 0 and (t < best_t or (t == best_t and k < best_k)):
                    best_t, best_k = t, k
            t_exit = min(tnx, tny, tnz)
            if best_t < t_exit or t_exit > t1:
                break  # every later block lies beyond the hit (or beyond the grid)
            if tnx == t_exit:
                cx += sx
                tnx += tdx
                if cx < 0 or cx >= nx:
                    break
            elif tny == t_exit:
                cy += sy
                tny += tdy
                if cy < 0 or cy >= ny:
                    break
            else:
                cz += sz
                tnz += tdz
                if cz < 0 or cz >= nz:
                    break
        return best_t, best_k

    def query(
        self, tip_body: tuple[float, float, float], down_body: tuple[float, float, float]
    ) -> ContactResult:
        """Penetration, clearance and contact point for the rock tip (body frame) and the
        unit Earth-vertical (pointing down, body frame)."""
        return vertical_contact(self.cast, tip_body, down_body, self.normals)


def brute_force_contact(
    mesh: HullMesh, tip_body: tuple[float, float, float], down_body: tuple[float, float, float]
) -> ContactResult:
    """``ContactGrid.query`` done by testing every panel (the tests' reference)."""
    return vertical_contact(_all_panels(mesh).nearest, tip_body, down_body, mesh.normals)


# --- the rock's flank: surface samples against the hull's underside (docs/theory.md §4.4) ---
#: default spacing [m] of the hull-underside height field and of the rock's surface samples
SURFACE_SPACING = 0.25
#: allowed spacing [m]: at 0.1 m the underside of a 200 m x 50 m hull is a million nodes
#: (90 MB with the flank search's cell table); above 2 m a rounded tip of 1 m is missed
SURFACE_SPACING_RANGE = (0.1, 2.0)
#: rock samples are kept down to this share of the hull's depth below the keel (design
#: choice: with the keel 4.25 m deeper at the stern of the 174 m reference ship that is a trim
#: of 2.8 degrees, several times what a grounding produces)
SAMPLE_DEPTH_MARGIN = 0.25
#: a surface sample replaces the exact tip result only when deeper (or, out of contact,
#: closer) by more than this [m]: the two compute one quantity in different arithmetic, and
#: within their round-off the exact tip ray is kept
FLANK_TIE_TOLERANCE = 1e-9


class Underside:
    """The hull's underside in the body frame: for each node of a horizontal grid of
    ``spacing`` over the hull's footprint (padded by two nodes), the largest z (z down: the
    lowest hull point) of the surface on the vertical through the node, NaN where no hull
    (``fmus.common.height_field``), built once per hull and spacing."""

    def __init__(self, mesh: HullMesh, spacing: float) -> None:
        s = float(spacing)
        lo, hi = mesh.bounds
        x0 = (math.floor(lo[0] / s) - 2) * s
        y0 = (math.floor(lo[1] / s) - 2) * s
        shape = (
            int(math.ceil((hi[0] - x0) / s)) + 3,
            int(math.ceil((hi[1] - y0) / s)) + 3,
        )
        self.spacing = s
        self.field: HeightField = height_field(mesh.vertices, mesh.triangles, x0, y0, s, shape)
        self.keel = float(hi[2])  #: deepest body z of the hull [m]
        self.depth = float(hi[2] - lo[2])  #: z extent of the hull [m]
        #: centre and half-extents of the footprint (x, y) [m]
        self.centre = (0.5 * float(lo[0] + hi[0]), 0.5 * float(lo[1] + hi[1]))
        self.half = (0.5 * float(hi[0] - lo[0]), 0.5 * float(hi[1] - lo[1]))


@dataclass(frozen=True)
class FlankResult:
    """Deepest vertical overlap of the rock's surface samples with the hull's underside."""

    overlap: float  #: [m] largest z_underside - z_sample (> 0: inside); -inf when none under
    point: tuple[float, float, float]  #: [m] body frame: the underside point over that sample


#: the underside's "no hull" in the flank search's cell table: far below any real value,
#: finite so that a sample on a cell edge next to no hull keeps the edge's exact value
_NO_HULL = -1e300


class FlankSearch:
    """A rock's fixed surface samples against a hull's underside height field.

    ``samples`` (n, 3): (north, east, down) offsets from the rock tip [m] (earth frame,
    ``RockShape.samples``). ``deepest(tip_body, rotation)`` expresses them in the body frame
    (one (n, 3) x (3, 3) product), interpolates the underside over each and returns the
    largest overlap: a cost set by the sample count, not by the hull's panel count.

    Set up once: the underside's bilinear cells as a table of coefficients (a, b, c, d),
    value = a + u (b + v d) + v c at the cell coordinates (u, v) in [0, 1), padded with
    "no hull" cells by the samples' reach so that no per-call bounds checks are needed (a
    scalar test first keeps the samples inside the padding)."""

    def __init__(self, underside: Underside, samples: np.ndarray) -> None:
        self.underside = underside
        samples = np.asarray(samples, dtype=float).reshape(-1, 3)
        # the tip itself is the exact ray's: a sample there would only repeat it
        samples = samples[np.any(samples != 0.0, axis=1)]
        self.samples = np.ascontiguousarray(samples)
        #: largest distance of a sample from the tip [m] (bounds the samples in any frame)
        self.reach = float(np.sqrt((samples**2).sum(axis=1)).max()) if len(samples) else 0.0
        field = underside.field
        s = field.spacing
        pad = int(math.ceil(2.0 * self.reach / s)) + 2
        values = np.where(np.isnan(field.values), _NO_HULL, field.values)
        values = np.pad(values, pad + 1, constant_values=_NO_HULL)
        f00, f10 = values[:-1, :-1], values[1:, :-1]
        f01, f11 = values[:-1, 1:], values[1:, 1:]
        with np.errstate(over="ignore", invalid="ignore"):
            cells = np.stack((f00, f10 - f00, f01 - f00, f11 - f10 - f01 + f00), axis=-1)
        # a cell touching "no hull" is no hull (its differences overflow or cancel)
        cells[~np.isfinite(cells).all(axis=-1) | (np.minimum(f00, f11) <= 0.5 * _NO_HULL)] = (
            _NO_HULL,
            0.0,
            0.0,
            0.0,
        )
        self._cells = np.ascontiguousarray(cells.reshape(-1, 4).T)  # (4, cells)
        self._samples_t = np.ascontiguousarray(self.samples.T)  # (3, n)
        self._ny = values.shape[1] - 1
        self._x0 = field.x0 - (pad + 1) * s
        self._y0 = field.y0 - (pad + 1) * s
        self._inv = 1.0 / s
        self._scale = np.array([self._inv, self._inv, 1.0])

    def deepest(self, tip: tuple[float, float, float], rotation: np.ndarray) -> FlankResult | None:
        """``None`` when no sample can lie over the hull's footprint (a scalar test first)."""
        if not len(self.samples):
            return None
        u = self.underside
        (cx, cy), (hx, hy) = u.centre, u.half
        reach = self.reach
        if abs(tip[0] - cx) > hx + reach or abs(tip[1] - cy) > hy + reach:
            return None
        inv = self._inv
        # columns R^T s (earth offsets in the body frame), x and y in cell units
        body = (rotation * self._scale).T @ self._samples_t
        fx = body[0] + (tip[0] - self._x0) * inv
        fy = body[1] + (tip[1] - self._y0) * inv
        i = fx.astype(np.intp)  # >= 0: the padding holds every sample
        j = fy.astype(np.intp)
        fx -= i
        fy -= j
        i *= self._ny
        i += j
        a, b, c, d = np.take(self._cells, i, axis=1)
        d *= fy
        d += b
        d *= fx
        c *= fy
        d += c
        d += a
        d -= body[2]
        overlap = d
        k = int(np.argmax(overlap))
        best = float(overlap[k]) - tip[2]
        s = self.samples[k] @ rotation
        point = (float(s[0]) + tip[0], float(s[1]) + tip[1], float(s[2]) + tip[2])
        if best < 0.5 * _NO_HULL:
            return FlankResult(-math.inf, point)
        return FlankResult(best, (point[0], point[1], point[2] + best))


def combine_flank(tip: ContactResult, flank: FlankResult | None) -> ContactResult:
    """The contact of the whole rock: the tip's exact result unless a surface sample overlaps
    the hull more deeply (then that sample's overlap and underside point); out of contact the
    clearance is the least of the tip's and the samples' vertical gaps."""
    if flank is None:
        return tip
    if flank.overlap > 0.0 and flank.overlap > tip.penetration + FLANK_TIE_TOLERANCE:
        return ContactResult(flank.overlap, 0.0, flank.point, True, -1)
    if not tip.in_contact and -flank.overlap < tip.clearance - FLANK_TIE_TOLERANCE:
        return ContactResult(0.0, max(-flank.overlap, 0.0), flank.point, False, -1)
    return tip
