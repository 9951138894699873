"""The hull geometry parameters shared by every FMU that builds the hull, and the one
function that builds it (generated from the particulars, a mesh file or an offsets table).

The Seabed uses the hull for contact; ShipDynamics, with ``restoring = "nonlinear"``, for its
restoring (docs/theory.md §4, §9.10). Both declare these parameters from this tuple, so the
names, units, ranges and descriptions are one definition; the scenario loader gives both the
same values.
"""

from __future__ import annotations

import functools
import hashlib
import math
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .cache import cache_root, load_arrays, prune_entries, save_arrays
from .hull_mesh import BOW_SHAPES, STERN_SHAPES, HullMesh, generate_hull, load_mesh
from .hull_offsets import load_offsets
from .variables import SHIP_BREADTH_MAX, SHIP_DRAUGHT_MAX, Variable, parameter

#: bulb cross-sections of the generated hull (docs/theory.md §4.7)
BULB_SECTIONS = ("circle", "ellipse", "nabla")

HULL_GEOMETRY_PARAMETERS: tuple[Variable, ...] = (
    parameter(
        "hull_mesh_file",
        "",
        "1",
        "Hull panel mesh file (STL or OBJ) in the body frame (origin amidships on the centreline "
        "at the waterline, x fwd, y stbd, z down), metres times mesh_scale; absolute or relative "
        "to the working directory; empty = generate the hull from the main particulars",
    ),
    parameter(
        "mesh_scale",
        1.0,
        "1",
        "Factor from the mesh file's length unit to metres (0.001 for a file in millimetres)",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "depth",
        17.0,
        "m",
        "Moulded depth D of the generated hull: deck at body z = -(D - T); must exceed T",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "bilge_radius",
        2.0,
        "m",
        "Bilge radius of the generated hull amidships (at most min(B/2, T))",
        minimum=0.0,
        min_exclusive=True,
        maximum=SHIP_DRAUGHT_MAX,  # <= T <= the draught's maximum
    ),
    parameter(
        "stem_breadth_fraction",
        0.02,
        "1",
        "Breadth of the generated hull's flat stem plate at the FP as a fraction of B (a plate "
        "keeps the stem panels non-degenerate; on soft soil it ploughs head-on)",
        minimum=0.0,
        maximum=0.5,
        min_exclusive=True,
    ),
    parameter(
        "stem_rake_angle",
        0.0,
        "rad",
        "Rake of the generated V-bow's stem from the vertical: a straight stem line from the FP "
        "at the waterline to the keel T tan(rake) aft of it, the fore-body sections forward of "
        "that point compressed vertically onto it (0: vertical stem; with a bulb the rake cuts "
        "away the forefoot below the bulb, docs/theory.md §4.7)",
        minimum=0.0,
        maximum=1.0471975511965976,
        max_exclusive=True,
    ),
    parameter(
        "bow_shape",
        "v_bow",
        "1",
        "Bow of the generated hull: 'v_bow' (flat bottom with plane sides, Pedersen 1994 "
        "Fig. 2) or 'bulbous' (half-sphere on a cylinder forward of the FP)",
        choices=BOW_SHAPES,
    ),
    parameter(
        "stern_shape",
        "transom",
        "1",
        "Stern of the generated hull: 'transom' (flat transom, 60 % of B) or 'pointed'",
        choices=STERN_SHAPES,
    ),
    parameter(
        "bulb_radius",
        2.5,
        "m",
        "Radius of the bulb cylinder and its half-sphere nose (bow_shape = 'bulbous', "
        "bulb_section 'circle'; less than B/2 - bilge_radius)",
        minimum=0.0,
        min_exclusive=True,
        maximum=0.5 * SHIP_BREADTH_MAX,  # < B/2 <= half the breadth's maximum
    ),
    parameter(
        "bulb_length",
        5.0,
        "m",
        "Distance from the FP to the bulb nose (>= bulb_radius; bow_shape = 'bulbous')",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "bulb_centre_height",
        5.0,
        "m",
        "Height of the bulb axis above the keel line (bow_shape = 'bulbous'); at or below the "
        "bulb's half-height the bulb reaches the keel line or below it",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "mesh_resolution",
        2.0,
        "m",
        "Target panel size of the generated hull",
        minimum=0.01,
    ),
    parameter(
        "hull_offsets_file",
        "",
        "1",
        "Hull offsets table (CSV: first row waterline heights above the keel [m], first column "
        "stations from the aft perpendicular [m], cells half-breadths [m]; docs/theory.md §4.8) "
        "made into a closed mesh; empty = none (not together with hull_mesh_file)",
    ),
    parameter(
        "bulb_section",
        "circle",
        "1",
        "Cross-section of the generated bulb: 'circle' (bulb_radius), 'ellipse' or 'nabla' "
        "(bulb_half_breadth and bulb_height)",
        choices=BULB_SECTIONS,
    ),
    parameter(
        "bulb_half_breadth",
        math.nan,
        "m",
        "Half-breadth of an 'ellipse' or 'nabla' bulb section; NaN with 'circle'",
        minimum=0.0,
        min_exclusive=True,
        maximum=0.5 * SHIP_BREADTH_MAX,
        auto=True,
    ),
    parameter(
        "bulb_height",
        math.nan,
        "m",
        "Height of an 'ellipse' or 'nabla' bulb section; NaN with 'circle'",
        minimum=0.0,
        min_exclusive=True,
        maximum=SHIP_DRAUGHT_MAX,
        auto=True,
    ),
    parameter(
        "hull_lcb",
        math.nan,
        "m",
        "Longitudinal centre of buoyancy the generated hull is made to have (body x, forward "
        "positive); NaN: as the form gives it",
        minimum=-300.0,
        maximum=300.0,
        auto=True,
    ),
    parameter(
        "hull_waterplane_coefficient",
        math.nan,
        "1",
        "Waterplane coefficient A_wl / (L_wl B_wl) the generated hull is made to have; NaN: as "
        "the form gives it",
        minimum=0.0,
        min_exclusive=True,
        maximum=1.0,
        auto=True,
    ),
)

