"""Generated hulls against their form targets, the bulb options, and the original generator.

Form targets (docs/theory.md §4.7): block coefficient Cb = V / (Lpp B T), LCB (body x of the
centre of buoyancy) and waterplane coefficient Cwp = A_wl / (L_wl B_wl), measured on the mesh
by fmus/ship_dynamics/hydrostatics.py (its own clipping table and Green's-theorem waterplane,
not the generator's integration). The generator meets them on the mesh itself to 1e-9
(``POLISH_TOLERANCE``); asserted here to ``TOL`` = 1e-6 (Cb relative, Cwp absolute, LCB as a
fraction of Lpp) at two resolutions.

Bulb sections: every ring vertex of a station forward of the FP (only the bulb is there) lies
on the section's closed-form boundary about the bulb axis z_b = T - h: circle
y^2 + (z - z_b)^2 = R^2; ellipse (y/a)^2 + ((z - z_b)/c)^2 = 1; nabla the same ellipse above the
axis and the lines |y|/a + (z - z_b)/c = 1 below it (c = bulb_height / 2).

Bit identity: with the new arguments at their defaults the meshes equal, byte for byte, those
of the generator at commit ``HEAD_COMMIT`` with its ``scipy.optimize.brentq`` replaced by
``brent_root`` (the one change intended there), which are also its pure-brentq meshes
(brent_root follows brentq step for step). Checked live against that commit's source (git) and
against stored hashes.
"""

from __future__ import annotations

import hashlib
import math
import re
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.ship_dynamics.hydrostatics import hydrostatics

TOL = 1e-6

#: a 220 000 DWT tanker (Lpp 269 m, B 36.6 m, T 13.2 m, Cb 0.83) with a bulb on the keel line
TANKER = dict(
    length_pp=269.0,
    breadth=36.6,
    draught=13.2,
    block_coefficient=0.83,
    depth=24.0,
    bilge_radius=2.5,
    bow_shape="bulbous",
    bulb_radius=3.5,
    bulb_length=7.0,
    bulb_centre_height=3.5,
)
#: Pedersen's (1994) test vessel: Lpp 29.55 m, B 6.60 m, T 2.67 m, 300 t
PEDERSEN = dict(
    length_pp=29.55,
    breadth=6.60,
    draught=2.67,
    depth=4.0,
    bilge_radius=0.8,
    block_coefficient=300.0 / 1.025 / (29.55 * 6.60 * 2.67),
)

TARGET_CASES = {
    # LCB 2.5 % Lpp forward and Cwp 0.89: the full tanker the options were made for
    "tanker lcb cwp": (TANKER | dict(lcb=0.025 * 269.0, waterplane_coefficient=0.89), 6.0),
    "tanker lcb": (TANKER | dict(lcb=0.01 * 269.0), 6.0),
    "tanker cwp": (TANKER | dict(waterplane_coefficient=0.88), 6.0),
    "tanker cb, bulb on the keel line": (TANKER, 6.0),
    "reference ship v-bow": (dict(lcb=-0.01 * 174.0, waterplane_coefficient=0.86), 6.0),
    "pointed stern cwp": (dict(stern_shape="pointed", waterplane_coefficient=0.85), 6.0),
    "fine raked v-bow": (
        PEDERSEN
        | dict(stem_rake=math.radians(30.0), lcb=-0.03 * 29.55, waterplane_coefficient=0.68),
        1.0,
    ),
    "nabla bulb, raked stem": (
        TANKER
        | dict(
            bulb_section="nabla",
            bulb_half_breadth=4.0,
            bulb_height=9.0,
            bulb_centre_height=5.5,
            stem_rake=math.radians(25.0),
            waterplane_coefficient=0.88,
        ),
        6.0,
    ),
    "elliptic bulb below the keel": (
        TANKER
        | dict(
            bulb_section="ellipse",
            bulb_half_breadth=3.0,
            bulb_height=9.0,
            bulb_centre_height=3.5,
            lcb=0.015 * 269.0,
        ),
        6.0,
    ),
}


def particulars(kwargs):
    return (
        kwargs.get("length_pp", 174.0),
        kwargs.get("breadth", 32.2),
        kwargs.get("draught", 11.0),
        kwargs.get("block_coefficient", 0.80),
    )


def assert_closed(mesh):
    tm = trimesh.Trimesh(mesh.vertices, mesh.triangles, process=True)
    assert tm.is_watertight and tm.is_winding_consistent
    assert mesh.volume > 0.0


