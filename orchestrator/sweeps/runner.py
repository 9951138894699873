"""Run a sweep: every case on Dask worker processes, resumable, one atomic folder per case.

Output folder layout (docs/sweeps.md)::

    DIR/sweep.json              the sweep definition, its fingerprint and the mode
    DIR/cases/case_00042/       one folder per recorded case, written atomically:
        case.json               index, inputs, status, error, attempts, summary, wall time
        timeseries.csv, units.json, summary.json, run.json   (the run's results, if it ran)
    DIR/table.csv               every recorded case's inputs and summary values, one row each
    DIR/table.parquet           the same, when pyarrow is installed

Execution. ``workers=0`` runs in this process; otherwise a ``dask.distributed`` cluster runs
the cases: a ``LocalCluster`` of worker PROCESSES with one thread each (pythonfmu FMUs share
one interpreter per process, so parallelism is by processes, never threads), or the running
cluster at ``scheduler``. Workers only compute: each returns its case's files as bytes and
this (client) process writes the case folder into a temporary folder and renames it into
place, so a case folder is complete or absent, there is one writer, and no shared file system
is needed for the results. The FMUs are loaded once per worker process and reused with reset
(``orchestrator.run`` caches masters per process by system layout).

Resume. Re-running the same sweep into the same folder skips complete cases and recorded
invalid ones (validated again: same error, same record); a case absent from disk (never run,
or lost when its worker or this process died) runs with up to two attempts; a case recorded
as failed runs once more. A failure is always recorded with its error, never dropped.

Stopping. A stop request (``coupling.stop``: the console script's SIGINT/SIGTERM handler) is
checked between cases: nothing more is scheduled, the cases in flight are stopped at their
next step, and a case that ended "interrupted" is neither recorded nor charged an attempt: it
stays not done, so the next run does it. Only the case a dying worker was running is charged
an attempt: every case announces its start to the scheduler, and one lost before it started
is resubmitted free.
"""

from __future__ import annotations

import asyncio
import atexit
import contextlib
import functools
import importlib
import logging
import os
import signal
import socket
import sys
import tempfile
import threading
import time
import traceback
import uuid
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from groundsim.orchestrator.coupling import stop
from groundsim.orchestrator.fmu_build import source_hash
from groundsim.orchestrator.results.run_result import COMPLETE, INTERRUPTED
from groundsim.orchestrator.results.store import write_results
from groundsim.orchestrator.run import RUN_LOCK, close_masters, run_scenario
from groundsim.orchestrator.scenario import ScenarioError, parse_scenario
from groundsim.orchestrator.sweeps.design import Case, Sweep, SweepError, load_sweep
from groundsim.orchestrator.sweeps.store import (
    FAILED,
    INVALID,
    TABLE_CSV,
    TIMESERIES,
    _check_or_write_meta,
    build_table,
    clean_partial,
    read_records,
    read_table,
    write_case,
)

log = logging.getLogger("groundsim.sweep")

#: attempts a case gets in one invocation when it has no failure record (first try + 1 retry)
ATTEMPTS_NEW = 2
#: attempts a recorded failure gets when the sweep is run again
ATTEMPTS_RETRY = 1
#: cases submitted to Dask per worker thread: one running and one waiting, so a worker never
#: idles for a round trip to this process, and a large sweep is not all held by the scheduler
IN_FLIGHT_PER_THREAD = 2
#: times a case lost with its worker before it started is resubmitted free of charge; past
#: that each loss counts as an attempt, so a cluster whose workers keep dying still ends
FREE_RESUBMITS = 5
#: seconds between two looks at the stop request while waiting for Dask results
STOP_POLL = 0.2

#: a case runner: (validated scenario, direct=...) -> orchestrator.results.run_result.RunResult
Runner = Callable[..., Any]


# --- the worker side -----------------------------------------------------------------------
_RUNNERS: dict[str, Runner] = {}
_CLOSE_REGISTERED = False


def default_runner(scenario: Any, *, direct: bool = False) -> Any:
    """``orchestrator.run.run_scenario`` without plots (the sweep's default case runner)."""
    global _CLOSE_REGISTERED
    if not _CLOSE_REGISTERED and not direct:
        # free the cached FMU instances before the extracted FMUs are deleted at exit
        atexit.register(close_masters)
        _CLOSE_REGISTERED = True
    return run_scenario(scenario, direct=direct, plots=False)


