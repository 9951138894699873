"""Taimuri's sub-block search against a brute-force test of every panel (exact agreement),
plus the cases a search can get wrong: rock outside the grid, contact on the bilge."""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.seabed.contact_search import (
    CLEARANCE_NO_HULL,
    ContactGrid,
    brute_force_contact,
    brute_force_ray,
)
from groundsim.fmus.seabed.model import SeabedModel
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

angle = st.floats(-0.25, 0.25, allow_nan=False)
pose_strategy = st.tuples(angle, angle, st.floats(-math.pi, math.pi, allow_nan=False))
tip_strategy = st.tuples(
    st.floats(-100.0, 100.0, allow_nan=False),
    st.floats(-20.0, 20.0, allow_nan=False),
    st.floats(-8.0, 16.0, allow_nan=False),
)


@pytest.fixture(scope="module")
def grids(tanker_v_bow, tanker_bulbous):
    return {
        "v_bow": (tanker_v_bow, ContactGrid(tanker_v_bow)),
        "bulbous": (tanker_bulbous, ContactGrid(tanker_bulbous)),
        "coarse blocks": (tanker_v_bow, ContactGrid(tanker_v_bow, 11.0)),
        "fine blocks": (tanker_bulbous, ContactGrid(tanker_bulbous, 1.3)),
    }


@settings(max_examples=150, deadline=None)
@given(
    which=st.sampled_from(["v_bow", "bulbous", "coarse blocks", "fine blocks"]),
    angles=pose_strategy,
    tip=tip_strategy,
)
def test_sub_block_search_equals_brute_force(grids, which, angles, tip):
    mesh, grid = grids[which]
    roll, pitch, yaw = angles
    rot = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()
    down = tuple(float(c) for c in rot.T @ np.array([0.0, 0.0, 1.0]))
    assert grid.query(tip, down) == brute_force_contact(mesh, tip, down)


@settings(max_examples=100, deadline=None)
@given(angles=pose_strategy, tip=tip_strategy, up=st.booleans())
def test_single_ray_equals_brute_force(grids, angles, tip, up):
    mesh, grid = grids["fine blocks"]
    rot = Rotation.from_euler("ZYX", [angles[2], angles[1], angles[0]]).as_matrix()
    d = rot.T @ np.array([0.0, 0.0, -1.0 if up else 1.0])
    assert grid.cast(*tip, *d) == brute_force_ray(mesh, np.array(tip), d)


def test_rock_outside_the_grid_gives_no_contact(tanker_v_bow):
    model = SeabedModel.from_mesh(tanker_v_bow, rock_north=0.0, rock_east=40.0, rock_depth=9.5)
    tip_body = (0.0, 40.0, 9.5)
    assert not model.grid.contains(tip_body)
    out = model.evaluate(np.zeros(6), np.zeros(6))
    assert not out.in_contact and out.penetration == 0.0
    assert out.clearance == CLEARANCE_NO_HULL
    # the rock ahead of the bow at the reference start (20 m ahead of the FP) is outside too
    model = SeabedModel.from_mesh(tanker_v_bow)
    assert not model.grid.contains((107.0, 5.0, 9.5))
    assert not model.evaluate(np.zeros(6), np.zeros(6)).in_contact


B, T, R_BILGE = 32.2, 11.0, 2.0


@pytest.fixture(scope="module")
def fine_hull():
    mesh = generate_hull(breadth=B, draught=T, bilge_radius=R_BILGE, resolution=0.6)
    return mesh, ContactGrid(mesh)


@pytest.mark.parametrize("alpha_deg", [20.0, 45.0, 70.0])
def test_contact_on_the_bilge_found(fine_hull, alpha_deg):
    # amidships the section is a rectangle with bilge circles of radius r centred at
    # (B/2 - r, T - r); a tip 0.3 m inside the hull above the arc point at angle alpha from
    # the vertical must hit a bilge panel (normal with both y and z parts) 0.3 m below it
    mesh, grid = fine_hull
    r = R_BILGE
    a = math.radians(alpha_deg)
    y = B / 2 - r + r * math.sin(a)
    z_arc = T - r + r * math.cos(a)
    res = grid.query((0.3, y, z_arc - 0.3), (0.0, 0.0, 1.0))
    assert res.in_contact
    n = mesh.normals[res.panel]
    assert n[1] > 0.2 and n[2] > 0.2  # outward-down-starboard: a bilge panel
    # facets are chords of the arc (vertices on the circle, spaced <= 1.2 x resolution):
    # the vertical gap to the arc is at most the sagitta r (1 - cos(d_theta / 2)) / cos(alpha)
    d_theta = 1.2 * 0.6 / r
    bound = r * (1.0 - math.cos(0.5 * d_theta)) / math.cos(a)
    assert 0.3 - bound <= res.penetration <= 0.3 + 1e-12
