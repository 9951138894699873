"""Several rocks (``[[seabed.rock]]``) against single-rock runs of the same rocks.

References, each independent of the several-rock code path:

- *superposition in sequence*: two rocks far apart along the track are met one after the
  other. Until the second contact the two-rock run must equal the run with the first rock
  alone, bit for bit (an idle contact slot adds nothing). From a pose between the contacts,
  a run with the second rock alone, started from the two-rock run's recorded state (all 12
  pose and velocity values, engine stopped and the resistance's reference speed given, so
  that nothing of the ship depends on its start speed), must give the second rock's damage and energies of the two-rock run to 1e-9: the
  contacts are independent models and the ship integrates their resultant wrench;
- *the co-simulation*: the direct mode's macro-step coupling makes the master's calls, so a
  two-rock run through FMI equals it bit for bit;
- *the single-rock keys*: one [[seabed.rock]] with the reference rock's position equals the
  rock_* keys of the reference case, bit for bit.

It also checks the wiring (each rock's Seabed feeds its own structure, the ship's slot of the
rock's number), the summary (energies add, each structure's record kept) and the located
errors of bad [[seabed.rock]] tables.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from groundsim.fmus.common.ports import CONTACT_SLOTS
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import ScenarioError, load_scenario, parse_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
POSE = (
    "north", "east", "down", "roll", "pitch", "yaw",
    "surge_velocity", "sway_velocity", "heave_velocity", "roll_rate", "pitch_rate", "yaw_rate",
)  # fmt: skip
INITIAL = (
    "initial_north", "initial_east", "initial_down", "initial_roll", "initial_pitch",
    "initial_yaw", "initial_surge_velocity", "initial_sway_velocity", "initial_heave_velocity",
    "initial_roll_rate", "initial_pitch_rate", "initial_yaw_rate",
)  # fmt: skip
#: rock A: the reference rock 1 m shallower (the ship rakes over it and sails on); rock B on
#: the track the ship takes after A has turned it, 223 m further on
ROCK_A = {"north": 107.0, "east": 5.0, "depth": 10.5}
ROCK_B = {"north": 330.0, "east": 8.0, "depth": 10.3}
#: a time between the contacts (A ends at 42.1 s, B starts at 60.2 s) on an output row
BETWEEN = 50.0


def _reference_data(rocks: list[dict] | None, end_time: float = 100.0) -> dict:
    """The reference case's data with the engine stopped and the given rocks."""
    import tomllib

    data = tomllib.loads((EXAMPLES / "rock_grounding.toml").read_text())
    data["controls"]["thrust_ratio"] = 0.0
    # the resistance's Reynolds number is taken at the start speed unless given: give the
    # reference case's, so that a run started later at a lower speed has the same ship
    data["ship"]["resistance_reference_speed"] = 5.0
    data["master"].update(end_time=end_time, direct_coupling="macro_step")
    if rocks is not None:
        for key in ("rock_north", "rock_east", "rock_depth"):
            del data["seabed"][key]
        data["seabed"]["rock"] = [dict(r) for r in rocks]
    return data


def _run(data: dict, direct: bool = True):
    result = run_scenario(parse_scenario(data, EXAMPLES / "generated.toml"), direct=direct)
    assert result.complete, result.error
    return result


@pytest.fixture(scope="module")
def two_rocks():
    return _run(_reference_data([ROCK_A, ROCK_B]))


def _contact_times(result, seabed: str) -> tuple[float, float]:
    touching = np.nonzero(result.timeseries.columns[f"{seabed}.in_contact"] > 0.5)[0]
    assert len(touching), f"{seabed} never touched the hull"
    time = result.timeseries.time
    return float(time[touching[0]]), float(time[touching[-1]])


def test_two_rocks_far_apart_are_met_in_sequence(two_rocks) -> None:
    a_start, a_end = _contact_times(two_rocks, "Seabed")
    b_start, _ = _contact_times(two_rocks, "Seabed_rock2")
    assert a_end < BETWEEN < b_start  # the case tests what it says: two separate contacts
    assert two_rocks.summary["BottomStructure.damage_length"] > 50.0
    assert two_rocks.summary["BottomStructure_rock2.damage_length"] > 30.0


def test_before_the_second_contact_the_run_equals_the_first_rock_alone(two_rocks) -> None:
    alone = _run(_reference_data([ROCK_A], end_time=BETWEEN))
    n = len(alone.timeseries.time)
    for name, values in alone.timeseries.columns.items():
        np.testing.assert_array_equal(two_rocks.timeseries.columns[name][:n], values, name)


