"""The fmpy co-simulation master: FMI 2.0 co-simulation FMUs coupled at a fixed macro step.

Design for speed (a sweep runs thousands of cases per process):

- each FMU file is extracted and its modelDescription read ONCE per process (module cache);
  each instance is instantiated once per ``Master`` and reused with ``fmi2Reset``;
- every signal lives in one flat numpy buffer per type (Real: float64; Boolean/Integer:
  int32). An instance's outputs are a contiguous slice of that buffer, and ``fmi2GetReal``
  writes straight into it; its inputs are gathered with one ``np.take`` from precomputed
  source indices into a preallocated input array that ``fmi2SetReal`` reads. Per macro step an
  instance costs one get and one set call per type it uses plus ``fmi2DoStep``; there is no
  Python loop over variables anywhere in the step;
- the FMI functions are called through fmpy's raw ctypes bindings with preallocated ctypes
  arrays (fmpy's convenience wrappers allocate new arrays on every call);
- time is ``start + n*h`` with an integer step count, never an accumulated float;
- outputs are recorded into preallocated arrays every ``output_interval``.

Errors: any FMI status worse than warning, or an exception from fmpy, ends the run; the
messages the FMU logged (captured through the logger callback) are part of the error, and the
rows computed so far are kept (the result is marked "incomplete").
"""

from __future__ import annotations

import atexit
import ctypes
import logging
import math
import os
import shutil
import stat
import sys
import tempfile
import time as _time
import weakref
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from fmpy import platform as fmpy_platform
from fmpy import read_model_description
from fmpy import sharedLibraryExtension as fmpy_sharedLibraryExtension
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2False,
    fmi2FMUstate,
    fmi2Integer,
    fmi2Real,
    fmi2True,
    fmi2ValueReference,
)
from groundsim.orchestrator.coupling.algorithms import CouplingAlgorithm, make_algorithm

try:  # pin the installed pythonfmu before any FMU loads: see _pin_pythonfmu
    import pythonfmu as _installed_pythonfmu  # noqa: F401
except ImportError:  # pragma: no cover - only FMUs not made with pythonfmu then
    _installed_pythonfmu = None
from groundsim.orchestrator.archives import ArchiveError, extract_archive
from groundsim.orchestrator.coupling import stop
from groundsim.orchestrator.coupling.connections import (
    Connection,
    ConnectionGraph,
    CouplingError,
    Port,
)
from groundsim.orchestrator.coupling.time_grid import steps_per_output, whole_steps
from groundsim.orchestrator.results.run_result import (
    COMPLETE,
    INCOMPLETE,
    INTERRUPTED,
    RunResult,
    TimeSeries,
)

log = logging.getLogger("groundsim.master")

_STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")
_INT_TYPES = ("Boolean", "Integer")


class FmuError(RuntimeError):
    """An FMI call failed; the message has the instance, the call, the status and the log."""

    def __init__(
        self,
        instance: str,
        function: str,
        status: int | str,
        messages: list[str] | None = None,
        at_time: float | None = None,
    ) -> None:
        self.instance = instance
        self.function = function
        self.status = status
        self.messages = list(messages or [])
        self.time = at_time
        label = _STATUS[status] if isinstance(status, int) and 0 <= status < 6 else status
        where = f" at t = {at_time:g} s" if at_time is not None else ""
        text = f"FMU {instance}: {function} failed ({label}){where}"
        if self.messages:
            text += ": " + " | ".join(self.messages)
        super().__init__(text)


# Why pythonfmu is imported above: a pythonfmu FMU ships a copy of the pythonfmu package in
# its resources/ and its runtime puts that folder on sys.path. If the host has not imported
# pythonfmu yet, every later "import pythonfmu" in the process gets the FMU's copy, which has
# no resources/binaries; an FMU built afterwards in the same process (a sweep or a test that
# rebuilds after a source change) then silently lacks binaries/ and poisons the build cache.
# Importing the installed package first keeps sys.modules pointing at it.


class FmuLoadError(ValueError):
    """An FMU file that cannot be used here (missing, not co-simulation, no binary)."""


# --- FMU files: extracted once per process ---------------------------------------------------
@dataclass
class FmuFile:
    """One FMU file, extracted, with its model description."""

    path: Path
    unzip_dir: str
    model_description: Any
    #: whether ``release_fmus`` deletes ``unzip_dir`` (False: a shared extraction-cache entry)
    owned: bool = True

    @property
    def identifier(self) -> str:
        return self.model_description.coSimulation.modelIdentifier

    def variables(self) -> dict[str, Any]:
        return {v.name: v for v in self.model_description.modelVariables}

    def ports(self, instance: str) -> list[Port]:
        out = []
        for v in self.model_description.modelVariables:
            if v.causality in ("input", "output"):
                unit = v.unit or (v.declaredType.unit if v.declaredType else None) or ""
                out.append(Port(instance, v.name, v.causality, v.type, unit, v.valueReference))
        return out


_FILES: dict[tuple[str, int, int], FmuFile] = {}
_PLATFORM = fmpy_platform
_SUFFIX = fmpy_sharedLibraryExtension
_KEEP_ALIVE: list[Any] = []
#: where FMU files are extracted (None: the system's temporary folder)
_EXTRACTION_ROOT: list[str | None] = [None]
#: requested extraction folder -> the folder used (itself, or a fallback; see extraction_folder)
_EXTRACTION_CHOICE: dict[str, str] = {}


def set_extraction_root(folder: str | Path | None) -> None:
    """Extract FMU files under ``folder`` from now on (a Dask worker uses its own folder).

    A folder whose path pythonfmu cannot read back from a resource URI is replaced by a
    private fallback (``extraction_folder``)."""
    _EXTRACTION_ROOT[0] = None if folder is None else str(folder)


