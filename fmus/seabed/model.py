"""The Seabed physics behind the FMU (FMI-free): hull mesh + rock contact search or soft soil.

``SeabedModel(parameters)`` builds the hull mesh once and, for a rock, its contact grid on
first use (cached per hull definition, so several instances and resets share them; a soft bed
never builds the rock's grid, which costs as much as the mesh on a fine hull). A soft bed reads
only its panel tables (``soil_panels``): a fine generated hull's are kept on disk and mapped
from the files, so a run neither generates the mesh nor holds the tables in memory.
``evaluate(eta, nu)`` returns the outputs at a pose without changing any state (the
orchestrator's direct mode calls it at every Runge-Kutta stage); ``commit(eta, nu, dt)``
accepts the pose at the end of a step and advances the history (soil loading/unloading,
acceleration estimate, soil work) and returns the outputs.

eta = (north, east, down, roll, pitch, yaw) [m, rad] (earth frame, zyx Euler angles);
nu = (u, v, w, p, q, r) [m/s, rad/s] (body frame), as the ShipDynamics outputs.
"""

from __future__ import annotations

import hashlib
import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..common.cache import cache_root, prune_entries
from ..common.frames import point_velocity, rotation_body_to_earth
from ..common.hull import build_hull_mesh, hull_cache_key, hull_key
from ..common.hull_mesh import HullMesh
from ..common.rock_geometry import Rock, rock_shape
from ..common.variables import ParameterError, check_parameters
from .contact_search import (
    CLEARANCE_NO_HULL,
    SAMPLE_DEPTH_MARGIN,
    ContactGrid,
    FlankSearch,
    Underside,
    combine_flank,
)
from .parameters import DAMPING_OUTPUTS, VARIABLES
from .pedersen1994 import Pedersen1994Soil
from .soft_soil import SoftSeabed, SoilPanels

_CACHE: OrderedDict[tuple[Any, ...], _Hull] = OrderedDict()
_CACHE_SIZE = 4
_ZERO3 = (0.0, 0.0, 0.0)


class _Hull:
    """A hull mesh and its rock contact grid, built on first use."""

    def __init__(self, mesh: HullMesh, block_size: float) -> None:
        self.mesh = mesh
        self.block_size = block_size
        self._grid: ContactGrid | None = None
        self._undersides: dict[float, Underside] = {}

    @property
    def grid(self) -> ContactGrid:
        if self._grid is None:
            self._grid = ContactGrid(self.mesh, self.block_size)
        return self._grid

    def underside(self, spacing: float) -> Underside:
        """The hull's underside height field at ``spacing`` [m] (built on first use)."""
        field = self._undersides.get(spacing)
        if field is None:
            field = self._undersides[spacing] = Underside(self.mesh, spacing)
        return field


class InitialContactError(ValueError):
    """The initial pose puts the rock inside the hull: a start no grounding can have."""


#: penetration at the initial pose [m] above which the start is refused (a contact search
#: round-off is far smaller; any real overlap far larger)
INITIAL_PENETRATION_TOLERANCE = 1e-6


@dataclass(frozen=True)
class SeabedOutputs:
    """Outputs of docs/ports.md section 2.2 at one pose (body frame vectors as numpy (3,))."""

    penetration: float
    clearance: float
    contact_point: np.ndarray
    contact_velocity: np.ndarray
    in_contact: bool
    soil_force: np.ndarray
    soil_moment: np.ndarray


#: names of the damping outputs, row by row (``parameters.DAMPING_OUTPUTS``)
DAMPING_NAMES = tuple(v.name for v in DAMPING_OUTPUTS)
_NO_DAMPING = np.zeros((6, 6))


