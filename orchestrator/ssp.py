"""SSP 1.0 archives of a scenario's system: writer, reader, and the fmpy SSP runner.

``export_ssp(scenario, "system.ssp")`` writes a zip archive with

- ``SystemStructure.ssd``: one ``ssd:Component`` per FMU instance (source ``resources/<FMU>``)
  with typed connectors (``ssc:Real unit=...``, ``ssc:Boolean``, ...) for every output and
  every connected input, one ``ssd:Connection`` per edge of our connection graph, the units
  (``ssd:Units``) and a ``ssd:DefaultExperiment`` whose annotations carry the base step for
  libcosim (``com.opensimulationplatform``: ``osp:FixedStepAlgorithm baseStepSize``) and our
  master settings (``org.groundsim.master``);
- ``resources/<FMU>.fmu``: the FMUs;
- ``resources/<instance>.ssv``: the instance's parameters and input start values as an SSP
  parameter set, bound to its component by ``ssd:ParameterBinding source=...``.

Unconnected inputs are left out of the connectors on purpose: fmpy's SSP runner writes every
input connector each step (0 when unconnected), which would overwrite the start values.

``load_ssp("system.ssp")`` reads such an archive (or any SSP 1.0 archive whose components are
FMI 2.0 co-simulation FMUs and whose parameters are bound per component) back into a validated
``Scenario`` for our master: ``groundsim run system.ssp`` goes through it.
``run_fmpy_ssp`` runs an archive with ``fmpy.ssp.simulation.simulate_ssp``.

Prefixes are written exactly as ``ssd``/``ssc``/``ssv``/``osp``: libcosim's SSP parser matches
element names by prefix, not by namespace.
"""

from __future__ import annotations

import hashlib
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from orchestrator.osp import (
    InteropError,
    SystemSpec,
    base_unit_attributes,
    exact_ns,
    format_value,
    system_spec,
)

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
GS_NS = "https://groundsim.example/SSP/MasterAnnotation"
PREFIXES = {"ssd": SSD_NS, "ssc": SSC_NS, "ssv": SSV_NS, "osp": OSP_NS, "gs": GS_NS}
OSP_ANNOTATION = "com.opensimulationplatform"
GS_ANNOTATION = "org.groundsim.master"
SSD_FILE = "SystemStructure.ssd"
FMU_MIME = "application/x-fmu-sharedlibrary"
#: master settings carried in the groundsim annotation, with their types
MASTER_ATTRIBUTES = {
    "algorithm": str,
    "macro_step": float,
    "end_time": float,
    "output_interval": float,
    "iteration_tolerance": float,
    "iteration_abs_tolerance": float,
    "max_iterations": int,
}


def _q(prefix: str, tag: str) -> str:
    return f"{{{PREFIXES[prefix]}}}{tag}"


# --- writing ---------------------------------------------------------------------------------------
def _parameter_set_xml(name: str, values: Mapping[str, tuple[str, Any, str]]) -> str:
    root = ET.Element(_q("ssv", "ParameterSet"), version="1.0", name=name)
    params = ET.SubElement(root, _q("ssv", "Parameters"))
    for var, (type_, value, unit) in values.items():
        p = ET.SubElement(params, _q("ssv", "Parameter"), name=var)
        tag = "Integer" if type_ == "Enumeration" else type_
        attrs = {"value": format_value(type_, value)}
        if type_ == "Real" and unit:
            attrs["unit"] = unit
        ET.SubElement(p, _q("ssv", tag), attrs)
    return _text(root)


