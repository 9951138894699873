"""The tabulated restoring (fmus/ship_dynamics/restoring_table.py) against the exact clipped-mesh
hydrostatics it is built from, against the wall-sided box, and against energy conservation.

References: ``HullHydrostatics.restoring_load`` / ``stiffness`` (exact for the mesh,
docs/theory.md §9.4); the exact trapezoid section of a heeled box (as in
test_restoring_against_linear_and_exact_box.py); the work-energy theorem for a conservative
load. The loads are (F_z, M_phi, M_theta), the gradient of the potential in (down, roll,
pitch); errors are stated relative to the weight rho g V (force) and rho g V x the mesh's
largest extent (moments) unless said otherwise.
"""

from __future__ import annotations

import itertools
import json
import math
from bisect import bisect_right

import numpy as np
import pytest
from groundsim.fmus.common.constants import GRAVITY, SEAWATER_DENSITY
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.ship_dynamics.hydrostatics import HullHydrostatics
from groundsim.fmus.ship_dynamics.restoring_table import (
    DOWN_RANGE_DRAUGHTS,
    PITCH_RANGE,
    ROLL_RANGE,
    RestoringTable,
)
from support.box_hull import BOX_B, BOX_D, BOX_L, BOX_T, box_mesh

RHO, G = SEAWATER_DENSITY, GRAVITY
Z_G_SHIP = 4.0  # KG 7 m, well below KM: the loading of test_restoring_against_linear_and_exact_box
Z_G_BOX = 2.0  # KG 3 m, GM_T = T/2 + B^2/12T - KG = 1.9 m


class Case:
    """A hull, a loading floating it upright at eta = 0 (m = rho V, G on the vertical through
    B), its table and scales."""

    def __init__(self, mesh, z_g: float) -> None:
        self.hull = HullHydrostatics(mesh.vertices, mesh.triangles)
        props = self.hull.properties(z_g=z_g)
        self.mass = props.displacement
        self.g_centre = np.array((props.x_b, props.y_b, z_g))
        self.size = float(np.ptp(mesh.vertices, axis=0).max())
        self.weight = G * self.mass
        self.scale = self.weight * np.array((1.0, self.size, self.size))
        self.table = RestoringTable.build(self.hull, self.mass, self.g_centre, (0.0, 0.0, 0.0))

    def exact(self, pose) -> np.ndarray:
        return np.array(self.hull.restoring_load(tuple(pose), self.g_centre, self.mass))

    def tabulated(self, pose) -> np.ndarray:
        return np.array(self.table.load(*pose))


@pytest.fixture(scope="module")
def box() -> Case:
    return Case(box_mesh(), Z_G_BOX)


@pytest.fixture(scope="module")
def ship() -> Case:
    """The generated reference hull at its defaults: 2 m panels, 9,464 of them."""
    return Case(generate_hull(), Z_G_SHIP)


@pytest.fixture(params=["box", "ship"])
def case(request) -> Case:
    return request.getfixturevalue(request.param)