def resolve_runner(spec: str | Runner | None) -> Runner:
    """``None`` -> the default runner; ``"package.module:function"`` -> that function."""
    if spec is None:
        return default_runner
    if callable(spec):
        return spec
    runner = _RUNNERS.get(spec)
    if runner is None:
        module, sep, name = spec.partition(":")
        if not sep or not module or not name:
            raise SweepError(f"runner {spec!r} is invalid; allowed: 'package.module:function'")
        try:
            runner = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError) as error:
            raise SweepError(f"runner {spec!r} cannot be loaded: {error}") from None
        _RUNNERS[spec] = runner
    return runner


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """Hash of the physics sources (``orchestrator.fmu_build.source_hash``), once per process:
    recorded with every case so a resumed sweep shows whether the code changed in between."""
    return source_hash()


def is_interrupted(status: str | None, error: str | None) -> bool:
    """Whether a run (or a case record) was stopped on request rather than failing: status
    "interrupted", or an error that says so (runners that report a stop as "incomplete")."""
    if status == INTERRUPTED:
        return True
    return status != COMPLETE and (error or "").startswith("interrupted")


def _announce_start(task: Mapping[str, Any]) -> None:
    """Tell the scheduler that this case starts running (a Dask ``Event`` named by the task):
    if the worker then dies, the case is charged an attempt; if it died before, it is not."""
    name = task.get("started_event")
    if not name:
        return
    try:
        from distributed import Event

        Event(name).set()
    except Exception as error:  # the case still runs; a loss would be resubmitted free
        log.warning("case %s: start not announced to the scheduler: %s", task["case_id"], error)


def execute_case(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one case (in a worker process); returns ``{"record": ..., "files": {name: bytes}}``.

    Never raises for a failing case: a scenario error gives status "invalid", an incomplete
    run or an exception from the runner gives "failed" with the error, a run stopped on
    request gives "interrupted" (never written: the case is not done).
    """
    wall, cpu = time.perf_counter(), time.process_time()
    record: dict[str, Any] = {
        "case_id": task["case_id"],
        "index": task["index"],
        "inputs": task["inputs"],
        "attempt": task["attempt"],
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "code_version": code_version(),
        "summary": None,
        "run_wall_time": None,
    }
    files: dict[str, bytes] = {}
    try:
        scenario = parse_scenario(task["scenario_data"], task["base_path"])
    except ScenarioError as error:
        record.update(status=INVALID, error=str(error), wall_time=time.perf_counter() - wall)
        return {"record": record, "files": files}
    try:
        runner = resolve_runner(task.get("runner"))
        with RUN_LOCK:
            _announce_start(task)
            result = runner(scenario, direct=bool(task["direct"]))
        if is_interrupted(result.status, result.error):
            record.update(status=INTERRUPTED, error=result.error)
            record["wall_time"] = time.perf_counter() - wall
            return {"record": record, "files": files}
        with tempfile.TemporaryDirectory(prefix="groundsim-case-") as tmp:
            write_results(tmp, result, plots=False, scenario=scenario)
            for p in sorted(Path(tmp).iterdir()):
                if p.is_file() and (task.get("timeseries", True) or p.name not in TIMESERIES):
                    files[p.name] = p.read_bytes()
        record["summary"] = result.summary
        record["run_wall_time"] = float(result.wall_time)
        if result.complete:
            record.update(status=COMPLETE, error=None)
        else:
            record.update(status=FAILED, error=result.error or "run incomplete (no message)")
    except Exception as error:  # the runner itself failed: record it, keep the sweep going
        tail = traceback.format_exc(limit=-3)
        record.update(status=FAILED, error=f"{type(error).__name__}: {error}", traceback=tail)
    record["wall_time"] = time.perf_counter() - wall
    record["cpu_time"] = time.process_time() - cpu  # < wall_time when the cores are shared
    return {"record": record, "files": files}


# --- the client side: case folders -----------------------------------------------------------
# --- progress --------------------------------------------------------------------------------


class _Progress:
    """A tqdm bar over cases on a terminal; otherwise a log line about every 10 %."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.done, self.failed = total, 0, 0
        self.bar = None
        self.enabled = enabled
        self.next_report = 0.1
        if enabled and total and sys.stderr.isatty():
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, unit="case", desc="sweep", dynamic_ncols=True)
            except ImportError:  # pragma: no cover
                self.bar = None

    def update(self, status: str) -> None:
        self.done += 1
        self.failed += status != COMPLETE
        if self.bar is not None:
            self.bar.set_postfix(failed=self.failed, refresh=False)
            self.bar.update(1)
        elif self.enabled and self.done >= self.next_report * self.total:
            print(
                f"sweep: {self.done}/{self.total} cases run, {self.failed} not complete",
                file=sys.stderr,
                flush=True,
            )
            while self.next_report * self.total <= self.done:
                self.next_report += 0.1

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# --- running ---------------------------------------------------------------------------------
@dataclass
class SweepOutcome:
    """What a ``run_sweep`` call did and where the sweep stands."""

    out_dir: Path
    n_cases: int
    ran: int  #: case attempts run by this call
    skipped: int  #: cases already recorded and not rerun
    complete: int
    failed: int
    invalid: int
    wall_time: float
    table: Path
    #: stopped on request (a signal, Ctrl-C) before every case was done; the cases not done
    #: (including the ones stopped midway) run when the sweep is run again
    interrupted: bool = False

    @property
    def missing(self) -> int:
        return self.n_cases - self.complete - self.failed - self.invalid


