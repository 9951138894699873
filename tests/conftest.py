"""Shared fixtures: FMUs built once per test session from the current sources."""

from __future__ import annotations

from pathlib import Path

import pytest

from orchestrator.fmu_build import build_fmu


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def build_model_fmu(fmu_dir: Path):
    """``build_model_fmu("ship_dynamics")`` -> path of that FMU, built once per session."""
    built: dict[str, Path] = {}

    def build(model: str) -> Path:
        if model not in built:
            built[model] = build_fmu(model, fmu_dir / model)
        return built[model]

    return build
