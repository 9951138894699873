"""Scenario validation: every bad input gives ONE clear ScenarioError naming the file, the key
path, the value and what is allowed; nothing runs before validation passes.

The reference for allowed ranges is the variable specs of the physics packages (the same
tuples the FMUs check at initialisation), so each case here also asserts the spec's range
appears in the message.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from groundsim.orchestrator.scenario import ScenarioError, load_scenario, parse_scenario

BASE = """
title = "t"
[master]
macro_step = 0.05
end_time = 10.0
[ship]
initial_surge_velocity = 5.0
[seabed]
seabed_type = "rock"
rock_depth = 9.5
[structure]
fmu = "BottomStructure"
"""


def write(tmp_path: Path, text: str, name: str = "case.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def error_of(tmp_path: Path, text: str) -> str:
    p = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    message = str(info.value)
    assert str(p) in message  # names the file
    assert "\n" not in message  # one line
    return message


def test_base_scenario_is_valid(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, BASE))
    assert [f.name for f in s.fmus] == ["ShipDynamics", "Seabed", "BottomStructure"]
    assert s.ship["initial_surge_velocity"] == 5.0
    assert s.master.output_interval == 0.05  # defaults to the macro step


@pytest.mark.parametrize(
    ("old", "new", "fragments"),
    [
        # wrong unit scale: breadth in mm
        (
            "[ship]\n",
            "[ship]\nbreadth = 32200\n",
            ["ship.breadth = 32200", "(0, 150] m", "looks like mm", "32.2 m"],
        ),
        # negative speed
        (
            "initial_surge_velocity = 5.0",
            "initial_surge_velocity = -5.0",
            ["ship.initial_surge_velocity = -5.0", ">= 0 m/s"],
        ),
        # rock above the water
        (
            "rock_depth = 9.5",
            "rock_depth = -2.0",
            ["seabed.rock_depth = -2.0", "out of range; allowed > 0 m"],
        ),
        ("rock_depth = 9.5", "rock_depth = 0.0", ["seabed.rock_depth = 0.0"]),
        # unknown algorithm
        (
            "[master]\n",
            '[master]\nalgorithm = "runge-kutta"\n',
            ["master.algorithm = 'runge-kutta'", "gauss-seidel, jacobi, iterative-gauss-seidel"],
        ),
        # unknown keys: in a model section, in [master], at the top
        ("[ship]\n", "[ship]\nbreath = 32.2\n", ["unknown key ship.breath", "breadth"]),
        ("[master]\n", "[master]\nstep = 0.1\n", ["unknown key(s) master.step", "macro_step"]),
        ('title = "t"', 'title = "t"\nshipp = 1', ["unknown key(s) shipp", "ship"]),
        # an input given as a parameter
        ("[ship]\n", "[ship]\nrudder_angle = 0.1\n", ["ship.rudder_angle", "is an input"]),
        # master timing
        ("macro_step = 0.05", "macro_step = 0.0", ["master.macro_step = 0.0", "(0, end_time"]),
        ("macro_step = 0.05", "macro_step = 20.0", ["master.macro_step = 20.0", "end_time = 10"]),
        (
            "macro_step = 0.05",
            "macro_step = 0.05\noutput_interval = 0.07",
            ["master.output_interval = 0.07", "whole multiple of macro_step = 0.05 s"],
        ),
        ("end_time = 10.0", "end_time = 10.01", ["master.end_time = 10.01", "whole multiple"]),
        # types and choices
        ('seabed_type = "rock"', 'seabed_type = "sand"', ["seabed.seabed_type = 'sand'", "'soft'"]),
        (
            "initial_surge_velocity = 5.0",
            'initial_surge_velocity = "fast"',
            ["ship.initial_surge_velocity = 'fast'", "a number"],
        ),
        (
            'fmu = "BottomStructure"',
            'fmu = "SteelBox"',
            ["structure.fmu = 'SteelBox'", "BottomStructure", "none"],
        ),
        (
            'fmu = "BottomStructure"',
            'fmu = "missing/thing.fmu"',
            ["structure.fmu = 'missing/thing.fmu'", "an existing FMU file"],
        ),
        (
            'fmu = "BottomStructure"',
            'fmu = "none"\nyield_stress = 3e8',
            ['fmu = "none" but sets yield_stress'],
        ),
        # controls
        (
            "[structure]",
            "[controls]\nrudder_angle = 2.0\n[structure]",
            ["controls.rudder_angle = 2.0", "rad"],
        ),
        (
            "[structure]",
            "[controls]\nthrust_ratio = [[0.0, 1.0], [0.0, 0.5]]\n[structure]",
            ["controls.thrust_ratio", "increasing t"],
        ),
        # connections
        (
            "[structure]",
            '[connections]\nadd = ["Seabed.penetration ShipDynamics.down"]\n[structure]',
            ["connections.add", "malformed"],
        ),
        (
            "[structure]",
            '[connections]\nadd = ["Rock9.penetration -> ShipDynamics.down"]\n[structure]',
            ["connections.add", "Rock9", "ShipDynamics, Seabed"],
        ),
        # wiring checked from the ports before anything runs
        (
            "[structure]",
            '[connections]\nadd = ["Seabed.clearance -> ShipDynamics.contact_force_x"]\n[structure]',
            ["[connections]", "unit mismatch", "Seabed.clearance"],
        ),
        (
            "[structure]",
            '[connections]\nadd = ["Seabed.penetration -> ShipDynamics.contact_point_z"]\n'
            "[structure]",
            ["fed by two outputs", "Seabed.contact_point_z", "Seabed.penetration"],
        ),
        (
            "[structure]",
            '[connections]\nremove = ["Seabed.north -> ShipDynamics.north"]\n[structure]',
            ["cannot remove connection", "does not exist"],
        ),
        ("[structure]", "[connections]\ndefault = 1\n[structure]", ["connections.default = 1"]),
        (
            "[ship]\n",
            "[ship]\nstart = { rudder_angle = nan }\n",
            ["ship.start.rudder_angle = nan", "a finite number"],
        ),
    ],
)
def test_one_clear_error(tmp_path: Path, old: str, new: str, fragments: list[str]) -> None:
    assert old in BASE
    message = error_of(tmp_path, BASE.replace(old, new, 1))
    for fragment in fragments:
        assert fragment in message, (fragment, message)


@pytest.mark.parametrize(
    ("old", "new", "fragments", "absent"),
    [
        # a mass in kg far below the displacement: named, with its plausible range, before
        # any derived coefficient (an indefinite added-mass matrix) can be blamed
        (
            "[ship]\n",
            "[ship]\nmass = 1\n",
            ["ship.mass = 1.0 is invalid: implausible for the particulars; allowed [2.529e+07, "
             "1.012e+08] kg", "displacement", "= 5.059e+07 kg"],
            ["clarke", "looks like"],
        ),
        (
            "[ship]\n",
            "[ship]\nmass = 50500\n",
            ["ship.mass = 50500.0", "looks like tonnes: mass is in kg, 50500 t = 5.05e+07 kg"],
            [],
        ),
        # a new hull with the default mass: the message says the mass is the default
        (
            "[ship]\n",
            "[ship]\nlength_pp = 60.0\nbreadth = 12.0\ndraught = 4.0\n",
            ["ship.mass = 50500000.0", "(the default: give the mass of this ship)"],
            [],
        ),
        # plausible but out of range: not a unit slip
        (
            "[ship]\n",
            "[ship]\nbreadth = 200\n",
            ["ship.breadth = 200.0 is invalid: out of range; allowed (0, 150] m"],
            ["looks like", "mm"],
        ),
        # infinite: "must be finite", and an open upper bound reads "> 0"
        (
            "rock_depth = 9.5",
            "rock_depth = inf",
            ["seabed.rock_depth = inf is invalid: must be finite; allowed > 0 m"],
            ["(0, inf)"],
        ),
        (
            "[ship]\n",
            "[ship]\nbreadth = -inf\n",
            ["ship.breadth = -inf is invalid: must be finite; allowed (0, 150] m"],
            ["looks like"],
        ),
        (
            "[ship]\n",
            "[ship]\ninitial_north = inf\n",
            ["ship.initial_north = inf is invalid: must be finite; allowed any finite number"],
            ["inf)"],
        ),
        (
            "[ship]\n",
            "[ship]\nbreadth = nan\n",
            ["ship.breadth = nan is invalid: not a number; allowed (0, 150] m"],
            [],
        ),
        (
            "[seabed]\n",
            "[seabed]\nmesh_resolution = 0.001\n",
            ["seabed.mesh_resolution = 0.001 is invalid: out of range; allowed >= 0.01 m"],
            ["inf"],
        ),
    ],
)  # fmt: skip
def test_messages_name_the_users_key_and_the_real_problem(
    tmp_path: Path, old: str, new: str, fragments: list[str], absent: list[str]
) -> None:
    assert old in BASE
    message = error_of(tmp_path, BASE.replace(old, new, 1))
    for fragment in fragments:
        assert fragment in message, (fragment, message)
    for fragment in absent:
        assert fragment not in message, (fragment, message)


def test_missing_ship_section(tmp_path: Path) -> None:
    message = error_of(tmp_path, BASE.replace("[ship]\ninitial_surge_velocity = 5.0\n", ""))
    assert "ship missing" in message and "[ship]" in message


def test_invalid_toml_names_the_file(tmp_path: Path) -> None:
    message = error_of(tmp_path, "[ship\n")
    assert "not valid TOML" in message


def test_ship_particulars_are_copied_to_seabed_and_structure(tmp_path: Path) -> None:
    text = BASE.replace("[ship]\n", "[ship]\nbreadth = 30.0\nlength_pp = 160.0\n")
    text = text.replace('seabed_type = "rock"', 'seabed_type = "rock"\nrock_tip_radius = 1.5')
    s = load_scenario(write(tmp_path, text))
    assert s.seabed["breadth"] == 30.0 and s.seabed["length_pp"] == 160.0
    assert s.structure["hull_breadth"] == 30.0
    assert s.structure["rock_tip_radius"] == 1.5
    given = BASE.replace('seabed_type = "rock"', 'seabed_type = "rock"\nbreadth = 31.0')
    assert load_scenario(write(tmp_path, given)).seabed["breadth"] == 31.0


def test_relative_paths_resolve_against_the_scenario_folder(tmp_path: Path, monkeypatch) -> None:
    sub = tmp_path / "cases"
    sub.mkdir()
    (sub / "hull.stl").write_text("solid x\nendsolid x\n")
    text = BASE.replace('seabed_type = "rock"', 'seabed_type = "rock"\nhull_mesh_file = "hull.stl"')
    monkeypatch.chdir(tmp_path)  # the working directory must not matter
    s = load_scenario(write(sub, text))
    assert Path(s.seabed["hull_mesh_file"]) == (sub / "hull.stl").resolve()
    text = text.replace('"hull.stl"', '"nope.stl"')
    message = error_of(sub, text)
    assert "seabed.hull_mesh_file = 'nope.stl'" in message and str(sub / "nope.stl") in message


def test_with_values_revalidates(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, BASE))
    t = s.with_values({"ship.initial_surge_velocity": 3.0, "master.algorithm": "jacobi"})
    assert t.ship["initial_surge_velocity"] == 3.0 and t.master.algorithm == "jacobi"
    assert s.ship["initial_surge_velocity"] == 5.0  # the original is unchanged
    with pytest.raises(ScenarioError, match="ship.mass = -1"):
        s.with_values({"ship.mass": -1.0})


def test_girder_list_becomes_the_fmu_string(tmp_path: Path) -> None:
    text = BASE.replace(
        'fmu = "BottomStructure"', 'fmu = "BottomStructure"\ngirder_positions = [0, 4.6, -4.6]'
    )
    s = load_scenario(write(tmp_path, text))
    assert s.structure["girder_positions"] == "0 4.6 -4.6"


def test_parse_without_a_file() -> None:
    with pytest.raises(ScenarioError, match="<scenario>: master.end_time = -1"):
        parse_scenario({"ship": {}, "master": {"end_time": -1}})


def test_without_default_wiring_only_the_given_connections_exist(tmp_path: Path) -> None:
    text = BASE.replace(
        "[structure]",
        '[connections]\ndefault = false\nadd = ["ShipDynamics.north -> Seabed.north"]\n[structure]',
    )
    s = load_scenario(write(tmp_path, text))
    assert s.default_wiring is False
    assert s.add_connections == ["ShipDynamics.north -> Seabed.north"]


def test_controls_become_ship_start_values_and_tables(tmp_path: Path) -> None:
    text = BASE.replace(
        "[structure]",
        "[controls]\nrudder_angle = 0.1\nthrust_ratio = [[0.0, 1.0], [10.0, 0.0]]\n[structure]",
    )
    ship = load_scenario(write(tmp_path, text)).role("ship")
    assert ship.start_values == {"rudder_angle": 0.1, "thrust_ratio": 1.0}
    assert ship.tables == {"thrust_ratio": ([0.0, 10.0], [1.0, 0.0])}
