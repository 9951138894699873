"""Bilinear sloping sea bed (Pedersen 1994, Fig. 3): flat seaward of a toe, then two slopes.

The sea bed is a ruled surface: its depth below still water depends only on the distance ``s``
measured horizontally in the upslope direction from the toe line,

    s = (north - toe_north) cos(azimuth) + (east - toe_east) sin(azimuth),

    depth(s) = toe_depth                                   for s <= 0,
             = toe_depth - slope_lower * s                 for 0 < s <= s_break,
             = break_depth - slope_upper * (s - s_break)   for s > s_break,

with ``s_break = (toe_depth - break_depth) / slope_lower``. Slopes are tangents of the
inclination (1/X for a 1:X beach). Depth is positive downwards (NED ``down``); it becomes
negative above still water (a dry beach), which the soil model handles like any other depth.

``ChartBathymetry`` is the other sea bed: a gridded chart interpolated by a bicubic spline
(docs/theory.md §5.1; its files are read by ``bathymetry_files``). Both offer what the soil
model evaluates: ``depth``, ``normal``, ``tan_inclination``, ``depth_lower_bound`` (over a
horizontal box, for the contact cull), ``normal_in_body`` and ``max_slope``.

FMI-free; all functions accept numpy arrays of points (vectorised) or scalars.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..common.variables import ParameterError


class BilinearSlope:
    """Sea-bed geometry; constructed from the ``seabed_*`` parameters of ``SOIL_PARAMETERS``."""

    def __init__(self, parameters: Mapping[str, Any]) -> None:
        self.toe_north = float(parameters["seabed_toe_north"])
        self.toe_east = float(parameters["seabed_toe_east"])
        self.azimuth = float(parameters["seabed_upslope_azimuth"])
        self.toe_depth = float(parameters["seabed_toe_depth"])
        self.break_depth = float(parameters["seabed_break_depth"])
        self.slope_lower = float(parameters["seabed_slope_lower"])
        self.slope_upper = float(parameters["seabed_slope_upper"])
        if not self.break_depth < self.toe_depth:
            raise ParameterError(
                "seabed_break_depth",
                self.break_depth,
                f"less than seabed_toe_depth = {self.toe_depth:g} m (the break lies upslope)",
                "m",
            )
        self.cos_az = math.cos(self.azimuth)
        self.sin_az = math.sin(self.azimuth)
        self.s_break = (self.toe_depth - self.break_depth) / self.slope_lower
        # unit outward (into the water) normals of the three planes, NED components
        self._normals = tuple(
            self._plane_normal(t) for t in (0.0, self.slope_lower, self.slope_upper)
        )
        self.max_slope = max(self.slope_lower, self.slope_upper)

    def _plane_normal(self, slope: float) -> tuple[float, float, float]:
        # surface z = depth(s), depth decreasing upslope: grad(z - depth) = (slope*c, slope*s, 1)
        # points into the soil; the outward (water-side) normal is its negative, normalised.
        inv = 1.0 / math.sqrt(1.0 + slope * slope)
        return (-slope * self.cos_az * inv, -slope * self.sin_az * inv, -inv)

    def upslope_distance(self, north: Any, east: Any) -> Any:
        """Horizontal distance upslope from the toe line (negative seaward of the toe)."""
        return (north - self.toe_north) * self.cos_az + (east - self.toe_east) * self.sin_az

    def depth_of_distance(self, s: Any) -> Any:
        """Depth below still water [m] at upslope distance ``s`` (array or scalar)."""
        lower = self.toe_depth - self.slope_lower * np.minimum(np.maximum(s, 0.0), self.s_break)
        return lower - self.slope_upper * np.maximum(np.subtract(s, self.s_break), 0.0)

    def depth(self, north: Any, east: Any) -> Any:
        """Depth of the sea-bed surface below still water [m] at (north, east)."""
        return self.depth_of_distance(self.upslope_distance(north, east))

    def segment(self, north: Any, east: Any) -> Any:
        """0 (flat, seaward of the toe), 1 (lower slope) or 2 (upper slope) at each point."""
        s = np.asarray(self.upslope_distance(north, east), dtype=float)
        return (s > 0.0).astype(np.intp) + (s > self.s_break).astype(np.intp)

    def normal(self, north: Any, east: Any) -> np.ndarray:
        """Unit outward (pointing into the water) normal of the sea bed, NED, shape (..., 3).

        On a kink (toe or break line) the normal of the seaward plane is returned.
        """
        table = np.array(self._normals)
        return table[self.segment(north, east)]

    def tan_inclination(self, north: Any, east: Any) -> Any:
        """Tangent of the local sea-bed inclination (0 on the flat)."""
        table = np.array((0.0, self.slope_lower, self.slope_upper))
        return table[self.segment(north, east)]

    # --- the interface the soft-soil model evaluates (shared with ``ChartBathymetry``) -----
    def depth_lower_bound(self, north: Any, east: Any, half_north: Any, half_east: Any) -> Any:
        """Lower bound of the depth [m] over each horizontal box (centre, half-extents): the
        depth at the box's upslope end, exactly its least (the depth never rises seaward: both
        slopes are >= 0), where the steepest slope times the half-extent bounded it loosely (a
        box on the gentle upper slope was charged the steep lower one)."""
        s = self.upslope_distance(north, east)
        reach = half_north * abs(self.cos_az) + half_east * abs(self.sin_az)
        return self.depth_of_distance(s + reach)

    def normal_in_body(
        self, north: Any, east: Any, rotation: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Outward bed normals in the body frame, R^T n (rows, (m, 3)), and the cosine of the
        inclination, -n_down (m,), at each point; ``rotation`` is body to earth."""
        s = self.upslope_distance(north, east)
        seg = (s > 0.0).astype(np.intp)
        seg += s > self.s_break
        table = np.array(self._normals)
        return (table @ rotation)[seg], -table[seg, 2]


