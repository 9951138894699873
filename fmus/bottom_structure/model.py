"""Closed-form upper-bound mechanics of a double bottom raked by a rounded-tip conical rock.

FMI-free: the BottomStructure FMU adapter and the orchestrator's direct mode both use
``BottomStructureModel``. The derivation of every term and the source of every constant are in
docs/theory.md §6; the section numbers quoted below are those of that document.

Frames: body frame of docs/ports.md section 1 (x forward, y starboard, z down). The rock axis is
taken along body z (roll and pitch are small while aground). ``contact_velocity`` is the
velocity of the hull material point relative to the seabed; the force returned acts on the hull.

Mechanisms summed into the plastic resistance per unit advance F_P (§6.3):

- outer plating (smeared stiffeners): membrane denting until rupture, then steady tearing with
  two curling flaps at the split angle theta, F = sigma0 t^1.5 sqrt(2 B tan(theta));
- longitudinal girders inside the contact band: the lesser of web denting (concertina
  crushing, Zhang) and web cutting (tearing of a web flap of the crush height);
- transverse floors inside the contact band: concertina crushing (Zhang), once per floor;
- inner bottom: membrane denting, rupture (breach) at the derived deflection, then tearing.

One contact-pressure picture (§6.4) turns F_P into the force vector: the flaps bear on two
patches of the rock flank whose normals make the plan angle theta with the motion and the
elevation gamma of the rock's surface normal with the horizontal; friction mu p acts against the
slip on each patch. The upper-bound identity F_H U = F_P U + int p mu U_rel dS holds exactly.
"""

from __future__ import annotations

import bisect
import math
from typing import Any

import numpy as np

from ..common.damage import DamageRecord
from ..common.rock_geometry import rock_shape
from ..common.variables import ParameterError, check_parameters
from .parameters import VARIABLES

#: Zhang's concertina fold-length coefficient, H = 0.8383 (b1 b2 t)^(1/3) (Zhang 1999)
ZHANG_FOLD_COEFFICIENT = 0.8383
#: Zhang's concertina mean-force coefficient, P_m = 6.77 sigma0 t^(5/3) bbar^(1/3) (Zhang 1999)
ZHANG_FORCE_COEFFICIENT = 6.77

_HALF_PI = 0.5 * math.pi
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0  # golden-section ratio
_THETA_MIN = 1.0e-3
_THETA_MAX = _HALF_PI - 1.0e-6


# --- closed forms (public: the tests compare them with independent references) -------------
def curling_work_rate(
    flow_stress: float, thickness: float, width: float, split_angle: float, roll_radius: float
) -> float:
    """Plastic work per unit advance of the curling-flap mechanism for a given rolling radius:
    bending M0 B / rho plus crack-tip membrane work 2 N0 rho tan(theta) (theory §6.3.1)."""
    m0 = 0.25 * flow_stress * thickness * thickness
    n0 = flow_stress * thickness
    return m0 * width / roll_radius + 2.0 * n0 * roll_radius * math.tan(split_angle)


def tearing_force(flow_stress: float, thickness: float, width: float, split_angle: float) -> float:
    """Steady tearing force of plating with curling flaps: the minimum over the rolling radius
    of ``curling_work_rate``, sigma0 t^1.5 sqrt(2 B tan(theta)) (theory §6.3.1)."""
    return flow_stress * thickness**1.5 * math.sqrt(2.0 * width * math.tan(split_angle))


def girder_resistance(
    flow_stress: float,
    thickness: float,
    chord: float,
    crush: float,
    semi_apex_angle: float,
) -> float:
    """Work per unit advance of a girder web under the rock (theory §6.3.2): the lesser
    of denting, P_m(b, b)/b * crush with Zhang's P_m and b the crushed chord, and cutting,
    ``tearing_force`` of the web over the crush height with the flap angle phi."""
    if crush <= 0.0 or chord <= 0.0:
        return 0.0
    dent = zhang_mean_crushing_force(flow_stress, thickness, chord, chord) / chord * crush
    cut = tearing_force(flow_stress, thickness, crush, semi_apex_angle)
    return min(dent, cut)


