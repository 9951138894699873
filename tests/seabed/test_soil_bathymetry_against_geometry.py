"""Bilinear slope against hand geometry: depths at chosen points, continuity at the kinks, the
normal against the gradient of the surface by finite differences, and parameter errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.common.variables import ParameterError
from groundsim.fmus.seabed.bathymetry import BilinearSlope
from groundsim.fmus.seabed.soft_soil import SoftSeabed
from hypothesis import assume, given, settings
from hypothesis import strategies as st

# toe line through (100, 50), bed rising towards the north-east (azimuth 45 deg), 20 m at the
# toe, 1:10 up to 5 m depth (150 m upslope), then 1:50
PARAMS = {
    "seabed_toe_north": 100.0,
    "seabed_toe_east": 50.0,
    "seabed_upslope_azimuth": math.radians(45.0),
    "seabed_toe_depth": 20.0,
    "seabed_break_depth": 5.0,
    "seabed_slope_lower": 0.1,
    "seabed_slope_upper": 0.02,
}
BED = BilinearSlope(PARAMS)
C = math.sqrt(0.5)


def at(s: float, lateral: float = 0.0) -> tuple[float, float]:
    """(north, east) at upslope distance s and a distance along the toe line."""
    return 100.0 + s * C - lateral * C, 50.0 + s * C + lateral * C


@pytest.mark.parametrize(
    ("s", "depth"),
    [(-30.0, 20.0), (0.0, 20.0), (50.0, 15.0), (150.0, 5.0), (200.0, 4.0), (450.0, -1.0)],
)
def test_depth_at_hand_computed_points(s, depth):
    for lateral in (0.0, 37.0, -120.0):
        assert float(BED.depth(*at(s, lateral))) == pytest.approx(depth, abs=1e-9)


def test_vectorised_depth_equals_scalar_calls():
    s = np.linspace(-50.0, 500.0, 23)
    north, east = at(s, 3.0)
    assert np.allclose(
        BED.depth(north, east), [float(BED.depth(n, e)) for n, e in zip(north, east)]
    )


@settings(max_examples=60, deadline=None)
@given(st.floats(-100.0, 600.0), st.floats(-100.0, 100.0))
def test_normal_is_the_unit_upward_normal_of_the_surface(s, lateral):
    assume(min(abs(s), abs(s - 150.0)) > 1e-3)  # off the toe and break lines
    north, east = at(s, lateral)
    h = 1e-4
    dn = (float(BED.depth(north + h, east)) - float(BED.depth(north - h, east))) / (2 * h)
    de = (float(BED.depth(north, east + h)) - float(BED.depth(north, east - h))) / (2 * h)
    # surface z = depth(n, e): grad(z - depth) = (-dn, -de, 1) points into the soil
    expected = np.array([dn, de, -1.0]) / math.sqrt(dn * dn + de * de + 1.0)
    normal = BED.normal(north, east)
    assert np.linalg.norm(normal) == pytest.approx(1.0, abs=1e-12)
    assert normal == pytest.approx(expected, abs=1e-6)
    assert normal[2] < 0.0  # points up, into the water (z down)


def test_break_must_lie_above_toe():
    with pytest.raises(ParameterError, match=r"seabed_break_depth.*less than seabed_toe_depth"):
        BilinearSlope({**PARAMS, "seabed_break_depth": 25.0})


def test_soil_parameters_checked_with_located_message():
    from groundsim.fmus.common.hull_mesh import generate_hull

    mesh = generate_hull(20.0, 4.0, 1.5, 0.7, 3.0, 0.3, resolution=1.0)
    with pytest.raises(ParameterError, match=r"soil_void_ratio.*= 5.0.*allowed \[0.3, 1.5\]"):
        SoftSeabed({"soil_void_ratio": 5.0}, mesh)
    with pytest.raises(ParameterError, match=r"soil_grain_shape.*'cubic'.*'rounded'"):
        SoftSeabed({"soil_grain_shape": "cubic"}, mesh)
    with pytest.raises(ParameterError, match=r"seabed_slope_lower"):
        SoftSeabed({"seabed_slope_lower": 0.0}, mesh)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-60.0, 500.0),
    st.floats(-50.0, 50.0),
    st.floats(0.0, 40.0),
    st.floats(0.0, 40.0),
)
def test_box_depth_bound_is_the_least_depth_over_the_box(s, lateral, half_n, half_e):
    """The cull's bound over a horizontal box: never above the depth anywhere in it, and equal
    to the depth at its upslope corner (the depth never rises seaward)."""
    north, east = at(s, lateral)
    bound = float(BED.depth_lower_bound(north, east, half_n, half_e))
    grid = np.linspace(-1.0, 1.0, 9)
    dn, de = np.meshgrid(grid * half_n, grid * half_e)
    assert np.all(BED.depth(north + dn, east + de) >= bound - 1e-12)
    corner = BED.depth(north + half_n, east + half_e)  # upslope is north-east
    assert bound == pytest.approx(corner, abs=1e-9)