#: the cases to run: (case, attempts allowed in this call, attempts recorded before)
Todo = list[tuple[Case, int, int]]


def _task(
    sweep: Sweep,
    case: Case,
    data: dict[str, Any],
    attempt: int,
    direct: bool,
    runner: Any,
    timeseries: bool = True,
) -> dict[str, Any]:
    return {
        "timeseries": timeseries,
        "case_id": case.case_id,
        "index": case.index,
        "inputs": case.inputs,
        "scenario_data": data,
        "base_path": str(sweep.base_path),
        "attempt": attempt,
        "direct": direct,
        "runner": runner,
    }


def plan_cases(
    sweep: Sweep, out_dir: Path, *, retry_failed: bool = True
) -> tuple[Todo, list[dict[str, Any]], int]:
    """(to run, invalid records to write, number skipped). Every case is validated here,
    before anything runs; a stop request ends the validation early (nothing has run yet).
    The scenario data of a case is rebuilt when it is submitted, not held for every case."""
    records = read_records(out_dir)
    todo: Todo = []
    invalid: list[dict[str, Any]] = []
    skipped = 0
    for case in sweep.cases():
        if stop.stop_requested():
            break
        rec = records.get(case.case_id)
        if rec is not None and rec.get("status") == COMPLETE:
            skipped += 1
            continue
        try:
            parse_scenario(sweep.scenario_data(case), sweep.base_path)
        except ScenarioError as error:
            if rec is not None and rec.get("status") == INVALID and rec.get("error") == str(error):
                skipped += 1
                continue
            invalid.append(
                {
                    "case_id": case.case_id,
                    "index": case.index,
                    "inputs": case.inputs,
                    "status": INVALID,
                    "error": str(error),
                    "attempts": 0,
                    "summary": None,
                }
            )
            continue
        prior = int(rec.get("attempts", 0)) if rec is not None else 0
        if rec is not None and rec.get("status") == FAILED:
            if not retry_failed:
                skipped += 1
                continue
            todo.append((case, ATTEMPTS_RETRY, prior))
        else:
            todo.append((case, ATTEMPTS_NEW, prior))
    return todo, invalid, skipped


