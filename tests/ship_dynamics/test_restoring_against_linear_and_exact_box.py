"""Nonlinear hydrostatic restoring against ShipDynamics' linear restoring (small motions) and
against the exact wedge geometry of a heeled box (large heel).

Convention (fmus/ship_dynamics/model.py, docs/theory.md §3.4): (F_z, M_phi, M_theta) is the
gradient of the potential in (down, roll, pitch), which the model subtracts from the loads;
the linear model is F_z = C33 d + C35 theta, M_phi = C44 phi, M_theta = C35 d + C55 theta.

Box heeled by phi (starboard down) at heave h, keel at z_k: the surface cuts the section along
z = -y tan(phi) - h / cos(phi); with d = z_k + h / cos(phi) and tau = tan(phi), while the deck
edge stays dry and the bilge wet the section is a trapezoid:
    V = L B d,   y_B = tau B^2 / (12 d),   z_B = z_k - d/2 - tau^2 B^2 / (24 d)   (body)
and in earth axes Y = y cos(phi) - z sin(phi), so F_z = g (rho V - m), M_phi = g (rho V Y_B -
m Y_G), M_theta = 0. With rho V = m at h = 0: M_phi = rho g V GZ, GZ = sin(phi) (GM_T +
BM_T tau^2 / 2) (the wall-sided formula).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.common.constants import GRAVITY, SEAWATER_DENSITY
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.common.variables import check_parameters
from groundsim.fmus.ship_dynamics.hydrostatics import (
    HullHydrostatics,
    hydrostatic_stiffness,
    hydrostatics,
    restoring_load,
    restoring_potential,
)
from groundsim.fmus.ship_dynamics.model import ShipModel
from groundsim.fmus.ship_dynamics.parameters import VARIABLES
from support.box_hull import BOX_B, BOX_D, BOX_L, BOX_T, box_mesh

RHO, G = SEAWATER_DENSITY, GRAVITY
LPP, BREADTH, DRAUGHT = 174.0, 32.2, 11.0
Z_G = 4.0  # 4 m below the waterline: KG 7 m, well below KM of the generated hull


@pytest.fixture(scope="module")
def ship_hull():
    hull = generate_hull(LPP, BREADTH, DRAUGHT, resolution=4.0)
    props = hydrostatics(hull.vertices, hull.triangles, z_g=Z_G)
    # the loading that floats it at eta = 0: m = rho V, G on the vertical through B
    g_centre = np.array((props.x_b, props.y_b, Z_G))
    return hull, props, g_centre


@pytest.fixture(scope="module")
def linear_ship(ship_hull):
    """ShipDynamics' linear restoring for the mesh's own A_wl, x_F, GM and loading."""
    _, props, g_centre = ship_hull
    overrides = dict(
        length_pp=LPP,
        breadth=BREADTH,
        draught=DRAUGHT,
        waterplane_coefficient=props.waterplane_area / (LPP * BREADTH),
        mass=props.displacement,
        x_g=float(g_centre[0]),
        z_g=Z_G,
        x_f=props.x_f,
        gm_transverse=props.gm_t,
        gm_longitudinal=props.gm_l,
        water_density=RHO,
    )
    model = ShipModel(check_parameters(VARIABLES, overrides))
    return model.restoring_matrix[2:5, 2:5]  # (down, roll, pitch) block


def test_stiffness_at_equilibrium_is_the_models_linear_restoring(ship_hull, linear_ship):
    """The exact Jacobian at eta = 0 has the structure and signs of ShipDynamics' C (C35 from
    x_F, C55 with the A x_F^2 term), given the model the mesh's A_wl, x_F and GM."""
    hull, props, g_centre = ship_hull
    k = hydrostatic_stiffness(
        hull.vertices, hull.triangles, (0, 0, 0), g_centre, props.displacement
    )
    scale = np.sqrt(np.outer(np.diag(linear_ship), np.diag(linear_ship)))
    error = np.abs(k - linear_ship) / scale
    symmetric = np.array([[1, 0, 1], [0, 1, 0], [1, 0, 1]], dtype=bool)
    assert np.all(error[symmetric] < 1e-9), (k, linear_ship)
    # the model assumes port-starboard symmetry; the mesh's quads are split into triangles
    # the same way on both sides, so y_F and I_xy are not exactly 0: C34 = rho g A y_F and
    # C45 = -rho g I_xy come out at a few 1e-5 of the diagonal scale
    assert np.all(error[~symmetric] < 1e-4), (k, linear_ship)
    assert props.x_f < 0.0 and linear_ship[0, 2] > 0.0  # LCF aft: C35 = -rho g A x_F > 0


