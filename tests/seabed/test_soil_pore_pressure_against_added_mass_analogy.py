"""Pore-water force of a half-buried circular cylinder against Pedersen's closed form.

Reference: Pedersen (1994) eqs. (9)-(12): a circular section of diameter B pressed into the soil
with velocity U and acceleration A carries F_p = 1/2 C_m V_R kappa per unit length, C_m = 1,
V_R = pi B^2/4, kappa = rho_w (1+e)/e A + rho_w g/k_e U, 1/k_e = 1/k + b |w_a|. Integrating the
local pressure p = kappa (B/2) cos(alpha) of eq. (9) with the non-linear (Engelund) term taken
at each panel's own inflow speed U cos(alpha) is the same as using the flux-weighted average
inflow |w_a| = U * int cos^3 / int cos^2 = 8 U/(3 pi) in kappa; that is the reference here.
The panel sum over a regular n-gon converges to the circle as 1 - (pi/n)^2/6.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.constants import ATMOSPHERIC_PRESSURE, GRAVITY, WATER_VAPOUR_PRESSURE
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import HullMesh
from groundsim.fmus.seabed.soft_soil import SoftSeabed

DIAMETER = 2.0
LENGTH = 10.0
BED_DEPTH = 10.0
#: flat bed: the toe far north of the body
FLAT_BED = {"seabed_toe_north": 1.0e4, "seabed_toe_depth": BED_DEPTH, "seabed_break_depth": 0.0}


def cylinder(sections: int) -> HullMesh:
    """Closed cylinder along body x, axis at body z = 0; vertices at +-90 deg (the bed line)."""
    mesh = trimesh.creation.cylinder(radius=DIAMETER / 2, height=LENGTH, sections=sections)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [0, 1, 0]))
    return HullMesh(mesh.vertices, mesh.faces, "cylinder")


def pore_force(soil: SoftSeabed, velocity: float, acceleration: float) -> np.ndarray:
    """Pore force with the cylinder axis on the bed surface, moving down (into the soil)."""
    nu = np.array([0.0, 0.0, velocity, 0.0, 0.0, 0.0])
    nu_dot = np.array([0.0, 0.0, acceleration, 0.0, 0.0, 0.0])
    pose = rotation_body_to_earth(0.0, 0.0, 0.0), np.array([0.0, 0.0, BED_DEPTH])
    return soil.components(*pose, nu, nu_dot)["pore"]


def closed_form(soil: SoftSeabed, velocity: float, acceleration: float) -> float:
    e = soil.parameters["soil_void_ratio"]
    rho = soil.parameters["soil_pore_water_density"]
    w_a = 8.0 * velocity / (3.0 * math.pi)
    k_e = 1.0 / (1.0 / soil.permeability + soil.nonlinear_factor * w_a)
    kappa = rho * (1.0 + e) / e * acceleration + rho * GRAVITY / k_e * velocity
    c_m, v_r = 1.0, math.pi * DIAMETER**2 / 4.0
    return 0.5 * c_m * v_r * LENGTH * kappa


@pytest.fixture(scope="module", params=["drainage", "hull_normal", "bed_normal"])
def soil128(request) -> SoftSeabed:
    """All pore-pressure drives reduce to Pedersen's eq. (9) on the circle."""
    return SoftSeabed({**FLAT_BED, "soil_pore_pressure_drive": request.param}, cylinder(128))


POLYGON_128 = math.sin(math.pi / 128) / (math.pi / 128)  # n-gon / circle for cos^2, n = 128


