"""Pedersen's (1994) closed-form soil model against his own computed stopping distances.

Table 1 of the paper gives his model's stopping distances for the large-scale tests: test 1
(2.5 m/s) 10.9 m at 1:12 and 11.6 m at 1:14, test 2 (5.1 m/s) 16.6 m at 1:9 and 18.1 m at
1:11. The goal of the code-to-code check is each within TOLERANCE = 10 % with one set of
inputs, every case one edit (impact speed, slope) of
``examples/soft_grounding_test1_pedersen1994.toml``. **That goal does not hold** (docs/validation.md
section 1.9): with his idealised bow, his force terms and his ship (no heave or pitch damping,
eq. 15) as implemented, test 1 comes out 10-25 % short and test 2 over 70 % short, and test 2
stops *shorter* than test 1, the opposite of his trend. No reading of the paper tried there
closes it (the one that turns the trend round, the drive ``sides_plane_bottom_bed``, puts
test 1 a quarter long). So this test asserts what holds and what the record says:

- the four stopping distances reproduce the documented record (RECORD, macro step 0.005 s,
  FMI) within 6 % when run at 0.02 s in direct mode (the step changes them by at most 5 %);
- the documented misses against the published column: test 1 at 1:12 short by 18-32 %, at
  1:14 by 5-16 % (near the goal, not the goal: the record is -10.1 %), test 2 short by more
  than 60 %; the goal (all four within TOLERANCE) is not met; test 2 at 1:9 stops shorter
  than test 1 at 1:12 (so a change to the model that closes the gap must update the record);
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
#: (speed, slope 1:X) -> the documented deviation from the published column, (low, high)
DEVIATION = {
    (2.5, 12): (-0.32, -0.18),
    (2.5, 14): (-0.16, -0.05),
    (5.1, 9): (-1.0, -0.60),
    (5.1, 11): (-1.0, -0.60),
}
#: (impact speed m/s, slope 1:X) -> (Pedersen's computed stopping distance m, this model's
#: record m at macro step 0.005 s, FMI co-simulation, docs/validation.md section 1.9)
CASES = {
    (2.5, 12): (10.9, 8.16),
    (2.5, 14): (11.6, 10.43),
    (5.1, 9): (16.6, 4.45),
    (5.1, 11): (18.1, 5.08),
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
    low, high = DEVIATION[case]
    assert low < deviation < high


def test_the_goal_is_missed_and_the_speed_trend_reversed(runs):
    deviations = [
        runs[case].summary["stopping_distance"] / published - 1.0
        for case, (published, _) in CASES.items()
    ]
    assert max(abs(d) for d in deviations) > TOLERANCE  # not all four within 10 %
    # Pedersen's test 2 stops 1.5 times farther than his test 1; this model's stops shorter
    distance = {case: runs[case].summary["stopping_distance"] for case in CASES}
    assert distance[5.1, 9] < distance[2.5, 12]
    assert distance[5.1, 11] < distance[2.5, 14]


def test_straight_on_grounding_stays_in_the_symmetry_plane(runs):
    for result in runs.values():
        ts = result.timeseries
        for name in ("east", "roll", "yaw"):
            assert abs(ts[f"ShipDynamics.{name}"]).max() < 1e-9
        assert abs(result.summary["energy_balance_error"]) < 1e-3