def _load_error(ship_hull, linear_ship, eta) -> np.ndarray:
    """|nonlinear - C eta| relative to each component's own size, or to C_ii x (0.05 m,
    0.01 rad, 0.01 rad) where symmetry makes the linear value (nearly) zero."""
    hull, props, g_centre = ship_hull
    load = np.array(
        restoring_load(hull.vertices, hull.triangles, eta, g_centre, props.displacement)
    )
    linear = linear_ship @ np.array(eta)
    floor = np.diag(linear_ship) * np.array((0.05, 0.01, 0.01))
    return np.abs(load - linear) / np.maximum(np.abs(linear), floor)


@pytest.mark.parametrize(
    "eta",
    [(0.05, 0.0, 0.0), (0.0, 0.01, 0.0), (0.0, 0.0, 0.01), (-0.05, 0.0, -0.01)],
    ids=["heave", "roll", "pitch", "heave-pitch"],
)
def test_small_motions_tend_to_the_linear_restoring(ship_hull, linear_ship, eta):
    """At 0.05 m and 0.01 rad the nonlinear load equals C eta to 1e-3."""
    error = _load_error(ship_hull, linear_ship, eta)
    assert np.all(error < 1e-3), error


def test_heel_with_trim_converges_to_the_linear_restoring(ship_hull, linear_ship):
    """Heel and trim together: trim changes the waterplane of the generated hull (its run is
    not wall-sided near the transom), so I_T and the roll moment change at first order in trim
    (1.7e-3 at 0.01 rad each, a real effect the linear model leaves out). The error falls by
    more than half when the motion halves (the linear model is the small-motion limit), and
    is below 1e-3 at 0.005 rad."""
    eta = np.array((-0.05, -0.01, 0.01))
    full, half = (
        _load_error(ship_hull, linear_ship, eta),
        _load_error(ship_hull, linear_ship, eta / 2),
    )
    assert np.all(half < 1e-3), half
    assert np.all(half < 0.5 * full), (full, half)


@pytest.fixture(scope="module")
def box():
    return box_mesh()


def _box_exact(heel: float, heave: float, mass: float, g_centre) -> np.ndarray:
    tau = math.tan(heel)
    c, s = math.cos(heel), math.sin(heel)
    d = BOX_T + heave / c
    volume = BOX_L * BOX_B * d
    y_b = tau * BOX_B**2 / (12.0 * d)
    z_b = BOX_T - 0.5 * d - tau * tau * BOX_B**2 / (24.0 * d)
    _, y_g, z_g = g_centre
    y_b_earth = c * y_b - s * z_b
    y_g_earth = c * y_g - s * z_g
    return np.array(
        (G * (RHO * volume - mass), G * (RHO * volume * y_b_earth - mass * y_g_earth), 0.0)
    )


@pytest.mark.parametrize("heave", [0.0, 0.4, -0.6])
@pytest.mark.parametrize("heel", [math.radians(20.0), -math.radians(20.0)])
def test_box_at_20_degrees_heel_matches_exact_wedge(box, heel, heave):
    mass = RHO * BOX_L * BOX_B * BOX_T
    g_centre = (0.0, 0.3, 2.0)
    d = BOX_T + heave / math.cos(heel)
    # trapezoid section: deck edge dry, bilge wet
    assert 0.5 * BOX_B * math.tan(abs(heel)) < min(d, BOX_D - d)
    load = np.array(restoring_load(box.vertices, box.triangles, (heave, heel, 0.0), g_centre, mass))
    exact = _box_exact(heel, heave, mass, g_centre)
    scale = G * mass * np.array((1.0, BOX_B, BOX_L))  # weight, weight x size
    assert np.all(np.abs(load - exact) <= 1e-10 * scale), (load, exact)


