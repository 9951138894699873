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


@pytest.fixture(scope="session", autouse=True)
def _free_fmu_instances_at_session_end():
    """Free every live master's FMU instances when the session ends, before pytest tears
    down its plugins: freeing pythonfmu instances from the atexit hook after pytest's
    faulthandler plugin was torn down aborted the process ('corrupted double-linked list')
    in about half of the runs of some test combinations."""
    yield
    from orchestrator.master import close_all_masters
    from orchestrator.run import close_masters

    close_masters()
    close_all_masters()
