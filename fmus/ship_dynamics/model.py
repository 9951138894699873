"""6-DoF ship external dynamics, FMI-free (docs/theory.md §3).

    (M_RB + M_A) nu_dot + C_RB(nu) nu + g(eta) = tau_hydro + tau_thrust + tau_contact + tau_ext
    eta_dot = J(eta) nu

integrated with fixed-step RK4 in sub-steps no longer than ``max_internal_step``. Four energy
accumulators (hydrodynamic dissipation, propulsion, contact and external work) are integrated
as extra RK4 states, so that KE + PE + dissipation = KE0 + PE0 + works holds to integration
accuracy (the restoring force is the exact gradient of the potential energy, see
``_restoring``; C_RB is skew-symmetric and does no work).

The hot path is scalar ``math`` on Python floats: for 3-vectors this is several times faster
than numpy's per-call overhead. The mass matrix has two decoupled 3x3 blocks (port-starboard
symmetry): longitudinal (u, w, q) and lateral (v, p, r); their inverses are precomputed.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .hydrodynamics import (
    HydroCoefficients,
    cross_flow_integrals,
    derive_coefficients,
)
from .parameters import OUTPUT_NAMES

Loads = tuple[Sequence[float], Sequence[float], Sequence[float], Sequence[float]]
LoadsFunction = Callable[[np.ndarray, np.ndarray], Loads]
SubstepCallback = Callable[[np.ndarray, np.ndarray, float], None]

_STATE_SIZE = 16  # eta (6), nu (6), dissipation, propulsion, contact, external work


def _inverse3(a: Sequence[Sequence[float]]) -> tuple[float, ...]:
    """Row-major inverse of a 3x3 matrix (raises for a singular one)."""
    inv = np.linalg.inv(np.array(a, dtype=float))
    return tuple(float(x) for x in inv.ravel())


class ShipModel:
    """6-DoF ship; see the module docstring. Constructed from a checked parameter dict."""

    def __init__(self, parameters: dict[str, Any], restoring: Any = None) -> None:
        """``restoring``: an object with ``evaluate(down, roll, pitch) -> (PE, F_z, M_phi,
        M_theta)`` whose loads are the exact gradient of PE (``restoring_table.RestoringTable``),
        used instead of the linear restoring about the equilibrium (docs/theory.md §3.4, §9.10)."""
        p = dict(parameters)
        self.parameters = p
        if restoring is None and p.get("restoring", "linear") == "nonlinear":
            restoring = nonlinear_restoring(p)
        self.restoring = restoring
        self.coefficients: HydroCoefficients = derive_coefficients(p)
        c = self.coefficients
        m, xg, zg = c.mass, c.x_g, c.z_g
        a = c.added_mass
        a26 = c.added_mass_sway_yaw
        # longitudinal block (u, w, q) and lateral block (v, p, r) of M = M_RB + M_A
        self._m_lon = (
            (m + a[0], 0.0, m * zg),
            (0.0, m + a[2], -m * xg),
            (m * zg, -m * xg, c.inertia_yy + a[4]),
        )
        self._m_lat = (
            (m + a[1], -m * zg, m * xg + a26),
            (-m * zg, c.inertia_xx + a[3], c.inertia_xz),
            (m * xg + a26, c.inertia_xz, c.inertia_zz + a[5]),
        )
        full = self.mass_matrix
        if np.linalg.eigvalsh(full).min() <= 0.0:
            raise ValueError("mass matrix M_RB + M_A is not positive definite; check overrides")
        #: the floating equilibrium (down, roll, pitch): the restoring is linear about it
        self.equilibrium = (
            float(p["equilibrium_down"]),
            float(p["equilibrium_roll"]),
            float(p["equilibrium_pitch"]),
        )
        self._inv_lon = _inverse3(self._m_lon)
        self._inv_lat = _inverse3(self._m_lat)
        self._max_step = float(p["max_internal_step"])
        self._x = [0.0] * _STATE_SIZE
        self._x[0:6] = [
            float(p["initial_north"]),
            float(p["initial_east"]),
            float(p["initial_down"]),
            float(p["initial_roll"]),
            float(p["initial_pitch"]),
            float(p["initial_yaw"]),
        ]
        self._x[6:12] = [
            float(p["initial_surge_velocity"]),
            float(p["initial_sway_velocity"]),
            float(p["initial_heave_velocity"]),
            float(p["initial_roll_rate"]),
            float(p["initial_pitch_rate"]),
            float(p["initial_yaw_rate"]),
        ]
        self.time = 0.0
        self._rates = self._make_rates()

    # --- matrices (for tests and documentation) -------------------------------------------
    @property
    def mass_matrix(self) -> np.ndarray:
        """M_RB + M_A (6x6, DOF order u, v, w, p, q, r)."""
        full = np.zeros((6, 6))
        lon, lat = (0, 2, 4), (1, 3, 5)
        for i in range(3):
            for j in range(3):
                full[lon[i], lon[j]] = self._m_lon[i][j]
                full[lat[i], lat[j]] = self._m_lat[i][j]
        return full

    @property
    def restoring_matrix(self) -> np.ndarray:
        """Linear restoring matrix G (6x6): g(eta) ~ G eta about the equilibrium."""
        c = self.coefficients
        g = np.zeros((6, 6))
        g[2, 2], g[2, 4], g[4, 2] = c.c33, c.c35, c.c35
        g[3, 3], g[4, 4] = c.c44, c.c55
        return g

    # --- state access ---------------------------------------------------------------------
    @property
    def eta(self) -> np.ndarray:
        """(north, east, down, roll, pitch, yaw) [m, rad]."""
        return np.array(self._x[0:6])

    @property
    def nu(self) -> np.ndarray:
        """(u, v, w, p, q, r) [m/s, rad/s], body frame."""
        return np.array(self._x[6:12])

    @property
    def kinetic_energy(self) -> float:
        x = self._x
        return _quadratic(self._m_lon, x[6], x[8], x[10]) + _quadratic(
            self._m_lat, x[7], x[9], x[11]
        )

    @property
    def potential_energy(self) -> float:
        if self.restoring is not None:
            return self.restoring.evaluate(self._x[2], self._x[3], self._x[4])[0]
        c = self.coefficients
        d0, phi0, theta0 = self.equilibrium
        d, phi, theta = self._x[2] - d0, self._x[3] - phi0, self._x[4] - theta0
        return 0.5 * (c.c33 * d * d + 2.0 * c.c35 * d * theta + c.c44 * phi * phi) + 0.5 * (
            c.c55 * theta * theta
        )

    def output_values(self) -> tuple[float, ...]:
        """Output values in the order of ``parameters.OUTPUT_NAMES``."""
        x = self._x
        return (*x[0:12], self.kinetic_energy, self.potential_energy, *x[12:16])

    def outputs(self) -> dict[str, float]:
        """Output port name -> value."""
        return dict(zip(OUTPUT_NAMES, self.output_values()))

    def get_state(self) -> dict[str, Any]:
        return {"x": [float(v) for v in self._x], "time": float(self.time)}

    def set_state(self, state: dict[str, Any]) -> None:
        x = [float(v) for v in state["x"]]
        if len(x) != _STATE_SIZE:
            raise ValueError(f"ShipModel state needs {_STATE_SIZE} values, got {len(x)}")
        self._x = x
        self.time = float(state["time"])

    # --- integration ----------------------------------------------------------------------
    def advance(
        self,
        duration: float,
        rudder_angle: float,
        thrust_ratio: float,
        loads: Loads | LoadsFunction,
        on_substep: SubstepCallback | None = None,
    ) -> None:
        """Advance by ``duration`` s with RK4 sub-steps <= max_internal_step.

        ``loads``: (contact_force, contact_point, external_force, external_moment), body frame,
        held constant; or a callable ``loads(eta, nu)`` returning that tuple, evaluated at
        every RK stage. ``on_substep(eta, nu, h)`` is called after each sub-step.
        """
        if not duration > 0.0:
            if duration == 0.0:
                return
            raise ValueError(f"duration {duration!r} s must be >= 0")
        n = max(1, math.ceil(duration / self._max_step - 1e-9))
        h = duration / n
        control = (
            math.sin(rudder_angle),
            math.cos(rudder_angle),
            self.coefficients.thrust_nominal * thrust_ratio,
        )
        rates = self._rates
        x = self._x
        hh = 0.5 * h
        h6 = h / 6.0
        if callable(loads):
            flat_of = _flatten_loads
            for _ in range(n):
                k1 = rates(x, flat_of(loads, x), control)
                y = [a + hh * b for a, b in zip(x, k1)]
                k2 = rates(y, flat_of(loads, y), control)
                y = [a + hh * b for a, b in zip(x, k2)]
                k3 = rates(y, flat_of(loads, y), control)
                y = [a + h * b for a, b in zip(x, k3)]
                k4 = rates(y, flat_of(loads, y), control)
                x = [
                    a + h6 * (b1 + 2.0 * (b2 + b3) + b4)
                    for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)
                ]
                self._x = x
                self.time += h
                if on_substep is not None:
                    on_substep(np.array(x[0:6]), np.array(x[6:12]), h)
            return
        flat = _flatten_constant(loads)
        for _ in range(n):
            k1 = rates(x, flat, control)
            y = [a + hh * b for a, b in zip(x, k1)]
            k2 = rates(y, flat, control)
            y = [a + hh * b for a, b in zip(x, k2)]
            k3 = rates(y, flat, control)
            y = [a + h * b for a, b in zip(x, k3)]
            k4 = rates(y, flat, control)
            x = [
                a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)
            ]
            self._x = x
            self.time += h
            if on_substep is not None:
                on_substep(np.array(x[0:6]), np.array(x[6:12]), h)

    def _make_rates(self) -> Callable[[Sequence[float], tuple, tuple], list[float]]:
        """The right-hand side as a closure over the constants (fast local access)."""
        c = self.coefficients
        m, xg, zg = c.mass, c.x_g, c.z_g
        ixx, iyy, izz, ixz = c.inertia_xx, c.inertia_yy, c.inertia_zz, c.inertia_xz
        c33, c35, c44, c55 = c.c33, c.c35, c.c44, c.c55
        dn0, phi0, theta0 = self.equilibrium
        nonlinear = self.restoring.evaluate if self.restoring is not None else None
        d33, d44, d55 = c.d33, c.d44, c.d55
        y_v, y_r, n_v, n_r = c.y_v, c.y_r, c.n_v, c.n_r
        cf, length = c.cross_flow, c.length
        cross_flow = cross_flow_integrals
        z_hull = c.z_hull
        k_res = c.resistance
        one_w = 1.0 - c.wake_fraction
        slip = c.slipstream
        k_rud, x_rud, z_rud, gamma = c.rudder, c.rudder_x, c.rudder_z, c.rudder_gamma
        (l00, l01, l02, l10, l11, l12, l20, l21, l22) = self._inv_lon
        (t00, t01, t02, t10, t11, t12, t20, t21, t22) = self._inv_lat
        sin, cos, sqrt = math.sin, math.cos, math.sqrt

        def rates(x: Sequence[float], ld: tuple, control: tuple) -> list[float]:
            _, _, dn, phi, theta, psi, u, v, w, p, q, r = x[:12]
            sd, cd, thrust = control
            fcx, fcy, fcz, mcx, mcy, mcz, fex, fey, fez, mex, mey, mez = ld
            sph, cph = sin(phi), cos(phi)
            sth, cth = sin(theta), cos(theta)
            sps, cps = sin(psi), cos(psi)
            tth = sth / cth
            # kinematics (Fossen 2011, eqs. 2.18, 2.29)
            n_dot = (
                cps * cth * u
                + (cps * sth * sph - sps * cph) * v
                + (sps * sph + cps * cph * sth) * w
            )
            e_dot = (
                sps * cth * u
                + (cps * cph + sph * sth * sps) * v
                + (sth * sps * cph - cps * sph) * w
            )
            d_dot = -sth * u + cth * sph * v + cth * cph * w
            qr = sph * q + cph * r
            phi_dot = p + qr * tth
            theta_dot = cph * q - sph * r
            psi_dot = qr / cth
            # restoring: g = J^T grad(PE), PE = 1/2 e C e^T, e = [d phi theta] - equilibrium
            if nonlinear is None:
                ed, ephi, eth = dn - dn0, phi - phi0, theta - theta0
                fz = c33 * ed + c35 * eth
                mphi = c44 * ephi
                mth = c35 * ed + c55 * eth
            else:
                _, fz, mphi, mth = nonlinear(dn, phi, theta)
            g1, g2, g3 = -sth * fz, cth * sph * fz, cth * cph * fz
            g4 = mphi
            g5 = mphi * sph * tth + mth * cph
            g6 = mphi * cph * tth - mth * sph
            # rigid-body Coriolis/centripetal -C_RB(nu) nu (Kirchhoff form about the origin)
            ax = m * (u + q * zg)
            ay = m * (v + r * xg - p * zg)
            az = m * (w - q * xg)
            bx = ixx * p + ixz * r - m * zg * v
            by = iyy * q + m * (zg * u - xg * w)
            bz = ixz * p + izz * r + m * xg * v
            cx = -(q * az - r * ay)
            cy = -(r * ax - p * az)
            cz = -(p * ay - q * ax)
            ck = -(v * az - w * ay) - (q * bz - r * by)
            cm = -(w * ax - u * az) - (r * bx - p * bz)
            cn = -(u * ay - v * ax) - (p * by - q * bx)
            # hydrodynamics: Clarke linear derivatives (x U, no division) + cross-flow drag
            speed = sqrt(u * u + v * v)
            yh = speed * (y_v * v + y_r * r)
            nh = speed * (n_v * v + n_r * r)
            if cf:
                iy, i_n = cross_flow(v, r, length)
                yh -= cf * iy
                nh -= cf * i_n
            kh = -z_hull * yh
            xres = -k_res * u * abs(u)
            # rudder: normal force 0.5 rho A_R f_a U_R^2 sin(d - beta_R)
            ua = one_w * u
            if thrust > 0.0 and ua >= 0.0:
                ur = sqrt(ua * ua + slip * thrust)
            else:
                ur = ua
            vr = gamma * (v + x_rud * r)
            fn = k_rud * sqrt(ur * ur + vr * vr) * (ur * sd - vr * cd)
            xr = -fn * sd
            yr = fn * cd
            xh = xres + xr
            yh += yr
            zh = -d33 * w
            kh += -d44 * p - z_rud * yr
            mh = -d55 * q + z_rud * xr
            nh += x_rud * yr
            # total generalised force and accelerations
            tx = xh + thrust + fcx + fex - g1 + cx
            ty = yh + fcy + fey - g2 + cy
            tz = zh + fcz + fez - g3 + cz
            tk = kh + mcx + mex - g4 + ck
            tm = mh + mcy + mey - g5 + cm
            tn = nh + mcz + mez - g6 + cn
            return [
                n_dot,
                e_dot,
                d_dot,
                phi_dot,
                theta_dot,
                psi_dot,
                l00 * tx + l01 * tz + l02 * tm,
                t00 * ty + t01 * tk + t02 * tn,
                l10 * tx + l11 * tz + l12 * tm,
                t10 * ty + t11 * tk + t12 * tn,
                l20 * tx + l21 * tz + l22 * tm,
                t20 * ty + t21 * tk + t22 * tn,
                -(u * xh + v * yh + w * zh + p * kh + q * mh + r * nh),
                thrust * u,
                fcx * u + fcy * v + fcz * w + mcx * p + mcy * q + mcz * r,
                fex * u + fey * v + fez * w + mex * p + mey * q + mez * r,
            ]

        return rates


#: restoring tables built in this process, by hull and loading (``nonlinear_restoring``)
_TABLES: OrderedDict[tuple[Any, ...], Any] = OrderedDict()
#: tables kept: a sweep varies the loading of a few hulls at most; each is ~0.3 MB
_TABLES_KEPT = 8


def nonlinear_restoring(parameters: Mapping[str, Any]) -> Any:
    """The restoring table (docs/theory.md §9.10) of the hull the parameters describe
    (``fmus.common.hull``), for this mass, G (x_g, 0, z_g) and equilibrium pose.

    Kept per process by hull and loading: the table is a pure function of them, and building
    it (0.4 s on a 10,000-panel hull) would otherwise be paid again at every reset of a sweep
    or every repeated run of one scenario."""
    from ..common.constants import GRAVITY
    from ..common.hull import build_hull_mesh, hull_key
    from .hydrostatics import HullHydrostatics
    from .restoring_table import RestoringTable

    p = parameters
    loading = ("mass", "x_g", "z_g", "water_density")
    pose = ("equilibrium_down", "equilibrium_roll", "equilibrium_pitch")
    key = hull_key(p) + tuple(float(p[k]) for k in loading + pose)
    table = _TABLES.get(key)
    if table is not None:
        _TABLES.move_to_end(key)
        return table
    mesh = build_hull_mesh(p)
    table = RestoringTable.build(
        HullHydrostatics(mesh.vertices, mesh.triangles),
        float(p["mass"]),
        (float(p["x_g"]), 0.0, float(p["z_g"])),
        tuple(float(p[k]) for k in pose),
        rho=float(p["water_density"]),
        g=GRAVITY,
    )
    _TABLES[key] = table
    while len(_TABLES) > _TABLES_KEPT:
        _TABLES.popitem(last=False)
    return table


def _quadratic(mat: tuple, a: float, b: float, c: float) -> float:
    """0.5 x^T M x for a symmetric 3x3 ``mat``."""
    return 0.5 * (
        mat[0][0] * a * a
        + mat[1][1] * b * b
        + mat[2][2] * c * c
        + 2.0 * (mat[0][1] * a * b + mat[0][2] * a * c + mat[1][2] * b * c)
    )


def _flatten_constant(loads: Loads) -> tuple[float, ...]:
    """(F_c, M_c = r_c x F_c, F_ext, M_ext) as 12 floats."""
    (fx, fy, fz), (rx, ry, rz), fe, me = loads
    fx, fy, fz, rx, ry, rz = float(fx), float(fy), float(fz), float(rx), float(ry), float(rz)
    return (
        fx,
        fy,
        fz,
        ry * fz - rz * fy,
        rz * fx - rx * fz,
        rx * fy - ry * fx,
        float(fe[0]),
        float(fe[1]),
        float(fe[2]),
        float(me[0]),
        float(me[1]),
        float(me[2]),
    )


def _flatten_loads(loads: LoadsFunction, x: Sequence[float]) -> tuple[float, ...]:
    return _flatten_constant(loads(np.array(x[0:6]), np.array(x[6:12])))