def uri_safe_folder(folder: str | Path) -> bool:
    """Whether pythonfmu 0.7 finds a file under ``folder`` from the file URI fmpy gives it.

    fmpy passes ``fmuResourceLocation`` as ``pathlib.Path.as_uri()``, which percent-encodes
    every byte outside ``[A-Za-z0-9._~/-]`` (RFC 3986: non-ASCII letters, ``%``, ``#``, ...).
    pythonfmu's ``fmi2Instantiate`` only strips ``file://`` and decodes ``%20``; any other
    escape leaves a path that does not exist, its runtime then finds no slave class and
    crashes the process (SIGSEGV) before any Python code of the FMU runs.
    """
    uri = Path(os.path.abspath(folder)).as_uri()
    return "%" not in uri.replace("%20", "")


def _private_folder(path: Path) -> bool:
    """Create ``path`` (mode 0o700) unless it exists; whether it is a real folder of ours
    that only we can enter (a shared /tmp may hold a planted folder or link of that name)."""
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = path.lstat()
    except OSError:
        return False
    if not stat.S_ISDIR(st.st_mode):
        return False
    if hasattr(os, "getuid"):
        if st.st_uid != os.getuid():
            return False
        if st.st_mode & 0o077:
            try:
                path.chmod(0o700)
            except OSError:
                return False
    return os.access(path, os.W_OK | os.X_OK)


def _fallback_folders() -> list[Path]:
    # only [A-Za-z0-9._-/] in what is added, so a safe parent gives a safe folder
    folders = []
    if hasattr(os, "getuid"):
        folders.append(Path("/tmp") / f"groundsim-fmus-{os.getuid()}")
    from groundsim.orchestrator.fmu_build import default_cache_dir

    folders.append(Path(os.path.abspath(default_cache_dir())) / "fmu-extraction")
    return folders


def extraction_folder() -> str:
    """The folder FMU files are extracted under: the one ``set_extraction_root`` gave, else the
    system's temporary folder (TMPDIR); if pythonfmu cannot read FMU resources there
    (``uri_safe_folder``), a private groundsim folder: ``/tmp/groundsim-fmus-<uid>``, else
    ``<cache>/fmu-extraction`` (created with mode 0o700; the per-file folders inside are
    deleted by ``release_fmus``). Raises ``FmuLoadError`` when none can be used."""
    requested = os.path.abspath(_EXTRACTION_ROOT[0] or tempfile.gettempdir())
    chosen = _EXTRACTION_CHOICE.get(requested)
    if chosen is not None and os.path.isdir(chosen):
        return chosen
    if uri_safe_folder(requested):
        chosen = requested
    else:
        candidates = _fallback_folders()
        usable = [f for f in candidates if uri_safe_folder(f) and _private_folder(f)]
        if not usable:
            raise FmuLoadError(
                "cannot extract FMU files: pythonfmu 0.7 FMUs cannot be loaded from "
                f"{requested!r} (its file URI has escapes other than %20: only "
                "[A-Za-z0-9._~/-] and spaces are read back), and no fallback folder is usable "
                f"({', '.join(str(f) for f in candidates)}: each must be a folder of this user "
                "that only it can enter, on such a path). Set TMPDIR to a folder whose path has "
                "only those characters."
            )
        chosen = str(usable[0])
        log.info(
            "extracting FMU files under %s: pythonfmu 0.7 cannot load FMUs from %r "
            "(characters other than [A-Za-z0-9._~/-] and spaces in the path)",
            chosen,
            requested,
        )
    _EXTRACTION_CHOICE[requested] = chosen
    return chosen


#: name of the environment setting that switches the extraction cache off ("0", "off", "no")
EXTRACTION_CACHE_SETTING = "GROUNDSIM_EXTRACTION_CACHE"
#: entries of the extraction cache unused for this long are deleted (when a new one is made)
EXTRACTION_CACHE_MAX_AGE_S = 14 * 86400.0
_MD_PICKLE = "groundsim-model-description.pickle"


def extraction_cache() -> Path | None:
    """The folder of extracted FMU files kept between processes (``<cache>/extracted``), or
    None when it is switched off (``GROUNDSIM_EXTRACTION_CACHE=0``) or unusable: not a private
    folder of this user (mode 0o700) or on a path pythonfmu cannot read back
    (``uri_safe_folder``); files are then extracted per process as before."""
    if os.environ.get(EXTRACTION_CACHE_SETTING, "").strip().lower() in ("0", "off", "no", "false"):
        return None
    from groundsim.orchestrator.fmu_build import default_cache_dir

    root = Path(os.path.abspath(default_cache_dir())) / "extracted"
    if not uri_safe_folder(root) or not _private_folder(root):
        return None
    return root


def _prune_extraction_cache(root: Path, keep: Path) -> None:
    """Delete entries (and abandoned partial extractions) unused for
    ``EXTRACTION_CACHE_MAX_AGE_S``; each use of an entry renews its folder's mtime."""
    limit = _time.time() - EXTRACTION_CACHE_MAX_AGE_S
    try:
        entries = list(root.iterdir())
    except OSError:  # pragma: no cover - the folder went away
        return
    for entry in entries:
        try:
            if entry != keep and entry.is_dir() and entry.lstat().st_mtime < limit:
                shutil.rmtree(entry, ignore_errors=True)
        except OSError:  # pragma: no cover - removed by another process meanwhile
            pass


def _read_cosimulation_description(p: Path, validate: bool) -> Any:
    """The modelDescription of FMU file ``p`` (fmpy), refused unless it is readable and has a
    co-simulation interface."""
    try:
        md = read_model_description(str(p), validate=validate)
    except Exception as error:
        raise FmuLoadError(f"{p} is not a readable FMU: {error}") from None
    if md.coSimulation is None:
        raise FmuLoadError(f"{p} has no co-simulation interface")
    return md


