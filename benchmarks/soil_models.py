"""The two soft-soil models against each other and against the rock reference case, one process.

    python benchmarks/soil_models.py [--repeat N] [--compare]
    python benchmarks/soil_models.py --readings
    python benchmarks/soil_models.py --work [--drive PEDERSEN_PORE_PRESSURE_DRIVE]

Runs large-scale test 1 at 1:12 (``examples/soft_grounding_test1.toml``, the panel model) and
the same file with Pedersen's closed-form model
(``examples/soft_grounding_test1_pedersen1994.toml``), then the rock reference case
``examples/rock_grounding.toml``, each through the FMI co-simulation; prints the wall time of
each (best of N after a warm-up run that builds and loads the FMUs and the hull mesh) and the
ratios pedersen1994 / panel and pedersen1994 / rock. ``--compare`` adds the term-by-term
comparison of docs/validation.md section 1.9: along the pedersen1994 run, at a few times,
both models' pore-pressure, drained-rupture and friction forces at the same pose, and the
effective friction coefficient (reaction tangential to the slope / normal to it).
``--readings`` prints only the readings table of that section (no timings): the four cases
of Pedersen's Table 1 (each one edit of speed and slope of the pedersen1994 file), run at the
file's step in direct mode with the co-simulation's coupling (``direct_coupling =
"macro_step"``, FMI's results bit for bit), under each reading of the paper and each
neighbour of the calibrated forefoot tried there (one or two scenario keys each), against
his computed stopping distances. ``--work`` prints only the work table: along each of the
four runs of the file (the same mode), the work done on the ship by each soil force term
(pore pressure, drained rupture, friction; plane sides, forefoot and bottom), and the
sides' largest buried depth, 1/2 C_m V_R and pore force; ``--drive`` sets the file's
``pedersen_pore_pressure_drive`` for it.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
from pathlib import Path

import numpy as np
from cosim import best_of
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.seabed.model import SeabedModel
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def timed(path: Path, repeat: int) -> tuple[float, object]:
    scenario = load_scenario(path)
    run_scenario(scenario, plots=False)  # warm-up: FMU build and load, hull mesh cache
    return best_of(repeat, lambda: run_scenario(scenario, plots=False))


def effective_friction(force: np.ndarray, pitch: float, slope: float) -> float:
    """|reaction along the slope| / |reaction normal to it| of a body-frame soil force (x, z)
    in the ship's plane of symmetry: rotated by the pitch to the earth frame, then by the
    slope angle."""
    fx, fz = force[0], force[2]
    horizontal = math.cos(pitch) * fx + math.sin(pitch) * fz
    vertical = -math.sin(pitch) * fx + math.cos(pitch) * fz
    b = math.atan(slope)
    along = math.cos(b) * horizontal - math.sin(b) * vertical
    normal = math.sin(b) * horizontal + math.cos(b) * vertical
    return abs(along) / abs(normal) if normal else math.nan


def compare(times: tuple[float, ...] = (0.5, 1.0, 2.0, 3.0, 4.0)) -> None:
    closed = load_scenario(EXAMPLES / "soft_grounding_test1_pedersen1994.toml")
    panel_scenario = load_scenario(EXAMPLES / "soft_grounding_test1.toml")
    result = run_scenario(closed, plots=False)
    ts = result.timeseries
    models = {
        "pedersen1994": SeabedModel(closed.seabed),
        "panel": SeabedModel(panel_scenario.seabed),
    }
    slope = float(closed.seabed["seabed_slope_upper"])
    print(
        f"pedersen1994 test 1 at 1:12: stopping distance {result.summary['stopping_distance']:.2f} m"
    )
    print(
        "| t s | model | pore x, z kN | drained x, z kN | friction x, z kN | effective friction |"
    )
    print("|---|---|---|---|---|---|")
    names = ("north", "east", "down", "roll", "pitch", "yaw")
    rates = ("surge_velocity", "sway_velocity", "heave_velocity", "roll_rate", "pitch_rate",
             "yaw_rate")  # fmt: skip
    for t in times:
        i = int(np.argmin(np.abs(ts.time - t)))
        eta = np.array([ts[f"ShipDynamics.{n}"][i] for n in names])
        nu = np.array([ts[f"ShipDynamics.{n}"][i] for n in rates])
        j = max(i - 1, 0)
        nu_prev = np.array([ts[f"ShipDynamics.{n}"][j] for n in rates])
        dt = ts.time[i] - ts.time[j]
        nu_dot = (nu - nu_prev) / dt if dt > 0 else np.zeros(6)
        rotation = rotation_body_to_earth(*eta[3:])
        for name, model in models.items():
            c = model.soil.components(rotation, eta[:3], nu, nu_dot)
            mu = effective_friction(c["total"], float(eta[4]), slope)

            def kn(v: np.ndarray) -> str:
                return f"{v[0] / 1e3:.1f}, {v[2] / 1e3:.1f}"

            print(f"| {ts.time[i]:.1f} | {name} | {kn(c['pore'])} | {kn(c['drained'])} | "
                  f"{kn(c['friction'])} | {mu:.2f} |")  # fmt: skip


#: Pedersen's (1994) Table 1, computed column: (impact speed m/s, slope 1:X) -> distance m
TABLE_1 = {(2.5, 12): 10.9, (2.5, 14): 11.6, (5.1, 9): 16.6, (5.1, 11): 18.1}
#: the readings of docs/validation.md section 1.9: label -> the keys changed from the file
READINGS = {
    "record (the file as it is: forefoot raked 55 deg, 0.6 m wide)": {},
    "the generated hull's forefoot (vertical sharp stem; the previous record)": {
        "seabed.pedersen_stem_rake": 0.0,
        "seabed.pedersen_stem_half_breadth": 0.0,
    },
    "sharp stem raked 55 deg (no flat forefoot)": {"seabed.pedersen_stem_half_breadth": 0.0},
    "forefoot raked 50 deg": {"seabed.pedersen_stem_rake": math.radians(50.0)},
    "forefoot raked 57.5 deg": {"seabed.pedersen_stem_rake": math.radians(57.5)},
    "forefoot 0.4 m wide": {"seabed.pedersen_stem_half_breadth": 0.2},
    "forefoot 0.8 m wide": {"seabed.pedersen_stem_half_breadth": 0.4},
    "ship damping 0.2 (the test-1 file's ship)": {
        "ship.damping_ratio_heave": 0.2,
        "ship.damping_ratio_pitch": 0.2,
    },
    "w_a = v_n/2 (circle_mean)": {"seabed.pedersen_engelund_velocity": "circle_mean"},
    "w_a = 4 v_n/pi (plate_mean)": {"seabed.pedersen_engelund_velocity": "plate_mean"},
    "Darcy alone, eq. 5 (none)": {"seabed.pedersen_engelund_velocity": "none"},
    "sides plane_normal, bottom bed_normal (sides_plane_bottom_bed)": {
        "seabed.pedersen_pore_pressure_drive": "sides_plane_bottom_bed"
    },
}


def readings() -> None:
    base = load_scenario(EXAMPLES / "soft_grounding_test1_pedersen1994.toml")
    cases = " | ".join(f"{v} m/s 1:{x}" for v, x in TABLE_1)
    print(f"| reading (stopping distance m (deviation; energy balance error)) | {cases} |")
    print("|---|" + "---|" * len(TABLE_1))
    print("| Pedersen's model (paper) | " + " | ".join(f"{d}" for d in TABLE_1.values()) + " |")
    for label, keys in READINGS.items():
        cells = []
        for (speed, x), published in TABLE_1.items():
            values = {
                "ship.initial_surge_velocity": speed,
                "seabed.seabed_slope_upper": 1.0 / x,
                # the co-simulation's coupling without FMI: the record's figures bit for bit
                "master.direct_coupling": "macro_step",
                **keys,
            }
            result = run_scenario(base.with_values(values), direct=True, plots=False)
            d = result.summary["stopping_distance"]
            energy = 100.0 * result.summary["energy_balance_error"]
            cells.append(f"{d:.2f} ({100.0 * (d / published - 1.0):+.1f} %; {energy:.2f} %)")
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)


def work(drive: str | None = None) -> None:
    base = load_scenario(EXAMPLES / "soft_grounding_test1_pedersen1994.toml")
    if drive:
        base = base.with_values({"seabed.pedersen_pore_pressure_drive": drive})
    names = ("north", "east", "down", "roll", "pitch", "yaw")
    rates = ("surge_velocity", "sway_velocity", "heave_velocity", "roll_rate", "pitch_rate",
             "yaw_rate")  # fmt: skip
    kinds = ("side", "forefoot", "bottom")
    keys = [(kind, term) for kind in kinds for term in ("pore", "friction", "drained")]
    print("| case | stop m | soil work kJ | " + " | ".join(f"{k} {t} %" for k, t in keys)
          + " | side depth m | side 1/2 C_m V_R m3 | side pore kN |")  # fmt: skip
    print("|---|" + "---|" * (len(keys) + 5))
    for speed, x in TABLE_1:
        scenario = base.with_values(
            {
                "ship.initial_surge_velocity": speed,
                "seabed.seabed_slope_upper": 1.0 / x,
                "master.direct_coupling": "macro_step",
            }
        )
        result = run_scenario(scenario, direct=True, plots=False)
        ts = result.timeseries
        soil = SeabedModel(scenario.seabed).soil
        done = dict.fromkeys(keys, 0.0)
        depth = volume = pore = 0.0
        for i in range(1, len(ts.time)):
            eta = np.array([ts[f"ShipDynamics.{n}"][i] for n in names])
            nu = np.array([ts[f"ShipDynamics.{n}"][i] for n in rates])
            dt = ts.time[i] - ts.time[i - 1]
            nu_dot = (nu - np.array([ts[f"ShipDynamics.{n}"][i - 1] for n in rates])) / dt
            geo, terms = soil._reaction(rotation_body_to_earth(*eta[3:]), eta[:3], nu, nu_dot)
            v, w = nu[:3], nu[3:]
            for face, t in terms.items():
                kind = {"bottom": "bottom", "stem": "forefoot"}.get(face, "side")
                at_point = v + np.cross(w, t["point"])
                at_drained = v + np.cross(w, t["point_drained"])
                done[kind, "pore"] -= float(t["pore"] @ at_point) * dt
                done[kind, "friction"] -= float(t["friction"] @ at_point) * dt
                done[kind, "drained"] -= float(t["drained"] @ at_drained) * dt
                if kind == "side":
                    depth = max(depth, geo["faces"][face]["max_depth"])
                    volume = max(volume, 0.5 * geo["faces"][face]["added_volume"])
                    pore = max(pore, t["pore_magnitude"])
        total = sum(done.values())
        cells = " | ".join(f"{100.0 * done[k] / total:.0f}" for k in keys)
        print(f"| {speed} m/s 1:{x} | {result.summary['stopping_distance']:.2f} | "
              f"{total / 1e3:.0f} | {cells} | {depth:.2f} | {volume:.4f} | {pore / 1e3:.0f} |",
              flush=True)  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--compare", action="store_true")
    parser.add_argument("--readings", action="store_true")
    parser.add_argument("--work", action="store_true")
    parser.add_argument("--drive", default=None)
    args = parser.parse_args(argv)
    if args.readings or args.work:
        if args.readings:
            readings()
        if args.work:
            work(args.drive)
        return 0
    print(f"{platform.node()} ({os.cpu_count()} cores), load average {os.getloadavg()[0]:.1f}")
    cases = {
        "panel (test 1, 1:12)": EXAMPLES / "soft_grounding_test1.toml",
        "pedersen1994 (test 1, 1:12)": EXAMPLES / "soft_grounding_test1_pedersen1994.toml",
        "rock reference case": EXAMPLES / "rock_grounding.toml",
    }
    walls = {}
    for label, path in cases.items():
        wall, result = timed(path, args.repeat)
        walls[label] = wall
        steps = result.run_info["stats"]["macro_steps"] if hasattr(result, "run_info") else None
        extra = f", {steps} macro steps" if steps else ""
        print(f"{label}: {wall:.2f} s wall (best of {args.repeat}){extra}, "
              f"stopping distance {result.summary['stopping_distance']:.2f} m")  # fmt: skip
    closed = walls["pedersen1994 (test 1, 1:12)"]
    print(f"pedersen1994 / panel: {closed / walls['panel (test 1, 1:12)']:.2f}")
    print(f"pedersen1994 / rock reference: {closed / walls['rock reference case']:.2f}")
    if args.compare:
        compare()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
