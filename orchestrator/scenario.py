"""Scenario files (TOML): what to simulate, validated before anything runs.

The format is documented in docs/scenarios.md. In short::

    title = "..."
    [master]     algorithm, macro_step, end_time, output_interval, iteration_tolerance,
                 iteration_abs_tolerance, max_iterations, order, start
    [ship]       ShipDynamics parameters by FMU name (+ optional fmu, name, start)
    [controls]   rudder_angle [rad], thrust_ratio [-]: numbers or [[t, value], ...] tables
    [seabed]     Seabed parameters (hull particulars copied from [ship] unless given)
    [structure]  fmu = "BottomStructure" | "TabulatedStructure" | "none" | "path/to.fmu"; params
    [[fmu]]      extra instances: name, fmu, parameters
    [connections] add = ["A.x -> B.y", ...], remove = [...]

Every error is a ``ScenarioError`` naming the file, the key path (``ship.breadth``), the value
and what is allowed. Parameters of the groundsim models are checked against the ``VARIABLES``
specs of their physics packages (imported lazily); a foreign FMU's against the min/max of its
modelDescription. Relative file paths (mesh, table CSV, FMU) resolve against the scenario
file's folder.
"""

from __future__ import annotations

import copy
import logging
import math
import re
import sys
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from groundsim.fmus import model_cards
from groundsim.fmus.common.hull import HULL_GEOMETRY_PARAMETERS
from groundsim.fmus.common.ports import CONTACT_SLOTS, contact_slot_name, missing_ports
from groundsim.fmus.common.rock_geometry import rock_shape
from groundsim.fmus.common.variables import ParameterError, Variable
from groundsim.orchestrator.archives import ArchiveError
from groundsim.orchestrator.coupling.algorithms import ALGORITHMS, algorithm_key
from groundsim.orchestrator.coupling.connections import (
    Connection,
    ConnectionGraph,
    CouplingError,
    Port,
)
from groundsim.orchestrator.coupling.contact_groups import BED_GROUP, group_wiring
from groundsim.orchestrator.coupling.master import load_fmu_file
from groundsim.orchestrator.coupling.time_grid import steps_per_output, whole_steps
from groundsim.orchestrator.limits import environment_limit
from groundsim.orchestrator.loading_condition import (
    LOADING_KEYS,
    LoadingError,
    check_source,
    hull_loading,
    scenario_record,
)
from groundsim.orchestrator.ssd import InteropError, extract_fmus, is_ssp, read_ssd

log = logging.getLogger("groundsim.scenario")

#: the hull parameters ShipDynamics and the Seabed share (``_share_hull``)
HULL_GEOMETRY_NAMES = tuple(v.name for v in HULL_GEOMETRY_PARAMETERS)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: scenario section -> default model identifier
ROLE_MODELS = {"ship": "ShipDynamics", "seabed": "Seabed", "structure": "BottomStructure"}
#: parameters filled from another role's value unless given: (role, name) -> (role, name)
ALIASES = {("structure", "hull_breadth"): ("ship", "breadth")}
#: ShipDynamics inputs set from [controls]
CONTROLS = ("rudder_angle", "thrust_ratio")
ALGORITHM_NAMES = tuple(ALGORITHMS)

MASTER_KEYS = {
    "algorithm": "coupling algorithm: " + ", ".join(ALGORITHM_NAMES),
    "macro_step": "communication step [s] > 0",
    "end_time": "simulated time [s] > 0",
    "output_interval": "recording interval [s], a whole multiple of macro_step",
    "iteration_tolerance": "relative tolerance of iterative-gauss-seidel [-]",
    "iteration_abs_tolerance": "absolute tolerance of iterative-gauss-seidel",
    "max_iterations": "iteration cap of iterative-gauss-seidel",
    "order": "explicit execution order (list of instance names)",
    "start": "instance the topological execution order starts from",
    "direct_coupling": "direct mode's coupling: every_stage (reference) or macro_step",
}
#: direct mode's couplings (``coupling.direct``)
DIRECT_COUPLINGS = ("every_stage", "macro_step")
MASTER_DEFAULTS: dict[str, Any] = {
    "algorithm": "gauss-seidel",
    "macro_step": 0.02,
    "end_time": 40.0,
    "iteration_tolerance": 1e-6,
    "iteration_abs_tolerance": 1e-9,
    "max_iterations": 10,
}
#: keys of an FMU section that are not parameters
RESERVED = ("fmu", "name", "start")
TOP_KEYS = (
    "title",
    "description",
    "master",
    "ship",
    "controls",
    "seabed",
    "structure",
    "fmu",
    "connections",
)


#: most macro steps of one run: at the measured 0.2 ms per macro step of the reference system
#: (docs/scenarios.md, Performance) 1e9 steps take about 55 hours; more is a slip (an end time
#: in milliseconds, a step in seconds meant as milliseconds), not a plan
MAX_MACRO_STEPS = 10**9
#: default of GROUNDSIM_MAX_OUTPUT_BYTES: the recorded time series is held in memory (8 bytes a
#: value) until it is written; 4 GiB is a quarter of a 16 GiB workstation, leaving room for
#: the FMUs, the CSV writer and a sweep's other workers
DEFAULT_MAX_OUTPUT_BYTES = 4 * 2**30
#: default of GROUNDSIM_MAX_MESH_BYTES: the peak memory of one Seabed's hull mesh and contact
#: grid (or soil tables), estimated by ``fmus.seabed.parameters.estimated_mesh_bytes``; the same
#: quarter of a 16 GiB workstation (the default mesh_resolution 2 m needs about 7 MiB)
DEFAULT_MAX_MESH_BYTES = 4 * 2**30


class ScenarioError(ValueError):
    """A scenario that cannot run; the message names file, key path, value and what is allowed."""


@dataclass
class MasterSettings:
    algorithm: str = "gauss-seidel"
    macro_step: float = 0.02
    end_time: float = 40.0
    output_interval: float = 0.02
    iteration_tolerance: float = 1e-6
    iteration_abs_tolerance: float = 1e-9
    max_iterations: int = 10
    order: list[str] | None = None
    start: str | None = None
    direct_coupling: str = "every_stage"

    def algorithm_options(self) -> dict[str, Any]:
        if self.algorithm != "iterative-gauss-seidel":
            return {}
        return {
            "rtol": self.iteration_tolerance,
            "atol": self.iteration_abs_tolerance,
            "max_iterations": self.max_iterations,
        }


@dataclass
class FmuSpec:
    """One FMU instance of a scenario."""

    name: str  #: instance name (column prefix in the results)
    model: str  #: model identifier ("ShipDynamics", ...), or the foreign FMU's identifier
    role: str | None  #: "ship" | "seabed" | "structure" | None for extra instances
    section: str  #: key path prefix for messages ("ship", "fmu[1]")
    fmu_path: Path | None = None  #: a foreign FMU file, or None for our model (built)
    parameters: dict[str, Any] = field(default_factory=dict)  #: given (and copied) values
    complete: dict[str, Any] = field(default_factory=dict)  #: every parameter, checked
    start_values: dict[str, Any] = field(default_factory=dict)  #: input start values
    tables: dict[str, tuple[list[float], list[float]]] = field(default_factory=dict)
    #: name -> Variable of every parameter, input and output (specs or modelDescription)
    variables: dict[str, Variable] = field(default_factory=dict, repr=False)


@dataclass(frozen=True)
class RockContact:
    """One rock of ``[[seabed.rock]]``: its Seabed and structural instances and the ship's
    contact slot they feed (``coupling.contact_groups``)."""

    rock: int  #: 1-based position in [[seabed.rock]]
    seabed: str  #: instance name of the rock's Seabed
    structure: str  #: instance name of its structural model
    slot: int  #: the ship's contact slot (``fmus.common.ports.contact_slot_name``)


@dataclass
class Scenario:
    """A validated scenario. ``ship``/``seabed``/``structure`` are complete parameter dicts
    (of the first instance in each role: with several rocks, the first rock's or the soft
    bed's)."""

    path: Path | None
    title: str
    master: MasterSettings
    fmus: list[FmuSpec]
    add_connections: list[str]
    remove_connections: list[str]
    controls: dict[str, Any]
    data: dict[str, Any]  #: the raw TOML data (for ``with_values``)
    default_wiring: bool = True  #: [connections] default: start from the port-derived wiring
    #: the hydrostatics used, for run.json (``loading_condition``; None without a ship)
    hydrostatics: dict[str, Any] | None = None
    #: the rocks of [[seabed.rock]] (empty for the single rock of the rock_* keys)
    rocks: list[RockContact] = field(default_factory=list)
    #: the wiring the scenario makes itself (several contacts, ``coupling.contact_groups``;
    #: a soft bed's damping to the ship), applied before the scenario's own [connections]
    contact_remove: list[str] = field(default_factory=list)
    contact_add: list[str] = field(default_factory=list)

    @property
    def connections_to_remove(self) -> list[str]:
        """Connections removed from the default wiring: the contacts' then [connections]'."""
        return [*self.contact_remove, *self.remove_connections]

    @property
    def connections_to_add(self) -> list[str]:
        """Connections added: the contacts' then [connections]'."""
        return [*self.contact_add, *self.add_connections]

    def role(self, role: str) -> FmuSpec | None:
        for spec in self.fmus:
            if spec.role == role:
                return spec
        return None

    def instance(self, name: str) -> FmuSpec:
        for spec in self.fmus:
            if spec.name == name:
                return spec
        raise KeyError(f"no instance {name!r}; instances: {', '.join(s.name for s in self.fmus)}")

    @property
    def ship(self) -> dict[str, Any]:
        spec = self.role("ship")
        return dict(spec.complete) if spec else {}

    @property
    def seabed(self) -> dict[str, Any]:
        spec = self.role("seabed")
        return dict(spec.complete) if spec else {}

    @property
    def structure(self) -> dict[str, Any]:
        spec = self.role("structure")
        return dict(spec.complete) if spec else {}

    @property
    def water_depth(self) -> float | None:
        """The ship's ``water_depth`` [m], or None for deep water (NaN or no such parameter)."""
        depth = self.ship.get("water_depth", math.nan)
        return None if math.isnan(depth) else float(depth)

    @property
    def base_dir(self) -> Path:
        return self.path.parent if self.path else Path.cwd()

    def with_values(self, values: Mapping[str, Any] | None = None, **kw: Any) -> Scenario:
        """A new validated scenario with ``{"ship.initial_surge_velocity": 4.0, ...}`` changed.

        Keys are dotted key paths; ``fmu[2].x`` addresses the third [[fmu]] entry.
        A value of ``None`` removes the key (back to the default).
        """
        data = copy.deepcopy(self.data)
        for key, value in {**(values or {}), **kw}.items():
            set_key_path(data, key, value)
        return parse_scenario(data, self.path)