def run_sweep(
    sweep: Sweep | Path | str,
    out_dir: Path | str,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    direct: bool = False,
    progress: bool = False,
    runner: str | Runner | None = None,
    retry_failed: bool = True,
    timeseries: bool = True,
) -> SweepOutcome:
    """Run (or resume) ``sweep`` into ``out_dir``; returns a ``SweepOutcome``.

    ``workers``: worker processes of the embedded LocalCluster (default: the CPU count);
    ``0`` runs the cases in this process without Dask. ``scheduler``: address of a running
    Dask scheduler (``tcp://host:8786``) to use instead. ``direct``: run the direct mode
    instead of the FMI co-simulation. ``runner``: ``"module:function"`` case runner
    ``(scenario, direct=...) -> RunResult`` (default ``orchestrator.run.run_scenario``).
    ``retry_failed``: run recorded failures once more. ``timeseries=False`` keeps only the
    summary and run record of each case (no ``timeseries.csv``: about 200 kB less per case).

    A stop request (``coupling.stop``, set by the console script's signal handlers) or a
    case that ends "interrupted" stops the sweep between cases: the outcome says
    ``interrupted``, and the cases not done run when the sweep is run again.
    """
    wall = time.perf_counter()
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    if workers is not None and workers < 0:
        raise SweepError(f"workers = {workers} is invalid; allowed: an integer >= 0")
    if scheduler is not None and workers == 0:
        raise SweepError("--workers 0 (in-process) and --scheduler exclude each other")
    out = Path(out_dir)
    mode = "direct" if direct else "fmi"
    _check_or_write_meta(out, sweep, mode)
    clean_partial(out)
    todo, invalid, skipped = plan_cases(sweep, out, retry_failed=retry_failed)
    for rec in invalid:
        write_case(out, rec, {})
    ran, interrupted = 0, stop.stop_requested()
    if todo and not interrupted:
        bar = _Progress(len(todo), progress)
        try:
            if scheduler is None and workers == 0:
                ran, interrupted = _run_in_process(
                    sweep, out, todo, direct, runner, bar, timeseries
                )
            else:
                ran, interrupted = _run_dask(
                    sweep, out, todo, direct, runner, bar, workers, scheduler, timeseries
                )
        finally:
            bar.close()
            build_table(out)
    else:
        build_table(out)
    records = read_records(out)
    counts = {
        s: sum(r.get("status") == s for r in records.values()) for s in (COMPLETE, FAILED, INVALID)
    }
    return SweepOutcome(
        out_dir=out,
        n_cases=sweep.n_cases,
        ran=ran,
        skipped=skipped,
        complete=counts[COMPLETE],
        failed=counts[FAILED],
        invalid=counts[INVALID],
        wall_time=time.perf_counter() - wall,
        table=out / TABLE_CSV,
        interrupted=interrupted,
    )


class _Book:
    """Attempt bookkeeping shared by the executors."""

    def __init__(self, todo: Iterable[tuple[Case, int, int]]) -> None:
        self.entries = {c.case_id: (c, allowed, prior) for c, allowed, prior in todo}
        self.tried: dict[str, int] = dict.fromkeys(self.entries, 0)

    def finish(self, out: Path, outcome: Mapping[str, Any]) -> bool:
        """Record an attempt's outcome; True if the case should be tried again."""
        record = dict(outcome["record"])
        case_id = record["case_id"]
        _, allowed, prior = self.entries[case_id]
        self.tried[case_id] += 1
        record["attempts"] = prior + self.tried[case_id]
        if record["status"] == FAILED and self.tried[case_id] < allowed:
            log.info("case %s failed (%s); retrying", case_id, record.get("error"))
            return True
        write_case(out, record, outcome.get("files", {}))
        return False


def _run_in_process(
    sweep: Sweep,
    out: Path,
    todo: Todo,
    direct: bool,
    runner: Any,
    bar: _Progress,
    timeseries: bool = True,
) -> tuple[int, bool]:
    """(attempts run, interrupted)."""
    book = _Book(todo)
    ran = 0
    for case, _, _ in todo:
        attempt = 1
        while True:
            if stop.stop_requested():
                return ran, True
            task = _task(
                sweep, case, sweep.scenario_data(case), attempt, direct, runner, timeseries
            )
            outcome = execute_case(task)
            if outcome["record"]["status"] == INTERRUPTED:
                return ran, True  # not recorded, not charged: the case stays not done
            ran += 1
            if not book.finish(out, outcome):
                break
            attempt += 1
        bar.update(outcome["record"]["status"])
    return ran, False