def test_second_rock_alone_from_the_state_between_the_contacts(two_rocks) -> None:
    columns = two_rocks.timeseries.columns
    row = int(np.nonzero(two_rocks.timeseries.time == BETWEEN)[0][0])
    data = _reference_data([ROCK_B], end_time=100.0 - BETWEEN)
    for port, key in zip(POSE, INITIAL):
        data["ship"][key] = float(columns[f"ShipDynamics.{port}"][row])
    alone = _run(data)
    for key in ("damage_length", "damage_width", "dissipated_energy", "friction_energy"):
        expected = two_rocks.summary[f"BottomStructure_rock2.{key}"]
        assert alone.summary[key] == pytest.approx(expected, rel=1e-9), key
    assert alone.summary["max_penetration"] == pytest.approx(
        two_rocks.summary["BottomStructure_rock2.max_penetration"], rel=1e-9
    )
    # and the ship ends where the two-rock run's ship ends
    for port in ("north", "east", "yaw", "surge_velocity"):
        assert columns[f"ShipDynamics.{port}"][-1] == pytest.approx(
            alone.timeseries.columns[f"ShipDynamics.{port}"][-1], rel=1e-9, abs=1e-9
        ), port


def test_summary_adds_the_structures_and_keeps_each_record(two_rocks) -> None:
    s = two_rocks.summary
    for key in ("dissipated_energy", "friction_energy", "damage_length"):
        assert s[key] == pytest.approx(
            s[f"BottomStructure.{key}"] + s[f"BottomStructure_rock2.{key}"], rel=1e-12
        )
    assert s["damage_width"] == max(
        s["BottomStructure.damage_width"], s["BottomStructure_rock2.damage_width"]
    )
    assert s["energy_balance_error"] < 1e-3  # both contacts' energies are accounted for


def test_one_rock_table_equals_the_single_rock_keys() -> None:
    reference = {"north": 107.0, "east": 5.0, "depth": 9.5}
    keys = _run(_reference_data(None, end_time=20.0))
    table = _run(_reference_data([reference], end_time=20.0))
    assert table.summary == keys.summary
    for name, values in keys.timeseries.columns.items():
        np.testing.assert_array_equal(table.timeseries.columns[name], values, name)


def test_two_rock_fmi_run_equals_the_direct_macro_step_run() -> None:
    scenario = load_scenario(EXAMPLES / "rock_two_rocks_raking.toml").with_values(
        {"master.end_time": 25.0}
    )
    fmi = run_scenario(scenario)
    direct = run_scenario(
        scenario.with_values({"master.direct_coupling": "macro_step"}), direct=True
    )
    assert fmi.complete and direct.complete, (fmi.error, direct.error)
    assert set(fmi.timeseries.columns) == set(direct.timeseries.columns)
    for name, values in fmi.timeseries.columns.items():
        np.testing.assert_array_equal(direct.timeseries.columns[name], values, name)
    assert fmi.summary == direct.summary
    assert max(fmi.timeseries.columns["Seabed_rock2.penetration"]) > 0.0  # both rocks touch
    assert max(fmi.timeseries.columns["Seabed.penetration"]) > 0.0


def test_each_rock_feeds_its_own_structure_and_ship_slot() -> None:
    scenario = load_scenario(EXAMPLES / "rock_two_rocks_raking.toml")
    assert [(r.seabed, r.structure, r.slot) for r in scenario.rocks] == [
        ("Seabed", "BottomStructure", 1),
        ("Seabed_rock2", "BottomStructure_rock2", 2),
    ]
    from groundsim.orchestrator.interop.system import system_spec

    wired = {str(c) for c in system_spec(scenario).graph.connections}
    for c in "xyz":
        assert (
            f"BottomStructure_rock2.contact_force_{c} -> ShipDynamics.contact_force_{c}_2" in wired
        )
        assert f"Seabed_rock2.contact_point_{c} -> ShipDynamics.contact_point_{c}_2" in wired
        assert f"Seabed_rock2.contact_point_{c} -> BottomStructure_rock2.contact_point_{c}" in wired
        assert f"BottomStructure.contact_force_{c} -> ShipDynamics.contact_force_{c}" in wired
        assert f"Seabed.contact_point_{c} -> BottomStructure_rock2.contact_point_{c}" not in wired
    assert "Seabed_rock2.penetration -> BottomStructure.penetration" not in wired
    # the second rock's own keys reach its structure (the shape's section)
    assert (
        scenario.instance("BottomStructure_rock2").complete["rock_shape"]
        == (scenario.instance("Seabed_rock2").complete["rock_shape"])
    )