def test_default_grid_covers_the_grounding_ranges(ship):
    table = ship.table
    half = [float(a[-1] - a[len(a) // 2]) for a in table.axes]
    assert half == pytest.approx(
        (DOWN_RANGE_DRAUGHTS * ship.hull.z_keel, ROLL_RANGE, PITCH_RANGE), rel=1e-12
    )
    assert [float(a[len(a) // 2]) for a in table.axes] == [0.0, 0.0, 0.0]
    assert table.evaluations == math.prod(len(a) for a in table.axes) == 9 * 9 * 7
    assert table.potential(0.0, 0.0, 0.0) == 0.0  # measured from the equilibrium


# --- (a) small motions: the exact Hessian at the equilibrium ---------------------------------


@pytest.mark.parametrize(
    "eta",
    [(0.01, 0.0, 0.0), (0.0, 1e-3, 0.0), (0.0, 0.0, 1e-3), (-0.01, -1e-3, 1e-3)],
    ids=["heave", "roll", "pitch", "combined"],
)
def test_small_motions_follow_the_exact_stiffness(case, eta):
    """At 0.01 m and 1e-3 rad the tabulated load equals K eta, K the exact Hessian at the
    equilibrium, to 1e-3 of each component (or of K_ii x the motion where symmetry makes it
    vanish). The error is the first cell's one-sided curvature, f'''' h^2 / 12: measured
    2.6e-4 in roll (h = 0.035 rad), at most 3.1e-5 in pitch and 1e-6 in heave."""
    k = case.hull.stiffness((0.0, 0.0, 0.0), case.g_centre, case.mass)
    eta = np.array(eta)
    linear = k @ eta
    floor = np.diag(k) * np.array((0.01, 1e-3, 1e-3))
    error = np.abs(case.tabulated(eta) - linear) / np.maximum(np.abs(linear), floor)
    assert np.all(error < 1e-3), error


# --- (b) nodes and cell centres against the exact restoring ---------------------------------


def test_nodes_reproduce_the_exact_load(case):
    """At every node the table's value and gradient are the exact ones (nodal data): to
    rounding of the coefficient transform, 1e-12 of the scales (measured 1e-15)."""
    worst = np.zeros(3)
    for pose in itertools.product(*case.table.axes):
        worst = np.maximum(worst, np.abs(case.tabulated(pose) - case.exact(pose)) / case.scale)
    assert np.all(worst < 1e-12), worst


# achieved largest errors at all cell centres (the tricubic's worst points), F_z / (rho g V),
# M_phi and M_theta / (rho g V x size); the largest sit in cells where a deck edge immerses
# (the waterplane area jumps there, so the potential is only C1): box (1.3e-3, 6.3e-4, 2.2e-3)
# with size 40 m, reference hull (2.0e-3, 4.4e-4, 3.3e-3) with size 174 m. Bounds: 1.5x.
CENTRE_BOUNDS = {"box": (2.0e-3, 1.0e-3, 3.3e-3), "ship": (3.0e-3, 7.0e-4, 5.0e-3)}


@pytest.mark.parametrize("name", ["box", "ship"])
def test_cell_centres_against_the_exact_load(request, name):
    case = request.getfixturevalue(name)
    mids = [0.5 * (a[1:] + a[:-1]) for a in case.table.axes]
    worst = np.zeros(3)
    for pose in itertools.product(*mids):
        worst = np.maximum(worst, np.abs(case.tabulated(pose) - case.exact(pose)) / case.scale)
    assert np.all(worst < CENTRE_BOUNDS[name]), worst
    assert np.any(worst > 0.1 * np.array(CENTRE_BOUNDS[name]))  # the bound is not vacuous


def test_cells_around_the_equilibrium_are_much_closer(case):
    """The eight cells at the equilibrium (no edge of the hull meets the water there): at their
    centres below 1e-6 of the scales (measured 6e-10 box, 1.0e-7 reference hull)."""
    axes = case.table.axes
    worst = 0.0
    for signs in itertools.product((-0.5, 0.5), repeat=3):
        pose = [float(s * (a[len(a) // 2 + 1] - a[len(a) // 2])) for a, s in zip(axes, signs)]
        worst = max(
            worst, float(np.max(np.abs(case.tabulated(pose) - case.exact(pose)) / case.scale))
        )
    assert worst < 1e-6


def test_heel_with_bow_rise_keeps_the_coupling(ship):
    """10 deg heel with the bow lifted 2 m by a pivot about the LCF (trim 0.021 rad, heave
    -0.18 m): the table keeps all heave-heel-trim coupling, so M_phi and M_theta match the
    exact load to 1e-3 of their own size (measured 2.5e-4, 2.0e-4) and F_z to 1e-4 of the
    weight (1.1e-5). A decoupled potential PE(d, 0, theta) + PE(d, phi, 0) - PE(d, 0, 0), even
    built from exact loads, misses M_phi by 0.66 % and M_theta by 1.5 % there: more than ten
    times the table's error."""
    x_f = ship.hull.properties().x_f
    theta = 2.0 / (0.5 * 174.0 - x_f)
    down, heel = x_f * theta, math.radians(10.0)
    exact, table = ship.exact((down, heel, theta)), ship.tabulated((down, heel, theta))
    assert abs(table[0] - exact[0]) < 1e-4 * ship.weight
    table_error = np.abs(table[1:] - exact[1:])
    assert np.all(table_error < 1e-3 * np.abs(exact[1:])), (table, exact)
    trim_only, heel_only = ship.exact((down, 0.0, theta)), ship.exact((down, heel, 0.0))
    decoupled = np.array((heel_only[1], trim_only[2]))
    assert np.all(np.abs(decoupled - exact[1:]) > 10.0 * table_error), (decoupled, exact)


# --- (c) the load is the gradient of the potential --------------------------------------------

POSES = [
    (0.37, 0.123, 0.031),  # inside
    (-2.9, -0.3, 0.08),  # inside, near a corner of the box's table
    (0.3, 0.035, 0.015),  # on nodes of all three axes of the box's table
    (4.2, 0.1, -0.02),  # beyond the box's heave range (3 m)
    (-9.0, 0.5, 0.2),  # beyond all three ranges
]


@pytest.mark.parametrize("pose", POSES)
def test_load_is_the_gradient_of_the_potential(case, pose):
    """Central differences of ``potential`` (steps 1e-5 m, 1e-7 rad) give ``load`` to 1e-7
    of its size, inside the table, on nodes and in the extension beyond it (measured
    <= 3.5e-9, the differences' rounding)."""
    load = case.tabulated(pose)
    steps = (1e-5, 1e-7, 1e-7)
    gradient = np.empty(3)
    for j, step in enumerate(steps):
        plus, minus = list(pose), list(pose)
        plus[j] += step
        minus[j] -= step
        gradient[j] = (case.table.potential(*plus) - case.table.potential(*minus)) / (2 * step)
    floor = 1e-3 * case.scale  # components that vanish by symmetry
    assert np.all(np.abs(gradient - load) <= 1e-7 * np.maximum(np.abs(load), floor)), (
        gradient,
        load,
    )


def test_load_is_continuous_across_nodes_and_the_table_edge(box):
    """C1: across every node plane and the table's edges the load changes by no more than the
    stiffness times the step (a jump of the interpolation error, 1e-4 of the weight, would
    show at once)."""
    table = box.table
    base = np.array((0.37, 0.123, 0.031))
    k = np.abs(box.hull.stiffness((0.0, 0.0, 0.0), box.g_centre, box.mass)).max()
    eps = 1e-7
    for axis, nodes in enumerate(table.axes):
        for node in nodes:
            below, above = base.copy(), base.copy()
            below[axis], above[axis] = node - eps, node + eps
            jump = np.abs(box.tabulated(above) - box.tabulated(below))
            assert np.all(jump <= 10.0 * k * 2 * eps), (axis, node, jump)


def test_extension_beyond_the_table_is_quadratic_and_never_raises(box):
    """Beyond the last node the potential continues with the edge value, slope and curvature:
    exactly quadratic in the overshoot (the third difference vanishes) and C1 at the edge;
    NaN and infinities give non-finite numbers, no exception."""
    table = box.table
    edge = float(table.axes[0][-1])
    values = [table.potential(edge + s, 0.1, 0.02) for s in (0.0, 1.0, 2.0, 3.0)]
    third = values[3] - 3 * values[2] + 3 * values[1] - values[0]
    assert abs(third) < 1e-9 * abs(values[3])
    assert values[3] > values[2] > values[1] > values[0]  # still restoring, upward curving
    inside = table.load(edge - 1e-9, 0.1, 0.02)
    outside = table.load(edge + 1e-9, 0.1, 0.02)
    assert np.allclose(inside, outside, rtol=1e-6, atol=1e-9 * box.weight)
    for bad in (math.nan, math.inf, -math.inf, 1e300):
        result = table.evaluate(bad, 0.0, 0.0)
        assert len(result) == 4
    assert all(math.isnan(v) for v in table.evaluate(math.nan, 0.1, 0.0))
    assert not table.contains(edge + 0.1, 0.0, 0.0) and table.contains(edge, 0.0, 0.0)


# --- (d) energy: a free, undamped heave-roll-pitch oscillation --------------------------------


def _rk4_energy_error(load, potential, inertia, q0, dt: float, duration: float) -> float:
    """Largest |E - E0| / E0 of M q'' = -load(q) from rest at q0 with classical RK4, E =
    KE + potential; M diagonal."""
    inverse = [1.0 / m for m in inertia]

    def acceleration(q):
        return [-f * w for f, w in zip(load(*q), inverse)]

    def energy(q, v):
        return potential(*q) + 0.5 * sum(m * x * x for m, x in zip(inertia, v))

    q, v = list(q0), [0.0, 0.0, 0.0]
    e0 = energy(q, v)
    worst = 0.0
    half = 0.5 * dt
    for _ in range(int(round(duration / dt))):
        a1 = acceleration(q)
        q2 = [x + half * y for x, y in zip(q, v)]
        v2 = [x + half * y for x, y in zip(v, a1)]
        a2 = acceleration(q2)
        q3 = [x + half * y for x, y in zip(q, v2)]
        v3 = [x + half * y for x, y in zip(v, a2)]
        a3 = acceleration(q3)
        q4 = [x + dt * y for x, y in zip(q, v3)]
        v4 = [x + dt * y for x, y in zip(v, a3)]
        a4 = acceleration(q4)
        q = [x + dt / 6 * (b1 + 2 * (b2 + b3) + b4) for x, b1, b2, b3, b4 in zip(q, v, v2, v3, v4)]
        v = [x + dt / 6 * (b1 + 2 * (b2 + b3) + b4) for x, b1, b2, b3, b4 in zip(v, a1, a2, a3, a4)]
        worst = max(worst, abs(energy(q, v) - e0) / e0)
    return worst


def _componentwise_trilinear(table: RestoringTable):
    """The naive alternative: the same exact nodal loads, each component interpolated on its
    own (trilinear). No potential has this gradient."""
    axes = [a.tolist() for a in table.axes]
    nodal = np.stack(
        (table.data[..., 1, 0, 0], table.data[..., 0, 1, 0], table.data[..., 0, 0, 1]), axis=-1
    ).tolist()

    def load(*x):
        index = []
        for value, nodes in zip(x, axes):
            i = min(max(bisect_right(nodes, value) - 1, 0), len(nodes) - 2)
            index.append((i, (value - nodes[i]) / (nodes[i + 1] - nodes[i])))
        (i, s), (j, t), (k, u) = index
        out = [0.0, 0.0, 0.0]
        for di, dj, dk in itertools.product((0, 1), repeat=3):
            w = (s if di else 1 - s) * (t if dj else 1 - t) * (u if dk else 1 - u)
            node = nodal[i + di][j + dj][k + dk]
            for c in range(3):
                out[c] += w * node[c]
        return out

    return load


def test_energy_of_a_large_free_oscillation_is_conserved(box):
    """Box, diagonal mass matrix (m, m (0.35 B)^2, m (0.25 L)^2: the radii of gyration of the
    reference ship, docs/reference_cases.md §4), released from rest at 1 m heave, 0.2 rad
    roll and 0.05 rad pitch (periods 4.5, 6.1, 3.9 s; heave and roll reach into the cells
    where the potential is far from quadratic). Over 100 roll periods at dt = 0.02 s the
    energy error stays below 1e-6 (measured 2.9e-7) and falls more than 4x from dt = 0.04 s
    (measured 6.9e-6: it is RK4's, not the load's); the same nodal loads interpolated
    component by component, which is not a gradient, miss by more than 1e-4 within 10 periods
    (measured 1.7e-3, and 1.3e-2 after 100: a drift)."""
    inertia = (box.mass, box.mass * (0.35 * BOX_B) ** 2, box.mass * (0.25 * BOX_L) ** 2)
    q0 = (1.0, 0.2, 0.05)
    duration = 100 * 6.11
    table = box.table
    fine = _rk4_energy_error(table.load, table.potential, inertia, q0, 0.02, duration)
    coarse = _rk4_energy_error(table.load, table.potential, inertia, q0, 0.04, duration)
    assert fine < 1e-6, fine
    assert coarse > 4.0 * fine, (coarse, fine)
    naive = _rk4_energy_error(
        _componentwise_trilinear(table), table.potential, inertia, q0, 0.02, 61.1
    )
    assert naive > 1e-4, naive


# --- (e) the box at large heel against the exact wall-sided geometry -------------------------


def _box_exact(heel: float, heave: float, mass: float, g_centre) -> np.ndarray:
    """Trapezoid section (deck edge dry, bilge wet): see
    test_restoring_against_linear_and_exact_box.py."""
    tau = math.tan(heel)
    c, s = math.cos(heel), math.sin(heel)
    d = BOX_T + heave / c
    volume = BOX_L * BOX_B * d
    y_b = tau * BOX_B**2 / (12.0 * d)
    z_b = BOX_T - 0.5 * d - tau * tau * BOX_B**2 / (24.0 * d)
    _, y_g, z_g = g_centre
    return np.array(
        (
            G * (RHO * volume - mass),
            G * (RHO * volume * (c * y_b - s * z_b) - mass * (c * y_g - s * z_g)),
            0.0,
        )
    )


@pytest.mark.parametrize("heave", [0.0, 0.4, -0.6])
@pytest.mark.parametrize("degrees", [20.0, -20.0, 15.0, 10.0])
def test_box_at_large_heel_matches_the_exact_wedge(box, degrees, heave):
    """M_phi to 1e-3 of itself (measured <= 5.8e-4, largest at 20 deg and 0.4 m, whose cell
    reaches the deck-edge immersion), F_z to 1e-4 of the weight, M_theta zero by symmetry to
    1e-9 of the moment scale."""
    heel = math.radians(degrees)
    d = BOX_T + heave / math.cos(heel)
    assert 0.5 * BOX_B * math.tan(abs(heel)) < min(d, BOX_D - d)  # a trapezoid section
    exact = _box_exact(heel, heave, box.mass, box.g_centre)
    table = box.tabulated((heave, heel, 0.0))
    assert abs(table[1] - exact[1]) < 1e-3 * abs(exact[1]), (table, exact)
    assert abs(table[0] - exact[0]) < 1e-4 * box.weight
    assert abs(table[2]) < 1e-9 * box.scale[2]


def test_box_righting_moment_at_20_degrees_is_the_wall_sided_gz(box):
    """Upright loading, G on the centreline: M_phi = rho g V GZ with GZ = sin(phi) (GM_T +
    BM_T tan^2(phi) / 2), to 1e-4 (measured 2e-5: 20 deg is next to the 0.35 rad node)."""
    heel = math.radians(20.0)
    volume = BOX_L * BOX_B * BOX_T
    kb, bm_t, kg = BOX_T / 2.0, BOX_B**2 / (12.0 * BOX_T), BOX_T - Z_G_BOX
    gz = math.sin(heel) * (kb + bm_t - kg + 0.5 * bm_t * math.tan(heel) ** 2)
    _, m_phi, _ = box.table.load(0.0, heel, 0.0)
    assert m_phi == pytest.approx(RHO * G * volume * gz, rel=1e-4)


# --- serialisation ---------------------------------------------------------------------------


def test_state_round_trips_through_json(box):
    state = json.loads(json.dumps(box.table.to_state()))
    again = RestoringTable.from_state(state)
    for pose in POSES:
        assert again.evaluate(*pose) == box.table.evaluate(*pose)  # bit for bit
    assert again.evaluations == box.table.evaluations
    assert again.mass == box.mass and again.g_centre == tuple(box.g_centre)
    state["version"] = 99
    with pytest.raises(ValueError, match="version"):
        RestoringTable.from_state(state)
    state = box.table.to_state()
    state["data"] = state["data"][:-1]
    with pytest.raises(ValueError, match="shape"):
        RestoringTable.from_state(state)


def test_build_refuses_bad_arguments(box):
    with pytest.raises(ValueError, match="mass"):
        RestoringTable.build(box.hull, 0.0, box.g_centre, (0, 0, 0))
    with pytest.raises(ValueError, match="g_centre"):
        RestoringTable.build(box.hull, box.mass, (0.0, math.nan, 1.0), (0, 0, 0))
    with pytest.raises(ValueError, match="roll range"):
        RestoringTable.build(box.hull, box.mass, box.g_centre, (0, 0, 0), ranges=(1.0, 0.0, 0.1))
    with pytest.raises(ValueError, match="pitch fractions"):
        RestoringTable.build(
            box.hull, box.mass, box.g_centre, (0, 0, 0), fractions=((1.0,), (1.0,), (0.5, 0.2))
        )
