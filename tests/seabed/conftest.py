"""Shared helpers of the Seabed tests (rock contact, hull mesh, FMU)."""

from __future__ import annotations

import pytest
from groundsim.fmus.common.hull_mesh import HullMesh, generate_hull
from support.box_hull import BOX_B, BOX_D, BOX_L, BOX_T, box_mesh  # noqa: F401


@pytest.fixture(scope="session")
def box() -> HullMesh:
    return box_mesh()


@pytest.fixture(scope="session")
def tanker_v_bow() -> HullMesh:
    return generate_hull(bow_shape="v_bow", resolution=3.0)


@pytest.fixture(scope="session")
def tanker_bulbous() -> HullMesh:
    return generate_hull(bow_shape="bulbous", stern_shape="pointed", resolution=3.0)
