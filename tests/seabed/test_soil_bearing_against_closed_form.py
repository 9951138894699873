"""Drained rupture against closed forms: bearing capacity of a flat rectangular bottom, its
loading/unloading law, and the geotechnical factors against published tables.

References: Pedersen (1994) eq. (14) integrated over a rectangle B x L: Q = 1/2 gamma' N_gamma
B^2 L, reduced by s_gamma = 1 - 0.4 B/L, reached after a compression of 0.03 B and unloaded
over the same distance. N_gamma(phi) of Vesic (1973) as tabulated in Das, "Principles of
Foundation Engineering" (Table 3.3): 22.40 (30 deg), 48.03 (35 deg), 109.41 (40 deg); Rankine
K_p(30 deg) = 3 exactly; side pressure eq. (13) e_s = gamma' d K_gamma.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import HullMesh
from groundsim.fmus.seabed.soft_soil import (
    SoftSeabed,
    rankine_passive_coefficient,
    vesic_bearing_factor,
)

B, L, D, T = 2.0, 10.0, 3.0, 1.5  # breadth, length, depth, draught of the box (keel z = T)
BED = 10.0
FLAT_BED = {"seabed_toe_north": 1.0e4, "seabed_toe_depth": BED, "seabed_break_depth": 0.0}
AT_REST = np.zeros(6)
LEVEL = rotation_body_to_earth(0.0, 0.0, 0.0)


def box() -> HullMesh:
    mesh = trimesh.creation.box(extents=(L, B, D))
    mesh.apply_translation((0.0, 0.0, T - D / 2))
    mesh = mesh.subdivide().subdivide().subdivide()
    return HullMesh(mesh.vertices, mesh.faces, "box")


@pytest.fixture
def soil() -> SoftSeabed:
    return SoftSeabed(FLAT_BED, box())


def at_compression(delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Pose with the flat bottom ``delta`` below the bed surface."""
    return LEVEL, np.array([0.0, 0.0, BED + delta - T])


def q_max(soil: SoftSeabed) -> float:
    p = soil.parameters
    gamma = p["soil_submerged_unit_weight"]
    s_gamma = 1.0 - 0.4 * B / L
    return 0.5 * gamma * vesic_bearing_factor(p["soil_friction_angle"]) * B**2 * L * s_gamma


@pytest.mark.parametrize(("phi_deg", "n_gamma"), [(30.0, 22.40), (35.0, 48.03), (40.0, 109.41)])
def test_vesic_n_gamma_against_table(phi_deg, n_gamma):
    assert vesic_bearing_factor(math.radians(phi_deg)) == pytest.approx(n_gamma, rel=1e-3)


def test_rankine_passive_coefficient():
    assert rankine_passive_coefficient(math.radians(30.0)) == pytest.approx(3.0, rel=1e-12)


def test_full_bearing_capacity_of_a_flat_rectangle(soil):
    """Beyond the mobilisation distance the vertical reaction is Q_max = s_gamma Q."""
    delta = 0.05 * B  # > 0.03 B
    force, moment, penetration, point, contact = soil.evaluate(
        *at_compression(delta), AT_REST, AT_REST
    )
    assert contact
    assert penetration == pytest.approx(delta, rel=1e-12)
    assert -force[2] == pytest.approx(q_max(soil), rel=1e-9)
    # the buried sides carry passive pressure that cancels by symmetry; no friction at rest
    assert abs(force[0]) < 1e-6 * q_max(soil) and abs(force[1]) < 1e-6 * q_max(soil)
    # the reaction of a centred footing has no moment about the centre line
    assert abs(moment[0]) < 1e-6 * q_max(soil) * B and abs(moment[1]) < 1e-6 * q_max(soil) * L
    assert point[:2] == pytest.approx([0.0, 0.0], abs=1e-9)


def test_loading_and_unloading_law(soil):
    """Linear to Q_max over 0.03 B, plastic beyond, unloading linearly over 0.03 B."""
    yield_distance = 0.03 * B
    q = q_max(soil)

    def vertical(delta: float) -> float:
        return -soil.evaluate(*at_compression(delta), AT_REST, AT_REST)[0][2]

    assert vertical(0.5 * yield_distance) == pytest.approx(0.5 * q, rel=1e-9)
    assert vertical(yield_distance) == pytest.approx(q, rel=1e-9)
    # commit the loading path in steps down to 3 yield distances
    for delta in np.linspace(0.0, 3.0 * yield_distance, 31)[1:]:
        soil.commit(*at_compression(delta), AT_REST, AT_REST, 0.01)
    assert vertical(3.0 * yield_distance) == pytest.approx(q, rel=1e-9)
    # unloading from the deepest point: half load after half the distance, zero after it all
    assert vertical(2.5 * yield_distance) == pytest.approx(0.5 * q, rel=1e-9)
    assert vertical(2.0 * yield_distance) == pytest.approx(0.0, abs=1e-9 * q)
    # reloading retraces the unloading line (no new plastic flow below the previous maximum)
    soil.commit(*at_compression(2.2 * yield_distance), AT_REST, AT_REST, 0.01)
    assert vertical(2.6 * yield_distance) == pytest.approx(0.6 * q, rel=1e-9)


def test_side_passive_pressure_on_a_buried_wall():
    """A box buried deeper than its bottom mobilisation: the end wall facing +x (pushed
    forward into the soil at low speed) carries e_s = gamma' d K_gamma, integrated over B x d:
    1/2 gamma' K_gamma B d^2 (eq. 13); it is resisted by the opposite wall at rest."""
    soil = SoftSeabed({**FLAT_BED, "steel_soil_friction": 0.0}, box())
    delta = 0.4
    nu = np.array([1.0e-3, 0.0, 0.0, 0.0, 0.0, 0.0])  # forward creep, 0.1 x v_reg
    parts = soil.components(*at_compression(delta), nu, AT_REST)
    p = soil.parameters
    wall = (
        0.5
        * p["soil_submerged_unit_weight"]
        * rankine_passive_coefficient(p["soil_friction_angle"])
        * B
        * delta**2
    )
    # the rear wall (moving away at 0.1 v_reg) keeps 90 % of it: net drained x = -0.1 wall
    # the panel centroids sample the linear pressure exactly only on rows; allow 2 %
    assert parts["drained"][0] == pytest.approx(-0.1 * wall, rel=0.02)