def _cached_extraction(p: Path, validate: bool) -> tuple[str, Any] | None:
    """The extraction-cache entry of FMU file ``p`` and its model description: extracted once
    per content (the folder is named by the file's SHA-256), reused by every later process.

    A host re-extracting an FMU at every load spends about 30 ms per FMU file here, and its
    Python sources then lie at a new path every run. An entry is written into a temporary
    folder and renamed into place, so a folder with an entry's name is complete (a concurrent
    process that loses the rename uses the winner's). The parsed model description is kept
    beside the files (a pickle, per fmpy version, marking whether it was schema-validated).
    Returns None where the cache is off or unusable (``extraction_cache``).
    """
    root = extraction_cache()
    if root is None:
        return None
    import hashlib
    import pickle

    from fmpy import __version__ as fmpy_version

    digest = hashlib.sha256(p.read_bytes()).hexdigest()[:32]
    entry = root / digest
    pickled = entry / _MD_PICKLE
    md = None
    try:
        with open(pickled, "rb") as stream:
            version, validated, cached = pickle.load(stream)
        if version == fmpy_version and (validated or not validate):
            md = cached
    except Exception:  # noqa: BLE001 - none yet, or unreadable: parse the XML again
        md = None
    fresh_md = md is None
    if fresh_md:
        md = _read_cosimulation_description(p, validate)
    if not entry.is_dir():
        try:
            tmp = Path(tempfile.mkdtemp(prefix=".partial-", dir=root))
            extract_archive(p, tmp)
        except ArchiveError as error:
            raise FmuLoadError(str(error)) from None
        try:
            tmp.rename(entry)
        except OSError:  # another process finished first: use its entry
            shutil.rmtree(tmp, ignore_errors=True)
        _prune_extraction_cache(root, entry)
    else:
        try:  # in use: not pruned (renewed at most daily: a utime costs 1-2 ms here)
            if entry.stat().st_mtime < _time.time() - 86400.0:
                os.utime(entry)
        except OSError:  # pragma: no cover
            pass
    if fresh_md:
        try:
            fd, name = tempfile.mkstemp(prefix=".md-", dir=entry)
            with os.fdopen(fd, "wb") as stream:
                pickle.dump((fmpy_version, validate, md), stream)
            os.replace(name, pickled)
        except Exception:  # noqa: BLE001 - a cache that cannot be written: parse next time
            pass
    return str(entry), md


def load_fmu_file(path: Path | str, validate: bool = True) -> FmuFile:
    """Extract and read ``path`` once per process (keyed by path, size and mtime).

    ``validate``: check the modelDescription against the FMI schema (fmpy), as every FMU
    from outside needs; ``False`` only for FMUs this process's builder wrote and the tests
    validate (the schema check is two thirds of reading a modelDescription).

    The files are extracted into the extraction cache, once per file content, when it is
    usable (``extraction_cache``); otherwise into a folder of this process under
    ``extraction_folder()``, deleted by ``release_fmus``.
    """
    p = Path(path).resolve()
    if not p.is_file():
        raise FmuLoadError(f"FMU file {p} does not exist")
    st = p.stat()
    key = (str(p), st.st_size, st.st_mtime_ns)
    f = _FILES.get(key)
    if f is None:
        cached = _cached_extraction(p, validate)
        owned = cached is None
        if cached is not None:
            unzip_dir, md = cached
        else:
            md = _read_cosimulation_description(p, validate)
        if owned:
            try:
                folder = tempfile.mkdtemp(prefix="groundsim_fmu_", dir=extraction_folder())
                unzip_dir = str(extract_archive(p, folder))
            except ArchiveError as error:
                raise FmuLoadError(str(error)) from None
        identifier = md.coSimulation.modelIdentifier
        platform_dir = Path(unzip_dir) / "binaries" / _PLATFORM
        if not (platform_dir / f"{identifier}{_SUFFIX}").is_file():
            found = sorted(x.name for x in (Path(unzip_dir) / "binaries").glob("*"))
            if owned:
                shutil.rmtree(unzip_dir, ignore_errors=True)
            raise FmuLoadError(
                f"{p} has no binary for this platform (binaries/{_PLATFORM}/{identifier}"
                f"{_SUFFIX}); it has: {', '.join(found) or 'no binaries'}; rebuild it "
                "(groundsim build-fmus) or clear the FMU cache"
            )
        f = FmuFile(p, unzip_dir, md, owned)
        _FILES[key] = f
    return f


_LIVE_MASTERS: weakref.WeakSet[Any] = weakref.WeakSet()


def close_all_masters() -> None:
    """Free the FMU instances of every live master (a master stays usable: its next ``run``
    instantiates them again). Test sessions call it before pytest's plugins are torn down;
    the atexit hook calls it at exit."""
    for master in list(_LIVE_MASTERS):
        try:
            master.close()
        except Exception:
            pass


def release_fmus() -> None:
    """Free every FMU instance of this process, then delete every folder its FMU files were
    extracted into. Call it before a process ends (the atexit hook does, and so does
    ``exit_process``); a later run extracts the files again."""
    close_all_masters()
    for f in list(_FILES.values()):
        if f.owned:  # an extraction-cache entry stays for the next process
            shutil.rmtree(f.unzip_dir, ignore_errors=True)
    _FILES.clear()


def exit_process(code: int = 0) -> None:  # pragma: no cover - process exit
    """End a process that ran FMUs: free every instance, delete the extraction folders, flush,
    then ``os._exit(code)``.

    pythonfmu's shared library tears down its own threads and static objects when the process
    exits; now and then (2 exits in 12 measured here) that races with the interpreter's
    finalisation and aborts an otherwise complete process ("corrupted double-linked list",
    status 134). Ending through this skips that teardown and leaves nothing in TMPDIR.
    """
    try:
        release_fmus()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