def _text(root: ET.Element) -> str:
    for prefix, uri in PREFIXES.items():
        ET.register_namespace(prefix, uri)
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def ssd_xml(system: SystemSpec, sources: Mapping[str, str], master: Mapping[str, Any]) -> str:
    """The SystemStructure.ssd text. ``sources``: instance -> path of its FMU in the archive."""
    from orchestrator.master import load_fmu_file

    exact_ns(system.macro_step, "macro_step")
    exact_ns(system.end_time, "end_time")
    root = ET.Element(_q("ssd", "SystemStructureDescription"), name=system.title, version="1.0")
    sys_el = ET.SubElement(root, _q("ssd", "System"), name="groundsim")
    elements = ET.SubElement(sys_el, _q("ssd", "Elements"))
    connected_inputs = {(c.target_instance, c.target_name) for c in system.graph.connections}
    units: dict[str, Any] = {}
    for inst in system.instances:
        md = load_fmu_file(system.fmus[inst]).model_description
        for u in md.unitDefinitions:
            units.setdefault(u.name, u)
        comp = ET.SubElement(
            elements, _q("ssd", "Component"), name=inst, source=sources[inst], type=FMU_MIME
        )
        conns = ET.SubElement(comp, _q("ssd", "Connectors"))
        for v in md.modelVariables:
            if v.causality == "output" or (
                v.causality == "input" and (inst, v.name) in connected_inputs
            ):
                c = ET.SubElement(conns, _q("ssd", "Connector"), name=v.name, kind=v.causality)
                tag = "Integer" if v.type == "Enumeration" else v.type
                unit = v.unit or (v.declaredType.unit if v.declaredType else None)
                ET.SubElement(c, _q("ssc", tag), {"unit": unit} if tag == "Real" and unit else {})
        if system.values.get(inst):
            bindings = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            ET.SubElement(bindings, _q("ssd", "ParameterBinding"), source=f"resources/{inst}.ssv")
    if system.graph.connections:
        conns_el = ET.SubElement(sys_el, _q("ssd", "Connections"))
        for c in system.graph.connections:
            ET.SubElement(
                conns_el,
                _q("ssd", "Connection"),
                startElement=c.source_instance,
                startConnector=c.source_name,
                endElement=c.target_instance,
                endConnector=c.target_name,
            )
    used = {
        (v.unit or "")
        for inst in system.instances
        for v in load_fmu_file(system.fmus[inst]).model_description.modelVariables
        if v.type == "Real"
    }
    used |= {u for vals in system.values.values() for (_, _, u) in vals.values()}
    units_el = ET.SubElement(root, _q("ssd", "Units"))
    for name in sorted(n for n in used if n and n in units):
        u = units[name]
        unit_el = ET.SubElement(units_el, _q("ssc", "Unit"), name=name)
        ET.SubElement(unit_el, _q("ssc", "BaseUnit"), base_unit_attributes(u))
    exp = ET.SubElement(
        root,
        _q("ssd", "DefaultExperiment"),
        startTime=repr(system.start_time),
        stopTime=repr(system.end_time),
    )
    ann = ET.SubElement(exp, _q("ssd", "Annotations"))
    osp = ET.SubElement(ann, _q("ssc", "Annotation"), type=OSP_ANNOTATION)
    alg = ET.SubElement(osp, _q("osp", "Algorithm"))
    ET.SubElement(alg, _q("osp", "FixedStepAlgorithm"), baseStepSize=repr(system.macro_step))
    gs = ET.SubElement(ann, _q("ssc", "Annotation"), type=GS_ANNOTATION)
    ET.SubElement(gs, _q("gs", "Master"), {k: str(v) for k, v in master.items() if v is not None})
    return _text(root)


def export_ssp(
    scenario: Any, path: Path | str, fmus: Mapping[str, Path | str] | None = None
) -> Path:
    """Write the SSP archive of ``scenario`` (a ``Scenario`` or a TOML path) to ``path``."""
    from orchestrator.scenario import Scenario, load_scenario

    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    system = system_spec(scenario, fmus)
    m = scenario.master
    master = {k: getattr(m, k) for k in MASTER_ATTRIBUTES}
    if m.order:
        master["order"] = " ".join(m.order)
    if m.start:
        master["start"] = m.start
    sources = {inst: f"resources/{Path(p).name}" for inst, p in system.fmus.items()}
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr(SSD_FILE, ssd_xml(system, sources, master))
        for inst, p in system.fmus.items():
            if sources[inst] not in zf.namelist():
                zf.write(p, sources[inst])
            if system.values.get(inst):
                zf.writestr(f"resources/{inst}.ssv", _parameter_set_xml(inst, system.values[inst]))
    tmp.replace(out)
    return out


# --- reading ---------------------------------------------------------------------------------------
@dataclass
class SsdComponent:
    name: str
    source: str
    connectors: list[tuple[str, str, str, str]] = field(
        default_factory=list
    )  #: name, kind, type, unit
    parameters: dict[str, tuple[str, Any]] = field(default_factory=dict)  #: name -> (type, value)


@dataclass
class SsdSystem:
    """What ``read_ssd`` finds in an SSP archive (or an unpacked folder / .ssd file)."""

    name: str
    components: list[SsdComponent]
    connections: list[
        tuple[str, str, str, str]
    ]  #: start element, connector, end element, connector
    start_time: float = 0.0
    stop_time: float | None = None
    step_size: float | None = None  #: the OSP annotation's baseStepSize
    master: dict[str, Any] = field(default_factory=dict)  #: the groundsim annotation