def zhang_fold_length(thickness: float, b1: float, b2: float) -> float:
    """Concertina fold length H = 0.8383 (b1 b2 t)^(1/3) [Zhang 1999; theory §6.3.2]."""
    return ZHANG_FOLD_COEFFICIENT * (b1 * b2 * thickness) ** (1.0 / 3.0)


def zhang_mean_crushing_force(flow_stress: float, thickness: float, b1: float, b2: float) -> float:
    """Concertina mean crushing force 6.77 sigma0 t^(5/3) bbar^(1/3), bbar = (b1+b2)/2."""
    return (
        ZHANG_FORCE_COEFFICIENT
        * flow_stress
        * thickness ** (5.0 / 3.0)
        * (0.5 * (b1 + b2)) ** (1.0 / 3.0)
    )


def friction_factor(split_angle: float, cos_elevation: float, friction: float) -> float:
    """F_H / F_P of the two-patch pressure picture: 1 + mu sqrt(1 - s^2)/s, s = sin(theta)
    cos(gamma) (theory §6.4)."""
    s = math.sin(split_angle) * cos_elevation
    return 1.0 + friction * math.sqrt(max(1.0 - s * s, 0.0)) / s


def membrane_dent_force(membrane_force: float, half_span: float, deflection: float) -> float:
    """Work per unit advance of a travelling membrane dent of a strip of span 2a deflected by
    w into a tent: N0 2a (sqrt(1 + (w/a)^2) - 1) (theory §6.3.5)."""
    if deflection <= 0.0:
        return 0.0
    ratio = deflection / half_span
    return membrane_force * 2.0 * half_span * (math.sqrt(1.0 + ratio * ratio) - 1.0)


def rupture_deflection(half_span: float, tip_radius: float, fracture_strain: float) -> float:
    """Deflection at which a plate pushed by the rock ruptures: the smaller of the tent strain
    limit a sqrt((1+eps_f)^2 - 1) and the cap-wrapping limit 4 R eps_f (theory §6.3.5)."""
    tent = half_span * math.sqrt((1.0 + fracture_strain) ** 2 - 1.0)
    return min(tent, 4.0 * tip_radius * fracture_strain)


def parse_girder_positions(text: str, hull_breadth: float) -> tuple[float, ...]:
    """Girder y positions from the ``girder_positions`` string; located errors."""
    items = text.replace(",", " ").split()
    positions = []
    for k, item in enumerate(items):
        try:
            y = float(item)
        except ValueError:
            raise ParameterError(
                "girder_positions",
                text,
                f"numbers separated by blanks or commas (item {k + 1} {item!r} is not a number)",
            ) from None
        if not math.isfinite(y) or abs(y) > 0.5 * hull_breadth:
            raise ParameterError(
                "girder_positions",
                text,
                f"every position inside the hull, |y| <= hull_breadth/2 = {0.5 * hull_breadth:g} m"
                f" (item {k + 1} = {item} m is outside)",
            )
        positions.append(y)
    return tuple(sorted(positions))


#: length of body x over which the depth reached along the damage path is remembered [m]: the
#: resolution of the fresh-depth rule (design choice: about the advance of one 0.02 s step at
#: 5 m/s, well below the rock's contact radius, so a station cut for the first time is fresh)
DEPTH_PROFILE_BIN = 0.1


