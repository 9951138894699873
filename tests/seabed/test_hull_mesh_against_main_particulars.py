"""Generated hulls against their main particulars, and mesh files against the loader checks.

Displaced volume reference (independent of the generator's own section integration): the
divergence theorem with F = (0, 0, z) over the hull surface clipped at the waterline z = 0,
V = sum over panels of n_z * integral(z dA) of each panel's part with z >= 0 (the waterplane
contributes nothing because z = 0 there). Target Cb L B T within 2 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.hull_mesh import HullMesh, MeshFileError, generate_hull, load_mesh
from groundsim.fmus.seabed.model import SeabedModel


def underwater_volume(mesh: HullMesh) -> float:
    total = 0.0
    for tri, n in zip(mesh.vertices[mesh.triangles], mesh.normals):
        pts = []
        for i in range(3):
            p, q = tri[i], tri[(i + 1) % 3]
            if p[2] >= 0.0:
                pts.append(p)
            if (p[2] >= 0.0) != (q[2] >= 0.0):
                pts.append(p + p[2] / (p[2] - q[2]) * (q - p))
        for i in range(1, len(pts) - 1):
            a, b, c = pts[0], pts[i], pts[i + 1]
            area = 0.5 * np.linalg.norm(np.cross(b - a, c - a))
            total += n[2] * area * (a[2] + b[2] + c[2]) / 3.0
    return total


#: Pedersen's (1994) condemned test vessel: Lpp 29.55 m, B 6.60 m, T 2.67 m, 300 t
PEDERSEN_VESSEL = dict(
    length_pp=29.55,
    breadth=6.60,
    draught=2.67,
    depth=4.0,
    bilge_radius=0.8,
    block_coefficient=300.0 / 1.025 / (29.55 * 6.60 * 2.67),
    resolution=0.5,
)
CASES = [
    dict(bow_shape="v_bow", stern_shape="transom"),
    dict(bow_shape="bulbous", stern_shape="pointed"),
    dict(bow_shape="v_bow", stern_shape="pointed", block_coefficient=0.65),
    PEDERSEN_VESSEL,
    # the same vessel with a stem raked 30 deg (the Cb solve sees the compressed fore body)
    PEDERSEN_VESSEL | dict(stem_rake=math.radians(30.0)),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(f"{v}" for v in c.values()))
def test_generated_hull_matches_main_particulars(case):
    kwargs = dict(resolution=3.0) | case
    mesh = generate_hull(**kwargs)
    L = kwargs.get("length_pp", 174.0)
    B = kwargs.get("breadth", 32.2)
    T = kwargs.get("draught", 11.0)
    D = kwargs.get("depth", 17.0)
    cb = kwargs.get("block_coefficient", 0.80)
    tm = trimesh.Trimesh(mesh.vertices, mesh.triangles, process=True)
    assert tm.is_watertight and tm.is_winding_consistent
    assert mesh.volume > 0.0  # outward normals
    assert mesh.volume == pytest.approx(tm.volume, rel=1e-9)
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    lo, hi = mesh.bounds
    assert lo[0] == pytest.approx(-L / 2) and lo[2] == pytest.approx(T - D)
    assert hi[2] == pytest.approx(T) and hi[1] == pytest.approx(B / 2) and lo[1] == -hi[1]
    if case.get("bow_shape") == "bulbous":
        nose = L / 2 + 5.0  # default bulb_length; last station at sin(81 deg) of the sphere
        assert nose - 2.5 * (1 - math.sin(0.45 * math.pi)) - 1e-9 <= hi[0] <= nose
    else:
        assert hi[0] == pytest.approx(L / 2)
    assert underwater_volume(mesh) == pytest.approx(cb * L * B * T, rel=0.02)
    # panel size follows the resolution
    edge = np.linalg.norm(
        mesh.vertices[mesh.triangles[:, 1]] - mesh.vertices[mesh.triangles[:, 0]], axis=1
    )
    assert np.median(edge) < 1.5 * kwargs["resolution"]


def test_mesh_refinement_converges_to_the_target_volume():
    target = 0.80 * 174.0 * 32.2 * 11.0
    errors = [
        abs(underwater_volume(generate_hull(resolution=r)) / target - 1.0) for r in (6.0, 3.0)
    ]
    assert errors[1] < 0.01 and errors[1] <= errors[0] + 1e-3


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        (dict(depth=10.0), "depth = 10.0 m must exceed draught"),
        (dict(bilge_radius=12.0), "bilge_radius = 12.0 m is invalid"),
        (dict(block_coefficient=0.99), "block_coefficient = 0.99 cannot be met"),
        # wider than B/2 - bilge radius (a bulb reaching below the keel line is allowed)
        (dict(bow_shape="bulbous", bulb_radius=14.5, bulb_length=15.0), "must fit inside"),
        (dict(bow_shape="bulbous", bulb_length=1.0), "bulb_length = 1.0 m must be >="),
        (dict(stem_breadth_fraction=0.0), "stem_breadth_fraction = 0.0 is invalid"),
        (dict(stem_rake=-0.1), "stem_rake = -0.1 rad is invalid"),
        (dict(stem_rake=1.1), r"stem_rake = 1.1 rad is invalid: allowed \[0, 1.047198\)"),
        (
            dict(
                length_pp=10.0, breadth=4.0, draught=4.0, depth=5.0, bilge_radius=1.0, stem_rake=1.0
            ),
            "puts the forefoot",
        ),
    ],
)
def test_inconsistent_particulars_rejected_by_name(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        generate_hull(resolution=6.0, **kwargs)


@pytest.mark.parametrize("fraction", [0.005, 0.02, 0.1])
def test_stem_plate_is_the_given_fraction_of_the_breadth(fraction):
    """The V-bow ends in a flat plate facing ahead at the FP: breadth = fraction * B."""
    mesh = generate_hull(resolution=1.0, stem_breadth_fraction=fraction)
    at_fp = mesh.vertices[np.isclose(mesh.vertices[:, 0], 87.0)]
    assert at_fp[:, 1].max() - at_fp[:, 1].min() == pytest.approx(fraction * 32.2, rel=1e-9)


@pytest.mark.parametrize("rake_deg", [15.0, 45.0])
def test_raked_stem_keel_follows_the_straight_stem_line(rake_deg):
    """Forward of the forefoot x_f = L/2 - T tan(rake) the lowest point of every station lies
    on the stem line z = T (L/2 - x)/(L/2 - x_f); aft of it the keel stays at z = T."""
    L, T, rake = 29.55, 2.67, math.radians(rake_deg)
    mesh = generate_hull(
        length_pp=L,
        breadth=6.6,
        draught=T,
        depth=3.6,
        bilge_radius=1.0,
        block_coefficient=0.5615,
        resolution=0.25,
        stem_rake=rake,
    )
    x_foot = 0.5 * L - T * math.tan(rake)
    xs = np.unique(np.round(mesh.vertices[:, 0], 9))
    fore = xs[xs > x_foot + 1e-6]
    assert len(fore) >= 3 and np.any(np.isclose(xs, x_foot))
    for x in fore:
        lowest = mesh.vertices[np.isclose(mesh.vertices[:, 0], x), 2].max()
        assert lowest == pytest.approx(T * (0.5 * L - x) / (0.5 * L - x_foot), abs=1e-8)
    aft = mesh.vertices[mesh.vertices[:, 0] <= x_foot + 1e-9]
    assert aft[:, 2].max() == pytest.approx(T, abs=1e-12)
    # the stem line's angle from the vertical, measured on the mesh
    at = lambda x: mesh.vertices[np.isclose(mesh.vertices[:, 0], x), 2].max()  # noqa: E731
    x0, x1 = fore[0], fore[-1]
    assert math.degrees(math.atan2(x1 - x0, at(x0) - at(x1))) == pytest.approx(rake_deg, abs=1e-6)


def test_zero_stem_rake_is_the_vertical_stem_bit_for_bit():
    plain = generate_hull(resolution=4.0)
    zero = generate_hull(resolution=4.0, stem_rake=0.0)
    assert np.array_equal(plain.vertices, zero.vertices)
    assert np.array_equal(plain.triangles, zero.triangles)


# --- mesh files ----------------------------------------------------------------------------


def write_box(path, scale=1.0, drop_face=False, flip=False, degenerate=False):
    box = trimesh.creation.box(extents=(174.0, 32.2, 17.0))
    box.apply_translation((0.0, 0.0, 11.0 - 8.5))
    box.apply_scale(scale)
    faces = np.asarray(box.faces)
    vertices = np.asarray(box.vertices)
    if drop_face:
        faces = faces[1:]
    if flip:
        faces = faces[:, ::-1]
    if degenerate:
        faces = np.vstack([faces, [[0, 1, 1]]])
    trimesh.Trimesh(vertices, faces, process=False).export(str(path))
    return path


PARTICULARS = dict(length_pp=174.0, breadth=32.2, draught=11.0)


@pytest.mark.parametrize("suffix", [".stl", ".obj"])
def test_good_mesh_file_loads_with_outward_normals(tmp_path, suffix):
    mesh = load_mesh(write_box(tmp_path / f"box{suffix}"), **PARTICULARS)
    assert mesh.volume == pytest.approx(174.0 * 32.2 * 17.0, rel=1e-6)  # STL stores float32
    inward = load_mesh(write_box(tmp_path / f"inward{suffix}", flip=True), **PARTICULARS)
    assert inward.volume == pytest.approx(mesh.volume, rel=1e-6)  # flipped to outward
    mm_file = write_box(tmp_path / f"mm{suffix}", scale=1000.0)
    millimetres = load_mesh(mm_file, 0.001, **PARTICULARS)
    assert millimetres.volume == pytest.approx(mesh.volume, rel=1e-6)


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda p: p.write_bytes(b""), "the file is empty"),
        (lambda p: p.write_text("solid hull\n facet normal oops\nendsolid\n"), "hull.stl"),
        (lambda p: p.write_bytes(b"\x00\x01garbage" * 3), "hull.stl"),
        (lambda p: write_box(p, drop_face=True), "not closed (watertight)"),
        (
            lambda p: write_box(p, scale=1000.0),
            "looks like millimetres; use scale (FMU parameter mesh_scale) = 0.001",
        ),
        (lambda p: write_box(p, scale=100.0), "looks like centimetres"),
        (lambda p: write_box(p, scale=0.5), "does not match Lpp = 174 m"),
        (lambda p: write_box(p, degenerate=True), "degenerate (zero-area) triangle"),
    ],
    ids=["empty", "malformed text", "garbage", "open", "mm", "cm", "wrong ship", "degenerate"],
)
def test_bad_mesh_files_give_clear_errors_naming_the_file(tmp_path, make, fragment):
    path = tmp_path / "hull.stl"
    make(path)
    with pytest.raises(MeshFileError) as info:
        load_mesh(path, **PARTICULARS)
    message = str(info.value)
    assert str(path) in message and fragment in message, message


def test_bad_format_and_missing_file(tmp_path):
    (tmp_path / "hull.ply").write_text("ply")
    with pytest.raises(MeshFileError, match="unsupported format"):
        load_mesh(tmp_path / "hull.ply")
    with pytest.raises(MeshFileError, match="no such file"):
        load_mesh(tmp_path / "missing.stl")


def test_z_up_mesh_rejected(tmp_path):
    path = write_box(tmp_path / "zup.stl")
    mesh = trimesh.load(str(path))
    mesh.apply_translation((0.0, 0.0, -11.0))  # keel at z = 0: based at the keel
    mesh.export(str(path))
    with pytest.raises(MeshFileError, match="keel at z = 0 m but draught = 11 m"):
        load_mesh(path, **PARTICULARS)


def test_model_uses_a_mesh_file(tmp_path):
    path = write_box(tmp_path / "box.stl")
    model = SeabedModel({"hull_mesh_file": str(path), "rock_north": 0.0, "rock_east": 0.0})
    out = model.evaluate(np.zeros(6), np.zeros(6))
    # box keel at z = 11, rock tip at 9.5: penetration 1.5 m straight down to the bottom
    assert out.in_contact and out.penetration == pytest.approx(1.5, abs=1e-12)
