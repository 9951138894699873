"""A scenario's system as an external master needs it, shared by the OSP and SSP exports:
the FMU files, typed start values with units, the connection graph and the time grid, plus
the value and unit spellings both formats use.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from groundsim.orchestrator.coupling.connections import ConnectionGraph, Port
from groundsim.orchestrator.coupling.master import load_fmu_file
from groundsim.orchestrator.run import scenario_fmu_paths
from groundsim.orchestrator.ssd import InteropError

__all__ = ["InteropError", "SystemSpec", "exact_ns", "format_value", "system_spec"]

NS_PER_S = 1_000_000_000


def unit_name(v: Any) -> str:
    return v.unit or (v.declaredType.unit if v.declaredType else None) or ""


def base_unit_attributes(unit: Any) -> dict[str, str]:
    """BaseUnit attributes (SI exponents, factor, offset) of an fmpy ``Unit`` for the OSP and
    SSP unit definitions, which spell them as FMI 2.0 does."""
    b = unit.baseUnit
    if b is None:
        return {}
    attrs = {
        k: str(getattr(b, k))
        for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
        if getattr(b, k)
    }
    if b.factor != 1.0:
        attrs["factor"] = repr(float(b.factor))
    if b.offset != 0.0:
        attrs["offset"] = repr(float(b.offset))
    return attrs


def xml_text(
    root: ET.Element, default_ns: str | None = None, prefixes: Mapping[str, str] = {}
) -> str:
    if default_ns:
        ET.register_namespace("", default_ns)
    for prefix, uri in prefixes.items():
        ET.register_namespace(prefix, uri)
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


@dataclass
class SystemSpec:
    """A scenario reduced to what an external master needs: the same for OSP and SSP."""

    title: str
    fmus: dict[str, Path]  #: instance -> FMU file
    models: dict[str, str]  #: instance -> modelName
    values: dict[str, dict[str, tuple[str, Any, str]]]  #: instance -> var -> (type, value, unit)
    graph: ConnectionGraph
    macro_step: float
    end_time: float
    start_time: float = 0.0

    @property
    def instances(self) -> list[str]:
        return list(self.fmus)


def export_file_names(fmus: Mapping[str, Path | str]) -> dict[str, str]:
    """Instance -> FMU file name inside an exported system: the file's own name, unless two
    different files share it, then ``<stem>_<instance>.fmu`` for every file after the first
    (instances of one file share one copy)."""
    names: dict[str, str] = {}
    owner: dict[str, Path] = {}  #: file name -> the file it stands for
    for inst, path in fmus.items():
        real = Path(path).resolve()
        name = real.name
        if name in owner and owner[name] != real:
            name = f"{real.stem}_{inst}{real.suffix}"
        owner.setdefault(name, real)
        names[inst] = name
    return names


def exact_ns(seconds: float, what: str) -> int:
    """``seconds`` as integer nanoseconds; ``InteropError`` unless it is one to within 1e-3 ns
    (far above the rounding of ``seconds * 1e9`` for any simulated time up to ~1e6 s)."""
    ns = round(seconds * NS_PER_S)
    if abs(ns - seconds * NS_PER_S) > 1e-3 or (seconds > 0 and ns == 0):
        raise InteropError(
            f"{what} = {seconds!r} s is not a whole number of nanoseconds; libcosim counts time "
            "in integer nanoseconds, so choose a value such as 0.02 or 0.025"
        )
    return int(ns)


def system_spec(scenario: Any, fmus: Mapping[str, Path | str] | None = None) -> SystemSpec:
    """The system of a validated ``Scenario``: FMU files, typed start values, connection graph.

    ``fmus``: model identifier -> FMU path instead of the build cache (as for ``run_scenario``).
    Time tables of inputs cannot be expressed as start values: they raise ``InteropError``.
    """
    paths = scenario_fmu_paths(scenario, fmus)
    files = {name: load_fmu_file(p) for name, p in paths.items()}
    ports: dict[str, list[Port]] = {name: f.ports(name) for name, f in files.items()}
    default = getattr(scenario, "default_wiring", True)  # [connections] default = false
    graph = ConnectionGraph.default(ports) if default else ConnectionGraph(ports)
    for c in scenario.connections_to_remove:
        graph.remove(c)
    for c in scenario.connections_to_add:
        graph.add(c)
    graph.validate()
    values: dict[str, dict[str, tuple[str, Any, str]]] = {}
    for spec in scenario.fmus:
        if spec.tables:
            raise InteropError(
                f"{spec.name}: the time tables of {', '.join(sorted(spec.tables))} cannot be "
                "exported (OSP and SSP start values are constants); give constant controls"
            )
        variables = files[spec.name].variables()
        out: dict[str, tuple[str, Any, str]] = {}
        for name, value in {**spec.parameters, **spec.start_values}.items():
            v = variables[name]
            out[name] = (v.type, _typed(v.type, value), unit_name(v) if v.type == "Real" else "")
        values[spec.name] = out
    m = scenario.master
    return SystemSpec(
        title=scenario.title,
        fmus=dict(paths),
        models={n: f.model_description.modelName for n, f in files.items()},
        values=values,
        graph=graph,
        macro_step=float(m.macro_step),
        end_time=float(m.end_time),
    )


def _typed(type_: str, value: Any) -> Any:
    if type_ == "Real":
        return float(value)
    if type_ in ("Integer", "Enumeration"):
        return int(value)
    if type_ == "Boolean":
        return bool(value)
    return str(value)


def format_value(type_: str, value: Any) -> str:
    """XML lexical form of a typed value (xs:double, xs:int, xs:boolean, xs:string)."""
    if type_ == "Real":
        x = float(value)
        if math.isnan(x):
            return "NaN"
        if math.isinf(x):
            return "INF" if x > 0 else "-INF"
        return repr(x)
    if type_ == "Boolean":
        return "true" if value else "false"
    return str(int(value)) if type_ in ("Integer", "Enumeration") else str(value)
