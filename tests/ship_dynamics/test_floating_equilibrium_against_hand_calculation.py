"""Floating equilibrium of a box against hand calculation (and the inverse, draughts -> loading).

Box L x B, keel at body z = z_k, trimmed by theta (bow up) at heave h. The free surface cuts
the box along z = w(x) = x tan(theta) - h / cos(theta); while both keel ends stay wet and both
deck ends dry the wetted section is a trapezoid and, with d = z_k + h / cos(theta) the mean
draught (the average of the draughts at the ends) and tau = tan(theta):
    V   = L B d
    x_B = -L^2 tau / (12 d)                               (= -BM_L tau)
    z_B = z_k - d/2 - tau^2 L^2 / (24 d)
G on the vertical through B, X_B = X_G with X = x cos(theta) + z sin(theta):
    x_B + z_B tau = x_g + z_g tau   =>   x_g = -tau (GM_L + BM_L tau^2 / 2)
with KB = d/2, BM_L = L^2/(12 d), KG = z_k - z_g: the wall-sided formula, exact for the box.
Small angles: tau = -x_g / GM_L. Heel phi (starboard down) mirrors it with Y = y cos(phi) -
z sin(phi): y_g = tan(phi) (GM_T + BM_T tan^2(phi) / 2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.common.constants import SEAWATER_DENSITY
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.ship_dynamics.hydrostatics import (
    floating_equilibrium,
    loading_for_draughts,
)
from scipy.optimize import brentq
from support.box_hull import BOX_B, BOX_D, BOX_L, BOX_T, box_mesh

RHO = SEAWATER_DENSITY
Z_G = 2.0  # body z of G: KG = 3 m, GM_T = 2.5 + 2.4 - 3 = 1.9 m at d = 5 m


@pytest.fixture(scope="module")
def box():
    return box_mesh()


def _wall_sided_tan(offset: float, gm: float, bm: float) -> float:
    """tan(angle) with offset = tan (GM + BM tan^2 / 2): the exact box relation, solved."""
    return brentq(lambda t: t * (gm + 0.5 * bm * t * t) - offset, -2.0, 2.0, xtol=1e-15)


def test_box_trim_with_g_aft(box):
    d = BOX_T  # mass for a mean draught of T
    mass = RHO * BOX_L * BOX_B * d
    x_g = -2.0
    eq = floating_equilibrium(box.vertices, box.triangles, mass, (x_g, 0.0, Z_G))
    kb, bm_l, kg = d / 2.0, BOX_L**2 / (12.0 * d), BOX_T - Z_G
    gm_l = kb + bm_l - kg
    tau = _wall_sided_tan(-x_g, gm_l, bm_l)
    theta = math.atan(tau)
    heave = (d - BOX_T) * math.cos(theta)
    # the exact trapezoid holds: both keel ends wet, both deck ends dry
    ends = d + np.array((-0.5, 0.5)) * BOX_L * tau
    assert 0.0 < ends.min() and ends.max() < BOX_D
    assert eq.pose.trim == pytest.approx(theta, rel=1e-6)
    assert eq.pose.heave == pytest.approx(heave, abs=1e-6)
    assert abs(eq.pose.heel) < 1e-9
    assert eq.trim_by_stern == pytest.approx(BOX_L * tau, rel=1e-6)
    assert eq.mean_draught == pytest.approx(d, abs=1e-6)
    assert eq.stable
    # the small-angle estimate -x_g / GM_L is high by the cubic term, BM_L tau^2 / (2 GM_L) =
    # 0.3 % here: the solver's trim differs from it by that much (to 5 % of it)
    small = -x_g / gm_l
    deviation = small / math.tan(eq.pose.trim) - 1.0
    assert deviation == pytest.approx(0.5 * bm_l * tau * tau / gm_l, rel=0.05)
    assert eq.hydrostatics.volume == pytest.approx(BOX_L * BOX_B * d, rel=1e-9)


@pytest.mark.parametrize("y_g", [0.34, -0.6])
def test_box_heel_with_g_off_the_centreline(box, y_g):
    d = 4.5
    mass = RHO * BOX_L * BOX_B * d
    eq = floating_equilibrium(box.vertices, box.triangles, mass, (0.0, y_g, Z_G))
    kb, bm_t, kg = d / 2.0, BOX_B**2 / (12.0 * d), BOX_T - Z_G
    tau = _wall_sided_tan(y_g, kb + bm_t - kg, bm_t)
    phi = math.atan(tau)
    # wedge geometry holds: deck edge dry and bilge wet
    assert 0.5 * BOX_B * abs(tau) < min(d, BOX_D - d)
    assert eq.pose.heel == pytest.approx(phi, rel=1e-6)
    assert eq.pose.heave == pytest.approx((d - BOX_T) * math.cos(phi), abs=1e-6)
    assert abs(eq.pose.trim) < 1e-9
    assert math.copysign(1.0, eq.pose.heel) == math.copysign(1.0, y_g)  # heels toward G
    assert eq.stable


def test_inverse_loading_of_a_trimmed_box(box):
    t_mean, trim = 4.0, 1.2  # trim by the stern [m]
    z_g = 1.5
    loading = loading_for_draughts(box.vertices, box.triangles, t_mean, trim, z_g)
    tau = trim / BOX_L
    bm_l = BOX_L**2 / (12.0 * t_mean)
    gm_l = t_mean / 2.0 + bm_l - (BOX_T - z_g)
    assert loading.mass == pytest.approx(RHO * BOX_L * BOX_B * t_mean, rel=1e-10)
    assert loading.x_g == pytest.approx(-tau * (gm_l + 0.5 * bm_l * tau * tau), rel=1e-9)
    assert abs(loading.y_g) < 1e-10
    # and back: that loading floats the box at those draughts
    eq = floating_equilibrium(
        box.vertices, box.triangles, loading.mass, (loading.x_g, loading.y_g, z_g)
    )
    assert eq.mean_draught == pytest.approx(t_mean, abs=1e-6)
    assert eq.trim_by_stern == pytest.approx(trim, abs=1e-6)


def test_round_trip_on_the_generated_reference_ship():
    """Draughts -> loading -> equilibrium -> the same draughts, on an asymmetric (transom)
    hull whose LCB and LCF are aft of amidships; z_g 4 m below the waterline keeps GM_T > 0
    (KM of this generated hull is about 12.4 m, see the closed-form test)."""
    hull = generate_hull(resolution=4.0)
    t_mean, trim, z_g = 10.5, 1.5, 4.0
    loading = loading_for_draughts(
        hull.vertices, hull.triangles, t_mean, trim, z_g, length_pp=174.0
    )
    eq = floating_equilibrium(
        hull.vertices,
        hull.triangles,
        loading.mass,
        (loading.x_g, loading.y_g, z_g),
        length_pp=174.0,
    )
    assert eq.mean_draught == pytest.approx(t_mean, abs=1e-6)
    assert eq.trim_by_stern == pytest.approx(trim, abs=1e-6)
    assert abs(eq.pose.heel) < 1e-6
    assert eq.stable, eq.hydrostatics


def test_newton_recovers_from_a_start_out_of_the_water(box):
    """A start with the hull in the air has no waterplane (singular Jacobian): the bracketing
    fallback on heave takes over and the same equilibrium follows."""
    mass = RHO * BOX_L * BOX_B * 4.0
    g_centre = (-1.0, 0.2, Z_G)
    reference = floating_equilibrium(box.vertices, box.triangles, mass, g_centre)
    recovered = floating_equilibrium(
        box.vertices, box.triangles, mass, g_centre, initial_pose=(-20.0, 0.0, 0.0)
    )
    assert np.allclose(recovered.pose, reference.pose, rtol=0.0, atol=1e-9)


def test_high_g_floats_upright_but_unstable(box):
    z_g = -1.0  # KG = 6 m > KM = 4.9 m
    eq = floating_equilibrium(box.vertices, box.triangles, RHO * BOX_L * BOX_B * BOX_T, (0, 0, z_g))
    assert abs(eq.pose.heel) < 1e-12
    assert eq.hydrostatics.gm_t == pytest.approx(2.5 + 2.4 - 6.0, rel=1e-9)
    assert not eq.stable


def test_named_errors(box):
    enclosed = BOX_L * BOX_B * BOX_D
    with pytest.raises(ValueError, match=r"mass = 4100000\.0 kg sinks the hull"):
        floating_equilibrium(box.vertices, box.triangles, 4.1e6, (0, 0, Z_G))
    assert RHO * enclosed < 4.1e6  # the case above does sink
    with pytest.raises(ValueError, match=r"mass = -1\.0 kg must be positive"):
        floating_equilibrium(box.vertices, box.triangles, -1.0, (0, 0, Z_G))
    with pytest.raises(ValueError, match="the mesh is not closed"):
        floating_equilibrium(box.vertices, box.triangles[1:], 1e6, (0, 0, Z_G))
    with pytest.raises(ValueError, match="no equilibrium found for g_centre"):
        # G 5 m to starboard on a 12 m box: no upright-ish equilibrium within 1.2 rad
        floating_equilibrium(box.vertices, box.triangles, 1e6, (0.0, 5.0, -2.0))
