"""Cost of the nonlinear restoring against the linear one on the 40-s reference case.

    python benchmarks/restoring_cost.py [--repeat N]

The reference case with its hydrostatics from the hull (``[ship] hydrostatics = "hull"``, the
typed C_wp, x_f and GM removed, G lowered to z_g = +1.0 m so that the generated hull floats
upright), run with ``restoring = "linear"`` and ``"nonlinear"`` in this process, FMI and direct
mode, best of N after a warm-up run. Prints each wall time, the ratio nonlinear / linear (the
goal: at most 1.5) and, separately, the one-off cost of building the restoring table, which is
paid at every FMU initialisation; and the summary quantities of both, to show what the
nonlinear restoring changes.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

from cosim import best_of  # the benchmarks' folder is sys.path[0] when run as a script
from groundsim.fmus.common.hull import build_hull_mesh
from groundsim.fmus.ship_dynamics.model import nonlinear_restoring

from groundsim import load_scenario, run_scenario

ROOT = Path(__file__).resolve().parents[1]
HULL_LOADED = {
    "ship.hydrostatics": "hull",
    "ship.z_g": 1.0,
    "ship.waterplane_coefficient": None,
    "ship.x_f": None,
    "ship.gm_transverse": None,
    "ship.gm_longitudinal": None,
    "ship.mass": None,
    "ship.x_g": None,
}
KEYS = ("stopping_distance", "max_penetration", "damage_length", "final_heel", "max_bow_rise")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}"
    )
    base = load_scenario(ROOT / "examples" / "rock_grounding.toml").with_values(HULL_LOADED)
    cases = {name: base.with_values({"ship.restoring": name}) for name in ("linear", "nonlinear")}
    p = cases["nonlinear"].ship
    t0 = time.perf_counter()
    mesh = build_hull_mesh(p)
    t1 = time.perf_counter()
    nonlinear_restoring(p)
    t2 = time.perf_counter()
    print(
        f"hull mesh ({mesh.n_triangles} panels): {t1 - t0:.3f} s; restoring table incl. the "
        f"mesh: {t2 - t1:.3f} s (one-off, at every ShipDynamics initialisation)"
    )
    times: dict[tuple[str, bool], float] = {}
    summaries = {}
    for direct in (False, True):
        for name, scenario in cases.items():
            run_scenario(scenario, direct=direct)  # warm-up: extraction, loading, caches
            wall, result = best_of(
                args.repeat, lambda s=scenario, d=direct: run_scenario(s, direct=d)
            )
            assert result.complete, result.error
            times[(name, direct)] = wall
            summaries[(name, direct)] = result.summary
            mode = "direct" if direct else "FMI"
            print(f"{mode:6s} {name:9s}: {wall:.3f} s (best of {args.repeat}, table included)")
    for direct in (False, True):
        mode = "direct" if direct else "FMI"
        ratio = times[("nonlinear", direct)] / times[("linear", direct)]
        print(f"{mode:6s} nonlinear / linear = {ratio:.2f} (goal <= 1.5)")
    print("summary (FMI)      linear      nonlinear")
    for key in KEYS:
        a, b = summaries[("linear", False)][key], summaries[("nonlinear", False)][key]
        print(f"  {key:18s} {a:10.4g} {b:10.4g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
