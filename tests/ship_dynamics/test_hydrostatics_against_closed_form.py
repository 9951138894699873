"""Hydrostatics of a hull mesh against closed forms: box barge, twin boxes, Wigley hull.

Box barge L x B x T (exact for the polyhedron, so to 1e-10 relative): V = LBT, KB = T/2,
BM_T = B^2/(12T), BM_L = L^2/(12T), A_wl = LB, Cwp = 1.

Wigley hull y = (B/2)(1 - (2x/L)^2)(1 - (z/T)^2), with xi = 2x/L, zeta = z/T:
    V    = B (L/2) int (1 - xi^2) dxi * T int_0^1 (1 - zeta^2) dzeta = B (2L/3)(2T/3) = 4/9 LBT
    A_wl = B (L/2) int_-1^1 (1 - xi^2) dxi = 2/3 LB
    I_T  = int (2/3) y_wl^3 dx = (2/3)(B/2)^3 (L/2) int_-1^1 (1 - xi^2)^3 dxi
         = (2/3)(B^3/8)(L/2)(32/35) = 4 B^3 L / 105,   BM_T = I_T / V = 3 B^2 / (35 T)
    I_L  = int x^2 2 y_wl dx = B (L/2)^3 int_-1^1 xi^2 (1 - xi^2) dxi = B (L^3/8)(4/15)
         = B L^3 / 30,                                  BM_L = 3 L^2 / (40 T)
    z_B  = T int_0^1 zeta (1 - zeta^2) dzeta / (2/3) = (T/4)/(2/3) = 3T/8,  KB = 5T/8
The mesh has its vertices on the surface, so it converges with the square of the panel size.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.hull_mesh import HullMesh, generate_hull
from groundsim.fmus.ship_dynamics.hydrostatics import (
    HullHydrostatics,
    clip_below_waterplane,
    hydrostatics,
)
from support.box_hull import BOX_B, BOX_L, BOX_T, box_mesh
from support.wigley_hull import wigley_closed_form, wigley_mesh

EXACT = 1e-10  # relative: a plane cut of a polyhedron is integrated exactly


@pytest.fixture(scope="module")
def box() -> HullMesh:
    return box_mesh()


@pytest.mark.parametrize("heave", [0.0, -1.3, 0.7])
def test_box_barge_matches_closed_form(box, heave):
    draught = BOX_T + heave  # heave down-positive: the box sinks deeper
    z_g = 1.0
    p = hydrostatics(box.vertices, box.triangles, (heave, 0.0, 0.0), z_g=z_g, rho=1000.0)
    expected = {
        "volume": BOX_L * BOX_B * draught,
        "kb": draught / 2.0,
        "bm_t": BOX_B**2 / (12.0 * draught),
        "bm_l": BOX_L**2 / (12.0 * draught),
        "waterplane_area": BOX_L * BOX_B,
        "waterplane_coefficient": 1.0,
        "i_t": BOX_L * BOX_B**3 / 12.0,
        "i_l": BOX_B * BOX_L**3 / 12.0,
        "length_wl": BOX_L,
        "breadth_wl": BOX_B,
        "kg": BOX_T - z_g,
        "displacement": 1000.0 * BOX_L * BOX_B * draught,
    }
    for name, value in expected.items():
        assert getattr(p, name) == pytest.approx(value, rel=EXACT), name
    # body z of B: halfway between the keel (z = T) and the waterline (z = -heave)
    assert p.z_b == pytest.approx(BOX_T - draught / 2.0, rel=EXACT)
    for name in ("x_b", "y_b", "x_f", "y_f"):
        assert abs(getattr(p, name)) < EXACT * BOX_L, name
    # GM = KB + BM - KG, each from the closed form
    gm_t = draught / 2.0 + BOX_B**2 / (12.0 * draught) - (BOX_T - z_g)
    gm_l = draught / 2.0 + BOX_L**2 / (12.0 * draught) - (BOX_T - z_g)
    assert p.gm_t == pytest.approx(gm_t, rel=EXACT)
    assert p.gm_l == pytest.approx(gm_l, rel=EXACT)


def test_twin_boxes_waterplane_of_two_loops(box):
    """Two separate waterline loops: areas add, I_T by the parallel-axis theorem."""
    gap = 20.0  # centreline distance of the two hulls
    half = 0.5 * gap
    vertices = np.concatenate((box.vertices + (0.0, -half, 0.0), box.vertices + (0.0, half, 0.0)))
    triangles = np.concatenate((box.triangles, box.triangles + len(box.vertices)))
    p = hydrostatics(vertices, triangles)
    area = BOX_L * BOX_B
    assert p.waterplane_area == pytest.approx(2.0 * area, rel=EXACT)
    assert p.volume == pytest.approx(2.0 * area * BOX_T, rel=EXACT)
    i_t = 2.0 * (BOX_L * BOX_B**3 / 12.0 + area * half**2)
    assert p.i_t == pytest.approx(i_t, rel=EXACT)
    assert p.i_l == pytest.approx(2.0 * BOX_B * BOX_L**3 / 12.0, rel=EXACT)
    assert p.breadth_wl == pytest.approx(gap + BOX_B, rel=EXACT)
    # Cwp refers to the extents of the waterline, so the gap between the hulls counts
    assert p.waterplane_coefficient == pytest.approx(2.0 * BOX_B / (gap + BOX_B), rel=EXACT)


WIGLEY = dict(length=100.0, breadth=10.0, draught=6.25)


def _wigley_errors(n_x: int, n_z: int) -> dict[str, float]:
    mesh = wigley_mesh(WIGLEY["length"], WIGLEY["breadth"], WIGLEY["draught"], 3.0, n_x, n_z)
    p = hydrostatics(mesh.vertices, mesh.triangles)
    reference = wigley_closed_form(**WIGLEY)
    return {name: getattr(p, name) / value - 1.0 for name, value in reference.items()}


def test_wigley_hull_converges_to_closed_form_with_h_squared():
    mesh = wigley_mesh(n_x=40, n_z=10)
    tm = trimesh.Trimesh(mesh.vertices, mesh.triangles, process=False)
    assert tm.is_watertight and tm.is_winding_consistent and mesh.volume > 0.0
    coarse, fine = _wigley_errors(40, 10), _wigley_errors(80, 20)
    for name in coarse:
        # chords of smooth curves: the error of the fine mesh is below 1e-3 ...
        assert abs(fine[name]) < 1e-3, (name, fine[name])
        # ... and a quarter of the coarse one (second order; 3.5 to 4.5 allows the h^4 terms)
        ratio = coarse[name] / fine[name]
        assert 3.5 < ratio < 4.5, (name, coarse[name], fine[name])
        # Richardson extrapolation removes the h^2 term: the limit is the closed form
        assert abs((4.0 * fine[name] - coarse[name]) / 3.0) < 2e-6, name


def _surface_flux_waterplane(vertices, triangles, pose):
    """Waterplane integrals by a second route: for f(X, Y), the closed surface integral of
    f n_Z vanishes (div (0, 0, f) = 0), so the wetted surface carries -(cap) = +int_WP f dA.
    Exact on triangles with the edge-midpoint rule (exact for quadratics)."""
    wet = clip_below_waterplane(vertices, triangles, pose).triangles
    p0, p1, p2 = wet[:, 0], wet[:, 1], wet[:, 2]
    s_z = 0.5 * np.cross(p1 - p0, p2 - p0)[:, 2]
    mids = (0.5 * (p0 + p1), 0.5 * (p1 + p2), 0.5 * (p2 + p0))

    def integral(f):
        return float(np.sum(s_z * sum(f(m[:, 0], m[:, 1]) for m in mids) / 3.0))

    area = integral(lambda x, y: np.ones_like(x))
    x_f = integral(lambda x, y: x) / area
    y_f = integral(lambda x, y: y) / area
    i_l = integral(lambda x, y: (x - x_f) ** 2)
    i_t = integral(lambda x, y: (y - y_f) ** 2)
    return area, x_f, y_f, i_l, i_t


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (0.8, 0.15, -0.02), (-1.5, -0.3, 0.04)])
def test_waterplane_shoelace_matches_surface_flux(pose):
    """The Green's-theorem waterplane (segments) against the divergence theorem on the
    wetted panels, on a generated hull heeled and trimmed: to 1e-9 relative."""
    hull = generate_hull(resolution=6.0)
    p = hydrostatics(hull.vertices, hull.triangles, pose)
    area, x_f, y_f, i_l, i_t = _surface_flux_waterplane(hull.vertices, hull.triangles, pose)
    assert p.waterplane_area == pytest.approx(area, rel=1e-9)
    assert p.x_f == pytest.approx(x_f, abs=1e-9 * 174.0)
    assert p.y_f == pytest.approx(y_f, abs=1e-9 * 32.2)
    assert p.i_l == pytest.approx(i_l, rel=1e-9)
    assert p.i_t == pytest.approx(i_t, rel=1e-9)
    wet = clip_below_waterplane(hull.vertices, hull.triangles, pose)
    assert wet.triangles[:, :, 2].min() >= 0.0  # nothing above the surface


def test_prepared_hull_matches_module_function():
    """The precomputed-table path (wet panels by one matrix product) against direct clipping."""
    hull = generate_hull(resolution=6.0)
    prepared = HullHydrostatics(hull.vertices, hull.triangles)
    for pose in [(0.0, 0.0, 0.0), (0.5, 0.2, 0.03), (-2.0, -0.4, -0.05)]:
        direct = hydrostatics(hull.vertices, hull.triangles, pose, z_g=-2.0)
        table = prepared.properties(pose, z_g=-2.0)
        for name in ("volume", "kb", "bm_t", "bm_l", "gm_t", "gm_l", "waterplane_area"):
            assert getattr(table, name) == pytest.approx(getattr(direct, name), rel=1e-12)
        assert np.allclose(table.centre_of_buoyancy, direct.centre_of_buoyancy, rtol=0, atol=1e-10)


def test_generated_reference_ship_displaces_cb_lbt():
    """The reference ship of examples/rock_grounding.toml meshed at 2 m: V = Cb L B T within
    the 0.3 % that docs/theory.md §4.1 states for this resolution."""
    length, breadth, draught, cb, z_g = 174.0, 32.2, 11.0, 0.80, -2.0
    hull = generate_hull(length, breadth, draught, cb, resolution=2.0)
    p = hydrostatics(hull.vertices, hull.triangles, z_g=z_g)
    target = cb * length * breadth * draught
    info = (
        f"V = {p.volume:.1f} m3 (Cb L B T = {target:.1f}), GM_T = {p.gm_t:.3f} m, "
        f"GM_L = {p.gm_l:.1f} m, LCF x_f = {p.x_f:.3f} m, LCB x_B = {p.x_b:.3f} m, "
        f"KB = {p.kb:.3f} m, Cwp(Lpp B) = {p.waterplane_area / (length * breadth):.4f}, "
        f"displacement {p.displacement:.4g} kg (typed-in defaults: GM_T 2.5, GM_L 180, "
        "Cwp 0.88, x_f 0, mass 5.05e7)"
    )
    assert p.volume == pytest.approx(target, rel=3e-3), info
    # the lines are symmetric, the split of the non-planar quads into triangles is not: the
    # mesh's own centre of volume is off the centreline by 0.3 mm (trimesh), B by ~1 mm
    assert abs(p.y_b) < 1e-4 * breadth and abs(p.y_f) < 1e-4 * breadth, info


def test_open_mesh_is_refused_by_name(box):
    with pytest.raises(ValueError, match="not closed: 3 edge"):
        # one panel removed: its three neighbours each keep an edge without a twin
        hydrostatics(box.vertices, box.triangles[:-1])
    with pytest.raises(ValueError, match="not closed"):
        hydrostatics(box.vertices, np.concatenate((box.triangles[:-1], box.triangles[-1:, ::-1])))


def test_inward_mesh_and_dry_pose_are_refused(box):
    with pytest.raises(ValueError, match="enclosed volume = -3840"):
        hydrostatics(box.vertices, box.triangles[:, ::-1])
    with pytest.raises(ValueError, match=r"displaced volume = 0\.0 m3 at heave = -6\.0 m"):
        hydrostatics(box.vertices, box.triangles, (-(BOX_T + 1.0), 0.0, 0.0))