class ChartBathymetry:
    """Sea bed from a gridded chart: an interpolating bicubic spline of the depths.

    ``north`` (n,) and ``east`` (m,) are the grid axes in the earth frame [m], strictly
    increasing, at least 4 points each; ``depth`` (n, m) the depths below still water [m]
    (positive down, finite). The surface is the not-a-knot interpolating bicubic spline
    (scipy ``RectBivariateSpline``, s = 0; de Boor 1978/2001, ch. XVII): C2 inside the chart,
    exact for planes and for bicubics. The outward normal is (dd/dn, dd/de, -1) / |.| from the
    spline's exact gradient, so it is consistent with the depth.

    Outside the chart the bed keeps its edge depth: every point is clamped to the chart's
    rectangle (each coordinate separately), so the depth is continuous everywhere, the
    gradient component across an edge is zero beyond it (the bed is flat outwards, C0 across
    the edge). The scenario loader refuses a ship that starts outside the chart
    (docs/theory.md §5.1).
    """

    def __init__(
        self,
        north: np.ndarray,
        east: np.ndarray,
        depth: np.ndarray,
        source: str = "chart",
    ) -> None:
        from scipy.interpolate import RectBivariateSpline

        north = np.asarray(north, dtype=float)
        east = np.asarray(east, dtype=float)
        depth = np.asarray(depth, dtype=float)
        self.source = source
        for name, axis in (("north", north), ("east", east)):
            if axis.ndim != 1 or axis.size < 4:
                raise ValueError(f"{source}: the {name} axis needs at least 4 points")
            if not np.all(np.diff(axis) > 0.0):
                raise ValueError(f"{source}: the {name} axis is not strictly increasing")
        if depth.shape != (north.size, east.size):
            raise ValueError(
                f"{source}: depth grid of shape {depth.shape}, expected "
                f"({north.size}, {east.size}) (north, east)"
            )
        if not np.all(np.isfinite(depth)):
            i, j = np.argwhere(~np.isfinite(depth))[0]
            raise ValueError(
                f"{source}: depth {depth[i, j]} at north {north[i]:g} m, east {east[j]:g} m: "
                "every depth of the chart must be finite"
            )
        self.north = north
        self.east = east
        self.depths = depth
        self.spline = RectBivariateSpline(north, east, depth, kx=3, ky=3, s=0.0)
        self.north_range = (float(north[0]), float(north[-1]))
        self.east_range = (float(east[0]), float(east[-1]))
        self.max_slope = self._gradient_bound()

    def _gradient_bound(self) -> float:
        """Upper bound of |grad depth| over the chart: the derivative of a B-spline is a
        B-spline whose coefficients are the scaled differences of its coefficients, and a
        B-spline lies within the range of its coefficients (de Boor, ch. IX-X)."""
        tn, te = self.spline.get_knots()
        c = self.spline.get_coeffs().reshape(tn.size - 4, te.size - 4)
        dn = 3.0 * np.diff(c, axis=0) / (tn[4:-1] - tn[1:-4])[:, None]
        de = 3.0 * np.diff(c, axis=1) / (te[4:-1] - te[1:-4])[None, :]
        return float(math.hypot(np.max(np.abs(dn)), np.max(np.abs(de))))

    def contains(self, north: float, east: float) -> bool:
        """Whether (north, east) lies on the chart (edges included)."""
        return (
            self.north_range[0] <= north <= self.north_range[1]
            and self.east_range[0] <= east <= self.east_range[1]
        )

    def _clamped(self, north: Any, east: Any) -> tuple[np.ndarray, np.ndarray]:
        n = np.clip(np.asarray(north, dtype=float), *self.north_range)
        e = np.clip(np.asarray(east, dtype=float), *self.east_range)
        return n, e

    def depth(self, north: Any, east: Any) -> Any:
        """Depth of the sea-bed surface below still water [m] at (north, east)."""
        n, e = self._clamped(north, east)
        d = self.spline.ev(n, e)
        return float(d) if d.ndim == 0 else d

    def gradient(self, north: Any, east: Any) -> tuple[np.ndarray, np.ndarray]:
        """(dd/dnorth, dd/deast) [1] of the depth (0 across an edge beyond the chart)."""
        north = np.asarray(north, dtype=float)
        east = np.asarray(east, dtype=float)
        n, e = self._clamped(north, east)
        gn = self.spline.ev(n, e, dx=1, dy=0)
        ge = self.spline.ev(n, e, dx=0, dy=1)
        gn = np.where(n == north, gn, 0.0)
        ge = np.where(e == east, ge, 0.0)
        return gn, ge

    def normal(self, north: Any, east: Any) -> np.ndarray:
        """Unit outward (pointing into the water) normal of the sea bed, NED, shape (..., 3)."""
        gn, ge = self.gradient(north, east)
        inv = 1.0 / np.sqrt(1.0 + gn * gn + ge * ge)
        return np.stack((gn * inv, ge * inv, -inv), axis=-1)

    def tan_inclination(self, north: Any, east: Any) -> Any:
        """Tangent of the local sea-bed inclination, |grad depth|."""
        gn, ge = self.gradient(north, east)
        return np.hypot(gn, ge)

    def depth_lower_bound(self, north: Any, east: Any, half_north: Any, half_east: Any) -> Any:
        """Lower bound of the depth [m] over each horizontal box (centre, half-extents): the
        depth at the centre less the gradient bound times the half-diagonal."""
        return self.depth(north, east) - self.max_slope * np.hypot(half_north, half_east)

    def normal_in_body(
        self, north: Any, east: Any, rotation: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Outward bed normals in the body frame, R^T n (rows, (m, 3)), and the cosine of the
        inclination, -n_down (m,), at each point; ``rotation`` is body to earth."""
        n = self.normal(north, east)
        return n @ rotation, -n[:, 2]
