"""The soft bed's panel tables kept on disk (``fmus.seabed.model.soil_panels``).

- the tables read back from the cache are the tables built from the mesh, bit for bit, and a
  model on them gives the outputs (and damping) of a model built on the mesh itself;
- they are read-only mappings of the files, shared by the models of one process;
- a damaged entry is built again; a hull read from a file is never cached on disk;
- the key changes with every hull parameter and with the strip length.
"""

from __future__ import annotations

import numpy as np
import pytest
from groundsim.fmus.common.hull import build_hull_mesh
from groundsim.fmus.common.variables import check_parameters
from groundsim.fmus.seabed import model as seabed_model
from groundsim.fmus.seabed.model import SeabedModel, soil_cache_key, soil_panels
from groundsim.fmus.seabed.parameters import VARIABLES
from groundsim.fmus.seabed.soft_soil import SoilPanels

SOFT = {
    "seabed_type": "soft",
    "mesh_resolution": 1.0,
    "seabed_toe_north": 80.0,
    "seabed_toe_depth": 11.5,
    "seabed_break_depth": 2.0,
}


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GROUNDSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(seabed_model, "SOIL_DISK_CACHE_MIN_PANELS", 0)
    seabed_model._SOIL_CACHE.clear()
    yield tmp_path / "soil_panels"
    seabed_model._SOIL_CACHE.clear()


def checked(**extra) -> dict:
    return check_parameters(VARIABLES, {**SOFT, **extra}, allow_unknown=False)


def test_cached_tables_are_the_built_tables(cache):
    p = checked()
    built = SoilPanels.from_mesh(build_hull_mesh(p), p)
    first = soil_panels(p)
    assert [e.name for e in cache.iterdir()] == [soil_cache_key(p)]
    seabed_model._SOIL_CACHE.clear()
    loaded = soil_panels(p)  # from the files
    for panels in (first, loaded):
        assert panels.strip_length == built.strip_length
        for name in SoilPanels.ARRAYS + SoilPanels.BLOCKS:
            a, b = getattr(panels, name), getattr(built, name)
            assert a.dtype == b.dtype and a.shape == b.shape
            assert a.tobytes() == b.tobytes(), name
            assert not a.flags.writeable
    assert soil_panels(p) is loaded  # one copy per process


def test_model_on_cached_tables_equals_model_on_mesh(cache):
    p = checked()
    on_mesh = SeabedModel(SOFT, mesh=build_hull_mesh(p))
    SeabedModel(SOFT)  # writes the cache
    seabed_model._SOIL_CACHE.clear()
    on_cache = SeabedModel(SOFT)
    assert on_cache.mesh is None
    for k in range(1, 40):
        t = 0.05 * k
        eta = np.array([2.0 * t - 0.1 * t * t, 0.0, -0.01 * t, 0.0, -0.001 * t, 0.0])
        nu = np.array([2.0 * (1.0 - 0.1 * t), 0.0, -0.01, 0.0, -0.001, 0.0])
        a, b = on_mesh.commit(eta, nu, 0.05), on_cache.commit(eta, nu, 0.05)
        assert a.soil_force.tobytes() == b.soil_force.tobytes()
        assert a.soil_moment.tobytes() == b.soil_moment.tobytes()
        assert on_mesh.damping.tobytes() == on_cache.damping.tobytes()
    assert a.in_contact
    assert on_mesh.get_state() == on_cache.get_state()


def test_damaged_entry_is_built_again(cache):
    p = checked()
    soil_panels(p)
    folder = cache / soil_cache_key(p)
    (folder / "normals.npy").write_bytes(b"not a table")
    seabed_model._SOIL_CACHE.clear()
    panels = soil_panels(p)
    built = SoilPanels.from_mesh(build_hull_mesh(p), p)
    assert panels.normals.tobytes() == built.normals.tobytes()
    assert np.load(folder / "normals.npy").tobytes() == built.normals.tobytes()


def test_hull_from_a_file_is_not_cached_on_disk(cache, tmp_path):
    assert soil_cache_key(checked(hull_mesh_file=str(tmp_path / "hull.stl"))) is None


@pytest.mark.parametrize(
    "change",
    [
        {"mesh_resolution": 1.1},
        {"breadth": 6.0},
        {"bow_shape": "bulbous"},
        {"depth": 4.0},
        {"soil_strip_length": 0.5},
    ],
)
def test_key_changes_with_the_hull_and_the_strips(change):
    assert soil_cache_key(checked(**change)) != soil_cache_key(checked())
