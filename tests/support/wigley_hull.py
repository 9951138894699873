"""A Wigley hull as a closed panel mesh: the smooth analytic reference of the hydrostatics tests.

Below the waterline the half-breadth is y = (B/2) (1 - (2x/L)^2) (1 - (z/T)^2), z in [0, T]
(body frame, z down); above it the sides are vertical (the waterline half-breadth) up to a
flat deck at z = -freeboard. The vertices lie on the exact surface on a uniform (x, z) grid,
so the polyhedron converges to the analytic hull with the square of the panel size.

Port and starboard share the vertices on the centre plane (keel, stem and stern lines),
which closes the mesh; each quad is split along the diagonal that runs toward amidships, so
that the corner panels at the forefoot and the heel (three vertices on the centre plane)
never become flat triangles in the centre plane.
"""

from __future__ import annotations

import numpy as np
from groundsim.fmus.common.hull_mesh import HullMesh


def wigley_half_breadth(
    x: np.ndarray, z: np.ndarray, length: float, breadth: float, draught: float
):
    """Half-breadth y(x, z) of the Wigley hull, wall-sided above the waterline (z < 0)."""
    zeta = np.clip(z / draught, 0.0, 1.0)
    return 0.5 * breadth * (1.0 - (2.0 * x / length) ** 2) * (1.0 - zeta**2)


def wigley_mesh(
    length: float = 100.0,
    breadth: float = 10.0,
    draught: float = 6.25,
    freeboard: float = 3.0,
    n_x: int = 40,
    n_z: int = 10,
) -> HullMesh:
    """Closed Wigley hull mesh with ``n_x`` panels along the length and ``n_z`` down the draught
    on each side (plus one row of vertical side and the deck)."""
    xs = np.linspace(-0.5 * length, 0.5 * length, n_x + 1)
    # row 0: deck edge; rows 1 .. n_z + 1: waterline (z = 0) down to the keel (z = T)
    zs = np.concatenate(([-freeboard], np.linspace(0.0, draught, n_z + 1)))
    n_r = len(zs)
    gx, gz = np.meshgrid(xs, zs, indexing="ij")  # (n_x + 1, n_r)
    gy = wigley_half_breadth(gx, gz, length, breadth, draught)
    on_plane = np.zeros_like(gy, dtype=bool)
    on_plane[0, :] = on_plane[-1, :] = True  # stern and stem
    on_plane[:, -1] = True  # keel
    gy[on_plane] = 0.0
    # starboard vertices for all grid points, then port vertices for the off-plane ones only
    starboard = np.arange(gx.size).reshape(gx.shape)
    port = starboard.copy()
    off = ~on_plane
    port[off] = gx.size + np.arange(int(off.sum()))
    vertices = np.concatenate(
        (
            np.stack((gx.ravel(), gy.ravel(), gz.ravel()), axis=1),
            np.stack((gx[off], -gy[off], gz[off]), axis=1),
        )
    )
    triangles = []
    for i in range(n_x):
        for r in range(n_r - 1):
            a, b = (i, r), (i + 1, r)
            c, d = (i, r + 1), (i + 1, r + 1)
            # outward (+y) winding on starboard: the z direction first, then x
            if i >= n_x // 2:  # fore body: diagonal from (i, r) to (i + 1, r + 1)
                quads = ((a, c, d), (a, d, b))
            else:  # aft body: diagonal from (i + 1, r) to (i, r + 1)
                quads = ((a, c, b), (b, c, d))
            for tri in quads:
                s = [starboard[p] for p in tri]
                q = [port[p] for p in tri]
                triangles.append(s)
                triangles.append(q[::-1])  # the mirror image has the opposite winding
    # deck (z = -freeboard, outward normal -z): strip between the starboard and port edges
    for i in range(n_x):
        s0, s1 = starboard[i, 0], starboard[i + 1, 0]
        p0, p1 = port[i, 0], port[i + 1, 0]
        for tri in ((s0, s1, p0), (s1, p1, p0)):
            if len(set(tri)) == 3:  # at the ends the two edges meet in one vertex
                triangles.append(list(tri))
    return HullMesh(vertices, np.array(triangles), name="wigley")


def wigley_closed_form(length: float, breadth: float, draught: float) -> dict[str, float]:
    """Exact hydrostatics of the Wigley hull upright at z = 0 (derived in the test module)."""
    volume = 4.0 / 9.0 * length * breadth * draught
    i_t = 4.0 * breadth**3 * length / 105.0
    i_l = breadth * length**3 / 30.0
    return {
        "volume": volume,
        "waterplane_area": 2.0 / 3.0 * length * breadth,
        "kb": 5.0 / 8.0 * draught,
        "i_t": i_t,
        "i_l": i_l,
        "bm_t": i_t / volume,
        "bm_l": i_l / volume,
        "waterplane_coefficient": 2.0 / 3.0,
    }
