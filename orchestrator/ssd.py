"""SSP 1.0 system structure files: reading an archive, a folder or an .ssd file.

``read_ssd`` gives the components (FMU source, connectors, bound parameter values), the
connections, the default experiment and the annotations this project writes (the OSP base step
and the groundsim master settings); ``extract_fmus`` unpacks the components' FMUs into the
build cache. The writer and the fmpy runner are in ``interop.ssp``; turning an archive into a
scenario is the scenario loader's job (``orchestrator.scenario``).
"""

from __future__ import annotations

import hashlib
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from groundsim.orchestrator.archives import (
    check_archive,
    check_member_name,
    copy_member,
    member_path,
    read_member,
)
from groundsim.orchestrator.fmu_build import default_cache_dir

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


class InteropError(ValueError):
    """A system that cannot be exported or run as asked; the message says why."""


def qname(prefix: str, tag: str) -> str:
    """``{namespace}tag`` of an SSP element, by its conventional prefix (``ssd``, ``ssc``, …)."""
    return f"{{{PREFIXES[prefix]}}}{tag}"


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
        if self.zip is not None:
            check_archive(self.zip, str(path))
        self.base = path if path.is_dir() else path.parent
        self.ssd_name = path.name if path.suffix.lower() == ".ssd" else SSD_FILE

    def where(self, name: str) -> str:
        """How messages name the file ``name`` of this source: archive:member, else its path."""
        return f"{self.path}:{name}" if self.zip is not None else str(self.base / name)

    def read(self, name: str) -> bytes:
        try:
            if self.zip is not None:
                check_member_name(name, str(self.path))
                return read_member(self.zip, name, str(self.path))
            return member_path(self.base, name, str(self.path)).read_bytes()
        except (KeyError, OSError):
            raise InteropError(f"{self.path}: has no file {name!r}") from None


#: lexical forms of xs:double (XML Schema 1.0) and xs:int: what SSP files hold. Python's
#: ``float`` and ``int`` would also take "1_000", "infinity" or "nan" spelled any way.
_XS_DOUBLE = re.compile(r"\s*[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?\s*|\s*([+-]?INF|NaN)\s*")
_XS_INT = re.compile(r"\s*[+-]?\d+\s*")
#: what each SSP value type allows, for messages
_ALLOWED = {
    "Real": "a number (xs:double, e.g. 32.2, 1e-6, INF, NaN)",
    "Integer": "an integer (xs:int, e.g. 10)",
    "Enumeration": "an integer (xs:int, e.g. 10)",
    "Boolean": "true, false, 1 or 0 (xs:boolean)",
}


def _value(type_: str, text: str | None, where: str) -> Any:
    """The typed value of an attribute's text; ``where`` locates it (file, element and
    attribute) in the ``InteropError`` for a missing or malformed one."""
    if text is None:
        raise InteropError(f"{where} missing: {_ALLOWED.get(type_, 'a string')}")
    if type_ == "Real" and _XS_DOUBLE.fullmatch(text):
        return float(text)
    if type_ in ("Integer", "Enumeration") and _XS_INT.fullmatch(text):
        return int(text)
    if type_ == "Boolean" and text.strip().lower() in ("true", "false", "1", "0"):
        return text.strip().lower() in ("true", "1")
    if type_ not in _ALLOWED:
        return text
    raise InteropError(f"{where} = {text!r} is invalid: {_ALLOWED[type_]}")


def _attribute(el: ET.Element, name: str, type_: str, where: str, element: str) -> Any:
    """Attribute ``name`` of ``el`` as ``type_``, or None when absent."""
    text = el.get(name)
    return None if text is None else _value(type_, text, f"{where}: {element} {name}")


