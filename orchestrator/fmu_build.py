"""Build every FMU under ``fmus/`` from source (``build_fmus.py`` and ``groundsim build-fmus``).

An FMU is any folder ``fmus/<model>/`` holding a slave script ``<model>_fmu.py``. Its FMU ships
the slave script, ``fmus/common`` and ``fmus/<model>`` (Python sources and data files, never
tests or caches) under ``resources/fmus/``, so the physics it imports is the physics the
orchestrator's direct mode imports, and two FMUs in one process share the ``fmus`` namespace.

``ensure_fmus`` keeps built FMUs in a cache keyed by a hash of all shipped sources, so a run
rebuilds only after a source change.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

#: the ``fmus`` source folder (works for editable and regular installs)
#: (beside this package: both are top-level packages of the distribution, in a checkout and in
#: site-packages). Not taken from ``fmus.common.__file__``: in a process that has loaded one
#: of our FMUs first, pythonfmu puts the FMU's resources at the front of sys.path, and the
#: ``fmus`` namespace may then resolve to that FMU's partial copy.
FMUS_DIR = Path(__file__).resolve().parents[1] / "fmus"
_SKIP_DIRS = {"__pycache__", "tests", ".pytest_cache"}
_SKIP_SUFFIXES = {".pyc", ".pyo"}


def fmu_sources() -> dict[str, Path]:
    """Model folder name -> slave script, for every buildable FMU under ``fmus/``."""
    found = {}
    for folder in sorted(FMUS_DIR.iterdir()):
        script = folder / f"{folder.name}_fmu.py"
        if folder.is_dir() and script.is_file():
            found[folder.name] = script
    return found


def _shipped_files(model: str) -> list[Path]:
    files = []
    for package in (FMUS_DIR / "common", FMUS_DIR / model):
        for path in sorted(package.rglob("*")):
            rel = path.relative_to(FMUS_DIR)
            if path.is_file() and not (set(rel.parts) & _SKIP_DIRS):
                if path.suffix not in _SKIP_SUFFIXES:
                    files.append(path)
    return files


def source_hash(models: list[str] | None = None) -> str:
    """Hash of every file shipped by the given models (all by default) and the builder."""
    digest = hashlib.sha256()
    import pythonfmu

    digest.update(pythonfmu.__version__.encode())
    digest.update(Path(__file__).read_bytes())
    for model in models or sorted(fmu_sources()):
        for path in _shipped_files(model):
            digest.update(str(path.relative_to(FMUS_DIR)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def build_fmu(model: str, out_dir: Path) -> Path:
    """Build the FMU of ``fmus/<model>`` into ``out_dir``; returns the .fmu path."""
    from pythonfmu import FmuBuilder

    scripts = fmu_sources()
    if model not in scripts:
        raise KeyError(f"no FMU source fmus/{model}/{model}_fmu.py; known: {', '.join(scripts)}")
    script = scripts[model]
    out_dir.mkdir(parents=True, exist_ok=True)
    root = str(FMUS_DIR.parent)
    if root not in sys.path:
        sys.path.insert(0, root)
    with tempfile.TemporaryDirectory(prefix="groundsim_fmu_") as tmp:
        stage = Path(tmp) / "fmus"
        for path in _shipped_files(model):
            if path == script:
                continue  # the builder places the slave script at the resources root
            target = stage / path.relative_to(FMUS_DIR)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target)
        return Path(FmuBuilder.build_FMU(script, dest=out_dir, project_files=[stage]))


def build_all(out_dir: Path | str) -> list[Path]:
    """Build every FMU into ``out_dir``; returns their paths."""
    out = Path(out_dir)
    return [build_fmu(model, out) for model in fmu_sources()]


def fmu_is_complete(path: Path) -> bool:
    """Whether ``path`` holds a modelDescription, the slave module and a binary for this
    platform (what a host needs to load it)."""
    import zipfile

    from fmpy import platform, sharedLibraryExtension

    try:
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
    except (OSError, zipfile.BadZipFile):
        return False
    binary = f"binaries/{platform}/{path.stem}{sharedLibraryExtension}"
    return {"modelDescription.xml", "resources/slavemodule.txt", binary} <= names


def default_cache_dir() -> Path:
    base = os.environ.get("GROUNDSIM_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "groundsim"
    )
    return Path(base)


def ensure_fmus(cache_dir: Path | str | None = None) -> dict[str, Path]:
    """Model name (modelIdentifier) -> FMU path, building into the cache when sources changed.

    The build goes to a temporary folder first and is renamed into place, so a concurrent or
    interrupted build never leaves a half-written FMU in the cache.
    """
    cache = Path(cache_dir) if cache_dir else default_cache_dir()
    target = cache / f"fmus-{source_hash()}"
    cached = list(target.glob("*.fmu"))
    if target.is_dir() and not (cached and all(fmu_is_complete(p) for p in cached)):
        shutil.rmtree(target, ignore_errors=True)  # a broken entry (e.g. an older builder's)
    if not target.is_dir():
        cache.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix="building-", dir=cache))
        try:
            built = build_all(tmp)
            if not built:
                raise RuntimeError(f"no FMU sources found under {FMUS_DIR}")
            broken = [p.name for p in built if not fmu_is_complete(p)]
            if broken:
                raise RuntimeError(
                    f"FMU build produced incomplete FMUs (no binary for this platform or no "
                    f"modelDescription): {', '.join(broken)}"
                )
            try:
                tmp.rename(target)
            except OSError:  # another process finished first
                shutil.rmtree(tmp, ignore_errors=True)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    return {p.stem: p for p in sorted(target.glob("*.fmu"))}
