"""Pedersen's (1994) closed-form soil model against his own computed stopping distances.

Table 1 of the paper gives his model's stopping distances for the large-scale tests: test 1
(2.5 m/s) 10.9 m at 1:12 and 11.6 m at 1:14, test 2 (5.1 m/s) 16.6 m at 1:9 and 18.1 m at
1:11. The goal of the code-to-code check is each within TOLERANCE = 10 % with one set of
inputs, every case one edit (impact speed, slope) of
``examples/soft_grounding_test1_pedersen1994.toml``. **That goal does not hold** (docs/validation.md
section 1.9): with his idealised bow and force terms as implemented, test 1 comes out 14-29 %
short and test 2 over 70 % short. So this test asserts what holds and what the record says:

- the four stopping distances reproduce the documented record (RECORD, macro step 0.005 s)
  within 6 % when run at 0.02 s (the step changes them by at most 5 %);
- the documented misses against the published column: test 1 short by 10-35 %, test 2 short
  by more than 60 % (so a change to the model that closes the gap must update the record);
- a straight-on grounding keeps sway, roll and yaw at zero and the energy balance closes.

Direct mode (the same SeabedModel), about 1.5 s a case.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

EXAMPLE = Path(__file__).parents[2] / "examples" / "soft_grounding_test1_pedersen1994.toml"
#: the code-to-code goal (not met, see the module docstring)
TOLERANCE = 0.10
#: (impact speed m/s, slope 1:X) -> (Pedersen's computed stopping distance m, this model's
#: record m at macro step 0.005 s, FMI co-simulation, docs/validation.md section 1.9)
CASES = {
    (2.5, 12): (10.9, 7.75),
    (2.5, 14): (11.6, 9.92),
    (5.1, 9): (16.6, 4.43),
    (5.1, 11): (18.1, 5.04),
}


@pytest.fixture(scope="module")
def runs():
    base = load_scenario(EXAMPLE)
    out = {}
    for (speed, x), _ in CASES.items():
        s = base.with_values(
            {
                "ship.initial_surge_velocity": speed,
                "seabed.seabed_slope_upper": 1.0 / x,
                "master.macro_step": 0.02,
                "master.output_interval": 0.1,
                "master.end_time": 8.0,
                "ship.max_internal_step": 0.02,
            }
        )
        result = run_scenario(s, direct=True, plots=False)
        assert result.status == "complete"
        out[speed, x] = result
    return out


@pytest.mark.parametrize("case", list(CASES))
def test_stopping_distance_reproduces_the_record(runs, case):
    _, record = CASES[case]
    assert runs[case].summary["stopping_distance"] == pytest.approx(record, rel=0.06)


@pytest.mark.parametrize("case", list(CASES))
def test_deviation_from_the_published_column_is_the_documented_one(runs, case):
    published, _ = CASES[case]
    deviation = runs[case].summary["stopping_distance"] / published - 1.0
    assert abs(deviation) > TOLERANCE  # the goal is missed at every slope end ...
    if case[0] == 2.5:  # ... by 14-29 % short on test 1
        assert -0.35 < deviation < -0.10
    else:  # ... and by over 70 % short on test 2
        assert deviation < -0.60


def test_straight_on_grounding_stays_in_the_symmetry_plane(runs):
    for result in runs.values():
        ts = result.timeseries
        for name in ("east", "roll", "yaw"):
            assert abs(ts[f"ShipDynamics.{name}"]).max() < 1e-9
        assert abs(result.summary["energy_balance_error"]) < 1e-3
