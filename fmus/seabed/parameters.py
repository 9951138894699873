"""Variables of the Seabed FMU: parameters, the 12 pose/velocity inputs, the outputs of
docs/ports.md section 2.2 plus ``soil_work``. One tuple used by the FMU adapter (modelDescription,
range checks) and the orchestrator's direct mode (``check_parameters(VARIABLES, values)``).

Defaults: the hard-grounding reference case of docs/reference_cases.md section 4 (Lpp 174 m,
B 32.2 m, T 11.0 m, Cb 0.80; rock tip 20 m ahead of the FP at north = 174/2 + 20 = 107 m,
5.0 m to starboard, 1.5 m above the keel = depth 9.5 m, tip radius 1.0 m, semi-apex 45 deg).
Depth 17.0 m and bilge radius 2.0 m are not given there: typical of a 174 m product tanker
(docs/theory.md §4.1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..common.hull import HULL_GEOMETRY_PARAMETERS
from ..common.hull_mesh import hull_mesh_bytes, hull_surface_area
from ..common.ports import damping_ports, pose_inputs
from ..common.rock_geometry import rock_parameters, rock_shape_parameters
from ..common.variables import (
    SHIP_BREADTH_MAX,
    SHIP_DRAUGHT_MAX,
    SHIP_LENGTH_MAX,
    Variable,
    boolean_output,
    parameter,
    real_output,
)
from .contact_search import (
    BLOCK_EDGES_PER_PANEL,
    MAX_AUTO_BLOCKS,
    SURFACE_SPACING,
    SURFACE_SPACING_RANGE,
)

SEABED_TYPES = ("rock", "soft")
#: what of the rock the contact search tests against the hull (docs/theory.md §4.4)
ROCK_CONTACT_SEARCHES = ("tip", "surface")

HULL_PARAMETERS: tuple[Variable, ...] = (
    parameter(
        "length_pp",
        174.0,
        "m",
        "Length between perpendiculars Lpp (hull generation; extent check of a mesh file)",
        minimum=0.0,
        min_exclusive=True,
        maximum=SHIP_LENGTH_MAX,
    ),
    parameter(
        "breadth",
        32.2,
        "m",
        "Moulded breadth B (hull generation; extent check of a mesh file)",
        minimum=0.0,
        min_exclusive=True,
        maximum=SHIP_BREADTH_MAX,
    ),
    parameter(
        "draught",
        11.0,
        "m",
        "Draught T at even keel: the keel lies at body z = T (hull generation; mesh check)",
        minimum=0.0,
        min_exclusive=True,
        maximum=SHIP_DRAUGHT_MAX,
    ),
    parameter(
        "block_coefficient",
        0.80,
        "1",
        "Block coefficient Cb = displaced volume / (Lpp B T) of the generated hull",
        minimum=0.4,
        maximum=0.95,
    ),
    *HULL_GEOMETRY_PARAMETERS,
    parameter(
        "contact_block_size",
        math.nan,
        "m",
        "Edge of the cubic sub-blocks of the contact search grid (Taimuri et al. 2022); "
        "NaN = 3 mean panel edge lengths",
        minimum=0.0,
        min_exclusive=True,
        auto=True,
    ),
)

ROCK_PARAMETERS: tuple[Variable, ...] = (
    parameter(
        "seabed_type",
        "rock",
        "1",
        "Kind of sea bed: 'rock' (rigid rock of rock_shape, outputs penetration for the "
        "BottomStructure) or 'soft' (Pedersen 1994 soil reaction as soil_force/soil_moment)",
        choices=SEABED_TYPES,
    ),
    parameter("rock_north", 107.0, "m", "Rock tip position, north (earth frame)"),
    parameter("rock_east", 5.0, "m", "Rock tip position, east (earth frame)"),
    parameter(
        "rock_depth",
        9.5,
        "m",
        "Depth of the rock tip below still water",
        minimum=0.0,
        min_exclusive=True,
    ),
    *rock_parameters(
        "Radius R_r of the rock's rounded (spherical) tip (apex curvature radius of a "
        "paraboloid, edge radius of a truncated cone, crest radius of a ridge)",
        "Semi-apex angle phi_r of the rock cone (vertical axis; flank angle from the vertical "
        "of a truncated cone or a ridge)",
    ),
    *rock_shape_parameters(),
    parameter(
        "rock_contact_search",
        "surface",
        "1",
        "'surface': the rock's whole surface, sampled, against the hull's underside, and the "
        "tip's vertical exactly (a flank on the bilge or the side shell is found); 'tip': "
        "contact on the vertical through the rock tip only (Taimuri et al. 2022; the "
        "reference cases)",
        choices=ROCK_CONTACT_SEARCHES,
    ),
    parameter(
        "contact_surface_spacing",
        SURFACE_SPACING,
        "m",
        "Spacing of the rock's surface samples and of the hull-underside height field of "
        "rock_contact_search = 'surface'",
        minimum=SURFACE_SPACING_RANGE[0],
        maximum=SURFACE_SPACING_RANGE[1],
    ),
)

from .pedersen1994 import PEDERSEN1994_PARAMETERS  # noqa: E402  (the second soil model)
from .soft_soil import SOIL_PARAMETERS  # noqa: E402  (the soil model's parameters)

#: the 12 pose/velocity outputs of ShipDynamics, same names (fmus.common.ports)
INPUTS: tuple[Variable, ...] = pose_inputs()
INPUT_NAMES = tuple(v.name for v in INPUTS)

OUTPUTS: tuple[Variable, ...] = (
    real_output(
        "penetration",
        "m",
        "Penetration of the rock tip into the hull along the vertical (>= 0; 0 without "
        "contact; rock_contact_search = 'surface': the larger of that and the deepest vertical "
        "overlap of the rock surface with the hull's underside); soft bed: largest depth of a "
        "hull panel centroid below the bed surface",
    ),
    real_output(
        "clearance",
        "m",
        "Vertical distance from the rock tip up to the hull when not in contact (0 in contact; "
        "1000 m when no hull lies on the vertical); soft bed: height of the lowest hull vertex "
        "above the bed surface",
    ),
    real_output(
        "contact_point_x", "m", "Contact point on the hull surface, body x (rock: intersection)"
    ),
    real_output("contact_point_y", "m", "Contact point on the hull surface, body y"),
    real_output("contact_point_z", "m", "Contact point on the hull surface, body z"),
    real_output(
        "contact_velocity_x",
        "m/s",
        "Velocity v + omega x r of the hull material point at the contact point, body x",
    ),
    real_output("contact_velocity_y", "m/s", "Contact point velocity v + omega x r, body y"),
    real_output("contact_velocity_z", "m/s", "Contact point velocity v + omega x r, body z"),
    boolean_output("in_contact", "Whether the hull touches the sea bed (rock tip inside hull)"),
    real_output("soil_force_x", "N", "Soil reaction on the hull, body x (zero for rock)"),
    real_output("soil_force_y", "N", "Soil reaction on the hull, body y (zero for rock)"),
    real_output("soil_force_z", "N", "Soil reaction on the hull, body z (zero for rock)"),
    real_output(
        "soil_moment_x", "N.m", "Soil reaction moment about the body origin, body x (zero for rock)"
    ),
    real_output(
        "soil_moment_y", "N.m", "Soil reaction moment about the body origin, body y (zero for rock)"
    ),
    real_output(
        "soil_moment_z", "N.m", "Soil reaction moment about the body origin, body z (zero for rock)"
    ),
    real_output(
        "soil_work",
        "J",
        "Energy absorbed by the soil, -integral of (F_soil . v + M_soil . omega) dt "
        "(trapezoidal rule over the committed steps; 0 for rock)",
    ),
)
#: the soil reaction's damping matrix C = -d(soil force, moment)/d(nu) at the committed pose
#: (docs/theory.md §5.8): the ship integrates the stiff pore-pressure damper with itself
#: instead of holding the force over the step (either soil model's; zero for a rock and out of
#: contact). After the other outputs: every earlier variable keeps its value reference.
DAMPING_OUTPUTS: tuple[Variable, ...] = tuple(
    real_output(
        name,
        unit,
        f"soil reaction damping -d {name.split('_')[2]} / d {name.split('_')[3]} at the last "
        "committed pose (body frame; feeds the ship's external_damping of the same ending)",
    )
    for name, unit in damping_ports("soil_damping")
)
OUTPUTS = OUTPUTS + DAMPING_OUTPUTS
OUTPUT_NAMES = tuple(v.name for v in OUTPUTS)

PARAMETERS: tuple[Variable, ...] = (
    HULL_PARAMETERS + ROCK_PARAMETERS + tuple(SOIL_PARAMETERS) + PEDERSEN1994_PARAMETERS
)
VARIABLES: tuple[Variable, ...] = PARAMETERS + INPUTS + OUTPUTS


# --- memory estimate ------------------------------------------------------------------------
# What the Seabed builds on its hull, added to the mesh's own cost (``hull_mesh.hull_mesh_bytes``),
# so that a scenario asking for more memory than there is can be refused before anything is
# built. Bytes measured with tracemalloc (numpy 2, 64-bit) on the reference ship's hulls of
# 9 000 to 550 000 panels, with automatic and given contact block sizes of 0.25 to 10 m.

#: soft bed: the soil model's per-panel tables (strip order, corner offsets, panel table) at
#: their peak while built (162 to 187 measured at 140 000 to 390 000 panels since they are
#: written in passes; 242 in whole-array passes, 460 before the tables stopped copying the
#: centroids; a run that finds them on disk builds neither them nor the mesh)
SOIL_BYTES_PER_PANEL = 190
# The grid constants are least-squares fits (relative error) of the contact grid's peak and of
# what it keeps, over 27 builds (9 464 to 284 568 panels, automatic and given block sizes of
# 0.25 to 10 m), each raised by 10 %: the estimates are 0.94-1.29 (peak) and 1.03-1.23 (kept)
# times every measured figure.
#: rock: bytes at the grid build's peak per occupied block (its panel set and its key), per
#: panel listed in one block (its index, and the binning's arrays) and per panel (the ray
#: test's bounding spheres and corner rows, the binning's corner coordinates and block index
#: ranges; a block makes the Python tuples of its exact test on its first ray: not counted)
GRID_PEAK_BYTES = (290, 105, 360)
#: ... and what the built grid keeps, per block, per listed panel and per panel
GRID_KEPT_BYTES = (270, 18, 97)
#: occupied blocks ~ (a + b x panel edge / block edge) x hull surface / block edge^2: 1.5 for
#: blocks larger than the panels, up to 2.5 for blocks a sixth of a panel (a slanted panel's
#: bounding box reaches more blocks than the surface crosses)
GRID_BLOCKS_PER_AREA = (1.5, 0.15)
#: panel-in-block entries ~ (a + b x min(panel edge / block edge, 3)) x panels x
#: (panel edge / block edge + 1)^2 (1.4 to 2.5 times the last two measured)
GRID_ENTRIES_FACTOR = (1.45, 0.4)
#: rock, rock_contact_search = 'surface': kept per node of the hull's underside height field,
#: its 8 bytes and the flank search's table of bilinear cells (32 bytes per cell, padded by the
#: rock samples' reach: 88 measured with the reference rock at 0.1 and 0.25 m)
UNDERSIDE_BYTES_PER_NODE = 88
#: ... its peak per node while built (186 measured at 0.1 m)
UNDERSIDE_PEAK_BYTES_PER_NODE = 190
#: ... and the least peak whatever the spacing: the (panel, node) chunks of the rasterisation
#: and the panel corner array (38.5 MB at 9 464 panels, 52.9 MB at 98 448, measured)
UNDERSIDE_CHUNK_BYTES = (37.0e6, 162.0)


@dataclass(frozen=True)
class MeshEstimate:
    """Estimated memory of a Seabed's hull (``estimated_mesh_bytes``).

    ``panels``: triangles of the mesh; ``mesh_bytes``: peak while the mesh is generated or
    read; ``contact_bytes``: the rock contact grid (and the underside height field of the
    whole-surface search) or the soft soil's tables built on it;
    ``total_bytes``: the peak of the whole build; ``block_size`` [m] and ``blocks``: the rock
    contact grid's block edge and occupied blocks (0 on a soft bed)."""

    panels: int
    mesh_bytes: float
    contact_bytes: float
    total_bytes: float
    block_size: float = 0.0
    blocks: float = 0.0


