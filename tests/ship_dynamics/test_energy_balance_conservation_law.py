"""Energy balance KE + PE + dissipation = KE0 + PE0 + propulsion + contact + external work.

Reference: the work-energy theorem. C_RB is skew-symmetric and the restoring force is the
gradient of PE, so the identity is exact for the ODE; RK4 must close it to integration
accuracy: relative residual < 1e-7 of the energy turnover here, and shrinking ~16x when the
internal step halves (4th order).
"""

from __future__ import annotations

import math

import numpy as np
import pytest


def energy_residual(ship) -> tuple[float, float]:
    o = ship.outputs()
    lhs = o["kinetic_energy"] + o["potential_energy"] + o["hydrodynamic_dissipation"]
    rhs = o["propulsion_work"] + o["contact_work"] + o["external_work"]
    scale = abs(o["hydrodynamic_dissipation"]) + abs(o["contact_work"]) + o["kinetic_energy"]
    return lhs - rhs, scale


def busy_run(ship, duration: float) -> None:
    """Rudder over, thrust changing, a stiff contact spring at the bow and external loads."""

    def loads(eta, nu):
        keel_down = eta[2] - 70.0 * math.sin(eta[4]) + 11.0 - 9.5  # bow keel below 9.5 m
        fz = -4.0e7 * max(keel_down, 0.0) - 2.0e6 * max(keel_down, 0.0) * nu[2]
        return ((0.3 * fz, 0.1 * fz, fz), (70.0, 3.0, 11.0), (1.0e5, 2.0e5, 0.0), (0, 0, 1e6))

    t, dt = 0.0, 0.05
    while t < duration - 1e-9:
        ship.advance(dt, math.radians(20.0) * math.sin(0.1 * t), 0.5 + 0.5 * math.cos(t), loads)
        t += dt


def test_energy_identity_closes(make_ship):
    ship = make_ship(initial_down=0.5, initial_roll=0.05, initial_pitch=0.01)
    ke0 = ship.kinetic_energy
    pe0 = ship.potential_energy
    busy_run(ship, 60.0)
    residual, scale = energy_residual(ship)
    residual -= ke0 + pe0
    o = ship.outputs()
    assert o["contact_work"] < 0.0  # the bow spring was engaged and resisted
    assert abs(residual) < 1e-7 * scale
    print(f"energy residual {residual:.3e} J of turnover {scale:.3e} J")


def test_energy_identity_fourth_order(make_ship):
    residuals = []
    for step in (0.2, 0.1):
        ship = make_ship(
            initial_down=2.0, initial_roll=0.2, initial_pitch=0.02, max_internal_step=step
        )
        e0 = ship.kinetic_energy + ship.potential_energy
        for _ in range(30):
            ship.advance(1.0, 0.5, 1.0, ((0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0)))
        o = ship.outputs()
        residuals.append(
            o["kinetic_energy"]
            + o["potential_energy"]
            + o["hydrodynamic_dissipation"]
            - e0
            - o["propulsion_work"]
        )
    ratio = abs(residuals[0] / residuals[1])
    assert 10.0 < ratio < 24.0, residuals  # 2^4 = 16


def test_conservative_motion_keeps_energy(make_ship):
    """No damping, no speed, no hull/rudder forces: KE and PE exchange with nothing lost."""
    ship = make_ship(
        initial_surge_velocity=0.0,
        initial_down=1.0,
        initial_roll=0.1,
        initial_pitch=0.01,
        damping_ratio_heave=0.0,
        damping_ratio_roll=0.0,
        damping_ratio_pitch=0.0,
        cross_flow_drag_coefficient=0.0,
        rudder_area=0.0,
        **{f"clarke_{k}": 0.0 for k in ("y_v", "y_r", "n_v", "n_r")},
    )
    e0 = ship.kinetic_energy + ship.potential_energy
    energies, totals = [], []
    for _ in range(100):
        ship.advance(0.5, 0.0, 0.0, ((0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0)))
        energies.append(ship.kinetic_energy + ship.potential_energy)
        totals.append(energies[-1] + ship.outputs()["hydrodynamic_dissipation"])
    # the only loss left is the u|u| resistance of the small surge motion coupled to pitch
    np.testing.assert_allclose(energies, e0, rtol=1e-5)
    np.testing.assert_allclose(totals, e0, rtol=1e-7)  # RK4 truncation only
    assert ship.outputs()["hydrodynamic_dissipation"] == pytest.approx(0.0, abs=1e-5 * e0)
