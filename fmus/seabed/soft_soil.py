"""Soft, sloping sea bed: Pedersen's (1994) soil reaction integrated over hull panels.

Soil reaction = pore-water pressure (Darcy flow with Engelund's non-linear term, solved by the
added-mass analogy) + effective stresses of a drained rupture (passive pressure on the sides,
bearing capacity under the bottom with the 3-D reduction and the 0.03 B_max loading/unloading
law) + Coulomb friction mu * normal pressure opposite the sliding velocity. Pedersen writes the
model for an idealised V-bow (bottom + plane sides) and a bulb; here every hull panel reaching
below the sea-bed surface carries a local normal pressure on its buried part: the exact part
of the plane panel below the bed level under its centroid (area fraction w_i, extent and mean
depth; continuous in the pose), so any hull shape works. Contact widths B_s are measured per
body-x strip, the strips counted from the hull's forward end.
Derivations, assumptions and the source of every constant: docs/theory.md §5.

Per buried panel i (centroid r_i, unit outward normal n_i, area A_i, body frame):

- velocity and acceleration of the panel, v_i = v + w x r_i, a_i = dv/dt + dw/dt x r_i +
  w x v_i; their components into the soil normal to the bed (e = -n_bed), U_b' = v_i . e,
  U_b'' = a_i . e, and the panel's normal velocity v_n = v_i . n_i;
- pore pressure (Pedersen eqs. 6, 9, 10), local length B_s/2 of the strip's contact width B_s
  (exact for his circular section in every drive), compressive only. Default ("drainage"):
  the part of the panel's normal motion due to penetration normal to the bed, (n_i . e) U_b',
  drains over B_s/2; the rest (ploughing along the bed) draws pore water only through the
  dilation of the sheared sand, tan(psi), over the strip's burial depth h_s:
  p_w = max(0, B_s/2 (rho_w (1+e)/e a_b + D v_b) + tan(psi) h_s (rho_w (1+e)/e (a_n - a_b)
  + D (v_n - v_b))), v_b = (n_i . e) U_b', a_b = (n_i . e) U_b'', D = rho_w g (1/k + b
  max(v_n, 0)) (or, with ``soil_engelund_velocity = "own_flow"``, b at each flow's own filter
  velocity, max(v_b, 0) and tan(psi) max(v_n - v_b, 0)); with ``soil_dilatancy_suction_limit
  = "cavitation"`` the tan(psi) term is at most p_atm + rho_w g z - p_v. "hull_normal": all of v_n over B_s/2; "bed_normal": only v_b over B_s/2;
- drained rupture: bottom panels (outward normal within 45 deg of the into-soil direction)
  q = q_max * clip((U_b - U_p)/(delta B_max), 0, 1), q_max = 1/2 gamma' N_gamma B_bot s_gamma
  g_gamma (Pedersen eq. 14 per unit area), U_b the depth of the panel's buried part below the
  bed normal to it and U_p its plastic offset (history); other panels e_s = gamma' d_p K_gamma
  (eq. 13), d_p the mean vertical depth of the buried part, released over v_reg when the
  panel moves away from the soil;
- force on the hull -(p_w + sigma) w_i A_i n_i, friction
  -mu (p_w + sigma) w_i A_i v_t/sqrt(|v_t|^2 + v_reg^2), v_t the tangential sliding velocity.

The class is FMI-free; the Seabed FMU adapter and the orchestrator's direct mode both use it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..common.cache import load_arrays, save_arrays
from ..common.constants import (
    ATMOSPHERIC_PRESSURE,
    GRAVITY,
    SEAWATER_DENSITY,
    SEAWATER_KINEMATIC_VISCOSITY,
    WATER_VAPOUR_PRESSURE,
)
from ..common.hull_mesh import panel_geometry
from ..common.variables import (
    WATER_DEPTH_MAX,
    ParameterError,
    Variable,
    check_parameters,
    parameter,
)
from .bathymetry import BilinearSlope

#: Engelund's (1953) constants (alpha, beta) of eqs. (2)-(4) of Pedersen (1994)
GRAIN_SHAPES: dict[str, tuple[float, float]] = {
    "spherical": (800.0, 1.8),
    "rounded": (1000.0, 2.8),
    "irregular": (1500.0, 3.6),
}

#: a panel is "bottom" (bearing capacity) when its outward normal lies within this angle of the
#: direction into the soil (normal to the sea bed); otherwise it is a "side" (passive pressure)
BOTTOM_CONE_COS = math.cos(math.radians(45.0))

#: critical-state friction angle of quartz sand (Bolton 1986, "The strength and dilatancy of
#: sands", Geotechnique 36(1): phi_cv = 33 deg for quartz sands, 32 deg used for rounded grains)
CRITICAL_STATE_FRICTION_ANGLE = math.radians(32.0)

#: panels per cull block (a bounding box tested before any per-panel work)
CULL_BLOCK = 24
#: cull blocks per super-block: a second, coarser level of boxes tested first, so a pose
#: tests a few hundred boxes, not every block of a 600k-panel hull
CULL_SUPER = 32
#: panels per pass of ``SoilPanels``' table build (rounded down to whole ``CULL_BLOCK`` blocks)
TABLE_CHUNK = CULL_BLOCK * 1365

#: most panels in one BLAS dot product of the reaction's sums: OpenBLAS splits a dot product of
#: more than 10 000 elements over its threads (in another order), and its worker thread then
#: spins between calls, doubling the CPU time of a step at rest on a gentle slope for no gain
DOT_CHUNK = 10_000

_ZERO_INDEX = np.zeros(1, dtype=np.intp)
#: corner k+1 of each corner k of a triangle: the far ends of its three edges
_NEXT_CORNER = np.array((1, 2, 0))

_DEG = math.pi / 180.0

SOIL_PARAMETERS: tuple[Variable, ...] = (
    parameter(
        "soil_grain_diameter",
        2.0e-4,
        "m",
        "Soft sea bed: mean grain diameter d of the sand (Engelund permeability, Pedersen 1994 "
        "eqs. 2-3); default 0.2 mm, a fine-to-medium sand",
        minimum=1.0e-5,
        maximum=5.0e-3,
    ),
    parameter(
        "soil_void_ratio",
        0.7,
        "1",
        "Soft sea bed: void ratio e = pore volume / grain volume",
        minimum=0.3,
        maximum=1.5,
    ),
    parameter(
        "soil_friction_angle",
        35.0 * _DEG,
        "rad",
        "Soft sea bed: drained (Coulomb) friction angle phi of the sand; sets the passive "
        "coefficient K_gamma (Rankine) and N_gamma (Vesic)",
        minimum=20.0 * _DEG,
        maximum=50.0 * _DEG,
    ),
    parameter(
        "soil_grain_shape",
        "rounded",
        "1",
        "Soft sea bed: grain shape class for Engelund's (alpha, beta): 'spherical' (800, 1.8), "
        "'rounded' (1000, 2.8), 'irregular' (1500, 3.6)",
        choices=tuple(GRAIN_SHAPES),
    ),
    parameter(
        "soil_submerged_unit_weight",
        9765.0,
        "N/m3",
        "Soft sea bed: submerged unit weight gamma' of the soil; default (G_s - 1) rho_w g/(1+e) "
        "with G_s = 2.65, e = 0.7, rho_w = 1026 kg/m3",
        minimum=2000.0,
        maximum=15000.0,
    ),
    parameter(
        "soil_permeability",
        float("nan"),
        "m/s",
        "Soft sea bed: Darcy permeability k of the sand; NaN = derived from grain diameter, void "
        "ratio, grain shape and water viscosity (Engelund, Pedersen 1994 eq. 2)",
        minimum=1.0e-9,
        maximum=1.0,
        auto=True,
    ),
    parameter(
        "steel_soil_friction",
        0.35,
        "1",
        "Soft sea bed: Coulomb friction coefficient between hull steel and sand (Pedersen 1994: "
        "0.3-0.4)",
        minimum=0.0,
        maximum=1.0,
    ),
    parameter(
        "soil_pore_water_density",
        SEAWATER_DENSITY,
        "kg/m3",
        "Soft sea bed: density rho_w of the pore water",
        minimum=950.0,
        maximum=1100.0,
    ),
    parameter(
        "soil_pore_water_viscosity",
        SEAWATER_KINEMATIC_VISCOSITY,
        "m2/s",
        "Soft sea bed: kinematic viscosity nu_w of the pore water (permeability, eq. 2)",
        minimum=1.0e-7,
        maximum=1.0e-5,
    ),
    parameter(
        "soil_mobilisation_fraction",
        0.03,
        "1",
        "Soft sea bed: compression, as a fraction of the largest contact width B_max, at which the "
        "bottom bearing capacity is fully mobilised; unloading over the same distance (Pedersen "
        "1994: 0.03)",
        minimum=0.001,
        maximum=0.3,
    ),
    parameter(
        "soil_regularisation_velocity",
        0.01,
        "m/s",
        "Soft sea bed: sliding speed below which Coulomb friction is reduced smoothly to zero "
        "(and over which side pressure is released when a panel moves away from the soil)",
        minimum=1.0e-6,
        maximum=1.0,
    ),
    parameter(
        "soil_pore_pressure_drive",
        "drainage",
        "1",
        "Soft sea bed: motion that drives the pore-water flow and its drainage length: "
        "'drainage' = penetration normal to the bed over B_s/2 plus ploughing along the bed over "
        "the local burial depth; 'hull_normal' = all normal motion of each panel over B_s/2; "
        "'bed_normal' = only the penetration normal to the bed (no ploughing term)",
        choices=("drainage", "hull_normal", "bed_normal"),
    ),
    parameter(
        "soil_engelund_velocity",
        "panel_normal",
        "1",
        "Soft sea bed: flow velocity |w_a| in Engelund's non-linear term b |w_a| ('drainage' "
        "drive): 'panel_normal' = the panel's normal velocity max(v_n, 0) for both flows; "
        "'own_flow' = each flow's own filter velocity, max(v_b, 0) for the penetration normal "
        "to the bed and tan(psi) max(v_n - v_b, 0) for the dilatancy flow of ploughing",
        choices=("panel_normal", "own_flow"),
    ),
    parameter(
        "soil_dilatancy_suction_limit",
        "none",
        "1",
        "Soft sea bed: bound on the dilatancy pore pressure of ploughing ('drainage' drive): "
        "'none'; 'cavitation' = at most p_atm + rho_w g z - p_v, the suction at which the pore "
        "water cavitates (z the depth of the panel's buried part below still water)",
        choices=("none", "cavitation"),
    ),
    parameter(
        "soil_dilation_angle",
        float("nan"),
        "rad",
        "Soft sea bed: dilation angle psi of the sand sheared by a ploughing bow ('drainage' "
        "drive); NaN = (phi - 32 deg)/0.8 (Bolton 1986)",
        minimum=0.0,
        maximum=30.0 * _DEG,
        auto=True,
    ),
    parameter(
        "soil_strip_length",
        float("nan"),
        "m",
        "Soft sea bed: length of the body-x strips over which the local contact width B_s is "
        "measured; NaN = 3 median panel lengths, at least 1/400 of the mesh length",
        minimum=1.0e-4,
        maximum=1.0e3,
        auto=True,
    ),
    parameter(
        "seabed_toe_north",
        0.0,
        "m",
        "Sloping sea bed: north coordinate of a point on the toe line (foot of the slope)",
    ),
    parameter(
        "seabed_toe_east",
        0.0,
        "m",
        "Sloping sea bed: east coordinate of a point on the toe line",
    ),
    parameter(
        "seabed_upslope_azimuth",
        0.0,
        "rad",
        "Sloping sea bed: direction in which the bed rises, clockwise from north (0 = rises "
        "towards north)",
        minimum=-2.0 * math.pi,
        maximum=2.0 * math.pi,
    ),
    parameter(
        "seabed_toe_depth",
        5.0,
        "m",
        "Sloping sea bed: depth below still water of the flat bed seaward of the toe",
        minimum=0.0,
        maximum=WATER_DEPTH_MAX,
    ),
    parameter(
        "seabed_break_depth",
        -2.0,
        "m",
        "Sloping sea bed: depth where the lower slope changes to the upper slope (negative = "
        "above still water); must be less than seabed_toe_depth",
        minimum=-100.0,
        maximum=WATER_DEPTH_MAX,
    ),
    parameter(
        "seabed_slope_lower",
        1.0 / 12.0,
        "1",
        "Sloping sea bed: tangent of the inclination between toe and break (1/X for 1:X)",
        minimum=0.0,
        maximum=5.0,
        min_exclusive=True,
    ),
    parameter(
        "seabed_slope_upper",
        1.0 / 12.0,
        "1",
        "Sloping sea bed: tangent of the inclination upslope of the break (1/X for 1:X)",
        minimum=0.0,
        maximum=5.0,
    ),
)

#: the parameters of the bilinear slope, unused (and refused when not at their defaults) with a
#: chart
SLOPE_PARAMETER_NAMES = tuple(v.name for v in SOIL_PARAMETERS if v.name.startswith("seabed_"))

SOIL_PARAMETERS += (
    parameter(
        "bathymetry_file",
        "",
        "1",
        "Gridded chart of the sea bed (.xyz text x y z, NetCDF .nc or GeoTIFF .tif; projected "
        "metres, docs/theory.md §5.1) used instead of the bilinear slope (seabed_* "
        "parameters then at their defaults); empty = the bilinear slope",
    ),
    parameter(
        "bathymetry_origin_north",
        0.0,
        "m",
        "Chart y (northing) coordinate of the earth frame's origin (north = y - this)",
    ),
    parameter(
        "bathymetry_origin_east",
        0.0,
        "m",
        "Chart x (easting) coordinate of the earth frame's origin (east = x - this)",
    ),
    parameter(
        "bathymetry_positive",
        "down",
        "1",
        "Sign of the chart's values: 'down' (depths below still water) or 'up' (elevations, "
        "as GEBCO writes them)",
        choices=("down", "up"),
    ),
)

SOIL_PARAMETER_NAMES = tuple(v.name for v in SOIL_PARAMETERS)


def build_bed(p: Mapping[str, Any]) -> Any:
    """The soft bed's geometry of checked parameters ``p``: the chart of ``bathymetry_file``
    (``ChartBathymetry``), else the bilinear slope (``BilinearSlope``). A chart together with
    slope parameters away from their defaults is refused: one of them would go unused."""
    path = str(p.get("bathymetry_file") or "")
    if not path:
        return BilinearSlope(p)
    defaults = {v.name: v.start for v in SOIL_PARAMETERS}
    for name in SLOPE_PARAMETER_NAMES:
        if name in p and float(p[name]) != float(defaults[name]):
            raise ParameterError(
                name,
                p[name],
                f"its default {defaults[name]:g} with bathymetry_file = {path!r} (the chart "
                "replaces the bilinear slope)",
            )
    from .bathymetry_files import ChartError, read_chart

    try:
        return read_chart(
            path,
            float(p.get("bathymetry_origin_north", 0.0)),
            float(p.get("bathymetry_origin_east", 0.0)),
            str(p.get("bathymetry_positive", "down")),
        )
    except ChartError as error:
        raise ParameterError("bathymetry_file", path, "a usable chart", reason=str(error)) from None


def engelund_permeability(
    grain_diameter: float, void_ratio: float, alpha: float, viscosity: float
) -> float:
    """Darcy permeability k = e^2 (1+e)/alpha * g d^2/nu_w [m/s] (Pedersen 1994 eq. 2)."""
    e = void_ratio
    return e * e * (1.0 + e) / alpha * GRAVITY * grain_diameter**2 / viscosity


def engelund_nonlinear_factor(grain_diameter: float, void_ratio: float, beta: float) -> float:
    """Engelund's b = beta (1+e)^2/e^3 * 1/(g d) [s/m] (Pedersen 1994 eq. 3)."""
    e = void_ratio
    return beta * (1.0 + e) ** 2 / e**3 / (GRAVITY * grain_diameter)