def outputs_by_name(
    out: SeabedOutputs, soil_work: float, damping: np.ndarray = _NO_DAMPING
) -> dict[str, float | bool]:
    """The FMU's output ports (names of ``parameters.OUTPUTS``) from ``out``, ``soil_work``
    and the soil's ``damping`` matrix (``SeabedModel.damping``)."""
    (px, py, pz), (vx, vy, vz) = out.contact_point.tolist(), out.contact_velocity.tolist()
    (fx, fy, fz), (mx, my, mz) = out.soil_force.tolist(), out.soil_moment.tolist()
    return {
        "penetration": out.penetration,
        "clearance": out.clearance,
        "contact_point_x": px,
        "contact_point_y": py,
        "contact_point_z": pz,
        "contact_velocity_x": vx,
        "contact_velocity_y": vy,
        "contact_velocity_z": vz,
        "in_contact": out.in_contact,
        "soil_force_x": fx,
        "soil_force_y": fy,
        "soil_force_z": fz,
        "soil_moment_x": mx,
        "soil_moment_y": my,
        "soil_moment_z": mz,
        "soil_work": float(soil_work),
        **dict(zip(DAMPING_NAMES, np.asarray(damping, dtype=float).ravel().tolist())),
    }


def _earth_pose(eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(body-to-earth rotation, body origin in the earth frame) of a pose ``eta``."""
    rotation = rotation_body_to_earth(float(eta[3]), float(eta[4]), float(eta[5]))
    return rotation, np.array([float(eta[0]), float(eta[1]), float(eta[2])])


def build_hull(parameters: Mapping[str, Any]) -> _Hull:
    """Hull mesh (``fmus.common.hull.build_hull_mesh``) and its lazily built contact grid for
    checked ``parameters``; the last few are kept (a sweep's cases share their hull)."""
    block = float(parameters["contact_block_size"])
    key = hull_key(parameters) + ("nan" if math.isnan(block) else block,)
    cached = _CACHE.get(key)
    if cached is not None:
        _CACHE.move_to_end(key)
        return cached
    hull = _Hull(build_hull_mesh(parameters), block)
    _CACHE[key] = hull
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return hull


#: the soft bed's panel tables of the last few hulls (``soil_panels``), by cache key
_SOIL_CACHE: OrderedDict[str, SoilPanels] = OrderedDict()
#: hulls of at least this many panels keep their soft-bed tables on disk: a finer hull costs
#: about 1 s to generate and tabulate at every run, and 170 MiB while it is built
SOIL_DISK_CACHE_MIN_PANELS = 100_000
#: the newest this many hulls' tables are kept on disk (each 150 bytes a panel: 88 MiB for the
#: examples' 600k-panel hull)
SOIL_DISK_CACHE_ENTRIES = 8
#: counted up when the tables' layout changes (their formulas change the source hash)
SOIL_CACHE_FORMAT = 1
#: the source the tables are computed by beside the hull generator's (its bytes are in the key)
_SOIL_SOURCE = Path(__file__).resolve().parent / "soft_soil.py"


def soil_cache_dir() -> Path:
    """``soil_panels`` under the cache root (``fmus.common.cache.cache_root``)."""
    return cache_root() / "soil_panels"


def soil_cache_key(parameters: Mapping[str, Any]) -> str | None:
    """SHA-256 (hex) of everything a generated hull's soft-bed tables depend on: the hull's
    own key (``hull_cache_key``: its parameters and the generator's source), ``soil_strip_length``,
    the source of the tables (``soft_soil.py``) and ``SOIL_CACHE_FORMAT``; None for a hull read
    from a mesh or offsets file (built at every run: the file may change)."""
    hull = hull_cache_key(parameters)
    if hull is None:
        return None
    digest = hashlib.sha256(f"groundsim-soil-panels-v{SOIL_CACHE_FORMAT}\n{hull}\n".encode())
    digest.update(repr(float(parameters["soil_strip_length"])).encode())
    digest.update(_SOIL_SOURCE.read_bytes())
    return digest.hexdigest()


def soil_panels(parameters: Mapping[str, Any]) -> SoilPanels:
    """The soft bed's panel tables of the hull of checked ``parameters``: kept for the last few
    hulls in this process, and for a generated hull of ``SOIL_DISK_CACHE_MIN_PANELS`` or more
    on disk (``soil_cache_dir``, read back as a mapping of the files: a run then neither builds
    the mesh nor holds its tables in memory). The tables are the same bits either way."""
    key = soil_cache_key(parameters)
    cached = None if key is None else _SOIL_CACHE.get(key)
    if cached is not None:
        _SOIL_CACHE.move_to_end(key)
        return cached
    folder = None if key is None else soil_cache_dir() / key
    panels = None
    if folder is not None and folder.is_dir():
        try:
            panels = SoilPanels.load(folder)
        except (OSError, ValueError):  # damaged: built again below
            panels = None
    if panels is None:
        # from the corners alone: the mesh's areas, normals and centroids are not held beside
        # the tables (the peak of a hull's first run)
        mesh = build_hull_mesh(parameters)
        vertices, triangles = mesh.vertices, mesh.triangles
        del mesh
        panels = SoilPanels.from_corners(vertices, triangles, parameters)
        if folder is not None and panels.n_panels >= SOIL_DISK_CACHE_MIN_PANELS:
            try:
                _write_soil_cache(folder, panels)
                panels = SoilPanels.load(folder)  # the built copy's memory goes back
            except (OSError, ValueError):  # no writable cache: keep the tables in memory
                pass
    if key is not None:
        _SOIL_CACHE[key] = panels
        while len(_SOIL_CACHE) > _CACHE_SIZE:
            _SOIL_CACHE.popitem(last=False)
    return panels


def _write_soil_cache(folder: Path, panels: SoilPanels) -> None:
    """Write ``panels`` into ``folder`` (replacing a damaged one) and drop the oldest entries
    beyond ``SOIL_DISK_CACHE_ENTRIES``."""
    import shutil

    if folder.exists():
        shutil.rmtree(folder, ignore_errors=True)
    panels.save(folder)
    prune_entries(folder.parent, SOIL_DISK_CACHE_ENTRIES, folder)


class SeabedModel:
    """Rock or soft sea bed acting on a hull panel mesh; see the module docstring."""

    def __init__(self, parameters: Mapping[str, Any], mesh: HullMesh | None = None) -> None:
        p = check_parameters(VARIABLES, parameters, allow_unknown=False)
        self.parameters = p
        if p["bathymetry_file"] and p["seabed_type"] != "soft":
            raise ParameterError(
                "bathymetry_file",
                p["bathymetry_file"],
                "empty unless seabed_type = 'soft' (a chart is the soft bed's geometry)",
            )
        # Pedersen's closed-form soil model carries its own idealised bow: no hull mesh
        closed_form = p["seabed_type"] == "soft" and p["soil_model"] == "pedersen1994"
        # a soft bed reads only its panel tables (``soil_panels``), not the mesh
        tabulated = p["seabed_type"] == "soft" and not closed_form and mesh is None
        if mesh is not None:  # a hull given directly (direct mode, tests): hull parameters unused
            self._hull = _Hull(mesh, float(p["contact_block_size"]))
        else:
            self._hull = None if closed_form or tabulated else build_hull(p)
        self.mesh = None if self._hull is None else self._hull.mesh
        self._rock_grid = self._hull.grid if p["seabed_type"] == "rock" else None
        self.seabed_type = p["seabed_type"]
        is_rock = p["seabed_type"] == "rock"
        self.rock = Rock(
            p["rock_north"],
            p["rock_east"],
            p["rock_depth"],
            p["rock_tip_radius"],
            p["rock_semi_apex_angle"],
            shape=rock_shape(p) if is_rock else None,
        )
        self._tip = (self.rock.north, self.rock.east, self.rock.depth)
        #: the rock's surface samples against the hull's underside ('surface' search only)
        self.flank: FlankSearch | None = None
        if is_rock and p["rock_contact_search"] == "surface":
            spacing = float(p["contact_surface_spacing"])
            underside = self._hull.underside(spacing)
            # the rock down to a margin below the keel is all that can reach the hull
            reach = underside.keel + SAMPLE_DEPTH_MARGIN * underside.depth - self.rock.depth
            self.flank = FlankSearch(underside, self.rock.shape.samples(spacing, reach))
        self.soil: SoftSeabed | Pedersen1994Soil | None = None
        if closed_form:
            self.soil = Pedersen1994Soil(p)
        elif tabulated:
            self.soil = SoftSeabed(p, soil_panels(p))
        elif self.seabed_type == "soft":
            self.soil = SoftSeabed(p, self.mesh)
        self.soil_work = 0.0
        self._power = 0.0
        self._nu_prev: list[float] | None = None
        self._nu_dot = np.zeros(6)
        #: C = -d(soil force, moment)/d(nu) at the last committed pose (6 x 6; zero for a rock
        #: and out of contact): the ship's implicit damper
        self.damping = _NO_DAMPING
        self._jacobian = getattr(self.soil, "velocity_jacobian", None)

    @property
    def grid(self) -> ContactGrid:
        """The rock contact grid of the hull (built on first use)."""
        return self._hull.grid

    @classmethod
    def from_mesh(cls, mesh: HullMesh, **parameters: Any) -> SeabedModel:
        """A model on the given hull mesh; ``parameters`` as the FMU's (defaults otherwise)."""
        return cls(parameters, mesh=mesh)

    # --- evaluation (no state change) --------------------------------------------------
    def evaluate(
        self, eta: np.ndarray, nu: np.ndarray, nu_dot: np.ndarray | None = None
    ) -> SeabedOutputs:
        """Outputs at pose ``eta`` and velocity ``nu``; ``nu_dot`` (soft bed only) defaults to
        the backward difference of the last two committed steps."""
        north, east, down, roll, pitch, yaw = np.asarray(eta, dtype=float).tolist()
        rotation = rotation_body_to_earth(roll, pitch, yaw)
        nu = np.asarray(nu, dtype=float)
        if self.soil is None:
            return self._evaluate_rock(north, east, down, rotation, nu)
        return self._evaluate_soft(rotation, np.array([north, east, down]), nu, nu_dot)

    def _evaluate_rock(
        self, north: float, east: float, down: float, rotation: np.ndarray, nu: np.ndarray
    ) -> SeabedOutputs:
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
        tn, te, td = self._tip
        a, b, c = tn - north, te - east, td - down
        tip = (
            r00 * a + r10 * b + r20 * c,
            r01 * a + r11 * b + r21 * c,
            r02 * a + r12 * b + r22 * c,
        )
        res = self._rock_grid.query(tip, (r20, r21, r22))
        if self.flank is not None:
            res = combine_flank(res, self.flank.deepest(tip, rotation))
        # in Python floats (the same arithmetic as on the arrays, without numpy scalars)
        v = nu.tolist()
        velocity = point_velocity(v[0:3], v[3:6], res.point)
        point = np.array(res.point)
        zero = np.zeros(3)
        return SeabedOutputs(
            res.penetration, res.clearance, point, velocity, res.in_contact, zero, zero
        )

    def _evaluate_soft(
        self,
        rotation: np.ndarray,
        position: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray | None,
    ) -> SeabedOutputs:
        acc = self._nu_dot if nu_dot is None else np.asarray(nu_dot, dtype=float)
        force, moment, penetration, point, in_contact = self.soil.evaluate(
            rotation, position, nu, acc
        )
        point = np.asarray(point, dtype=float)
        clearance = (
            0.0 if in_contact else self.soil.clearance(rotation, position, CLEARANCE_NO_HULL)
        )
        velocity = point_velocity(nu[:3], nu[3:], point)
        return SeabedOutputs(
            float(penetration),
            clearance,
            point,
            velocity,
            bool(in_contact),
            np.asarray(force, dtype=float),
            np.asarray(moment, dtype=float),
        )

    def outputs(self, eta: np.ndarray, nu: np.ndarray) -> dict[str, float | bool]:
        """Every FMU output by its port name (docs/ports.md section 2.2 + ``soil_work``) at a pose,
        without changing state: the direct mode's record of what the FMU would output."""
        return outputs_by_name(self.evaluate(eta, nu), self.soil_work, self.damping)

    # --- history ------------------------------------------------------------------------
    @property
    def started(self) -> bool:
        """Whether the history has begun (``start`` or a first ``commit``)."""
        return self._nu_prev is not None

    def start(self, eta: np.ndarray, nu: np.ndarray) -> SeabedOutputs:
        """Record the initial pose as the start of the history (the FMU calls it at the end
        of initialisation); returns the outputs there. Without it the first ``commit`` starts
        the history and integrates no work over the step before it."""
        nu = np.asarray(nu, dtype=float)
        out = self.evaluate(eta, nu)
        if self.seabed_type == "rock" and out.penetration > INITIAL_PENETRATION_TOLERANCE:
            # an impossible start: the rock would tear the bottom open in the first step
            raise InitialContactError(
                f"the hull already penetrates the rock by {out.penetration:.3g} m at the initial "
                f"pose (rock tip at north {self.rock.north:g} m, east {self.rock.east:g} m, "
                f"depth {self.rock.depth:g} m): start the ship clear of the rock"
            )
        self._power = float(out.soil_force @ nu[:3] + out.soil_moment @ nu[3:])
        self._nu_prev = nu.tolist()
        self._update_damping(*_earth_pose(eta), nu, out)  # touching the soil at the start?
        return out

    def _update_damping(
        self, rotation: np.ndarray, position: np.ndarray, nu: np.ndarray, out: SeabedOutputs
    ) -> None:
        """The soil's damping matrix at the committed pose (zero without soil contact)."""
        if self._jacobian is None or not out.in_contact:
            self.damping = _NO_DAMPING
            return
        self.damping = self._jacobian(rotation, position, nu, self._nu_dot)

    def commit(self, eta: np.ndarray, nu: np.ndarray, dt: float) -> SeabedOutputs:
        """Accept the pose at the end of a step of length ``dt`` [s]: update the acceleration
        estimate, the soil history and ``soil_work``; returns the outputs at that pose."""
        nu = np.asarray(nu, dtype=float)
        if self.soil is None:
            self._nu_prev = nu.tolist()
            return self.evaluate(eta, nu)
        started = self._nu_prev is not None
        if started and dt > 0.0:
            self._nu_dot = (nu - np.array(self._nu_prev)) / dt
        rotation, position = _earth_pose(eta)  # once for the reaction, history and damping
        out = self._evaluate_soft(rotation, position, nu, None)
        power = float(out.soil_force @ nu[:3] + out.soil_moment @ nu[3:])
        if started:
            self.soil_work -= 0.5 * (self._power + power) * dt
        self._power = power
        self.soil.commit(rotation, position, nu, self._nu_dot, dt)
        self._nu_prev = nu.tolist()
        self._update_damping(rotation, position, nu, out)
        return out

    def get_state(self) -> dict[str, Any]:
        return {
            "soil_work": float(self.soil_work),
            "power": float(self._power),
            "nu_prev": None if self._nu_prev is None else [float(x) for x in self._nu_prev],
            "nu_dot": self._nu_dot.tolist(),
            "soil": None if self.soil is None else self.soil.get_state(),
            "damping": np.asarray(self.damping, dtype=float).ravel().tolist(),
        }

    def set_state(self, state: Mapping[str, Any]) -> None:
        self.soil_work = float(state["soil_work"])
        self._power = float(state["power"])
        nu_prev = state["nu_prev"]
        self._nu_prev = None if nu_prev is None else [float(x) for x in nu_prev]
        self._nu_dot = np.array(state["nu_dot"], dtype=float)
        if self.soil is not None:
            self.soil.set_state(state["soil"])
        damping = np.array(state["damping"], dtype=float).reshape(6, 6)
        self.damping = damping if damping.any() else _NO_DAMPING