@pytest.mark.parametrize("scale", [1.0, 0.5], ids=["coarse", "fine"])
@pytest.mark.parametrize("name", list(TARGET_CASES))
def test_hydrostatics_of_the_mesh_meet_the_targets(name, scale):
    kwargs, resolution = TARGET_CASES[name]
    mesh = generate_hull(resolution=resolution * scale, **kwargs)
    assert_closed(mesh)
    L, B, T, cb = particulars(kwargs)
    h = hydrostatics(mesh.vertices, mesh.triangles)
    info = f"Cb {h.volume / (L * B * T):.9f}, LCB {h.x_b:.6f} m, Cwp {h.waterplane_coefficient:.9f}"
    assert h.volume / (L * B * T) == pytest.approx(cb, rel=TOL), info
    if "lcb" in kwargs:
        assert abs(h.x_b - kwargs["lcb"]) <= TOL * L, info
    if "waterplane_coefficient" in kwargs:
        assert abs(h.waterplane_coefficient - kwargs["waterplane_coefficient"]) <= TOL, info


def test_targets_move_the_form_the_way_real_full_ships_differ():
    """The tanker as first generated has its LCB aft and Cwp about Cb; with the targets the
    LCB moves 4.8 % Lpp forward while the waterplane fills (Cwp up 0.03 at the same Cb)."""
    plain = hydrostatics(*arrays(generate_hull(resolution=6.0, **TANKER)))
    shaped = hydrostatics(
        *arrays(
            generate_hull(resolution=6.0, lcb=0.025 * 269.0, waterplane_coefficient=0.89, **TANKER)
        )
    )
    assert plain.x_b < -0.02 * 269.0 and plain.waterplane_coefficient < 0.87
    assert shaped.x_b - plain.x_b > 0.04 * 269.0
    assert shaped.waterplane_coefficient - plain.waterplane_coefficient > 0.02


def arrays(mesh):
    return mesh.vertices, mesh.triangles


# --- targets out of reach ----------------------------------------------------------------------

RANGE = re.compile(r"allowed \[(-?\d+\.\d+), (-?\d+\.\d+)\]")


