"""The generated hull kept on disk (``fmus.common.hull``, ``<cache root>/hull_meshes``) against
the hull generated in the same process: the same mesh bit for bit, a damaged entry generated
again, a hull read from a file never cached."""

from __future__ import annotations

import numpy as np
import pytest
from groundsim.fmus.common import hull
from groundsim.fmus.common.variables import check_parameters
from groundsim.fmus.seabed.parameters import VARIABLES

MESH_ARRAYS = ("vertices", "triangles", "centroids", "normals", "areas", "bounds")


def _parameters(**values):
    return check_parameters(VARIABLES, values, allow_unknown=False)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GROUNDSIM_CACHE", str(tmp_path))
    return tmp_path / "hull_meshes"


def _same_mesh(a, b) -> None:
    for name in MESH_ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name
    assert a.volume == b.volume and a.name == b.name


def test_cached_hull_equals_generated_hull_bit_for_bit(cache, monkeypatch):
    p = _parameters(mesh_resolution=2.0)
    generated = hull.build_hull_mesh(p)
    assert [e.name for e in cache.iterdir()] == [hull.hull_cache_key(p)]

    def no_generation(**_):
        raise AssertionError("the hull was generated again instead of read from the cache")

    monkeypatch.setattr(hull, "generate_hull", no_generation)
    _same_mesh(hull.build_hull_mesh(p), generated)


def test_damaged_entry_is_generated_again(cache):
    p = _parameters(mesh_resolution=2.0)
    generated = hull.build_hull_mesh(p)
    entry = cache / hull.hull_cache_key(p)
    vertices = np.load(entry / "vertices.npy")
    vertices[0, 0] += 1.0  # a changed value: the entry's content digest no longer matches
    np.save(entry / "vertices.npy", vertices)
    _same_mesh(hull.build_hull_mesh(p), generated)
    (entry / "triangles.npy").write_bytes(b"truncated")
    _same_mesh(hull.build_hull_mesh(p), generated)
    assert np.array_equal(np.load(entry / "vertices.npy"), generated.vertices)


def test_key_follows_the_hull_parameters_and_files_are_not_cached(cache, tmp_path):
    a = hull.hull_cache_key(_parameters(mesh_resolution=2.0))
    assert a == hull.hull_cache_key(_parameters(mesh_resolution=2.0))
    assert a != hull.hull_cache_key(_parameters(mesh_resolution=2.5))
    assert a != hull.hull_cache_key(_parameters(mesh_resolution=2.0, breadth=30.0))
    stl = tmp_path / "box.stl"
    stl.write_text("solid s\nendsolid s\n")
    assert hull.hull_cache_key(_parameters(hull_mesh_file=str(stl))) is None


def test_unwritable_cache_still_gives_the_hull(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("GROUNDSIM_CACHE", str(blocker))
    mesh = hull.build_hull_mesh(_parameters(mesh_resolution=2.0))
    assert mesh.n_triangles > 0


def test_entries_beyond_the_limit_are_pruned(cache, monkeypatch):
    monkeypatch.setattr(hull, "HULL_CACHE_ENTRIES", 2)
    for resolution in (2.0, 2.5, 3.0):
        hull.build_hull_mesh(_parameters(mesh_resolution=resolution))
    names = {e.name for e in cache.iterdir()}
    assert hull.hull_cache_key(_parameters(mesh_resolution=3.0)) in names
    assert len(names) == 2
