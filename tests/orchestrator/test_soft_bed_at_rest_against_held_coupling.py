"""A ship at rest on a gentle soft slope: the soil reaction steady, against the held coupling.

Reference: the stability limit of the explicit coupling of a damper (docs/theory.md §5.8).
The pore pressure's Darcy term is a stiff damper C on the ship; a co-simulation that holds
the soil force over the macro step h is stable only while h lambda_max(M^-1 C) < 2. Test 2
(5.1 m/s) run onto a 1:15 slope comes to rest with h lambda about 3.6: with the force held
(the seabed's damping output switched off) the vertical reaction flips between a few kN
and MN from step to step; with the damping passed to the ship (the default wiring of a
soft bed) it is steady. Steady here: over the last 2 s the largest step-to-step change is
below 0.1 % of the mean reaction; flipping: above 50 %. Coarse 0.15 m hull mesh (the
mechanism does not need the converged one), direct mode's macro-step coupling, which equals
the FMI co-simulation bit for bit (test_direct_macro_step_equals_fmi_gauss_seidel.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from groundsim.orchestrator.coupling import direct
from groundsim.orchestrator.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _rest_reaction(held: bool) -> np.ndarray:
    scenario = load_scenario(EXAMPLES / "soft_grounding_test2.toml").with_values(
        {"seabed.seabed_slope_upper": 1.0 / 15.0, "seabed.mesh_resolution": 0.15}
    )
    m = scenario.master
    system = direct.DirectSystem.from_parameters(scenario.ship, scenario.seabed, None, None)
    if held:
        system.seabed._jacobian = None  # no damping output: the FMU of a plain explicit scheme
    controls = direct._control_function(scenario.controls)
    time, columns, status, error = direct.simulate_macro_step(
        system, m.end_time, m.macro_step, m.output_interval, controls
    )
    assert status == "complete", error
    assert abs(columns["ShipDynamics.surge_velocity"][-1]) < 0.05  # at rest
    return -columns["Seabed.soil_force_z"][time > m.end_time - 2.0]


@pytest.mark.parametrize("held", [False, True], ids=["damping passed", "force held"])
def test_the_soil_reaction_at_rest_is_steady_only_with_the_damping(held: bool) -> None:
    reaction = _rest_reaction(held)
    change = float(np.abs(np.diff(reaction)).max())
    mean = float(reaction.mean())
    assert mean > 1e5  # the bow rests on the sand
    if held:
        assert change > 0.5 * mean  # the explicit coupling's sign-flipping mode
    else:
        assert change < 1e-3 * mean
