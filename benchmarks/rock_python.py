"""The rock case's model Python per macro step, against the code before, in one process.

    python benchmarks/rock_python.py [--rounds 7]

The reference case (``examples/rock_grounding.toml``, 2000 macro steps of 0.02 s) is run once
FMI-free in the co-simulation's Gauss-Seidel scheme (``direct_coupling = "macro_step"``, the
FMI results bit for bit), recording what the BottomStructure and the ShipDynamics models are
given at every step. Then, in interleaved rounds (median of ``--rounds``):

- the structure's split-angle search (``_optimal_split_angle``) on the 1 646 recorded calls:
  now (the golden section with F_H written out at each evaluation) against the baseline (the
  same golden section calling F_H as a nested function, the code before);
- the structure's ``force`` + ``update`` replayed on the 2000 recorded steps;
- the ship's ``advance`` over one macro step with the recorded loads (no baseline: the RK4 is
  unchanged; its share of a step, for comparison).

Each baseline runs on the same model object and must give the same values bit for bit (the
script stops otherwise). Two byte-identical rewrites of the ship's RK4 were measured and not
kept: 16-element numpy arrays for the stages (118 against 90 us per step: slower), and
stages of the 12 kinematic states only (ratio 1.00). Figures: docs/performance.md §11.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time
import types
from pathlib import Path

import groundsim.fmus.bottom_structure.model as structure_model
import groundsim.fmus.ship_dynamics.model as ship_model
from groundsim.orchestrator.coupling import direct
from groundsim.orchestrator.coupling.master import exit_process
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
ROCK = ROOT / "examples" / "rock_grounding.toml"

_INV_PHI = structure_model._INV_PHI
_THETA_MIN, _THETA_MAX = structure_model._THETA_MIN, structure_model._THETA_MAX


def split_angle_baseline(self, tear: float, other: float, cos_g: float) -> float:
    """``_optimal_split_angle`` as it was (F_H a nested function): the baseline."""
    if self.constant_split is not None:
        return self.constant_split
    if tear <= 0.0:
        return _THETA_MAX
    mu = self.mu
    tan, sin, sqrt = math.tan, math.sin, math.sqrt

    def f(theta: float) -> float:
        s = sin(theta) * cos_g
        return (tear * sqrt(tan(theta)) + other) * (1.0 + mu * sqrt(1.0 - s * s) / s)

    lo = max(self.split_angle - 0.08, _THETA_MIN)
    hi = min(self.split_angle + 0.08, _THETA_MAX)
    for _ in range(2):
        a, b = lo, hi
        c = b - _INV_PHI * (b - a)
        e = a + _INV_PHI * (b - a)
        fc, fe = f(c), f(e)
        while b - a > 2.0e-5:
            if fc < fe:
                b, e, fe = e, c, fc
                c = b - _INV_PHI * (b - a)
                fc = f(c)
            else:
                a, c, fc = c, e, fe
                e = a + _INV_PHI * (b - a)
                fe = f(e)
        theta = 0.5 * (a + b)
        at_edge = (theta - lo < 1.0e-4 and lo > _THETA_MIN) or (
            hi - theta < 1.0e-4 and hi < _THETA_MAX
        )
        if not at_edge:
            return theta
        lo, hi = _THETA_MIN, _THETA_MAX
    return theta


def record():
    """The structure's split-angle calls and steps, the ship's states and loads, of one run."""
    scenario = load_scenario(ROCK).with_values({"master.direct_coupling": "macro_step"})
    calls, steps, ship_steps = [], [], []
    cls = structure_model.BottomStructureModel
    search, update = cls._optimal_split_angle, cls.update
    advance = ship_model.ShipModel.advance

    def recording_search(self, tear, other, cos_g):
        calls.append((self.split_angle, tear, other, cos_g))
        return search(self, tear, other, cos_g)

    def recording_update(self, penetration, cp, cv, dt):
        steps.append((float(penetration), tuple(map(float, cp)), tuple(map(float, cv)), dt))
        return update(self, penetration, cp, cv, dt)

    def recording_advance(self, duration, rudder, thrust, loads, on_substep=None):
        ship_steps.append((list(self._x), self.time, duration, rudder, thrust, loads))
        return advance(self, duration, rudder, thrust, loads, on_substep)

    cls._optimal_split_angle, cls.update = recording_search, recording_update
    ship_model.ShipModel.advance = recording_advance
    try:
        system = direct.DirectSystem.from_parameters(
            scenario.role("ship").complete,
            scenario.role("seabed").complete,
            scenario.role("structure").complete,
        )
        direct.simulate_macro_step(
            system,
            scenario.master.end_time,
            scenario.master.macro_step,
            scenario.master.output_interval,
            direct._control_function(scenario.controls),
        )
    finally:
        cls._optimal_split_angle, cls.update = search, update
        ship_model.ShipModel.advance = advance
    return system, calls, steps, ship_steps


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args(argv)
    system, calls, steps, ship_steps = record()
    structure, ship = system.structure, system.ship
    baseline_search = types.MethodType(split_angle_baseline, structure)

    def searches(fn):
        out = []
        for prev, tear, other, cos_g in calls:
            structure.split_angle = prev
            out.append(fn(tear, other, cos_g))
        return out

    def replay_structure(baseline: bool):
        if baseline:
            structure._optimal_split_angle = baseline_search
        structure.reset()
        out = []
        for d, cp, cv, dt in steps:
            out.append(tuple(structure.force(d, cp, cv)))
            structure.update(d, cp, cv, dt)
        if baseline:
            del structure._optimal_split_angle
        return out

    def replay_ship(fn):
        out = []
        for x, t, duration, rudder, thrust, loads in ship_steps:
            ship._x, ship.time = list(x), t
            fn(duration, rudder, thrust, loads)
            out.append(ship._x)
        return out

    checks = {
        "split angle": (
            searches(structure._optimal_split_angle),
            searches(baseline_search),
        ),
        "structure force": (replay_structure(False), replay_structure(True)),
    }
    for name, (now, before) in checks.items():
        if now != before:
            raise SystemExit(f"{name}: the code now and the baseline differ")

    def timed(fn, count):
        start = time.perf_counter()
        fn()
        return (time.perf_counter() - start) / count * 1e6

    rows = {
        "split-angle search (per call)": (
            lambda: searches(structure._optimal_split_angle),
            lambda: searches(baseline_search),
            len(calls),
        ),
        "structure force + update (per step)": (
            lambda: replay_structure(False),
            lambda: replay_structure(True),
            len(steps),
        ),
        "ship advance, one macro step": (
            lambda: replay_ship(ship.advance),
            None,
            len(ship_steps),
        ),
    }
    results = {name: ([], []) for name in rows}
    for _ in range(args.rounds):
        for name, (now, before, count) in rows.items():
            if before is not None:
                results[name][1].append(timed(before, count))
            results[name][0].append(timed(now, count))
    print(f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"load average {os.getloadavg()[0]:.2f}; median of {args.rounds} interleaved rounds")  # fmt: skip
    print(f"{'':38s} {'now us':>8s} {'before us':>10s} {'before/now':>11s}")
    for name, (now, before) in results.items():
        if not before:
            print(f"{name:38s} {statistics.median(now):8.2f}")
            continue
        ratios = [b / a for a, b in zip(now, before)]
        print(
            f"{name:38s} {statistics.median(now):8.2f} {statistics.median(before):10.2f} "
            f"{statistics.median(ratios):11.2f}"
        )
    print("results: bit-identical to the baseline (split angles, structure forces)")
    return 0


if __name__ == "__main__":
    exit_process(main())