#: the particulars every hull source needs (the ship's, copied to the Seabed)
HULL_PARTICULARS = ("length_pp", "breadth", "draught", "block_coefficient")
#: every parameter a hull depends on (the key of a cache of built hulls)
HULL_KEYS = HULL_PARTICULARS + tuple(v.name for v in HULL_GEOMETRY_PARAMETERS)


def _given(x: Any) -> float | None:
    return None if isinstance(x, float) and math.isnan(x) else float(x)


def hull_key(parameters: Mapping[str, Any]) -> tuple[Any, ...]:
    """A hashable key of the hull ``parameters`` describe: the values (NaN as "nan") and the
    size and modification time of a mesh or offsets file."""
    key: tuple[Any, ...] = tuple(
        "nan" if isinstance(parameters[k], float) and math.isnan(parameters[k]) else parameters[k]
        for k in HULL_KEYS
    )
    for name in ("hull_mesh_file", "hull_offsets_file"):
        path = str(parameters[name])
        if path:
            stat = Path(path).stat() if Path(path).is_file() else None
            key += (None if stat is None else (stat.st_mtime_ns, stat.st_size),)
    return key


def build_hull_mesh(parameters: Mapping[str, Any]) -> HullMesh:
    """The hull of checked ``parameters`` (``HULL_KEYS``): the mesh file, else the offsets
    table, else generated from the particulars. Raises ValueError (``MeshFileError`` for a
    file) naming the parameter or the file."""
    p = parameters
    mesh_file, offsets_file = str(p["hull_mesh_file"]), str(p["hull_offsets_file"])
    if mesh_file and offsets_file:
        raise ValueError(
            f"hull_mesh_file = {mesh_file!r} and hull_offsets_file = {offsets_file!r}: give one "
            "hull source, not both"
        )
    if mesh_file:
        return load_mesh(
            mesh_file,
            float(p["mesh_scale"]),
            length_pp=float(p["length_pp"]),
            breadth=float(p["breadth"]),
            draught=float(p["draught"]),
        )
    if offsets_file:
        return load_offsets(
            offsets_file, length_pp=float(p["length_pp"]), draught=float(p["draught"])
        )
    return _generated_hull(p)


