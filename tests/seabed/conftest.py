"""Shared helpers of the Seabed tests (rock contact, hull mesh, FMU)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from fmus.seabed.hull_mesh import HullMesh, generate_hull

BOX_L, BOX_B, BOX_T, BOX_D = 40.0, 12.0, 5.0, 8.0


def box_mesh(subdivisions: int = 3) -> HullMesh:
    """Flat-bottomed box hull: x in [-L/2, L/2], y in [-B/2, B/2], z in [T - D, T] (body
    frame, z down), each face subdivided so the contact grid has many panels to search."""
    box = trimesh.creation.box(extents=(BOX_L, BOX_B, BOX_D))
    box.apply_translation((0.0, 0.0, BOX_T - 0.5 * BOX_D))
    for _ in range(subdivisions):
        box = box.subdivide()
    return HullMesh(np.asarray(box.vertices), np.asarray(box.faces), name="box")


@pytest.fixture(scope="session")
def box() -> HullMesh:
    return box_mesh()


@pytest.fixture(scope="session")
def tanker_v_bow() -> HullMesh:
    return generate_hull(bow_shape="v_bow", resolution=3.0)


@pytest.fixture(scope="session")
def tanker_bulbous() -> HullMesh:
    return generate_hull(bow_shape="bulbous", stern_shape="pointed", resolution=3.0)
