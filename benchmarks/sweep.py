"""Sweep throughput: cases per second with 1 and 2 Dask worker processes, the speed-up, and the
cost of one case through the FMI co-simulation versus the direct mode.

    python benchmarks/sweep.py [--sweep examples/sweep_rock.toml] [--cases 16] [--direct]

The same cases are first run one after another in this process (warm), the reference of the
sweep's per-case overhead. Throughput is measured in the steady state: a LocalCluster of N worker processes (one thread
each) is started, every worker runs one warm-up case (FMU extraction, instantiation, imports),
then the first ``--cases`` cases of the sweep are submitted at once and timed from submission
to the last result. Cluster start-up is printed separately. The per-case cost is measured in
this process (warm, master reused with reset) on the sweep's first case. The speed-up on a
2-core machine is bounded by 2 and drops when other processes share the cores: the load
average and the CPU share the workers actually got are printed for that reason.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

from groundsim.orchestrator.sweeps.design import Sweep, load_sweep
from groundsim.orchestrator.sweeps.runner import (
    _task,
    default_runner,
    execute_case,
    local_cluster,
)
from groundsim.orchestrator.sweeps.worker import CloseMastersPlugin

ROOT = Path(__file__).resolve().parents[1]


def _tasks(sweep: Sweep, n: int, direct: bool) -> list[dict]:
    return [
        _task(sweep, case, sweep.scenario_data(case), 1, direct, None) for case in sweep.cases()[:n]
    ]


def throughput(
    sweep: Sweep, workers: int, n: int, direct: bool
) -> tuple[float, float, float, float]:
    """(cluster start-up [s], cases per second in the steady state, CPU share [-]: the
    workers' process CPU time over their wall time per case, below 1 when other processes
    take the cores; the workers' process CPU time for the ``n`` cases [s], their own
    threads included)."""
    from distributed import Client, wait

    t0 = time.perf_counter()
    cluster = local_cluster(workers)  # the sweep runner's own workers
    client = Client(cluster)
    client.register_plugin(CloseMastersPlugin(), name=CloseMastersPlugin.name)
    startup = time.perf_counter() - t0
    try:
        tasks = _tasks(sweep, n, direct)
        addresses = list(client.scheduler_info()["workers"])
        warm = [
            client.submit(
                execute_case, tasks[0], workers=[a], pure=False, allow_other_workers=False
            )
            for a in addresses
        ]
        wait(warm)
        t1 = time.perf_counter()
        futures = client.map(execute_case, tasks, pure=False)
        results = client.gather(futures)
        elapsed = time.perf_counter() - t1
    finally:
        client.close()
        cluster.close()
    bad = [r["record"] for r in results if r["record"]["status"] != "complete"]
    if bad:
        print(
            f"  warning: {len(bad)} cases not complete, e.g. {bad[0]['case_id']}: {bad[0]['error']}"
        )
    records = [r["record"] for r in results]
    cpu = sum(r["cpu_time"] for r in records)
    share = cpu / sum(r["wall_time"] for r in records)
    return startup, n / elapsed, share, cpu


def cost_per_case(sweep: Sweep, direct: bool, repeats: int) -> float:
    """Median wall time [s] of the sweep's first case run in this process (warm)."""
    scenario = sweep.scenario(sweep.cases()[0])
    default_runner(scenario, direct=direct)  # warm-up: FMU load / imports
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        result = default_runner(scenario, direct=direct)
        times.append(time.perf_counter() - t)
        if not result.complete:
            raise RuntimeError(f"case failed: {result.error}")
    return statistics.median(times)


def in_process_cost(sweep: Sweep, n: int, direct: bool) -> tuple[float, float]:
    """Wall time [s] of the first ``n`` cases run one after another in this process, warm
    (master reused), each exactly as a worker runs it (``execute_case``: scenario, run,
    results files): the cost a sweep's scheduling and transfer add to is measured against
    this sum of the same cases. Returns (wall time, this process's CPU time) [s]."""
    tasks = _tasks(sweep, n, direct)
    execute_case(tasks[0])  # warm-up: FMU load / imports
    t, cpu = time.perf_counter(), time.process_time()
    for task in tasks:
        record = execute_case(task)["record"]
        if record["status"] != "complete":
            raise RuntimeError(f"case {record['case_id']} failed: {record.get('error')}")
    return time.perf_counter() - t, time.process_time() - cpu


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sweep", type=Path, default=ROOT / "examples" / "sweep_rock.toml")
    p.add_argument("--cases", type=int, default=16, help="cases per throughput measurement")
    p.add_argument("--repeats", type=int, default=3, help="repeats of the per-case cost")
    p.add_argument("--direct", action="store_true", help="throughput in direct mode (no FMI)")
    args = p.parse_args()
    sweep = load_sweep(args.sweep)
    mode = "direct" if args.direct else "FMI"
    print(f"sweep {args.sweep} ({sweep.n_cases} cases), {mode}, {os.cpu_count()} CPUs")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    fmi = cost_per_case(sweep, False, args.repeats)
    print(f"cost per case, FMI co-simulation : {fmi:.3f} s")
    try:
        direct = cost_per_case(sweep, True, args.repeats)
    except Exception as error:  # direct mode not available in this build
        print(f"cost per case, direct mode       : n/a ({type(error).__name__}: {error})")
    else:
        print(
            f"cost per case, direct mode       : {direct:.3f} s  (FMI / direct = {fmi / direct:.2f})"
        )
    alone, alone_cpu = in_process_cost(sweep, args.cases, args.direct)
    print(
        f"the same {args.cases} cases one after another in this process: {alone:.2f} s "
        f"({alone / args.cases:.3f} s per case)"
    )
    from groundsim.orchestrator.run import close_masters

    close_masters()

    rates, cpus = {}, {}
    for workers in (1, 2):
        startup, rate, share, cpus[workers] = throughput(sweep, workers, args.cases, args.direct)
        rates[workers] = rate
        print(
            f"{workers} worker(s): {rate:.2f} cases/s over {args.cases} cases "
            f"(cluster start-up {startup:.1f} s; workers got {100 * share:.0f} % of a core "
            "while running a case)"
        )
    print(f"speed-up 2 vs 1 workers: {rates[2] / rates[1]:.2f}")
    per_case = 1.0 / rates[1]
    print(
        f"per-case overhead of the sweep (1 worker, steady state, against the same cases in "
        f"one process): {100 * (per_case * args.cases / alone - 1.0):+.1f} %"
    )
    print(
        "the same in CPU time (the worker process, its own threads included, against this "
        f"process; less sensitive to the machine's speed drift): {100 * (cpus[1] / alone_cpu - 1.0):+.1f} %"
    )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