# --- loading -------------------------------------------------------------------------------------
def load_scenario(path: Path | str) -> Scenario:
    """Read and validate a TOML scenario file (UTF-8), an SSP 1.0 archive (``.ssp``) or a
    bare ``.ssd`` beside the files it names."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError(f"{p}: scenario file not found")
    if is_ssp(p) or p.suffix.lower() == ".ssd":
        try:
            data = ssp_scenario_data(p)
        except (InteropError, ArchiveError, zipfile.BadZipFile, OSError) as error:
            text = str(error)
            if text.startswith(str(p.resolve().parent)):  # located already: no second name
                raise ScenarioError(text) from None
            raise ScenarioError(f"{p}: cannot read the SSP system: {text}") from None
        return parse_scenario(data, p)
    return parse_scenario(read_toml(p, "scenario file", ScenarioError), p.resolve())


def read_toml(path: Path, what: str, error: type[Exception]) -> dict[str, Any]:
    """A TOML file's data (scenario or sweep file); an unreadable file, bytes that are not UTF-8
    (a file saved as Latin-1, say) or bad TOML raise one ``error`` naming the file and the
    place."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(not_utf8_message(path, raw, exc)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None


def not_utf8_message(path: Path, raw: bytes, error: UnicodeDecodeError) -> str:
    """The message for a file that is not UTF-8: where the first bad byte is (offset, line,
    column) and, when the line is ``key = ...``, the key whose value holds it."""
    offset = error.start
    line_start = raw.rfind(b"\n", 0, offset) + 1
    line_no = raw.count(b"\n", 0, offset) + 1
    before = raw[line_start:offset].decode("utf-8", "replace")  # the line up to the bad byte
    column = len(before) + 1
    where = ""
    if "#" in before and before.count('"') % 2 == 0 and before.count("'") % 2 == 0:
        where = " in a comment"
    else:
        table = ""
        for header in reversed(raw[:line_start].decode("utf-8", "replace").splitlines()):
            match = re.match(r"\s*\[+\s*([^\]]+?)\s*\]+", header)
            if match:
                table = match.group(1).strip() + "."
                break
        key = re.match(r"\s*([A-Za-z0-9_.\-]+)\s*=", before)
        if key:
            where = f" in the value of {table}{key.group(1)}"
    utf16 = " (it looks like UTF-16)" if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else ""
    return (
        f"{path}: line {line_no}, column {column} (byte offset {offset}){where}: byte "
        f"0x{raw[offset]:02x} is not UTF-8{utf16}; allowed: UTF-8 text (TOML files are UTF-8: "
        "save the file as UTF-8)"
    )


def ssp_scenario_data(path: Path | str) -> dict[str, Any]:
    """The scenario mapping (as a TOML file would give it) equivalent to an SSP archive."""
    p = Path(path).resolve()
    ssd = read_ssd(p)
    files = extract_fmus(p, ssd)
    roles = {name: card.role for name, card in model_cards().items()}
    data: dict[str, Any] = {"title": ssd.name}
    ports = {}
    taken: set[str] = set()
    for comp in ssd.components:
        f = load_fmu_file(files[comp.name])
        ports[comp.name] = f.ports(comp.name)
        variables = f.variables()
        section: dict[str, Any] = {"fmu": str(files[comp.name]), "name": comp.name}
        start: dict[str, Any] = {}
        controls: dict[str, Any] = {}
        role = roles.get(f.identifier)
        if role in taken:
            role = None
        for name, (_, value) in comp.parameters.items():
            v = variables.get(name)
            if v is None:
                raise InteropError(f"{p}: component {comp.name} has no variable {name!r}")
            if v.causality == "input":
                (controls if role == "ship" and name in CONTROLS else start)[name] = value
            else:
                section[name] = value
        if start:
            section["start"] = start
        if controls:
            data["controls"] = controls
        if role is None:
            data.setdefault("fmu", []).append(section)
        else:
            taken.add(role)
            data[role] = section
    if "structure" not in data:
        data["structure"] = {"fmu": "none"}
    default = {str(c) for c in ConnectionGraph.default(ports).connections}
    given = {str(Connection(a, b, c, d)) for a, b, c, d in ssd.connections}
    data["connections"] = {"add": sorted(given - default), "remove": sorted(default - given)}
    master = {k: v for k, v in ssd.master.items()}
    if "macro_step" not in master and ssd.step_size:
        master["macro_step"] = ssd.step_size
    if "end_time" not in master and ssd.stop_time is not None:
        master["end_time"] = ssd.stop_time - ssd.start_time
    master.setdefault("macro_step", MASTER_DEFAULTS["macro_step"])
    master.setdefault("output_interval", master["macro_step"])
    data["master"] = master
    return data