@atexit.register
def _shutdown() -> None:  # pragma: no cover - process exit
    """Free every FMU instance while the interpreter is still whole, then the extracted files.

    Freeing pythonfmu instances from ``__del__`` during interpreter finalisation (or after
    pytest's faulthandler plugin was torn down) corrupted the heap now and then at exit.
    """
    release_fmus()


# --- one instance ----------------------------------------------------------------------------
def _vr_array(vrs: list[int]) -> Any:
    return (fmi2ValueReference * len(vrs))(*vrs)


class Instance:
    """One FMU instance with its preallocated exchange buffers (used by the algorithms)."""

    def __init__(self, master: Master, name: str, file: FmuFile) -> None:
        self.master = master
        self.name = name
        self.file = file
        self.slave = FMU2Slave(
            guid=file.model_description.guid,
            unzipDirectory=file.unzip_dir,
            modelIdentifier=file.identifier,
            instanceName=name,
        )
        fn = self.slave._functions  # raw ctypes functions (no per-call wrapper allocation)
        self._get_real = fn["fmi2GetReal"]
        self._set_real = fn["fmi2SetReal"]
        self._get_int = {"Boolean": fn["fmi2GetBoolean"], "Integer": fn["fmi2GetInteger"]}
        self._set_int = {"Boolean": fn["fmi2SetBoolean"], "Integer": fn["fmi2SetInteger"]}
        self._do_step = fn["fmi2DoStep"]
        self._get_state = fn["fmi2GetFMUstate"]
        self._set_state = fn["fmi2SetFMUstate"]
        self._free_state = fn["fmi2FreeFMUstate"]
        self.component: Any = None
        self.dirty = False  # True after a run: reset before the next
        #: the instance returned fmi2Fatal: it is never called again, not even to be freed
        self.fatal = False
        self.cs = file.model_description.coSimulation
        # filled by Master._wire: every output get call, and the split of them into those
        # holding a coupling signal (read after every step) and the rest (read when recorded)
        self.get_calls: list[tuple[Any, Any, int, Any]] = []
        self.get_calls_coupled: list[tuple[Any, Any, int, Any]] = []
        self.get_calls_recorded: list[tuple[Any, Any, int, Any]] = []
        self.set_calls: list[tuple[Any, Any, int, Any, np.ndarray, np.ndarray, np.ndarray]] = []

    # --- life cycle ------------------------------------------------------------------------
    def instantiate(self) -> None:
        self.slave.instantiate(callbacks=self.master._callbacks, loggingOn=True)
        self.component = self.slave.component
        self.dirty = False

    def free(self) -> None:
        if self.component is not None:
            if self.fatal:
                # FMI 2.0: after fmi2Fatal no function of the instance may be called, not even
                # fmi2FreeInstance (pythonfmu's crashed the process). Keep it until the end.
                _KEEP_ALIVE.append((self.slave, self.component, self.master._callbacks))
            else:
                try:
                    self.slave.fmi2FreeInstance(self.component)
                except Exception:  # pragma: no cover - nothing more to do at teardown
                    pass
            self.component = None
            self.fatal = False

    def reset(self) -> None:
        """Back to the instantiated state; a broken instance is freed and re-instantiated."""
        if self.component is None:
            self.instantiate()
            return
        if self.fatal:  # no call after fmi2Fatal, fmi2Reset included: a new instance
            self.free()
            self.instantiate()
        elif self.dirty:
            status = self.slave._functions["fmi2Reset"](self.component)
            if status > 1:
                self.free()
                self.instantiate()
        self.dirty = False

    def call(self, function: str, *args: Any, at_time: float | None = None) -> None:
        """Call an fmpy wrapper, turning any failure into an ``FmuError`` with the FMU's log."""
        try:
            getattr(self.slave, function)(*args)
        except Exception as error:
            status = getattr(error, "status", type(error).__name__)
            raise self.error(function, status, at_time) from error

    def error(self, function: str, status: int | str, at_time: float | None = None) -> FmuError:
        if status in (4, "fatal"):
            self.fatal = True
        return FmuError(self.name, function, status, self.master.drain_messages(self.name), at_time)

    # --- hot path --------------------------------------------------------------------------
    def set_inputs(self) -> None:
        for setter, vrs, n, ptr, src, buf, signals in self.set_calls:
            if src is not None:
                signals.take(src, out=buf)  # the method: np.take's Python wrapper costs 1.5 us
            status = setter(self.component, vrs, n, ptr)
            if status > 1:
                raise self.error("fmi2Set (inputs)", status)

    def get_outputs(self) -> None:
        """Read the outputs that feed other instances (the coupling signals); a get call
        without any (the Booleans nobody is connected to) waits for ``get_recorded``."""
        for getter, vrs, n, ptr in self.get_calls_coupled:
            status = getter(self.component, vrs, n, ptr)
            if status > 1:
                raise self.error("fmi2Get (outputs)", status)

    def get_recorded(self) -> None:
        """Read the outputs ``get_outputs`` leaves out: before a row is recorded."""
        for getter, vrs, n, ptr in self.get_calls_recorded:
            status = getter(self.component, vrs, n, ptr)
            if status > 1:
                raise self.error("fmi2Get (outputs)", status)

    def do_step(self, t: float, h: float, no_set_prior: bool = True) -> None:
        status = self._do_step(self.component, t, h, fmi2True if no_set_prior else fmi2False)
        if status > 1:
            raise self.error("fmi2DoStep", status, t)

    def get_state(self) -> Any:
        state = fmi2FMUstate()
        status = self._get_state(self.component, ctypes.byref(state))
        if status > 1:
            raise self.error("fmi2GetFMUstate", status)
        return state

    def set_state(self, state: Any) -> None:
        status = self._set_state(self.component, state)
        if status > 1:
            raise self.error("fmi2SetFMUstate", status)

    def free_state(self, state: Any) -> None:
        self._free_state(self.component, ctypes.byref(state))