def test_box_righting_moment_is_the_wall_sided_formula(box):
    heel = math.radians(20.0)
    volume = BOX_L * BOX_B * BOX_T
    mass = RHO * volume
    z_g = 2.0
    kb, bm_t, kg = BOX_T / 2.0, BOX_B**2 / (12.0 * BOX_T), BOX_T - z_g
    gz = math.sin(heel) * (kb + bm_t - kg + 0.5 * bm_t * math.tan(heel) ** 2)
    _, m_phi, _ = restoring_load(box.vertices, box.triangles, (0.0, heel, 0.0), (0, 0, z_g), mass)
    assert m_phi == pytest.approx(RHO * G * volume * gz, rel=1e-10)
    # at 20 deg the BM tan^2 / 2 term outweighs sin(phi) < phi: more than the linear C44 phi
    c44 = RHO * G * volume * (kb + bm_t - kg)
    assert m_phi > c44 * heel


POSES = [(0.3, 0.25, 0.02), (-0.8, -0.1, -0.04), (1.1, 0.05, 0.06)]


@pytest.mark.parametrize("pose", POSES)
def test_restoring_is_the_gradient_of_the_potential_and_stiffness_its_jacobian(ship_hull, pose):
    """Central differences (step 1e-6 m or rad) of the potential give the load, of the load
    the stiffness, to 1e-6 relative: the restoring is conservative, as ShipDynamics' energy
    balance needs."""
    hull, props, g_centre = ship_hull
    mass = props.displacement
    args = (hull.vertices, hull.triangles)
    load = np.array(restoring_load(*args, pose, g_centre, mass))
    k = hydrostatic_stiffness(*args, pose, g_centre, mass)
    step = 1e-6
    grad = np.empty(3)
    jac = np.empty((3, 3))
    for j in range(3):
        plus, minus = np.array(pose, dtype=float), np.array(pose, dtype=float)
        plus[j] += step
        minus[j] -= step
        grad[j] = (
            restoring_potential(*args, plus, g_centre, mass)
            - restoring_potential(*args, minus, g_centre, mass)
        ) / (2 * step)
        jac[:, j] = (
            np.array(restoring_load(*args, plus, g_centre, mass))
            - np.array(restoring_load(*args, minus, g_centre, mass))
        ) / (2 * step)
    weight = G * mass
    assert np.all(np.abs(grad - load) <= 1e-6 * weight * np.array((1.0, LPP, LPP)))
    assert np.all(np.abs(jac - k) <= 1e-6 * np.abs(k).max())
    assert np.allclose(k, k.T, rtol=0.0, atol=1e-9 * np.abs(k).max())  # a Hessian


@pytest.mark.parametrize("pose", POSES)
def test_prepared_hull_restoring_matches_module_functions(ship_hull, pose):
    hull, props, g_centre = ship_hull
    mass = props.displacement
    prepared = HullHydrostatics(hull.vertices, hull.triangles)
    direct = np.array(restoring_load(hull.vertices, hull.triangles, pose, g_centre, mass))
    fast = np.array(prepared.restoring_load(pose, g_centre, mass))
    assert np.all(np.abs(fast - direct) <= 1e-12 * G * mass * np.array((1.0, LPP, LPP)))
    assert prepared.restoring_potential(pose, g_centre, mass) == pytest.approx(
        restoring_potential(hull.vertices, hull.triangles, pose, g_centre, mass), rel=1e-12
    )
    k = hydrostatic_stiffness(hull.vertices, hull.triangles, pose, g_centre, mass)
    assert np.allclose(
        prepared.stiffness(pose, g_centre, mass), k, rtol=0.0, atol=1e-12 * np.abs(k).max()
    )