def set_key_path(data: dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    node: Any = data
    for part in parts[:-1]:
        if part.endswith("]") and "[" in part:
            name, index = part[:-1].split("[")
            node = node.setdefault(name, [])[int(index)]
        else:
            node = node.setdefault(part, {})
    if value is None:
        node.pop(parts[-1], None)
    else:
        node[parts[-1]] = value


class _Context:
    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.where = str(path) if path else "<scenario>"

    def error(self, key: str, value: Any, allowed: str) -> ScenarioError:
        shown = "missing" if value is _MISSING else f"= {value!r}"
        return ScenarioError(f"{self.where}: {key} {shown} is invalid: {allowed}")

    def resolve(self, value: str) -> Path:
        p = Path(value).expanduser()
        if not p.is_absolute() and self.path is not None:
            p = self.path.parent / p
        return p.resolve()


_MISSING = object()


def _check_keys(ctx: _Context, table: Any, section: str, allowed: Mapping[str, Any] | list) -> None:
    if not isinstance(table, dict):
        raise ctx.error(section, table, "a table ([" + section + "])")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise ScenarioError(
            f"{ctx.where}: unknown key(s) {', '.join(f'{section}.{k}' if section else k for k in unknown)}; "
            f"allowed in {'[' + section + ']' if section else 'the top level'}: "
            + ", ".join(sorted(allowed))
        )


def _number(ctx: _Context, key: str, value: Any, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ctx.error(key, value, "a finite number" + (" > 0" if positive else ""))
    if positive and value <= 0:
        raise ctx.error(key, value, "a number > 0")
    return float(value)


def _parse_master(ctx: _Context, table: dict[str, Any]) -> MasterSettings:
    _check_keys(ctx, table, "master", MASTER_KEYS)
    m = {**MASTER_DEFAULTS, **table}
    algorithm = algorithm_key(m["algorithm"]) if isinstance(m["algorithm"], str) else None
    if algorithm not in ALGORITHMS:
        raise ctx.error("master.algorithm", m["algorithm"], "one of " + ", ".join(ALGORITHMS))
    end_time = _number(ctx, "master.end_time", m["end_time"], positive=True)
    h = _number(ctx, "master.macro_step", m["macro_step"])
    if not 0.0 < h <= end_time:
        raise ctx.error("master.macro_step", m["macro_step"], f"(0, end_time = {end_time:g}] s")
    if not math.isfinite(end_time / h):  # more steps than a float can count
        raise ctx.error("master.end_time", m["end_time"], _steps_allowed(h))
    if whole_steps(end_time, h) is None:
        raise ctx.error(
            "master.end_time", m["end_time"], f"a whole multiple of macro_step = {h:g} s"
        )
    interval = _number(ctx, "master.output_interval", m.get("output_interval", h), positive=True)
    if not math.isfinite(interval / h) or steps_per_output(interval, h) is None:
        raise ctx.error(
            "master.output_interval",
            m.get("output_interval"),
            f"a whole multiple of macro_step = {h:g} s (e.g. {h:g}, {2 * h:g}, {5 * h:g})",
        )
    rtol = _number(ctx, "master.iteration_tolerance", m["iteration_tolerance"])
    atol = _number(ctx, "master.iteration_abs_tolerance", m["iteration_abs_tolerance"])
    if rtol < 0 or atol < 0 or rtol + atol == 0:
        raise ctx.error(
            "master.iteration_tolerance",
            rtol,
            ">= 0 (with iteration_abs_tolerance >= 0, not both 0)",
        )
    iters = m["max_iterations"]
    if isinstance(iters, bool) or not isinstance(iters, int) or iters < 1:
        raise ctx.error("master.max_iterations", iters, "an integer >= 1")
    order = m.get("order")
    if order is not None and (
        not isinstance(order, list) or not all(isinstance(x, str) for x in order)
    ):
        raise ctx.error("master.order", order, "a list of instance names")
    start = m.get("start")
    if start is not None and not isinstance(start, str):
        raise ctx.error("master.start", start, "an instance name")
    coupling = m.get("direct_coupling", "every_stage")
    if coupling not in DIRECT_COUPLINGS:
        raise ctx.error("master.direct_coupling", coupling, "one of " + ", ".join(DIRECT_COUPLINGS))
    return MasterSettings(
        algorithm, h, end_time, interval, rtol, atol, iters, order, start, coupling
    )


def _steps_allowed(h: float) -> str:
    return (
        f"at most {MAX_MACRO_STEPS:.0e} macro steps per run (end_time <= "
        f"{MAX_MACRO_STEPS * h:.6g} s at macro_step = {h:g} s)"
    )


# --- resource limits ------------------------------------------------------------------------------
def resource_limit(name: str, default: int) -> int:
    """A byte limit from the environment variable ``name`` (docs/reliability.md section 2), or
    ``default`` when it is unset; a value that is not a positive number is itself an error."""
    return int(
        environment_limit(name, default, ScenarioError, allowed="a positive number of bytes")
    )


def _bytes_text(n: float) -> str:
    """``n`` bytes in binary units: ``512 MiB``, ``6.9 GiB``, ``1.5e+04 TiB``."""
    try:
        x = float(n)
    except OverflowError:
        return "more than 1e308 bytes"
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if x >= size:
            return f"{x / size:.3g} {unit}"
    return f"{x:.0f} bytes"


def _count_text(n: float) -> str:
    """A count for messages: ``9464``, ``13.7 million``, ``5e+301``."""
    if n >= 1e12:
        return f"{float(n):.3g}"
    return f"{n / 1e6:.3g} million" if n >= 1e6 else f"{n:.0f}"


def recorded_columns(specs: list[FmuSpec]) -> int:
    """Columns of the recorded time series: time, every non-String output of every instance
    and every table-driven input (what the master and the direct mode record)."""
    outputs = sum(
        1
        for s in specs
        for v in s.variables.values()
        if v.causality == "output" and v.type != "String"
    )
    return 1 + outputs + sum(len(s.tables) for s in specs)


def estimated_output_bytes(master: MasterSettings, specs: list[FmuSpec]) -> tuple[int, int, int]:
    """(rows, columns, bytes) of the time series a run records: rows = end_time /
    output_interval + 1, 8 bytes a value (an upper bound: Booleans are recorded in 4)."""
    steps = whole_steps(master.end_time, master.macro_step) or 0
    every = steps_per_output(master.output_interval, master.macro_step) or 1
    rows = steps // every + 1
    columns = recorded_columns(specs)
    return rows, columns, rows * columns * 8


def _check_resources(ctx: _Context, master: MasterSettings, specs: list[FmuSpec]) -> None:
    """Refuse, before anything is built, a run whose output buffer, step count or hull mesh
    would exceed the limits of docs/reliability.md section 2 ("Resource limits")."""
    rows, columns, need = estimated_output_bytes(master, specs)
    limit = resource_limit("GROUNDSIM_MAX_OUTPUT_BYTES", DEFAULT_MAX_OUTPUT_BYTES)
    if need > limit:
        longest = max(limit // (columns * 8) - 1, 0) * master.output_interval
        raise ctx.error(
            "master.end_time",
            master.end_time,
            f"recording {columns} columns every output_interval = {master.output_interval:g} s "
            f"is {_count_text(rows)} rows, about {_bytes_text(need)} of memory, above the limit of "
            f"{_bytes_text(limit)} (GROUNDSIM_MAX_OUTPUT_BYTES); allowed: end_time <= "
            f"{longest:.4g} s at this output_interval, or a larger output_interval",
        )
    steps = whole_steps(master.end_time, master.macro_step) or 0
    if steps > MAX_MACRO_STEPS:
        raise ctx.error(
            "master.end_time",
            master.end_time,
            f"{steps:.3g} macro steps; allowed {_steps_allowed(master.macro_step)}",
        )
    for spec in specs:
        if spec.model == "Seabed" and set(_MESH_KEYS) <= set(spec.complete):
            _check_mesh(ctx, spec)


def _check_mesh(ctx: _Context, spec: FmuSpec) -> None:
    """The Seabed's hull mesh and contact structures fit GROUNDSIM_MAX_MESH_BYTES; the message
    blames the key that sets their size and says which values of it fit."""
    from groundsim.fmus.seabed.parameters import estimated_mesh_bytes

    p = spec.complete
    estimate = estimated_mesh_bytes(p)
    limit = resource_limit("GROUNDSIM_MAX_MESH_BYTES", DEFAULT_MAX_MESH_BYTES)
    if estimate.total_bytes <= limit:
        return
    soft = p.get("seabed_type") == "soft"
    block = float(p.get("contact_block_size", math.nan))
    coarse_grid = {**p, "contact_block_size": _LARGEST_LENGTH}
    if (
        not soft
        and math.isfinite(block)
        and estimate.contact_bytes > estimate.mesh_bytes
        and estimated_mesh_bytes(coarse_grid).total_bytes <= limit  # a coarser grid would do
    ):
        key = "contact_block_size"
        what = f"its contact grid of about {_count_text(estimate.blocks)} blocks"
        smallest = _smallest_fitting(p, key, limit)  # not None: the coarse grid fits
        allowed = f"{key} >= {smallest:.2g} m (or NaN: 3 panel edges)"
    else:
        key = "hull_mesh_file" if p.get("hull_mesh_file") else "mesh_resolution"
        what = f"the hull mesh of about {_count_text(estimate.panels)} panels and its " + (
            "soil tables" if soft else "contact grid"
        )
        smallest = None if key == "hull_mesh_file" else _smallest_fitting(p, key, limit)
        if key == "hull_mesh_file":
            per_panel = estimate.total_bytes / estimate.panels
            allowed = f"a mesh of at most about {_count_text(limit / per_panel)} panels"
        elif smallest is not None:
            allowed = f"{key} >= {smallest:.2g} m for this hull"
        elif math.isfinite(block):
            allowed = "a coarser mesh_resolution with a larger contact_block_size (or NaN)"
        else:
            allowed = "a larger GROUNDSIM_MAX_MESH_BYTES (no mesh_resolution fits this limit)"
    raise ctx.error(
        f"{spec.section}.{key}",
        p[key],
        f"{what} would need about {_bytes_text(estimate.total_bytes)} of memory, above the "
        f"limit of {_bytes_text(limit)} (GROUNDSIM_MAX_MESH_BYTES); allowed: {allowed}",
    )


#: upper end of the search for a mesh resolution or block edge that fits [m] (beyond any hull)
_LARGEST_LENGTH = 1e4


def _smallest_fitting(parameters: dict[str, Any], key: str, limit: float) -> float | None:
    """The smallest value of ``key`` (a length: a finer mesh or grid needs more memory) whose
    estimate fits ``limit``, by bisection on the estimate, rounded up to 2 significant digits;
    None when not even ``_LARGEST_LENGTH`` fits."""
    from groundsim.fmus.seabed.parameters import estimated_mesh_bytes

    def fits(x: float) -> bool:
        return estimated_mesh_bytes({**parameters, key: x}).total_bytes <= limit

    lo, hi = float(parameters[key]), _LARGEST_LENGTH
    if not fits(hi):
        return None
    for _ in range(60):  # geometric bisection: 60 halvings of the log span reach 1e-10 relative
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    step = 10.0 ** (math.floor(math.log10(hi)) - 1)
    return math.ceil(hi / step) * step


# --- parameter specs ------------------------------------------------------------------------------
_SPEC_CACHE: dict[str, dict[str, Variable]] = {}


def model_variables(model: str) -> dict[str, Variable]:
    """Name -> Variable of one of our models (from its model card, FMI-free)."""
    if model not in _SPEC_CACHE:
        card = model_cards().get(model)
        if card is None:
            raise KeyError(model)
        _SPEC_CACHE[model] = {v.name: v for v in card.variables()}
    return _SPEC_CACHE[model]


def known_models() -> list[str]:
    """The model names of every groundsim FMU (one per model card)."""
    return sorted(model_cards())


@dataclass(frozen=True)
class _ForeignVariable(Variable):
    """A variable read from a foreign modelDescription (its unit may be any string)."""

    def __post_init__(self) -> None:  # no unit-table check for foreign FMUs
        pass


def foreign_variables(path: Path) -> tuple[str, dict[str, Variable]]:
    """(model identifier, name -> Variable) from a foreign FMU's modelDescription."""
    from fmpy import read_model_description

    md = read_model_description(str(path))
    if md.coSimulation is None:
        raise ValueError("it has no co-simulation interface")
    out: dict[str, Variable] = {}
    for v in md.modelVariables:
        if v.causality not in ("parameter", "input", "output"):
            continue
        unit = v.unit or (v.declaredType.unit if v.declaredType else None) or "1"
        lo = float(v.min) if v.min is not None else None
        hi = float(v.max) if v.max is not None else None
        start: Any = v.start
        if v.type == "Real" and start is not None:
            start = float(start)
        elif v.type == "Integer" and start is not None:
            start = int(start)
        elif v.type == "Boolean" and isinstance(start, str):
            start = start.strip().lower() in ("true", "1")
        out[v.name] = _ForeignVariable(
            v.name,
            v.causality,
            v.description or v.name,
            start=start,
            unit=unit,
            type=v.type if v.type in ("Real", "Integer", "Boolean", "String") else "Real",
            minimum=lo,
            maximum=hi,
        )
    return md.coSimulation.modelIdentifier, out


# --- value checks ---------------------------------------------------------------------------
def _coerce(ctx: _Context, key: str, var: Variable, value: Any) -> Any:
    """TOML value -> the variable's type (lists of numbers become blank-separated strings)."""
    if var.type == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            if isinstance(value, str) and value.strip().lower() in ("nan", "auto") and var.auto:
                return math.nan
            raise ctx.error(key, value, f"a number, allowed {var.allowed_phrase()}")
        return float(value)
    if var.type == "Integer":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ctx.error(key, value, "an integer")
        return value
    if var.type == "Boolean":
        if not isinstance(value, bool):
            raise ctx.error(key, value, "true or false")
        return value
    if isinstance(value, list) and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) for x in value
    ):
        return " ".join(f"{float(x):g}" for x in value)
    if not isinstance(value, str):
        raise ctx.error(key, value, var.allowed_text())
    return value


def _check_value(ctx: _Context, key: str, var: Variable, value: Any) -> None:
    try:
        var.check(value)
    except ParameterError as error:
        if error.reason:  # NaN or inf: say so before the range
            why = f"{error.reason}; allowed {var.allowed_phrase()}"
        elif var.type in ("Real", "Integer") and not var.choices:
            why = f"out of range; allowed {var.allowed_phrase()}{_scale_hint(var, value)}"
        else:
            why = f"allowed {error.allowed}"
        raise ScenarioError(f"{ctx.where}: {key} = {value!r} is invalid: {why}") from None
    except (TypeError, ValueError):
        raise ctx.error(key, value, var.allowed_phrase()) from None


#: a length above its upper bound by more than this factor is named a likely unit slip
#: ("looks like mm"): a slip multiplies by 100 or 1000, while a value just above the bound
#: (a 200 m breadth against 150 m) is a plausible number out of range, not millimetres
SCALE_SLIP_MIN_EXCESS = 10.0


def _scale_hint(var: Variable, value: Any) -> str:
    """' (looks like mm: ...)' when a length in metres is far above its upper bound and
    value/1000 (or /100) would be in range."""
    if var.type != "Real" or var.unit != "m" or not isinstance(value, (int, float)):
        return ""
    x = float(value)
    if var.maximum is None or not x > SCALE_SLIP_MIN_EXCESS * var.maximum:
        return ""
    for factor, unit in ((1000.0, "mm"), (100.0, "cm")):
        y = x / factor
        try:
            var.check(y)
        except ParameterError:
            continue
        return f" (looks like {unit}: {var.name} is in metres, {x:g} {unit} = {y:g} m)"
    return ""


# --- sections -------------------------------------------------------------------------------------
def _parse_fmu_section(
    ctx: _Context, table: dict[str, Any], section: str, role: str | None, default_model: str | None
) -> FmuSpec | None:
    if not isinstance(table, dict):
        raise ctx.error(section, table, "a table")
    fmu = table.get("fmu", default_model)
    if fmu is None:
        raise ctx.error(
            f"{section}.fmu",
            _MISSING,
            "a model name (" + ", ".join(known_models()) + ") or an FMU path",
        )
    if not isinstance(fmu, str) or not fmu.strip():
        raise ctx.error(f"{section}.fmu", fmu, "a model name or an FMU path")
    if fmu.strip().lower() == "none":
        extra = sorted(set(table) - {"fmu"})
        if extra:
            raise ScenarioError(
                f'{ctx.where}: [{section}] has fmu = "none" but sets {", ".join(extra)}'
            )
        return None
    fmu_path = None
    if fmu.lower().endswith(".fmu") or "/" in fmu or "\\" in fmu:
        fmu_path = ctx.resolve(fmu)
        if not fmu_path.is_file():
            raise ctx.error(f"{section}.fmu", fmu, f"an existing FMU file (looked at {fmu_path})")
        try:
            model, variables = foreign_variables(fmu_path)
        except Exception as error:
            raise ctx.error(f"{section}.fmu", fmu, f"a readable FMI 2.0 FMU ({error})") from None
    else:
        model = fmu.strip()
        try:
            variables = model_variables(model)
        except KeyError:
            raise ctx.error(
                f"{section}.fmu",
                fmu,
                "one of " + ", ".join(known_models() + ["none"]) + ", or a path to an .fmu file",
            ) from None
    name = table.get("name", model)
    if not isinstance(name, str) or not name.isidentifier():
        raise ctx.error(f"{section}.name", name, "an identifier (letters, digits, underscore)")
    params = {n: v for n, v in variables.items() if v.causality == "parameter"}
    inputs = {n: v for n, v in variables.items() if v.causality == "input"}
    spec = FmuSpec(
        name=name,
        model=model,
        role=role,
        section=section,
        fmu_path=fmu_path,
        variables=dict(variables),
    )
    for key, value in table.items():
        if key in RESERVED:
            continue
        if key not in params:
            hint = ""
            if key in inputs:
                hint = f" ({key} is an input: set its start value in {section}.start)"
            raise ScenarioError(
                f"{ctx.where}: unknown key {section}.{key}{hint}; allowed in [{section}]: "
                + ", ".join(sorted((*RESERVED, *params)))
            )
        spec.parameters[key] = _parameter_value(ctx, f"{section}.{key}", params[key], value)
    start = table.get("start", {})
    if not isinstance(start, dict):
        raise ctx.error(f"{section}.start", start, "a table of input start values")
    for key, value in start.items():
        if key not in inputs:
            raise ScenarioError(
                f"{ctx.where}: unknown key {section}.start.{key}; inputs of {model}: "
                + ", ".join(sorted(inputs))
            )
        value = _coerce(ctx, f"{section}.start.{key}", inputs[key], value)
        if isinstance(value, float) and not math.isfinite(value):
            raise ctx.error(f"{section}.start.{key}", value, "a finite number")
        spec.start_values[key] = value
    spec.complete = {n: spec.parameters.get(n, v.start) for n, v in params.items()}
    return spec


def _parameter_value(ctx: _Context, key: str, var: Variable, value: Any) -> Any:
    """A parameter's TOML value at ``key`` (``seabed.rock[1].depth``): coerced to the
    variable's type, a file name resolved against the scenario's folder (it must exist), and
    checked against the variable's range."""
    value = _coerce(ctx, key, var, value)
    if var.type == "String" and _is_file_key(var.name) and value:
        resolved = ctx.resolve(value)
        if not resolved.is_file():
            raise ctx.error(key, value, f"an existing file (looked at {resolved})")
        value = str(resolved)
    _check_value(ctx, key, var, value)
    return value


#: String parameters that name a file though their name does not end in _file or _path
_FILE_PARAMETERS = frozenset({"hydrodynamic_database"})


def _is_file_key(key: str) -> bool:
    """Whether a String parameter names a file (resolved against the scenario's folder)."""
    return key.endswith("_file") or key.endswith("_path") or key in _FILE_PARAMETERS


def _check_hydrodynamics(ctx: _Context, ship: FmuSpec | None) -> None:
    """A hydrodynamic database is read only by the potential-flow model: one given with
    ``hydrodynamics = "constant"`` would be silently unused."""
    if ship is None or ship.fmu_path is not None:
        return
    database = ship.complete.get("hydrodynamic_database", "")
    model = ship.complete.get("hydrodynamics", "constant")
    if database and model != "potential_flow":
        raise ctx.error(
            f"{ship.section}.hydrodynamic_database",
            ship.parameters.get("hydrodynamic_database", database),
            f'only with {ship.section}.hydrodynamics = "potential_flow" (it is {model!r}): '
            "the constant model does not read a database",
        )
    if model == "potential_flow":
        # radiation damping replaces them (docs/theory.md §10.4); said, not refused, so that
        # one file can be run with either model
        for name in ("damping_ratio_heave", "damping_ratio_pitch"):
            if name in ship.parameters:
                log.warning(
                    '%s: %s.%s = %g is not used with %s.hydrodynamics = "potential_flow": '
                    "radiation damping replaces it (docs/theory.md section 10.4)",
                    ctx.where,
                    ship.section,
                    name,
                    ship.parameters[name],
                    ship.section,
                )


def _parse_controls(ctx: _Context, table: dict[str, Any], ship: FmuSpec | None) -> dict[str, Any]:
    _check_keys(ctx, table, "controls", {k: None for k in CONTROLS})
    limits = {
        "rudder_angle": (-math.radians(45.0), math.radians(45.0), "rad"),
        "thrust_ratio": (-1.0, 2.0, "-"),
    }
    out: dict[str, Any] = {}
    for key, value in table.items():
        lo, hi, unit = limits[key]
        allowed = f"[{lo:g}, {hi:g}] {unit}, or a table [[t, value], ...] with increasing t"
        if isinstance(value, list):
            if not value or not all(
                isinstance(r, list)
                and len(r) == 2
                and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in r)
                for r in value
            ):
                raise ctx.error(f"controls.{key}", value, allowed)
            ts = [float(r[0]) for r in value]
            vs = [float(r[1]) for r in value]
            if any(b <= a for a, b in zip(ts, ts[1:])) or not all(lo <= v <= hi for v in vs):
                raise ctx.error(f"controls.{key}", value, allowed)
            out[key] = (ts, vs)
        else:
            x = _number(ctx, f"controls.{key}", value)
            if not lo <= x <= hi:
                raise ctx.error(f"controls.{key}", value, allowed)
            out[key] = x
    if out and ship is None:
        raise ScenarioError(f"{ctx.where}: [controls] needs a [ship]")
    if ship is not None:
        for key, value in out.items():
            if isinstance(value, tuple):
                ship.tables[key] = value
                ship.start_values[key] = value[1][0]
            else:
                ship.start_values[key] = value
    return out


