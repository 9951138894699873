"""A flat-bottomed box hull: the analytic reference of the contact tests."""

from __future__ import annotations

import numpy as np
import trimesh
from groundsim.fmus.common.hull_mesh import HullMesh

BOX_L, BOX_B, BOX_T, BOX_D = 40.0, 12.0, 5.0, 8.0


def box_mesh(subdivisions: int = 3) -> HullMesh:
    """Flat-bottomed box hull: x in [-L/2, L/2], y in [-B/2, B/2], z in [T - D, T] (body
    frame, z down), each face subdivided so the contact grid has many panels to search."""
    box = trimesh.creation.box(extents=(BOX_L, BOX_B, BOX_D))
    box.apply_translation((0.0, 0.0, BOX_T - 0.5 * BOX_D))
    for _ in range(subdivisions):
        box = box.subdivide()
    return HullMesh(np.asarray(box.vertices), np.asarray(box.faces), name="box")
