"""Pedersen's (1994) closed-form soil model (``soil_model = "pedersen1994"``) against hand
geometry and its own interface contract.

- the buried part of the idealised V-bow (sharp stem, vertical plane sides at the entrance
  half-angle alpha, flat bottom) in a plane 1:12 bed, ship level, forefoot h_A below the bed:
  the bottom is the triangle of length L = h_A/tan(beta) and width 2 L tan(alpha) at its aft
  end, so its area is tan(alpha) L^2, the integral of B(x)^2 dx is (4/3) tan^2(alpha) L^3 and the
  drained bearing (eq. 14, fully mobilised) s_gamma 1/2 gamma' N_gamma (4/3) tan^2(alpha) L^3;
  each side is the triangle (forefoot, stem at h_A, the bottom edge where the bed crosses the
  keel) carrying gamma' K_p * area * h_A/3 (eq. 13, depth linear over it);
- the elliptic-plate added volume: a disc's (8/3) R^3 and the slender limit (pi/6) L B^2;
  polygon second moments against a rectangle's b h^3/12;
- the readings of Engelund's |w_a| (eq. 6): the pore force of a side moving at a steady
  normal velocity is linear in |w_a|/v_n, so ``circle_mean`` (1/2) lies halfway between
  ``none`` (0, Darcy alone) and ``face_normal`` (1), ``plate_mean`` (4/pi) beyond;
- a straight-on pose gives no sway force, roll or yaw moment; no mesh is built;
- the bottom's loading/unloading history survives a JSON round trip exactly;
- a bad soil_model or geometry value fails naming the parameter and its allowed range;
- the soil's damping (``velocity_jacobian``) equals central differences of the reaction in
  the six velocities, for the sharp stem and the raked flat forefoot, at poses in contact.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.variables import ParameterError
from groundsim.fmus.seabed.model import SeabedModel
from groundsim.fmus.seabed.pedersen1994 import (
    elliptic_plate_added_volume,
    polygon_second_moments,
)
from groundsim.fmus.seabed.soft_soil import (
    rankine_passive_coefficient,
    shape_factor,
    vesic_bearing_factor,
)

ALPHA = math.radians(9.5)
SLOPE = 1.0 / 12.0
LENGTH, BREADTH, DRAUGHT, DEPTH = 29.55, 6.6, 2.67, 3.6
X_A = 0.5 * LENGTH
GAMMA, PHI = 9765.0, math.radians(35.0)


def model(**extra):
    p = {
        "seabed_type": "soft",
        "soil_model": "pedersen1994",
        "length_pp": LENGTH,
        "breadth": BREADTH,
        "draught": DRAUGHT,
        "depth": DEPTH,
        "block_coefficient": 0.5615,
        "pedersen_entrance_half_angle": ALPHA,
        # one plane 1:12 bed: toe far seaward, both slopes equal
        "seabed_toe_north": -500.0,
        "seabed_toe_depth": 50.0,
        "seabed_break_depth": 0.0,
        "seabed_slope_lower": SLOPE,
        "seabed_slope_upper": SLOPE,
        "soil_friction_angle": PHI,
        "soil_submerged_unit_weight": GAMMA,
    }
    p.update(extra)
    return SeabedModel(p)


def pose_with_forefoot_buried(h_a: float) -> np.ndarray:
    """Ship level, forefoot h_A below the plane bed (depth 50 - (north + 500)/12)."""
    north = 12.0 * (50.0 - DRAUGHT + h_a) - 500.0 - X_A
    return np.array([north, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_buried_bow_matches_hand_geometry_and_drained_rupture():
    m = model()
    assert m.mesh is None  # the closed-form model builds no hull mesh
    h_a = 0.2
    eta = pose_with_forefoot_buried(h_a)
    c = m.soil.components(np.eye(3), eta[:3], np.zeros(6), np.zeros(6))
    length = h_a / SLOPE
    faces = c["faces"]
    assert set(faces) == {"bottom", "starboard", "port"}
    assert faces["bottom"]["area"] == pytest.approx(math.tan(ALPHA) * length**2, rel=1e-12)
    side_area = 0.5 * (length / math.cos(ALPHA)) * h_a
    assert faces["starboard"]["area"] == pytest.approx(side_area, rel=1e-12)
    assert c["contact_width"] == pytest.approx(2.0 * length * math.tan(ALPHA), rel=1e-12)
    assert c["contact_length"] == pytest.approx(length, rel=1e-12)
    # at rest: no pore pressure; the bottom fully mobilised (h_A cos(beta) > 0.03 B_max)
    assert 0.03 * c["contact_width"] < h_a * math.cos(math.atan(SLOPE))
    s_gamma = shape_factor(c["contact_width"], c["contact_length"])
    q = s_gamma * 0.5 * GAMMA * vesic_bearing_factor(PHI) * 4.0 / 3.0
    q *= math.tan(ALPHA) ** 2 * length**3
    assert np.allclose(faces["bottom"]["pore"], 0.0)
    assert faces["bottom"]["drained"] == pytest.approx([0.0, 0.0, -q], rel=1e-12, abs=1e-9)
    side = GAMMA * rankine_passive_coefficient(PHI) * side_area * h_a / 3.0
    normal = np.array((math.sin(ALPHA), math.cos(ALPHA), 0.0))
    assert faces["starboard"]["drained"] == pytest.approx(-side * normal, rel=1e-12, abs=1e-9)
    # the penetration output is the forefoot's depth, the reaction holds the bow up
    out = m.evaluate(eta, np.zeros(6), np.zeros(6))
    assert out.penetration == pytest.approx(h_a, rel=1e-12)
    assert out.in_contact and out.soil_force[2] < 0.0


def test_partial_mobilisation_is_linear_in_compression():
    m = model()
    h_a = 0.2
    eta = pose_with_forefoot_buried(h_a)
    full = m.soil.components(np.eye(3), eta[:3], np.zeros(6), np.zeros(6))
    m.soil.plastic = h_a * math.cos(math.atan(SLOPE)) - 0.5 * 0.03 * full["contact_width"]
    half = m.soil.components(np.eye(3), eta[:3], np.zeros(6), np.zeros(6))
    ratio = half["faces"]["bottom"]["drained"][2] / full["faces"]["bottom"]["drained"][2]
    assert ratio == pytest.approx(0.5, rel=1e-9)


def test_plane_sides_carry_pore_pressure_of_their_normal_motion():
    m = model()
    eta = pose_with_forefoot_buried(0.2)
    nu = np.array([2.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    faces = m.soil.components(np.eye(3), eta[:3], nu, np.zeros(6))["faces"]
    # plane_normal: the level bottom slides in its own plane, the sides move at u sin(alpha)
    assert np.allclose(faces["bottom"]["pore"], 0.0)
    pore = faces["starboard"]["pore"]
    assert pore[0] < 0.0 and pore[1] < 0.0  # pushes the hull aft and to port
    assert pore[1] / pore[0] == pytest.approx(1.0 / math.tan(ALPHA), rel=1e-9)
    bed = model(pedersen_pore_pressure_drive="bed_normal").soil
    faces_bed = bed.components(np.eye(3), eta[:3], nu, np.zeros(6))["faces"]
    assert faces_bed["bottom"]["pore"][2] < 0.0  # forward motion into the rising bed
    # the mixed drive: the sides as plane_normal, the bottom as bed_normal, face by face
    mixed = model(pedersen_pore_pressure_drive="sides_plane_bottom_bed").soil
    faces_mixed = mixed.components(np.eye(3), eta[:3], nu, np.zeros(6))["faces"]
    assert np.array_equal(faces_mixed["starboard"]["pore"], faces["starboard"]["pore"])
    assert np.array_equal(faces_mixed["bottom"]["pore"], faces_bed["bottom"]["pore"])


def test_engelund_velocity_readings_scale_the_nonlinear_term_only():
    eta = pose_with_forefoot_buried(0.2)
    nu = np.array([2.5, 0.0, 0.0, 0.0, 0.0, 0.0])  # steady: no acceleration term in kappa

    def side_pore(**extra) -> float:
        soil = model(**extra).soil
        return soil.components(np.eye(3), eta[:3], nu, np.zeros(6))["faces"]["starboard"]["pore"][1]

    face, darcy = (
        side_pore(pedersen_engelund_velocity="face_normal"),
        side_pore(pedersen_engelund_velocity="none"),
    )
    assert side_pore() == face  # the default
    # kappa = rho_w g (1/k + b f v_n) v_n: linear in f = |w_a| / v_n
    circle = side_pore(pedersen_engelund_velocity="circle_mean")
    assert circle == pytest.approx(0.5 * (face + darcy), rel=1e-12)
    plate = side_pore(pedersen_engelund_velocity="plate_mean")
    assert plate == pytest.approx(darcy + 4.0 / math.pi * (face - darcy), rel=1e-12)
    # Darcy alone: 1/2 C_m V_R rho_w g v_n / k, v_n = u sin(alpha)
    soil = model().soil
    k, b = soil.permeability, soil.nonlinear_factor
    v_n = 2.5 * math.sin(ALPHA)
    assert face / darcy == pytest.approx(1.0 + b * v_n * k, rel=1e-9)


def test_added_volume_and_second_moments_against_closed_form():
    r = 0.7
    assert elliptic_plate_added_volume(math.pi * r * r, 1.0) == pytest.approx(8.0 / 3.0 * r**3)
    # slender ellipse, semi-axes a >> b: (4/3) pi a b^2 = (pi/6) L B^2, E -> 1
    a, b = 50.0, 0.5
    slender = elliptic_plate_added_volume(math.pi * a * b, a / b)
    assert slender == pytest.approx(4.0 / 3.0 * math.pi * a * b * b, rel=2e-3)
    w, h = 2.0, 0.5
    # the rectangle offset by (3, -1): the moments about its centre are the same
    rect = [(3 - w / 2, -1 - h / 2, 0.0), (3 + w / 2, -1 - h / 2, 0.0),
            (3 + w / 2, -1 + h / 2, 0.0), (3 - w / 2, -1 + h / 2, 0.0)]  # fmt: skip
    i11, i22, i12 = polygon_second_moments(rect, (3.0, -1.0, 0.0), (1.0, 0, 0), (0, 1.0, 0))
    assert i11 == pytest.approx(h * w**3 / 12.0)
    assert i22 == pytest.approx(w * h**3 / 12.0)
    assert i12 == pytest.approx(0.0, abs=1e-12)


def test_straight_on_grounding_has_no_lateral_load():
    m = model()
    eta = pose_with_forefoot_buried(0.15)
    eta[4] = 0.01  # bow up
    nu = np.array([2.0, 0.0, 0.05, 0.0, 0.01, 0.0])
    out = m.evaluate(eta, nu, np.array([-0.3, 0.0, 0.1, 0.0, 0.01, 0.0]))
    scale = float(np.abs(out.soil_force).max())
    assert abs(out.soil_force[1]) <= 1e-12 * scale
    assert abs(out.soil_moment[0]) <= 1e-12 * scale and abs(out.soil_moment[2]) <= 1e-12 * scale
    assert np.all(np.isfinite(out.soil_force)) and np.all(np.isfinite(out.soil_moment))


def test_clear_of_the_bed_gives_no_load_and_the_gap():
    m = model()
    eta = pose_with_forefoot_buried(-0.3)  # forefoot 0.3 m above the bed
    out = m.evaluate(eta, np.array([2.0, 0, 0, 0, 0, 0]), np.zeros(6))
    assert not out.in_contact and np.all(out.soil_force == 0.0)
    assert out.clearance == pytest.approx(0.3, rel=1e-9)


def test_history_restores_exactly_after_a_json_round_trip():
    def poses(k: int) -> tuple[np.ndarray, np.ndarray]:
        eta = pose_with_forefoot_buried(0.05 + 0.004 * k - 0.00008 * k * k)
        eta[0] += 0.02 * k
        return eta, np.array([1.0, 0.0, 0.01 - 0.001 * k, 0.0, 0.0, 0.0])

    a = model()
    for k in range(30):
        a.commit(*poses(k), 0.02)
    assert a.soil.plastic > 0.0
    b = model()
    b.set_state(json.loads(json.dumps(a.get_state())))
    for k in range(30, 60):
        oa, ob = a.commit(*poses(k), 0.02), b.commit(*poses(k), 0.02)
        assert np.array_equal(oa.soil_force, ob.soil_force)
        assert np.array_equal(oa.soil_moment, ob.soil_moment)
    assert a.get_state() == b.get_state()


@pytest.mark.parametrize(
    ("name", "value", "text"),
    [
        ("soil_model", "pedersen", "panel"),
        ("pedersen_entrance_half_angle", 0.0, "pedersen_entrance_half_angle"),
        ("pedersen_pore_pressure_drive", "hull_normal", "plane_normal"),
        ("pedersen_engelund_velocity", "own_flow", "face_normal"),
        ("pedersen_stem_half_breadth", 4.0, "pedersen_stem_half_breadth"),
    ],
)
def test_bad_values_fail_naming_the_parameter(name, value, text):
    with pytest.raises(ParameterError, match=text):
        model(**{name: value})


def test_complete_elliptic_integral_against_scipy_and_closed_form() -> None:
    # the FMU computes E(m) by the arithmetic-geometric mean instead of importing scipy;
    # reference: scipy.special.ellipe, and E(0) = pi/2, E(1) = 1, E(1/2) = 1.3506438810476755
    from groundsim.fmus.seabed.pedersen1994 import complete_elliptic_e
    from scipy.special import ellipe

    assert complete_elliptic_e(0.0) == pytest.approx(math.pi / 2, rel=1e-15)
    assert complete_elliptic_e(1.0) == 1.0
    assert complete_elliptic_e(0.5) == pytest.approx(1.3506438810476755, rel=1e-14)
    for m in [*np.linspace(0.0, 1.0, 201), *(1.0 - np.logspace(-14, -1, 27))]:
        assert complete_elliptic_e(float(m)) == pytest.approx(float(ellipe(m)), rel=1e-14), m
    with pytest.raises(ValueError, match="outside"):
        complete_elliptic_e(1.5)


@pytest.mark.parametrize(
    "forefoot",
    [{}, {"pedersen_stem_rake": math.radians(55.0), "pedersen_stem_half_breadth": 0.3}],
    ids=["sharp_vertical_stem", "raked_flat_forefoot"],
)
def test_velocity_jacobian_against_central_differences(forefoot) -> None:
    soil = model(**forefoot).soil
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(40):
        pitch, roll = rng.uniform(-0.01, 0.02), rng.uniform(-0.01, 0.01)
        # the forefoot A 0.05-0.4 m below the bed (a raked stem puts it aft of the FP)
        setback = (X_A - soil.bow.points["A"][0]) * SLOPE
        eta = pose_with_forefoot_buried(rng.uniform(0.05, 0.4) + setback)
        r = rotation_body_to_earth(roll, pitch, 0.0)
        # moving up the slope and into it: pore pressure, friction and release all active
        nu = np.array(
            (rng.uniform(0.5, 5.0), *rng.normal(0.0, 1.0, 5) * (0.1, 0.2, 0.02, 0.02, 0.01))
        )
        nu_dot = np.zeros(6)
        if not soil.evaluate(r, eta[:3], nu, nu_dot)[4]:
            continue
        c = soil.velocity_jacobian(r, eta[:3], nu, nu_dot)
        fd = np.empty((6, 6))
        for j in range(6):
            h = 1e-6 * max(1.0, abs(nu[j]))
            up, down = nu.copy(), nu.copy()
            up[j] += h
            down[j] -= h
            f_up = np.concatenate(soil.evaluate(r, eta[:3], up, nu_dot)[:2])
            f_down = np.concatenate(soil.evaluate(r, eta[:3], down, nu_dot)[:2])
            fd[:, j] = -(f_up - f_down) / (2.0 * h)
        # a switch (clip, release) inside +-h is the only way the two may differ
        assert np.abs(c - fd).max() <= 1e-3 * np.abs(fd).max()
        checked += 1
    assert checked >= 30
