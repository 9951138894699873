"""``hull_mesh.panel_geometry`` computes the panels' areas, normals and centroids in passes of
``GEOMETRY_CHUNK`` panels; against one pass over all of them (the chunk made larger than the
mesh): the same bits, and the same refusal of a zero-area panel."""

from __future__ import annotations

import numpy as np
import pytest
from groundsim.fmus.common import hull_mesh
from groundsim.fmus.common.hull_mesh import HullMesh, generate_hull, panel_geometry


@pytest.fixture(scope="module")
def mesh() -> HullMesh:
    return generate_hull(resolution=2.0)


@pytest.mark.parametrize("chunk", [1, 7, 1000, 4096])
def test_passes_give_the_one_pass_bits(mesh, monkeypatch, chunk):
    one = panel_geometry(mesh.vertices, mesh.triangles)
    monkeypatch.setattr(hull_mesh, "GEOMETRY_CHUNK", chunk)
    passes = panel_geometry(mesh.vertices, mesh.triangles)
    for a, b in zip(one, passes):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def test_one_pass_is_the_whole_array_formula(mesh):
    p0, p1, p2 = (mesh.vertices[mesh.triangles[:, k]] for k in range(3))
    cross = np.cross(p1 - p0, p2 - p0)
    norm = np.linalg.norm(cross, axis=1)
    areas, normals, centroids = panel_geometry(mesh.vertices, mesh.triangles)
    assert areas.tobytes() == (0.5 * norm).tobytes()
    assert normals.tobytes() == (cross / norm[:, None]).tobytes()
    assert centroids.tobytes() == ((p0 + p1 + p2) / 3.0).tobytes()


def test_zero_area_panels_are_counted_over_every_pass(monkeypatch):
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [2, 0, 0]], float)
    triangles = np.array([[0, 1, 2], [0, 1, 4], [0, 1, 3], [0, 2, 3], [1, 4, 0], [1, 2, 3]])
    monkeypatch.setattr(hull_mesh, "GEOMETRY_CHUNK", 2)
    with pytest.raises(
        ValueError, match=r"box: 2 degenerate \(zero-area\) triangle\(s\), first index 1"
    ):
        panel_geometry(vertices, triangles, "box")