def _same_parameter(var: Variable, other: Variable | None) -> bool:
    """Whether a parameter of another model is the same quantity (same name looked up, a
    parameter there too, same unit): the rule by which values travel between roles."""
    return (
        var.causality == "parameter"
        and other is not None
        and other.causality == "parameter"
        and other.unit == var.unit
    )


def _copy_shared(specs: list[FmuSpec], variables: dict[str, dict[str, Variable]]) -> None:
    """Fill parameters not given from earlier roles: same name (ship -> seabed -> structure,
    ship -> extra instances) and the explicit ``ALIASES``."""
    by_role = {s.role: s for s in specs if s.role}
    ship = by_role.get("ship")
    sources = {
        "seabed": [ship],
        "structure": [ship, by_role.get("seabed")],
        None: [ship],
    }
    for spec in specs:
        if spec.role == "ship" or spec.fmu_path is not None:
            continue
        params = variables[spec.name]
        for src in sources[spec.role]:
            if src is None:
                continue
            src_vars = src.variables
            for name, var in params.items():
                if var.causality != "parameter" or name in spec.parameters:
                    continue
                if name in HULL_GEOMETRY_NAMES and name not in src.parameters:
                    continue  # a hull key travels only when given (``_share_hull``)
                if _same_parameter(var, src_vars.get(name)) and name in src.complete:
                    spec.parameters[name] = src.complete[name]
        for (role, name), (src_role, src_name) in ALIASES.items():
            src = by_role.get(src_role)
            if spec.role == role and name in params and name not in spec.parameters and src:
                if src_name in src.complete:
                    spec.parameters[name] = src.complete[src_name]
        spec.complete = {
            n: spec.parameters.get(n, v.start)
            for n, v in params.items()
            if v.causality == "parameter"
        }