def test_unreachable_lcb_names_its_range_and_the_range_is_reachable():
    """The lcb range in the message is the form's: 5 % inside either end is met, 5 % beyond
    the forward end is refused."""
    kwargs = TANKER | dict(waterplane_coefficient=0.89, resolution=6.0)
    with pytest.raises(ValueError) as info:
        generate_hull(lcb=40.0, **kwargs)
    message = str(info.value)
    assert message.startswith("generate_hull: lcb = 40.0 m (+14.87 % Lpp) cannot be met with ")
    assert "block_coefficient = 0.83 and waterplane_coefficient = 0.89" in message
    lo, hi = (float(v) for v in RANGE.search(message).groups())
    assert lo < 0.025 * 269.0 < hi
    width = hi - lo
    for lcb in (lo + 0.05 * width, hi - 0.05 * width):
        mesh = generate_hull(lcb=lcb, **kwargs)
        assert hydrostatics(*arrays(mesh)).x_b == pytest.approx(lcb, abs=TOL * 269.0)
    with pytest.raises(ValueError, match=r"lcb = .* cannot be met"):
        generate_hull(lcb=hi + 0.05 * width, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "name", "fragment"),
    [
        (dict(waterplane_coefficient=0.99), "waterplane_coefficient", "block_coefficient = 0.83"),
        (dict(waterplane_coefficient=0.84), "waterplane_coefficient", "block_coefficient = 0.83"),
        (
            dict(block_coefficient=0.65, waterplane_coefficient=0.88),
            "block_coefficient",
            "waterplane_coefficient = 0.88",
        ),
        (dict(block_coefficient=0.99), "block_coefficient", "this hull form"),
    ],
)
def test_unreachable_coefficients_name_the_argument_and_range(kwargs, name, fragment):
    """The message names the argument, its value, what it was to be met with, and a range
    that excludes the value."""
    with pytest.raises(ValueError) as info:
        generate_hull(resolution=6.0, **(TANKER | kwargs))
    message = str(info.value)
    assert f"{name} = {kwargs[name]!r} cannot be met" in message and fragment in message, message
    lo, hi = (float(v) for v in RANGE.search(message).groups())
    assert lo <= hi and not lo <= kwargs[name] <= hi


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        (dict(lcb=90.0), r"lcb = 90.0 m is invalid: allowed \(-Lpp/2, Lpp/2\)"),
        (dict(lcb=math.inf), "lcb = inf m is invalid"),
        (dict(waterplane_coefficient=1.2), r"waterplane_coefficient = 1.2 is invalid"),
        (dict(waterplane_coefficient=0.0), r"waterplane_coefficient = 0.0 is invalid"),
        (dict(bow_shape="bulbous", bulb_section="square"), "bulb_section = 'square': allowed"),
        (
            dict(bow_shape="bulbous", bulb_section="ellipse", bulb_height=4.0),
            "bulb_half_breadth = None m is invalid for bulb_section = 'ellipse'",
        ),
        (
            dict(bow_shape="bulbous", bulb_section="nabla", bulb_half_breadth=2.0),
            "bulb_height = None m is invalid for bulb_section = 'nabla'",
        ),
        (dict(bow_shape="bulbous", bulb_height=4.0), "bulb_height = 4.0 m applies to"),
        (dict(bow_shape="bulbous", bulb_centre_height=0.0), "must fit inside"),
        (dict(bow_shape="bulbous", bulb_centre_height=15.0), "must fit inside"),
        (
            dict(
                bow_shape="bulbous",
                bulb_section="ellipse",
                bulb_half_breadth=3.0,
                bulb_height=4.0,
                bulb_length=2.0,
            ),
            "bulb_length = 2.0 m must be >= bulb_half_breadth = 3.0 m",
        ),
    ],
)
def test_invalid_new_arguments_rejected_by_name(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        generate_hull(resolution=6.0, **kwargs)


# --- bulbs ---------------------------------------------------------------------------------


def station_points(mesh, x):
    """The station nearest x and its ring vertices (not an end station: no fan centre)."""
    xs = np.unique(mesh.vertices[:, 0])
    station = xs[np.argmin(np.abs(xs - x))]
    assert xs[0] < station < xs[-1]
    return station, mesh.vertices[mesh.vertices[:, 0] == station]


@pytest.mark.parametrize("section", ["circle", "ellipse", "nabla"])
def test_bulb_sections_lie_on_their_closed_form_boundary(section):
    L, T, h = 269.0, 13.2, 4.5
    kwargs = TANKER | dict(bulb_centre_height=h, bulb_length=7.0)
    a, c = 3.5, 3.5
    if section != "circle":
        a, c = 3.0, 4.5
        kwargs |= dict(bulb_section=section, bulb_half_breadth=a, bulb_height=2 * c)
    mesh = generate_hull(resolution=1.0, **kwargs)
    assert_closed(mesh)
    zb = T - h
    stations = np.unique(mesh.vertices[:, 0])
    cylinder = stations[(stations > L / 2 + 0.1) & (stations < L / 2 + 7.0 - a)]
    assert len(cylinder) >= 2
    for x in cylinder:
        _, p = station_points(mesh, x)
        y, dz = p[:, 1], p[:, 2] - zb
        if section == "circle":
            assert np.allclose(np.hypot(y, dz), a, rtol=0, atol=1e-9)
        ellipse = (y / a) ** 2 + (dz / c) ** 2
        if section == "ellipse":
            assert np.allclose(ellipse, 1.0, rtol=0, atol=1e-9)
        if section == "nabla":
            upper = dz <= 0.0
            assert np.allclose(ellipse[upper], 1.0, rtol=0, atol=1e-9)
            assert np.allclose(np.abs(y[~upper]) / a + dz[~upper] / c, 1.0, rtol=0, atol=1e-9)
            assert np.isclose(p[:, 2].max(), zb + c, atol=1e-9)  # the apex, on the centreline


def test_bulb_on_the_keel_line_keeps_the_keel_the_lowest_point():
    mesh = generate_hull(resolution=3.0, **TANKER)  # centre height = radius = 3.5 m
    assert_closed(mesh)
    assert mesh.bounds[1][2] == pytest.approx(13.2, abs=1e-9)
    _, p = station_points(mesh, 134.5 + 2.0)
    assert p[:, 2].max() == pytest.approx(13.2, abs=1e-9)  # the bulb bottom, on the keel line


def test_bulb_below_the_keel_is_the_lowest_point_and_fairs_into_the_keel():
    """Centre height 1.5 m under a 3.5 m radius: the bulb bottom is 2 m below the keel line
    forward of the FP, rises linearly aft of it to the keel line at bulb_length aft of the
    FP, and hydrostatics' keel (its lowest point) is the bulb bottom; the draught T and the
    block coefficient stay those of the keel line."""
    L, B, T, cb = 269.0, 36.6, 13.2, 0.83
    mesh = generate_hull(resolution=1.0, **(TANKER | dict(bulb_centre_height=1.5)))
    assert_closed(mesh)
    protrusion, x_fp, x_fair = 2.0, L / 2, L / 2 - 7.0
    assert mesh.bounds[1][2] == pytest.approx(T + protrusion, abs=1e-9)
    stations = np.unique(mesh.vertices[:, 0])
    fairing = stations[(stations > x_fair + 0.1) & (stations < x_fp - 0.1)]
    assert len(fairing) >= 4
    for x in fairing:
        _, p = station_points(mesh, x)
        line = T + protrusion * (x - x_fair) / (x_fp - x_fair)
        assert p[:, 2].max() == pytest.approx(line, abs=1e-9)
    aft = mesh.vertices[mesh.vertices[:, 0] <= x_fair + 1e-9]
    assert aft[:, 2].max() == pytest.approx(T, abs=1e-9)
    h = hydrostatics(*arrays(mesh), z_g=0.0)
    assert h.z_keel == pytest.approx(T + protrusion, abs=1e-9)
    assert h.kb == pytest.approx(T + protrusion - h.z_b, abs=1e-12)
    assert h.volume / (L * B * T) == pytest.approx(cb, rel=TOL)


def test_raked_stem_with_a_bulb_cuts_away_the_forefoot_below_the_bulb():
    """Bulb axis 6 m above the keel, radius 2.5 m, stem raked 30 deg: from the forefoot
    x_f = Lpp/2 - T tan(rake) the keel rises along the stem line until the line meets the
    bulb's underside (3.5 m up); forward of that the lowest point is the bulb bottom."""
    L, T, rake = 269.0, 13.2, math.radians(30.0)
    kwargs = TANKER | dict(bulb_radius=2.5, bulb_centre_height=6.0, stem_rake=rake)
    mesh = generate_hull(resolution=0.5, **kwargs)
    assert_closed(mesh)
    x_foot = L / 2 - T * math.tan(rake)
    stem = lambda x: T * (L / 2 - x) / (L / 2 - x_foot)  # noqa: E731
    bulb_bottom = T - 6.0 + 2.5
    x_meet = L / 2 - (L / 2 - x_foot) * bulb_bottom / T
    stations = np.unique(mesh.vertices[:, 0])
    cut_away = stations[(stations > x_foot + 1e-6) & (stations < x_meet - 1e-6)]
    assert len(cut_away) >= 3
    for x in cut_away:
        assert station_points(mesh, x)[1][:, 2].max() == pytest.approx(stem(x), abs=1e-9)
    for x in stations[(stations > x_meet + 1e-6) & (stations < L / 2 + 4.0)]:
        assert station_points(mesh, x)[1][:, 2].max() == pytest.approx(bulb_bottom, abs=1e-9)
    h = hydrostatics(*arrays(mesh))
    assert h.volume / (L * 36.6 * T) == pytest.approx(0.83, rel=TOL)


# --- the original generator, bit for bit -------------------------------------------------

HEAD_COMMIT = "2ec8db25b77fc94cb978dbfcaa2d661fa8108fb6"
REPO = Path(__file__).resolve().parents[2]
PEDERSEN_R = PEDERSEN | dict(resolution=0.5)
#: sha256 (first 16 hex digits) of vertices.tobytes() + triangles.tobytes() of the generator at
#: HEAD_COMMIT with brent_root for brentq; recorded with numpy 2.4 on x86-64 (CPython 3.11)
REFERENCE = {
    "default r2": (dict(), "9b6ad7b9a5fdeb94"),
    "default r3": (dict(resolution=3.0), "46efb95f89ad803b"),
    "default r6": (dict(resolution=6.0), "5f1c0a3cd69cb0e9"),
    "bulbous pointed": (
        dict(bow_shape="bulbous", stern_shape="pointed", resolution=3.0),
        "fc84226085d36cfb",
    ),
    "v-bow pointed Cb 0.65": (
        dict(stern_shape="pointed", block_coefficient=0.65, resolution=3.0),
        "ea5ad6ce5c4df34a",
    ),
    "Pedersen": (PEDERSEN_R, "6bfbbfa1ddf5b37b"),
    "Pedersen raked 30 deg": (
        PEDERSEN_R | dict(stem_rake=math.radians(30.0)),
        "654b6f902b204a20",
    ),
    "stem plate 0.1": (dict(stem_breadth_fraction=0.1, resolution=4.0), "dfdc94693daa0453"),
    "tanker, bulb above the keel": (
        dict(
            length_pp=269,
            breadth=36.6,
            draught=13.2,
            block_coefficient=0.83,
            depth=24.0,
            bilge_radius=2.5,
            bow_shape="bulbous",
            bulb_radius=3.0,
            bulb_length=6.0,
            bulb_centre_height=6.0,
            resolution=3.0,
        ),
        "3507caf113410b09",
    ),
    "model test of examples/soft_grounding_model_test.toml": (
        dict(
            length_pp=2.57,
            breadth=0.42,
            draught=0.15,
            block_coefficient=0.8,
            depth=0.25,
            bilge_radius=0.03,
            bow_shape="bulbous",
            bulb_radius=0.04,
            bulb_length=0.05,
            bulb_centre_height=0.06,
            resolution=0.0125,
        ),
        "baa36a65874bebdd",
    ),
}
#: the same digest of the elementary functions the generator uses, on the recording platform:
#: where it differs, so may the last bits of the mesh, and the stored hashes cannot apply
ELEMENTARY_FINGERPRINT = "5a1116056f3f745d"


def digest(mesh) -> str:
    return hashlib.sha256(mesh.vertices.tobytes() + mesh.triangles.tobytes()).hexdigest()[:16]


def elementary_fingerprint() -> str:
    a = np.linspace(0.0, 0.5 * math.pi, 65)
    parts = [
        np.sin(a),
        np.cos(a),
        np.hypot(a, 1.0 + a),
        np.sqrt(a),
        np.interp(a * 0.7, a, np.cos(a)),
        np.array([x**1.7 for x in a]),
        np.array([math.tan(0.9 * x) for x in a]),
        np.array([math.sqrt(x) for x in a]),
    ]
    return hashlib.sha256(np.concatenate(parts).tobytes()).hexdigest()[:16]


@pytest.mark.parametrize("name", list(REFERENCE))
def test_defaults_give_the_stored_meshes_bit_for_bit(name):
    if elementary_fingerprint() != ELEMENTARY_FINGERPRINT:
        pytest.skip("this platform's sin/cos/hypot/pow round differently from the recording one")
    kwargs, expected = REFERENCE[name]
    assert digest(generate_hull(**kwargs)) == expected
    # the new arguments given at their defaults (NaN: "not set") change nothing
    same = generate_hull(
        **kwargs,
        lcb=math.nan,
        waterplane_coefficient=None,
        bulb_section="circle",
        bulb_half_breadth=math.nan,
        bulb_height=None,
    )
    assert digest(same) == expected


def generator_at(commit: str, brent: bool) -> types.ModuleType:
    try:
        source = subprocess.run(
            ["git", "-C", str(REPO), "show", f"{commit}:fmus/seabed/hull_mesh.py"],
            capture_output=True,
            text=True,
            check=True,
            timeout=60,
        ).stdout
    except (OSError, subprocess.SubprocessError) as error:
        pytest.skip(f"the source of commit {commit[:10]} is not available here ({error})")
    if brent:
        old = "from scipy.optimize import brentq"
        assert source.count(old) == 1
        source = source.replace(old, "from groundsim.fmus.common.roots import brent_root as brentq")
    module = types.ModuleType(f"hull_mesh_{commit[:10]}_{'brent' if brent else 'brentq'}")
    exec(compile(source, module.__name__, "exec"), module.__dict__)
    return module


LIVE = ["default r3", "bulbous pointed", "Pedersen raked 30 deg", "tanker, bulb above the keel"]


@pytest.mark.parametrize("name", LIVE)
def test_defaults_equal_the_original_generator_run_here(name):
    """Against the original source run on this machine: identical with its root finder
    swapped, and identical to its brentq meshes (brent_root follows brentq step for step)."""
    kwargs = REFERENCE[name][0]
    mesh = generate_hull(**kwargs)
    swapped = generator_at(HEAD_COMMIT, brent=True).generate_hull(**kwargs)
    assert np.array_equal(mesh.triangles, swapped.triangles)
    assert mesh.vertices.tobytes() == swapped.vertices.tobytes()
    original = generator_at(HEAD_COMMIT, brent=False).generate_hull(**kwargs)
    assert np.array_equal(mesh.triangles, original.triangles)
    assert mesh.vertices.tobytes() == original.vertices.tobytes()


def test_generating_a_hull_imports_no_scipy_optimize():
    """The Cb solve uses brent_root: an FMU that generates its hull pays no scipy.optimize
    import (0.3 s). Run in a fresh interpreter, so other tests' imports do not count."""
    code = (
        "import sys\n"
        "from groundsim.fmus.common.hull_mesh import generate_hull\n"
        "generate_hull(resolution=8.0)\n"
        "generate_hull(resolution=8.0, lcb=-1.0, waterplane_coefficient=0.86)\n"
        "print('scipy.optimize' in sys.modules)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert run.stdout.strip() == "False", run.stdout + run.stderr
