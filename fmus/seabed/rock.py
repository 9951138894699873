"""The rock: a rigid cone with a vertical axis and a rounded tip (DESIGN.md section 3.2).

Tip at (north, east, depth) in the earth frame (NED, depth below still water, so the tip's
earth-frame ``down`` coordinate is ``depth``). Radius at a distance z below the tip (Taimuri
et al. 2022, section 4; derivation in docs/theory.md §4 section 2):

    r(z) = sqrt(R^2 - (R - z)^2)                          for 0 <= z <= R (1 - sin phi)
    r(z) = R cos(phi) + (z - R (1 - sin phi)) tan(phi)    for z >  R (1 - sin phi)

the spherical cap of radius R blending tangentially (same radius and slope) into the cone of
semi-apex angle phi.
"""

from __future__ import annotations

import math

import numpy as np


class Rock:
    """Rounded-tip cone. ``tip_earth`` is the tip position (north, east, down) [m]."""

    def __init__(
        self,
        north: float,
        east: float,
        depth: float,
        tip_radius: float,
        semi_apex_angle: float,
    ) -> None:
        if not (tip_radius > 0.0 and math.isfinite(tip_radius)):
            raise ValueError(f"rock tip_radius = {tip_radius!r} m is invalid: allowed (0, inf) m")
        if not (0.0 < semi_apex_angle < 0.5 * math.pi):
            raise ValueError(
                f"rock semi_apex_angle = {semi_apex_angle!r} rad is invalid: allowed (0, pi/2) rad"
            )
        self.north, self.east, self.depth = float(north), float(east), float(depth)
        self.tip_radius = float(tip_radius)
        self.semi_apex_angle = float(semi_apex_angle)
        self.tip_earth = np.array([self.north, self.east, self.depth])
        #: distance below the tip where the spherical cap meets the cone [m]
        self.transition_depth = self.tip_radius * (1.0 - math.sin(self.semi_apex_angle))
        self._cos = math.cos(self.semi_apex_angle)
        self._tan = math.tan(self.semi_apex_angle)

    def radius_at(self, z_below_tip: float) -> float:
        """Horizontal radius of the rock [m] at ``z_below_tip`` [m] below the tip (0 above)."""
        z = z_below_tip
        if z <= 0.0:
            return 0.0
        R = self.tip_radius
        if z <= self.transition_depth:
            return math.sqrt(max(R * R - (R - z) * (R - z), 0.0))
        return R * self._cos + (z - self.transition_depth) * self._tan

    def contact_width(self, penetration: float) -> float:
        """Width of the rock's horizontal section [m] at ``penetration`` below the tip:
        the width of the hull bottom in contact (2 r(delta))."""
        return 2.0 * self.radius_at(penetration)