def estimated_mesh_bytes(parameters: Mapping[str, Any]) -> MeshEstimate:
    """Estimated peak memory of the Seabed's hull mesh and what it builds on it for checked
    Seabed ``parameters`` (the FMU's names), without building anything: the mesh, then the rock
    contact grid (``contact_search.ContactGrid``) or the soft soil's tables. Within a factor
    1.5 of the measured peak (tested)."""
    p = parameters
    panels, mesh_peak, kept = hull_mesh_bytes(p)
    length, breadth, depth = float(p["length_pp"]), float(p["breadth"]), float(p["depth"])
    area = hull_surface_area(length, breadth, depth, float(p["block_coefficient"]))
    if p["seabed_type"] == "soft":
        contact = float(SOIL_BYTES_PER_PANEL * panels)
        return MeshEstimate(panels, mesh_peak, contact, max(mesh_peak, kept + contact))
    edge = math.sqrt(2.0 * area / panels)  # leg of the mean right-isosceles panel
    bulb = float(p["bulb_length"]) if p["bow_shape"] == "bulbous" else 0.0
    extent = (length + bulb, breadth, depth)

    def grid_blocks(h: float) -> float:  # the whole grid: the bounding box padded by a block
        return math.prod(math.ceil(e / h) + 2 for e in extent)

    h = float(p["contact_block_size"])
    if not math.isfinite(h):  # as contact_search.auto_block_size
        h = BLOCK_EDGES_PER_PANEL * edge
        while grid_blocks(h) > MAX_AUTO_BLOCKS:
            h *= 1.25
    ratio = edge / h
    a, b = GRID_BLOCKS_PER_AREA
    blocks = min((a + b * ratio) * area / h**2, grid_blocks(h))
    a, b = GRID_ENTRIES_FACTOR
    entries = (a + b * min(ratio, 3.0)) * panels * (ratio + 1.0) ** 2

    def grid_bytes(per: tuple[int, int, int]) -> float:  # per block, listed panel, panel
        return per[0] * blocks + per[1] * entries + per[2] * panels

    contact = grid_bytes(GRID_PEAK_BYTES)
    if p.get("rock_contact_search") != "surface":
        return MeshEstimate(panels, mesh_peak, contact, max(mesh_peak, kept + contact), h, blocks)
    # the underside height field, built after the grid (contact_search.Underside, FlankSearch),
    # beside what the grid keeps (the grid's binning arrays are gone by then)
    grid_kept = grid_bytes(GRID_KEPT_BYTES)
    g = float(p["contact_surface_spacing"])
    nodes = ((length + bulb) / g + 5.0) * (breadth / g + 5.0)
    base, per_panel = UNDERSIDE_CHUNK_BYTES
    peak = max(UNDERSIDE_PEAK_BYTES_PER_NODE * nodes, base + per_panel * panels)
    contact = max(contact, grid_kept + max(peak, UNDERSIDE_BYTES_PER_NODE * nodes))
    return MeshEstimate(panels, mesh_peak, contact, max(mesh_peak, kept + contact), h, blocks)
