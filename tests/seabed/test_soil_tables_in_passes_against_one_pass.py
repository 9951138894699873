"""The soft bed's panel tables (``SoilPanels``) are written in passes of whole cull blocks
(``TABLE_CHUNK`` panels, rounded down to whole blocks); against one pass (the chunk made larger
than the hull): the same bits, from a mesh (``from_mesh``) and from its corners alone
(``from_corners``, the disk cache's build)."""

from __future__ import annotations

import pytest
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.common.variables import check_parameters
from groundsim.fmus.seabed import soft_soil
from groundsim.fmus.seabed.parameters import VARIABLES
from groundsim.fmus.seabed.soft_soil import CULL_BLOCK, SoilPanels

NAMES = SoilPanels.ARRAYS + SoilPanels.BLOCKS


@pytest.fixture(scope="module")
def mesh():
    return generate_hull(resolution=2.0)


def _same(a: SoilPanels, b: SoilPanels) -> None:
    for name in NAMES:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name
    assert a.strip_length == b.strip_length


@pytest.mark.parametrize("strip", [float("nan"), 2.0])
@pytest.mark.parametrize("panels_per_pass", [CULL_BLOCK, 3 * CULL_BLOCK + 5, 40 * CULL_BLOCK])
def test_passes_give_the_one_pass_tables(mesh, monkeypatch, strip, panels_per_pass):
    p = check_parameters(VARIABLES, {"soil_strip_length": strip}, allow_unknown=False)
    monkeypatch.setattr(soft_soil, "TABLE_CHUNK", 10 * mesh.n_triangles)
    one = SoilPanels.from_mesh(mesh, p)
    monkeypatch.setattr(soft_soil, "TABLE_CHUNK", panels_per_pass)
    _same(SoilPanels.from_mesh(mesh, p), one)
    _same(SoilPanels.from_corners(mesh.vertices, mesh.triangles, p), one)
