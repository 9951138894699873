"""One cache root for every cache: the built FMUs, the extracted FMU files, the BEM database
and the soft bed's panel tables all live under ``fmus.common.cache.cache_root``."""

from __future__ import annotations

from pathlib import Path

from groundsim.fmus.common.cache import cache_root
from groundsim.fmus.seabed.model import soil_cache_dir
from groundsim.fmus.ship_dynamics.bem import default_cache_dir as bem_cache_dir
from groundsim.orchestrator.fmu_build import default_cache_dir as fmu_cache_dir


def test_groundsim_cache_wins_and_every_cache_lies_under_it(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("GROUNDSIM_CACHE", str(tmp_path / "gc"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_root() == tmp_path / "gc"
    assert fmu_cache_dir() == tmp_path / "gc"
    assert bem_cache_dir() == tmp_path / "gc" / "hydrodynamics"
    assert soil_cache_dir() == tmp_path / "gc" / "soil_panels"


def test_empty_settings_count_as_unset(monkeypatch) -> None:
    monkeypatch.setenv("GROUNDSIM_CACHE", "")
    monkeypatch.setenv("XDG_CACHE_HOME", "")
    # an empty XDG_CACHE_HOME once gave a relative "groundsim" folder for the FMU build cache
    assert cache_root() == Path.home() / ".cache" / "groundsim"
    assert fmu_cache_dir().is_absolute()
