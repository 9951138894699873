"""The soil reaction's velocity Jacobian C = -d(F, M)/d(nu) (``SoftSeabed.velocity_jacobian``)
against central finite differences of ``evaluate``, for every pore-pressure drive and option,
at poses of a grounding path (ploughing, sinking, trimming, rolling: pore pressure, bearing,
side pressure and sliding friction all present). The analytic form leaves out the pore
pressure's acceleration terms (the added-mass analogy through omega x v), which are 1e-7 of
the Darcy terms here; everything else must agree to the differences' truncation error."""

from __future__ import annotations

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

VARIANTS = {
    "drainage": {},
    "drainage, own_flow": {"soil_engelund_velocity": "own_flow"},
    "drainage, cavitation": {"soil_dilatancy_suction_limit": "cavitation"},
    "hull_normal": {"soil_pore_pressure_drive": "hull_normal"},
    "bed_normal": {"soil_pore_pressure_drive": "bed_normal"},
}


@pytest.fixture(scope="module")
def hull():
    return generate_hull(29.55, 6.6, 2.67, 0.66, 4.0, 0.5, "v_bow", "transom", resolution=0.6)


def pose(k: int):
    t = 0.05 * k
    r = rotation_body_to_earth(0.01 * np.sin(t), 0.004 * t, 0.02)
    pos = np.array((38.0 + 2.0 * t, 0.5, 0.3 + 0.05 * t))
    nu = np.array((2.0, 0.03, 0.05, 0.002, 0.004, -0.003))
    return r, pos, nu, np.array((-0.3, 0.0, 0.02, 0.0, 0.001, 0.0))


def finite_differences(soil: SoftSeabed, r, pos, nu, nu_dot) -> np.ndarray:
    c = np.zeros((6, 6))
    for j in range(6):
        eps = 1e-6 if j < 3 else 1e-7
        plus, minus = nu.copy(), nu.copy()
        plus[j] += eps
        minus[j] -= eps
        fp, mp, *_ = soil.evaluate(r, pos, plus, nu_dot)
        fm, mm, *_ = soil.evaluate(r, pos, minus, nu_dot)
        c[:, j] = -(np.concatenate((fp, mp)) - np.concatenate((fm, mm))) / (2.0 * eps)
    return c


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("k", [4, 12])
def test_velocity_jacobian_matches_finite_differences(hull, variant, k):
    soil = SoftSeabed({**PARAMS, **VARIANTS[variant]}, hull)
    for j in range(k):  # a bearing history, so bottom panels are loaded
        soil.commit(*pose(j), 0.05)
    r, pos, nu, nu_dot = pose(k)
    parts = soil.components(r, pos, nu, nu_dot)
    assert parts["n_panels"] > 20
    assert np.linalg.norm(parts["pore"]) > 0.0 and np.linalg.norm(parts["friction"]) > 0.0
    analytic = soil.velocity_jacobian(r, pos, nu, nu_dot)
    numeric = finite_differences(soil, r, pos, nu, nu_dot)
    scale = np.abs(numeric).max()
    assert scale > 1e5  # a real damping: N s/m, N s, N m s
    # rows of force and moment, columns of velocity and rate: compare each block on its scale
    for rows in (slice(0, 3), slice(3, 6)):
        for cols in (slice(0, 3), slice(3, 6)):
            block, reference = analytic[rows, cols], numeric[rows, cols]
            tolerance = 1e-4 * np.abs(reference).max() + 1e-9 * scale
            np.testing.assert_allclose(block, reference, rtol=0.0, atol=tolerance)


def test_velocity_jacobian_is_zero_out_of_contact(hull):
    soil = SoftSeabed(PARAMS, hull)
    r, pos, nu, nu_dot = pose(0)
    assert not soil.velocity_jacobian(r, pos - (60.0, 0.0, 0.0), nu, nu_dot).any()
