"""The tanker soft-grounding example (examples/soft_grounding_tanker.toml) is the ship that
docs/validation.md chapter 4 describes, as loaded on its hull (no run).

With ``hydrostatics = "hull"`` and ``trim`` the mass follows from the hull, so a change of the
hull keys (block coefficient, form targets, bulb, mesh) silently changes the ship; this test
catches that. Given: mass 1.07e8 kg (block_coefficient chosen to give it within 0.5 %), trim
3.0 m by the stern at the mean draught 13.2 m (the loader's equilibrium solve meets both to
far below 1 mm), GM_T > 0. The bed is placed so that the bulb's underside clears the 1:6 face
by a few centimetres at t = 0 (first contact right after the start) and the stern, the
deepest point of the hull, is clear of the flat bed seaward of the toe.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.seabed.bathymetry import BilinearSlope
from groundsim.fmus.seabed.model import build_hull
from groundsim.orchestrator.scenario import load_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "soft_grounding_tanker.toml"

MASS = 1.07e8  # kg, given
TRIM = 3.0  # m by the stern, given
MEAN_DRAUGHT = 13.2  # m, given


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(EXAMPLE)


def test_the_loaded_ship_has_the_given_mass_trim_draught_and_is_stable(scenario):
    h = scenario.hydrostatics
    assert h["source"] == "hull" and h["loading"] == "trim"
    assert h["mass"] == pytest.approx(MASS, rel=0.005)
    assert h["trim"] == pytest.approx(TRIM, abs=1e-3)  # positive: by the stern
    assert h["mean_draught"] == pytest.approx(MEAN_DRAUGHT, abs=1e-3)
    assert h["derived"]["gm_transverse"] > 0.0
    assert h["used"]["gm_transverse"] == h["derived"]["gm_transverse"]  # nothing typed over it
    ship = scenario.ship
    assert ship["mass"] == h["mass"]  # the ship model gets the hull's mass
    # by the stern is bow up (pitch positive): 3.0 m over Lpp, started at rest in that pose
    assert ship["equilibrium_pitch"] == pytest.approx(math.atan(TRIM / 269.0), rel=1e-3)
    assert ship["initial_pitch"] == ship["equilibrium_pitch"]


def test_the_example_is_the_documented_case(scenario):
    ship, seabed = scenario.ship, scenario.seabed
    assert (ship["length_pp"], ship["breadth"], ship["draught"]) == (269.0, 36.6, 13.2)
    assert ship["initial_surge_velocity"] == 5.1
    assert ship["restoring"] == "nonlinear"
    assert seabed["seabed_type"] == "soft" and seabed["bow_shape"] == "bulbous"
    assert seabed["bulb_centre_height"] <= seabed["bulb_radius"]  # on (or below) the keel line
    assert seabed["soil_grain_diameter"] == 0.002 and seabed["soil_void_ratio"] == 0.6
    assert math.degrees(seabed["soil_friction_angle"]) == pytest.approx(37.0, abs=1e-9)
    assert seabed["seabed_break_depth"] == 7.0
    assert seabed["seabed_slope_lower"] == pytest.approx(1.0 / 6.0, rel=1e-12)
    assert seabed["seabed_slope_upper"] == pytest.approx(1.0 / 20.0, rel=1e-12)
    assert scenario.controls["thrust_ratio"] == 0.0  # engine stopped, as documented


def test_first_contact_is_right_after_the_start_and_the_stern_is_clear(scenario):
    ship, seabed = scenario.ship, scenario.seabed
    mesh = build_hull(seabed).mesh
    rotation = rotation_body_to_earth(
        ship["initial_roll"], ship["initial_pitch"], ship["initial_yaw"]
    )
    points = mesh.vertices @ rotation.T + np.array(
        [ship["initial_north"], ship["initial_east"], ship["initial_down"]]
    )
    bed = BilinearSlope(seabed)
    gap = bed.depth(points[:, 0], points[:, 1]) - points[:, 2]
    lowest = int(np.argmin(gap))
    assert 0.0 < gap[lowest] < 0.2  # m: touches within about 1 m of travel on the 1:6 face
    assert bed.segment(points[lowest, 0], points[lowest, 1]) == 1  # on the 1:6 face
    assert mesh.vertices[lowest, 0] > 0.5 * ship["length_pp"]  # the bulb, forward of the FP
    aft = mesh.vertices[:, 0] < 0.0
    # the deepest point of the hull (the stern, 14.7 m) over the flat bed, metres above it
    assert np.all(bed.segment(points[aft, 0], points[aft, 1]) == 0)
    assert gap[aft].min() > 5.0
