"""The 1:60 model test of Pedersen (1994), section 4 (docs/reference_cases.md section 3).

A bulbous-bow tanker model, Lpp 2.57 m, is pushed at a constant 0.464 m/s (horizontal) into a
1:6 sand slope (d = 0.125 mm, k = 8.5e-5 m/s, phi = 41 deg); it is free in heave and pitch.
Here heave and trim follow quasi-statically (model inertia neglected): at each position the
linear hydrostatics of docs/theory.md §3.4 balance the soil reaction evaluated with the heave
and pitch rates of the march (backward differences), and the bearing history is committed.

Reference (qualitative, published): the effective coefficient of friction, reaction tangential
to the slope / reaction normal to it, is significantly greater than the sand/steel Coulomb
coefficient 0.3-0.4. Asserted: mean over the second half of the run > 0.6 with mu = 0.35.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from groundsim.fmus.common.constants import (
    FRESHWATER_DENSITY,
    FRESHWATER_KINEMATIC_VISCOSITY,
    GRAVITY,
)
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.seabed.soft_soil import SoftSeabed, engelund_permeability
from scipy.optimize import brentq, fsolve

RHO = FRESHWATER_DENSITY
LPP, BREADTH, DRAUGHT = 2.57, 0.42, 0.15  # 1:60 of a 154 m tanker, B/L and T/L typical
SLOPE = 1.0 / 6.0
SPEED = 0.464
GRAIN, PERMEABILITY = 0.125e-3, 8.5e-5
MU = 0.35
Z_G = -0.05


def _hydrostatics(hull):
    """Displaced volume, its centroid height, waterplane area, x_F, I_F (level, z = 0)."""
    # divergence theorem over the panels wholly below the waterline (z down): approximate to
    # the size of the panels cut by it, ample for setting the load the soil carries
    wet = hull.vertices[hull.triangles][:, :, 2].min(axis=1) >= -1e-12
    c, n, a = hull.centroids[wet], hull.normals[wet], hull.areas[wet]
    vol = float(np.sum(c[:, 2] * n[:, 2] * a))
    z_b = float(np.sum(0.5 * c[:, 2] ** 2 * n[:, 2] * a)) / vol
    # waterplane = projection of the wetted surface on z = 0
    a_wl = float(np.sum(n[:, 2] * a))
    x_f = float(np.sum(c[:, 0] * n[:, 2] * a)) / a_wl
    i_f = float(np.sum(c[:, 0] ** 2 * n[:, 2] * a)) - a_wl * x_f**2
    return vol, z_b, a_wl, x_f, i_f


@pytest.fixture(scope="module")
def run():
    hull = generate_hull(
        LPP, BREADTH, DRAUGHT, 0.80, 0.25, 0.03, "bulbous", "transom",
        bulb_radius=0.04, bulb_length=0.05, bulb_centre_height=0.06, resolution=0.0125,
    )  # fmt: skip
    vol, z_b, a_wl, x_f, i_f = _hydrostatics(hull)
    gm_l = i_f / vol + Z_G - z_b
    weight = RHO * GRAVITY * vol
    # void ratio that gives the measured permeability with Engelund's formula (rounded grains)
    nu_w = FRESHWATER_KINEMATIC_VISCOSITY
    e = brentq(lambda e: engelund_permeability(GRAIN, e, 1000.0, nu_w) - PERMEABILITY, 0.3, 1.5)
    params = {
        "soil_grain_diameter": GRAIN,
        "soil_void_ratio": e,
        "soil_permeability": PERMEABILITY,
        "soil_friction_angle": math.radians(41.0),
        "soil_grain_shape": "rounded",
        "soil_submerged_unit_weight": 1.65 * RHO * GRAVITY / (1.0 + e),  # G_s = 2.65
        "steel_soil_friction": MU,
        "soil_pore_water_density": RHO,
        "soil_pore_water_viscosity": nu_w,
        "seabed_toe_north": 0.0,
        "seabed_toe_depth": 1.0,
        "seabed_break_depth": -1.0,
        "seabed_slope_lower": SLOPE,
        "seabed_slope_upper": SLOPE,
    }
    soil = SoftSeabed(params, hull)
    # start with the keel line's forward end on the bed surface
    north0 = (1.0 - DRAUGHT) / SLOPE - float(hull.vertices[:, 0].max())
    step = 0.01
    dt = step / SPEED
    k_heave = RHO * GRAVITY * a_wl
    k_pitch = RHO * GRAVITY * vol * gm_l + k_heave * x_f**2
    incl = math.atan(SLOPE)
    tangent = np.array((math.cos(incl), 0.0, -math.sin(incl)))  # upslope
    normal = np.array((-math.sin(incl), 0.0, -math.cos(incl)))  # out of the bed
    heave, trim = 0.0, 0.0
    mu_eff, depth = [], []
    misses = 0
    for i in range(70):
        north = north0 + i * step

        def state(x, north=north, heave0=heave, trim0=trim):
            r = rotation_body_to_earth(0.0, x[1], 0.0)
            v_earth = np.array((SPEED, 0.0, (x[0] - heave0) / dt))
            nu = np.concatenate((r.T @ v_earth, (0.0, (x[1] - trim0) / dt, 0.0)))
            return r, np.array((north, 0.0, x[0])), nu

        def residual(x, state=state):
            r, pos, nu = state(x)
            f, m, *_ = soil.evaluate(r, pos, nu, np.zeros(6))
            f, m = r @ f, r @ m
            fz = -k_heave * x[0] + k_heave * x_f * x[1] + f[2]
            my = k_heave * x_f * x[0] - k_pitch * x[1] + m[1]
            return (fz / weight, my / (weight * LPP))

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # judged by the residual below
            x = fsolve(residual, (heave, trim), xtol=1e-12)
        converged = np.max(np.abs(residual(x))) < 1e-8
        if not converged:  # the reaction has small jumps (panel classes, strip widths)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                x = fsolve(residual, (heave - 1e-4, trim), xtol=1e-12)
            converged = np.max(np.abs(residual(x))) < 1e-8
        misses += not converged
        r, pos, nu = state(x)
        f, _, penetration, _, contact = soil.evaluate(r, pos, nu, np.zeros(6))
        soil.commit(r, pos, nu, np.zeros(6), dt)
        heave, trim = x
        if contact and converged:
            f = r @ f
            mu_eff.append(-(f @ tangent) / (f @ normal))
            depth.append(penetration)
    assert misses <= 5
    return np.array(mu_eff), np.array(depth), weight


def test_effective_friction_well_above_coulomb(run):
    mu_eff, depth, _ = run
    assert len(mu_eff) > 40
    steady = mu_eff[len(mu_eff) // 2 :]
    print(f"effective friction coefficient (second half): mean {steady.mean():.2f}, "
          f"min {steady.min():.2f}; furrow depth {depth[-1] * 1000:.1f} mm")  # fmt: skip
    assert steady.min() > MU
    assert steady.mean() > 0.6


def test_bow_rides_up_with_a_shallow_furrow(run):
    """Furrow depths of the model test are of the order of a centimetre (Pedersen Fig. 4):
    the pore pressure keeps the bow near the surface; check it stays between 1 mm and 5 cm."""
    _, depth, _ = run
    assert 1e-3 < depth[-1] < 0.05
