"""``[ship] hydrostatics = "hull"`` against the closed-form hydrostatics of a box ship: the
parameters the loader derives (C_wp, x_f, GM_T, GM_L, mass), the trim of an off-centre G
against the exact trapezoid of a trimmed box, the mass and G that a given trim implies, a ship
that starts at rest in its equilibrium and one released at even keel that settles there; and
the located errors and warnings of loadings that cannot be or disagree with the hull."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.constants import SEAWATER_DENSITY
from groundsim.fmus.common.roots import brent_root
from groundsim.orchestrator.scenario import ScenarioError

from groundsim import parse_scenario, run_scenario

L, B, T, D = 40.0, 12.0, 5.0, 8.0
KG = 4.0  # G 1 m above the waterline: z_g = T - KG = +1 m (z down)
RHO = SEAWATER_DENSITY
BM_T, BM_L = B * B / (12.0 * T), L * L / (12.0 * T)


@pytest.fixture(scope="module")
def box_file(tmp_path_factory) -> Path:
    box = trimesh.creation.box(extents=(L, B, D))
    box.apply_translation((0.0, 0.0, T - 0.5 * D))
    for _ in range(2):
        box = box.subdivide()
    path = tmp_path_factory.mktemp("box") / "box.stl"
    box.export(path)
    return path


def _scenario(box_file: Path, **ship: object) -> dict:
    return {
        "master": {"end_time": 10.0, "macro_step": 0.05, "output_interval": 0.5},
        "ship": {
            "length_pp": L,
            "breadth": B,
            "draught": T,
            "block_coefficient": 0.95,  # the largest a generated hull takes; the mesh is a box
            "z_g": T - KG,
            "initial_surge_velocity": 0.0,
            "hydrostatics": "hull",
            **ship,
        },
        "controls": {"thrust_ratio": 0.0},
        "seabed": {"seabed_type": "rock", "rock_north": 1000.0, "rock_depth": 20.0}
        | {"hull_mesh_file": str(box_file)},
        "structure": {"fmu": "BottomStructure", "girder_positions": [-4.0, 0.0, 4.0]},
    }


def test_an_upright_box_gets_the_closed_form_hydrostatics(box_file) -> None:
    sc = parse_scenario(_scenario(box_file))
    ship, rec = sc.ship, sc.hydrostatics
    assert rec["source"] == "hull" and rec["loading"] == "design draught"
    assert ship["mass"] == pytest.approx(RHO * L * B * T, rel=1e-12)
    assert ship["waterplane_coefficient"] == pytest.approx(1.0, rel=1e-12)
    assert abs(ship["x_f"]) < 1e-9 and abs(ship["x_g"]) < 1e-9
    assert ship["gm_transverse"] == pytest.approx(T / 2 + BM_T - KG, rel=1e-10)
    assert ship["gm_longitudinal"] == pytest.approx(T / 2 + BM_L - KG, rel=1e-10)
    assert rec["kb"] == pytest.approx(T / 2, rel=1e-12) and rec["kg"] == pytest.approx(KG)
    assert ship["equilibrium_pitch"] == ship["initial_pitch"] == pytest.approx(0.0, abs=1e-12)


def test_g_aft_of_the_box_centre_trims_it_as_the_exact_trapezoid(box_file) -> None:
    x_g = -1.5
    sc = parse_scenario(_scenario(box_file, mass=RHO * L * B * T, x_g=x_g))
    gm_l = T / 2 + BM_L - KG
    # exact for a wall-sided box while the keel ends stay wet: tan(th)(GM_L + BM_L tan^2/2) = -x_g
    exact = math.atan(brent_root(lambda t: t * (gm_l + 0.5 * BM_L * t * t) + x_g, 0.0, 1.0))
    assert sc.ship["equilibrium_pitch"] == pytest.approx(exact, rel=1e-8)
    assert sc.ship["initial_pitch"] == sc.ship["equilibrium_pitch"]
    assert sc.hydrostatics["trim"] == pytest.approx(L * math.tan(exact), rel=1e-8)
    assert sc.hydrostatics["trim"] > 0.0  # G aft: trimmed by the stern


def test_a_given_trim_implies_the_mass_and_g_of_the_trimmed_box(box_file) -> None:
    trim = 0.8
    sc = parse_scenario(_scenario(box_file, trim=trim))
    theta = math.atan(trim / L)
    # a box's volume at a trim about its middle is L B T_mean: the mass does not change
    assert sc.ship["mass"] == pytest.approx(RHO * L * B * T, rel=1e-10)
    # B of the trapezoid immersion h(x) = T - x tan(theta) (body frame, wall-sided):
    # x_B = -BM_L tan(theta), z_B = T/2 - L^2 tan^2(theta) / (24 T); G on B's earth vertical
    t = math.tan(theta)
    x_b, z_b = -BM_L * t, T / 2 - L * L * t * t / (24.0 * T)
    x_b_earth = x_b * math.cos(theta) + z_b * math.sin(theta)
    z_g = T - KG
    expected_x_g = (x_b_earth - z_g * math.sin(theta)) / math.cos(theta)
    assert sc.ship["x_g"] == pytest.approx(expected_x_g, rel=1e-9)
    assert sc.hydrostatics["trim"] == pytest.approx(trim, rel=1e-9)
    assert sc.ship["equilibrium_pitch"] == pytest.approx(theta, rel=1e-9)


def test_a_ship_starts_at_rest_in_its_equilibrium_and_settles_back_to_it(box_file) -> None:
    at_rest = run_scenario(parse_scenario(_scenario(box_file, trim=0.8)), direct=True)
    theta = math.atan(0.8 / L)
    assert at_rest.complete, at_rest.error
    pitch = at_rest.timeseries["ShipDynamics.pitch"]
    assert np.abs(pitch - theta).max() < 1e-9 * theta
    # released at even keel with the same loading: a damped oscillation about the equilibrium
    data = _scenario(box_file, trim=0.8, initial_pitch=0.0, initial_down=0.0)
    data["master"]["end_time"] = 120.0
    released = run_scenario(parse_scenario(data), direct=True)
    pitch = released.timeseries["ShipDynamics.pitch"]
    assert np.abs(pitch).max() > 0.5 * theta  # it moved
    assert pitch[-1] == pytest.approx(theta, rel=0.02)


def test_a_given_value_that_disagrees_with_the_hull_is_used_with_a_warning(
    box_file, caplog
) -> None:
    with caplog.at_level(logging.WARNING, logger="groundsim.scenario"):
        sc = parse_scenario(_scenario(box_file, gm_transverse=5.0))
    hull = T / 2 + BM_T - KG
    assert sc.ship["gm_transverse"] == 5.0
    assert sc.hydrostatics["given"] == ["gm_transverse"]
    assert sc.hydrostatics["derived"]["gm_transverse"] == pytest.approx(hull, rel=1e-10)
    text = " ".join(r.getMessage() for r in caplog.records)
    assert "ship.gm_transverse = 5 disagrees with the hull's" in text
    assert f"{hull:.4g}" in text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="groundsim.scenario"):
        parse_scenario(_scenario(box_file, gm_transverse=hull * 1.01))  # within 5 %: silent
    assert not caplog.records


@pytest.mark.parametrize(
    ("ship", "fragment"),
    [
        ({"trim": 0.5, "mass": RHO * L * B * T}, r"ship.trim = 0.5 is invalid: not together"),
        ({"trim": 0.5, "x_g": 1.0}, r"ship.x_g = 1.0 is invalid: left out with trim"),
        ({"z_g": -6.0}, r"ship.z_g = -6.0 is invalid: a centre of gravity low enough.*GM_T = "),
        ({"hydrostatics": "mesh"}, r'ship.hydrostatics = \'mesh\' is invalid: one of "scenario"'),
        ({"hydrostatics": "scenario", "trim": 1.0}, r"ship.trim = 1.0 is invalid: only with"),
        ({"trim": "1 m"}, r"ship.trim = '1 m' is invalid: a finite number"),
        ({"y_g": 3.0}, r"ship.y_g = 3.0 is invalid: \|y_g\| <= 0.6 m"),
        ({"mass": 3.0 * RHO * L * B * T}, r"ship.mass = .* is invalid"),
    ],
)
def test_a_loading_that_cannot_be_is_a_located_error(box_file, ship, fragment) -> None:
    with pytest.raises(ScenarioError, match=fragment):
        parse_scenario(_scenario(box_file, **ship))


def test_without_hull_hydrostatics_the_typed_values_are_recorded_unchanged(box_file) -> None:
    data = _scenario(box_file, hydrostatics="scenario", gm_transverse=1.7, mass=RHO * L * B * T)
    sc = parse_scenario(data)
    assert sc.hydrostatics["source"] == "scenario"
    assert sc.hydrostatics["gm_transverse"] == 1.7 == sc.ship["gm_transverse"]
    assert sc.ship["equilibrium_pitch"] == 0.0 and sc.ship["x_f"] == 0.0  # the defaults


def test_nonlinear_restoring_in_the_fmu_keeps_the_trimmed_box_at_rest(box_file) -> None:
    """The ShipDynamics FMU builds its restoring table from the hull parameters given in
    [seabed] (shared with the ship): a ship started in its trimmed equilibrium stays there,
    through FMI as in the direct mode."""
    sc = parse_scenario(_scenario(box_file, trim=0.8, restoring="nonlinear"))
    assert sc.ship["hull_mesh_file"] == str(box_file)
    theta = math.atan(0.8 / L)
    for direct in (False, True):
        result = run_scenario(sc, direct=direct)
        assert result.complete, result.error
        pitch = result.timeseries["ShipDynamics.pitch"]
        assert np.abs(pitch - theta).max() < 1e-6 * theta, direct


def test_nonlinear_restoring_needs_the_hull_hydrostatics(box_file) -> None:
    with pytest.raises(ScenarioError, match=r"ship.restoring = 'nonlinear' is invalid: only with"):
        parse_scenario(
            _scenario(
                box_file, hydrostatics="scenario", restoring="nonlinear", mass=RHO * L * B * T
            )
        )