class BottomStructureModel(DamageRecord):
    """Upper-bound double-bottom resistance with a damage-path memory.

    ``force`` evaluates the contact force from the committed state (no state change);
    ``update`` commits one accepted step of length ``dt``: energies from the very force
    ``force`` returns for the same inputs, then the damage path.
    """

    def __init__(self, parameters: dict[str, Any]) -> None:
        p = check_parameters(VARIABLES, parameters)
        if p["ultimate_stress"] < p["yield_stress"]:
            raise ParameterError(
                "ultimate_stress",
                p["ultimate_stress"],
                f">= yield_stress = {p['yield_stress']:g} Pa",
                "Pa",
            )
        if p["split_angle_model"] == "minimum_resistance" and p["friction_coefficient"] < 0.05:
            raise ParameterError(
                "friction_coefficient",
                p["friction_coefficient"],
                ">= 0.05 with split_angle_model = 'minimum_resistance' (the split angle is set "
                "by the balance of flap work and friction; use 'constant' for frictionless runs)",
            )
        self.parameters = p
        self.girders = parse_girder_positions(p["girder_positions"], p["hull_breadth"])
        half_b = 0.5 * p["hull_breadth"]
        self._supports = (-half_b, *self.girders, half_b)
        self.flow_stress = s0 = 0.5 * (p["yield_stress"] + p["ultimate_stress"])
        s = p["stiffener_spacing"]
        self.outer_thickness = p["outer_bottom_thickness"] + p["outer_stiffener_area"] / s
        self.inner_thickness = p["inner_bottom_thickness"] + p["inner_stiffener_area"] / s
        self.height = p["double_bottom_height"]
        self.mu = p["friction_coefficient"]
        self.phi = phi = p["rock_semi_apex_angle"]
        #: the rock's section across the track (theory §6.2): the rounded cone by default
        self.profile = rock_shape(p).section(p["initial_yaw"])
        self.R = self.profile.wrap_radius
        self.eps_f = p["fracture_strain"]
        self._tent_factor = math.sqrt((1.0 + self.eps_f) ** 2 - 1.0)
        self._local_rupture = 4.0 * self.R * self.eps_f
        # coefficients of the hot path
        self._tear_o = s0 * self.outer_thickness**1.5 * math.sqrt(2.0)  # x sqrt(B) sqrt(tan)
        self._tear_i = s0 * self.inner_thickness**1.5 * math.sqrt(2.0)
        self._n0_o = s0 * self.outer_thickness
        self._n0_i = s0 * self.inner_thickness
        zc = ZHANG_FORCE_COEFFICIENT * s0
        self._girder_q = zc * p["girder_thickness"] ** (5.0 / 3.0)  # x B^(-2/3) x crush
        # girder cutting: tearing_force of the web over the crush height, flap angle phi
        self._girder_cut_unit = s0 * p["girder_thickness"] ** 1.5 * math.sqrt(2.0)
        self._girder_cut = (
            s0 * p["girder_thickness"] ** 1.5 * math.sqrt(2.0 * math.tan(phi))
            if self.profile.constant_flank
            else None  # the flank angle varies with depth: tan at the penetration (§6.3.2)
        )
        self._floor_p = zc * p["floor_thickness"] ** (5.0 / 3.0)  # x B^(1/3) x crush
        self.floor_spacing = p["floor_spacing"]
        self.floor_origin = p["first_floor_position"]
        self.v_eps = p["velocity_regularisation"]
        self.constant_split = (
            p["constant_split_angle"] if p["split_angle_model"] == "constant" else None
        )
        self._cache_key: tuple[float, ...] | None = None
        self._cache: tuple[Any, ...] = ()
        self.reset()

    # --- state ---------------------------------------------------------------------------
    def reset(self) -> None:
        self.reset_damage(
            split_angle=math.pi / 6.0 if self.constant_split is None else self.constant_split
        )
        self.crushed_floors: list[int] = []
        self.engaged_floors: list[int] = []
        self.failed_girders: list[int] = []
        #: deepest penetration reached in each DEPTH_PROFILE_BIN of body x along the path [m]
        self.depth_profile: dict[int, float] = {}
        self._cache_key = None

    def get_state(self) -> dict[str, Any]:
        state = self.damage_state()
        state.update(
            crushed_floors=list(self.crushed_floors),
            engaged_floors=list(self.engaged_floors),
            failed_girders=list(self.failed_girders),
            depth_profile_bins=list(self.depth_profile),
            depth_profile_depths=list(self.depth_profile.values()),
        )
        return state

    def set_state(self, state: dict[str, Any]) -> None:
        self.set_damage_state(state)
        self.crushed_floors = [int(k) for k in state["crushed_floors"]]
        self.engaged_floors = [int(k) for k in state["engaged_floors"]]
        self.failed_girders = [int(k) for k in state["failed_girders"]]
        self.depth_profile = {
            int(k): float(d)
            for k, d in zip(state["depth_profile_bins"], state["depth_profile_depths"], strict=True)
        }
        self._cache_key = None

    # --- geometry helpers ----------------------------------------------------------------
    def radius(self, z: float) -> float:
        """Rock radius at height ``z`` above the tip."""
        return self.profile.radius_at(z)

    def _height_at(self, d: float) -> float:
        return self.profile.height_at_radius(d)

    def half_span(self, y: float) -> float:
        """Half the distance between the supports (girders or hull sides) around ``y``."""
        sup = self._supports
        k = bisect.bisect_right(sup, y)
        k = min(max(k, 1), len(sup) - 1)
        return 0.5 * (sup[k] - sup[k - 1])

    def rupture_deflection(self, y: float) -> float:
        """Deflection of a skin at which it ruptures under the rock at lateral position y."""
        return min(self.half_span(y) * self._tent_factor, self._local_rupture)

    def _floors_in_band(self, x_lo: float, x_hi: float) -> range:
        s, x0 = self.floor_spacing, self.floor_origin
        return range(math.ceil((x_lo - x0) / s), math.floor((x_hi - x0) / s) + 1)

    # --- resistance ----------------------------------------------------------------------
    def resistance_terms(self, penetration: float, x: float, y: float) -> tuple[float, ...]:
        """(A, G, cos_gamma, r_outer): plastic resistance per unit advance is
        A sqrt(tan theta) + G, A from the tearing skins, G from everything else."""
        d = penetration
        r_o = self.radius(d)
        width = 2.0 * r_o
        a = self.half_span(y)
        tear = 0.0
        other = 0.0
        # outer plating (theory 3.1, 3.5)
        torn = d >= min(a * self._tent_factor, self._local_rupture)
        if torn:
            tear += self._tear_o * math.sqrt(width)
        else:
            other += membrane_dent_force(self._n0_o, a, d)
        # girders crossed by the contact band (theory 3.2)
        h = self.height
        if self._girder_q > 0.0:
            for yg in self.girders:
                off = abs(yg - y)
                if off < r_o:
                    chord = 2.0 * math.sqrt(r_o * r_o - off * off)
                    crush = min(d - self._height_at(off), h)
                    if crush > 0.0:
                        # least of two admissible modes: denting (concertina crushing of
                        # the web) and cutting (web flap of height crush torn and pushed
                        # aside by the flank at the rock angle)
                        dent = self._girder_q * chord ** (-2.0 / 3.0) * crush
                        cut_k = self._girder_cut
                        if cut_k is None:
                            cut_k = self._girder_cut_unit * math.sqrt(self.profile.flank_tan(d))
                        cut = cut_k * math.sqrt(crush)
                        other += dent if dent < cut else cut
        # floors inside the band, each crushed once (theory 3.3)
        if self._floor_p > 0.0 and width > 0.0:
            x_lo = x - r_o
            energy = self._floor_p * width ** (1.0 / 3.0) * min(d, h)
            crushed = self.crushed_floors
            for k in self._floors_in_band(x_lo, x + r_o):
                if k not in crushed:
                    xi = self.floor_origin + k * self.floor_spacing - x_lo
                    other += energy / width * (1.0 - math.cos(2.0 * math.pi * xi / width))
        # inner bottom (theory 3.5)
        w = d - h
        if w > 0.0:
            if self.breached:
                tear += self._tear_i * math.sqrt(2.0 * self.radius(w))
            else:
                other += membrane_dent_force(self._n0_i, a, w)
        # elevation gamma of the rock's surface normal where the skin bears on it (theory 4):
        # a dented skin wraps the rock at the outer-bottom plane (cap: cos(gamma) = r/R); torn
        # flaps are pushed aside by the conical flank (cos(gamma) = cos(phi))
        cos_g = self.profile.bearing_cos(d, torn)
        return tear, other, cos_g, r_o

    def horizontal_resistance(
        self, penetration: float, x: float, y: float, split_angle: float
    ) -> float:
        """Steady horizontal resistance F_H(theta) = F_P(theta) (1 + mu sqrt(1-s^2)/s)."""
        tear, other, cos_g, _ = self.resistance_terms(penetration, x, y)
        return (tear * math.sqrt(math.tan(split_angle)) + other) * friction_factor(
            split_angle, cos_g, self.mu
        )

    def optimal_split_angle(self, penetration: float, x: float, y: float) -> float:
        """Split angle [rad] the model uses at this penetration and contact point (committed
        state; no change): the minimiser of ``horizontal_resistance`` over the angle."""
        tear, other, cos_g, _ = self.resistance_terms(penetration, x, y)
        return self._optimal_split_angle(tear, other, cos_g)

    def _optimal_split_angle(self, tear: float, other: float, cos_g: float) -> float:
        if self.constant_split is not None:
            return self.constant_split
        if tear <= 0.0:
            return _THETA_MAX  # no flaps: the friction factor alone falls monotonically
        mu = self.mu
        tan, sin, sqrt = math.tan, math.sin, math.sqrt
        inv_phi = _INV_PHI
        # golden section, warm-started around the last committed angle. F_H(theta) =
        # (tear sqrt(tan theta) + other) (1 + mu sqrt(1 - s^2)/s), s = sin(theta) cos_g, is
        # written out at each of its evaluations (the same operations in the same order, so
        # the same values as a function would give, without the call: half the search's cost)
        lo = max(self.split_angle - 0.08, _THETA_MIN)
        hi = min(self.split_angle + 0.08, _THETA_MAX)
        for _ in range(2):
            a, b = lo, hi
            c = b - inv_phi * (b - a)
            e = a + inv_phi * (b - a)
            s = sin(c) * cos_g
            fc = (tear * sqrt(tan(c)) + other) * (1.0 + mu * sqrt(1.0 - s * s) / s)
            s = sin(e) * cos_g
            fe = (tear * sqrt(tan(e)) + other) * (1.0 + mu * sqrt(1.0 - s * s) / s)
            while b - a > 2.0e-5:
                if fc < fe:
                    b, e, fe = e, c, fc
                    c = b - inv_phi * (b - a)
                    s = sin(c) * cos_g
                    fc = (tear * sqrt(tan(c)) + other) * (1.0 + mu * sqrt(1.0 - s * s) / s)
                else:
                    a, c, fc = c, e, fe
                    e = a + inv_phi * (b - a)
                    s = sin(e) * cos_g
                    fe = (tear * sqrt(tan(e)) + other) * (1.0 + mu * sqrt(1.0 - s * s) / s)
            theta = 0.5 * (a + b)
            at_edge = (theta - lo < 1.0e-4 and lo > _THETA_MIN) or (
                hi - theta < 1.0e-4 and hi < _THETA_MAX
            )
            if not at_edge:
                return theta
            lo, hi = _THETA_MIN, _THETA_MAX
        return theta

    def _evaluate(
        self, penetration: float, cp: Any, cv: Any
    ) -> tuple[float, float, float, float, float, float, float, float, float, float]:
        """(fx, fy, fz, P_normal, P_friction, theta, r_o, cos_g, tear, other); P = power
        dissipated (>= 0 by construction) by the normal pressure and by friction."""
        d = float(penetration)
        x, y = float(cp[0]), float(cp[1])
        vx, vy, vz = float(cv[0]), float(cv[1]), float(cv[2])
        key = (d, x, y, vx, vy, vz)
        if key == self._cache_key:
            return self._cache
        if d <= 0.0:
            theta = self.split_angle
            result = (0.0, 0.0, 0.0, 0.0, 0.0, theta, 0.0, 1.0, 0.0, 0.0)
        else:
            tear, other, cos_g, r_o = self.resistance_terms(d, x, y)
            theta = self._optimal_split_angle(tear, other, cos_g)
            plastic = tear * math.sqrt(math.tan(theta)) + other  # F_P per unit advance
            sin_g = math.sqrt(max(1.0 - cos_g * cos_g, 0.0))
            s = math.sin(theta) * cos_g
            u_h = math.hypot(vx, vy)
            v_eps = self.v_eps
            if u_h > 0.0:
                e1x, e1y = vx / u_h, vy / u_h
            else:
                e1x, e1y = 1.0, 0.0
            h = u_h / math.sqrt(u_h * u_h + v_eps * v_eps)  # regularised horizontal share
            # vertical motion presses only into depth not reached before at this place along
            # the damage path (fresh material); elsewhere the bottom is intact
            prior = self.depth_profile.get(math.floor(x / DEPTH_PROFILE_BIN), 0.0)
            vz_eff = vz if (vz < 0.0 or d >= prior) else 0.0
            press = s * h * u_h + sin_g * vz_eff
            if press <= 0.0 or plastic <= 0.0:
                result = (0.0, 0.0, 0.0, 0.0, 0.0, theta, r_o, cos_g, tear, other)
            else:
                g = press / math.sqrt(press * press + (s * v_eps) ** 2)
                normal = plastic / s * g  # resultant normal force of both patches
                # normal force on the hull: (-s e1 h, -sin_g) (z down)
                nfx = -normal * s * h * e1x
                nfy = -normal * s * h * e1y
                nfz = -normal * sin_g
                # friction on each patch against the slip v - (v.n) n; patches' lateral parts
                # cancel, so the sum is along (v - c nbar), c = v.n, nbar = (-s e1, -sin_g)
                c = -(s * u_h + sin_g * vz)
                tx = u_h + c * s
                tz = vz + c * sin_g
                slip2 = max(u_h * u_h + vz * vz - c * c, 0.0)
                fr = self.mu * normal / math.sqrt(slip2 + v_eps * v_eps)
                ffx = -fr * tx * h * e1x
                ffy = -fr * tx * h * e1y
                ffz = -fr * tz
                fx, fy, fz = nfx + ffx, nfy + ffy, nfz + ffz
                p_normal = -(nfx * vx + nfy * vy + nfz * vz)
                p_friction = -(ffx * vx + ffy * vy + ffz * vz)
                result = (fx, fy, fz, p_normal, p_friction, theta, r_o, cos_g, tear, other)
        self._cache_key = key
        self._cache = result
        return result

    # --- public API ----------------------------------------------------------------------
    def force(self, penetration: float, contact_point: Any, contact_velocity: Any) -> np.ndarray:
        """Contact force on the hull [N] (body frame) from the committed state; no change."""
        r = self._evaluate(penetration, contact_point, contact_velocity)
        return np.array(r[:3])

    def update(
        self, penetration: float, contact_point: Any, contact_velocity: Any, dt: float
    ) -> None:
        """Commit an accepted step of length ``dt`` with these inputs: energies from the force
        ``force`` returns for them (d(E_diss + E_fric) = -F . v dt), then the damage path."""
        fx, fy, fz, p_n, p_f, theta, r_o, _, _, _ = self._evaluate(
            penetration, contact_point, contact_velocity
        )
        self.force_vector = [fx, fy, fz]
        self.add_energy(p_n, p_f, dt)
        d = float(penetration)
        self._cache_key = None
        if d <= 0.0:
            # out of contact: floors left behind stay crushed
            if self.engaged_floors:
                self.crushed_floors.extend(self.engaged_floors)
                self.engaged_floors = []
            return
        self.split_angle = theta
        x, y = float(contact_point[0]), float(contact_point[1])
        self.record_footprint(x, y, r_o, d)
        key = math.floor(x / DEPTH_PROFILE_BIN)
        if d > self.depth_profile.get(key, 0.0):
            self.depth_profile[key] = d
        if not self.breached and d - self.height >= self.rupture_deflection(y):
            self.breached = True
        for j, yg in enumerate(self.girders):
            if abs(yg - y) < r_o and j not in self.failed_girders:
                self.failed_girders.append(j)
        band = [k for k in self._floors_in_band(x - r_o, x + r_o) if k not in self.crushed_floors]
        for k in self.engaged_floors:
            if k not in band:
                self.crushed_floors.append(k)
        self.engaged_floors = band
