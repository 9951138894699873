"""Run FMUs and SSP archives in ecos, a native (C++) co-simulation host, and read what it wrote.

``ecos`` is the command-line simulator the PyPI package ``ecospy`` ships (``binaries/ecos``;
it needs Debian's ``libtbb12``). It is not a Python host: our pythonfmu FMUs load in it only
with the environment of ``host_env.host_env()`` (libpython preloaded, ``PYTHONHOME`` and
``PYTHONPATH``), which ``run_ecos`` puts into the process it starts.

``run_ecos(path, ...)`` runs an ``.fmu``, an ``.ssp`` archive or an unpacked SSP folder with
``ecos simulate`` in a work folder and returns an ``EcosRun``: the time series of ecos' own
CSV file and, with ``exact=True``, the same outputs at full precision. What ecos 0.7.2 does,
read from its sources and checked here (docs/interop.md, "Native hosts"):

- **Parameters.** ecos applies an SSP parameter set only when named (``--parameterSet``), and
  only one: the sets of all components that carry that ``ssv:ParameterSet name``. Our export
  names each component's set after the component, so ``run_ecos`` runs a copy of the archive
  (an unpacked folder) whose sets are all named ``PARAMETER_SET`` and passes that name.
- **Coupling.** Fixed-step Jacobi, like libcosim's: every FMU steps from ``t`` with the inputs
  of ``t`` (in parallel threads unless ``parallel=False``); then all connections transfer. The
  initialisation iterates the connections in initialisation mode and leaves it, so a fed FMU's
  outputs at ``t = 0`` are computed from its upstream's start values (as in libcosim).
- **Recording.** ecos writes its CSV row after each step *after* setting the new inputs and
  reading the outputs again. For an output with direct feedthrough that our FMUs update when
  an input is set (the structures' ``contact_force_*``), ecos' row at ``t`` therefore holds the
  value for the inputs of ``t``, which our master records one row later (it records right after
  the step, the value the ship then receives). All other outputs change only in a step.
- **Precision.** The CSV prints every Real with C++ ``std::to_string`` (``printf("%f")``: six
  decimals) and the time with six significant digits, so the file resolves 5e-7 absolute. With
  ``exact=True`` a recorder FMU (pythonfmu, inputs only, connected to every recorded output)
  is added to the system: it writes the values it receives at each communication point with
  all 17 digits. It sees the values ecos *exchanges* (read right after each step, before the
  new inputs are set: our master's convention), not the re-read values of the CSV. It feeds
  nothing back, so the coupled system is the same.
- **Time.** ecos adds the step to its time at every step; ``run_ecos`` passes
  ``--stopTime (n + 1/2) h`` so it makes exactly ``n`` steps, and refuses fewer than 10
  steps (ecos 0.7.2 divides by ``n // 10`` in its progress report: SIGFPE). The CSV rows are
  given the times ``i h`` of their iteration number ``i``.
- ecos unpacks every FMU into a temporary folder that it removes at a normal exit only (not
  when it dies); ``run_ecos`` points ``TMPDIR`` into its work folder and removes that folder
  afterwards.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import subprocess
import tempfile
import time as _time
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import numpy as np
from groundsim.orchestrator.coupling.master import extraction_folder, uri_safe_folder
from groundsim.orchestrator.fmu_build import builder_isolation, default_cache_dir
from groundsim.orchestrator.interop.host_env import host_env
from groundsim.orchestrator.interop.system import format_value, xml_text
from groundsim.orchestrator.results.run_result import COMPLETE, INCOMPLETE, RunResult, TimeSeries
from groundsim.orchestrator.ssd import PREFIXES, SSD_FILE, InteropError, qname, read_ssd

__all__ = [
    "PARAMETER_SET",
    "EcosRun",
    "ecos_available",
    "ecos_executable",
    "ecos_ready_folder",
    "read_ecos_csv",
    "run_ecos",
]

#: the one parameter set name of the folders ``run_ecos`` gives ecos
PARAMETER_SET = "groundsim"
#: the instance name ecos gives the model of ``ecos simulate --path X.fmu``
FMU_INSTANCE = "instance"
RECORDER = "GroundsimRecorder"
ECOS_CSV_NS = "http://github.com/Ecos-platform/libecos/resources/schema/CsvConfig"
MIN_STEPS = 10


# --- the program ---------------------------------------------------------------------------------
def ecos_executable() -> Path:
    """The ``ecos`` program: ``$GROUNDSIM_ECOS``, else ``ecos`` on ``PATH``, else the binary
    inside the installed ``ecospy`` package (its wheel ships it without the execute bit, so it
    is copied once into the build cache and made executable there)."""
    explicit = os.environ.get("GROUNDSIM_ECOS")
    if explicit:
        return Path(explicit)
    on_path = shutil.which("ecos")
    if on_path:
        return Path(on_path)
    import importlib.util  # not ``import ecospy``: that loads libecosc and edits PATH

    spec = importlib.util.find_spec("ecospy")
    if spec is None or not spec.origin:
        raise InteropError("ecos not found: install the ecospy package (pip install ecospy)")
    binary = Path(spec.origin).parent / "binaries" / "ecos"
    if not binary.is_file():
        raise InteropError(f"ecos not found: the ecospy package has no {binary}")
    if os.access(binary, os.X_OK):
        return binary
    digest = hashlib.sha256(binary.read_bytes()).hexdigest()[:16]
    target = default_cache_dir() / "ecos" / digest / "ecos"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f"ecos.{os.getpid()}.part")
        shutil.copyfile(binary, tmp)
        tmp.chmod(tmp.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
        tmp.replace(target)
    return target


@lru_cache(maxsize=1)
def _ecos_version() -> tuple[str | None, str | None]:
    try:
        exe = ecos_executable()
        out = subprocess.run([str(exe), "--version"], capture_output=True, text=True, timeout=30)
    except (InteropError, OSError, subprocess.SubprocessError) as error:
        return None, str(error)
    if out.returncode != 0:
        text = (out.stderr or out.stdout).strip()
        hint = " (install Debian's libtbb12)" if "libtbb" in text else ""
        return None, f"{exe} --version failed (status {out.returncode}): {text}{hint}"
    return out.stdout.strip(), None


def ecos_available() -> str | None:
    """None when the ecos program runs here (``ecos --version``), else the reason. Whether it
    can load our FMUs is ``host_env``'s question (``run_ecos`` raises its ``HostEnvError``)."""
    version, reason = _ecos_version()
    if reason:
        return f"ecos is not usable here: {reason}"
    return None


