"""Export a scenario's system for the Open Simulation Platform (libcosim) and run it there.

``export_osp(scenario, out_dir)`` writes a folder that libcosim (``cosim run``, libcosimpy's
``CosimExecution.from_osp_config_file``, the OSP tools) runs unchanged:

- the scenario's FMUs, copied;
- ``OspSystemStructure.xml`` (namespace ``http://opensimulationplatform.com/MSMI/
  OSPSystemStructure``, version 0.1): StartTime, EndTime, BaseStepSize = the scenario's macro
  step, Algorithm ``fixedStep``, one Simulator per instance with the scenario's parameters
  and input start values as typed InitialValues, and one VariableConnection per edge of the
  same connection graph our master uses (``coupling.connections``);
- ``<modelName>_OspModelDescription.xml`` beside each FMU (OSP-IS 1.0, namespace
  ``https://open-simulation-platform.com/OspModelDescription/1.0.0``): the FMU's units and its
  ports as typed variable groups (see ``variable_groups``).

``run_libcosim(path)`` runs such a folder (or an ``.ssp``, see ``interop.ssp``) in
libcosimpy and returns a ``RunResult`` whose columns are ``"<instance>.<variable>"`` like our
master's, so ``results.summary`` summarises both the same way.

libcosim's time is integer nanoseconds, so the macro step and end time must be whole numbers of
nanoseconds (checked); its fixed-step algorithm is Jacobi: every simulator steps with the
inputs of the previous communication point.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time as _time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import numpy as np
from groundsim.orchestrator.coupling.master import (
    extraction_folder,
    load_fmu_file,
    uri_safe_folder,
)
from groundsim.orchestrator.interop.system import (
    SystemSpec,
    base_unit_attributes,
    exact_ns,
    export_file_names,
    format_value,
    system_spec,
    unit_name,
    xml_text,
)
from groundsim.orchestrator.results.run_result import COMPLETE, INCOMPLETE, RunResult, TimeSeries
from groundsim.orchestrator.scenario import Scenario, load_scenario
from groundsim.orchestrator.ssd import InteropError, read_ssd

OSP_SYSTEM_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
OSP_MD_NS = "https://open-simulation-platform.com/OspModelDescription/1.0.0"
OSP_SYSTEM_FILE = "OspSystemStructure.xml"

#: typed variable groups by the unit of their variables (OSP-IS 1.0 group element names)
UNIT_GROUP = {
    "N": "Force",
    "N.m": "Torque",
    "m/s": "LinearVelocity",
    "rad/s": "AngularVelocity",
    "m": "LinearDisplacement",
    "rad": "AngularDisplacement",
    "m/s2": "LinearAcceleration",
    "rad/s2": "AngularAcceleration",
}
#: 3-vectors whose components are not named <stem>_x|y|z (docs/ports.md section 4)
NAMED_TRIADS = {
    ("north", "east", "down"): "position",
    ("roll", "pitch", "yaw"): "attitude",
    ("surge_velocity", "sway_velocity", "heave_velocity"): "linear_velocity",
    ("roll_rate", "pitch_rate", "yaw_rate"): "angular_velocity",
}
#: (effort group, flow group, port name): force and velocity (torque and angular velocity) of
#: one interaction, so their product is the power exchanged through it (docs/interop.md, OSP folder)
POWER_PAIRS = (
    ("external_force", "linear_velocity", "external_linear_port"),
    ("external_moment", "angular_velocity", "external_angular_port"),
    ("soil_force", "linear_velocity", "soil_linear_port"),
    ("soil_moment", "angular_velocity", "soil_angular_port"),
    ("contact_force", "contact_velocity", "contact_linear_port"),
)
PORT_KINDS = {
    ("Force", "LinearVelocity"): "LinearMechanicalPort",
    ("Torque", "AngularVelocity"): "AngularMechanicalPort",
}
#: the order OSP-IS 1.0 prescribes for the children of VariableGroups (the subset used here)
GROUP_ORDER = (
    "Generic",
    "Force",
    "Torque",
    "LinearVelocity",
    "AngularVelocity",
    "LinearDisplacement",
    "AngularDisplacement",
    "LinearAcceleration",
    "AngularAcceleration",
    "LinearMechanicalPort",
    "AngularMechanicalPort",
)


# --- variable groups -----------------------------------------------------------------------------
@dataclass
class VariableGroup:
    """One OSP-IS variable group: ``kind`` is the element name (Force, Generic, ...)."""

    kind: str
    name: str
    variables: list[tuple[str, str]] = field(default_factory=list)  #: (variable, unit)
    children: list[VariableGroup] = field(default_factory=list)
    causality: str = ""

    def all_variables(self) -> list[str]:
        out = [v for v, _ in self.variables]
        for c in self.children:
            out += c.all_variables()
        return out


def variable_groups(model_description: Any) -> list[VariableGroup]:
    """The OSP-IS variable groups of an FMU's inputs and outputs, in schema order.

    - three Real variables ``<stem>_x|y|z`` (or a triad of ``NAMED_TRIADS``) with one unit and
      one causality form a typed group chosen by the unit (``UNIT_GROUP``), named after the stem;
    - an effort group and a flow group of ``POWER_PAIRS`` with opposite causalities in the same
      FMU become a LinearMechanicalPort (Force + LinearVelocity) or an AngularMechanicalPort
      (Torque + AngularVelocity); each group joins at most one port;
    - every other input or output goes into a Generic group ``inputs`` or ``outputs``.
    """
    ports = [v for v in model_description.modelVariables if v.causality in ("input", "output")]
    by_name = {v.name: v for v in ports}
    used: set[str] = set()
    typed: dict[str, VariableGroup] = {}

    def try_triad(names: Sequence[str], group_name: str) -> None:
        vs = [by_name.get(n) for n in names]
        if any(v is None or v.type != "Real" or v.name in used for v in vs):
            return
        units = {unit_name(v) for v in vs}
        causalities = {v.causality for v in vs}
        if len(units) != 1 or len(causalities) != 1:
            return
        kind = UNIT_GROUP.get(units.pop())
        if kind is None:
            return
        typed[group_name] = VariableGroup(
            kind, group_name, [(v.name, unit_name(v)) for v in vs], causality=causalities.pop()
        )
        used.update(names)

    for names, group_name in NAMED_TRIADS.items():
        try_triad(names, group_name)
    for v in ports:
        if v.name.endswith("_x"):
            stem = v.name[:-2]
            try_triad([f"{stem}_x", f"{stem}_y", f"{stem}_z"], stem)

    groups: list[VariableGroup] = []
    paired: set[str] = set()
    for effort, flow, port_name in POWER_PAIRS:
        e, f = typed.get(effort), typed.get(flow)
        if e is None or f is None or effort in paired or flow in paired:
            continue
        kind = PORT_KINDS.get((e.kind, f.kind))
        if kind is None or e.causality == f.causality:
            continue
        groups.append(VariableGroup(kind, port_name, children=[e, f]))
        paired.update((effort, flow))
    groups += [g for n, g in typed.items() if n not in paired]
    for causality in ("input", "output"):
        rest = [v for v in ports if v.causality == causality and v.name not in used]
        if rest:
            groups.append(
                VariableGroup(
                    "Generic",
                    f"{causality}s",
                    [(v.name, unit_name(v)) for v in rest],
                    causality=causality,
                )
            )
    rank = {k: i for i, k in enumerate(GROUP_ORDER)}
    return sorted(groups, key=lambda g: rank[g.kind])  # stable: keeps declaration order within


def _group_element(parent: ET.Element, group: VariableGroup) -> None:
    el = ET.SubElement(parent, f"{{{OSP_MD_NS}}}{group.kind}", name=group.name)
    for name, unit in group.variables:
        attrs = {"ref": name}
        if unit:
            attrs["unit"] = unit
        ET.SubElement(el, f"{{{OSP_MD_NS}}}Variable", attrs)
    for child in group.children:
        _group_element(el, child)


def osp_model_description_xml(model_description: Any) -> str:
    """The ``<modelName>_OspModelDescription.xml`` text of an FMU (fmpy model description)."""
    root = ET.Element(f"{{{OSP_MD_NS}}}OspModelDescription", version="1.0")
    groups = variable_groups(model_description)
    used_units = {u for g in groups for u in _group_units(g) if u}
    if used_units:
        units_el = ET.SubElement(root, f"{{{OSP_MD_NS}}}UnitDefinitions")
        for u in model_description.unitDefinitions:
            if u.name not in used_units:
                continue
            unit_el = ET.SubElement(units_el, f"{{{OSP_MD_NS}}}Unit", name=u.name)
            if u.baseUnit is not None:
                ET.SubElement(unit_el, f"{{{OSP_MD_NS}}}BaseUnit", base_unit_attributes(u))
    groups_el = ET.SubElement(root, f"{{{OSP_MD_NS}}}VariableGroups")
    for g in groups:
        _group_element(groups_el, g)
    return xml_text(root, OSP_MD_NS)


def _group_units(group: VariableGroup) -> list[str]:
    return [u for _, u in group.variables] + [u for c in group.children for u in _group_units(c)]


def _group_pairs(a: VariableGroup, b: VariableGroup) -> list[tuple[str, str]] | None:
    """Variables of two groups of one kind paired by position (libcosim's rule), or None."""
    if a.kind != b.kind or len(a.variables) != len(b.variables):
        return None
    if len(a.children) != len(b.children):
        return None
    pairs = [(x, y) for (x, _), (y, _) in zip(a.variables, b.variables)]
    for ca, cb in zip(a.children, b.children):
        sub = _group_pairs(ca, cb)
        if sub is None:
            return None
        pairs += sub
    return pairs


def group_connections(system: SystemSpec) -> tuple[list[tuple[str, str, str, str]], list[Any]]:
    """The graph's connections as OSP VariableGroupConnections where whole groups connect.

    Two typed groups of one kind in two instances connect as a group when every pair of
    their variables (paired by position, ports through their Force/Velocity parts) is a
    connection of the graph, in either direction: the seabed's ``soil_linear_port`` to the
    ship's ``external_linear_port``, ``position`` to ``position``, ... Top-level groups and
    the groups nested in ports are candidates (libcosim finds both by name). Returns
    ``([(instance_a, group_a, instance_b, group_b), ...], connections left over)``.
    """
    groups: dict[str, list[VariableGroup]] = {}
    for inst in system.instances:
        top = variable_groups(load_fmu_file(system.fmus[inst]).model_description)
        flat = [g for g in top if g.kind != "Generic"]
        flat += [c for g in top for c in g.children]
        groups[inst] = flat
    edges = {}
    for c in system.graph.connections:
        edges[(c.source_instance, c.source_name, c.target_instance, c.target_name)] = c
    used: set[Any] = set()
    found = []
    names = system.instances
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            for ga in groups[a]:
                for gb in groups[b]:
                    pairs = _group_pairs(ga, gb)
                    if not pairs:
                        continue
                    matched = []
                    for x, y in pairs:
                        c = edges.get((a, x, b, y)) or edges.get((b, y, a, x))
                        if c is None or c in used:
                            break
                        matched.append(c)
                    else:
                        used.update(matched)
                        found.append((a, ga.name, b, gb.name))
    return found, [c for c in system.graph.connections if c not in used]


def osp_system_structure_xml(
    system: SystemSpec, sources: Mapping[str, str], *, groups: bool = False
) -> str:
    """The OspSystemStructure.xml text; ``sources``: instance -> FMU file name (relative).

    ``groups=True`` writes whole connected variable groups as VariableGroupConnections
    (``group_connections``) and the rest as VariableConnections; libcosim expands them to
    the same connections, so the system is the same either way.
    """
    exact_ns(system.macro_step, "macro_step")
    exact_ns(system.end_time, "end_time")
    q = lambda tag: f"{{{OSP_SYSTEM_NS}}}{tag}"  # noqa: E731
    root = ET.Element(q("OspSystemStructure"), version="0.1")
    ET.SubElement(root, q("StartTime")).text = repr(system.start_time)
    ET.SubElement(root, q("EndTime")).text = repr(system.end_time)
    ET.SubElement(root, q("BaseStepSize")).text = repr(system.macro_step)
    ET.SubElement(root, q("Algorithm")).text = "fixedStep"
    sims = ET.SubElement(root, q("Simulators"))
    for inst in system.instances:
        sim = ET.SubElement(sims, q("Simulator"), name=inst, source=sources[inst])
        values = system.values.get(inst, {})
        if values:
            ivs = ET.SubElement(sim, q("InitialValues"))
            for name, (type_, value, _) in values.items():
                iv = ET.SubElement(ivs, q("InitialValue"), variable=name)
                tag = "Integer" if type_ == "Enumeration" else type_
                ET.SubElement(iv, q(tag), value=format_value(type_, value))
    grouped, conns = group_connections(system) if groups else ([], system.graph.connections)
    if conns or grouped:
        el = ET.SubElement(root, q("Connections"))
        for a, ga, b, gb in grouped:
            vg = ET.SubElement(el, q("VariableGroupConnection"))
            ET.SubElement(vg, q("VariableGroup"), simulator=a, name=ga)
            ET.SubElement(vg, q("VariableGroup"), simulator=b, name=gb)
        for c in conns:
            vc = ET.SubElement(el, q("VariableConnection"))
            ET.SubElement(vc, q("Variable"), simulator=c.source_instance, name=c.source_name)
            ET.SubElement(vc, q("Variable"), simulator=c.target_instance, name=c.target_name)
    return xml_text(root, OSP_SYSTEM_NS)


def export_osp(
    scenario: Any,
    out_dir: Path | str,
    fmus: Mapping[str, Path | str] | None = None,
    *,
    groups: bool = False,
) -> Path:
    """Write the OSP folder of ``scenario`` (a ``Scenario`` or a TOML path) into ``out_dir``.

    ``groups=True``: connect whole variable groups with VariableGroupConnections where they
    match (same system; see ``group_connections``).

    Returns the path of ``OspSystemStructure.xml``. Existing files of the same names are
    replaced; nothing else in ``out_dir`` is touched. An FMU of the scenario that already lies
    in ``out_dir`` is used where it is, under its own name.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    system = system_spec(scenario, fmus)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    # an FMU that already lies in out_dir (a foreign FMU beside the export) keeps its name and
    # is not copied onto itself; naming it first keeps another FMU of the same file name from
    # being copied over it
    here = out.resolve()
    in_place = {i: p for i, p in system.fmus.items() if Path(p).resolve().parent == here}
    sources = export_file_names({**in_place, **system.fmus})
    written: set[str] = set()
    for inst, path in system.fmus.items():
        name = sources[inst]
        if name in written:
            continue
        target = out / name
        if not (target.exists() and os.path.samefile(path, target)):
            shutil.copyfile(path, target)
        md = load_fmu_file(path).model_description
        # libcosim looks for <FMU file stem>_OspModelDescription.xml beside the FMU
        (out / f"{Path(name).stem}_OspModelDescription.xml").write_text(
            osp_model_description_xml(md), encoding="utf-8"
        )
        written.add(name)
    target = out / OSP_SYSTEM_FILE
    target.write_text(osp_system_structure_xml(system, sources, groups=groups), encoding="utf-8")
    return target


# --- running in libcosim ---------------------------------------------------------------------------
def libcosim_available() -> str | None:
    """None when libcosimpy imports, else the reason it does not."""
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except Exception as error:  # ImportError, or OSError from the shared library
        return f"libcosimpy is not usable here: {type(error).__name__}: {error}"
    return None


def _real_samples(observer: Any, slave: int, ref: int, count: int) -> np.ndarray:
    """All ``count`` Real samples from step 0 of a time-series observer.

    Calls libcosimc directly: libcosimpy 0.0.6's ``time_series_real_samples`` drops one sample
    when step 0 is included (it trims by counting zero step numbers).
    """
    from ctypes import POINTER, c_double, c_int, c_int64, c_size_t, c_uint32

    from libcosimpy._internal import libcosimc, wrap_function
    from libcosimpy.CosimObserver import CosimObserver

    fn = wrap_function(
        lib=libcosimc(),
        funcname="cosim_observer_slave_get_real_samples",
        argtypes=[
            POINTER(CosimObserver),
            c_int,
            c_uint32,
            c_int64,
            c_size_t,
            c_double * count,
            c_int64 * count,
            c_int64 * count,
        ],
        restype=c_int64,
    )
    values, steps, times = (c_double * count)(), (c_int64 * count)(), (c_int64 * count)()
    got = fn(observer.ptr(), slave, ref, 0, count, values, steps, times)
    if got != count:
        raise InteropError(
            f"libcosim returned {got} samples of slave {slave} ref {ref}, not {count}"
        )
    return np.frombuffer(values, dtype=float).copy()


@contextmanager
def _loadable_tmpdir() -> Iterator[None]:
    """TMPDIR, for libcosim's extraction of the FMUs, on a path pythonfmu 0.7 loads FMUs from
    (``coupling.master.uri_safe_folder``): libcosim unpacks every FMU under TMPDIR when the
    execution is created, and a TMPDIR with non-ASCII letters, % or # would crash it there."""
    if uri_safe_folder(tempfile.gettempdir()):
        yield
        return
    old = os.environ.get("TMPDIR")
    os.environ["TMPDIR"] = extraction_folder()
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("TMPDIR", None)
        else:
            os.environ["TMPDIR"] = old


def run_libcosim(
    path: Path | str,
    *,
    end_time: float | None = None,
    output_interval: float | None = None,
    step_size: float | None = None,
) -> RunResult:
    """Run an OSP folder / OspSystemStructure.xml, or an .ssp / .ssd, in libcosimpy.

    Records every output of every simulator at ``output_interval`` (default: each step) into a
    ``RunResult`` with columns ``"<instance>.<variable>"`` (Booleans as 0/1). ``end_time``
    defaults to the file's EndTime (OSP) or DefaultExperiment stopTime (SSP); ``step_size`` is
    needed for an SSP without an OSP algorithm annotation.

    Reals are recorded by libcosim's time-series observer (from the initialised state at
    t = start). libcosim cannot observe Booleans through that observer, so they are read from
    a last-value observer after each recorded step; their row at t = start is false.
    """
    reason = libcosim_available()
    if reason:
        raise InteropError(reason)
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    p = Path(path)
    is_ssp = p.suffix.lower() in (".ssp", ".ssd")
    file_end, file_step = _file_times(p)
    end = float(end_time if end_time is not None else file_end or 0.0)
    h = float(step_size if step_size is not None else file_step or 0.0)
    if not end > 0 or not h > 0:
        raise InteropError(f"{p}: give end_time and step size (the file does not say them)")
    if not is_ssp and step_size is not None and file_step and abs(step_size - file_step) > 1e-12:
        raise InteropError(
            f"{p}: step_size {step_size:g} s differs from the file's BaseStepSize "
            f"{file_step:g} s, which libcosim uses; export with the step you want"
        )
    h_ns, end_ns = exact_ns(h, "step size"), exact_ns(end, "end_time")
    n_steps = end_ns // h_ns
    if n_steps * h_ns != end_ns:
        raise InteropError(f"end_time {end:g} s is not a whole number of steps of {h:g} s")
    every = 1 if output_interval is None else round(output_interval / h)
    if every < 1 or abs(every * h - (output_interval or h)) > 1e-9 * h or n_steps % every:
        raise InteropError(
            f"output_interval {output_interval!r} s is not a whole multiple of {h:g} s"
        )

    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)  # libcosim's default level logs every FMI call
    wall = _time.perf_counter()
    with _loadable_tmpdir():
        if is_ssp:
            ex = CosimExecution.from_ssp_file(str(p), step_size=h_ns if step_size else None)
        else:
            ex = CosimExecution.from_osp_config_file(str(p))
    series = CosimObserver.create_time_series(buffer_size=n_steps + 1)
    last = CosimObserver.create_last_value()
    ex.add_observer(series)
    ex.add_observer(last)
    reals: list[tuple[int, int, str]] = []  # (slave, ref, column)
    bools: dict[int, list[tuple[int, str]]] = {}
    infos = ex.slave_infos()
    for info in infos:
        inst = info.name.decode()
        idx = info.index
        for v in ex.slave_variables(idx):
            if v.causality != CosimVariableCausality.OUTPUT.value:
                continue
            column = f"{inst}.{v.name.decode()}"
            if v.type == CosimVariableType.REAL.value:
                series.start_time_series(idx, v.reference, CosimVariableType.REAL)
                reals.append((idx, v.reference, column))
            elif v.type == CosimVariableType.BOOLEAN.value:
                bools.setdefault(idx, []).append((v.reference, column))
    n_rows = n_steps // every + 1
    bool_rows = {col: np.zeros(n_rows) for refs in bools.values() for _, col in refs}
    status, error, rows = COMPLETE, None, 1
    for row in range(1, n_rows):
        if not ex.step(every):
            from libcosimpy._internal import get_last_error_message

            status = INCOMPLETE
            error = (
                f"libcosim step failed after t = {(row - 1) * every * h:g} s: "
                f"{get_last_error_message()}"
            )
            break
        for idx, refs in bools.items():
            vals = last.last_boolean_values(idx, [r for r, _ in refs])
            for (_, col), x in zip(refs, vals):
                bool_rows[col][row] = float(x)
        rows += 1
    wall = _time.perf_counter() - wall
    columns: dict[str, np.ndarray] = {}
    n_samples = (rows - 1) * every + 1
    for idx, ref, col in reals:
        columns[col] = _real_samples(series, idx, ref, n_samples)[::every]
    columns.update({c: x[:rows] for c, x in bool_rows.items()})
    times = np.arange(rows) * (every * h)
    return RunResult(
        timeseries=TimeSeries(times, columns),
        status=status,
        error=error,
        wall_time=wall,
        algorithm="libcosim-fixed-step",
        macro_step=h,
        end_time=end,
        mode="libcosim",
    )


def _file_times(p: Path) -> tuple[float | None, float | None]:
    """(end time, base step) a system file declares, where it declares them."""
    if p.is_dir():
        p = p / OSP_SYSTEM_FILE
    if p.suffix.lower() in (".ssp", ".ssd"):
        ssd = read_ssd(p)
        return ssd.stop_time, ssd.step_size
    root = ET.parse(p).getroot()
    q = lambda tag: root.find(f"{{{OSP_SYSTEM_NS}}}{tag}")  # noqa: E731
    end = q("EndTime")
    step = q("BaseStepSize")
    return (
        float(end.text) if end is not None and end.text else None,
        float(step.text) if step is not None and step.text else None,
    )