@pytest.mark.parametrize(
    ("velocity", "acceleration"),
    [(0.0, 2.0), (1.0e-3, 0.0), (0.5, 0.0), (0.3, -0.4), (2.0, 5.0)],
    ids=["inertia only", "Darcy (slow)", "non-linear Darcy", "decelerating", "fast"],
)
def test_half_buried_circle_matches_half_cm_vr_kappa(soil128, velocity, acceleration):
    force = pore_force(soil128, velocity, acceleration)
    expected = closed_form(soil128, velocity, acceleration)
    assert expected > 0.0
    # vertical, upward on the hull (body z down), no side force by symmetry
    assert abs(force[0]) + abs(force[1]) < 1e-9 * abs(force[2])
    # the 128-gon carries the circle's force to within (pi/128)^2/6 = 1.0e-4 (+ the cos^3 sum
    # of the non-linear term, of the same order)
    assert -force[2] == pytest.approx(expected, rel=2.0e-4)
    if velocity * soil128.nonlinear_factor < 1e-3 * (1.0 / soil128.permeability):
        # linear in the normal motion: the n-gon's force is known exactly
        assert -force[2] == pytest.approx(expected * POLYGON_128, rel=1e-6)


def test_panel_integration_converges_at_second_order():
    errors = []
    for n in (32, 64, 128):
        soil = SoftSeabed(FLAT_BED, cylinder(n))
        errors.append(abs(-pore_force(soil, 0.2, 1.0)[2] / closed_form(soil, 0.2, 1.0) - 1.0))
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.02)
    assert errors[1] / errors[2] == pytest.approx(4.0, rel=0.02)


def test_no_pore_force_when_withdrawing(soil128):
    """Pressure is compressive only: a section pulled out of the soil gets no suction."""
    force = pore_force(soil128, -0.5, 0.0)
    # (round-off: the panels above the axis touch the bed line with their corners)
    assert np.abs(force).max() < 1e-12 * closed_form(soil128, 0.5, 0.0)


def test_engelund_permeability_and_nonlinear_factor_formulas(soil128):
    """Eqs. (2)-(3) of Pedersen (1994) for the default sand (d = 0.2 mm, e = 0.7, rounded)."""
    p = soil128.parameters
    e, d, nu_w = p["soil_void_ratio"], p["soil_grain_diameter"], p["soil_pore_water_viscosity"]
    assert soil128.permeability == pytest.approx(
        e**2 * (1 + e) / 1000.0 * GRAVITY * d**2 / nu_w, rel=1e-12
    )
    assert soil128.nonlinear_factor == pytest.approx(2.8 * (1 + e) ** 2 / e**3 / (GRAVITY * d))
    # Darcy permeability of a fine-to-medium sand: 1e-4 .. 1e-3 m/s (e.g. Das, Table 5.2)
    assert 1.0e-4 < soil128.permeability < 1.0e-3


def test_ploughing_face_of_a_box_carries_the_dilatancy_drainage_pressure():
    """Default 'drainage' drive, a box sliding forward at depth d on a flat bed: only the
    vertical front face moves into the soil (v_n = U, no bed-normal share), so the pore force
    is -tan(psi) d rho_w g (1/k + b U) U * (B d), with psi = (phi - 32 deg)/0.8 (Bolton)."""
    box = trimesh.creation.box(extents=(10.0, 2.0, 3.0))  # keel at z = 1.5
    box = box.subdivide().subdivide().subdivide()  # 0.375 m rows on the end faces
    soil = SoftSeabed(FLAT_BED, HullMesh(box.vertices, box.faces, "box"))
    depth, speed, breadth = 0.375, 0.8, 2.0
    pose = rotation_body_to_earth(0.0, 0.0, 0.0), np.array([0.0, 0.0, BED_DEPTH + depth - 1.5])
    nu = np.array([speed, 0.0, 0.0, 0.0, 0.0, 0.0])
    force = soil.components(*pose, nu, np.zeros(6))["pore"]
    phi = soil.parameters["soil_friction_angle"]
    tan_psi = math.tan((phi - math.radians(32.0)) / 0.8)
    rho = soil.parameters["soil_pore_water_density"]
    pressure = (
        tan_psi * depth * rho * GRAVITY * (1 / soil.permeability + soil.nonlinear_factor * speed)
    )
    assert force[0] == pytest.approx(-pressure * speed * breadth * depth, rel=1e-9)
    assert abs(force[1]) + abs(force[2]) < 1e-9 * abs(force[0])


