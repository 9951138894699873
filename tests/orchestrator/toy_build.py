"""Build the test-only toy FMUs (tests/orchestrator/toy_models/<model>/) into a folder.

Each FMU ships ``fmus/common`` from the repository plus its own toy package, exactly as
``orchestrator.fmu_build`` ships a real model; the toy sources never live under ``fmus/``.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from orchestrator.fmu_build import FMUS_DIR

TOY_DIR = Path(__file__).resolve().parent / "toy_models"


def build_toy_fmu(model: str, out_dir: Path) -> Path:
    from pythonfmu import FmuBuilder

    script = TOY_DIR / model / f"{model}_fmu.py"
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="groundsim_toy_") as tmp:
        stage = Path(tmp) / "fmus"
        shutil.copytree(
            FMUS_DIR / "common", stage / "common", ignore=shutil.ignore_patterns("__pycache__")
        )
        return Path(FmuBuilder.build_FMU(script, dest=out_dir, project_files=[stage]))