def cavitation_suction(depth: Any, rho_g: float) -> Any:
    """Largest pore-water suction before cavitation, p_atm - p_v + rho_w g z [Pa], at ``depth``
    z below still water [m] (clipped at 0); ``rho_g`` = rho_w g of the pore water [N/m3]."""
    return ATMOSPHERIC_PRESSURE - WATER_VAPOUR_PRESSURE + rho_g * np.maximum(depth, 0.0)


def rankine_passive_coefficient(friction_angle: float) -> float:
    """K_p = tan^2(45 deg + phi/2): smooth vertical wall, horizontal surface (Rankine 1857)."""
    return math.tan(0.25 * math.pi + 0.5 * friction_angle) ** 2


def vesic_bearing_factor(friction_angle: float) -> float:
    """N_gamma = 2 (N_q + 1) tan phi, N_q = e^(pi tan phi) tan^2(45 + phi/2) (Vesic 1973)."""
    t = math.tan(friction_angle)
    n_q = math.exp(math.pi * t) * math.tan(0.25 * math.pi + 0.5 * friction_angle) ** 2
    return 2.0 * (n_q + 1.0) * t


def buried_part(
    h: np.ndarray, x: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The part of each triangle below the bed, exactly, for a depth linear over the triangle.

    ``h``, ``x``, ``y``: (3, m) depth below the bed [m] and body x, y [m] of corner k of each
    triangle in row k (corners as rows: the reductions over the corners then run along
    contiguous rows; numpy's reductions over 3 columns cost about 10x as much); every triangle
    has a corner with h > 0. Returns (``fraction`` of the area buried, its body-x extent
    ``x_lo, x_hi``, body-y extent ``y_lo, y_hi``, ``mean_depth`` of the buried part). The
    buried part is the polygon of the buried corners and the edge points where h = 0
    (docs/theory.md §5.2); its area fraction is c²/((c-a)(c-b)) with one corner buried and
    1 - a²/((a-b)(a-c)) with two, for the sorted depths a <= b <= c.
    """
    h0, h1, h2 = h
    a = np.minimum(np.minimum(h0, h1), h2)
    c = np.maximum(np.maximum(h0, h1), h2)
    b = h0 + h1 + h2 - a - c
    mean_all = (a + b + c) / 3.0
    two_buried = b > 0.0
    # the branches are evaluated everywhere and selected; 0/0 in unselected ones is harmless
    with np.errstate(divide="ignore", invalid="ignore"):
        one = c * c / ((c - a) * (c - b))  # only the deepest corner buried
        cut = a * a / ((a - b) * (a - c))  # share of the area above the bed, two buried
        mean_two = (mean_all - cut * a / 3.0) / (1.0 - cut)
    fraction = np.where(a >= 0.0, 1.0, np.where(two_buried, 1.0 - cut, one))
    mean_depth = np.where(a >= 0.0, mean_all, np.where(two_buried, mean_two, c / 3.0))
    # extent: the buried corners and the points where an edge (k, k+1) crosses the bed; a
    # candidate that does not exist is replaced by the deepest corner, which always exists
    h_next = h[_NEXT_CORNER]
    buried = h >= 0.0
    crossing = h * h_next < 0.0
    t = h / np.where(crossing, h - h_next, 1.0)
    deepest = np.argmax(h, axis=0)
    columns = np.arange(h.shape[1])
    extents = []
    for v in (x, y):
        vd = v[deepest, columns]
        points = np.concatenate(
            (np.where(buried, v, vd), np.where(crossing, v + t * (v[_NEXT_CORNER] - v), vd))
        )
        extents += [points.min(axis=0), points.max(axis=0)]
    x_lo, x_hi, y_lo, y_hi = extents
    return fraction, x_lo, x_hi, y_lo, y_hi, mean_depth


def _panel_dot(a: np.ndarray, b: np.ndarray) -> Any:
    """``a @ b`` of two per-panel vectors, summed over chunks of at most ``DOT_CHUNK`` panels
    (``a @ b`` itself, bit for bit, up to that many): every BLAS call stays on one thread."""
    n = a.shape[0]
    if n <= DOT_CHUNK:
        return a @ b
    total = a[:DOT_CHUNK] @ b[:DOT_CHUNK]
    for s in range(DOT_CHUNK, n, DOT_CHUNK):
        total += a[s : s + DOT_CHUNK] @ b[s : s + DOT_CHUNK]
    return total


def _cross_into(
    rx: np.ndarray, ry: np.ndarray, rz: np.ndarray, b: np.ndarray, c: np.ndarray
) -> None:
    """Cross products r x b into ``c``: ``b`` and ``c`` hold the x, y, z components (``b[0]``,
    ``b[1]``, ``b[2]``), r is given by its components ``rx, ry, rz`` (broadcast against
    ``b[0]``). The operations of ``np.cross`` in its order (the same bits), without its axis
    handling and copies, which cost more than the arithmetic on a few thousand panels."""
    b0, b1, b2 = b
    tmp = ry * b2
    np.multiply(rz, b1, out=c[0])
    np.subtract(tmp, c[0], out=c[0])
    np.multiply(rz, b0, out=tmp)
    np.multiply(rx, b2, out=c[1])
    np.subtract(tmp, c[1], out=c[1])
    np.multiply(rx, b1, out=tmp)
    np.multiply(ry, b0, out=c[2])
    np.subtract(tmp, c[2], out=c[2])


def shape_factor(contact_width: float, contact_length: float) -> float:
    """s_gamma = 1 - 0.4 B/L with B <= L (Pedersen 1994 after eq. 14), >= 0.6."""
    if contact_width <= 0.0 or contact_length <= 0.0:
        return 1.0
    ratio = min(contact_width, contact_length) / max(contact_width, contact_length)
    return 1.0 - 0.4 * ratio


class PanelMesh(Protocol):
    """What the soil model needs of a hull mesh (``fmus.common.hull_mesh.HullMesh`` has it)."""

    vertices: np.ndarray
    triangles: np.ndarray
    centroids: np.ndarray
    normals: np.ndarray
    areas: np.ndarray


def _read_only(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


class SoilPanels:
    """The per-panel tables of ``SoftSeabed`` on one hull, read-only (instances on the same hull
    share them; each keeps its own history): panels reordered by body-x strip, counted from the
    forward end, then by height inside a strip, so strips and cull blocks are contiguous.

    ``panel_table`` (m, 12): centroid x y z, then the corner offsets from it x0 y0 z0 x1 y1 z1
    x2 y2 z2 (one gather per evaluate); ``normals`` (m, 3), ``areas``, ``strip`` (index of the
    panel's strip), ``order`` (internal index -> mesh panel index); the cull boxes of blocks of
    ``CULL_BLOCK`` panels and of super-blocks of ``CULL_SUPER`` blocks (centre, half extent with
    a relative and an absolute margin, first and end index). ``save`` / ``load`` write and read
    them as ``.npy`` files; ``load`` maps them from the file, so a run reads from disk only the
    pages of the panels it touches, not the whole hull.
    """

    ARRAYS = ("panel_table", "normals", "areas", "strip", "order")
    BLOCKS = (
        "block_centre",
        "block_half",
        "block_start",
        "block_stop",
        "super_centre",
        "super_half",
        "super_start",
        "super_stop",
    )

    def __init__(self, arrays: Mapping[str, np.ndarray], strip_length: float) -> None:
        for name in self.ARRAYS + self.BLOCKS:
            setattr(self, name, _read_only(arrays[name]))
        self.strip_length = float(strip_length)
        self.n_panels = int(self.panel_table.shape[0])

    @classmethod
    def from_mesh(cls, mesh: PanelMesh, parameters: Mapping[str, Any]) -> SoilPanels:
        """The tables of ``mesh`` with the ``soil_strip_length`` of checked ``parameters``
        (NaN = 3 median panel lengths, at least 1/400 of the mesh length)."""
        return cls._build(
            mesh.vertices,
            mesh.triangles,
            lambda rows: (mesh.areas[rows], mesh.normals[rows], mesh.centroids[rows]),
            parameters,
        )

    @classmethod
    def from_corners(
        cls, vertices: np.ndarray, triangles: np.ndarray, parameters: Mapping[str, Any]
    ) -> SoilPanels:
        """The tables ``from_mesh`` gives for ``HullMesh(vertices, triangles)``, the same bits,
        with each panel's area, normal and centroid computed when its rows are written
        (``hull_mesh.panel_geometry``): the mesh's own (33 MiB on a 600k-panel hull) are
        never held beside the tables."""
        return cls._build(
            vertices, triangles, lambda rows: panel_geometry(vertices, triangles[rows]), parameters
        )

    @classmethod
    def _build(
        cls,
        vertices: np.ndarray,
        triangles: np.ndarray,
        geometry: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]],
        parameters: Mapping[str, Any],
    ) -> SoilPanels:
        """The tables from the corners and ``geometry(rows)`` = (areas, normals, centroids)
        of the mesh panels ``rows``, written in passes of ``TABLE_CHUNK`` panels (rounded down to
        whole ``CULL_BLOCK`` blocks, so every cull block lies in one pass): whole-array passes held
        (m, 3, 3) temporaries of 41 MiB each on the examples' 600k-panel hull."""
        vertices = np.asarray(vertices, dtype=float)
        triangles = np.asarray(triangles)
        n_panels = len(triangles)
        x_lo, x_hi = np.empty(n_panels), np.empty(n_panels)
        centre_x, centre_z = np.empty(n_panels), np.empty(n_panels)
        for lo in range(0, n_panels, TABLE_CHUNK):
            rows = slice(lo, min(lo + TABLE_CHUNK, n_panels))
            x_corner = vertices[triangles[rows], 0]  # (k, 3) body x of the corners
            x_lo[rows], x_hi[rows] = x_corner.min(axis=1), x_corner.max(axis=1)
            centroid = geometry(rows)[2]
            centre_x[rows], centre_z[rows] = centroid[:, 0], centroid[:, 2]
        x_min, x_max = float(vertices[:, 0].min()), float(vertices[:, 0].max())
        strip = parameters["soil_strip_length"]
        if math.isnan(float(strip)):
            strip = max(3.0 * float(np.median(x_hi - x_lo)), (x_max - x_min) / 400.0)
        strip_length = float(strip)
        del x_lo, x_hi
        # strips counted from the forward end, where a grounding bow meets the bed: the stem's
        # strip then always spans the same length aft of the stem, whatever the mesh (counted
        # from the aft end, its length was the remainder of the hull length, a mesh artefact)
        strip_of = np.floor((x_max - centre_x) / strip_length)
        # order: by strip, then by height inside the strip, so consecutive panels are close
        order = np.lexsort((centre_z, strip_of))
        del centre_x, centre_z
        a: dict[str, np.ndarray] = {"order": order}  # internal index -> mesh panel index
        _, strip_index = np.unique(strip_of[order], return_inverse=True)
        a["strip"] = strip_index.astype(np.intp)
        del strip_of, strip_index
        normals, areas = np.empty((n_panels, 3)), np.empty(n_panels)
        table = np.empty((n_panels, 12))
        # cull blocks: runs of CULL_BLOCK consecutive panels with their body-frame bounding box
        n_b = (n_panels + CULL_BLOCK - 1) // CULL_BLOCK
        starts = np.arange(n_b) * CULL_BLOCK
        lo_box, hi_box = np.empty((n_b, 3)), np.empty((n_b, 3))
        chunk = max(TABLE_CHUNK // CULL_BLOCK, 1) * CULL_BLOCK  # whole cull blocks per pass
        for first in range(0, n_panels, chunk):
            part = slice(first, min(first + chunk, n_panels))
            rows = order[part]
            areas[part], normals[part], table[part, 0:3] = geometry(rows)
            corner = vertices[triangles[rows]]  # (k, 3, 3), internal order
            blocks = slice(first // CULL_BLOCK, (part.stop + CULL_BLOCK - 1) // CULL_BLOCK)
            local = starts[blocks] - first
            lo_box[blocks] = np.minimum.reduceat(corner.min(axis=1), local, axis=0)
            hi_box[blocks] = np.maximum.reduceat(corner.max(axis=1), local, axis=0)
            np.subtract(corner, table[part, None, 0:3], out=corner)  # now the offsets
            table[part, 3:12] = corner.reshape(-1, 9)
        a["normals"], a["areas"], a["panel_table"] = normals, areas, table
        a["block_centre"] = 0.5 * (lo_box + hi_box)
        a["block_half"] = 0.5 * (hi_box - lo_box) * (1.0 + 1e-9) + 1e-9
        a["block_start"] = starts
        a["block_stop"] = np.minimum(starts + CULL_BLOCK, n_panels)
        # super-blocks: runs of CULL_SUPER blocks, each box enclosing its blocks' boxes
        super_starts = np.arange(0, n_b, CULL_SUPER)
        s_lo = np.minimum.reduceat(lo_box, super_starts, axis=0)
        s_hi = np.maximum.reduceat(hi_box, super_starts, axis=0)
        a["super_centre"] = 0.5 * (s_lo + s_hi)
        a["super_half"] = 0.5 * (s_hi - s_lo) * (1.0 + 1e-9) + 1e-9
        a["super_start"] = super_starts
        a["super_stop"] = np.minimum(super_starts + CULL_SUPER, n_b)
        return cls(a, strip_length)

    def save(self, folder: Path) -> None:
        """Write the tables as ``<name>.npy`` files into the new folder ``folder``, atomically
        (``fmus.common.cache.save_arrays``)."""
        arrays = {name: getattr(self, name) for name in self.ARRAYS + self.BLOCKS}
        arrays["strip_length"] = np.array(self.strip_length)
        save_arrays(folder, arrays)

    @classmethod
    def load(cls, folder: Path) -> SoilPanels:
        """The tables ``save`` wrote into ``folder``, mapped from the files (read-only). Raises
        OSError or ValueError for a missing, short or inconsistent file."""
        arrays = load_arrays(folder, cls.ARRAYS + cls.BLOCKS, mapped=True)
        m = arrays["panel_table"].shape
        if (
            len(m) != 2
            or m[1] != 12
            or arrays["normals"].shape != (m[0], 3)
            or any(arrays[k].shape != (m[0],) for k in ("areas", "strip", "order"))
            or arrays["block_stop"][-1] != m[0]
        ):
            raise ValueError(f"inconsistent soil panel tables in {folder}")
        strip_length = float(np.load(folder / "strip_length.npy", allow_pickle=False))
        return cls(arrays, strip_length)


class SoftSeabed:
    """Pedersen's soil reaction on a hull panel mesh resting on / ploughing a sloping sand bed.

    ``parameters``: a mapping holding (at least the non-default of) ``SOIL_PARAMETERS``; other
    keys (the rest of the Seabed FMU's parameters) are ignored; values are range-checked here
    too, so a direct-mode caller gets the same ``ParameterError`` as the FMU.
    ``mesh``: closed hull mesh in the body frame with outward normals, or its ``SoilPanels``
    (built for the same ``soil_strip_length``; shared by instances, which keep their own history).
    """

    def __init__(self, parameters: Mapping[str, Any], mesh: PanelMesh | SoilPanels) -> None:
        given = {k: parameters[k] for k in SOIL_PARAMETER_NAMES if k in parameters}
        p = check_parameters(SOIL_PARAMETERS, given)
        self.parameters = p
        self.bed = build_bed(p)
        alpha, beta = GRAIN_SHAPES[p["soil_grain_shape"]]
        e = float(p["soil_void_ratio"])
        d = float(p["soil_grain_diameter"])
        nu_w = float(p["soil_pore_water_viscosity"])
        self.rho_w = float(p["soil_pore_water_density"])
        k = p["soil_permeability"]
        self.permeability = (
            engelund_permeability(d, e, alpha, nu_w) if math.isnan(float(k)) else float(k)
        )
        self.nonlinear_factor = engelund_nonlinear_factor(d, e, beta)
        #: rho_w (1+e)/e: apparent density of the pore water accelerated through the skeleton
        self.pore_inertia = self.rho_w * (1.0 + e) / e
        self.gamma = float(p["soil_submerged_unit_weight"])
        phi = float(p["soil_friction_angle"])
        self.k_gamma = rankine_passive_coefficient(phi)
        self.n_gamma = vesic_bearing_factor(phi)
        self.tan_phi = math.tan(phi)
        self.mu = float(p["steel_soil_friction"])
        self.mobilisation = float(p["soil_mobilisation_fraction"])
        self.v_reg = float(p["soil_regularisation_velocity"])
        self.pore_drive = p["soil_pore_pressure_drive"]
        self.own_flow_velocity = p["soil_engelund_velocity"] == "own_flow"
        self.cavitation_limit = p["soil_dilatancy_suction_limit"] == "cavitation"
        psi = float(p["soil_dilation_angle"])
        if math.isnan(psi):  # Bolton (1986): phi_peak = phi_cv + 0.8 psi, phi_cv = 32 deg
            psi = max(phi - CRITICAL_STATE_FRICTION_ANGLE, 0.0) / 0.8
        self.dilation_angle = psi
        self.tan_dilation = math.tan(psi)
        self.rho_g = self.rho_w * GRAVITY

        # --- per-panel data (``SoilPanels``): shared, read-only; the history is our own ------
        panels = mesh if isinstance(mesh, SoilPanels) else SoilPanels.from_mesh(mesh, p)
        self.panels = panels
        self.strip_length = panels.strip_length
        self.n_panels = panels.n_panels
        for name in SoilPanels.ARRAYS + SoilPanels.BLOCKS:
            setattr(self, name, getattr(panels, name))
        #: last pose, its contact and its super-block gap bounds (the commit re-reads the pose
        #: its step ended on; the clearance out of contact reuses the bounds)
        self._last_pose: tuple[np.ndarray, np.ndarray, dict[str, Any] | None, np.ndarray] | None = (
            None
        )
        #: plastic offset U_p of each panel (internal order) of the bearing loading law [m]
        self.plastic = np.zeros(self.n_panels)
        #: the last reaction and what it was computed from (a ``velocity_jacobian`` at the pose
        #: of the last evaluate reuses it); the history's version, counted up by every commit
        self._last_reaction: tuple[Any, ...] | None = None
        self._history_version = 0

    @property
    def centroids(self) -> np.ndarray:
        """Panel centroids (internal order, body frame), (m, 3): a view of the panel table."""
        return self.panel_table[:, 0:3]

    @property
    def offsets(self) -> np.ndarray:
        """Corner offsets from the centroid (internal order), (m, 9): a view of the table."""
        return self.panel_table[:, 3:12]

    # --- geometry of the contact --------------------------------------------------------
    def _gap_lower_bound(
        self, centre: np.ndarray, half: np.ndarray, r: np.ndarray, position: np.ndarray
    ) -> np.ndarray:
        """Lower bound of the vertical gap between the bed and any point of each body-frame
        box at a pose: the bed under the box centre less the steepest slope times the box's
        upslope half-extent, minus the box's lowest point. Conservative: a box whose bound is
        positive holds no point below the bed (the contact cull keeps the boxes below 0)."""
        bed = self.bed
        bc = centre @ r.T
        bc += position
        he = half @ np.abs(r).T
        return bed.depth_lower_bound(bc[:, 0], bc[:, 1], he[:, 0], he[:, 1]) - (bc[:, 2] + he[:, 2])

    def _corner_gap(self, panels: np.ndarray, r: np.ndarray, position: np.ndarray) -> float:
        """Smallest vertical gap between the bed and the corners of ``panels`` (exact)."""
        table = self.panel_table[panels]
        bed = self.bed
        gap = math.inf
        for k in range(3):
            corner = table[:, 0:3] + table[:, 3 + 3 * k : 6 + 3 * k]
            earth = corner @ r.T
            earth += position
            gap = min(gap, float(np.min(bed.depth(earth[:, 0], earth[:, 1]) - earth[:, 2])))
        return gap

    def clearance(self, rotation: np.ndarray, position_earth: np.ndarray, cap: float) -> float:
        """Smallest vertical gap [m] between the hull (every panel corner) and the bed at a
        pose, in [0, ``cap``]: 0 in contact. Branch and bound over the cull boxes: the
        super-block with the smallest lower bound gives an exact upper bound, and only the
        boxes whose lower bound is below it are searched, so a pose costs a few thousand
        corners instead of every vertex of the hull."""
        r = np.asarray(rotation, float)
        position = np.asarray(position_earth, float)
        bound = self._super_bound(r, position)
        first = int(np.argmin(bound))
        if bound[first] >= cap:
            return cap
        panels = np.arange(
            self.block_start[self.super_start[first]], self.block_stop[self.super_stop[first] - 1]
        )
        best = min(self._corner_gap(panels, r, position), cap)
        supers = np.flatnonzero(bound < best)
        blocks = self._ranges(self.super_start[supers], self.super_stop[supers])
        block_bound = self._gap_lower_bound(
            self.block_centre[blocks], self.block_half[blocks], r, position
        )
        blocks = blocks[block_bound < best]
        if blocks.size:
            panels = self._ranges(self.block_start[blocks], self.block_stop[blocks])
            best = min(best, self._corner_gap(panels, r, position))
        return max(best, 0.0)

    @staticmethod
    def _ranges(start: np.ndarray, stop: np.ndarray) -> np.ndarray:
        """Concatenation of arange(start[i], stop[i]) over i, ascending if the ranges are."""
        counts = stop - start
        offsets = np.repeat(start - np.cumsum(counts) + counts, counts)
        return offsets + np.arange(int(counts.sum()))

    def _is_last_pose(self, r: np.ndarray, position: np.ndarray) -> bool:
        last = self._last_pose
        return last is not None and np.array_equal(last[0], r) and np.array_equal(last[1], position)

    def _super_bound(self, r: np.ndarray, position: np.ndarray) -> np.ndarray:
        """Gap lower bounds of the super-blocks at a pose (those of the last pose kept)."""
        if self._is_last_pose(r, position):
            return self._last_pose[3]
        return self._gap_lower_bound(self.super_centre, self.super_half, r, position)

    def _contact(self, r: np.ndarray, position: np.ndarray) -> dict[str, Any] | None:
        """Buried panels and their depths at a pose; None when nothing is below the bed."""
        if self._is_last_pose(r, position):
            return self._last_pose[2]  # the same pose again (commit, or the clearance)
        bound = self._gap_lower_bound(self.super_centre, self.super_half, r, position)
        geo = self._contact_at(r, position, bound)
        self._last_pose = (r.copy(), position.copy(), geo, bound)
        return geo

    def _contact_at(
        self, r: np.ndarray, position: np.ndarray, super_bound: np.ndarray
    ) -> dict[str, Any] | None:
        bed = self.bed
        # two-level cull: super-blocks, then the blocks inside the ones near the bed
        near_super = np.flatnonzero(super_bound < 0.0)
        if near_super.size == 0:
            return None
        blocks = self._ranges(self.super_start[near_super], self.super_stop[near_super])
        bound = self._gap_lower_bound(
            self.block_centre[blocks], self.block_half[blocks], r, position
        )
        near = blocks[bound < 0.0]
        if near.size == 0:
            return None
        cand = self._ranges(self.block_start[near], self.block_stop[near])
        table = self.panel_table[cand]
        cx, cy, cz = table[:, 0], table[:, 1], table[:, 2]
        en = r[0, 0] * cx + r[0, 1] * cy + r[0, 2] * cz + position[0]
        ee = r[1, 0] * cx + r[1, 1] * cy + r[1, 2] * cz + position[1]
        ed = r[2, 0] * cx + r[2, 1] * cy + r[2, 2] * cz + position[2]
        h_vert = ed - bed.depth(en, ee)
        # vertical extent of each panel about its centroid (earth z of the corner offsets)
        r20, r21, r22 = r[2]
        dz0 = table[:, 3] * r20 + table[:, 4] * r21 + table[:, 5] * r22
        dz1 = table[:, 6] * r20 + table[:, 7] * r21 + table[:, 8] * r22
        dz2 = table[:, 9] * r20 + table[:, 10] * r21 + table[:, 11] * r22
        h_low = h_vert + np.maximum(np.maximum(dz0, dz1), dz2)  # deepest corner below the bed
        sel = np.flatnonzero(h_low > 0.0)
        if sel.size == 0:
            return None
        idx = cand[sel]
        h_vert = h_vert[sel]
        h_low = h_low[sel]
        # the buried part of each panel, exactly (bed level under the centroid, plane panel):
        # area fraction, body-x/y extent and mean depth; continuous in the pose, and free of
        # the whole-panel overshoot that made the strip widths converge only as O(panel size)
        rows = table[sel].T  # (12, m): centroid x y z, then x y z of the three corner offsets
        corner_h = np.vstack((dz0[sel], dz1[sel], dz2[sel]))
        corner_h += h_vert
        corner_x = rows[3:12:3] + rows[0]
        corner_y = rows[4:12:3] + rows[1]
        buried, x_lo, x_hi, y_lo, y_hi, mean_depth = buried_part(corner_h, corner_x, corner_y)
        # rows R^T n_bed, outward (into water), and the cosine of the bed's inclination
        bed_normal_body, cos_incl = bed.normal_in_body(en[sel], ee[sel], r)
        n = self.normals[idx]
        # cosine between the hull outward normal and the direction into the soil
        into_soil = -(
            n[:, 0] * bed_normal_body[:, 0]
            + n[:, 1] * bed_normal_body[:, 1]
            + n[:, 2] * bed_normal_body[:, 2]
        )
        strips = self.strip[idx]
        change = np.flatnonzero(strips[1:] != strips[:-1]) + 1
        starts = np.concatenate((_ZERO_INDEX, change))
        counts = np.concatenate((change, (strips.size,))) - starts
        width = np.repeat(
            np.maximum.reduceat(y_hi, starts) - np.minimum.reduceat(y_lo, starts), counts
        )
        bottom = into_soil >= BOTTOM_CONE_COS
        width_bottom = np.zeros(idx.size)
        if bottom.any():
            width_bottom[bottom] = self._strip_extent(strips[bottom], y_lo[bottom], y_hi[bottom])
        tan_beta = np.sqrt(np.maximum(1.0 - cos_incl * cos_incl, 0.0)) / cos_incl
        # burial depth of each strip (deepest corner, normal to the bed): the drainage path of
        # pore water pushed ahead of a ploughing face to the free soil surface
        burial = np.repeat(np.maximum.reduceat(h_low * cos_incl, starts), counts)
        return {
            "idx": idx,
            # depth below still water of the buried part (bed level + its mean depth below it)
            "depth": ed[sel] - h_vert + mean_depth,
            "h_vert": mean_depth,
            "h_low": h_low,
            "buried": buried,
            "depth_normal": mean_depth * cos_incl,
            "normals": n,
            "width": width,
            "burial": burial,
            "width_bottom": width_bottom,
            "bottom": bottom,
            "into_soil": into_soil,
            "bed_normal_body": bed_normal_body,
            "b_max": float(width.max()),
            "l_max": float(x_hi.max() - x_lo.min()),
            "tan_beta": tan_beta,
        }

    @staticmethod
    def _strip_extent(strips: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Per panel: extent max(hi) - min(lo) over the panels of its strip (strips sorted)."""
        change = np.flatnonzero(strips[1:] != strips[:-1]) + 1
        starts = np.concatenate((_ZERO_INDEX, change))
        ends = np.concatenate((change, (strips.size,)))
        counts = ends - starts
        extent = np.maximum.reduceat(hi, starts) - np.minimum.reduceat(lo, starts)
        return np.repeat(extent, counts)

    # --- reaction ----------------------------------------------------------------------
    def _reaction(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> tuple[dict[str, Any] | None, dict[str, Any]]:
        geo = self._contact(np.asarray(rotation, float), np.asarray(position_earth, float))
        if geo is None:
            return None, {}
        last = self._last_reaction
        if (
            last is not None
            and last[0] is geo
            and np.array_equal(last[2], nu)
            and np.array_equal(last[3], nu_dot)
        ):
            if last[1] == self._history_version:
                return geo, last[4]  # the same pose, velocities and history
            # the same pose and velocities after a commit (``velocity_jacobian``): only the
            # bearing's mobilisation depends on the history
            out = self._history_terms(geo, dict(last[4]))
        else:
            out = self._history_terms(geo, self._motion_terms(geo, nu, nu_dot))
        self._last_reaction = (
            geo,
            self._history_version,
            np.array(nu, dtype=float),
            np.array(nu_dot, dtype=float),
            out,
        )
        return geo, out

    def _motion_terms(
        self, geo: dict[str, Any], nu: np.ndarray, nu_dot: np.ndarray
    ) -> dict[str, Any]:
        """The parts of the reaction at a contact that do not depend on the bearing's history:
        the panels' motion, the pore pressure and the stresses but the bearing's mobilisation."""
        idx = geo["idx"]
        n = geo["normals"]
        nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
        rx, ry, rz = (self.panel_table[idx, k] for k in range(3))
        area = self.areas[idx] * geo["buried"]
        u, v, w, p, q, rr = (float(x) for x in nu)
        ud, vd, wd, pd, qd, rd = (float(x) for x in nu_dot)
        # velocity of the hull material point (body frame): v + omega x r
        vx = u + q * rz - rr * ry
        vy = v + rr * rx - p * rz
        vz = w + p * ry - q * rx
        # its acceleration: dv/dt + domega/dt x r + omega x (v + omega x r)
        ax = ud + qd * rz - rd * ry + q * vz - rr * vy
        ay = vd + rd * rx - pd * rz + rr * vx - p * vz
        az = wd + pd * ry - qd * rx + p * vy - q * vx
        v_n = vx * nx + vy * ny + vz * nz

        # pore water (Pedersen eqs. 6, 9, 10); compressive only. Components of the motion
        # into the soil normal to the bed (e = -n_bed): U_b' = v . e, U_b'' = a . e; on the
        # circle the panel's share is (n . e) U_b' = cos(alpha) U_b'
        nb = geo["bed_normal_body"]
        cos_a = geo["into_soil"]
        half_width = 0.5 * geo["width"]
        ub_dot = -(vx * nb[:, 0] + vy * nb[:, 1] + vz * nb[:, 2])
        ub_ddot = -(ax * nb[:, 0] + ay * nb[:, 1] + az * nb[:, 2])
        drive = self.pore_drive
        p_dilatancy = None
        if drive == "bed_normal":
            inflow = np.maximum(ub_dot * cos_a, 0.0)  # local filter velocity into the skeleton
            drag = self.rho_g * (1.0 / self.permeability + self.nonlinear_factor * inflow)
            kappa = (self.pore_inertia * ub_ddot + drag * ub_dot) * cos_a
            kappa[cos_a <= 0.0] = 0.0
            p_pore = half_width * kappa
        else:
            a_n = ax * nx + ay * ny + az * nz
            darcy = self.rho_g / self.permeability
            resistivity = self.rho_g * self.nonlinear_factor
            if drive == "hull_normal" or not self.own_flow_velocity:
                drag = darcy + resistivity * np.maximum(v_n, 0.0)  # b |w_a| at the panel's v_n
            if drive == "hull_normal":
                # the whole normal motion of the hull surface, drainage length B_s/2
                p_pore = half_width * (self.pore_inertia * a_n + drag * v_n)
            else:  # "drainage": B_s/2 for the part normal to the bed (Pedersen), and for the
                # part along the bed (ploughing: the soil moves with the hull, only the dilation
                # of the sheared soil, tan(psi) per unit displacement, draws pore water) the
                # strip's burial depth, the drainage path to the soil surface
                vb, ab = ub_dot * cos_a, ub_ddot * cos_a
                along = self.tan_dilation * np.minimum(geo["burial"], half_width)
                if self.own_flow_velocity:
                    # Engelund's b |w_a| at each flow's own filter velocity: the bed-normal
                    # inflow v_b, and the dilatancy inflow tan(psi) (v_n - v_b) of ploughing
                    drag_bed = darcy + resistivity * np.maximum(vb, 0.0)
                    drag_along = darcy + resistivity * (
                        self.tan_dilation * np.maximum(v_n - vb, 0.0)
                    )
                else:
                    drag_bed = drag_along = drag
                p_dilatancy = along * (self.pore_inertia * (a_n - ab) + drag_along * (v_n - vb))
                if self.cavitation_limit:
                    # a suction cannot exceed the absolute pore pressure: the water cavitates
                    p_dilatancy = np.minimum(
                        p_dilatancy, cavitation_suction(geo["depth"], self.rho_g)
                    )
                p_pore = half_width * (self.pore_inertia * ab + drag_bed * vb) + p_dilatancy
        p_raw = p_pore
        p_pore = np.maximum(p_pore, 0.0)

        # drained rupture: bearing under bottom panels (mobilised in ``_history_terms``),
        # passive pressure on the others
        s_gamma = shape_factor(geo["b_max"], geo["l_max"])
        g_gamma = np.maximum(1.0 - geo["tan_beta"], 0.0) ** 2
        q_max = (0.5 * self.gamma * self.n_gamma * s_gamma) * geo["width_bottom"] * g_gamma
        release = np.minimum(np.maximum(1.0 + v_n / self.v_reg, 0.0), 1.0)
        e_side = (self.gamma * self.k_gamma) * geo["h_vert"] * release
        tx, ty, tz = vx - v_n * nx, vy - v_n * ny, vz - v_n * nz
        return {
            "r": (rx, ry, rz),
            "area": area,
            "p_pore": p_pore,
            "p_dilatancy": p_dilatancy,
            "t": (tx, ty, tz),
            "s_gamma": s_gamma,
            "q_max": q_max,
            "e_side": e_side,
            "slip": np.sqrt(tx * tx + ty * ty + tz * tz + self.v_reg * self.v_reg),
            # for ``velocity_jacobian``
            "v_n": v_n,
            "ub_dot": ub_dot,
            "p_raw": p_raw,
            "release": release,
        }

    def _history_terms(self, geo: dict[str, Any], out: dict[str, Any]) -> dict[str, Any]:
        """``out`` of ``_motion_terms`` completed with what depends on the bearing's history
        (the plastic offsets): the stresses ``sigma``, the panel forces ``f``, ``pa``, ``fric``."""
        compression = geo["depth_normal"] - self.plastic[geo["idx"]]
        yield_distance = self.mobilisation * geo["b_max"]
        mobilised = np.minimum(np.maximum(compression / yield_distance, 0.0), 1.0)
        sigma = np.where(geo["bottom"], out["q_max"] * mobilised, out["e_side"])
        # panel forces on the hull: normal -(p) A n, Coulomb friction against sliding
        pa = (out["p_pore"] + sigma) * out["area"]
        fric = (-self.mu) * pa / out["slip"]
        n = geo["normals"]
        tx, ty, tz = out["t"]
        out["f"] = (fric * tx - pa * n[:, 0], fric * ty - pa * n[:, 1], fric * tz - pa * n[:, 2])
        out["sigma"] = sigma
        out["pa"] = pa
        out["fric"] = fric
        return out

    def evaluate(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, bool]:
        """Soil reaction at a pose; does not change the model state (safe at RK stages).

        ``rotation``: body->earth (``fmus.common.frames.rotation_body_to_earth``);
        ``position_earth``: body origin, NED [m]; ``nu``: (u, v, w, p, q, r) body [m/s, rad/s];
        ``nu_dot``: its time derivative. Returns ``(force_body [N], moment_body [N m] about
        the body origin, penetration [m] (largest vertical depth of a panel corner below the
        sea-bed surface under its centroid), contact_point_body [m] (centroid of the buried
        panel area),
        in_contact)``.
        """
        geo, out = self._reaction(rotation, position_earth, nu, nu_dot)
        if geo is None:
            return np.zeros(3), np.zeros(3), 0.0, np.zeros(3), False
        fx, fy, fz = out["f"]
        rx, ry, rz = out["r"]
        area = out["area"]
        force = np.array((fx.sum(), fy.sum(), fz.sum()))
        dot = _panel_dot
        moment = np.array(
            (dot(ry, fz) - dot(rz, fy), dot(rz, fx) - dot(rx, fz), dot(rx, fy) - dot(ry, fx))
        )
        total_area = area.sum()
        point = np.array((dot(area, rx), dot(area, ry), dot(area, rz))) / total_area
        return force, moment, float(geo["h_low"].max()), point, True

    def velocity_jacobian(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> np.ndarray:
        """C = -d(force, moment)/d(nu) of ``evaluate`` at a pose (6 x 6, rows Fx Fy Fz Mx My
        Mz, columns u v w p q r; no state change): the soil reaction's damping, for a
        ship that integrates it implicitly (docs/theory.md §5.5). Analytic in the velocity
        terms: the pore pressure's Darcy and Engelund terms (every drive and option), the
        side pressure's release, Coulomb friction; the acceleration terms (the added-mass
        analogy's and the omega x v_i of a_i) are left out, as are the switches (a panel whose
        pore pressure is clipped at 0 contributes no pore derivative). Zero out of contact."""
        geo, out = self._reaction(rotation, position_earth, nu, nu_dot)
        if geo is None:
            return np.zeros((6, 6))
        n = geo["normals"]
        e = -geo["bed_normal_body"]  # into the soil
        cos_a = geo["into_soil"]
        half_width = 0.5 * geo["width"]
        v_n, ub_dot = out["v_n"], out["ub_dot"]
        darcy = self.rho_g / self.permeability
        resistivity = self.rho_g * self.nonlinear_factor
        # d p_pore / d v_i = alpha n + beta e (p is linear in v_n = n.v_i and U_b' = e.v_i,
        # apart from Engelund's b |w_a| w_a)
        drive = self.pore_drive
        if drive == "bed_normal":
            inflow = ub_dot * cos_a
            drag = darcy + resistivity * np.maximum(inflow, 0.0)
            beta = half_width * cos_a * (drag + resistivity * np.maximum(inflow, 0.0))
            beta[cos_a <= 0.0] = 0.0
            alpha = np.zeros_like(beta)
        elif drive == "hull_normal":
            engelund = resistivity * np.maximum(v_n, 0.0)
            alpha = half_width * (darcy + 2.0 * engelund)
            beta = np.zeros_like(alpha)
        else:
            vb = ub_dot * cos_a
            along = self.tan_dilation * np.minimum(geo["burial"], half_width)
            if self.own_flow_velocity:
                bed = half_width * (darcy + 2.0 * resistivity * np.maximum(vb, 0.0))
                slip = self.tan_dilation * np.maximum(v_n - vb, 0.0)
                plough = along * (darcy + 2.0 * resistivity * slip)
                d_bed_n = np.zeros_like(bed)
                d_plough_n = np.zeros_like(plough)
            else:  # one Engelund factor at the panel's v_n, d(b max(v_n, 0))/dv = b n
                engelund = resistivity * np.maximum(v_n, 0.0)
                bed = half_width * (darcy + engelund)
                plough = along * (darcy + engelund)
                d_bed_n = half_width * vb * resistivity * (v_n > 0.0)
                d_plough_n = along * (v_n - vb) * resistivity * (v_n > 0.0)
            if self.cavitation_limit:  # a capped ploughing term does not vary
                p_dil = out["p_dilatancy"]
                capped = p_dil >= cavitation_suction(geo["depth"], self.rho_g)
                plough = np.where(capped, 0.0, plough)
                d_plough_n = np.where(capped, 0.0, d_plough_n)
            # term 1: bed * v_b, v_b = cos_a e.v; term 2: plough * (v_n - v_b)
            alpha = plough + d_bed_n + d_plough_n
            beta = (bed - plough) * cos_a
        loaded = out["p_raw"] > 0.0
        alpha = np.where(loaded, alpha, 0.0)
        beta = np.where(loaded, beta, 0.0)
        # side pressure released over v_n in (-v_reg, 0): d sigma/d v_n = gamma K h / v_reg
        release = out["release"]
        side_rate = (self.gamma * self.k_gamma / self.v_reg) * geo["h_vert"]
        alpha = alpha + np.where(~geo["bottom"] & (release > 0.0) & (release < 1.0), side_rate, 0.0)
        area = out["area"]
        # g = d(pa)/d(v_i), the panel's total normal force
        g = (area * alpha)[:, None] * n + (area * beta)[:, None] * e
        t = np.stack(out["t"], axis=1)
        inv_s = 1.0 / np.sqrt(np.einsum("ij,ij->i", t, t) + self.v_reg * self.v_reg)
        fric = out["fric"]  # -mu pa / S
        # per panel d f_i/d v_i = -(n + mu t/S) g^T + k t t^T + fric (I - n n^T), k = mu pa/S^3;
        # v_i = v + omega x r_i, so d v_i/d omega = -[r_i]x and x^T (-[r]x) = (r x x)^T, and
        # the moments r_i x f_i take [r_i]x on the left; every sum is a 3 x 3 product
        lead = n + (self.mu * inv_s)[:, None] * t
        kt = (self.mu * out["pa"] * inv_s**3)[:, None] * t
        fn = fric[:, None] * n
        r = np.stack(out["r"], axis=1)
        # the three pairs of factors (lead, g), (kt, t), (fn, n), each vector beside its moment
        # r x (.): the 3 x 3 products of a pair are the blocks of one 6 x 6 product
        # (rows: the panels along the last axis, contiguous, for the thousands of a ship at rest)
        w = np.empty((6, 6, n.shape[0]))
        for k, x in enumerate((lead, kt, fn, g, t, n)):
            w[k, 0:3] = x.T
        _cross_into(*out["r"], w[:, 0:3].transpose(1, 0, 2), w[:, 3:6].transpose(1, 0, 2))
        p1, p2, p3 = (w[k] @ w[k + 3].T for k in range(3))
        fr = fric @ r
        fr_cross = np.array(((0.0, -fr[2], fr[1]), (fr[2], 0.0, -fr[0]), (-fr[1], fr[0], 0.0)))
        c = -p1 + p2
        c[0:3, 0:3] += fric.sum() * np.eye(3)
        c[0:3, 3:6] -= fr_cross
        c[3:6, 0:3] += fr_cross
        c[3:6, 3:6] += _panel_dot(fric, np.einsum("ij,ij->i", r, r)) * np.eye(3)
        c[3:6, 3:6] -= (fric[:, None] * r).T @ r
        c -= p3
        return -c

    def components(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> dict[str, Any]:
        """Breakdown of the reaction (body frame, N): ``pore``, ``drained`` (effective normal
        stresses), ``friction``, ``total``; plus ``contact_width`` (B_max), ``contact_length``
        (L_max), ``shape_factor`` and ``n_panels`` in contact. For tests and post-processing."""
        geo, out = self._reaction(rotation, position_earth, nu, nu_dot)
        if geo is None:
            zero = np.zeros(3)
            return {"pore": zero, "drained": zero, "friction": zero, "total": zero, "n_panels": 0}
        n = geo["normals"]
        pore = -(out["p_pore"] * out["area"]) @ n
        drained = -(out["sigma"] * out["area"]) @ n
        fric = out["fric"]
        friction = np.array([(fric * t).sum() for t in out["t"]])
        return {
            "pore": pore,
            "drained": drained,
            "friction": friction,
            "total": pore + drained + friction,
            "contact_width": geo["b_max"],
            "contact_length": geo["l_max"],
            "shape_factor": out["s_gamma"],
            "n_panels": int(geo["idx"].size),
        }

    def panel_pressures(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
    ) -> dict[str, np.ndarray]:
        """Per buried panel: ``pore`` normal pressure [Pa] with its ``dilatancy`` (ploughing)
        term of the 'drainage' drive (before the compressive-only clip), ``drained`` pressure
        [Pa], loaded ``area``
        [m2] (buried fraction), ``depth`` of the buried part below still water [m] (the
        centroid, or the bed under it when the centroid is above the bed) and outward unit
        ``normal`` (body frame). For diagnostics."""
        geo, out = self._reaction(rotation, position_earth, nu, nu_dot)
        if geo is None:
            empty = np.zeros(0)
            return {"pore": empty, "dilatancy": empty, "drained": empty, "area": empty,
                    "depth": empty, "normal": np.zeros((0, 3))}  # fmt: skip
        dilatancy = out["p_dilatancy"]
        return {
            "pore": out["p_pore"],
            "dilatancy": np.zeros(geo["idx"].size) if dilatancy is None else dilatancy,
            "drained": out["sigma"],
            "area": out["area"],
            "depth": geo["depth"],
            "normal": geo["normals"],
        }

    def commit(
        self,
        rotation: np.ndarray,
        position_earth: np.ndarray,
        nu: np.ndarray,
        nu_dot: np.ndarray,
        dt: float,
    ) -> None:
        """Accept the pose at the end of a step: advance the bearing loading/unloading history.

        A bottom panel compressed by more than the mobilisation distance delta*B_max beyond its
        plastic offset flows plastically: the offset follows (U_p = U_b - delta B_max), so the
        bearing stays at q_max while it penetrates and unloads linearly over delta B_max when it
        rises. Velocities and ``dt`` are accepted for interface stability (no rate history).
        """
        geo = self._contact(np.asarray(rotation, float), np.asarray(position_earth, float))
        if geo is None:
            return
        idx = geo["idx"][geo["bottom"]]
        depth = geo["depth_normal"][geo["bottom"]]
        yield_distance = self.mobilisation * geo["b_max"]
        excess = depth - self.plastic[idx] - yield_distance
        flowing = excess > 0.0
        if flowing.any():  # otherwise the history, and so the reaction, is unchanged
            self.plastic[idx[flowing]] = depth[flowing] - yield_distance
            self._history_version += 1

    # --- state -------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """JSON-safe history: plastic offsets of the panels that have yielded (mesh indices)."""
        nz = np.flatnonzero(self.plastic != 0.0)
        return {
            "plastic_panel": self.order[nz].tolist(),
            "plastic_offset": self.plastic[nz].tolist(),
        }

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore exactly what ``get_state`` returned."""
        inverse = np.empty(self.n_panels, dtype=np.intp)
        inverse[self.order] = np.arange(self.n_panels)
        plastic = np.zeros(self.n_panels)
        panels = np.asarray(state["plastic_panel"], dtype=np.intp)
        if panels.size:
            plastic[inverse[panels]] = np.asarray(state["plastic_offset"], dtype=float)
        self.plastic = plastic
        self._history_version += 1
