"""``ShipModel.advance(..., damping=C)`` against the every-stage coupling of the same damper.

A stiff linear external damper F = -C nu in heave and pitch (the form of the soft soil's
pore-pressure reaction at rest, docs/theory.md §5.8), with h lambda_max(M^-1 C) = 3 at the
0.02 s macro step:

- held constant over each macro step (the co-simulation's explicit coupling), the stiffest mode
  is multiplied by 1 - h lambda = -2 per step: it alternates in sign and grows;
- given to ``advance`` as ``damping`` with the held force, the ship integrates F_n - C (nu -
  nu_n), which for a linear damper is -C nu itself: the result must equal the damper
  evaluated at every RK stage in fine sub-steps (the reference, 0.5 ms) to the RK4 error of
  the sub-steps ``advance`` chooses (h lambda <= 1/2 each).
"""

from __future__ import annotations

import numpy as np

H = 0.02
STEPS = 50


def damper(ship, stability_number: float) -> np.ndarray:
    """C (6 x 6) acting on heave and pitch with h lambda_max(M^-1 C) = ``stability_number``."""
    c = np.zeros((6, 6))
    c[2, 2] = 1.0
    c[4, 4] = 900.0  # a lever arm of 30 m
    rate = np.abs(np.linalg.eigvals(np.linalg.solve(ship.mass_matrix, c))).max()
    return c * (stability_number / (H * rate))


def held(c: np.ndarray, nu: np.ndarray):
    f = -c @ nu
    return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), tuple(f[0:3]), tuple(f[3:6])


def start(make_ship, **overrides):
    return make_ship(
        initial_surge_velocity=0.0,
        initial_heave_velocity=0.2,
        initial_pitch_rate=0.004,
        **overrides,
    )


def test_held_stiff_damper_grows_in_a_two_step_mode(make_ship):
    ship = start(make_ship)
    c = damper(ship, 3.0)
    heave = []
    for _ in range(16):  # growing by 2 a step, it overflows after about 40
        ship.advance(H, 0.0, 0.0, held(c, ship.nu))
        heave.append(ship.nu[2])
    heave = np.array(heave)
    assert np.all(np.sign(heave[4:-1]) != np.sign(heave[5:]))  # alternates step by step
    assert abs(heave[-1]) > 100.0 * abs(heave[5])  # and grows


def test_damping_argument_equals_every_stage_coupling(make_ship):
    ship = start(make_ship)
    reference = start(make_ship, max_internal_step=0.0005)
    c = damper(ship, 3.0)

    def every_stage(eta, nu):
        return held(c, nu)

    for _ in range(STEPS):
        ship.advance(H, 0.0, 0.0, held(c, ship.nu), damping=c)
        reference.advance(H, 0.0, 0.0, every_stage)
        np.testing.assert_allclose(ship.nu, reference.nu, rtol=0.0, atol=1e-3 * 0.2)
    # the damper has taken out the initial heave and pitch motion, as the reference's has
    assert abs(ship.nu[2]) < 0.05 * 0.2
    np.testing.assert_allclose(ship.eta, reference.eta, rtol=0.0, atol=1e-5)


def test_damping_argument_sub_steps_follow_the_stiffest_mode(make_ship):
    ship = start(make_ship)
    c = damper(ship, 3.0)
    substeps = []
    ship.advance(H, 0.0, 0.0, held(c, ship.nu), lambda eta, nu, h: substeps.append(h), damping=c)
    assert len(substeps) == 6  # ceil(2 h lambda) = 6 (max_internal_step alone gives 1)
