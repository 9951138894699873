"""Sweep execution: results against the stub's closed form, identical tables for the same seed
(in process, LocalCluster), resume without recomputation (call log + mtimes), invalid cases
and failing runs recorded while the sweep continues, a dying worker losing only its case, and
atomic case folders."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from groundsim.orchestrator.sweeps.design import load_sweep
from groundsim.orchestrator.sweeps.runner import (
    SweepError,
    clean_partial,
    read_records,
    read_table,
    run_sweep,
    write_case,
)
from support.sweep_helpers import STUB, write_sweep
from support.sweep_stub import DIE_SPEED, FAIL_SPEED, expected_summary

REPO = Path(__file__).resolve().parents[2]

SAMPLED = """
seed = 42
cases = 6
design = "latin-hypercube"
[grid]
"seabed.rock_east" = [0.0, 8.0]
[sample."ship.initial_surge_velocity"]
distribution = "uniform"
low = 3.0
high = 6.0
[sample."seabed.rock_depth"]
distribution = "normal"
mean = 9.3
std = 0.3
"""

#: speeds: valid, invalid (negative), FMU-like failure, valid
FAILURES = f"""
[list]
"ship.initial_surge_velocity" = [4.0, -1.0, {FAIL_SPEED}, 5.0]
"""


def _calls(log: Path) -> list[list[float]]:
    if not log.is_file():
        return []
    return [json.loads(line) for line in log.read_text().splitlines()]


@pytest.fixture()
def call_log(tmp_path, monkeypatch) -> Path:
    log = tmp_path / "calls.jsonl"
    monkeypatch.setenv("GROUNDSIM_STUB_LOG", str(log))
    return log


def test_results_are_the_runner_results_and_tables_repeat(tmp_path, call_log) -> None:
    path = write_sweep(tmp_path, SAMPLED)
    a = run_sweep(path, tmp_path / "a", workers=0, runner=STUB)
    run_sweep(path, tmp_path / "b", workers=0, runner=STUB)
    assert (a.n_cases, a.complete, a.failed, a.invalid, a.missing) == (12, 12, 0, 0, 0)
    assert (tmp_path / "a" / "table.csv").read_bytes() == (
        tmp_path / "b" / "table.csv"
    ).read_bytes()
    _, rows = read_table(tmp_path / "a" / "table.csv")
    cases = load_sweep(path).cases()
    assert [r["case"] for r in rows] == [c.case_id for c in cases]
    for row, case in zip(rows, cases):
        speed = case.inputs["ship.initial_surge_velocity"]
        east, depth = case.inputs["seabed.rock_east"], case.inputs["seabed.rock_depth"]
        assert (row["ship.initial_surge_velocity"], row["seabed.rock_east"]) == (speed, east)
        for key, value in expected_summary(speed, east, depth).items():
            assert row[key] == value, key  # exact: floats written with repr
    assert len(_calls(call_log)) == 24


def test_local_cluster_gives_the_same_table_as_in_process(tmp_path, call_log) -> None:
    path = write_sweep(tmp_path, SAMPLED)
    run_sweep(path, tmp_path / "serial", workers=0, runner=STUB)
    out = run_sweep(path, tmp_path / "dask", workers=2, runner=STUB)
    assert out.complete == 12
    serial = (tmp_path / "serial" / "table.csv").read_bytes()
    assert (tmp_path / "dask" / "table.csv").read_bytes() == serial
    pids = {c[3] for c in _calls(call_log)[12:]}
    assert os.getpid() not in pids and len(pids) >= 1  # ran in worker processes


def test_invalid_and_failing_cases_are_recorded_and_the_sweep_continues(tmp_path, call_log) -> None:
    path = write_sweep(tmp_path, FAILURES)
    out = run_sweep(path, tmp_path / "out", workers=0, runner=STUB)
    assert (out.complete, out.failed, out.invalid, out.missing) == (2, 1, 1, 0)
    records = read_records(tmp_path / "out")
    invalid = records["case_00001"]
    assert invalid["status"] == "invalid" and invalid["attempts"] == 0
    assert "ship.initial_surge_velocity" in invalid["error"] and "-1.0" in invalid["error"]
    failed = records["case_00002"]
    assert failed["status"] == "failed" and failed["attempts"] == 2  # first try + one retry
    assert "fmi2DoStep failed" in failed["error"] and "stub failure" in failed["error"]
    assert (tmp_path / "out" / "cases" / "case_00002" / "timeseries.csv").is_file()  # partial rows
    speeds = [c[0] for c in _calls(call_log)]
    assert sorted(speeds) == [4.0, 5.0, FAIL_SPEED, FAIL_SPEED]  # invalid case never ran
    _, rows = read_table(tmp_path / "out" / "table.csv")
    assert [r["status"] for r in rows] == ["complete", "invalid", "failed", "complete"]
    assert "stub failure" in rows[2]["error"]

    # resume: complete and invalid cases skipped, the recorded failure retried once more
    again = run_sweep(path, tmp_path / "out", workers=0, runner=STUB)
    assert (again.ran, again.skipped) == (1, 3)
    assert read_records(tmp_path / "out")["case_00002"]["attempts"] == 3
    none = run_sweep(path, tmp_path / "out", workers=0, runner=STUB, retry_failed=False)
    assert (none.ran, none.skipped) == (0, 4)


def test_resume_skips_finished_cases_without_touching_them(tmp_path, call_log) -> None:
    path = write_sweep(tmp_path, SAMPLED)
    out = tmp_path / "out"
    run_sweep(path, out, workers=0, runner=STUB)
    full = (out / "table.csv").read_bytes()
    lost = ["case_00003", "case_00010"]  # as if the sweep was killed before writing them
    for case_id in lost:
        for f in (out / "cases" / case_id).iterdir():
            f.unlink()
        (out / "cases" / case_id).rmdir()
    (out / "cases" / ".tmp-case_00004-deadbeef").mkdir()  # a write cut short
    kept = {p.name: (p / "case.json").stat().st_mtime_ns for p in (out / "cases").glob("case_*")}
    before = len(_calls(call_log))
    outcome = run_sweep(path, out, workers=0, runner=STUB)
    assert (outcome.ran, outcome.skipped, outcome.complete) == (2, 10, 12)
    assert len(_calls(call_log)) - before == 2
    for name, mtime in kept.items():
        assert (out / "cases" / name / "case.json").stat().st_mtime_ns == mtime
    assert not list((out / "cases").glob(".tmp-*"))
    assert (out / "table.csv").read_bytes() == full


def test_other_sweep_in_the_same_folder_is_refused(tmp_path) -> None:
    path = write_sweep(tmp_path, SAMPLED)
    run_sweep(path, tmp_path / "out", workers=0, runner=STUB)
    other = write_sweep(tmp_path, SAMPLED.replace("seed = 42", "seed = 43"), "other.toml")
    with pytest.raises(SweepError, match="holds the results of another sweep"):
        run_sweep(other, tmp_path / "out", workers=0, runner=STUB)
    with pytest.raises(SweepError, match="mode fmi; this one: .* mode direct"):
        run_sweep(path, tmp_path / "out", workers=0, runner=STUB, direct=True)


def test_a_dying_worker_loses_only_its_case(tmp_path, call_log) -> None:
    # one worker: the dying case comes first, so the next case waits on the same worker
    # both times it dies; that waiting case never ran and must not be charged an attempt
    speeds = [DIE_SPEED, 4.0, 5.0, 4.5]
    path = write_sweep(tmp_path, f'[list]\n"ship.initial_surge_velocity" = {speeds}\n')
    out = run_sweep(path, tmp_path / "out", workers=1, runner=STUB)
    assert (out.complete, out.failed, out.missing, out.ran) == (3, 1, 0, 5)
    records = read_records(tmp_path / "out")
    died = records["case_00000"]
    assert died["status"] == "failed" and died["attempts"] == 2
    assert "worker running this case died" in died["error"]
    for case_id in ("case_00001", "case_00002", "case_00003"):
        assert (records[case_id]["status"], records[case_id]["attempts"]) == ("complete", 1)
    calls = sorted(c[0] for c in _calls(call_log))
    assert calls == sorted([DIE_SPEED, DIE_SPEED, 4.0, 5.0, 4.5])  # each other case ran once


def test_killed_sweep_resumes_without_recomputing(tmp_path, call_log) -> None:
    path = write_sweep(tmp_path, SAMPLED)
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-m",
        "groundsim.orchestrator.cli",
        "sweep",
        str(path),
        "--out",
        str(out),
        "--workers",
        "0",
        "--runner",
        STUB,
    ]
    env = {**os.environ, "GROUNDSIM_STUB_SLEEP": "0.15"}
    proc = subprocess.Popen(
        cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        deadline = time.monotonic() + 60
        while len(list((out / "cases").glob("case_*"))) < 4 and time.monotonic() < deadline:
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    done = {p.name for p in (out / "cases").glob("case_*")}
    assert 4 <= len(done) < 12
    first_calls = len(_calls(call_log))
    env["GROUNDSIM_STUB_SLEEP"] = "0"
    res = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "12 complete" in res.stdout
    assert len(_calls(call_log)) - first_calls == 12 - len(done)
    assert len(read_records(out)) == 12


def test_case_folder_replacement_is_atomic(tmp_path) -> None:
    record = {
        "case_id": "case_00000",
        "index": 0,
        "inputs": {},
        "status": "failed",
        "error": "x",
        "attempts": 1,
        "summary": None,
    }
    write_case(tmp_path, record, {"run.json": b"{}"})
    write_case(tmp_path, {**record, "status": "complete", "error": None}, {"a.csv": b"1\n"})
    folder = tmp_path / "cases" / "case_00000"
    assert sorted(p.name for p in folder.iterdir()) == ["a.csv", "case.json"]
    assert json.loads((folder / "case.json").read_text())["status"] == "complete"
    assert [p.name for p in (tmp_path / "cases").iterdir()] == ["case_00000"]
    # an aside copy whose replacement never landed comes back; temporary folders go
    os.replace(folder, tmp_path / "cases" / ".old-case_00000-12345678")
    (tmp_path / "cases" / ".tmp-case_00001-12345678").mkdir()
    clean_partial(tmp_path)
    assert [p.name for p in (tmp_path / "cases").iterdir()] == ["case_00000"]


def test_summary_only_sweep_keeps_the_table_and_drops_time_series(tmp_path) -> None:
    path = write_sweep(tmp_path, SAMPLED)
    run_sweep(path, tmp_path / "full", workers=0, runner=STUB)
    run_sweep(path, tmp_path / "lean", workers=0, runner=STUB, timeseries=False)
    lean = tmp_path / "lean"
    assert (lean / "table.csv").read_bytes() == (tmp_path / "full" / "table.csv").read_bytes()
    names = {p.name for p in (lean / "cases" / "case_00000").iterdir()}
    assert names == {"case.json", "summary.json", "run.json"}