def _check_system(ctx: _Context, data: Mapping[str, Any], specs: list[FmuSpec]) -> None:
    """The roles a grounding needs are all there: a ship meets a seabed, and a rock meets a
    structure (only a soft bed's reaction acts on the ship without one)."""

    def given(section: str) -> Any:  # what the file says of a role it left empty
        table = data.get(section)
        return table.get("fmu", _MISSING) if isinstance(table, dict) else _MISSING

    by_role = {s.role: s for s in specs if s.role}
    ship, seabed = by_role.get("ship"), by_role.get("seabed")
    if ship is not None and seabed is None:
        raise ctx.error(
            "seabed",
            given("seabed"),
            "a [seabed] section: without a seabed the ship meets nothing and the run means nothing",
        )
    if seabed is not None and "structure" not in by_role:
        soft = seabed.complete.get("seabed_type") == "soft"
        if not soft:
            kind = "a rock seabed" if seabed.fmu_path is None else "a seabed FMU with a rock"
            raise ctx.error(
                "structure.fmu",
                given("structure"),
                f"a structural model: {kind} needs one, else the rock passes into the hull "
                'with no force (fmu = "none" is for a soft sea bed only, whose soil reaction '
                "acts on the ship directly)",
            )


def _check_roles(ctx: _Context, specs: list[FmuSpec]) -> None:
    """Every FMU in a role, ours or a user's, offers the ports of that role (docs/ports.md
    section 3): a missing or mis-declared port is refused here, before anything runs."""
    seabed = next((s for s in specs if s.role == "seabed"), None)
    soft = bool(seabed is not None and seabed.complete.get("seabed_type") == "soft")
    for spec in specs:
        if spec.role is None:
            continue
        ports = {
            name: (v.causality, v.type, v.unit if v.type == "Real" else "")
            for name, v in spec.variables.items()
            if v.causality in ("input", "output")
        }
        problems = missing_ports(spec.role, ports, soft_bed=soft)
        if problems:
            source = spec.fmu_path or spec.model
            raise ScenarioError(
                f"{ctx.where}: [{spec.section}] {source} cannot be the {spec.role}: "
                + "; ".join(problems)
                + f" (the {spec.role} role's ports: docs/ports.md section 3)"
            )


def _sanity(ctx: _Context, specs: list[FmuSpec]) -> None:
    """Checks a user needs beyond the per-parameter ranges."""
    for spec in specs:
        p = spec.complete
        if spec.model == "ShipDynamics":
            u = p.get("initial_surge_velocity", 0.0)
            if u < 0:
                raise ctx.error(
                    f"{spec.section}.initial_surge_velocity",
                    u,
                    "a speed >= 0 m/s (a negative surge speed sails the ship astern, away from "
                    "the grounding; give the speed ahead)",
                )
            if set(_MASS_KEYS) <= set(p):
                _check_mass(ctx, spec)
            if {"length_pp", "breadth", "draught"} <= set(p):
                if not p["breadth"] < p["length_pp"]:
                    raise ctx.error(
                        f"{spec.section}.breadth",
                        p["breadth"],
                        f"less than length_pp = {p['length_pp']:g} m",
                    )
                if not p["draught"] < p["breadth"]:
                    raise ctx.error(
                        f"{spec.section}.draught",
                        p["draught"],
                        f"less than breadth = {p['breadth']:g} m",
                    )
        if spec.model == "Seabed" and p.get("seabed_type") == "rock":
            d = p.get("rock_depth")
            if d is not None and not d > 0:
                raise ctx.error(
                    f"{spec.section}.rock_depth",
                    d,
                    "> 0 m: the rock tip must be below the still-water surface (depth positive down)",
                )
            if "rock_shape" in p:
                _check_rock_shape(ctx, spec)


def _check_rock_shape(ctx: _Context, spec: FmuSpec) -> None:
    """The rock shape's own checks (a paraboloid's tip radius, a mesh file that is closed),
    made before anything runs, blaming the scenario key."""
    try:
        rock_shape(spec.complete)
    except ParameterError as error:
        allowed = error.allowed if error.reason is None else f"{error.reason}; {error.allowed}"
        raise ctx.error(f"{spec.section}.{error.name}", error.value, allowed) from None


#: ship.water_depth and the soft bed's depths under the ship at the start agree within this
#: fraction of the depth (a depth typed to three significant digits; docs/theory.md §3.12)
SOFT_BED_DEPTH_TOLERANCE = 0.01


def _check_water_depth(ctx: _Context, specs: list[FmuSpec]) -> None:
    """``ship.water_depth`` (NaN: deep water) against the ship and the bed: deeper than the keel
    at the initial pose (the FMU's own check, ``check_water_depth``), no shallower than a
    rock's tip (the rock stands on the bed), and for a soft bed within its depths under the
    ship at the start (docs/theory.md §3.12)."""
    from groundsim.fmus.ship_dynamics.hydrodynamics import (
        SHALLOW_WATER_MIN_DEPTH_RATIO,
        check_water_depth,
    )

    ship = next((s for s in specs if s.role == "ship"), None)
    if ship is None or ship.fmu_path is not None or "water_depth" not in ship.complete:
        return
    p = ship.complete
    h = float(p["water_depth"])
    if math.isnan(h):
        return
    key = f"{ship.section}.water_depth"
    try:
        check_water_depth(p)
    except ParameterError as error:
        raise ctx.error(key, h, f"allowed {error.allowed}") from None
    if h < SHALLOW_WATER_MIN_DEPTH_RATIO * p["draught"]:
        log.warning(
            "%s: %s = %g m is %.3g draughts, below the %g of the shallow-water corrections' "
            "range: they are evaluated at %g draughts (docs/theory.md section 3.12)",
            ctx.where,
            key,
            h,
            h / p["draught"],
            SHALLOW_WATER_MIN_DEPTH_RATIO,
            SHALLOW_WATER_MIN_DEPTH_RATIO,
        )
    seabeds = [
        s
        for s in specs
        if s.role == "seabed" and s.fmu_path is None and s.model == ROLE_MODELS["seabed"]
    ]
    for rock in seabeds:  # every rock: the first, or each of [[seabed.rock]]
        if rock.complete.get("seabed_type") != "rock":
            continue
        tip = float(rock.complete["rock_depth"])
        if tip > h:
            where = f"{rock.section}.depth" if rock.section != "seabed" else "seabed.rock_depth"
            raise ctx.error(
                key,
                h,
                f"allowed >= {where} = {tip:g} m: the rock stands on the bed, so its tip is "
                "no deeper than the water",
            )
    seabed = next((s for s in specs if s.role == "seabed"), None)
    if seabed is None or seabed.fmu_path is not None or seabed.model != ROLE_MODELS["seabed"]:
        return
    bed = seabed.complete
    if bed.get("seabed_type") == "soft":
        lo, hi = _soft_bed_depths_under_ship(p, _soft_bed(bed))
        allowed_lo = lo * (1.0 - SOFT_BED_DEPTH_TOLERANCE)
        allowed_hi = hi * (1.0 + SOFT_BED_DEPTH_TOLERANCE)
        if not allowed_lo <= h <= allowed_hi:
            raise ctx.error(
                key,
                h,
                f"allowed [{allowed_lo:.4g}, {allowed_hi:.4g}] m: the soft bed's depths under "
                f"the ship at the start ({lo:.4g} to {hi:.4g} m at the corners of its "
                f"length_pp x breadth footprint) +-{100 * SOFT_BED_DEPTH_TOLERANCE:g} %",
            )


