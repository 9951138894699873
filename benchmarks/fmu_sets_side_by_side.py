"""Two builds of the FMUs on the rock case, side by side in one process: per macro step, the
time of each instance's input set, ``fmi2DoStep`` and output get, and the stepping loop's CPU.

    python benchmarks/fmu_sets_side_by_side.py BEFORE_DIR NOW_DIR [--rounds 5]

``BEFORE_DIR`` and ``NOW_DIR`` are folders of .fmu files (e.g. ``<cache>/fmus-<hash>`` of the
build cache of an earlier checkout and of this one: each FMU carries its code under a
build-unique package name, so both sets load into one interpreter). The reference case
(``examples/rock_grounding.toml``, FMI, Gauss-Seidel, 2000 macro steps) runs with each set in
turn, in alternating order per round after one warm-up round each; medians over the rounds.
The host-side master is the same code for both, so the differences are the FMUs' own (the
models' Python and the adapters). The two runs' time series must be equal (else it stops).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from groundsim.orchestrator import run as run_module
from groundsim.orchestrator.coupling import master as master_module
from groundsim.orchestrator.scenario import load_scenario

ROCK = Path(__file__).resolve().parents[1] / "examples" / "rock_grounding.toml"
CALLS = ("set_inputs", "do_step", "get_outputs")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("now", type=Path)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args(argv)
    scenario = load_scenario(ROCK)
    steps = round(scenario.master.end_time / scenario.master.macro_step)
    spent: dict[tuple[str, str], float] = {}

    def timing(name: str) -> None:
        call = getattr(master_module.Instance, name)

        def timed(self, *a, **k):
            start = time.perf_counter()
            result = call(self, *a, **k)
            key = (self.name, name)
            spent[key] = spent.get(key, 0.0) + time.perf_counter() - start
            return result

        setattr(master_module.Instance, name, timed)

    for name in CALLS:
        timing(name)
    loop_start: list[float] = []
    initialise = master_module.Master._initialise

    def initialised(self, *a, **k):
        result = initialise(self, *a, **k)
        loop_start[:] = [time.process_time()]
        return result

    master_module.Master._initialise = initialised
    sets = {
        label: {p.stem: p for p in sorted(folder.glob("*.fmu"))}
        for label, folder in (("before", args.before), ("now", args.now))
    }
    calls: dict[str, list[dict[tuple[str, str], float]]] = {"before": [], "now": []}
    loops: dict[str, list[float]] = {"before": [], "now": []}
    series = {}
    print(
        f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"load average {os.getloadavg()[0]:.2f} at start"
    )
    for n in range(args.rounds + 1):
        for label in ("before", "now") if n % 2 else ("now", "before"):
            run_module.close_masters()
            spent.clear()
            result = run_module._run(scenario, False, sets[label], False)
            cpu = time.process_time() - loop_start[0]
            series[label] = result.timeseries.columns
            if n:  # the first round warms up
                calls[label].append(dict(spent))
                loops[label].append(cpu)
    for column, values in series["now"].items():
        if not np.array_equal(values, series["before"][column]):
            raise SystemExit(f"the two FMU sets give different {column!r}")
    print(f"median of {args.rounds} rounds, us per macro step ({steps} steps), wall per call:\n")
    print("| instance | call | before | now |")
    print("|---|---|---|---|")
    totals = {"before": 0.0, "now": 0.0}
    for key in sorted(calls["now"][0]):
        cells = []
        for label in ("before", "now"):
            us = statistics.median(r[key] for r in calls[label]) / steps * 1e6
            totals[label] += us
            cells.append(f"{us:.1f}")
        print(f"| {key[0]} | {key[1]} | {' | '.join(cells)} |")
    print(f"| sum | | {totals['before']:.1f} | {totals['now']:.1f} |")
    before, now = statistics.median(loops["before"]), statistics.median(loops["now"])
    print(f"\nstepping loop, CPU of the process: before {before:.3f} s, now {now:.3f} s")
    print(f"before / now: {before / now:.2f}; time series equal")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    status = main()
    sys.stdout.flush()
    master_module.exit_process(status)