def test_own_flow_engelund_velocity_takes_the_dilatancy_inflow_on_a_ploughing_face():
    """'own_flow': on the same box the ploughing face's water inflow is tan(psi) U, not U, so
    Engelund's term is b tan(psi) U: the pore force is -tan(psi) d rho_w g (1/k + b tan(psi) U)
    U (B d). On the circle pressed straight in (v_n = v_b) both settings give eq. (9)."""
    box = trimesh.creation.box(extents=(10.0, 2.0, 3.0))
    box = box.subdivide().subdivide().subdivide()
    soil = SoftSeabed(
        {**FLAT_BED, "soil_engelund_velocity": "own_flow"}, HullMesh(box.vertices, box.faces, "box")
    )
    depth, speed, breadth = 0.375, 0.8, 2.0
    pose = rotation_body_to_earth(0.0, 0.0, 0.0), np.array([0.0, 0.0, BED_DEPTH + depth - 1.5])
    nu = np.array([speed, 0.0, 0.0, 0.0, 0.0, 0.0])
    force = soil.components(*pose, nu, np.zeros(6))["pore"]
    tan_psi = math.tan((soil.parameters["soil_friction_angle"] - math.radians(32.0)) / 0.8)
    rho = soil.parameters["soil_pore_water_density"]
    resistivity = 1 / soil.permeability + soil.nonlinear_factor * tan_psi * speed
    pressure = tan_psi * depth * rho * GRAVITY * resistivity
    assert force[0] == pytest.approx(-pressure * speed * breadth * depth, rel=1e-9)

    circle = SoftSeabed({**FLAT_BED, "soil_engelund_velocity": "own_flow"}, cylinder(128))
    assert -pore_force(circle, 0.5, 0.0)[2] == pytest.approx(
        closed_form(circle, 0.5, 0.0), rel=2.0e-4
    )


@pytest.mark.parametrize("speed", [0.01, 0.8])
def test_cavitation_limit_caps_the_dilatancy_suction_of_a_ploughing_face(speed):
    """'cavitation': the ploughing face's dilatancy pressure is min(tan(psi) d D U, p_atm -
    p_v + rho_w g z), z the depth of each face panel's centre below still water (the bed is 10 m
    down). At 0.01 m/s the face stays below the cap, at 0.8 m/s every face panel is capped."""
    box = trimesh.creation.box(extents=(10.0, 2.0, 3.0))
    box = box.subdivide().subdivide().subdivide()
    mesh = HullMesh(box.vertices, box.faces, "box")
    capped = SoftSeabed({**FLAT_BED, "soil_dilatancy_suction_limit": "cavitation"}, mesh)
    free = SoftSeabed(FLAT_BED, mesh)
    depth, breadth = 0.375, 2.0
    pose = rotation_body_to_earth(0.0, 0.0, 0.0), np.array([0.0, 0.0, BED_DEPTH + depth - 1.5])
    nu = np.array([speed, 0.0, 0.0, 0.0, 0.0, 0.0])
    f_capped = capped.components(*pose, nu, np.zeros(6))["pore"][0]
    f_free = free.components(*pose, nu, np.zeros(6))["pore"][0]
    rho = free.parameters["soil_pore_water_density"]
    # the buried front face spans depths 10 .. 10.375 m; its panels' centres average 10.1875 m
    cap = ATMOSPHERIC_PRESSURE - WATER_VAPOUR_PRESSURE + rho * GRAVITY * (BED_DEPTH + depth / 2)
    if -f_free / (breadth * depth) < 0.5 * cap:
        assert f_capped == pytest.approx(f_free, rel=1e-12)
    else:
        assert -f_free > 10.0 * cap * breadth * depth  # far beyond what water can sustain
        assert -f_capped == pytest.approx(cap * breadth * depth, rel=1e-9)
