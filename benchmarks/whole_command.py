"""What a user waits for: whole ``groundsim run`` processes, and libcosim's whole process on
the same exported system, side by side on this machine.

    python benchmarks/whole_command.py [--repeat N] [--soft] [--baseline-python PY]

Each row is one command in a process of its own, timed from start to exit: median of N
rounds after one warm-up run of each (which fills the FMU build cache and the bytecode
cache), every round running every command once, so that a drift of the machine's speed hits
all rows alike (the children run with ``PYTHONDONTWRITEBYTECODE`` unset, as on a user's
machine):

- ``groundsim run examples/rock_grounding.toml --no-plots`` (three FMUs, Gauss-Seidel);
- the same with ``--direct`` (no FMI, the every-stage reference coupling) and with
  ``--direct-coupling macro_step`` (the co-simulation's results without FMI);
- libcosim (libcosimpy) loading and running the same system exported by
  ``groundsim export-osp``, recording every output at the scenario's output interval
  (``interop.osp.run_libcosim``), in its own process;
- with ``--soft``: ``examples/soft_grounding_test1.toml`` and its peak memory (max RSS), and
  once more as a hull's first run: in a cache folder that holds only the built FMUs, so the
  hull is generated and its soil tables are built and written in that process.

Each cell also gives the median CPU time (user + system) of that command's process, which
drifts less than the wall time on a machine other jobs share.

``--baseline-python PY`` runs the groundsim rows again with another interpreter whose
``groundsim`` is an earlier checkout (a virtual environment with that checkout installed in
editable mode), so before and after are measured in one run; ratios are baseline / now.

Then one more run of the rock case in a process that times its phases (imports, scenario and
results folder, master build = FMU extraction and instantiation, initialisation = hull mesh
and contact grid, the stepping loop, results), the breakdown docs/performance.md records, and
the goals of docs/performance.md §14 against this run's figures.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROCK = ROOT / "examples" / "rock_grounding.toml"
SOFT = ROOT / "examples" / "soft_grounding_test1.toml"

#: a child that runs a command and prints its own peak memory (max RSS of the grandchild, KiB)
PEAK = """
import resource, subprocess, sys
status = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
sys.exit(status)
"""

LIBCOSIM = """
import os, sys
from groundsim.orchestrator.interop.osp import run_libcosim
r = run_libcosim(sys.argv[1], output_interval=float(sys.argv[2]))
sys.stdout.flush()
os._exit(0 if r.complete else 1)
"""

#: the rock case with its phases timed (the same calls as ``groundsim run``)
PHASES = """
import time; T0 = time.perf_counter()
import sys
from groundsim.orchestrator import cli
T1 = time.perf_counter()
from groundsim.orchestrator.coupling import master as M
marks = {}
def wrap(name, fn):
    def timed(*a, **k):
        marks[name + "0"] = time.perf_counter()
        r = fn(*a, **k)
        marks[name + "1"] = time.perf_counter()
        return r
    return timed
M.Master.__init__ = wrap("build", M.Master.__init__)
M.Master._initialise = wrap("init", M.Master._initialise)
M.Master.run = wrap("run", M.Master.run)
status = cli.main(["run", sys.argv[1], "--no-plots", "--out", sys.argv[2]])
T2 = time.perf_counter()
phases = [
    ("interpreter start to first line", None),
    ("imports (groundsim.orchestrator.cli)", T1 - T0),
    ("scenario, results folder, FMU cache check", marks["build0"] - T1),
    ("master build (FMU extraction, instantiation)", marks["build1"] - marks["build0"]),
    ("initialisation (hull mesh, contact grid)", marks["init1"] - marks["init0"]),
    ("stepping loop", marks["run1"] - marks["init1"]),
    ("results, summary, exit", T2 - marks["run1"]),
]
for label, value in phases[1:]:
    print(f"{label}\\t{value:.4f}")