def _worker_died(case: Case, attempt: int, error: BaseException) -> dict[str, Any]:
    return {
        "record": {
            "case_id": case.case_id,
            "index": case.index,
            "inputs": case.inputs,
            "attempt": attempt,
            "status": FAILED,
            "error": f"the worker running this case died or the task failed: "
            f"{type(error).__name__}: {error}",
            "summary": None,
        },
        "files": {},
    }


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ignore SIGINT while the embedded cluster starts its worker processes: they inherit
    the disposition (Python and Dask leave an ignored SIGINT ignored), so Ctrl-C, which the
    terminal sends to the whole process group, reaches only this process, whose handler
    stops the sweep in order; a Dask worker process would die of it, and its case with it.
    (A Ctrl-C during these seconds is lost; a worker restarted later ignores SIGINT through
    ``worker.IgnoreSigintPlugin``.)"""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old if old is not None else signal.SIG_DFL)


class _DaskRun:
    """The cases on a Dask cluster: at most ``IN_FLIGHT_PER_THREAD`` per worker thread at a
    time, each announcing its start, so a worker's death charges only the case it ran."""

    def __init__(
        self,
        client: Any,
        out: Path,
        todo: Todo,
        make_task: Callable[[Case, int], dict[str, Any]],
        bar: _Progress,
    ) -> None:
        self.client, self.out, self.bar = client, out, bar
        self.book = _Book(todo)
        self.queue = deque(case for case, _, _ in todo)
        self.make_task = make_task
        self.tag = uuid.uuid4().hex[:8]
        #: future key -> (case, attempt, free resubmissions so far, future)
        self.flights: dict[str, tuple[Case, int, int, Any]] = {}
        self.ran = 0
        self.threads, self.threads_at = 1, -1.0

    def _limit(self) -> int:
        now = time.monotonic()
        if now - self.threads_at > 1.0:  # workers come and go: look again now and then
            with contextlib.suppress(Exception):
                self.threads = max(1, sum(self.client.nthreads().values()))
            self.threads_at = now
        return IN_FLIGHT_PER_THREAD * self.threads

    def _submit(self, case: Case, attempt: int, free: int) -> None:
        key = f"groundsim-{self.tag}-{case.case_id}-{attempt}-{free}"
        task = self.make_task(case, attempt)
        task["started_event"] = key
        fut = self.client.submit(execute_case, task, key=key, pure=False, priority=-case.index)
        self.flights[key] = (case, attempt, free, fut)

    def _started(self, key: str) -> bool:
        """Whether the case of ``key`` announced its start (True if the scheduler cannot say:
        then the loss is charged, as a worker's death always was)."""
        from distributed import Event

        try:
            return bool(Event(key, client=self.client).is_set())
        except Exception:
            return True

    def _forget(self, key: str) -> None:
        from distributed import Event

        with contextlib.suppress(Exception):  # the scheduler holds set events until cleared
            Event(key, client=self.client).clear()

    def run(self) -> bool:
        """Run every case; True if a stop request (or an interrupted case) ended it early."""
        from distributed import wait

        while self.queue or self.flights:
            if stop.stop_requested():
                return True
            limit = self._limit()
            while self.queue and len(self.flights) < limit:
                self._submit(self.queue.popleft(), 1, 0)
            futures = [f for _, _, _, f in self.flights.values()]
            try:  # wake up now and then to look at the stop request
                done = wait(futures, timeout=STOP_POLL, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                continue
            for fut in sorted(done, key=lambda f: self.flights[f.key][0].index):
                if stop.stop_requested():
                    return True
                if self._settle(fut.key):
                    return True
        return False

    def _settle(self, key: str, *, resubmit: bool = True) -> bool:
        """Record the finished future ``key`` (or resubmit it); True if it was interrupted."""
        case, attempt, free, fut = self.flights.pop(key)
        try:
            outcome, lost = fut.result(), None
        except (Exception, asyncio.CancelledError) as error:  # KilledWorker, lost connection
            outcome, lost = None, error
        started = lost is None or self._started(key)
        self._forget(key)
        fut.release()
        if lost is not None and not started and free < FREE_RESUBMITS:
            # it was only waiting on the worker that died: it never ran, so no attempt is spent
            log.info("case %s lost before it started (%s); resubmitted", case.case_id, lost)
            if resubmit:
                self._submit(case, attempt, free + 1)
            return False
        if outcome is None:
            outcome = _worker_died(case, attempt, lost or RuntimeError("no result"))
        if outcome["record"]["status"] == INTERRUPTED:
            return True  # not recorded, not charged: the case stays not done
        self.ran += 1
        if self.book.finish(self.out, outcome):
            if resubmit:
                self._submit(case, attempt + 1, 0)
        else:
            self.bar.update(outcome["record"]["status"])
        return False

    def stop_workers(self) -> None:
        """Ask the workers to stop their cases at the next step, as a signal would (they
        ignore SIGINT, and SIGTERM reaches only this process). For the embedded cluster only:
        an external cluster's workers outlive the sweep and would stop every later case."""
        signum = int(stop.REQUESTS[0]) if stop.REQUESTS else int(signal.SIGINT)
        with contextlib.suppress(Exception):
            self.client.run(stop.request_stop, signum, on_error="ignore")

    def wind_down(self, own_workers: bool) -> None:
        """After a stop: stop the cases running on our own workers at their next step, keep
        the cases that finished meanwhile, and cancel the rest (they stay not done)."""
        if own_workers:
            self.stop_workers()
        for key in sorted(self.flights, key=lambda k: self.flights[k][0].index):
            fut = self.flights[key][3]
            if fut.status == "finished":
                self._settle(key, resubmit=False)
        with contextlib.suppress(Exception):
            self.client.cancel([f for _, _, _, f in self.flights.values()])


def local_cluster(workers: int) -> Any:
    """The Dask LocalCluster a sweep starts for itself: ``workers`` processes of one thread
    each (FMUs share one interpreter per process), no dashboard, and no statistical profiler:
    its thread samples the running task's stack every 10 ms and took 8-9 % of a case's CPU
    and wall time (measured per case against the task thread's own CPU time,
    docs/performance.md §9). A cluster started elsewhere (--scheduler) keeps its own."""
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(
            n_workers=workers,
            processes=True,
            threads_per_worker=1,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )


def _run_dask(
    sweep: Sweep,
    out: Path,
    todo: Todo,
    direct: bool,
    runner: Any,
    bar: _Progress,
    workers: int | None,
    scheduler: str | None,
    timeseries: bool = True,
) -> tuple[int, bool]:
    """(attempts run, interrupted)."""
    import dask
    from distributed import Client

    if runner is not None and not isinstance(runner, str):
        raise SweepError("on Dask the runner must be given as 'package.module:function'")
    cluster = client = None
    # we retry ourselves: a task that kills its worker fails at once instead of being
    # rescheduled (and killing) up to three times (applies to the embedded scheduler)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        try:
            if scheduler is None:
                n = workers or os.cpu_count() or 1
                with _sigint_ignored():
                    cluster = local_cluster(n)
                    client = Client(cluster)
            else:
                try:
                    client = Client(scheduler, timeout="30s")
                except (OSError, TimeoutError, ValueError) as error:
                    raise SweepError(
                        f"cannot connect to the Dask scheduler at {scheduler!r}: {error}"
                    ) from None
            from groundsim.orchestrator.sweeps.worker import CloseMastersPlugin, IgnoreSigintPlugin

            plugins = [CloseMastersPlugin()]
            if cluster is not None:  # our own workers only: a `dask worker` keeps its handling
                plugins.append(IgnoreSigintPlugin())
            for plugin in plugins:
                try:
                    client.register_plugin(plugin, name=plugin.name)
                except Exception as error:  # an old or restricted cluster: results unaffected
                    log.info("worker plugin %s not registered: %s", plugin.name, error)
            threads = client.nthreads()
            if max(threads.values(), default=1) > 1:
                log.warning(
                    "Dask workers with %d threads: cases run one at a time per worker process "
                    "(FMUs share one interpreter); start workers with --nthreads 1 and more "
                    "--nworkers instead",
                    max(threads.values()),
                )

            def make_task(case: Case, attempt: int) -> dict[str, Any]:
                data = sweep.scenario_data(case)
                return _task(sweep, case, data, attempt, direct, runner, timeseries)

            work = _DaskRun(client, out, todo, make_task, bar)
            try:
                interrupted = work.run()
            except KeyboardInterrupt:  # a second signal: stop at once, and the workers too
                if cluster is not None:
                    work.stop_workers()
                raise
            if interrupted:
                work.wind_down(own_workers=cluster is not None)
            return work.ran, interrupted
        finally:
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()


__all__ = [
    "SweepOutcome",
    "build_table",
    "execute_case",
    "read_records",
    "read_table",
    "run_sweep",
    "write_case",
]
