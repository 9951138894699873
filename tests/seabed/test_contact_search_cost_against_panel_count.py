"""The sub-block search must not scan all panels, checked by a count that does not depend on
machine load: panels tested per query on a ~1k and a ~100k panel hull at the same block
density. Brute force would test 75x more on the fine mesh; the search must stay within 3x (the
benchmark benchmarks/contact_search.py times the same)."""

from __future__ import annotations

from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.seabed import contact_search
from groundsim.fmus.seabed.contact_search import ContactGrid

from benchmarks.contact_search import make_queries


def test_panels_tested_per_query_independent_of_mesh_size(monkeypatch):
    tested = {"panels": 0}
    original = contact_search._Panels.nearest

    def counting(self, *args):
        tested["panels"] += len(self.index)
        return original(self, *args)

    monkeypatch.setattr(contact_search._Panels, "nearest", counting)
    queries = make_queries(300)
    per_query = {}
    sizes = {}
    for label, resolution in (("coarse", 6.0), ("fine", 0.6)):
        mesh = generate_hull(resolution=resolution)
        grid = ContactGrid(mesh)
        tested["panels"] = 0
        hits = sum(grid.query(tip, down).in_contact for tip, down in queries)
        assert hits > 50  # the queries do exercise contact
        per_query[label] = tested["panels"] / len(queries)
        sizes[label] = mesh.n_triangles
    assert sizes["fine"] / sizes["coarse"] > 50
    assert per_query["fine"] / per_query["coarse"] < 3.0
    assert per_query["fine"] < 0.002 * sizes["fine"]
