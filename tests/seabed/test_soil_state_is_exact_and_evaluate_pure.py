"""History handling against its contract: evaluate() never changes the state (it is called at
every Runge-Kutta stage), and get_state()/set_state() survive JSON and restore the outputs
bit for bit after the same further steps (an exact replay is the reference)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.seabed.soft_soil import SoftSeabed

PARAMS = {
    "seabed_toe_north": 0.0,
    "seabed_toe_depth": 5.0,
    "seabed_break_depth": 1.0,
    "seabed_slope_lower": 1.0 / 10.0,
    "seabed_slope_upper": 1.0 / 30.0,
    "seabed_upslope_azimuth": 0.1,
}


@pytest.fixture(scope="module")
def hull():
    return generate_hull(29.55, 6.6, 2.67, 0.66, 4.0, 0.5, "v_bow", "transom", resolution=0.6)


def path(k: int):
    """A grounding path: forward, sinking, trimming and rolling slightly."""
    t = 0.05 * k
    r = rotation_body_to_earth(0.01 * np.sin(t), 0.004 * t, 0.02)
    pos = np.array((38.0 + 2.0 * t, 0.5, 0.3 + 0.05 * t))
    nu = np.array((2.0, 0.0, 0.05, 0.0, 0.004, 0.0))
    return r, pos, nu, np.zeros(6)


def outputs(soil: SoftSeabed, k: int):
    force, moment, pen, point, contact = soil.evaluate(*path(k))
    return np.concatenate((force, moment, point, (pen, float(contact))))


def test_evaluate_does_not_change_state(hull):
    soil = SoftSeabed(PARAMS, hull)
    for k in range(10):
        soil.commit(*path(k), 0.05)
    before = json.dumps(soil.get_state())
    first = outputs(soil, 11)
    for k in range(12, 20):
        outputs(soil, k)
    assert json.dumps(soil.get_state()) == before
    assert np.array_equal(outputs(soil, 11), first)


def test_state_round_trip_through_json_is_exact(hull):
    soil = SoftSeabed(PARAMS, hull)
    for k in range(10):
        soil.commit(*path(k), 0.05)
    state = json.loads(json.dumps(soil.get_state()))
    assert len(state["plastic_panel"]) > 0  # the bottom has yielded: there is history to keep
    replay = []
    for k in range(10, 20):
        soil.commit(*path(k), 0.05)
        replay.append(outputs(soil, k + 1))
    other = SoftSeabed(PARAMS, hull)
    other.set_state(state)
    for k in range(10, 20):
        other.commit(*path(k), 0.05)
        assert np.array_equal(outputs(other, k + 1), replay[k - 10])
    assert other.get_state() == soil.get_state()


def test_no_contact_far_from_the_bed(hull):
    soil = SoftSeabed(PARAMS, hull)
    r, pos, nu, nu_dot = path(0)
    force, moment, pen, point, contact = soil.evaluate(r, pos - (60.0, 0.0, 0.0), nu, nu_dot)
    assert not contact and pen == 0.0
    assert not force.any() and not moment.any() and not point.any()
