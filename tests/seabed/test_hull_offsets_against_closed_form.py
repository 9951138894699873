"""Hulls from offsets tables against closed forms: a box, wedge-ended boxes, the Wigley hull.

Box L x B x D at draught T (every half-breadth B/2): the mesh is the box, so hydrostatics gives
V = LBT, KB = T/2, BM_T = B^2/(12T), BM_L = L^2/(12T), A_wl = LB to rounding (1e-10).

Wedge ends: a station whose every cell is "-" (or empty, or 0) collapses onto a vertical line
in the centre plane. The side between it and the next station (half-breadth B/2 at every
waterline) is the plane through the two vertical lines, so that end is a wedge of half its
slab: V = (L - (l_aft + l_fore)/2) B T, exactly.

Wigley hull y = (B/2) X(xi) Z(zeta), X = 1 - xi^2, Z = 1 - zeta^2 (xi = 2x/L, zeta = z/T),
sampled at n_x + 1 equally spaced stations and n_z + 1 waterlines from the keel to the design
waterline (plus a deck above it). Each side panel is a graph over the (x, z) grid, so the
displaced volume of the mesh is V_h = 2 int int y_h dx dz with y_h the piecewise-linear
interpolant on the grid triangles. On a cell (a, b, c, d) = (i, j), (i+1, j), (i, j+1),
(i+1, j+1) split along a-d the interpolant integrates to the trapezoidal rule plus
(A/12)(y_a + y_d - y_b - y_c) = (A/12)(B/2)(X_i - X_{i+1})(Z_j - Z_{j+1}), whose sum over i
telescopes to X_0 - X_n = 0. The trapezoidal rule with spacing h integrates a quadratic f on
[a, b] to I + (h^2/12)(f'(b) - f'(a)) exactly (the Euler-Maclaurin series ends there):
int X dxi = 4/3 becomes 4/3 - h_xi^2/3 and int Z dzeta = 2/3 becomes 2/3 - h_zeta^2/6. So
    V_h = (4/9) L B T (1 - h_xi^2/4)(1 - h_zeta^2/4),   A_wl,h = (2/3) L B (1 - h_xi^2/4),
h_xi = 2/n_x, h_zeta = 1/n_z: the mesh converges to the analytic hull with the square of the
spacing, and the tests check these discrete closed forms to 1e-12 and the analytic values
within the O(h^2) error they predict.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from groundsim.fmus.common.hull_mesh import MeshFileError
from groundsim.fmus.common.hull_offsets import OffsetsTableError, load_offsets, read_offsets
from groundsim.fmus.ship_dynamics.hydrostatics import hydrostatics
from hypothesis import given, settings
from hypothesis import strategies as st
from support.box_hull import BOX_B, BOX_D, BOX_L, BOX_T
from support.wigley_hull import wigley_closed_form, wigley_half_breadth

EXACT = 1e-10


def write_table(path, stations, heights, half_breadths, blank="-"):
    """A CSV offsets table; zero half-breadths written as ``blank``."""
    lines = ["x from AP \\ h above keel," + ",".join(repr(float(h)) for h in heights)]
    for x, row in zip(stations, half_breadths):
        cells = [blank if y == 0.0 else repr(float(y)) for y in row]
        lines.append(repr(float(x)) + "," + ",".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


def assert_closed(mesh):
    tm = trimesh.Trimesh(mesh.vertices, mesh.triangles, process=False)
    assert tm.is_watertight and tm.is_winding_consistent
    assert mesh.volume > 0.0


def test_box_table_is_the_box(tmp_path):
    stations, heights = np.linspace(0.0, BOX_L, 5), np.linspace(0.0, BOX_D, 4)
    path = write_table(tmp_path / "box.csv", stations, heights, np.full((5, 4), 0.5 * BOX_B))
    mesh = load_offsets(path, length_pp=BOX_L, draught=BOX_T)
    assert_closed(mesh)
    # body frame: AP at x = -L/2, keel at z = T, deck at z = T - D
    assert np.allclose(
        mesh.bounds, [[-BOX_L / 2, -BOX_B / 2, BOX_T - BOX_D], [BOX_L / 2, BOX_B / 2, BOX_T]]
    )
    h = hydrostatics(mesh.vertices, mesh.triangles, z_g=0.0)
    expected = {
        "volume": BOX_L * BOX_B * BOX_T,
        "kb": BOX_T / 2.0,
        "bm_t": BOX_B**2 / (12.0 * BOX_T),
        "bm_l": BOX_L**2 / (12.0 * BOX_T),
        "waterplane_area": BOX_L * BOX_B,
        "waterplane_coefficient": 1.0,
    }
    for name, value in expected.items():
        assert getattr(h, name) == pytest.approx(value, rel=EXACT), name
    assert abs(h.x_b) < EXACT * BOX_L and abs(h.y_b) < EXACT * BOX_B


@pytest.mark.parametrize("blank", ["-", "", "0"])
@pytest.mark.parametrize("ends", [("aft",), ("fore",), ("aft", "fore")])
def test_blank_end_stations_give_wedge_ends(tmp_path, blank, ends):
    stations = np.array([0.0, 4.0, 20.0, 34.0, 40.0])
    heights = np.linspace(0.0, BOX_D, 3)
    y = np.full((5, 3), 0.5 * BOX_B)
    wedge = 0.0
    if "aft" in ends:
        y[0] = 0.0
        wedge += stations[1] - stations[0]
    if "fore" in ends:
        y[-1] = 0.0
        wedge += stations[-1] - stations[-2]
    path = write_table(tmp_path / "wedge.csv", stations, heights, y, blank=blank)
    mesh = load_offsets(path, length_pp=BOX_L, draught=BOX_T)
    assert_closed(mesh)
    h = hydrostatics(mesh.vertices, mesh.triangles)
    assert h.volume == pytest.approx((BOX_L - 0.5 * wedge) * BOX_B * BOX_T, rel=EXACT)


def wigley_table(path, n_x, n_z, length=100.0, breadth=10.0, draught=6.25, freeboard=3.0):
    stations = np.linspace(0.0, length, n_x + 1)
    heights = np.concatenate((np.linspace(0.0, draught, n_z + 1), [draught + freeboard]))
    x, h = np.meshgrid(stations - 0.5 * length, heights, indexing="ij")
    return write_table(
        path, stations, heights, wigley_half_breadth(x, draught - h, length, breadth, draught)
    )


@pytest.mark.parametrize(("n_x", "n_z"), [(10, 2), (20, 5), (40, 10), (80, 20)])
def test_wigley_table_matches_the_discrete_closed_form(tmp_path, n_x, n_z):
    L, B, T = 100.0, 10.0, 6.25
    mesh = load_offsets(wigley_table(tmp_path / "wigley.csv", n_x, n_z), length_pp=L, draught=T)
    assert_closed(mesh)
    h = hydrostatics(mesh.vertices, mesh.triangles)
    exact = wigley_closed_form(L, B, T)
    shrink_x, shrink_z = 1.0 - (2.0 / n_x) ** 2 / 4.0, 1.0 - (1.0 / n_z) ** 2 / 4.0
    assert h.volume == pytest.approx(exact["volume"] * shrink_x * shrink_z, rel=1e-12)
    assert h.waterplane_area == pytest.approx(exact["waterplane_area"] * shrink_x, rel=1e-12)
    # hence within the predicted O(h^2) error of the analytic hull
    error = (2.0 / n_x) ** 2 / 4.0 + (1.0 / n_z) ** 2 / 4.0
    assert abs(h.volume / exact["volume"] - 1.0) <= error
    assert h.length_wl == pytest.approx(L) and h.breadth_wl == pytest.approx(B)


def test_wigley_error_falls_with_the_square_of_the_spacing(tmp_path):
    L, B, T = 100.0, 10.0, 6.25
    errors = []
    for n_x, n_z in [(20, 5), (40, 10)]:
        mesh = load_offsets(
            wigley_table(tmp_path / f"w{n_x}.csv", n_x, n_z), length_pp=L, draught=T
        )
        h = hydrostatics(mesh.vertices, mesh.triangles)
        errors.append(abs(h.volume / wigley_closed_form(L, B, T)["volume"] - 1.0))
    assert 3.5 < errors[0] / errors[1] < 4.5


def test_comments_and_blank_lines_are_skipped_and_rows_keep_file_numbers(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("# offsets of a box\nx,0,4,8\n\n0,6,6,6\n# midship\n40,6,6,6\n")
    assert read_offsets(path).rows == (4, 6)
    path.write_text("# offsets of a box\nx,0,4,8\n\n0,6,6,6\n# midship\n40,6,6,x6\n")
    with pytest.raises(OffsetsTableError) as info:
        load_offsets(path, length_pp=40.0, draught=5.0)
    assert "row 6, column 4: half-breadth 'x6' is not a number" in str(info.value)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("x,0,4,8\n0,6,6,6\n40,6,abc,6\n", "row 3, column 3: half-breadth 'abc' is not a number"),
        ("x,0,4,8\n0,6,6,6\n40,6,-1.5,6\n", "row 3, column 3: half-breadth '-1.5' m is negative"),
        ("x,0,4,8\n0,6,6,6\n40,6,nan,6\n", "row 3, column 3: half-breadth 'nan' is not finite"),
        ("x,0,4,8\n20,6,6,6\n10,6,6,6\n", "row 3, column 1: station x '10' m does not exceed"),
        ("x,0,4,8\n20,6,6,6\n20,6,6,6\n", "row 3, column 1: station x '20' m does not exceed"),
        ("x,0,8,4\n0,6,6,6\n40,6,6,6\n", "row 1, column 4: waterline height '4' m does not exceed"),
        (
            "x,0,four,8\n0,6,6,6\n40,6,6,6\n",
            "row 1, column 3: waterline height 'four' is not a number",
        ),
        (
            "x,-1,4,8\n0,6,6,6\n40,6,6,6\n",
            "row 1, column 2: waterline height '-1' m is below the keel",
        ),
        ("x,0,4,8\n0,6,6,6\n40,6,6\n", "row 3: 3 cells, the header row has 4 (ragged row"),
        ("x,0,4,8\n0,6,6,6\n40,6,6,6,6\n", "row 3: 5 cells, the header row has 4 (ragged row"),
        ("x,0,4,8\nabc,6,6,6\n40,6,6,6\n", "row 2, column 1: station x 'abc' is not a number"),
        ("x,0,4,8\n0,6,6,6\n", "1 station row(s)"),
        ("x,0\n0,6\n40,6\n", "row 1: 1 waterline height(s): at least two needed"),
        (
            "x,0,4,8\n0,6,-,6\n40,6,6,6\n",
            "row 2, column 3: half-breadth 0 (or missing) between cut",
        ),
        ("x,0,4,8\n0,6,6,6\n20,-,-,-\n40,6,6,6\n", "row 3, column 2: half-breadth 0 (or missing)"),
        ("x,0,4,8\n0,-,-,-\n40,-,-,-\n", "every half-breadth is zero or missing"),
        ("x,0,8\n0,6,-\n40,-,6\n", "row 3, column 3: the cut cells form more than one piece"),
        ("x,0,4,8\n0,6,6,6\n40,6,6,6\n", "draught = 9.0 m is outside the table's waterlines"),
    ],
    ids=[
        "not a number",
        "negative",
        "nan",
        "stations decrease",
        "stations repeat",
        "waterlines decrease",
        "waterline not a number",
        "waterline below keel",
        "ragged short",
        "ragged long",
        "station not a number",
        "one station",
        "one waterline",
        "pinched station",
        "pinched waterline",
        "no hull",
        "corner only",
        "draught above deck",
    ],
)
def test_malformed_tables_give_located_errors(tmp_path, text, fragment):
    path = tmp_path / "offsets.csv"
    path.write_text(text)
    with pytest.raises(OffsetsTableError) as info:
        load_offsets(path, length_pp=40.0, draught=9.0 if "draught" in fragment else 5.0)
    message = str(info.value)
    assert message.startswith(f"offsets table '{path}': ") and fragment in message, message


def test_missing_file_and_binary_file(tmp_path):
    with pytest.raises(OffsetsTableError, match="no such file"):
        load_offsets(tmp_path / "none.csv", length_pp=40.0, draught=5.0)
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(MeshFileError, match="not UTF-8 text"):
        load_offsets(tmp_path / "bin.csv", length_pp=40.0, draught=5.0)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.integers(2, 7).flatmap(
        lambda n: st.integers(2, 6).flatmap(
            lambda m: st.lists(
                st.lists(st.sampled_from([0.0, 0.7, 1.9, 3.2]), min_size=m, max_size=m),
                min_size=n,
                max_size=n,
            )
        )
    )
)
def test_every_accepted_table_is_a_closed_outward_mesh(tmp_path_factory, cells):
    """Any pattern of cut and blank cells is either refused by name or closes: every edge
    has its opposite twin (trimesh), and the enclosed volume is positive."""
    y = np.array(cells)
    n, m = y.shape
    path = write_table(
        tmp_path_factory.mktemp("t") / "t.csv", 3.0 * np.arange(n), np.arange(m) * 1.5, y
    )
    try:
        mesh = load_offsets(path, length_pp=3.0 * (n - 1), draught=0.75 * (m - 1))
    except OffsetsTableError as error:
        assert "do not close" not in str(error)
        return
    assert_closed(mesh)
