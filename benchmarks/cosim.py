"""Full reference case through the three-FMU co-simulation and in direct mode, one process.

    python benchmarks/cosim.py [--repeat N] [--scenario examples/rock_grounding.toml]

Prints the wall time of each (best of N runs after a warm-up run that extracts and loads the
FMUs, so FMU loading is reported separately), their ratio, the per-macro-step cost of the
master loop, and the speed goals: the 40-s reference case through FMI in at most 1.0 s
wall, and FMI no more than 1.5 x the direct mode.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def best_of(n: int, fn) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(n):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "examples" / "rock_grounding.toml"))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    m = scenario.master
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}"
    )
    print(
        f"case: {Path(args.scenario).name}, {m.end_time:g} s simulated, {m.algorithm}, "
        f"macro step {m.macro_step:g} s ({round(m.end_time / m.macro_step)} steps)"
    )

    t0 = time.perf_counter()
    first = run_scenario(scenario)  # builds (cache) and extracts/loads the FMUs once
    first_wall = time.perf_counter() - t0
    assert first.complete, first.error
    fmi, result = best_of(args.repeat, lambda: run_scenario(scenario))
    direct, direct_result = best_of(args.repeat, lambda: run_scenario(scenario, direct=True))
    steps = round(m.end_time / m.macro_step)
    print(f"first FMI run (FMU build cache check, extraction, loading): {first_wall:.3f} s")
    print(
        f"FMI co-simulation (3 FMUs, best of {args.repeat}): {fmi:.3f} s wall "
        f"= {1e6 * fmi / steps:.0f} us per macro step"
    )
    print(f"direct mode (same physics, monolithic RK4, best of {args.repeat}): {direct:.3f} s")
    print(f"ratio FMI / direct: {fmi / direct:.2f}")
    for key in ("stopping_distance", "dissipated_energy"):
        a, b = result.summary[key], direct_result.summary[key]
        print(f"  {key}: FMI {a:.6g}, direct {b:.6g} (relative difference {abs(a - b) / b:.2e})")
    print(
        f"target: FMI <= 1.0 s: {'met' if fmi <= 1.0 else 'NOT met'}; "
        f"FMI <= 1.5 x direct: {'met' if fmi <= 1.5 * direct else 'NOT met'}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