def _text(rocks: str, seabed_extra: str = "") -> str:
    text = (EXAMPLES / "rock_grounding.toml").read_text()
    text = re.sub(r"rock_north = .*\n|rock_east = .*\n|rock_depth = .*\n", "", text)
    text = text.replace("[seabed]\n", "[seabed]\n" + seabed_extra)
    return text.replace("[structure]", rocks + "\n[structure]")


@pytest.mark.parametrize(
    "rocks, extra, fragments",
    [
        (
            "[[seabed.rock]]\nnorth = 107.0\neast = 5.0\n",
            "",
            ["seabed.rock[0].depth missing", "tip position"],
        ),
        (
            "[[seabed.rock]]\nnorth = 107.0\neast = 5.0\ndepth = 9.5\nradius = 2.0\n",
            "",
            ["seabed.rock[0].radius", "allowed in [[seabed.rock]]", "tip_radius"],
        ),
        (
            "[[seabed.rock]]\nnorth = 107.0\neast = 5.0\ndepth = -1.0\n",
            "",
            ["seabed.rock[0].depth = -1.0"],
        ),
        (
            '[[seabed.rock]]\nnorth = 107.0\neast = 5.0\ndepth = 9.5\nshape = "pyramid"\n',
            "",
            ["seabed.rock[0].shape = 'pyramid'", "cone"],
        ),
        (
            "[[seabed.rock]]\nnorth = 107.0\neast = 5.0\ndepth = 9.5\n",
            "rock_north = 100.0\n",
            ["each rock gives its own position", "seabed.rock_north"],
        ),
        (
            "".join(
                f"[[seabed.rock]]\nnorth = {100.0 + 10 * k}\neast = 5.0\ndepth = 9.5\n"
                for k in range(CONTACT_SLOTS + 1)
            ),
            "",
            [f"{CONTACT_SLOTS + 1} rocks", f"at most {CONTACT_SLOTS}", "contact slots"],
        ),
    ],
)
def test_bad_rock_tables_are_refused_with_located_messages(
    tmp_path: Path, rocks: str, extra: str, fragments: list[str]
) -> None:
    path = tmp_path / "rocks.toml"
    path.write_text(_text(rocks, extra))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message
    for fragment in fragments:
        assert fragment in message, message


def test_rocks_need_a_structure_even_on_a_soft_bed(tmp_path: Path) -> None:
    text = (EXAMPLES / "soft_grounding_bank_with_rock.toml").read_text()
    text = re.sub(r"\[structure\][\s\S]*", '[structure]\nfmu = "none"\n', text)
    path = tmp_path / "bank.toml"
    path.write_text(text.replace("charts/", str(EXAMPLES / "charts") + "/"))
    with pytest.raises(ScenarioError, match=r"each rock of \[\[seabed.rock\]\] needs one"):
        load_scenario(path)


def test_rocks_on_one_strip_and_a_buried_rock_are_warned_about(caplog) -> None:
    two = load_scenario(EXAMPLES / "rock_two_rocks_raking.toml")
    with caplog.at_level("WARNING", logger="groundsim.scenario"):
        two.with_values({"seabed.rock[1].east": -8.0})  # 13 m apart: separate strips
    assert "damage paths may overlap" not in caplog.text
    with caplog.at_level("WARNING", logger="groundsim.scenario"):
        two.with_values({"seabed.rock[1].east": 3.0})  # 2 m apart across the track
    assert "rocks 1 and 2 of [[seabed.rock]] lie 2 m apart" in caplog.text
    caplog.clear()
    bank = load_scenario(EXAMPLES / "soft_grounding_bank_with_rock.toml")
    with caplog.at_level("WARNING", logger="groundsim.scenario"):
        bank.with_values({"seabed.rock[0].depth": 2.5})  # the sand lies 2.32 m deep there
    assert "under the sand surface" in caplog.text


def test_two_rock_ssp_archive_runs_the_same_system(tmp_path: Path) -> None:
    """The SSP export writes the contact-slot wiring as plain connections; the archive,
    loaded back as a scenario, must run the same system (same summary, both rocks)."""
    from groundsim.orchestrator.interop.ssp import export_ssp

    scenario = load_scenario(EXAMPLES / "rock_two_rocks_raking.toml").with_values(
        {"master.end_time": 22.0}
    )
    archive = export_ssp(scenario, tmp_path / "two_rocks.ssp")
    back = run_scenario(load_scenario(archive))
    ours = run_scenario(scenario)
    assert back.complete and ours.complete, (back.error, ours.error)
    assert back.summary == ours.summary
    assert back.summary["BottomStructure_rock2.damage_length"] > 1.0
