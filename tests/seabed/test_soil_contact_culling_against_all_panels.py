"""The soft bed's two-level bounding-box cull against the brute-force answer: at poses all
over a grounding (pitched, heeled, yawed, on both slopes and across the break line), the
buried panels and their depths equal those of a test on every panel of the hull, and the
clearance out of contact equals the smallest gap of every hull vertex; the cached contact of
the last pose is never returned for another pose."""

from __future__ import annotations

import numpy as np
import pytest
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.seabed.soft_soil import SoftSeabed

PARAMS = {
    "seabed_toe_north": 0.0,
    "seabed_toe_depth": 5.0,
    "seabed_break_depth": 2.0,
    "seabed_slope_lower": 1.0 / 4.0,
    "seabed_slope_upper": 1.0 / 12.0,
    "seabed_upslope_azimuth": 0.3,
}


@pytest.fixture(scope="module")
def hull():
    return generate_hull(29.55, 6.6, 2.67, 0.56, 3.6, 1.0, "v_bow", "transom", resolution=0.15)


@pytest.fixture(scope="module")
def soil(hull):
    return SoftSeabed(PARAMS, hull)


def brute_force_depths(soil: SoftSeabed, r: np.ndarray, position: np.ndarray) -> np.ndarray:
    """The soil model's panel depth for every panel (internal order): its deepest corner
    below the bed level under its centroid (docs/theory.md §5.2)."""
    centroid = soil.centroids @ r.T + position
    bed_level = soil.bed.depth(centroid[:, 0], centroid[:, 1])
    corner_dz = soil.offsets.reshape(-1, 3, 3) @ r[2]
    return centroid[:, 2] - bed_level + corner_dz.max(axis=1)


def poses():
    rng = np.random.default_rng(7)
    for _ in range(60):
        roll, pitch, yaw = rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1), rng.uniform(-1, 1)
        # bow over the lower slope, the break line or the upper slope, keel near the bed
        north, east = rng.uniform(-5.0, 45.0), rng.uniform(-6.0, 6.0)
        yield rotation_body_to_earth(roll, pitch, yaw), np.array((north, east, rng.uniform(-1, 3)))


def test_buried_panels_equal_those_of_a_test_on_every_panel(soil):
    n_contact = 0
    for r, position in poses():
        geo = soil._contact(r, position)
        deepest = brute_force_depths(soil, r, position)
        # the tolerance is the rounding of two ways of summing the same terms
        expected = np.flatnonzero(deepest > 1e-9)
        if geo is None:
            assert np.all(deepest <= 1e-9)
            continue
        n_contact += 1
        got = geo["idx"]
        assert set(expected) <= set(got)
        extra = np.setdiff1d(got, expected)
        assert np.all(deepest[extra] > -1e-9)  # only panels touching the bed to rounding
        np.testing.assert_allclose(geo["h_low"], deepest[got], rtol=0.0, atol=1e-9)
    assert n_contact >= 20  # the poses do test contact, not only clearance


def test_the_cached_contact_is_only_returned_for_the_same_pose(soil):
    r = rotation_body_to_earth(0.0, 0.02, 0.3)
    a, b = np.array((30.0, 0.0, 1.0)), np.array((31.0, 0.0, 1.0))
    first = soil._contact(r, a)
    other = soil._contact(r, b)
    assert other is not first
    np.testing.assert_array_equal(soil._contact(r, a)["idx"], first["idx"])
    moved = r.copy()
    moved[0, 0] += 1e-12  # any change of the pose is a new pose
    assert soil._contact(moved, a) is not soil._contact(r, a)


def brute_force_clearance(soil: SoftSeabed, hull, r: np.ndarray, position: np.ndarray) -> float:
    """Smallest vertical gap between the bed and every vertex of the hull, clipped at 0."""
    earth = hull.vertices @ r.T + position
    gap = soil.bed.depth(earth[:, 0], earth[:, 1]) - earth[:, 2]
    return max(float(gap.min()), 0.0)


def test_clearance_equals_the_smallest_gap_of_every_vertex(soil, hull):
    """The branch-and-bound clearance against all vertices, at poses out of contact from
    touching to 20 m above the bed, and at poses in contact (0)."""
    n_clear = 0
    for r, position in poses():
        for lift in (0.0, 0.5, 3.0, 20.0):
            lifted = position - np.array((0.0, 0.0, lift))
            expected = brute_force_clearance(soil, hull, r, lifted)
            got = soil.clearance(r, lifted, 1000.0)
            assert got == pytest.approx(expected, abs=1e-9)
            n_clear += expected > 0.0
    assert n_clear >= 60  # most poses of poses() touch the bed; the lifted ones do not
    r = rotation_body_to_earth(0.0, 0.0, 0.0)
    assert soil.clearance(r, np.array((0.0, 0.0, -2000.0)), 1000.0) == 1000.0  # the cap
