"""Sensitivity of the 220,000 DWT tanker's soft grounding (``examples/soft_grounding_tanker.toml``)
to each assumption of the example, one change at a time (docs/validation.md chapter 4).

Every row is the example changed by ``Scenario.with_values`` and run through the FMI
co-simulation (the example's Gauss-Seidel master). The three results are the summary's
``stopping_distance`` and ``max_penetration`` and the final bow rise: the rise of the forward
perpendicular at the keel line (x = Lpp/2, z = T), as the summary's ``max_bow_rise`` measures
it, at the end of the run (the ship has stopped by then).

Variants that move the bow's underside (trim, bulb size and shape, hull-form targets) are
re-placed: the toe line is shifted so that the 1:6 face passes ``CLEARANCE`` below the hull's
lowest point at t = 0, as in the example, so that first contact still comes after the same
0.5 m of travel. The mesh rows keep the example's bed (the panel size's effect on where the
bow first touches is part of the discretisation error), and the toe-depth row moves the toe
seaward along the same 1:6 plane.

Usage: ``python benchmarks/tanker_sensitivity.py [--only LABEL_PART ...] [--list]``
(about 15 min for every row on the shared 2-core machine). It prints a markdown table; it
asserts nothing.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.seabed.bathymetry import BilinearSlope
from groundsim.fmus.seabed.model import build_hull
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "soft_grounding_tanker.toml"
#: vertical gap between the hull's lowest point and the bed at t = 0, as in the example [m]
CLEARANCE = 0.08
DEG = math.pi / 180.0

#: bulb of the example (radius = centre height: on the keel line), scaled by the bulb rows
BULB_RADIUS, BULB_LENGTH = 3.5, 8.0


def bulb(scale: float) -> dict[str, Any]:
    r = round(BULB_RADIUS * scale, 4)
    return {
        "seabed.bulb_radius": r,
        "seabed.bulb_length": round(BULB_LENGTH * scale, 4),
        "seabed.bulb_centre_height": r,
    }


#: an O-type (elliptic) bulb of the circle's section area, 1.25 times as wide and 1/1.25 as
#: high, on the keel line
ELLIPTIC_BULB = {
    "seabed.bulb_section": "ellipse",
    "seabed.bulb_radius": None,
    "seabed.bulb_half_breadth": 1.25 * BULB_RADIUS,
    "seabed.bulb_height": 2.0 * BULB_RADIUS / 1.25,
    "seabed.bulb_centre_height": BULB_RADIUS / 1.25,
}

LPP = 269.0
#: (group, label, changed values, re-place the bed)
VARIANTS: list[tuple[str, str, dict[str, Any], bool]] = [
    ("baseline", "baseline (the example)", {}, False),
    ("numerics", "mesh 0.7 m", {"seabed.mesh_resolution": 0.7}, False),
    ("numerics", "mesh 0.35 m", {"seabed.mesh_resolution": 0.35}, False),
    ("numerics", "mesh 0.25 m", {"seabed.mesh_resolution": 0.25}, False),
    (
        "numerics",
        "macro step 0.005 s",
        {"master.macro_step": 0.005, "ship.max_internal_step": 0.005},
        False,
    ),
    (
        "numerics",
        "macro step 0.02 s",
        {"master.macro_step": 0.02, "ship.max_internal_step": 0.02, "master.output_interval": 0.1},
        False,
    ),
    ("loading", "trim 0 (even keel)", {"ship.trim": 0.0}, True),
    ("loading", "trim 3.0 m by the head (opposite sense)", {"ship.trim": -3.0}, True),
    ("loading", "KG 9.5 m (-1 m)", {"ship.z_g": 3.7}, False),
    ("loading", "KG 11.5 m (+1 m)", {"ship.z_g": 1.7}, False),
    ("loading", "restoring linear", {"ship.restoring": "linear"}, False),
    ("hull", "bulb -30 % (R 2.45 m, nose 5.6 m)", bulb(0.7), True),
    ("hull", "bulb +30 % (R 4.55 m, nose 10.4 m)", bulb(1.3), True),
    ("hull", "elliptic bulb, same section (4.38 m x 2.8 m half-axes)", ELLIPTIC_BULB, True),
    ("hull", "depth D 16.5 m (-2 m)", {"seabed.depth": 16.5}, False),
    ("hull", "depth D 20.5 m (+2 m)", {"seabed.depth": 20.5}, False),
    ("hull", "LCB +1.7 % Lpp", {"seabed.hull_lcb": 0.017 * LPP}, True),
    ("hull", "LCB +3.3 % Lpp", {"seabed.hull_lcb": 0.033 * LPP}, True),
    ("hull", "Cwp 0.87", {"seabed.hull_waterplane_coefficient": 0.87}, True),
    ("hull", "Cwp 0.91", {"seabed.hull_waterplane_coefficient": 0.91}, True),
    ("soil", "friction angle 35 deg", {"seabed.soil_friction_angle": 35.0 * DEG}, False),
    ("soil", "friction angle 39 deg", {"seabed.soil_friction_angle": 39.0 * DEG}, False),
    ("soil", "submerged unit weight -10 %", {"seabed.soil_submerged_unit_weight": 9338.0}, False),
    ("soil", "submerged unit weight +10 %", {"seabed.soil_submerged_unit_weight": 11414.0}, False),
    ("soil", "steel-soil friction 0.30", {"seabed.steel_soil_friction": 0.30}, False),
    ("soil", "steel-soil friction 0.40", {"seabed.steel_soil_friction": 0.40}, False),
    (
        "soil",
        "pore pressure bed_normal (Pedersen's)",
        {"seabed.soil_pore_pressure_drive": "bed_normal"},
        False,
    ),
    (
        "soil",
        "pore pressure hull_normal (full Darcy ploughing)",
        {"seabed.soil_pore_pressure_drive": "hull_normal"},
        False,
    ),
    (
        "soil",
        "grains spherical (Engelund 800, 1.8)",
        {"seabed.soil_grain_shape": "spherical"},
        False,
    ),
    ("soil", "grains irregular (1500, 3.6)", {"seabed.soil_grain_shape": "irregular"}, False),
    ("set-up", "engine kept ahead (thrust_ratio 1)", {"controls.thrust_ratio": 1.0}, False),
    ("set-up", "toe at 20 m (same 1:6 plane)", {"seabed.seabed_toe_depth": 20.0}, False),
]


def lowest_gap(scenario: Scenario) -> tuple[float, float]:
    """(vertical gap between the bed and the hull at t = 0, upslope distance of that point)."""
    ship, seabed = scenario.ship, scenario.seabed
    mesh = build_hull(seabed).mesh
    rotation = rotation_body_to_earth(
        ship["initial_roll"], ship["initial_pitch"], ship["initial_yaw"]
    )
    origin = np.array([ship["initial_north"], ship["initial_east"], ship["initial_down"]])
    points = mesh.vertices @ rotation.T + origin
    bed = BilinearSlope(seabed)
    gap = bed.depth(points[:, 0], points[:, 1]) - points[:, 2]
    i = int(np.argmin(gap))
    return float(gap[i]), float(bed.upslope_distance(points[i, 0], points[i, 1]))


def placed(scenario: Scenario) -> Scenario:
    """``scenario`` with the toe line moved so the lowest point clears the 1:6 face by
    ``CLEARANCE`` (the face's depth changes by slope * shift at every point on it)."""
    for _ in range(3):
        seabed = scenario.seabed
        slope = seabed["seabed_slope_lower"]
        face = (seabed["seabed_toe_depth"] - seabed["seabed_break_depth"]) / slope
        gap, s = lowest_gap(scenario)
        if not 0.0 < s < face:
            raise RuntimeError(f"the lowest point is not over the lower slope (s = {s:.2f} m)")
        if abs(gap - CLEARANCE) < 1e-4:
            break
        north = seabed["seabed_toe_north"] + (CLEARANCE - gap) / slope
        scenario = scenario.with_values({"seabed.seabed_toe_north": round(north, 4)})
    return scenario


def run_case(scenario: Scenario) -> dict[str, float]:
    """The three results and the checks of one run through the FMI co-simulation."""
    t0 = time.perf_counter()
    result = run_scenario(scenario, plots=False)
    wall = time.perf_counter() - t0
    if result.status != "complete":
        raise RuntimeError(f"run incomplete: {result.error}")
    ts, summary = result.timeseries, result.summary
    ship, seabed = scenario.ship, scenario.seabed
    lpp, draught = float(ship["length_pp"]), float(ship["draught"])
    north, east, down, roll, pitch, yaw = (
        ts[f"ShipDynamics.{k}"] for k in ("north", "east", "down", "roll", "pitch", "yaw")
    )

    def keel(x: float) -> np.ndarray:  # earth position of the keel line at body x, per row
        point = np.array([x, 0.0, draught])
        return np.array(
            [
                (n, e, d) + rotation_body_to_earth(r, p, y) @ point
                for n, e, d, r, p, y in zip(north, east, down, roll, pitch, yaw)
            ]
        )

    fp, ap = keel(0.5 * lpp), keel(-0.5 * lpp)
    contact = ts["Seabed.in_contact"] > 0.5
    first = int(np.argmax(contact)) if contact.any() else len(ts.time) - 1
    u = ts["ShipDynamics.surge_velocity"]
    stopped = np.nonzero(np.abs(u[first:]) < 0.05)[0]
    stop = first + int(stopped[0]) if len(stopped) else len(ts.time) - 1
    bed = BilinearSlope(seabed)
    penetration = ts["Seabed.penetration"]
    late = ts.time >= ts.time[-1] - 5.0
    return {
        "stopping_distance": float(summary["stopping_distance"]),
        "max_penetration": float(summary["max_penetration"]),
        "final_bow_rise": float(fp[0, 2] - fp[-1, 2]),
        "max_bow_rise": float(summary["max_bow_rise"]),
        "energy_balance_error": float(summary["energy_balance_error"]),
        "first_contact": float(ts.time[first]),
        "stop_time": float(ts.time[stop]) if len(stopped) else math.nan,
        # where the FP stopped: metres upslope of the break line (negative: on the 1:6 face)
        "fp_past_break": float(bed.upslope_distance(fp[stop, 0], fp[stop, 1]) - bed.s_break),
        # the furrow still deepening at the end (the resting bow settling)
        "late_penetration_rise": float(penetration[-1] - penetration[late][0]),
        "stern_clearance": float(seabed["seabed_toe_depth"] - ap[:, 2].max()),
        "mass": float(scenario.hydrostatics["mass"]),
        "gm_t": float(scenario.hydrostatics["derived"]["gm_transverse"]),
        "wall": wall,
    }


def change(value: float, base: float) -> str:
    return f"{100.0 * (value / base - 1.0):+.1f}%"


def table(rows: list[tuple[str, str, dict[str, float]]]) -> list[str]:
    base = rows[0][2]
    out = [
        "| group | variant | stopping distance m | max penetration m | final bow rise m "
        "| max bow rise m | FP at the stop, m past the break | furrow deepening in the last 5 s m "
        "| first contact s | stop s | least stern clearance m | GM_T m | energy error | wall s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for group, label, r in rows:
        cells = [
            f"{r['stopping_distance']:.2f}",
            f"{r['max_penetration']:.3f}",
            f"{r['final_bow_rise']:.2f}",
        ]
        if r is not base:
            keys = ("stopping_distance", "max_penetration", "final_bow_rise")
            cells = [f"{c} ({change(r[k], base[k])})" for c, k in zip(cells, keys)]
        out.append(
            f"| {group} | {label} | "
            + " | ".join(cells)
            + f" | {r['max_bow_rise']:.2f} | {r['fp_past_break']:+.1f}"
            f" | {r['late_penetration_rise']:.3f} | {r['first_contact']:.2f}"
            f" | {r['stop_time']:.1f} | {r['stern_clearance']:.1f} | {r['gm_t']:.2f}"
            f" | {100.0 * r['energy_balance_error']:.3f}% | {r['wall']:.0f} |"
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--only", nargs="*", default=None, help="run the rows whose label contains any of these"
    )
    ap.add_argument("--list", action="store_true", help="list the rows and exit")
    args = ap.parse_args(argv)
    if args.list:
        for group, label, values, replace in VARIANTS:
            print(f"{group:9s} {label:55s} {'re-placed ' if replace else ''}{values}")
        return 0
    base = load_scenario(EXAMPLE)
    chosen = [VARIANTS[0]] + [
        v for v in VARIANTS[1:] if args.only is None or any(s in v[1] for s in args.only)
    ]
    rows: list[tuple[str, str, dict[str, float]]] = []
    t_start = time.perf_counter()
    for group, label, values, replace in chosen:
        if "seabed.seabed_toe_depth" in values:  # the same 1:6 plane, its toe moved along it
            bed = base.seabed
            shift = (values["seabed.seabed_toe_depth"] - bed["seabed_toe_depth"]) / bed[
                "seabed_slope_lower"
            ]
            values = {**values, "seabed.seabed_toe_north": bed["seabed_toe_north"] - shift}
        scenario = base.with_values(values)
        if replace:
            scenario = placed(scenario)
        r = run_case(scenario)
        rows.append((group, label, r))
        print(
            f"{label}: {r['stopping_distance']:.2f} m, {r['max_penetration']:.3f} m, "
            f"{r['final_bow_rise']:.2f} m (toe north {scenario.seabed['seabed_toe_north']:.2f} m, "
            f"mass {r['mass']:.4g} kg, wall {r['wall']:.0f} s)",
            flush=True,
        )
    print()
    print("\n".join(table(rows)))
    print(f"\n{len(rows)} runs in {time.perf_counter() - t_start:.0f} s wall")
    return 0


if __name__ == "__main__":
    from groundsim.orchestrator.coupling.master import exit_process

    # pythonfmu's exit-time teardown can abort a finished run (docs/interop.md)
    sys.stdout.flush()
    exit_process(main())
