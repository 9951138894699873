"""How the cost of a coupled run grows with hull-mesh size and with simulated time.

    python benchmarks/scaling.py

The reference case through the FMI co-simulation (Gauss-Seidel at the scenario's macro step):
(1) at mesh resolutions 4, 2 (default), 1 and 0.5 m for the first 12 s (contact from about
4 s); (2) at end times 10, 20 and 40 s with the default mesh. Prints panel counts, wall time
and time per macro step, and each against the default-mesh / shortest run in the same
process. The contact search is sub-block based, so the cost should grow far slower than the
panel count; the run cost should grow linearly with simulated time.
"""

from __future__ import annotations

import time
from pathlib import Path

from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def timed(scenario) -> float:
    run_scenario(scenario)  # warm: FMU extraction and hull build outside the timing
    t0 = time.perf_counter()
    r = run_scenario(scenario)
    wall = time.perf_counter() - t0
    assert r.complete, r.error
    return wall


def main() -> int:
    base = load_scenario(ROOT / "examples" / "rock_grounding.toml")
    ship = base.ship
    h = base.master.macro_step
    print("mesh size (12 s of the reference case, FMI, Gauss-Seidel):")
    baseline = None
    for resolution in (4.0, 2.0, 1.0, 0.5):
        panels = generate_hull(
            length_pp=ship["length_pp"],
            breadth=ship["breadth"],
            draught=ship["draught"],
            block_coefficient=ship["block_coefficient"],
            resolution=resolution,
        ).n_triangles
        wall = timed(
            base.with_values({"master.end_time": 12.0, "seabed.mesh_resolution": resolution})
        )
        baseline = wall if resolution == 2.0 else baseline
        print(
            f"  resolution {resolution:4.1f} m: {panels:7d} panels, {wall:.3f} s, "
            f"{1e6 * wall / round(12.0 / h):.0f} us per macro step"
        )
    print(f"  (default resolution 2.0 m: {baseline:.3f} s)")
    print("simulated time (default mesh, FMI, Gauss-Seidel):")
    first = None
    for end in (10.0, 20.0, 40.0):
        wall = timed(base.with_values({"master.end_time": end}))
        first = first or wall / end
        print(
            f"  {end:4.0f} s simulated: {wall:.3f} s wall, {wall / end * 1e3:.1f} ms per "
            f"simulated second ({wall / end / first:.2f} x the 10-s run's rate)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
