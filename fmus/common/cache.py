"""Where groundsim keeps what it computes once and reuses: one rule for every cache.

``$GROUNDSIM_CACHE`` if it is set and not empty, else ``$XDG_CACHE_HOME/groundsim`` (an empty
``XDG_CACHE_HOME`` counts as unset), else ``~/.cache/groundsim``. Each cache is a folder under
it (``fmus-<hash>``, ``extracted``, ``hydrodynamics``, ``soil_panels``, ...). FMI-free: the
physics (the Seabed's soil tables, the ship's BEM database) and the orchestrator (built FMUs,
extracted FMU files) share it.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path:
    """The folder every groundsim cache lives under (see the module docstring)."""
    root = os.environ.get("GROUNDSIM_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "groundsim"