#: points per side of the ship's waterplane rectangle at which a chart's depths are sampled
#: for the water-depth check (a chart is not monotone: its extremes may lie inside)
CHART_FOOTPRINT_SAMPLES = 41


def _soft_bed(bed: Mapping[str, Any]) -> Any:
    """The soft bed's geometry of complete Seabed parameters (the chart or the bilinear
    slope, as the FMU builds it)."""
    from groundsim.fmus.seabed.soft_soil import build_bed

    return build_bed(bed)


def _soft_bed_depths_under_ship(ship: Mapping[str, Any], bed: Any) -> tuple[float, float]:
    """(shallowest, deepest) depth [m] of the soft bed ``bed`` under the ship's waterplane
    rectangle (length_pp x breadth about the initial position and heading): the bilinear
    slope's depth is monotone in one horizontal direction, so its extremes are at the
    rectangle's corners; a chart is sampled on a CHART_FOOTPRINT_SAMPLES^2 grid of it."""
    from groundsim.fmus.seabed.bathymetry import BilinearSlope

    psi = float(ship["initial_yaw"])
    c, s = math.cos(psi), math.sin(psi)
    n0, e0 = float(ship["initial_north"]), float(ship["initial_east"])
    half_l, half_b = 0.5 * float(ship["length_pp"]), 0.5 * float(ship["breadth"])
    if isinstance(bed, BilinearSlope):
        depths = [
            float(bed.depth(n0 + x * c - y * s, e0 + x * s + y * c))
            for x in (-half_l, half_l)
            for y in (-half_b, half_b)
        ]
        return min(depths), max(depths)
    import numpy as np

    n = CHART_FOOTPRINT_SAMPLES
    x, y = np.meshgrid(np.linspace(-half_l, half_l, n), np.linspace(-half_b, half_b, n))
    chart_depths = np.asarray(bed.depth(n0 + x * c - y * s, e0 + x * s + y * c))
    return float(chart_depths.min()), float(chart_depths.max())


def _check_chart(ctx: _Context, specs: list[FmuSpec]) -> None:
    """A soft bed's chart (``bathymetry_file``): readable, not together with slope keys away
    from their defaults, not with the closed-form soil model, and the ship starting on it."""
    seabed = next((s for s in specs if s.role == "seabed"), None)
    if seabed is None or seabed.fmu_path is not None or seabed.model != ROLE_MODELS["seabed"]:
        return
    bed = seabed.complete
    path = bed.get("bathymetry_file") or ""
    if not path:
        return
    key = f"{seabed.section}.bathymetry_file"
    if bed.get("seabed_type") != "soft":
        raise ctx.error(key, path, 'empty unless seabed_type = "soft" (a chart is a soft bed)')
    if bed.get("soil_model") == "pedersen1994":
        raise ctx.error(
            key, path, 'empty with soil_model = "pedersen1994" (its closed form needs the slope)'
        )
    from groundsim.fmus.seabed.soft_soil import SLOPE_PARAMETER_NAMES

    given = sorted(k for k in SLOPE_PARAMETER_NAMES if k in seabed.parameters)
    if given:
        raise ScenarioError(
            f"{ctx.where}: {key} = {path!r} replaces the bilinear slope: remove "
            + ", ".join(f"{seabed.section}.{k}" for k in given)
            + " (unused with a chart)"
        )
    try:
        chart = _soft_bed(bed)
    except ParameterError as error:
        raise ScenarioError(f"{ctx.where}: {key}: {error}") from None
    ship = next((s for s in specs if s.role == "ship"), None)
    if ship is None or ship.fmu_path is not None:
        return
    n0 = float(ship.complete.get("initial_north", 0.0))
    e0 = float(ship.complete.get("initial_east", 0.0))
    if not chart.contains(n0, e0):
        (n_lo, n_hi), (e_lo, e_hi) = chart.north_range, chart.east_range
        raise ctx.error(
            f"{ship.section}.initial_north/initial_east",
            (n0, e0),
            f"a start on the chart {path} (north {n_lo:g} to {n_hi:g} m, east {e_lo:g} to "
            f"{e_hi:g} m in the earth frame; beyond it the bed keeps its edge depth)",
        )


#: what the ship's mass is checked against (a foreign ShipDynamics may lack some: no check)
_MASS_KEYS = ("mass", "water_density", "block_coefficient", "length_pp", "breadth", "draught")
#: what the Seabed's mesh estimate reads (of our model, or our FMU carried in an SSP archive)
_MESH_KEYS = (
    "length_pp",
    "breadth",
    "depth",
    "block_coefficient",
    "mesh_resolution",
    "hull_mesh_file",
    "contact_block_size",
    "seabed_type",
    "bow_shape",
    "bulb_length",
)


def _check_mass(ctx: _Context, spec: FmuSpec) -> None:
    """The ship's mass against the displacement of its particulars, before the model derives
    added masses and inertias from it (a mass of 1 kg would otherwise surface as an indefinite
    sway-yaw mass matrix, blaming a derived coefficient)."""
    from groundsim.fmus.ship_dynamics.parameters import (
        MASS_DISPLACEMENT_RATIO,
        displacement_mass,
        plausible_mass_range,
    )

    p = spec.complete
    lo, hi = plausible_mass_range(p)
    mass = p["mass"]
    if lo <= mass <= hi:
        return
    hint = ""
    if lo <= 1000.0 * mass <= hi:
        hint = f" (looks like tonnes: mass is in kg, {mass:g} t = {1000.0 * mass:g} kg)"
    default = "" if "mass" in spec.parameters else " (the default: give the mass of this ship)"
    r_lo, r_hi = MASS_DISPLACEMENT_RATIO
    raise ctx.error(
        f"{spec.section}.mass",
        mass,
        f"implausible for the particulars{default}; allowed [{lo:.4g}, {hi:.4g}] kg, "
        f"{r_lo:g} to {r_hi:g} times the displacement water_density * block_coefficient * "
        f"length_pp * breadth * draught = {displacement_mass(p):.4g} kg{hint}",
    )


def _loading_keys(ctx: _Context, data: Mapping[str, Any]) -> dict[str, Any]:
    """The [ship] keys the loader reads itself (``loading_condition.LOADING_KEYS``), checked."""
    table = data.get("ship")
    if not isinstance(table, dict):
        return {"hydrostatics": "scenario"}
    out = {k: table[k] for k in LOADING_KEYS if k in table}
    source = out.setdefault("hydrostatics", "scenario")
    allowed = check_source(source)
    if allowed is not None:
        raise ctx.error("ship.hydrostatics", source, allowed)
    for key in ("trim", "y_g"):
        if key not in out:
            continue
        if source != "hull":
            raise ctx.error(
                f"ship.{key}",
                out[key],
                'only with ship.hydrostatics = "hull" (the loading is then solved on the hull)',
            )
        out[key] = _number(ctx, f"ship.{key}", out[key])
    return out


def _share_hull(ctx: _Context, specs: list[FmuSpec]) -> None:
    """One hull for the ship and the seabed: hull parameters given in [seabed] also go to our
    ShipDynamics (its nonlinear restoring uses the hull; [ship] ones reach the Seabed by
    ``_copy_shared``); the same key given in both with different values is an error."""
    ship = next((s for s in specs if s.role == "ship"), None)
    seabed = next((s for s in specs if s.role == "seabed"), None)
    if ship is None or seabed is None or ship.fmu_path is not None or seabed.fmu_path is not None:
        return
    for name in HULL_GEOMETRY_NAMES:
        if name not in seabed.parameters or name not in ship.complete:
            continue
        value = seabed.parameters[name]
        if name in ship.parameters and ship.parameters[name] != value:
            raise ctx.error(
                f"{ship.section}.{name}",
                ship.parameters[name],
                f"the same value as {seabed.section}.{name} = {value!r}: one hull for both",
            )
        ship.parameters[name] = value
        ship.complete[name] = value