def ecos_version() -> str:
    version, reason = _ecos_version()
    if reason:
        raise InteropError(reason)
    return version or ""


# --- the system folder ecos runs ------------------------------------------------------------------
def _rename_parameter_sets(folder: Path, ssd_root: ET.Element) -> bool:
    """Give every bound parameter set the name ``PARAMETER_SET``; True if there is any."""
    any_set = False
    for comp in ssd_root.iter(qname("ssd", "Component")):
        bindings = comp.findall(
            f"{qname('ssd', 'ParameterBindings')}/{qname('ssd', 'ParameterBinding')}"
        )
        if len(bindings) > 1:
            raise InteropError(
                f"component {comp.get('name')}: {len(bindings)} parameter bindings; ecos applies "
                "one set per component, so run_ecos supports one binding per component"
            )
        for b in bindings:
            any_set = True
            for pset in b.iter(qname("ssv", "ParameterSet")):
                pset.set("name", PARAMETER_SET)
            source = b.get("source")
            if source:
                file = folder / source
                tree = ET.parse(file)
                tree.getroot().set("name", PARAMETER_SET)
                file.write_text(xml_text(tree.getroot(), prefixes=PREFIXES), encoding="utf-8")
    return any_set


def _fmu_outputs(fmu: Path) -> list[tuple[str, str]]:
    """(name, type) of the FMU's outputs."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    return [(v.name, v.type) for v in md.modelVariables if v.causality == "output"]


def _single_fmu_ssd(
    fmu: Path, folder: Path, start_values: Mapping[str, Any]
) -> tuple[str, ET.Element]:
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    name = md.coSimulation.modelIdentifier
    (folder / "resources").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(fmu, folder / "resources" / fmu.name)
    root = ET.Element(qname("ssd", "SystemStructureDescription"), name=name, version="1.0")
    system = ET.SubElement(root, qname("ssd", "System"), name=name)
    elements = ET.SubElement(system, qname("ssd", "Elements"))
    comp = ET.SubElement(
        elements, qname("ssd", "Component"), name=name, source=f"resources/{fmu.name}"
    )
    connectors = ET.SubElement(comp, qname("ssd", "Connectors"))
    for var, type_ in _fmu_outputs(fmu):
        c = ET.SubElement(connectors, qname("ssd", "Connector"), name=var, kind="output")
        ET.SubElement(c, qname("ssc", type_))
    if start_values:
        types = {v.name: v.type for v in md.modelVariables}
        pset = ET.Element(qname("ssv", "ParameterSet"), version="1.0", name=PARAMETER_SET)
        params = ET.SubElement(pset, qname("ssv", "Parameters"))
        for var, value in start_values.items():
            if var not in types:
                raise InteropError(f"{fmu}: has no variable {var!r}")
            type_ = "Integer" if types[var] == "Enumeration" else types[var]
            p = ET.SubElement(params, qname("ssv", "Parameter"), name=var)
            ET.SubElement(p, qname("ssv", type_), value=format_value(type_, value))
        (folder / "resources" / f"{name}.ssv").write_text(
            xml_text(pset, prefixes=PREFIXES), encoding="utf-8"
        )
        bindings = ET.SubElement(comp, qname("ssd", "ParameterBindings"))
        ET.SubElement(bindings, qname("ssd", "ParameterBinding"), source=f"resources/{name}.ssv")
    return name, root


RECORDER_SCRIPT = '''"""Records its inputs at every communication point with full precision (groundsim)."""
import json

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Integer, Real

COLUMNS = {columns!r}
TYPES = {types!r}
OUT = {out!r}


class {cls}(Fmi2Slave):
    author = "groundsim"
    description = "records its inputs each step (written at terminate)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._values = [False if t == "Boolean" else 0 for t in TYPES]
        self._rows = []
        self._next = 0.0
        kinds = {{"Real": Real, "Integer": Integer, "Boolean": Boolean}}
        for i, type_ in enumerate(TYPES):
            self.register_variable(
                kinds[type_](
                    f"v{{i}}",
                    causality=Fmi2Causality.input,
                    getter=lambda i=i: self._values[i],
                    setter=lambda value, i=i: self._values.__setitem__(i, value),
                )
            )

    def do_step(self, current_time, step_size):
        self._rows.append([current_time, *self._values])
        self._next = current_time + step_size
        return True

    def terminate(self):
        self._rows.append([self._next, *self._values])
        with open(OUT, "w") as f:
            json.dump({{"columns": COLUMNS, "rows": self._rows}}, f)
'''


def _recorder_fmu(columns: Sequence[tuple[str, str]], out_file: Path, folder: Path) -> Path:
    """Build the recorder FMU for ``columns`` (column name, FMI type) into ``folder``."""
    from pythonfmu import FmuBuilder

    names = [c for c, _ in columns]
    types = ["Real" if t not in ("Boolean", "Integer") else t for _, t in columns]
    text = RECORDER_SCRIPT.format(columns=names, types=types, out=str(out_file), cls=RECORDER)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    with tempfile.TemporaryDirectory(prefix="groundsim_recorder_") as tmp:
        script = Path(tmp) / f"groundsim_recorder_{digest}.py"
        script.write_text(text)
        with builder_isolation(script.stem):
            fmu = FmuBuilder.build_FMU(script, dest=folder)
    return Path(fmu)


def _add_recorder(
    folder: Path, root: ET.Element, outputs: Mapping[str, Sequence[tuple[str, str]]], out: Path
) -> list[str]:
    """Add the recorder component, connected to ``outputs`` (instance -> [(name, type)])."""
    system = root.find(qname("ssd", "System"))
    elements = system.find(qname("ssd", "Elements"))
    columns = [(f"{inst}.{name}", t) for inst, outs in outputs.items() for name, t in outs]
    fmu = _recorder_fmu(columns, out, folder / "resources")
    comp = ET.SubElement(
        elements,
        qname("ssd", "Component"),
        name=RECORDER,
        source=f"resources/{fmu.name}",
        type="application/x-fmu-sharedlibrary",
    )
    connectors = ET.SubElement(comp, qname("ssd", "Connectors"))
    connections = system.find(qname("ssd", "Connections"))
    if connections is None:
        connections = ET.SubElement(system, qname("ssd", "Connections"))
    i = 0
    for inst, outs in outputs.items():
        for name, type_ in outs:
            c = ET.SubElement(connectors, qname("ssd", "Connector"), name=f"v{i}", kind="input")
            ET.SubElement(c, qname("ssc", type_))
            ET.SubElement(
                connections,
                qname("ssd", "Connection"),
                startElement=inst,
                startConnector=name,
                endElement=RECORDER,
                endConnector=f"v{i}",
            )
            i += 1
    return [c for c, _ in columns]


def ecos_ready_folder(
    path: Path | str,
    folder: Path | str,
    *,
    record: Path | None = None,
    start_values: Mapping[str, Any] | None = None,
) -> tuple[Path, bool, dict[str, list[tuple[str, str]]]]:
    """Unpack the SSP archive (or copy the SSP folder, or wrap the single FMU) ``path`` into
    ``folder`` as ecos should run it: every parameter set named ``PARAMETER_SET``, and with
    ``record`` (a JSON file to write) the recorder FMU connected to every output connector.
    ``start_values`` (variable -> value) become the parameter set of a single FMU.

    Returns (folder, whether it has parameters, instance -> [(output, type)])."""
    src, folder = Path(path), Path(folder)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    if src.suffix.lower() == ".fmu":
        _, root = _single_fmu_ssd(src, folder, start_values or {})
    elif start_values:
        raise InteropError("start_values are for a single FMU; an SSP carries its own")
    else:
        if src.is_dir():
            shutil.copytree(src, folder, dirs_exist_ok=True)
        else:
            with zipfile.ZipFile(src) as zf:
                for member in zf.namelist():
                    target = (folder / member).resolve()
                    if not target.is_relative_to(folder.resolve()):
                        raise InteropError(f"{src}: member {member!r} leaves the archive folder")
                zf.extractall(folder)
        root = ET.parse(folder / SSD_FILE).getroot()
    has_parameters = _rename_parameter_sets(folder, root)
    outputs: dict[str, list[tuple[str, str]]] = {}
    for comp in root.iter(qname("ssd", "Component")):
        outs = []
        for con in comp.iterfind(f"{qname('ssd', 'Connectors')}/{qname('ssd', 'Connector')}"):
            type_el = next(iter(con), None)
            type_ = type_el.tag.rsplit("}", 1)[-1] if type_el is not None else "Real"
            if con.get("kind") == "output" and type_ in ("Real", "Integer", "Boolean"):
                outs.append((con.get("name", ""), type_))
        outputs[comp.get("name", "")] = outs
    if record is not None:
        _add_recorder(folder, root, outputs, Path(record))
    (folder / SSD_FILE).write_text(xml_text(root, prefixes=PREFIXES), encoding="utf-8")
    return folder, has_parameters, outputs


def _csv_config(outputs: Mapping[str, Sequence[tuple[str, str]]], extra: Sequence[str]) -> str:
    wanted: dict[str, list[str]] = {inst: [n for n, _ in outs] for inst, outs in outputs.items()}
    for column in extra:
        inst, _, name = column.partition(".")
        wanted.setdefault(inst, []).append(name)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ecos:CsvConfig xmlns:ecos="{ECOS_CSV_NS}">',
        "  <ecos:components>",
    ]
    for inst, names in wanted.items():
        lines.append(f'    <ecos:component name="{_attr(inst)}">')
        lines += [f'      <ecos:variable name="{_attr(n)}"/>' for n in names]
        lines.append("    </ecos:component>")
    lines += ["  </ecos:components>", "</ecos:CsvConfig>", ""]
    return "\n".join(lines)


def _attr(text: str) -> str:
    return text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")


# --- reading what ecos wrote ------------------------------------------------------------------------
def read_ecos_csv(
    path: Path | str, step_size: float, rename: Mapping[str, str] | None = None
) -> TimeSeries:
    """ecos' CSV file as a ``TimeSeries`` with columns ``"<instance>.<variable>"`` (Reals,
    Integers, Booleans as 0/1; Strings are left out) and times ``iteration * step_size``.

    ``rename``: instance names to replace (``{"instance": "ShipDynamics"}`` for a single FMU)."""
    lines = Path(path).read_text().splitlines()
    if not lines:
        raise InteropError(f"{path}: empty")
    header = lines[0].split(", ")
    if header[:2] != ["iterations", "time"]:
        raise InteropError(f"{path}: not an ecos CSV file (header {header[:2]})")
    keep: list[tuple[int, str]] = []
    for j, h in enumerate(header[2:], 2):
        ident, _, type_ = h.rpartition("[")
        inst, _, var = ident.partition("::")
        if type_.rstrip("]") in ("REAL", "INT", "BOOL"):
            keep.append((j, f"{(rename or {}).get(inst, inst)}.{var}"))
    rows = [line.split(", ") for line in lines[1:] if line.strip()]
    bad = [i for i, r in enumerate(rows) if len(r) != len(header)]
    if bad:
        raise InteropError(f"{path}: row {bad[0] + 1} has a different number of fields")
    iterations = np.array([int(r[0]) for r in rows], dtype=float)
    columns = {name: np.array([float(r[j]) for r in rows]) for j, name in keep}
    return TimeSeries(iterations * step_size, columns)


def _read_recorder(path: Path) -> TimeSeries:
    data = json.loads(path.read_text())
    rows = np.array(data["rows"], dtype=float).reshape(-1, len(data["columns"]) + 1)
    return TimeSeries(rows[:, 0], {c: rows[:, i + 1] for i, c in enumerate(data["columns"])})


# --- running ---------------------------------------------------------------------------------------
@dataclass
class EcosRun:
    """One ``ecos simulate`` process and what it wrote."""

    csv: TimeSeries  #: ecos' own CSV (6 decimals; rows after the new inputs are set)
    recorded: TimeSeries | None  #: exact=True: the exchanged outputs at full precision
    returncode: int
    wall_time: float  #: the whole ecos process (start, load, initialise, run, exit)
    command: list[str]
    log: str  #: ecos' stdout and stderr
    step_size: float
    end_time: float
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return bool(
            self.returncode == 0
            and len(self.csv)
            and self.csv.time[-1] >= self.end_time - 0.5 * self.step_size
        )

    def result(self, exact: bool = True) -> RunResult:
        """The run as a ``RunResult`` (the recorded series if there is one and ``exact``)."""
        ts = self.recorded if exact and self.recorded is not None else self.csv
        error = None
        if not self.complete:
            status = str(self.returncode)
            if self.returncode < 0:
                import signal

                status += f" ({signal.Signals(-self.returncode).name})"
            error = f"ecos ended with status {status}: {self.log.strip()[-2000:]}"
        return RunResult(
            timeseries=ts,
            status=COMPLETE if self.complete else INCOMPLETE,
            error=error,
            wall_time=self.wall_time,
            algorithm="ecos-fixed-step",
            macro_step=self.step_size,
            end_time=self.end_time,
            mode="ecos",
        )


def _times(p: Path, end_time: float | None, step_size: float | None) -> tuple[float, float]:
    file_end = file_step = None
    if p.suffix.lower() == ".fmu":
        from fmpy import read_model_description

        ex = read_model_description(str(p)).defaultExperiment
        if ex is not None:
            file_end, file_step = ex.stopTime, ex.stepSize
    else:
        ssd = read_ssd(p)
        file_end, file_step = ssd.stop_time, ssd.step_size
    end = float(end_time if end_time is not None else file_end or 0.0)
    h = float(step_size if step_size is not None else file_step or 0.0)
    if not (end > 0 and h > 0):
        raise InteropError(f"{p}: give end_time and step_size (the file does not say them)")
    return end, h


def run_ecos(
    path: Path | str,
    *,
    end_time: float | None = None,
    step_size: float | None = None,
    work_dir: Path | str | None = None,
    exact: bool = False,
    parallel: bool = True,
    csv_extra: Sequence[str] = (),
    start_values: Mapping[str, Any] | None = None,
    env: Mapping[str, str] | None = None,
    timeout: float = 600.0,
) -> EcosRun:
    """Run an ``.fmu``, ``.ssp`` or SSP folder in ``ecos simulate`` (see the module docstring).

    ``end_time``/``step_size`` default to the SSP's DefaultExperiment stop time and OSP base
    step (an FMU's DefaultExperiment). The CSV holds every output (Real, Integer, Boolean)
    plus ``csv_extra`` (``"<instance>.<variable>"``, e.g. parameters). ``exact`` adds the
    recorder FMU. ``start_values`` (variable -> value) set a single FMU's parameters and
    inputs (it then runs as a one-component SSP folder). ``env`` replaces ``host_env()`` on
    top of this process's environment (to show what happens without it). ``work_dir`` (default: a new temporary folder) keeps the system folder, the
    CSV and the recorder's file.
    """
    reason = ecos_available()
    if reason:
        raise InteropError(reason)
    p = Path(path)
    end, h = _times(p, end_time, step_size)
    n = round(end / h)
    if abs(n * h - end) > 1e-9 * max(1.0, end):
        raise InteropError(f"end_time {end:g} s is not a whole number of steps of {h:g} s")
    if n < MIN_STEPS:
        raise InteropError(
            f"{n} steps: ecos 0.7.2 needs at least {MIN_STEPS} (its progress report divides "
            "by steps // 10 and the process dies with SIGFPE)"
        )
    # ecos extracts the FMUs under work/tmp: on a path pythonfmu 0.7 can read back
    # (``uri_safe_folder``; the default folder follows the master's choice of one)
    if work_dir is None:
        work = Path(tempfile.mkdtemp(prefix="ecos_run_", dir=extraction_folder()))
    else:
        work = Path(work_dir)
        if not uri_safe_folder(work):
            raise InteropError(
                f"work_dir {str(work)!r}: ecos extracts the FMUs below it, and pythonfmu 0.7 "
                "FMUs cannot be loaded from a path with characters other than "
                "[A-Za-z0-9._~/-] and spaces; give another work_dir"
            )
    work.mkdir(parents=True, exist_ok=True)
    record = (work / "recorded.json").resolve() if exact else None
    if record is not None:
        record.unlink(missing_ok=True)
    system = work / "system"
    rename: dict[str, str] = {}
    if p.suffix.lower() == ".fmu" and not exact and not start_values:
        target, has_parameters = p.resolve(), False
        from fmpy import read_model_description

        model = read_model_description(str(p)).coSimulation.modelIdentifier
        outputs = {FMU_INSTANCE: _fmu_outputs(p)}
        rename = {FMU_INSTANCE: model}
        csv_name = p.stem
    else:
        target, has_parameters, outputs = ecos_ready_folder(
            p, system, record=record, start_values=start_values
        )
        csv_name = system.name
    config = work / "CsvConfig.xml"
    config.write_text(_csv_config(outputs, csv_extra), encoding="utf-8")
    csv_file = work / f"{csv_name}.csv"
    csv_file.unlink(missing_ok=True)
    command = [
        str(ecos_executable()),
        "simulate",
        "--path",
        str(target),
        "--stepSize",
        repr(h),
        "--stopTime",
        repr((n + 0.5) * h),
        "--csvConfig",
        str(config),
        "--logLevel",
        "warn",
    ]
    if has_parameters:
        command += ["--parameterSet", PARAMETER_SET]
    if not parallel:
        command.append("--noParallel")
    tmp = work / "tmp"
    tmp.mkdir(exist_ok=True)
    env = {**os.environ, **(host_env() if env is None else env), "TMPDIR": str(tmp)}
    start = _time.perf_counter()
    try:
        proc = subprocess.run(
            command, cwd=work, env=env, capture_output=True, text=True, timeout=timeout
        )
        returncode, log = proc.returncode, proc.stdout + proc.stderr
    except subprocess.TimeoutExpired as error:
        returncode, log = -9, f"timed out after {timeout:g} s: {error}"
    wall = _time.perf_counter() - start
    shutil.rmtree(tmp, ignore_errors=True)
    csv = (
        read_ecos_csv(csv_file, h, rename)
        if csv_file.is_file() and csv_file.stat().st_size
        else TimeSeries(np.zeros(0), {})
    )
    recorded = _read_recorder(record) if record is not None and record.is_file() else None
    files = {"csv": csv_file, "csv_config": config}
    if record is not None:
        files["recorded"] = record
    if target != p.resolve():
        files["system"] = Path(target)
    return EcosRun(csv, recorded, returncode, wall, command, log, h, end, files)
