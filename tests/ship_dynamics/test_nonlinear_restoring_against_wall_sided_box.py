"""ShipModel with the nonlinear restoring table against the exact statics of a wall-sided box:
a steady heeling moment heels the box to the angle of the wall-sided righting arm
GZ = sin(phi) (GM + BM tan^2(phi) / 2), which the linear restoring (GZ = GM phi) misses by
several per cent at 15 degrees; for small motions the two restoring models give the same
motion; and the energy balance stays closed at large amplitude (the table's load is the
gradient of its potential)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.constants import GRAVITY, SEAWATER_DENSITY
from groundsim.fmus.common.roots import brent_root
from groundsim.fmus.common.variables import check_parameters
from groundsim.fmus.ship_dynamics.hydrostatics import HullHydrostatics
from groundsim.fmus.ship_dynamics.model import ShipModel, nonlinear_restoring
from groundsim.fmus.ship_dynamics.parameters import VARIABLES
from groundsim.fmus.ship_dynamics.restoring_table import RestoringTable
from support.box_hull import BOX_B, BOX_L, BOX_T, box_mesh

RHO, G = SEAWATER_DENSITY, GRAVITY
KG = 4.0
Z_G = BOX_T - KG
MASS = RHO * BOX_L * BOX_B * BOX_T
BM_T = BOX_B**2 / (12.0 * BOX_T)
GM_T = BOX_T / 2 + BM_T - KG
GM_L = BOX_T / 2 + BOX_L**2 / (12.0 * BOX_T) - KG


@pytest.fixture(scope="module")
def table() -> RestoringTable:
    mesh = box_mesh()
    hull = HullHydrostatics(mesh.vertices, mesh.triangles)
    return RestoringTable.build(hull, MASS, (0.0, 0.0, Z_G), (0.0, 0.0, 0.0))


def _model(table: RestoringTable | None, **values: float) -> ShipModel:
    p = check_parameters(
        VARIABLES,
        {
            "length_pp": BOX_L,
            "breadth": BOX_B,
            "draught": BOX_T,
            "block_coefficient": 0.95,
            "waterplane_coefficient": 1.0,
            "mass": MASS,
            "z_g": Z_G,
            "gm_transverse": GM_T,
            "gm_longitudinal": GM_L,
            "initial_surge_velocity": 0.0,
            **values,
        },
    )
    return ShipModel(p, restoring=table)


def _heel_under(model: ShipModel, moment: float, seconds: float) -> float:
    zero = (0.0, 0.0, 0.0)
    loads = (zero, zero, zero, (moment, 0.0, 0.0))
    for _ in range(int(seconds / 0.5)):
        model.advance(0.5, 0.0, 0.0, loads)
    return model.eta[3]


def test_a_heeling_moment_heels_the_box_to_the_wall_sided_angle(table) -> None:
    phi = math.radians(15.0)
    weight = MASS * G
    moment = weight * math.sin(phi) * (GM_T + 0.5 * BM_T * math.tan(phi) ** 2)
    exact = brent_root(
        lambda a: weight * math.sin(a) * (GM_T + 0.5 * BM_T * math.tan(a) ** 2) - moment,
        0.0,
        0.5,
    )
    # heavy roll damping so that the heel settles within the run
    nonlinear = _heel_under(_model(table, damping_ratio_roll=0.9), moment, 300.0)
    linear = _heel_under(_model(None, damping_ratio_roll=0.9), moment, 300.0)
    assert nonlinear == pytest.approx(exact, rel=2e-3)
    assert abs(linear - exact) / exact > 0.03  # the linear restoring cannot: GZ = GM phi


def test_small_motions_are_the_same_with_either_restoring(table) -> None:
    start = {"initial_roll": 0.01, "initial_pitch": 0.002, "initial_down": 0.05}
    runs = []
    for t in (table, None):
        model = _model(t, **start)
        rows = []
        for _ in range(40):
            model.advance(0.25, 0.0, 0.0, ((0.0,) * 3,) * 4)
            rows.append(model.eta[2:5].copy())
        runs.append(np.array(rows))
    scale = np.abs(runs[1]).max(axis=0)
    assert np.all(np.abs(runs[0] - runs[1]).max(axis=0) <= 5e-3 * scale)


def test_the_energy_balance_stays_closed_at_large_amplitude(table) -> None:
    model = _model(
        table,
        initial_roll=0.25,
        initial_down=0.8,
        initial_pitch=0.03,
        damping_ratio_roll=0.0,
        damping_ratio_heave=0.0,
        damping_ratio_pitch=0.0,
        max_internal_step=0.01,
    )
    e0 = model.kinetic_energy + model.potential_energy
    for _ in range(200):
        model.advance(0.1, 0.0, 0.0, ((0.0,) * 3,) * 4)
    out = model.outputs()
    balance = out["kinetic_energy"] + out["potential_energy"] + out["hydrodynamic_dissipation"]
    assert abs(balance - e0) <= 1e-6 * e0


def test_a_process_builds_the_table_of_one_hull_and_loading_once(tmp_path) -> None:
    """Sweeps and repeated runs reset the FMU, which rebuilds the model: the table, a pure
    function of hull and loading, is kept per process; another loading gets its own."""
    path = tmp_path / "box.stl"
    trimesh.Trimesh(box_mesh(2).vertices, box_mesh(2).triangles).export(path)
    p = _model(None, hull_mesh_file=str(path)).parameters
    first, again = nonlinear_restoring(p), nonlinear_restoring(dict(p))
    other = nonlinear_restoring({**p, "z_g": Z_G + 0.5})
    assert first is again and other is not first
    assert other.g_centre[2] == Z_G + 0.5