def _apply_loading(
    ctx: _Context, specs: list[FmuSpec], loading: Mapping[str, Any]
) -> dict[str, Any] | None:
    """Fill the ship's hydrostatic parameters from the hull (``hydrostatics = "hull"``) and
    return run.json's ``hydrostatics`` record (``orchestrator.loading_condition``)."""
    ship = next((s for s in specs if s.role == "ship"), None)
    if ship is None:
        return None
    if ship.complete.get("restoring") == "nonlinear":
        if loading["hydrostatics"] != "hull":
            raise ctx.error(
                f"{ship.section}.restoring",
                "nonlinear",
                'only with ship.hydrostatics = "hull": the restoring is the hull\'s, so the '
                "loading and the equilibrium must be too",
            )
        if loading.get("y_g", 0.0) != 0.0:
            raise ctx.error(
                f"{ship.section}.y_g",
                loading["y_g"],
                '0 with restoring = "nonlinear" (the model\'s mass distribution is symmetric)',
            )
    if loading["hydrostatics"] != "hull":
        return scenario_record(ship.complete)
    if ship.fmu_path is not None or ship.model != ROLE_MODELS["ship"]:
        raise ctx.error(
            "ship.hydrostatics",
            "hull",
            f"only with the {ROLE_MODELS['ship']} model (a foreign ship FMU has its own)",
        )
    seabed = next((s for s in specs if s.role == "seabed"), None)
    if seabed is not None and seabed.fmu_path is None and seabed.model == ROLE_MODELS["seabed"]:
        hull = dict(seabed.complete)
    else:  # no Seabed of ours: the hull it would generate from the ship's particulars
        hull = {n: v.start for n, v in model_variables(ROLE_MODELS["seabed"]).items()}
        hull.update({k: ship.complete[k] for k in hull if k in ship.complete})
    try:
        params, record, warnings = hull_loading(
            ship.complete,
            set(ship.parameters),
            hull,
            trim=loading.get("trim"),
            y_g=loading.get("y_g", 0.0),
            section=ship.section,
        )
    except LoadingError as error:
        raise ctx.error(error.key, error.value, error.allowed) from None
    for text in warnings:
        log.warning("%s: %s", ctx.where, text)
    ship.parameters.update(params)
    ship.complete.update(params)
    return record


#: the keys every [[seabed.rock]] table must give (its tip's position)
ROCK_POSITION_KEYS = ("north", "east", "depth")


def _rock_keys(seabed_variables: Mapping[str, Variable]) -> dict[str, str]:
    """[[seabed.rock]] key -> Seabed parameter: each rock parameter without its prefix
    (``north`` is ``rock_north``, ``shape`` is ``rock_shape``, ``tip_radius`` ...)."""
    return {
        name[len("rock_") :]: name
        for name, v in seabed_variables.items()
        if v.causality == "parameter" and name.startswith("rock_")
    }


def _expand_rocks(
    ctx: _Context,
    specs: list[FmuSpec],
    tables: Any,
    structure_table: Any,
    variables: dict[str, dict[str, Variable]],
) -> list[RockContact]:
    """``[[seabed.rock]]``: one Seabed and one structural instance per rock (docs/theory.md
    §6.11). A rock bed's first rock is the [seabed] instance itself and keeps the
    [structure] instance; every other rock gets copies named ``<name>_rock<k>``. Under a soft
    bed every rock gets its own rock Seabed, the first the [structure] instance. The rock_*
    keys of [seabed] other than the position are every rock's defaults."""
    from groundsim.fmus.seabed.parameters import HULL_PARAMETERS, ROCK_PARAMETERS

    seabed = next((s for s in specs if s.role == "seabed"), None)
    structure = next((s for s in specs if s.role == "structure"), None)
    ship = next((s for s in specs if s.role == "ship"), None)
    if seabed is None:  # pragma: no cover - the table came from [seabed]
        return []
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise ctx.error(
            "seabed.rock",
            tables,
            "an array of tables [[seabed.rock]], each with north, east, depth",
        )
    if seabed.fmu_path is not None or seabed.model != ROLE_MODELS["seabed"]:
        raise ctx.error(
            "seabed.rock",
            f"{len(tables)} rocks",
            f"[[seabed.rock]] only with groundsim's {ROLE_MODELS['seabed']} (a foreign seabed "
            "FMU has its own rocks)",
        )
    if len(tables) > CONTACT_SLOTS:
        raise ctx.error(
            "seabed.rock",
            f"{len(tables)} rocks",
            f"at most {CONTACT_SLOTS}: the ship has {CONTACT_SLOTS} contact slots, one per "
            "rock's structural model (docs/ports.md section 2.1)",
        )
    positions = [f"rock_{k}" for k in ROCK_POSITION_KEYS]
    shared = [k for k in positions if k in seabed.parameters]
    if shared:
        raise ScenarioError(
            f"{ctx.where}: with [[seabed.rock]] each rock gives its own position: remove "
            + ", ".join(f"seabed.{k}" for k in shared)
        )
    if structure is None:
        raise ctx.error(
            "structure.fmu",
            "none",
            'a structural model: each rock of [[seabed.rock]] needs one (fmu = "none" is for '
            "a soft bed without rocks)",
        )
    soft = seabed.complete.get("seabed_type") == "soft"
    seabed_vars = variables[seabed.name]
    keys = _rock_keys(seabed_vars)
    rock_bed_names = {v.name for v in HULL_PARAMETERS + ROCK_PARAMETERS}
    given_structure = set(structure_table) if isinstance(structure_table, dict) else set()
    shared_with_rock = []
    if structure.fmu_path is None:  # what _copy_shared gave the structure from the seabed
        ship_given = set(ship.complete) if ship is not None else set()
        for name, var in structure.variables.items():
            if (
                _same_parameter(var, seabed_vars.get(name))
                and name not in given_structure
                and name not in ship_given
            ):
                shared_with_rock.append(name)
    contacts: list[RockContact] = []
    for i, table in enumerate(tables):
        section = f"seabed.rock[{i}]"
        unknown = sorted(set(table) - set(keys))
        if unknown:
            raise ScenarioError(
                f"{ctx.where}: unknown key(s) {', '.join(f'{section}.{k}' for k in unknown)}; "
                f"allowed in [[seabed.rock]]: {', '.join(sorted(keys))}"
            )
        for key in ROCK_POSITION_KEYS:
            if key not in table:
                raise ctx.error(f"{section}.{key}", _MISSING, "every rock's tip position [m]")
        values: dict[str, Any] = {}
        for key, value in table.items():
            var = seabed_vars[keys[key]]
            values[keys[key]] = _parameter_value(ctx, f"{section}.{key}", var, value)
        k = i + 1
        if k == 1 and not soft:
            rock_seabed = seabed
            rock_seabed.parameters.update(values)
        else:
            rock_seabed = FmuSpec(
                name=f"{seabed.name}_rock{k}",
                model=seabed.model,
                role="seabed",
                section=section,
                parameters={
                    **{n: v for n, v in seabed.parameters.items() if n in rock_bed_names},
                    "seabed_type": "rock",
                    **values,
                },
                start_values=dict(seabed.start_values),
                variables=seabed.variables,
            )
            specs.append(rock_seabed)
            variables[rock_seabed.name] = seabed_vars
        rock_seabed.complete = {
            n: rock_seabed.parameters.get(n, v.start)
            for n, v in seabed_vars.items()
            if v.causality == "parameter"
        }
        if k == 1:
            rock_structure = structure
        else:
            rock_structure = FmuSpec(
                name=f"{structure.name}_rock{k}",
                model=structure.model,
                role="structure",
                section=f"structure (rock {k})",
                fmu_path=structure.fmu_path,
                parameters=dict(structure.parameters),
                start_values=dict(structure.start_values),
                variables=structure.variables,
            )
            specs.append(rock_structure)
            if structure.name in variables:
                variables[rock_structure.name] = variables[structure.name]
        for name in shared_with_rock:
            rock_structure.parameters[name] = rock_seabed.complete[name]
        rock_structure.complete = {
            n: rock_structure.parameters.get(n, v.start)
            for n, v in rock_structure.variables.items()
            if v.causality == "parameter"
        }
        contacts.append(RockContact(k, rock_seabed.name, rock_structure.name, k))
    _warn_about_rocks(ctx, specs, contacts, soft)
    if ship is not None:
        missing = sorted(
            contact_slot_name(f"contact_force_{c}", len(contacts))
            for c in "xyz"
            if contact_slot_name(f"contact_force_{c}", len(contacts)) not in ship.variables
        )
        if missing:
            raise ctx.error(
                "seabed.rock",
                f"{len(contacts)} rocks",
                f"as many contact slots on the ship: {ship.fmu_path or ship.model} has no input "
                + ", ".join(missing),
            )
    return contacts


def _warn_about_rocks(
    ctx: _Context, specs: list[FmuSpec], contacts: list[RockContact], soft: bool
) -> None:
    """Warn where the one-structure-per-rock treatment or the bed reads doubtfully
    (docs/theory.md §6.11): two rocks whose damage paths overlap across the initial track
    (each structure would find the other's torn plating intact), and a rock whose tip lies
    under the sand of a soft bed (the sand's reaction does not know the rock)."""
    by_name = {s.name: s for s in specs}
    ship = next((s for s in specs if s.role == "ship"), None)
    if ship is None:
        return
    yaw = float(ship.complete.get("initial_yaw", 0.0))
    keel = float(ship.complete.get("draught", 0.0))
    across = []
    for rock in contacts:
        p = by_name[rock.seabed].complete
        height = max(keel - float(p["rock_depth"]), 0.0)  # tip above the even keel
        try:
            reach = rock_shape(p).section(yaw).radius_at(height)
        except ParameterError:  # refused later, located (``_check_rock_shape``)
            return
        lateral = -math.sin(yaw) * float(p["rock_north"]) + math.cos(yaw) * float(p["rock_east"])
        across.append((rock, lateral, reach))
    for i, (a, ya, ra) in enumerate(across):
        for b, yb, rb in across[i + 1 :]:
            if abs(ya - yb) < ra + rb:
                log.warning(
                    "%s: rocks %d and %d of [[seabed.rock]] lie %.3g m apart across the ship's "
                    "initial track, less than their contact widths at the keel (%.3g m): their "
                    "damage paths may overlap, and each structural instance then finds the "
                    "other's torn plating intact (docs/theory.md section 6.11)",
                    ctx.where,
                    a.rock,
                    b.rock,
                    abs(ya - yb),
                    ra + rb,
                )
    if not soft:
        return
    bed = next(s for s in specs if s.role == "seabed")
    try:
        sand = _soft_bed(bed.complete)
    except (ParameterError, ValueError, OSError):  # refused later, located (``_check_chart``)
        return
    for rock in contacts:
        p = by_name[rock.seabed].complete
        surface = float(sand.depth(float(p["rock_north"]), float(p["rock_east"])))
        if float(p["rock_depth"]) >= surface:
            log.warning(
                "%s: rock %d of [[seabed.rock]] has its tip %.3g m deep, under the sand "
                "surface (%.3g m there): the hull meets it only through the sand, whose "
                "reaction does not know the rock (docs/theory.md section 6.11)",
                ctx.where,
                rock.rock,
                float(p["rock_depth"]),
                surface,
            )