#: a generated hull is kept on disk, ``<cache root>/hull_meshes/<hull_cache_key>``: its
#: vertices and triangles, from which ``HullMesh`` computes the rest bit for bit. Generating
#: costs a root search on the displaced volume (0.13 s for the examples' 9 464-panel hull,
#: about 0.6 s for the soft bed's 601 008 panels) in every process that builds the hull.
HULL_CACHE_ENTRIES = 16
#: counted up when an entry's layout changes (the generator's changes change the source hash)
HULL_CACHE_FORMAT = 1
#: the generator's sources (their bytes are part of the key)
_HULL_SOURCES = Path(__file__).resolve().parent


def hull_cache_dir() -> Path:
    """``hull_meshes`` under the cache root (``cache.cache_root``)."""
    return cache_root() / "hull_meshes"


@functools.cache
def _generator_digest() -> bytes:
    digest = hashlib.sha256()
    for path in sorted(_HULL_SOURCES.glob("*.py")):
        digest.update(path.name.encode() + b"\n" + path.read_bytes())
    return digest.digest()


def hull_cache_key(parameters: Mapping[str, Any]) -> str | None:
    """SHA-256 (hex) of everything a generated hull depends on: the hull parameters, the
    source of the generator (``fmus/common``) and ``HULL_CACHE_FORMAT``; None for a hull read
    from a mesh or offsets file (read at every run: the file may change)."""
    if str(parameters["hull_mesh_file"]) or str(parameters["hull_offsets_file"]):
        return None
    digest = hashlib.sha256()
    digest.update(f"groundsim-hull-mesh-v{HULL_CACHE_FORMAT}\n".encode())
    digest.update(repr(hull_key(parameters)).encode())
    digest.update(_generator_digest())
    return digest.hexdigest()


def _content_digest(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    digest = hashlib.sha256(vertices.tobytes())
    digest.update(triangles.tobytes())
    return np.frombuffer(digest.digest(), dtype=np.uint8)


def _generated_hull(p: Mapping[str, Any]) -> HullMesh:
    """The generated hull of ``p``: read from its cache entry when there is a sound one, else
    generated and written there (an unwritable cache is no error: the mesh is returned)."""
    folder = hull_cache_dir() / hull_cache_key(p)
    if folder.is_dir():
        try:
            a = load_arrays(folder, ("vertices", "triangles", "name", "digest"))
            if np.array_equal(a["digest"], _content_digest(a["vertices"], a["triangles"])):
                return HullMesh(a["vertices"], a["triangles"], str(a["name"]))
        except (OSError, ValueError):
            pass
        shutil.rmtree(folder, ignore_errors=True)  # damaged: generated and written again
    try:
        mesh = generate_hull(
            length_pp=float(p["length_pp"]),
            breadth=float(p["breadth"]),
            draught=float(p["draught"]),
            block_coefficient=float(p["block_coefficient"]),
            depth=float(p["depth"]),
            bilge_radius=float(p["bilge_radius"]),
            bow_shape=str(p["bow_shape"]),
            stern_shape=str(p["stern_shape"]),
            bulb_radius=float(p["bulb_radius"]),
            bulb_length=float(p["bulb_length"]),
            bulb_centre_height=float(p["bulb_centre_height"]),
            resolution=float(p["mesh_resolution"]),
            stem_breadth_fraction=float(p["stem_breadth_fraction"]),
            stem_rake=float(p["stem_rake_angle"]),
            lcb=_given(p["hull_lcb"]),
            waterplane_coefficient=_given(p["hull_waterplane_coefficient"]),
            bulb_section=str(p["bulb_section"]),
            bulb_half_breadth=_given(p["bulb_half_breadth"]),
            bulb_height=_given(p["bulb_height"]),
        )
    except ValueError as error:
        raise ValueError(f"hull generation from the parameters failed: {error}") from None
    try:
        save_arrays(
            folder,
            {
                "vertices": mesh.vertices,
                "triangles": mesh.triangles,
                "name": np.array(mesh.name),
                "digest": _content_digest(mesh.vertices, mesh.triangles),
            },
        )
        prune_entries(folder.parent, HULL_CACHE_ENTRIES, folder)
    except OSError:  # no writable cache: the next process generates the hull again
        pass
    return mesh
