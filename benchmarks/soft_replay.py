"""The Seabed's work per macro step of a soft grounding, against an earlier ``soft_soil.py``
replayed alongside it in the same process.

    python benchmarks/soft_replay.py [--cases 2.5:12,5.1:13,5.1:15] [--baseline-rev e06eb17]
                                     [--end 14]

Each case is ``examples/soft_grounding_test1.toml`` with ``initial_surge_velocity`` V and
``seabed_slope_upper`` 1/X (a Table-1-type run, ``V:X``). It is run once in the co-simulation's
Gauss-Seidel scheme without FMI (``direct_coupling = "macro_step"``, the FMI results bit for
bit), recording every ``SeabedModel.start`` / ``commit`` call (the Seabed FMU's whole work per
step: the soil evaluate, the history's commit and the damping matrix). The calls are then
replayed on two models of the same hull: one as the code is now, one whose ``SoftSeabed`` is
the ``fmus/seabed/soft_soil.py`` of ``--baseline-rev`` (read with ``git show``), in alternating
blocks of ``BLOCK`` commits (every commit on both, each timed by this process's CPU clock), so
that a drift of the machine's speed (docs/performance.md §9) hits both alike; a pause before
each block lets a BLAS worker thread's spin after the other model's last call end unbilled.
Printed per case: the mean buried panels, the CPU time per commit now and before, their ratio,
the number of commits whose outputs (every Seabed output port, the damping included) differ
and, of those outputs, the largest difference relative to the output's own largest magnitude
over the run (``--differences``: per output, that and the largest difference relative to the
value itself).
The poses are the recorded ones on both: a difference does not feed back into the motion.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from groundsim.fmus.seabed import model as seabed_model
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "soft_grounding_test1.toml"


def record(
    velocity: float, slope: float, end: float
) -> tuple[dict[str, Any], list[tuple[Any, ...]]]:
    """The Seabed's parameters and its start/commit calls over a whole run of the case."""
    calls: list[tuple[Any, ...]] = []
    params: dict[str, Any] = {}
    model = seabed_model.SeabedModel
    commit, start = model.commit, model.start

    def recording_commit(self, eta, nu, dt):
        calls.append(("commit", np.array(eta, float), np.array(nu, float), float(dt)))
        return commit(self, eta, nu, dt)

    def recording_start(self, eta, nu):
        params.update(self.parameters)
        calls.append(("start", np.array(eta, float), np.array(nu, float), 0.0))
        return start(self, eta, nu)

    scenario = load_scenario(EXAMPLE).with_values(
        {
            "ship.initial_surge_velocity": velocity,
            "seabed.seabed_slope_upper": slope,
            "master.direct_coupling": "macro_step",
            "master.end_time": end,
        }
    )
    model.commit, model.start = recording_commit, recording_start
    try:
        run_scenario(scenario, direct=True, plots=False)
    finally:
        model.commit, model.start = commit, start
    return params, calls


def baseline_soil(rev: str) -> Any:
    """``fmus/seabed/soft_soil.py`` of ``rev`` as a module of the seabed package."""
    text = subprocess.run(
        ["git", "show", f"{rev}:fmus/seabed/soft_soil.py"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    path = Path(tempfile.mkdtemp()) / "soft_soil_baseline.py"
    path.write_text(text)
    name = "groundsim.fmus.seabed.soft_soil_baseline"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: commits each model replays before the other takes over, and the pause between: OpenBLAS's
#: worker thread spins for about 0.11 s of CPU after a multithreaded call (a dot product of
#: more than 10 000 elements), which a commit-by-commit alternation billed to the other model
BLOCK = 100
PAUSE = 0.2


def replay(params: dict[str, Any], calls: list[tuple[Any, ...]], base: Any) -> dict[str, Any]:
    now = seabed_model.SeabedModel(params)
    before = seabed_model.SeabedModel(params)
    mesh = seabed_model.build_hull_mesh(before.parameters)
    before.soil = base.SoftSeabed(before.parameters, mesh)
    before._jacobian = before.soil.velocity_jacobian
    del mesh
    clock = time.process_time_ns
    spent = {id(now): 0, id(before): 0}
    differ = buried = 0
    # per output: largest |now - before|, largest |before|, largest |now - before| / |before|
    worst: dict[str, list[float]] = {}
    for first in range(0, len(calls), BLOCK):
        block = calls[first : first + BLOCK]
        outputs: dict[int, list[dict[str, Any]]] = {}
        for model in (now, before) if first // BLOCK % 2 == 0 else (before, now):
            time.sleep(PAUSE)
            outputs[id(model)] = []
            for kind, eta, nu, dt in block:
                t = clock()
                out = model.start(eta, nu) if kind == "start" else model.commit(eta, nu, dt)
                spent[id(model)] += clock() - t
                outputs[id(model)].append(
                    seabed_model.outputs_by_name(out, model.soil_work, model.damping)
                )
                if model is now:
                    last = now.soil._last_pose
                    buried += 0 if last is None or last[2] is None else last[2]["idx"].size
        for out_now, out_before in zip(outputs[id(now)], outputs[id(before)]):
            differ += out_now != out_before
            for name, b in out_before.items():
                a, b = float(out_now[name]), float(b)
                w = worst.setdefault(name, [0.0, 0.0, 0.0])
                w[0], w[1] = max(w[0], abs(a - b)), max(w[1], abs(b))
                if a != b:
                    w[2] = max(w[2], abs(a - b) / abs(b) if b else float("inf"))
    n = len(calls)
    return {
        "buried": buried / n,
        "now_us": spent[id(now)] / n / 1e3,
        "before_us": spent[id(before)] / n / 1e3,
        "differ": differ,
        "worst": worst,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="2.5:12,5.1:13,5.1:15")
    parser.add_argument("--baseline-rev", default="e06eb17")
    parser.add_argument("--end", type=float, default=14.0, help="simulated time [s]")
    parser.add_argument(
        "--differences", action="store_true", help="print each output's largest differences"
    )
    args = parser.parse_args(argv)
    base = baseline_soil(args.baseline_rev)
    print(f"baseline soft_soil.py: {args.baseline_rev}")
    print(
        "| case | commits | buried panels (mean) | now us | before us | before/now | differing "
        "| largest difference / output's largest magnitude |"
    )
    print("|---|---|---|---|---|---|---|---|")
    details = []
    for case in args.cases.split(","):
        v, x = (float(s) for s in case.split(":"))
        params, calls = record(v, 1.0 / x, args.end)
        r = replay(params, calls, base)
        scaled = {k: w[0] / w[1] for k, w in r["worst"].items() if w[1] > 0.0}
        top = max(scaled, key=scaled.get)
        print(
            f"| {v:g} m/s, 1:{x:g} | {len(calls)} | {r['buried']:.0f} | {r['now_us']:.0f} | "
            f"{r['before_us']:.0f} | {r['before_us'] / r['now_us']:.2f} | {r['differ']} | "
            f"{scaled[top]:.2e} ({top}) |",
            flush=True,
        )
        details.append((f"{v:g} m/s, 1:{x:g}", r["worst"]))
    if args.differences:
        for case, worst in details:
            print(
                f"\n{case}: output, largest |difference|, its / the output's largest magnitude, "
                "largest |difference| / |value|"
            )
            for name, (diff, scale, rel) in worst.items():
                if diff > 0.0:
                    print(f"  {name}: {diff:.3e}, {diff / scale:.2e}, {rel:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