def _generated_wiring(
    specs: list[FmuSpec], rocks: list[RockContact]
) -> tuple[list[str], list[str]]:
    """(remove, add) that the scenario itself makes to the default wiring: a soft bed's damping
    matrix to the ship (``_damping_wiring``), and the several-contact wiring of
    [[seabed.rock]] (``coupling.contact_groups``)."""
    remove, add = _contact_wiring(specs, rocks)
    return remove, add + _damping_wiring(specs)


def _damping_wiring(specs: list[FmuSpec]) -> list[str]:
    """``Seabed.soil_damping_<row>_<col> -> ShipDynamics.external_damping_<row>_<col>`` when the
    bed is soft and both ends have the ports: the ship then integrates the soil's stiff
    pore-pressure damper over the step instead of holding it (docs/theory.md §5.8). Not made
    for a rock, whose damping is zero: it would only add 72 exchanges per step."""
    bed = next((s for s in specs if s.role == "seabed"), None)
    ship = next((s for s in specs if s.role == "ship"), None)
    if bed is None or ship is None or bed.complete.get("seabed_type") != "soft":
        return []
    out = []
    for name, v in bed.variables.items():
        if v.causality != "output" or not name.startswith("soil_damping_"):
            continue
        target = "external_damping_" + name[len("soil_damping_") :]
        port = ship.variables.get(target)
        if port is not None and port.causality == "input":
            out.append(f"{bed.name}.{name} -> {ship.name}.{target}")
    return out


def _contact_wiring(specs: list[FmuSpec], rocks: list[RockContact]) -> tuple[list[str], list[str]]:
    """(remove, add) of the several-contact wiring (``coupling.contact_groups``); nothing for
    a scenario without [[seabed.rock]]."""
    if not rocks:
        return [], []
    groups = {}
    for rock in rocks:
        groups[rock.seabed] = groups[rock.structure] = rock.slot
    bed = next(s for s in specs if s.role == "seabed")
    groups.setdefault(bed.name, BED_GROUP)
    graph = ConnectionGraph.default(_ports(specs))
    remove, add = group_wiring(graph.connections, groups)
    return [str(c) for c in remove], [str(c) for c in add]


def parse_scenario(data: Mapping[str, Any], path: Path | str | None = None) -> Scenario:
    """Validate scenario ``data`` (a parsed TOML mapping); ``path`` names it in messages and
    anchors relative paths."""
    path = Path(path).resolve() if path is not None else None
    ctx = _Context(path)
    data = dict(data)
    _check_keys(ctx, data, "", TOP_KEYS)
    title = data.get("title", path.stem if path else "scenario")
    if not isinstance(title, str):
        raise ctx.error("title", title, "a string")
    master = _parse_master(ctx, data.get("master", {}))
    specs: list[FmuSpec] = []
    loading = _loading_keys(ctx, data)
    rock_tables: Any = None  # [[seabed.rock]]
    for role in ("ship", "seabed", "structure"):
        if role not in data:
            continue
        table = data[role]
        if role == "ship" and isinstance(table, dict):
            table = {k: v for k, v in table.items() if k not in LOADING_KEYS}
        if role == "seabed" and isinstance(table, dict) and "rock" in table:
            rock_tables = table["rock"]
            table = {k: v for k, v in table.items() if k != "rock"}
        spec = _parse_fmu_section(ctx, table, role, role, ROLE_MODELS[role])
        if spec is not None:
            specs.append(spec)
    if "ship" not in data and not data.get("fmu"):
        raise ctx.error("ship", _MISSING, "a [ship] section (ShipDynamics parameters)")
    extra = data.get("fmu", [])
    if not isinstance(extra, list):
        raise ctx.error("fmu", extra, "an array of tables ([[fmu]])")
    for i, table in enumerate(extra):
        if not isinstance(table, dict) or "name" not in table:
            raise ctx.error(f"fmu[{i}].name", _MISSING, "an instance name for every [[fmu]]")
        if "fmu" not in table:
            raise ctx.error(f"fmu[{i}].fmu", _MISSING, "a model name or an FMU path")
        spec = _parse_fmu_section(ctx, table, f"fmu[{i}]", None, None)
        if spec is not None:
            specs.append(spec)
    names = [s.name for s in specs]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ScenarioError(
            f"{ctx.where}: instance name(s) {', '.join(dupes)} used twice; give each a unique 'name'"
        )
    variables: dict[str, dict[str, Variable]] = {}
    for s in specs:
        if s.fmu_path is None:
            variables[s.name] = model_variables(s.model)
    _copy_shared(specs, variables)
    rocks: list[RockContact] = []
    if rock_tables is not None:
        rocks = _expand_rocks(ctx, specs, rock_tables, data.get("structure"), variables)
        names = [s.name for s in specs]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ScenarioError(
                f"{ctx.where}: instance name(s) {', '.join(dupes)} of [[seabed.rock]] are taken "
                "by another instance; rename it"
            )
    _check_system(ctx, data, specs)
    _check_roles(ctx, specs)
    _share_hull(ctx, specs)
    hydrostatics = _apply_loading(ctx, specs, loading)
    _check_hydrodynamics(ctx, next((s for s in specs if s.role == "ship"), None))
    for s in specs:  # the copied values are checked too (a copied value may be out of range)
        if s.fmu_path is None:
            for name, value in s.parameters.items():
                _check_value(ctx, f"{s.section}.{name}", variables[s.name][name], value)
    controls = _parse_controls(
        ctx, data.get("controls", {}), next((s for s in specs if s.role == "ship"), None)
    )
    conns = data.get("connections", {})
    _check_keys(ctx, conns, "connections", {"add": None, "remove": None, "default": None})
    add, remove = conns.get("add", []), conns.get("remove", [])
    default_wiring = conns.get("default", True)
    if not isinstance(default_wiring, bool):
        raise ctx.error("connections.default", default_wiring, "true or false")
    for key, value in (("add", add), ("remove", remove)):
        if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
            raise ctx.error(f"connections.{key}", value, 'a list of "A.output -> B.input" strings')
        for text in value:
            _check_connection_text(ctx, f"connections.{key}", text, names)
    contact_remove, contact_add = _generated_wiring(specs, rocks) if default_wiring else ([], [])
    _check_graph(ctx, specs, contact_add + list(add), contact_remove + list(remove), default_wiring)
    if master.order is not None and sorted(master.order) != sorted(names):
        raise ctx.error(
            "master.order", master.order, "every instance exactly once: " + ", ".join(names)
        )
    if master.start is not None and master.start not in names:
        raise ctx.error("master.start", master.start, "one of " + ", ".join(names))
    _sanity(ctx, specs)
    _check_chart(ctx, specs)
    _check_water_depth(ctx, specs)
    _check_resources(ctx, master, specs)
    return Scenario(
        path,
        title,
        master,
        specs,
        list(add),
        list(remove),
        controls,
        data,
        default_wiring,
        hydrostatics,
        rocks,
        contact_remove,
        contact_add,
    )


def _ports(specs: list[FmuSpec]) -> dict[str, list[Port]]:
    """Every instance's inputs and outputs as ``Port``s, in declaration order."""
    return {
        s.name: [
            Port(s.name, v.name, v.causality, v.type, v.unit if v.type == "Real" else "")
            for v in s.variables.values()
            if v.causality in ("input", "output")
        ]
        for s in specs
    }


def _check_graph(
    ctx: _Context, specs: list[FmuSpec], add: list[str], remove: list[str], default: bool
) -> None:
    """Build the connection graph from the ports now, so wiring errors stop the run early."""
    ports = _ports(specs)
    graph = ConnectionGraph.default(ports) if default else ConnectionGraph(ports)
    try:
        for c in remove:
            graph.remove(c)
        for c in add:
            graph.add(c)
        graph.validate()
    except CouplingError as error:
        raise ScenarioError(f"{ctx.where}: [connections]: {error}") from None


def _check_connection_text(ctx: _Context, key: str, text: str, names: list[str]) -> None:
    try:
        c = Connection.parse(text)
    except CouplingError as error:
        raise ScenarioError(f"{ctx.where}: {key}: {error}") from None
    for inst in (c.source_instance, c.target_instance):
        if inst not in names:
            raise ctx.error(key, text, f"connections between the instances {', '.join(names)}")
