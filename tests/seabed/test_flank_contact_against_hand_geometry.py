"""Whole-surface rock contact (docs/theory.md §4.4) against hand geometry.

1. A prism hull whose section is a rectangle with circular bilges (radius r, centre
   (b - r, T - r) in the body frame, z down), met by a rounded cone whose tip lies outboard
   of the side and above the keel. The vertical overlap z_u(y) - z_rock(y) is largest in the
   rock's own section x = x_tip, where d/dy = 0 gives the bilge point whose slope equals the
   flank's: y* = b - r + r cos(phi), z_u* = T - r + r sin(phi); the penetration is
   z_u* - (z_tip + h(y_tip - y*)) with h the cone's height at that radius (on its straight
   flank). The sampled search is a lower bound within the bound of §4.4: the lattice passes
   through the tip, so the nearest sample lies within g/2 of y*, and the overlap there is
   short of the maximum by at most kappa (g/2)^2 / 2, kappa = 1/(r sin^3 phi) the bilge's
   curvature in z(y) at y*; the bilinear underside adds at most kappa g^2 / 8 and the 64
   facets of each bilge arc r (1 - cos(pi/256)).
2. The generated reference hull: a tip 0.9 m outboard of the side, 3 m above the keel, is
   missed by the tip's vertical and found, on the bilge or the side shell, by the surface
   search, whatever the bilge radius.
3. Where the tip is the deepest point (under a flat bottom, heel and trim up to 0.05 rad)
   the surface search returns the tip's exact result unchanged, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import HullMesh
from groundsim.fmus.common.rock_geometry import RockProfile
from groundsim.fmus.seabed.model import SeabedModel
from support.box_hull import BOX_B, BOX_L, BOX_T, box_mesh

L, B, T, D = 60.0, 20.0, 8.0, 14.0


def bilge_prism(r: float, segments: int = 64) -> HullMesh:
    """Prism x in [-L/2, L/2] of the section: flat bottom z = T, sides y = +-B/2, deck
    z = T - D, bilge circles of radius r (``segments`` facets each)."""
    b = 0.5 * B
    angles = np.linspace(0.0, 0.5 * math.pi, segments + 1)
    # starboard bilge from the bottom (angle 0: y = b - r, z = T) to the side (y = b)
    stbd = np.column_stack((b - r + r * np.sin(angles), T - r + r * np.cos(angles)))
    port = stbd[::-1] * (-1.0, 1.0)
    section = np.vstack((port, stbd, [(b, T - D)], [(-b, T - D)]))
    n = len(section)
    rings = [np.column_stack((np.full(n, x), section)) for x in (-0.5 * L, 0.5 * L)]
    vertices = np.vstack((*rings, [(-0.5 * L, 0.0, T - 0.5 * D)], [(0.5 * L, 0.0, T - 0.5 * D)]))
    tris = []
    for k in range(n):
        k1 = (k + 1) % n
        tris += [(k, k1, n + k), (k1, n + k1, n + k)]
        tris += [(2 * n, k1, k), (2 * n + 1, n + k, n + k1)]
    mesh = HullMesh(vertices, np.array(tris))
    return mesh if mesh.volume > 0.0 else mesh.flipped()


@pytest.mark.parametrize(
    "r, phi_deg, tip_radius, outboard, above_keel",
    [(2.0, 45.0, 1.0, 0.9, 3.0), (3.0, 45.0, 0.5, 0.5, 2.5), (2.0, 60.0, 0.0, 0.3, 2.5)],
)
def test_cone_flank_on_bilge_circle(r, phi_deg, tip_radius, outboard, above_keel):
    phi = math.radians(phi_deg)
    g = 0.1
    b = 0.5 * B
    tip_y, tip_z = b + outboard, T - above_keel
    model = SeabedModel.from_mesh(
        bilge_prism(r),
        rock_north=0.0,
        rock_east=tip_y,
        rock_depth=tip_z,
        rock_tip_radius=tip_radius,
        rock_semi_apex_angle=phi,
        rock_contact_search="surface",
        contact_surface_spacing=g,
    )
    y_star = b - r + r * math.cos(phi)
    z_star = T - r + r * math.sin(phi)
    profile = RockProfile(tip_radius, phi)
    d_star = tip_y - y_star
    assert d_star > profile.cap_radius  # the contact is on the straight flank
    expected = z_star - (tip_z + profile.height_at_radius(d_star))
    assert expected > 0.2  # a real overlap, not a graze
    kappa = 1.0 / (r * math.sin(phi) ** 3)
    bound = 0.5 * kappa * (0.5 * g) ** 2 + kappa * g * g / 8.0 + r * (1 - math.cos(math.pi / 256))
    out = model.evaluate(np.zeros(6), np.zeros(6))
    assert out.in_contact
    assert expected - bound <= out.penetration <= expected + 1e-9
    # the contact point: a sample whose overlap is within the bound of the maximum lies
    # within sqrt(2 bound / kappa) of y*, and the bilge there has slope cot(phi)
    dy = math.sqrt(2.0 * bound / kappa) + 1e-9
    assert out.contact_point[0] == pytest.approx(0.0, abs=1e-12)
    assert abs(out.contact_point[1] - y_star) <= dy
    assert abs(out.contact_point[2] - z_star) <= dy / math.tan(phi) + bound
    # the tip's vertical alone meets nothing: the hull is not under the tip
    tip_only = SeabedModel.from_mesh(
        bilge_prism(r),
        rock_north=0.0,
        rock_east=tip_y,
        rock_depth=tip_z,
        rock_tip_radius=tip_radius,
        rock_semi_apex_angle=phi,
        rock_contact_search="tip",
    )
    assert tip_only.evaluate(np.zeros(6), np.zeros(6)).penetration == 0.0


@pytest.mark.parametrize("bilge_radius", [0.5, 2.0, 4.0, 5.0])
def test_reference_hull_flank_outboard_of_side_is_found(bilge_radius):
    """Tip 0.9 m outboard of the side shell amidships, 3 m above the keel (B = 32.2 m,
    T = 11 m; R = 1 m, 45 degrees): nothing on the tip's vertical. The flank is the line
    y + z = b + T - c, c = 3 - 0.9 - R (1 - sin phi) + R cos(phi) / tan(phi) = 2.514 m (the
    straight flank's trace in the rock's section); it crosses the side shell above the bilge if
    r < c and cuts the bilge circle (centre on y + z = b + T - 2 r) if (2 r - c)/sqrt(2) < r:
    contact for r < c / (2 - sqrt(2)) = 4.29 m, none beyond."""
    R, phi = 1.0, math.pi / 4.0
    c = 3.0 - 0.9 - R * (1.0 - math.sin(phi)) + R * math.cos(phi) / math.tan(phi)
    touches = bilge_radius < c / (2.0 - math.sqrt(2.0))
    params = dict(
        rock_north=0.0, rock_east=16.1 + 0.9, rock_depth=11.0 - 3.0, bilge_radius=bilge_radius
    )
    eta, nu = np.zeros(6), np.array([5.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    tip = SeabedModel(dict(params, rock_contact_search="tip")).evaluate(eta, nu)
    assert not tip.in_contact and tip.penetration == 0.0
    out = SeabedModel(dict(params, rock_contact_search="surface")).evaluate(eta, nu)
    assert out.in_contact == touches
    if not touches:
        assert out.penetration == 0.0 and 0.0 < out.clearance < tip.clearance
        return
    assert out.penetration > 0.0
    x, y, z = out.contact_point
    assert abs(x) < 1.0  # in the rock's section
    assert 16.1 - bilge_radius - 0.5 <= y <= 16.1  # on the bilge or the side shell, inboard
    assert 11.0 - 3.0 < z <= 11.0  # below the tip, not below the keel
    # the contact velocity is the hull point's: v + omega x r with omega = 0
    assert out.contact_velocity.tolist() == [5.0, 0.0, 0.0]


def test_tip_result_unchanged_where_the_tip_is_deepest():
    """Flat bottom, tip under it clear of the edges, random heave, heel, trim and heading:
    the surface search returns exactly the tip search's outputs (contact or clearance)."""
    rng = np.random.default_rng(3)
    mesh = box_mesh()
    for _ in range(60):
        yaw = rng.uniform(-math.pi, math.pi)
        roll, pitch = rng.uniform(-0.05, 0.05, 2)
        down = rng.uniform(-1.0, 1.0)
        # the tip in the body frame: under the flat bottom, clear of its edges, from 1 m
        # inside the hull to 1 m below it; then placed in the earth frame
        tip_body = (
            rng.uniform(-0.3, 0.3) * BOX_L,
            rng.uniform(-0.2, 0.2) * BOX_B,
            BOX_T + rng.uniform(-1.0, 1.0),
        )
        eta = np.array([0.0, 0.0, down, roll, pitch, yaw])
        north, east, depth = rotation_body_to_earth(roll, pitch, yaw) @ tip_body + (0, 0, down)
        common = dict(rock_north=north, rock_east=east, rock_depth=depth)
        nu = rng.normal(size=6)
        a = SeabedModel.from_mesh(mesh, **common).evaluate(eta, nu)
        b = SeabedModel.from_mesh(mesh, rock_contact_search="surface", **common).evaluate(eta, nu)
        assert a.clearance < 1000.0  # the tip's vertical meets the bottom
        assert (a.penetration, a.clearance, a.in_contact) == (
            b.penetration,
            b.clearance,
            b.in_contact,
        )
        assert a.contact_point.tolist() == b.contact_point.tolist()
        assert a.contact_velocity.tolist() == b.contact_velocity.tolist()
