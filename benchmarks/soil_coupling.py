"""The soft bed's chatter at rest, and what the soil's velocity Jacobian in the ship does to it.

    python benchmarks/soil_coupling.py [--cases 5.1:13,5.1:15,2.5:12] [--end 14]

Each case is ``examples/soft_grounding_test1.toml`` with ``initial_surge_velocity`` V and
``seabed_slope_upper`` 1/X (a Table-1-type run, ``V:X``), run FMI-free in the co-simulation's
Gauss-Seidel scheme at the example's macro step (``direct_coupling = "macro_step"``, which
gives the FMI results bit for bit), two ways, interleaved in one process:

- ``explicit``: as the co-simulation runs today: the soil force and moment computed at the end
  of a step are held constant over the next;
- ``jacobian``: the same, plus the soil's velocity Jacobian C = -d(F, M)/d(nu) at the end of
  the step (finite differences of ``SeabedModel.evaluate``, at the same pose, so the contact
  geometry is reused), given to ``ShipModel.advance`` as ``damping``: over the next step the
  ship integrates F_n - C (nu - nu_n) in RK4 sub-steps short enough for its stiffest mode
  (h_s lambda_max(M^-1 C) <= 1/2). This is what an interface Jacobian would do through FMI
  (a pair of ports, not there yet).

Printed per case and variant: the summary's stopping distance and energy-balance error (the
soil's work from the Seabed's side, its trapezoidal ``soil_work`` of the reactions at the ends
of the steps), the balance with the soil's work from the ship's side (``external_work``, the
work of the force it was given: integration error only) and with the trapezoidal work of the
force the ship was given at the ends of each step (what the Seabed would count if it knew C),
the mean number of buried panels, the CPU time per step (this process only), the
vertical soil reaction's range and largest step-to-step change over the last 2 s (the ship at
rest), the explicit stability number h lambda_max(M^-1 C) at the end (above 2 the explicit
coupling is unstable: a two-step oscillation grows until the compressive-only pore pressure
clips it), and the wall time with its ratio to the explicit run. Figures: docs/performance.md
§11.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.orchestrator.coupling import direct
from groundsim.orchestrator.coupling.master import exit_process
from groundsim.orchestrator.results.run_result import TimeSeries
from groundsim.orchestrator.results.summary import summarize
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "soft_grounding_test1.toml"


def soil_jacobian(seabed, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """-d(F, M)/d(nu) of the soil reaction at a pose (``SoftSeabed.velocity_jacobian``)."""
    rotation = rotation_body_to_earth(float(eta[3]), float(eta[4]), float(eta[5]))
    return seabed.soil.velocity_jacobian(rotation, np.asarray(eta[0:3]), nu, seabed._nu_dot)


def run_case(scenario, jacobian: bool) -> dict[str, float]:
    """One run in the Gauss-Seidel macro-step scheme; the summary and the figures above."""
    m = scenario.master
    ship_spec, seabed_spec = scenario.role("ship"), scenario.role("seabed")
    system = direct.DirectSystem.from_parameters(ship_spec.complete, seabed_spec.complete, None)
    ship, seabed = system.ship, system.seabed
    controls = direct._control_function(scenario.controls)
    h = float(m.macro_step)
    n_steps = int(round(m.end_time / h))
    every = int(round(m.output_interval / h))
    mass_inverse = np.linalg.inv(ship.mass_matrix)
    s = seabed.start(ship.eta, ship.nu)
    rows = [system.output_values(s)]
    applied_work = 0.0  # work of the soil force the ship was given, trapezoidal per step
    buried = []
    start, cpu = time.perf_counter(), time.process_time()
    for n in range(n_steps):
        rudder, thrust = controls(n * h)
        f0 = np.concatenate((s.soil_force, s.soil_moment))
        loads = ((0.0, 0.0, 0.0), tuple(float(x) for x in s.contact_point), f0[:3], f0[3:])
        nu0 = ship.nu
        c = soil_jacobian(seabed, ship.eta, nu0) if jacobian and s.in_contact else None
        ship.advance(h, rudder, thrust, loads, damping=c)
        nu1 = ship.nu
        f1 = f0 if c is None else f0 - c @ (nu1 - nu0)  # the force at the step's end
        applied_work += 0.5 * h * (f0 @ nu0 + f1 @ nu1)
        s = seabed.commit(ship.eta, ship.nu, h)
        if s.in_contact:
            buried.append(seabed.soil._last_pose[2]["idx"].size)
        if (n + 1) % every == 0:
            rows.append(system.output_values(s))
    cpu = time.process_time() - cpu
    wall = time.perf_counter() - start
    names = list(rows[0])
    t = np.arange(len(rows)) * (every * h)
    ts = TimeSeries(t, {k: np.array([r[k] for r in rows]) for k in names})
    summary = summarize(scenario, ts)
    ke, pe = ts["ShipDynamics.kinetic_energy"], ts["ShipDynamics.potential_energy"]
    energy_in = ke[0] + pe[0] + ts["ShipDynamics.propulsion_work"][-1]
    energy_out = (
        ke[-1]
        + pe[-1]
        + ts["ShipDynamics.hydrodynamic_dissipation"][-1]
        - ts["ShipDynamics.external_work"][-1]
    )
    # the stability number of the explicit coupling at the end
    c = soil_jacobian(seabed, ship.eta, ship.nu)
    stiffness = float(np.abs(np.linalg.eigvals(mass_inverse @ c)).max())
    applied = ke[-1] + pe[-1] + ts["ShipDynamics.hydrodynamic_dissipation"][-1] - applied_work
    fz = ts["Seabed.soil_force_z"][t > m.end_time - 2.0]
    return {
        "stopping_distance_m": float(summary["stopping_distance"]),
        "energy_balance_error": float(summary["energy_balance_error"]),
        "energy_error_ship_side": float(abs(energy_in - energy_out) / energy_in),
        "energy_error_applied_trapezoid": float(abs(energy_in - applied) / energy_in),
        "fz_rest_min_kN": float(-fz.max() / 1e3),
        "fz_rest_max_kN": float(-fz.min() / 1e3),
        "fz_rest_step_change_kN": float(np.abs(np.diff(fz)).max() / 1e3),
        "h_lambda_max": h * stiffness,
        "buried_panels_mean": float(np.mean(buried)) if buried else 0.0,
        "cpu_ms_per_step": 1e3 * cpu / n_steps,
        "wall_s": wall,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="5.1:13,5.1:15,2.5:12")
    parser.add_argument("--end", type=float, default=14.0)
    parser.add_argument("--output-interval", type=float, default=0.005)
    args = parser.parse_args(argv)
    base = load_scenario(EXAMPLE)
    print(f"macro step {base.master.macro_step} s, end {args.end} s, load {os.getloadavg()[0]:.2f}")
    for case in args.cases.split(","):
        v, x = (float(a) for a in case.split(":"))
        scenario = base.with_values(
            {
                "ship.initial_surge_velocity": v,
                "seabed.seabed_slope_upper": 1.0 / x,
                "master.end_time": args.end,
                "master.output_interval": args.output_interval,
            }
        )
        explicit = run_case(scenario, jacobian=False)
        implicit = run_case(scenario, jacobian=True)
        for name, r in (("explicit", explicit), ("jacobian", implicit)):
            figures = "  ".join(f"{k} {r[k]:.6g}" for k in r if k != "wall_s")
            print(
                f"V {v:g} m/s 1:{x:g} {name:8s} {figures}  wall {r['wall_s']:.1f} s "
                f"({r['wall_s'] / explicit['wall_s']:.2f} x explicit)",
                flush=True,
            )
    print(f"load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    exit_process(main())