def _parameter_set(root: ET.Element, where: str) -> dict[str, tuple[str, Any]]:
    out: dict[str, tuple[str, Any]] = {}
    for p in root.iterfind(f"{qname('ssv', 'Parameters')}/{qname('ssv', 'Parameter')}"):
        name = p.get("name", "")
        for type_ in ("Real", "Integer", "Boolean", "String", "Enumeration"):
            el = p.find(qname("ssv", type_))
            if el is not None:
                located = f"{where}: ssv:Parameter {name!r}: ssv:{type_} value"
                out[name] = (type_, _value(type_, el.get("value"), located))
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
    where = src.where(src.ssd_name)
    try:
        root = ET.fromstring(src.read(src.ssd_name))
    except ET.ParseError as error:
        raise InteropError(f"{where}: not valid XML: {error}") from None
    if root.tag != qname("ssd", "SystemStructureDescription"):
        raise InteropError(
            f"{where}: root element is {root.tag}, not ssd:SystemStructureDescription"
        )
    system = root.find(qname("ssd", "System"))
    if system is None:
        raise InteropError(f"{where}: no ssd:System")
    components = []
    for c in system.iterfind(f"{qname('ssd', 'Elements')}/{qname('ssd', 'Component')}"):
        comp = SsdComponent(c.get("name", ""), c.get("source", ""))
        for con in c.iterfind(f"{qname('ssd', 'Connectors')}/{qname('ssd', 'Connector')}"):
            type_el = next(iter(con), None)
            type_ = type_el.tag.rsplit("}", 1)[-1] if type_el is not None else "Real"
            unit = type_el.get("unit", "") if type_el is not None else ""
            comp.connectors.append((con.get("name", ""), con.get("kind", ""), type_, unit))
        for b in c.iterfind(
            f"{qname('ssd', 'ParameterBindings')}/{qname('ssd', 'ParameterBinding')}"
        ):
            if b.get("prefix"):
                raise InteropError(
                    f"{where}: component {comp.name}: prefixed parameter bindings are not supported"
                )
            source = b.get("source")
            if source:
                pwhere = src.where(source)
                try:
                    pset = ET.fromstring(src.read(source))
                except ET.ParseError as error:
                    raise InteropError(f"{pwhere}: not valid XML: {error}") from None
                comp.parameters.update(_parameter_set(pset, pwhere))
            for pset in b.iterfind(
                f"{qname('ssd', 'ParameterValues')}/{qname('ssv', 'ParameterSet')}"
            ):
                comp.parameters.update(_parameter_set(pset, where))
        components.append(comp)
    connections = [
        (
            c.get("startElement", ""),
            c.get("startConnector", ""),
            c.get("endElement", ""),
            c.get("endConnector", ""),
        )
        for c in system.iterfind(f"{qname('ssd', 'Connections')}/{qname('ssd', 'Connection')}")
    ]
    out = SsdSystem(root.get("name", src.path.stem), components, connections)
    exp = root.find(qname("ssd", "DefaultExperiment"))
    if exp is not None:
        experiment = "ssd:DefaultExperiment"
        start = _attribute(exp, "startTime", "Real", where, experiment)
        out.start_time = 0.0 if start is None else start
        out.stop_time = _attribute(exp, "stopTime", "Real", where, experiment)
        for ann in exp.iterfind(f"{qname('ssd', 'Annotations')}/{qname('ssc', 'Annotation')}"):
            if ann.get("type") == OSP_ANNOTATION:
                fixed = ann.find(
                    f"{qname('osp', 'Algorithm')}/{qname('osp', 'FixedStepAlgorithm')}"
                )
                if fixed is not None and fixed.get("baseStepSize"):
                    out.step_size = _attribute(
                        fixed, "baseStepSize", "Real", where, "osp:FixedStepAlgorithm"
                    )
            elif ann.get("type") == GS_ANNOTATION:
                m = ann.find(qname("gs", "Master"))
                if m is not None:
                    for key, conv in MASTER_ATTRIBUTES.items():
                        if m.get(key) is not None:
                            type_ = {float: "Real", int: "Integer"}.get(conv, "String")
                            out.master[key] = _attribute(m, key, type_, where, "gs:Master")
                    if m.get("order"):
                        out.master["order"] = m.get("order").split()
                    if m.get("start"):
                        out.master["start"] = m.get("start")
    return out


def extract_fmus(path: Path, ssd: SsdSystem) -> dict[str, Path]:
    """Component -> FMU file extracted once into the cache (keyed by the archive's hash)."""
    src = _Source(path)
    if src.zip is None:
        return {c.name: member_path(src.base, c.source, str(path)) for c in ssd.components}
    digest = _file_digest(path)
    target = default_cache_dir() / "ssp" / digest
    out = {}
    for c in ssd.components:
        dest = member_path(target, c.source, f"{path}: component {c.name} source")
        if not dest.is_file():
            try:
                src.zip.getinfo(c.source)
            except KeyError:
                raise InteropError(f"{path}: has no file {c.source!r}") from None
            dest.parent.mkdir(parents=True, exist_ok=True)
            tmp = dest.with_name(dest.name + ".part")
            try:
                copy_member(src.zip, c.source, tmp, str(path))
            except BaseException:
                tmp.unlink(missing_ok=True)
                raise
            tmp.replace(dest)
        out[c.name] = dest
    return out


def _file_digest(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            digest.update(chunk)
    return digest.hexdigest()[:16]


def is_ssp(path: Path | str) -> bool:
    return Path(path).suffix.lower() == ".ssp"
