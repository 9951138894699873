"""Pedersen's (1994) closed-form soil model against his own computed stopping distances.

Table 1 of the paper gives his model's stopping distances for the large-scale tests: test 1
(2.5 m/s) 10.9 m at 1:12 and 11.6 m at 1:14, test 2 (5.1 m/s) 16.6 m at 1:9 and 18.1 m at
1:11. With one set of inputs, ``examples/soft_grounding_test1_pedersen1994.toml``, every case
one edit of it (impact speed, slope), each comes within TOLERANCE = 10 %. The forefoot of his
idealised bow is not published (his Fig. 2 and the vessel's lines are not available): its
rake and breadth are calibrated on these four figures (docs/validation.md section 1.9, where
the neighbouring forefoots and the generated hull's sharp vertical stem are compared). What
the test checks beyond the calibration: one geometry gives both of his trends, test 2 about
1.5 times as far as test 1 and the gentler slope of each test farther.

Run as the example runs (macro step 0.01 s) in direct mode with the co-simulation's
coupling, which gives FMI's results bit for bit; about 1-3 s a case.

- each stopping distance within TOLERANCE of his;
- his trends: test 2 / test 1 within 10 % of his ratio 1.52, the gentler slope farther;
- a straight-on grounding keeps sway, roll and yaw at zero;
- the energy balance within ENERGY_TOLERANCE: the error is the Gauss-Seidel coupling's, first
  order in the step (0.10-0.25 % at 0.005 s, 0.20-0.56 % at the file's 0.01 s), from the
  raked forefoot leaving and meeting the sand again within a step.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

EXAMPLE = Path(__file__).parents[2] / "examples" / "soft_grounding_test1_pedersen1994.toml"
#: the code-to-code goal: each of the four within 10 % of Pedersen's computed distance
TOLERANCE = 0.10
ENERGY_TOLERANCE = 0.01
#: (impact speed m/s, slope 1:X) -> Pedersen's computed stopping distance m (Table 1)
PUBLISHED = {(2.5, 12): 10.9, (2.5, 14): 11.6, (5.1, 9): 16.6, (5.1, 11): 18.1}


@pytest.fixture(scope="module")
def runs():
    base = load_scenario(EXAMPLE)
    out = {}
    for speed, x in PUBLISHED:
        s = base.with_values(
            {
                "ship.initial_surge_velocity": speed,
                "seabed.seabed_slope_upper": 1.0 / x,
                "master.direct_coupling": "macro_step",
            }
        )
        result = run_scenario(s, direct=True, plots=False)
        assert result.status == "complete"
        out[speed, x] = result
    return out


@pytest.mark.parametrize("case", list(PUBLISHED))
def test_stopping_distance_within_tolerance_of_pedersens_computed_column(runs, case):
    assert runs[case].summary["stopping_distance"] == pytest.approx(PUBLISHED[case], rel=TOLERANCE)


def test_speed_and_slope_trends_are_pedersens(runs):
    d = {case: runs[case].summary["stopping_distance"] for case in PUBLISHED}
    published_ratio = PUBLISHED[5.1, 9] / PUBLISHED[2.5, 12]  # 1.52
    assert d[5.1, 9] / d[2.5, 12] == pytest.approx(published_ratio, rel=0.10)
    assert d[2.5, 14] > d[2.5, 12]
    assert d[5.1, 11] > d[5.1, 9]


def test_straight_on_grounding_stays_in_the_symmetry_plane_and_balances_energy(runs):
    for result in runs.values():
        ts = result.timeseries
        for name in ("east", "roll", "yaw"):
            assert abs(ts[f"ShipDynamics.{name}"]).max() < 1e-9
        assert abs(result.summary["energy_balance_error"]) < ENERGY_TOLERANCE