class _Source:
    """Files of an archive, a folder, or the folder of an .ssd file."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.zip = zipfile.ZipFile(path) if path.suffix.lower() == ".ssp" else None
        self.base = path if path.is_dir() else path.parent
        self.ssd_name = path.name if path.suffix.lower() == ".ssd" else SSD_FILE

    def read(self, name: str) -> bytes:
        try:
            if self.zip is not None:
                return self.zip.read(name)
            return (self.base / name).read_bytes()
        except (KeyError, OSError):
            raise InteropError(f"{self.path}: has no file {name!r}") from None


def _value(type_: str, text: str | None, where: str) -> Any:
    if text is None:
        raise InteropError(f"{where}: no value")
    try:
        if type_ == "Real":
            return float(text)
        if type_ in ("Integer", "Enumeration"):
            return int(text)
        if type_ == "Boolean":
            if text.strip().lower() not in ("true", "false", "1", "0"):
                raise ValueError(text)
            return text.strip().lower() in ("true", "1")
        return text
    except ValueError:
        raise InteropError(f"{where}: {text!r} is not a valid {type_}") from None


def _parameter_set(root: ET.Element, where: str) -> dict[str, tuple[str, Any]]:
    out: dict[str, tuple[str, Any]] = {}
    for p in root.iterfind(f"{_q('ssv', 'Parameters')}/{_q('ssv', 'Parameter')}"):
        name = p.get("name", "")
        for type_ in ("Real", "Integer", "Boolean", "String", "Enumeration"):
            el = p.find(_q("ssv", type_))
            if el is not None:
                out[name] = (type_, _value(type_, el.get("value"), f"{where}: parameter {name}"))
                break
        else:
            raise InteropError(
                f"{where}: parameter {name!r} has no Real/Integer/Boolean/String value"
            )
    return out


def read_ssd(path: Path | str) -> SsdSystem:
    """Parse the system of an SSP archive, folder or .ssd file (component parameter sets
    included). Raises ``InteropError`` naming the file for anything it cannot use."""
    src = _Source(Path(path))
    where = f"{src.path}:{src.ssd_name}"
    try:
        root = ET.fromstring(src.read(src.ssd_name))
    except ET.ParseError as error:
        raise InteropError(f"{where}: not valid XML: {error}") from None
    if root.tag != _q("ssd", "SystemStructureDescription"):
        raise InteropError(
            f"{where}: root element is {root.tag}, not ssd:SystemStructureDescription"
        )
    system = root.find(_q("ssd", "System"))
    if system is None:
        raise InteropError(f"{where}: no ssd:System")
    components = []
    for c in system.iterfind(f"{_q('ssd', 'Elements')}/{_q('ssd', 'Component')}"):
        comp = SsdComponent(c.get("name", ""), c.get("source", ""))
        for con in c.iterfind(f"{_q('ssd', 'Connectors')}/{_q('ssd', 'Connector')}"):
            type_el = next(iter(con), None)
            type_ = type_el.tag.rsplit("}", 1)[-1] if type_el is not None else "Real"
            unit = type_el.get("unit", "") if type_el is not None else ""
            comp.connectors.append((con.get("name", ""), con.get("kind", ""), type_, unit))
        for b in c.iterfind(f"{_q('ssd', 'ParameterBindings')}/{_q('ssd', 'ParameterBinding')}"):
            if b.get("prefix"):
                raise InteropError(
                    f"{where}: component {comp.name}: prefixed parameter bindings are not supported"
                )
            source = b.get("source")
            if source:
                pwhere = f"{src.path}:{source}"
                try:
                    pset = ET.fromstring(src.read(source))
                except ET.ParseError as error:
                    raise InteropError(f"{pwhere}: not valid XML: {error}") from None
                comp.parameters.update(_parameter_set(pset, pwhere))
            for pset in b.iterfind(f"{_q('ssd', 'ParameterValues')}/{_q('ssv', 'ParameterSet')}"):
                comp.parameters.update(_parameter_set(pset, where))
        components.append(comp)
    connections = [
        (
            c.get("startElement", ""),
            c.get("startConnector", ""),
            c.get("endElement", ""),
            c.get("endConnector", ""),
        )
        for c in system.iterfind(f"{_q('ssd', 'Connections')}/{_q('ssd', 'Connection')}")
    ]
    out = SsdSystem(root.get("name", src.path.stem), components, connections)
    exp = root.find(_q("ssd", "DefaultExperiment"))
    if exp is not None:
        out.start_time = float(exp.get("startTime", 0.0))
        out.stop_time = float(exp.get("stopTime")) if exp.get("stopTime") else None
        for ann in exp.iterfind(f"{_q('ssd', 'Annotations')}/{_q('ssc', 'Annotation')}"):
            if ann.get("type") == OSP_ANNOTATION:
                fixed = ann.find(f"{_q('osp', 'Algorithm')}/{_q('osp', 'FixedStepAlgorithm')}")
                if fixed is not None and fixed.get("baseStepSize"):
                    out.step_size = float(fixed.get("baseStepSize"))
            elif ann.get("type") == GS_ANNOTATION:
                m = ann.find(_q("gs", "Master"))
                if m is not None:
                    for key, conv in MASTER_ATTRIBUTES.items():
                        if m.get(key) is not None:
                            out.master[key] = conv(m.get(key))
                    if m.get("order"):
                        out.master["order"] = m.get("order").split()
                    if m.get("start"):
                        out.master["start"] = m.get("start")
    return out


def _extract_fmus(path: Path, ssd: SsdSystem) -> dict[str, Path]:
    """Component -> FMU file extracted once into the cache (keyed by the archive's hash)."""
    from orchestrator.fmu_build import default_cache_dir

    src = _Source(path)
    if src.zip is None:
        return {c.name: (src.base / c.source).resolve() for c in ssd.components}
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    target = default_cache_dir() / "ssp" / digest
    out = {}
    for c in ssd.components:
        dest = target / c.source
        if not dest.is_file():
            data = src.read(c.source)
            dest.parent.mkdir(parents=True, exist_ok=True)
            tmp = dest.with_name(dest.name + ".part")
            tmp.write_bytes(data)
            tmp.replace(dest)
        out[c.name] = dest
    return out


def ssp_scenario_data(path: Path | str) -> dict[str, Any]:
    """The scenario mapping (as a TOML file would give it) equivalent to an SSP archive."""
    from orchestrator.connections import Connection, ConnectionGraph
    from orchestrator.master import load_fmu_file
    from orchestrator.scenario import CONTROLS, MASTER_DEFAULTS, ROLE_MODELS

    p = Path(path).resolve()
    ssd = read_ssd(p)
    files = _extract_fmus(p, ssd)
    roles = {model: role for role, model in ROLE_MODELS.items()}
    roles["TabulatedStructure"] = "structure"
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


def load_ssp(path: Path | str) -> Any:
    """A validated ``Scenario`` equivalent to the SSP archive at ``path`` (for our master)."""
    from orchestrator.scenario import ScenarioError, parse_scenario

    try:
        data = ssp_scenario_data(path)
    except (InteropError, zipfile.BadZipFile, OSError) as error:
        raise ScenarioError(f"{path}: cannot read the SSP archive: {error}") from None
    return parse_scenario(data, Path(path))


# --- fmpy's SSP runner -----------------------------------------------------------------------------
def run_fmpy_ssp(
    path: Path | str, *, stop_time: float | None = None, step_size: float | None = None
) -> Any:
    """Run an archive with ``fmpy.ssp.simulation.simulate_ssp``; returns a ``TimeSeries`` of
    the output connectors (``"<component>.<output>"``).

    fmpy 0.3.32's runner applies no ParameterBindings of its own, so the components' parameter
    sets are passed to it as one parameter set (names ``<component>.<variable>``), with the
    values already typed: its ``set_value`` treats every string as true for a Boolean and
    cannot set Strings, so both are set here through the FMU directly. Its results are rows
    recorded after each step at the step's start time; they are shifted to the end time of
    the step, and a row at the start time is not available.
    """
    import numpy as np
    from fmpy.ssp import simulation as fmpy_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    from orchestrator.results import TimeSeries

    ssd = read_ssd(path)
    h = float(step_size or ssd.step_size or 0.0)
    end = float(stop_time if stop_time is not None else (ssd.stop_time or 0.0))
    if not (h > 0 and end > 0):
        raise InteropError(f"{path}: give stop_time and step_size (the file does not say them)")
    pset = ParameterSet(name="groundsim")
    for comp in ssd.components:
        for name, (type_, value) in comp.parameters.items():
            pset.parameters.append(Parameter(name=f"{comp.name}.{name}", type=type_, value=value))
    original = fmpy_ssp.set_value

    def set_value(component: Any, name: str, value: Any) -> None:
        v = component.variables[name]
        vr = [v.valueReference]
        if v.type == "String":
            component.fmu.setString(vr, [str(value)])
        elif v.type == "Boolean":
            component.fmu.setBoolean(vr, [bool(value)])
        else:
            original(component, name, value)

    fmpy_ssp.set_value = set_value
    try:
        n = round(end / h)
        # simulate_ssp accumulates time += h; stop a half step early so it makes exactly n steps
        rows = fmpy_ssp.simulate_ssp(
            str(path), stop_time=(n - 0.5) * h, step_size=h, parameter_set=pset
        )
    finally:
        fmpy_ssp.set_value = original
    outputs = {
        f"{c.name}.{n}"
        for c in ssd.components
        for n, kind, _, _ in c.connectors
        if kind == "output"
    }
    names = [n for n in rows.dtype.names if n in outputs]
    times = np.asarray(rows["time"], dtype=float) + h
    return TimeSeries(times, {n: np.asarray(rows[n], dtype=float) for n in names})


def is_ssp(path: Path | str) -> bool:
    return Path(path).suffix.lower() == ".ssp"