def _input_call(
    setter: Any, pairs: list[tuple[int, int]], signals: np.ndarray, pointer_type: Any
) -> tuple[Any, ...]:
    """One batched set call for (value reference, source slot) pairs.

    The pairs are sorted by source slot; when the slots are then consecutive (the ship's 12
    pose/velocity outputs feeding the seabed), the call reads the signal buffer in place
    (no gather); otherwise ``np.take`` gathers into a preallocated buffer first.
    """
    pairs = sorted(pairs, key=lambda p: p[1])
    slots = np.array([slot for _, slot in pairs], dtype=np.intp)
    vrs = _vr_array([vr for vr, _ in pairs])
    n = len(pairs)
    if n and np.array_equal(slots, np.arange(slots[0], slots[0] + n)):
        view = signals[slots[0] : slots[0] + n]
        return (setter, vrs, n, view.ctypes.data_as(pointer_type), None, view, signals)
    buf = np.zeros(n, dtype=signals.dtype)
    return (setter, vrs, n, buf.ctypes.data_as(pointer_type), slots, buf, signals)


# --- the master ------------------------------------------------------------------------------
def _weak_logger(ref: weakref.ref) -> Callable[..., None]:
    """A logger callback that reaches its master without keeping it alive."""

    def logger(env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        master = ref()
        if master is not None:
            master._on_log(env, instance, status, category, message)

    return logger


class Master:
    """Couples FMU instances through a connection graph.

    ``fmus``: instance name -> FMU path (several instances may use one file).
    ``connections``: a ``ConnectionGraph`` over exactly these instances, or ``None`` for the
    default wiring of ``coupling.connections``; ``add``/``remove``: connections (strings
    ``"A.x -> B.y"``) applied to it. ``order``: explicit execution order (all instances), or
    ``start``: the instance the topological order starts from (default: the first).
    ``default_wiring=False`` starts from no connections at all (only ``add``).
    ``prevalidated``: FMU files whose modelDescription need not be schema-checked again (the
    FMUs of groundsim's own build cache); every other file is validated when it is loaded.

    The instances are created here and reused by every ``run`` (reset in between); call
    ``close`` (or use ``with``) to free them.
    """

    def __init__(
        self,
        fmus: Mapping[str, Path | str],
        connections: ConnectionGraph | None = None,
        *,
        add: Iterable[Connection | str] = (),
        remove: Iterable[Connection | str] = (),
        order: Iterable[str] | None = None,
        start: str | None = None,
        default_wiring: bool = True,
        prevalidated: Iterable[Path | str] = (),
    ) -> None:
        if not fmus:
            raise CouplingError("a co-simulation needs at least one FMU")
        self._messages: list[tuple[str, int, str]] = []
        self._logger_fn = fmi2CallbackLoggerTYPE(_weak_logger(weakref.ref(self)))
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger_fn
        from fmpy.fmi2 import calloc, free

        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = cb
        # pythonfmu may still call the logger after fmi2FreeInstance (its Python-side slave
        # is finalised later), so the callbacks must outlive this master: keep them for the
        # process (a few hundred bytes per master; sweeps reuse masters).
        _KEEP_ALIVE.append((cb, self._logger_fn))

        trusted = {Path(p).resolve() for p in prevalidated}
        self.files = {
            name: load_fmu_file(path, validate=Path(path).resolve() not in trusted)
            for name, path in fmus.items()
        }
        ports = {name: f.ports(name) for name, f in self.files.items()}
        if connections is None:
            graph = ConnectionGraph.default(ports) if default_wiring else ConnectionGraph(ports)
        else:
            graph = connections
            if set(graph.instances) != set(ports):
                raise CouplingError(
                    f"connection graph instances {graph.instances} differ from the FMUs "
                    f"{list(ports)}"
                )
        for c in remove:
            graph.remove(c)
        for c in add:
            graph.add(c)
        graph.validate()
        self.graph = graph
        if order is not None:
            order = list(order)
            if sorted(order) != sorted(ports):
                raise CouplingError(
                    f"execution order {order} must list every instance exactly once: "
                    f"{', '.join(ports)}"
                )
            self.order_names = order
        else:
            self.order_names = graph.order(start)
        self.instances: dict[str, Instance] = {
            name: Instance(self, name, f) for name, f in self.files.items()
        }
        self.order = [self.instances[n] for n in self.order_names]
        self._wire()
        for inst in self.instances.values():
            inst.instantiate()
        _LIVE_MASTERS.add(self)

    # --- logging ---------------------------------------------------------------------------
    def _on_log(
        self, env: Any, instance: bytes, status: int, category: bytes, message: bytes
    ) -> None:
        name = instance.decode("utf-8", "replace") if instance else "?"
        text = message.decode("utf-8", "replace") if message else ""
        self._messages.append((name, int(status), text))
        # quiet by default: the messages travel with the result and any error
        log.debug("%s [%s]: %s", name, _STATUS[status] if 0 <= status < 6 else status, text)

    def drain_messages(self, instance: str | None = None) -> list[str]:
        """Warning-or-worse messages logged in this run (by ``instance`` if given)."""
        return [m for n, s, m in self._messages if s >= 1 and (instance is None or n == instance)]

    def messages(self) -> list[str]:
        return [f"{n}: {m}" for n, s, m in self._messages if s >= 1]

    # --- buffers -----------------------------------------------------------------------------
    def _wire(self) -> None:
        """Lay out the signal buffers and precompute every exchange call."""
        real_cols: list[tuple[str, Any]] = []  # (column, variable)
        int_cols: list[tuple[str, Any]] = []
        self._real_slot: dict[tuple[str, str], int] = {}
        self._int_slot: dict[tuple[str, str], int] = {}
        per_inst_real: dict[str, list[Any]] = {}
        per_inst_int: dict[str, dict[str, list[Any]]] = {}
        for name, f in self.files.items():
            outs = [v for v in f.model_description.modelVariables if v.causality == "output"]
            per_inst_real[name] = [v for v in outs if v.type == "Real"]
            per_inst_int[name] = {t: [v for v in outs if v.type == t] for t in _INT_TYPES}
            for v in per_inst_real[name]:
                self._real_slot[(name, v.name)] = len(real_cols)
                real_cols.append((f"{name}.{v.name}", v))
            for t in _INT_TYPES:
                for v in per_inst_int[name][t]:
                    self._int_slot[(name, v.name)] = len(int_cols)
                    int_cols.append((f"{name}.{v.name}", v))
        self.n_real_outputs = len(real_cols)
        self.n_int_outputs = len(int_cols)
        # table-driven inputs get extra slots after the outputs (see run(tables=...))
        self.real_signals = np.zeros(self.n_real_outputs + self._count_table_slots())
        self.int_signals = np.zeros(max(self.n_int_outputs, 1), dtype=np.int32)
        self.real_columns = [c for c, _ in real_cols]
        self.int_columns = [c for c, _ in int_cols]
        self.units = {
            c: (v.unit or (v.declaredType.unit if v.declaredType else None) or "1")
            for c, v in real_cols
        }
        self.units.update({c: "1" for c, _ in int_cols})

        dbl_p = ctypes.POINTER(fmi2Real)
        int_p = ctypes.POINTER(fmi2Integer)
        #: (instance, its get call, "real" | "int", first slot, slot count)
        spans: list[tuple[Instance, tuple[Any, Any, int, Any], str, int, int]] = []
        for name, inst in self.instances.items():
            inst.get_calls = []
            reals = per_inst_real[name]
            if reals:
                lo = self._real_slot[(name, reals[0].name)]
                view = self.real_signals[lo : lo + len(reals)]
                inst.get_calls.append(
                    (
                        inst._get_real,
                        _vr_array([v.valueReference for v in reals]),
                        len(reals),
                        view.ctypes.data_as(dbl_p),
                    )
                )
                spans.append((inst, inst.get_calls[-1], "real", lo, len(reals)))
            for t in _INT_TYPES:
                ints = per_inst_int[name][t]
                if ints:
                    lo = self._int_slot[(name, ints[0].name)]
                    view = self.int_signals[lo : lo + len(ints)]
                    inst.get_calls.append(
                        (
                            inst._get_int[t],
                            _vr_array([v.valueReference for v in ints]),
                            len(ints),
                            view.ctypes.data_as(int_p),
                        )
                    )
                    spans.append((inst, inst.get_calls[-1], "int", lo, len(ints)))
        self._coupling_real = np.array(
            sorted(
                {
                    self._real_slot[(c.source_instance, c.source_name)]
                    for c in self.graph.connections
                    if (c.source_instance, c.source_name) in self._real_slot
                }
            ),
            dtype=np.intp,
        )
        self._coupling_int = np.array(
            sorted(
                {
                    self._int_slot[(c.source_instance, c.source_name)]
                    for c in self.graph.connections
                    if (c.source_instance, c.source_name) in self._int_slot
                }
            ),
            dtype=np.intp,
        )
        coupled = {
            "real": set(self._coupling_real.tolist()),
            "int": set(self._coupling_int.tolist()),
        }
        for inst in self.instances.values():
            inst.get_calls_coupled, inst.get_calls_recorded = [], []
        for inst, call, kind, lo, n in spans:
            feeds = any(slot in coupled[kind] for slot in range(lo, lo + n))
            (inst.get_calls_coupled if feeds else inst.get_calls_recorded).append(call)
        self._recorded_only = [i for i in self.instances.values() if i.get_calls_recorded]
        self._table_targets: dict[tuple[str, str], int] = {}
        self._build_set_calls({})

    def _count_table_slots(self) -> int:
        # every Real input may be table driven; reserve one slot per Real input
        return sum(
            1
            for f in self.files.values()
            for v in f.model_description.modelVariables
            if v.causality == "input" and v.type == "Real"
        )

    def _build_set_calls(self, tables: Mapping[tuple[str, str], Any]) -> None:
        """(Re)build each instance's input gathers; ``tables`` are table-driven inputs."""
        dbl_p = ctypes.POINTER(fmi2Real)
        int_p = ctypes.POINTER(fmi2Integer)
        self._table_targets = {}
        next_slot = self.n_real_outputs
        for name, inst in self.instances.items():
            feeds = self.graph.inputs_of(name)
            reals: list[tuple[int, int]] = []  # (vr, source slot)
            ints: dict[str, list[tuple[int, int]]] = {t: [] for t in _INT_TYPES}
            variables = self.files[name].variables()
            for c in feeds:
                v = variables[c.target_name]
                key = (c.source_instance, c.source_name)
                if v.type == "Real":
                    reals.append((v.valueReference, self._real_slot[key]))
                elif v.type in _INT_TYPES:
                    ints[v.type].append((v.valueReference, self._int_slot[key]))
            for iname, vname in tables:
                if iname != name:
                    continue
                v = variables[vname]
                self._table_targets[(iname, vname)] = next_slot
                reals.append((v.valueReference, next_slot))
                next_slot += 1
            inst.set_calls = []
            if reals:
                inst.set_calls.append(_input_call(inst._set_real, reals, self.real_signals, dbl_p))
            for t in _INT_TYPES:
                if ints[t]:
                    inst.set_calls.append(
                        _input_call(inst._set_int[t], ints[t], self.int_signals, int_p)
                    )

    def coupling_values(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of every connected output (Real, and Boolean/Integer) for convergence tests."""
        return self.real_signals[self._coupling_real], self.int_signals[self._coupling_int]

    # --- set-up of one run -------------------------------------------------------------------
    def _set_values(self, inst: Instance, values: Mapping[str, Any], what: str) -> None:
        variables = inst.file.variables()
        groups: dict[str, tuple[list[int], list[Any]]] = {}
        for vname, value in values.items():
            v = variables.get(vname)
            allowed = ("parameter",) if what == "parameter" else ("input", "parameter")
            if v is None or v.causality not in allowed:
                names = sorted(n for n, x in variables.items() if x.causality in allowed)
                raise CouplingError(
                    f"{inst.name} has no {what} {vname!r}; {what}s: {', '.join(names)}"
                )
            if v.type == "Real":
                value = float(value)
            elif v.type == "Integer":
                value = int(value)
            elif v.type == "Boolean":
                value = bool(value)
            else:
                value = str(value)
            vrs, vals = groups.setdefault(v.type, ([], []))
            vrs.append(v.valueReference)
            vals.append(value)
        for vtype, (vrs, vals) in groups.items():
            inst.call("set" + vtype, vrs, vals)

    def _initial_signals(self, start_values: Mapping[str, Mapping[str, Any]]) -> None:
        """Fill output slots with the start values of the inputs they feed (initial guess)."""
        self.real_signals[:] = 0.0
        self.int_signals[:] = 0
        for c in self.graph.connections:
            v = self.files[c.target_instance].variables()[c.target_name]
            given = start_values.get(c.target_instance, {})
            start = given.get(c.target_name, v.start)
            if start is None:
                continue
            key = (c.source_instance, c.source_name)
            if v.type == "Real":
                self.real_signals[self._real_slot[key]] = float(start)
            elif v.type in _INT_TYPES:
                s = start
                if isinstance(s, str):
                    s = s.strip().lower() in ("true", "1")
                self.int_signals[self._int_slot[key]] = int(s)

    # --- run -----------------------------------------------------------------------------------
    def run(
        self,
        end_time: float,
        macro_step: float,
        *,
        algorithm: str | CouplingAlgorithm = "gauss-seidel",
        parameters: Mapping[str, Mapping[str, Any]] | None = None,
        start_values: Mapping[str, Mapping[str, Any]] | None = None,
        tables: Mapping[str, tuple[Any, Any]] | None = None,
        output_interval: float | None = None,
        start_time: float = 0.0,
        progress: Callable[[float, float], None] | None = None,
        algorithm_options: Mapping[str, Any] | None = None,
    ) -> RunResult:
        """Run ``[start_time, end_time]`` at ``macro_step``; returns a ``RunResult``.

        ``parameters`` / ``start_values``: instance -> {variable: value} (start values of
        inputs; unconnected inputs keep them). ``tables``: ``"Instance.input"`` -> (times,
        values), a piecewise-linear input evaluated at the start of each macro step.
        ``output_interval`` must be a whole multiple of ``macro_step`` (default: every step).
        ``progress(t, end_time)`` is called about 200 times per run.
        FMU failures do not raise: the result is "incomplete" with the error and the rows up to
        the failure. Set-up errors (unknown variables, bad step sizes) raise ``ValueError``.
        """
        h = float(macro_step)
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f"macro_step = {macro_step!r} s is invalid: allowed (0, inf) s")
        span = float(end_time) - float(start_time)
        if not span > 0.0:
            raise ValueError(
                f"end_time = {end_time!r} s must be after start_time = {start_time!r} s"
            )
        n_steps = whole_steps(span, h)
        if n_steps is None:
            raise ValueError(
                f"end_time - start_time = {span:g} s is not a whole number of macro steps of {h:g} s"
            )
        every = 1
        if output_interval is not None:
            every = steps_per_output(float(output_interval), h)
            if every is None:
                raise ValueError(
                    f"output_interval = {output_interval!r} s is not a whole multiple of the "
                    f"macro step {h:g} s"
                )
        algo = (
            make_algorithm(algorithm, **dict(algorithm_options or {}))
            if isinstance(algorithm, str)
            else algorithm
        )
        needs_state = getattr(algo, "needs_fmu_state", False)
        if needs_state:
            lacking = [i.name for i in self.order if not i.cs.canGetAndSetFMUstate]
            if lacking:
                raise ValueError(
                    f"algorithm {algo.name} needs FMU state, which {', '.join(lacking)} cannot save"
                )
        parameters = parameters or {}
        start_values = start_values or {}
        for inst_name in (*parameters, *start_values):
            if inst_name not in self.instances:
                raise CouplingError(
                    f"unknown instance {inst_name!r}; instances: {', '.join(self.instances)}"
                )
        table_data = self._prepare_tables(tables or {})
        self._build_set_calls(table_data)
        table_slots = [(self._table_targets[k], t, v) for k, (t, v) in table_data.items()]

        n_rows = n_steps // every + 1
        rec_real = np.empty((n_rows, self.n_real_outputs))
        rec_int = np.empty((n_rows, self.n_int_outputs), dtype=np.int32)
        rec_tab = np.empty((n_rows, len(table_slots)))
        rows = 0
        self._messages.clear()
        status, error = COMPLETE, None
        t0 = start_time
        wall = _time.perf_counter()
        n = 0
        try:
            self._initialise(parameters, start_values, start_time, end_time, table_slots)
            algo.setup(self)
            rec_real[0] = self.real_signals[: self.n_real_outputs]
            rec_int[0] = self.int_signals[: self.n_int_outputs]
            for j, (slot, _, _) in enumerate(table_slots):
                rec_tab[0, j] = self.real_signals[slot]
            rows = 1
            report = max(1, n_steps // 200)
            real_signals = self.real_signals
            int_signals = self.int_signals
            n_ro, n_io = self.n_real_outputs, self.n_int_outputs
            step = algo.step
            stops = stop.REQUESTS
            recorded_only = self._recorded_only
            for n in range(n_steps):
                if stops:
                    raise KeyboardInterrupt
                t = t0 + n * h
                for slot, tt, vv in table_slots:
                    real_signals[slot] = np.interp(t, tt, vv)
                step(self, t, h)
                if (n + 1) % every == 0:
                    for inst in recorded_only:  # outputs no instance reads: only when recorded
                        inst.get_recorded()
                    rec_real[rows] = real_signals[:n_ro]
                    rec_int[rows] = int_signals[:n_io]
                    for j, (_, tt, vv) in enumerate(table_slots):
                        rec_tab[rows, j] = np.interp(t0 + (n + 1) * h, tt, vv)
                    rows += 1
                if progress is not None and (n + 1) % report == 0:
                    progress(t0 + (n + 1) * h, end_time)
            for inst in self.order:
                inst.call("terminate")
        except FmuError as e:
            status, error = INCOMPLETE, str(e)
        except KeyboardInterrupt:
            status, error = INTERRUPTED, f"interrupted by {stop.reason()} at t = {t0 + n * h:g} s"
        except (CouplingError, ValueError) as e:
            # set-up errors before the first step are the caller's; after it, record them
            if rows == 0:
                self._mark_dirty()
                raise
            status, error = INCOMPLETE, str(e)
        except Exception as e:  # anything else mid-run (ctypes, OS): keep what was computed
            if rows == 0:
                self._mark_dirty()
                raise
            status, error = (
                INCOMPLETE,
                f"master failed at t = {t0 + n * h:g} s: {type(e).__name__}: {e}",
            )
        finally:
            self._mark_dirty()
        wall = _time.perf_counter() - wall
        times = t0 + np.arange(rows) * (every * h)
        columns: dict[str, np.ndarray] = {}
        for j, c in enumerate(self.real_columns):
            columns[c] = rec_real[:rows, j]
        for j, c in enumerate(self.int_columns):
            columns[c] = rec_int[:rows, j].astype(float)
        units = dict(self.units)
        for j, (key, _) in enumerate(table_data.items()):
            col = f"{key[0]}.{key[1]}"
            columns[col] = rec_tab[:rows, j]
            v = self.files[key[0]].variables()[key[1]]
            units[col] = v.unit or (v.declaredType.unit if v.declaredType else None) or "1"
        stats = {"macro_steps": n_steps if status == COMPLETE else n, **algo.stats()}
        stats["order"] = list(self.order_names)
        return RunResult(
            timeseries=TimeSeries(times, columns, units),
            status=status,
            error=error,
            wall_time=wall,
            algorithm=algo.name,
            macro_step=h,
            end_time=float(end_time),
            stats=stats,
            messages=self.messages(),
        )

    def _prepare_tables(
        self, tables: Mapping[str, tuple[Any, Any]]
    ) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray]]:
        out = {}
        for target, (tt, vv) in tables.items():
            c = Connection.parse(f"table.value -> {target}")
            port = self.graph.port(c.target_instance, c.target_name)
            if port.causality != "input" or port.type != "Real":
                raise CouplingError(f"table target {target} must be a Real input")
            fed = [
                x for x in self.graph.inputs_of(c.target_instance) if x.target_name == c.target_name
            ]
            if fed:
                raise CouplingError(f"table target {target} is already fed by {fed[0].source}")
            tt = np.asarray(tt, dtype=float)
            vv = np.asarray(vv, dtype=float)
            if tt.ndim != 1 or tt.shape != vv.shape or len(tt) < 1 or np.any(np.diff(tt) <= 0):
                raise ValueError(
                    f"table for {target}: times must increase strictly, one value each"
                )
            out[(c.target_instance, c.target_name)] = (tt, vv)
        return out

    def _initialise(
        self,
        parameters: Mapping[str, Mapping[str, Any]],
        start_values: Mapping[str, Mapping[str, Any]],
        start_time: float,
        end_time: float,
        table_slots: list[tuple[int, np.ndarray, np.ndarray]],
    ) -> None:
        for inst in self.order:
            inst.reset()
        self._initial_signals(start_values)
        for slot, tt, vv in table_slots:
            self.real_signals[slot] = np.interp(start_time, tt, vv)
        for inst in self.order:
            inst.dirty = True
            self._set_values(inst, parameters.get(inst.name, {}), "parameter")
            self._set_values(inst, start_values.get(inst.name, {}), "start value")
            inst.call("setupExperiment", None, start_time, end_time)
            inst.call("enterInitializationMode")
        # initial Gauss-Seidel sweep: each instance sees its upstream's initial outputs
        for inst in self.order:
            inst.set_inputs()
            inst.call("exitInitializationMode", at_time=start_time)
            inst.get_outputs()
            inst.get_recorded()

    def _mark_dirty(self) -> None:
        for inst in self.instances.values():
            inst.dirty = True

    # --- teardown ----------------------------------------------------------------------------
    def close(self) -> None:
        for inst in self.instances.values():
            inst.free()

    def __enter__(self) -> Master:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        if sys.is_finalizing():
            return  # _shutdown already freed the instances; never call FMUs this late
        try:
            self.close()
        except Exception:
            pass


__all__ = [
    "FmuError",
    "FmuFile",
    "FmuLoadError",
    "Instance",
    "Master",
    "close_all_masters",
    "load_fmu_file",
]
