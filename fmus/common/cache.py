"""Where groundsim keeps what it computes once and reuses: one rule for every cache.

``$GROUNDSIM_CACHE`` if it is set and not empty, else ``$XDG_CACHE_HOME/groundsim`` (an empty
``XDG_CACHE_HOME`` counts as unset), else ``~/.cache/groundsim``. Each cache is a folder under
it (``fmus-<hash>``, ``extracted``, ``hydrodynamics``, ``hull_meshes``, ``soil_panels``).
FMI-free: the physics (generated hulls, the Seabed's soil tables, the ship's BEM database) and
the orchestrator (built FMUs, extracted FMU files) share it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any


def cache_root() -> Path:
    """The folder every groundsim cache lives under (see the module docstring)."""
    root = os.environ.get("GROUNDSIM_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "groundsim"


def save_arrays(folder: Path, arrays: Mapping[str, Any]) -> None:
    """Write ``arrays`` (name -> numpy array) as ``<name>.npy`` files into the new folder
    ``folder``, atomically: into a temporary folder beside it, then renamed, so another
    process sees the whole entry or none (an entry another process wrote first is kept)."""
    import numpy as np

    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=folder.name + ".", suffix=".tmp"))
    try:
        for name, array in arrays.items():
            np.save(tmp / f"{name}.npy", array, allow_pickle=False)
        try:
            os.rename(tmp, folder)
        except OSError:  # written meanwhile by another process
            pass
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def load_arrays(folder: Path, names: Iterable[str], mapped: bool = False) -> dict[str, Any]:
    """The arrays ``save_arrays`` wrote into ``folder``: read whole, or with ``mapped`` as
    read-only mappings of the files (plain arrays on the mapping). Raises OSError or
    ValueError for a missing or damaged file."""
    import numpy as np

    arrays = {}
    for name in names:
        array = np.load(
            folder / f"{name}.npy", mmap_mode="r" if mapped else None, allow_pickle=False
        )
        arrays[name] = np.asarray(array)
    return arrays


def prune_entries(parent: Path, keep: int, newest: Path | None = None) -> None:
    """Delete all but the ``keep`` newest entry folders of one cache (``parent``), never
    ``newest`` (the entry just written, whatever the clock's resolution says); the temporary
    folders of writes in progress are left alone."""
    try:
        entries = sorted(
            (
                e
                for e in parent.iterdir()
                if e.is_dir() and not e.name.endswith(".tmp") and e != newest
            ),
            key=lambda e: e.stat().st_mtime,
        )
    except OSError:
        return
    room = keep - (newest is not None)
    for old in entries[:-room] if room > 0 else entries:
        shutil.rmtree(old, ignore_errors=True)
