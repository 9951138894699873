"""A bed with soft and hard regions (a rock outcrop in a sand bank) against its parts.

References:

- *the sand alone*: a rock that never touches the hull (far off the track) adds nothing: the
  ship, the soil and the recorded soil work equal those of the same bank without the rock,
  bit for bit. So the sand's reaction is wired and evaluated as without rocks;
- *the co-simulation*: with the rock in contact, the FMI run equals the direct mode's
  macro-step run bit for bit (the soft Seabed feeds the ship's external load, the rock's
  Seabed and structure slot 1);
- *energy conservation*: with sand and rock acting at once, the balance of docs/scenarios.md
  ("Summary": soil work plus the structure's plastic and friction energy) is the explicit
  coupling's error only, so it must vanish at first order in the macro step: halving the
  step halves it (ratio 2 within 10 %), and it is small (below 0.5 % at 2.5 ms). A term
  left out of the balance would leave an error that does not shrink.

The runs use the bundled example on a coarse 0.3 m hull mesh and 4 s, with the rock moved
to where the hull meets it early (north 16 m, depth 1.8 m: the forefoot, 1.6 m aft of the stem,
from 0.85 s).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
QUICK = {
    "master.end_time": 4.0,
    "seabed.mesh_resolution": 0.3,
    "seabed.rock[0].north": 16.0,
    "seabed.rock[0].depth": 1.8,
}


@pytest.fixture(scope="module")
def bank_with_rock():
    return load_scenario(EXAMPLES / "soft_grounding_bank_with_rock.toml").with_values(QUICK)


def test_a_rock_off_the_track_leaves_the_sand_run_unchanged(bank_with_rock) -> None:
    far = bank_with_rock.with_values({"seabed.rock[0].east": 60.0, "seabed.rock[0].depth": 3.0})
    sand = load_scenario(EXAMPLES / "soft_grounding_charted_bank.toml").with_values(
        {k: v for k, v in QUICK.items() if "rock" not in k}
    )
    with_rock = run_scenario(far.with_values({"master.direct_coupling": "macro_step"}), direct=True)
    alone = run_scenario(sand.with_values({"master.direct_coupling": "macro_step"}), direct=True)
    assert with_rock.complete and alone.complete
    assert not np.any(with_rock.timeseries.columns["Seabed_rock1.in_contact"] > 0.5)
    for name, values in alone.timeseries.columns.items():
        np.testing.assert_array_equal(with_rock.timeseries.columns[name], values, name)
    assert max(alone.timeseries.columns["Seabed.penetration"]) > 0.05  # the sand is ploughed


def test_sand_and_rock_together_fmi_equals_direct_and_conserves_energy(bank_with_rock) -> None:
    fmi = run_scenario(bank_with_rock)
    direct = run_scenario(
        bank_with_rock.with_values({"master.direct_coupling": "macro_step"}), direct=True
    )
    assert fmi.complete and direct.complete, (fmi.error, direct.error)
    for name, values in fmi.timeseries.columns.items():
        np.testing.assert_array_equal(direct.timeseries.columns[name], values, name)
    columns = fmi.timeseries.columns
    # both regions act on the ship at once
    both = (columns["Seabed.in_contact"] > 0.5) & (columns["Seabed_rock1.in_contact"] > 0.5)
    assert both.any()
    assert min(columns["BottomStructure.contact_force_z"]) < -1e4  # the rock pushes up
    assert min(columns["Seabed.soil_force_z"]) < -1e4  # and so does the sand
    assert fmi.summary["damage_length"] > 0.5


def test_energy_balance_error_vanishes_at_first_order_in_the_macro_step(bank_with_rock) -> None:
    errors = []
    for h in (0.005, 0.0025):
        changes = {
            "master.direct_coupling": "macro_step",
            "master.macro_step": h,
            "master.output_interval": 0.01,
            "ship.max_internal_step": h,
        }
        result = run_scenario(bank_with_rock.with_values(changes), direct=True)
        assert result.complete, result.error
        assert result.summary["damage_length"] > 0.5  # the rock is torn at both steps
        errors.append(result.summary["energy_balance_error"])
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.1), errors
    assert errors[1] < 5e-3