M.exit_process(status)
"""


def child_environment() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


#: CPU seconds (user + system) of each command, by the same keys as the wall times
CPU: dict[tuple[str, str], list[float]] = {}


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(command: list[str], env: dict[str, str], key: tuple[str, str] | None = None) -> float:
    """Wall seconds of ``command`` from start to exit; with ``key``, its CPU seconds (user +
    system of the child, which on a shared machine drift less than the wall time) go to
    ``CPU[key]``."""
    cpu = _children_cpu()
    start = time.perf_counter()
    proc = subprocess.run(command, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(command)}: status {proc.returncode}\n{proc.stderr[-2000:]}")
    if key is not None:
        CPU.setdefault(key, []).append(_children_cpu() - cpu)
    return wall


def peak_kib(command: list[str], env: dict[str, str]) -> int:
    proc = subprocess.run(
        [sys.executable, "-c", PEAK, *command], capture_output=True, text=True, env=env
    )
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(command)}: status {proc.returncode}\n{proc.stderr[-2000:]}")
    return int(proc.stdout.split()[-1])


def groundsim_of(python: str) -> str:
    return str(Path(python).with_name("groundsim"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--soft", action="store_true", help="also the soft-bed test-1 example")
    ap.add_argument("--baseline-python", default=None, help="interpreter of an earlier checkout")
    args = ap.parse_args(argv)
    env = child_environment()
    work = Path(tempfile.mkdtemp(prefix="whole_command_"))
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.processor() or '?'}, "
        f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.2f} at start"
    )
    print(f"median of {args.repeat} interleaved rounds after a warm-up; bytecode cache on\n")

    interpreters = [("now", sys.executable)]
    if args.baseline_python:
        interpreters.append(("baseline", args.baseline_python))
    cases = [
        ("rock, FMI", [str(ROCK), "--no-plots"]),
        ("rock, --direct", [str(ROCK), "--no-plots", "--direct"]),
        (
            "rock, --direct-coupling macro_step",
            [str(ROCK), "--no-plots", "--direct-coupling", "macro_step"],
        ),
    ]
    #: rows an earlier checkout cannot run (its CLI has no such option)
    new_only = {"rock, --direct-coupling macro_step"}
    if args.soft:
        cases.append(("soft test 1, FMI", [str(SOFT), "--no-plots"]))
    commands: dict[tuple[str, str], list[str]] = {}
    for case, extra in cases:
        for label, python in interpreters:
            if label == "baseline" and case in new_only:
                continue
            out = work / f"{label}_{case.replace(' ', '_').replace(',', '')}"
            commands[(case, label)] = [groundsim_of(python), "run", *extra, "--out", str(out)]
    # libcosim on the same system, exported once
    osp = work / "osp"
    subprocess.run(
        [groundsim_of(sys.executable), "export-osp", str(ROCK), str(osp)],
        check=True,
        capture_output=True,
        env=env,
    )
    from groundsim.orchestrator.scenario import load_scenario

    interval = load_scenario(ROCK).master.output_interval
    commands[("libcosim", "now")] = [sys.executable, "-c", LIBCOSIM, str(osp), repr(interval)]
    # interleaved: every round runs each command once, so a drift of the machine's speed
    # during the benchmark (seen here: x1.5 within minutes) hits all of them alike
    for command in commands.values():
        timed(command, env)  # warm-up: build cache, bytecode, page cache
    walls: dict[tuple[str, str], list[float]] = {key: [] for key in commands}
    for _ in range(args.repeat):
        for key, command in commands.items():
            walls[key].append(timed(command, env, key))
    results = {key: statistics.median(w) for key, w in walls.items()}

    print(f"| command | {' | '.join(label for label, _ in interpreters)} |")
    print(f"|---|{'---|' * len(interpreters)}")
    for case, _ in cases:
        cells = []
        for label, _ in interpreters:
            if (case, label) not in results:
                cells.append("n/a")
                continue
            cell = f"{results[(case, label)]:.3f} s ({statistics.median(CPU[(case, label)]):.3f} s CPU)"
            if case.startswith("soft"):
                cell += f", {peak_kib(commands[(case, label)], env) / 1024:.0f} MiB"
            cells.append(cell)
        print(f"| `groundsim run` {case} | {' | '.join(cells)} |")
    libcosim = results[("libcosim", "now")]
    libcosim_cpu = statistics.median(CPU[("libcosim", "now")])
    print(
        f"| libcosim, same exported system (`run_libcosim`) | {libcosim:.3f} s "
        f"({libcosim_cpu:.3f} s CPU) |"
    )
    rock = results[("rock, FMI", "now")]
    spread = walls[("rock, FMI", "now")]
    print(f"\nrock, FMI, now: runs {', '.join(f'{w:.3f}' for w in spread)} s")
    print(f"libcosim / groundsim run (rock, FMI): {libcosim / rock:.2f}")
    rock_cpu = statistics.median(CPU[("rock, FMI", "now")])
    print(f"libcosim / groundsim run (rock, FMI), CPU time: {libcosim_cpu / rock_cpu:.2f}")
    print(f"direct / FMI (rock): {results[('rock, --direct', 'now')] / rock:.2f}")
    if args.baseline_python:
        for case, _ in cases:
            if case in new_only:
                continue
            before, now = results[(case, "baseline")], results[(case, "now")]
            cpu_before = statistics.median(CPU[(case, "baseline")])
            cpu_now = statistics.median(CPU[(case, "now")])
            print(
                f"baseline / now, {case}: {before / now:.2f} (CPU time: {cpu_before / cpu_now:.2f})"
            )

    first_run = None
    if args.soft:
        first_run = soft_first_run(work, env)
        print(
            f"| `groundsim run` soft test 1, FMI, a hull's first run (nothing cached but the "
            f"FMUs) | {first_run[0]:.3f} s, {first_run[1]:.0f} MiB |"
        )

    print("\nphases of one rock run (now):")
    proc = subprocess.run(
        [sys.executable, "-c", PHASES, str(ROCK), str(work / "phases")],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    total = 0.0
    for line in proc.stdout.strip().splitlines():
        if "\t" not in line:
            continue  # the run's own summary table
        label, value = line.split("\t")
        total += float(value)
        print(f"  {label:<48} {float(value):.3f} s")
    print(f"  {'sum (interpreter start not included)':<48} {total:.3f} s")

    print("\ngoals (this run's medians):")
    goals = [
        ("rock, whole `groundsim run` <= 0.8 s", f"{rock:.3f} s", rock <= 0.8),
        ("rock, libcosim / groundsim >= 3", f"{libcosim / rock:.2f}", libcosim / rock >= 3.0),
        (
            "direct mode at least as fast as FMI",
            f"{results[('rock, --direct', 'now')] / rock:.2f}",
            results[("rock, --direct", "now")] <= rock,
        ),
    ]
    if args.soft:
        soft = results[("soft test 1, FMI", "now")]
        soft_mib = peak_kib(commands[("soft test 1, FMI", "now")], env) / 1024
        goals.append(("soft test 1, whole process <= 2 s", f"{soft:.3f} s", soft <= 2.0))
        goals.append(("soft test 1, <= 200 MB", f"{soft_mib:.0f} MiB", soft_mib * 1.048576 <= 200))
        assert first_run is not None
        goals.append(
            (
                "soft test 1, <= 200 MB on a hull's first run",
                f"{first_run[1]:.0f} MiB",
                first_run[1] * 1.048576 <= 200,
            )
        )
    for label, figure, met in goals:
        print(f"  {label:<48} {figure:>10}  {'met' if met else 'not met'}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


def soft_first_run(work: Path, env: dict[str, str]) -> tuple[float, float]:
    """(wall s, max RSS MiB) of soft test 1 in a cache folder holding only the built FMUs: the
    hull is generated, its soil tables built and written, the FMUs extracted, as on a user's
    first run of that hull."""
    from groundsim.orchestrator.fmu_build import ensure_fmus

    built = next(iter(ensure_fmus().values())).parent
    cache = work / "first_run_cache"
    shutil.copytree(built, cache / built.name)
    first_env = {**env, "GROUNDSIM_CACHE": str(cache)}
    command = [groundsim_of(sys.executable), "run", str(SOFT), "--no-plots"]
    start = time.perf_counter()
    kib = peak_kib([*command, "--out", str(work / "first_run")], first_env)
    wall = time.perf_counter() - start
    return wall, kib / 1024


if __name__ == "__main__":
    raise SystemExit(main())
