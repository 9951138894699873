"""6-DoF ship external dynamics, FMI-free (docs/theory.md §3).

    (M_RB + M_A) nu_dot + C_RB(nu) nu + g(eta) = tau_hydro + tau_thrust + tau_contact + tau_ext
    eta_dot = J(eta) nu

integrated with fixed-step RK4 in sub-steps no longer than ``max_internal_step``. With
``hydrodynamics = "potential_flow"`` M_A is A(inf) of the hull's database and tau_hydro also
holds the radiation memory -mu, mu = C z, z' = A z + B nu (Cummins' equation,
docs/theory.md §10.4-10.8; ``fluid_memory.py``); z is part of the RK4 state and of the FMU
state. Four energy accumulators (hydrodynamic dissipation, propulsion, contact and external
work) are integrated as extra RK4 states, so that KE + PE + dissipation = KE0 + PE0 + works holds to integration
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
from typing import TYPE_CHECKING, Any

import numpy as np

from ..common.variables import ParameterError
from .hydrodynamics import (
    HydroCoefficients,
    cross_flow_integrals,
    derive_coefficients,
)
from .parameters import OUTPUT_NAMES

if TYPE_CHECKING:  # imported where potential flow is built: a constant-hydrodynamics run
    from .fluid_memory import FluidMemory  # (every rock example) never loads either module
    from .hydro_database import HydroDatabase

#: (contact_force, contact_point, external_force, external_moment), body frame, optionally
#: followed by the further contacts as a sequence of (force, point) pairs
Loads = tuple[Sequence[Any], ...]
LoadsFunction = Callable[[np.ndarray, np.ndarray], Loads]
SubstepCallback = Callable[[np.ndarray, np.ndarray, float], None]

_STATE_SIZE = 16  # eta (6), nu (6), dissipation, propulsion, contact, external work
#: h lambda_max(M^-1 C) up to which an external damper C is held over the step as given: a
#: held step multiplies the damper's stiffest mode by 1 - h lambda, which for h lambda <= 1
#: decays without changing sign; beyond it the mode flips every step (and grows past 2), so
#: the ship integrates the damper with itself (docs/theory.md §5.8)
HELD_DAMPER_LIMIT = 1.0


def _inverse3(a: Sequence[Sequence[float]]) -> tuple[float, ...]:
    """Row-major inverse of a 3x3 matrix (raises for a singular one)."""
    inv = np.linalg.inv(np.array(a, dtype=float))
    return tuple(float(x) for x in inv.ravel())


class ShipModel:
    """6-DoF ship; see the module docstring. Constructed from a checked parameter dict."""

    def __init__(
        self,
        parameters: dict[str, Any],
        restoring: Any = None,
        hydro_database: HydroDatabase | None = None,
    ) -> None:
        """``restoring``: an object with ``evaluate(down, roll, pitch) -> (PE, F_z, M_phi,
        M_theta)`` whose loads are the exact gradient of PE (``restoring_table.RestoringTable``),
        used instead of the linear restoring about the equilibrium (docs/theory.md §3.4, §9.10).

        ``hydro_database``: the hull's A(w), B(w), A(inf), required (and only used) with
        ``hydrodynamics = "potential_flow"``: the mass matrix is then M_RB + A(inf) and the
        radiation memory a fitted state-space model (docs/theory.md §10.4-10.8)."""
        p = dict(parameters)
        self.parameters = p
        if restoring is None and p.get("restoring", "linear") == "nonlinear":
            restoring = nonlinear_restoring(p)
        self.restoring = restoring
        self.coefficients: HydroCoefficients = derive_coefficients(p)
        c = self.coefficients
        m, xg, zg = c.mass, c.x_g, c.z_g
        self.hydrodynamics = str(p.get("hydrodynamics", "constant"))
        #: the state-space radiation memory (potential flow), None for constant hydrodynamics
        self.fluid_memory: FluidMemory | None = None
        if self.hydrodynamics == "potential_flow":
            if hydro_database is None:
                raise ValueError(
                    "parameter 'hydrodynamics' = 'potential_flow' needs a hydrodynamic database "
                    "(A(w), B(w), A(inf) of the hull): pass hydro_database, or build the model "
                    "with ship_model(parameters), which loads 'hydrodynamic_database' or "
                    "computes it from the hull"
                )
            from .fluid_memory import DEFAULT_FIT_TOLERANCE, DEFAULT_MAX_ORDER, build_fluid_memory

            added_lon, added_lat = _added_mass_blocks(hydro_database, p)
            self.fluid_memory = build_fluid_memory(
                hydro_database,
                max_order=int(p.get("fluid_memory_max_order", DEFAULT_MAX_ORDER)),
                tolerance=float(p.get("fluid_memory_fit_tolerance", DEFAULT_FIT_TOLERANCE)),
            )
            _check_memory_step(self.fluid_memory, float(p["max_internal_step"]))
        elif self.hydrodynamics != "constant":
            raise ValueError(
                f"parameter 'hydrodynamics' = {self.hydrodynamics!r} is invalid: allowed "
                "'constant' or 'potential_flow'"
            )
        else:
            a = c.added_mass
            a26 = c.added_mass_sway_yaw
            added_lon = ((a[0], 0.0, 0.0), (0.0, a[2], 0.0), (0.0, 0.0, a[4]))
            added_lat = ((a[1], 0.0, a26), (0.0, a[3], 0.0), (a26, 0.0, a[5]))
        # longitudinal block (u, w, q) and lateral block (v, p, r) of M = M_RB + M_A
        rigid_lon = (
            (m, 0.0, m * zg),
            (0.0, m, -m * xg),
            (m * zg, -m * xg, c.inertia_yy),
        )
        rigid_lat = (
            (m, -m * zg, m * xg),
            (-m * zg, c.inertia_xx, c.inertia_xz),
            (m * xg, c.inertia_xz, c.inertia_zz),
        )
        self._m_lon = tuple(
            tuple(r + a for r, a in zip(rr, ar)) for rr, ar in zip(rigid_lon, added_lon)
        )
        self._m_lat = tuple(
            tuple(r + a for r, a in zip(rr, ar)) for rr, ar in zip(rigid_lat, added_lat)
        )
        full = self.mass_matrix
        if np.linalg.eigvalsh(full).min() <= 0.0:
            if self.fluid_memory is not None:
                raise ValueError(
                    "mass matrix M_RB + A(inf) is not positive definite with A(inf) of the "
                    f"hydrodynamic database ({hydro_database.source or 'no source given'}); "
                    "check the database and the mass properties"
                )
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
        memory_size = 0 if self.fluid_memory is None else self.fluid_memory.size
        self._state_size = _STATE_SIZE + memory_size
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
        #: the fluid-memory states z (numpy: one matrix product per RK stage is cheaper than
        #: a Python loop over its ~50 states, docs/theory.md §10.7); empty for constant
        self._z = np.zeros(memory_size)
        #: RK4 maps of the fluid memory by sub-step length (``_memory_rk4_maps``)
        self._memory_maps: dict[float, tuple[np.ndarray, ...]] = {}
        self._mass_matrix: np.ndarray | None = None  # M_RB + M_A, for an external damper
        if self.fluid_memory is not None:
            a, b, c = self.fluid_memory.matrices()
            self._memory_output = c
            # the ship has moved with its initial velocities for ever: z' = 0, so
            # z = -A^-1 B nu0 (and mu = K(0) nu0 = 0); a start from z = 0 would be an
            # impulsive start (the fluid's low-frequency momentum missing)
            self._z = -np.linalg.solve(a, b @ np.array(self._x[6:12]))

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

    @property
    def memory_state(self) -> np.ndarray:
        """The fluid-memory states z (empty for constant hydrodynamics)."""
        return self._z.copy()

    @property
    def radiation_memory_force(self) -> np.ndarray:
        """mu = C z (6), the memory part of the radiation force -mu (zeros for constant)."""
        if self.fluid_memory is None:
            return np.zeros(6)
        return self._memory_output @ self._z

    def get_state(self) -> dict[str, Any]:
        # floats round-trip exactly through JSON (repr), so the FMU state is restored exactly
        x = [float(v) for v in self._x] + [float(v) for v in self._z]
        return {"x": x, "time": float(self.time)}

    def set_state(self, state: dict[str, Any]) -> None:
        x = [float(v) for v in state["x"]]
        if len(x) != self._state_size:
            raise ValueError(f"ShipModel state needs {self._state_size} values, got {len(x)}")
        self._x = x[:_STATE_SIZE]
        self._z = np.array(x[_STATE_SIZE:], dtype=float)
        self.time = float(state["time"])

    # --- integration ----------------------------------------------------------------------
    def advance(
        self,
        duration: float,
        rudder_angle: float,
        thrust_ratio: float,
        loads: Loads | LoadsFunction,
        on_substep: SubstepCallback | None = None,
        damping: Any = None,
    ) -> None:
        """Advance by ``duration`` s with RK4 sub-steps <= max_internal_step.

        ``loads``: (contact_force, contact_point, external_force, external_moment), body frame,
        optionally followed by the further contacts' ((force, point), ...), held constant; or
        a callable ``loads(eta, nu)`` returning that tuple, evaluated at every RK stage.
        ``on_substep(eta, nu, h)`` is called after each sub-step.

        ``damping`` (constant loads only): C = -d(external force, moment)/d(nu), 6 x 6 (rows
        X Y Z K M N, columns u v w p q r), of the external loads at the start of the step.
        Where holding the loads over the step would make the damper's stiffest mode flip sign
        (h lambda_max(M^-1 C) > ``HELD_DAMPER_LIMIT``), the ship integrates the external loads
        as F_ext - C (nu - nu_start): a stiff damper (the soft soil's pore pressure,
        docs/theory.md §5.8) is integrated with the ship instead of being held, in sub-steps
        short enough for it (h lambda <= 1/2, where RK4's error on the damper's decay is 5e-4
        per sub-step). Below the limit the loads are held, as without ``damping``.
        """
        if not duration > 0.0:
            if duration == 0.0:
                return
            raise ValueError(f"duration {duration!r} s must be >= 0")
        n = max(1, math.ceil(duration / self._max_step - 1e-9))
        if damping is not None and not callable(loads):
            loads, n = self._linearised_loads(loads, np.asarray(damping, dtype=float), duration, n)
        h = duration / n
        control = (
            math.sin(rudder_angle),
            math.cos(rudder_angle),
            self.coefficients.thrust_nominal * thrust_ratio,
        )
        if self.fluid_memory is not None:
            self._advance_with_memory(n, h, control, loads, on_substep)
            return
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

    def _linearised_loads(
        self, loads: Loads, damping: np.ndarray, duration: float, n: int
    ) -> tuple[Loads | LoadsFunction, int]:
        """The constant ``loads`` with their external part linearised in nu about the current
        velocities (``advance``'s ``damping``), and the sub-step count for its stiffest mode;
        the loads unchanged where holding them is monotone (h lambda <= ``HELD_DAMPER_LIMIT``)."""
        if self._mass_matrix is None:  # constant: built once, not at every damped step
            self._mass_matrix = self.mass_matrix
        rate = float(np.abs(np.linalg.eigvals(np.linalg.solve(self._mass_matrix, damping))).max())
        if duration * rate <= HELD_DAMPER_LIMIT:
            return loads, n  # held over the step it decays without a sign flip: keep it held
        n = max(n, math.ceil(2.0 * duration * rate - 1e-9))
        force, point, external_force, external_moment, *further = loads
        held = np.concatenate(
            (np.asarray(external_force, float), np.asarray(external_moment, float))
        )
        nu0 = np.array(self._x[6:12])

        def linearised(eta: np.ndarray, nu: np.ndarray) -> Loads:
            f = held - damping @ (nu - nu0)
            return (force, point, f[0:3], f[3:6], *further)

        return linearised, n

    def _advance_with_memory(
        self,
        n: int,
        h: float,
        control: tuple[float, float, float],
        loads: Loads | LoadsFunction,
        on_substep: SubstepCallback | None,
    ) -> None:
        """``advance`` with the fluid memory: RK4 on (x, z). The RK4 stages of the linear
        z' = A z + B nu are precomputed maps of (z, nu_1..nu_4) (``_memory_rk4_maps``), so a
        sub-step costs four small matrix products instead of a loop over the states."""
        maps = self._memory_maps.get(h)
        if maps is None:
            if len(self._memory_maps) >= _MEMORY_MAPS_KEPT:
                self._memory_maps.clear()
            a, b, c = self.fluid_memory.matrices()
            maps = self._memory_maps[h] = _memory_rk4_maps(a, b, c, h)
        p_stage, q2, q3, q4, phi, r_nu = maps
        rates = self._rates
        flat = None if callable(loads) else _flatten_constant(loads)
        x, z = self._x, self._z
        nus = np.zeros(24)
        hh = 0.5 * h
        h6 = h / 6.0
        for _ in range(n):
            free = p_stage @ z
            nus[0:6] = x[6:12]
            k1 = rates(x, flat or _flatten_loads(loads, x), control, free[0:6].tolist())
            y = [a + hh * b for a, b in zip(x, k1)]
            nus[6:12] = y[6:12]
            mu = (free[6:12] + q2 @ nus[0:6]).tolist()
            k2 = rates(y, flat or _flatten_loads(loads, y), control, mu)
            y = [a + hh * b for a, b in zip(x, k2)]
            nus[12:18] = y[6:12]
            mu = (free[12:18] + q3 @ nus[0:12]).tolist()
            k3 = rates(y, flat or _flatten_loads(loads, y), control, mu)
            y = [a + h * b for a, b in zip(x, k3)]
            nus[18:24] = y[6:12]
            mu = (free[18:24] + q4 @ nus[0:18]).tolist()
            k4 = rates(y, flat or _flatten_loads(loads, y), control, mu)
            x = [
                a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)
            ]
            z = phi @ z + r_nu @ nus
            self._x, self._z = x, z
            self.time += h
            if on_substep is not None:
                on_substep(np.array(x[0:6]), np.array(x[6:12]), h)

    def _make_rates(self) -> Callable[..., list[float]]:
        """The right-hand side as a closure over the constants (fast local access)."""
        c = self.coefficients
        m, xg, zg = c.mass, c.x_g, c.z_g
        ixx, iyy, izz, ixz = c.inertia_xx, c.inertia_yy, c.inertia_zz, c.inertia_xz
        c33, c35, c44, c55 = c.c33, c.c35, c.c44, c.c55
        dn0, phi0, theta0 = self.equilibrium
        nonlinear = self.restoring.evaluate if self.restoring is not None else None
        d33, d44, d55 = c.d33, c.d44, c.d55
        memory = self.fluid_memory is not None
        if memory:
            # radiation damping replaces the guessed heave and pitch damping ratios; the
            # viscous roll damping d44 stays (docs/theory.md §10.4)
            d33 = d55 = 0.0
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

        def rates(
            x: Sequence[float], ld: tuple, control: tuple, mu: Sequence[float] = ()
        ) -> list[float]:
            """dx/dt; ``mu``: the fluid-memory force (potential flow only)."""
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
            if memory:
                # radiation memory: the force is -mu, mu = C z (docs/theory.md §10.7)
                xh -= mu[0]
                yh -= mu[1]
                zh -= mu[2]
                kh -= mu[3]
                mh -= mu[4]
                nh -= mu[5]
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


#: the body-frame DOF indices (u v w p q r) of the longitudinal and lateral mass blocks
_LONGITUDINAL, _LATERAL = (0, 2, 4), (1, 3, 5)
#: largest |A_ij(inf)| between a longitudinal and a lateral DOF, relative to
#: sqrt(A_ii A_jj), accepted as the BEM noise of a symmetric hull meshed with triangles that
#: are not mirror images (the generated coarse hull gives 1.1 %)
_ASYMMETRY_TOLERANCE = 5.0e-2
#: RK4 maps of the fluid memory kept per model: a fixed-step master uses one sub-step length,
#: a last shorter step or a variable-step master a few more (each map ~30 kB at 50 states)
_MEMORY_MAPS_KEPT = 8
#: RK4 is stable for h |lambda| below about 2.8 on the real and imaginary axes (Butcher 2016,
#: Numerical Methods for ODEs, section 23); 2.5 keeps a margin for the fluid-memory poles
_RK4_STABLE_STEP = 2.5


def _added_mass_blocks(
    database: HydroDatabase, parameters: Mapping[str, Any]
) -> tuple[tuple[tuple[float, ...], ...], tuple[tuple[float, ...], ...]]:
    """The longitudinal and lateral 3x3 blocks of the database's A(inf), symmetrised, after
    checking that the database is for this water (density, depth) and a symmetric hull."""
    where = database.source or "the hydrodynamic database"
    rho = float(parameters["water_density"])
    if abs(database.water_density - rho) > 1.0e-6 * rho:
        raise ValueError(
            f"{where}: computed for water_density = {database.water_density} kg/m3, but "
            f"parameter 'water_density' = {rho} kg/m3; use a database for this density"
        )
    depth = float(parameters.get("water_depth", math.nan))
    depth = math.inf if math.isnan(depth) else depth
    if depth != database.water_depth and not (
        math.isfinite(depth)
        and math.isfinite(database.water_depth)
        and abs(depth - database.water_depth) <= 1.0e-6 * depth
    ):
        raise ValueError(
            f"{where}: computed for water_depth = {database.water_depth} m (inf: deep), but "
            f"parameter 'water_depth' = {depth} m; use a database for this depth"
        )
    a = 0.5 * (database.added_mass_infinite + database.added_mass_infinite.T)
    scale = np.sqrt(np.abs(np.outer(np.diag(a), np.diag(a)))) + 1.0e-300
    cross = np.abs(a[np.ix_(_LONGITUDINAL, _LATERAL)]) / scale[np.ix_(_LONGITUDINAL, _LATERAL)]
    if float(cross.max()) > _ASYMMETRY_TOLERANCE:
        raise ValueError(
            f"{where}: A(inf) couples longitudinal and lateral motions "
            f"({float(cross.max()):.3g} of the diagonal, allowed <= {_ASYMMETRY_TOLERANCE}): "
            "the model needs a port-starboard symmetric hull"
        )

    def block(dofs: tuple[int, int, int]) -> tuple[tuple[float, ...], ...]:
        return tuple(tuple(float(a[i, j]) for j in dofs) for i in dofs)

    return block(_LONGITUDINAL), block(_LATERAL)


def _memory_rk4_maps(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, h: float
) -> tuple[np.ndarray, ...]:
    """One RK4 step of z' = A z + B nu(t), mu = C z, as linear maps of (z, nu_1..nu_4), the
    velocities at the four stages: mu_i = P_i z + Q_i (nu_1..nu_{i-1}) and
    z_new = Phi z + R (nu_1..nu_4). The same arithmetic as RK4 on the whole state, reordered.
    Returns (P (24, n) stacked P_1..P_4, Q_2 (6, 6), Q_3 (6, 12), Q_4 (6, 18), Phi, R)."""
    n = a.shape[0]
    width = n + 24
    z1 = np.zeros((n, width))
    z1[:, :n] = np.eye(n)

    def fed(stage: int) -> np.ndarray:
        m = np.zeros((n, width))
        m[:, n + 6 * stage : n + 6 * stage + 6] = b
        return m

    m1 = a @ z1 + fed(0)
    z2 = z1 + 0.5 * h * m1
    m2 = a @ z2 + fed(1)
    z3 = z1 + 0.5 * h * m2
    m3 = a @ z3 + fed(2)
    z4 = z1 + h * m3
    m4 = a @ z4 + fed(3)
    z_new = z1 + (h / 6.0) * (m1 + 2.0 * (m2 + m3) + m4)
    mus = [c @ zi for zi in (z1, z2, z3, z4)]
    p_stage = np.ascontiguousarray(np.vstack([mu[:, :n] for mu in mus]))
    q = [np.ascontiguousarray(mus[i][:, n : n + 6 * i]) for i in (1, 2, 3)]
    return (p_stage, *q, np.ascontiguousarray(z_new[:, :n]), np.ascontiguousarray(z_new[:, n:]))


def _check_memory_step(memory: FluidMemory, max_step: float) -> None:
    """Refuse fluid-memory poles too fast for RK4 at ``max_internal_step``."""
    poles = memory.poles()
    if poles.size and float(np.max(np.abs(poles))) * max_step > _RK4_STABLE_STEP:
        fastest = float(np.max(np.abs(poles)))
        raise ParameterError(
            "max_internal_step",
            max_step,
            f"<= {_RK4_STABLE_STEP / fastest:.4g} s: the fluid memory's fastest pole is "
            f"{fastest:.4g} rad/s and RK4 needs h |pole| <= {_RK4_STABLE_STEP}",
            "s",
        )


def ship_model(parameters: dict[str, Any]) -> ShipModel:
    """The ShipModel of checked ``parameters``, with its hydrodynamic database when
    ``hydrodynamics = "potential_flow"`` (``hydro_source.hydro_database_for``): what the FMU
    and the orchestrator's direct mode build."""
    database = None
    if parameters.get("hydrodynamics", "constant") == "potential_flow":
        from .hydro_source import hydro_database_for

        database = hydro_database_for(parameters)
    return ShipModel(parameters, hydro_database=database)


def _quadratic(mat: tuple, a: float, b: float, c: float) -> float:
    """0.5 x^T M x for a symmetric 3x3 ``mat``."""
    return 0.5 * (
        mat[0][0] * a * a
        + mat[1][1] * b * b
        + mat[2][2] * c * c
        + 2.0 * (mat[0][1] * a * b + mat[0][2] * a * c + mat[1][2] * b * c)
    )


def _flatten_constant(loads: Loads) -> tuple[float, ...]:
    """(F_c, M_c = r_c x F_c, F_ext, M_ext) as 12 floats. A fifth entry of ``loads``, the
    further contacts as (force, point) pairs, adds each to F_c and its r x F to M_c: the ship
    integrates the resultant contact wrench, whose power F_c . v + M_c . omega is the sum of
    the contacts' powers."""
    (fx, fy, fz), (rx, ry, rz), fe, me, *further = loads
    fx, fy, fz, rx, ry, rz = float(fx), float(fy), float(fz), float(rx), float(ry), float(rz)
    mx, my, mz = ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
    if further:
        for (gx, gy, gz), (sx, sy, sz) in further[0]:
            gx, gy, gz, sx, sy, sz = (
                float(gx),
                float(gy),
                float(gz),
                float(sx),
                float(sy),
                float(sz),
            )
            fx, fy, fz = fx + gx, fy + gy, fz + gz
            mx += sy * gz - sz * gy
            my += sz * gx - sx * gz
            mz += sx * gy - sy * gx
    return (
        fx,
        fy,
        fz,
        mx,
        my,
        mz,
        float(fe[0]),
        float(fe[1]),
        float(fe[2]),
        float(me[0]),
        float(me[1]),
        float(me[2]),
    )


def _flatten_loads(loads: LoadsFunction, x: Sequence[float]) -> tuple[float, ...]:
    return _flatten_constant(loads(np.array(x[0:6]), np.array(x[6:12])))
