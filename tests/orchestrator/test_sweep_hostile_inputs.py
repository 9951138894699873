"""Hostile inputs to a sweep, met where a user meets them (the console script): a signal
(Ctrl-C to the process group, SIGTERM to the process) stops the sweep between cases, keeps the
finished ones, neither records nor charges the case it stopped, and exits 130/143, in process
and on a LocalCluster; a design too large for memory is refused before it is generated;
distributions that overflow a double are refused; a normal truncated far in its tail is
sampled correctly; a sweep file that is not UTF-8 is one located line."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from groundsim.orchestrator.sweeps.design import (
    CASE_BYTES,
    KEY_BYTES,
    SweepError,
    design_bytes,
    load_sweep,
)
from groundsim.orchestrator.sweeps.runner import ATTEMPTS_NEW, read_records
from scipy import special
from scipy import stats as _stats  # noqa: F401  (imported now: traced memory is the design's)
from support.sweep_helpers import STUB, write_sweep
from support.sweep_stub import DIE_SPEED, HANG_SPEED

REPO = Path(__file__).resolve().parents[2]
CLI = [sys.executable, "-m", "groundsim.orchestrator.cli", "sweep"]


# --- signals -------------------------------------------------------------------------------
def _calls(log: Path) -> list[list[float]]:
    if not log.is_file():
        return []
    return [json.loads(line) for line in log.read_text().splitlines()]


def _sweep_cmd(path: Path, out: Path, workers: int) -> list[str]:
    return [*CLI, str(path), "--out", str(out), "--workers", str(workers), "--runner", STUB]


def _signal_when_hanging(
    cmd: list[str], env: dict[str, str], log: Path, sig: int, group: bool
) -> tuple[int, str]:
    """Run ``cmd``; once the hanging case has started, send ``sig`` (to the whole process
    group, as a terminal's Ctrl-C does, or to the process alone); (status, stderr)."""
    proc = subprocess.Popen(
        cmd,
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120  # a bound on the wait, not an assertion
        while not any(c[0] == HANG_SPEED for c in _calls(log)):
            assert proc.poll() is None, proc.communicate()[1][-3000:]
            assert time.monotonic() < deadline, "the hanging case never started"
            time.sleep(0.02)
        if group:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    return proc.returncode, err


def _resume(path: Path, out: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    """The same sweep again, in process, where the hanging case now completes (a recorded
    failure, the dying case, is not retried: it would end this process)."""
    env = {k: v for k, v in env.items() if k != "GROUNDSIM_STUB_HANG"}
    cmd = [*_sweep_cmd(path, out, 0), "--no-retry-failed"]
    return subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    ("sig", "group", "hang", "status"),
    [
        (signal.SIGINT, True, "interrupted", 130),
        (signal.SIGTERM, False, "incomplete", 143),  # the older report: error "interrupted..."
    ],
    ids=["ctrl-c", "sigterm"],
)
def test_signal_stops_an_in_process_sweep_between_cases(tmp_path, sig, group, hang, status):
    speeds = [4.0, 5.0, HANG_SPEED, 4.5, 5.5]
    path = write_sweep(tmp_path, f'[list]\n"ship.initial_surge_velocity" = {speeds}\n')
    out, log = tmp_path / "out", tmp_path / "calls.jsonl"
    env = {**os.environ, "GROUNDSIM_STUB_LOG": str(log), "GROUNDSIM_STUB_HANG": hang}
    code, err = _signal_when_hanging(_sweep_cmd(path, out, 0), env, log, sig, group)
    assert code == status, err[-3000:]
    assert "Traceback" not in err and "interrupted; finished cases are kept" in err, err
    records = read_records(out)
    assert sorted(records) == ["case_00000", "case_00001"]  # the stopped case is not failed
    assert all((r["status"], r["attempts"]) == ("complete", 1) for r in records.values())
    assert [c[0] for c in _calls(log)] == speeds[:3]  # not retried, nothing scheduled after

    res = _resume(path, out, env)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "5 complete" in res.stdout
    assert [c[0] for c in _calls(log)] == speeds[:3] + speeds[2:]
    assert read_records(out)["case_00002"]["attempts"] == 1  # the stop cost it no attempt


@pytest.mark.parametrize(
    ("sig", "group", "workers", "status"),
    [(signal.SIGINT, True, 1, 130), (signal.SIGTERM, False, 2, 143)],
    ids=["ctrl-c-1-worker", "sigterm-2-workers"],
)
def test_signal_stops_a_local_cluster_sweep(tmp_path, sig, group, workers, status):
    # the dying case first: on one worker, the hanging case then runs in a worker process the
    # nanny restarted, which must ignore Ctrl-C too (a worker dying of it prints a traceback)
    speeds = [DIE_SPEED, 4.0, HANG_SPEED, 4.5, 5.5, 3.5, 5.25]
    path = write_sweep(tmp_path, f'[list]\n"ship.initial_surge_velocity" = {speeds}\n')
    out, log = tmp_path / "out", tmp_path / "calls.jsonl"
    env = {**os.environ, "GROUNDSIM_STUB_LOG": str(log), "GROUNDSIM_STUB_HANG": "interrupted"}
    code, err = _signal_when_hanging(_sweep_cmd(path, out, workers), env, log, sig, group)
    assert code == status, err[-3000:]
    assert "Traceback" not in err and "interrupted; finished cases are kept" in err, err
    records = read_records(out)
    assert "case_00002" not in records  # stopped midway: not done, not failed
    assert records["case_00000"]["status"] == "failed"  # the dying case, charged twice
    assert records["case_00000"]["attempts"] == ATTEMPTS_NEW
    others = [r for k, r in records.items() if k != "case_00000"]
    assert all((r["status"], r["attempts"]) == ("complete", 1) for r in others), others
    if workers == 1:  # one worker runs the cases in order: nothing was scheduled after
        assert sorted(records) == ["case_00000", "case_00001"]

    res = _resume(path, out, env)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "6 complete, 1 failed" in res.stdout
    after = read_records(out)
    assert all(r["attempts"] == 1 for k, r in after.items() if k != "case_00000"), after
    assert after["case_00000"]["attempts"] == ATTEMPTS_NEW


# --- design limits -------------------------------------------------------------------------
GRID_9M = """
[grid]
"seabed.rock_east" = { start = 0.0, stop = 10.0, num = 3000 }
"seabed.rock_depth" = { start = 9.0, stop = 10.0, num = 3000 }
"""


def _refused(path: Path) -> tuple[str, int]:
    """The SweepError's message, and the peak memory traced while refusing."""
    tracemalloc.start()
    try:
        with pytest.raises(SweepError) as info:
            load_sweep(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return str(info.value), peak


def test_a_nine_million_case_grid_is_refused_before_it_is_generated(tmp_path) -> None:
    text, peak = _refused(write_sweep(tmp_path, GRID_9M))
    expected = design_bytes(9_000_000, 2)
    assert expected == 9_000_000 * (CASE_BYTES + 2 * KEY_BYTES)
    for fragment in (
        str(tmp_path / "sweep.toml"),
        "cases = 9000000 (list 1 x grid 9000000 x sample 1)",
        "at most 1000000 cases (GROUNDSIM_MAX_SWEEP_CASES)",
        f"about {expected / 1e9:.1f} GB",
    ):
        assert fragment in text, text
    assert "\n" not in text
    assert peak < 20e6  # the 9 million cases were never built (several GB)


def test_one_huge_grid_axis_is_refused_before_numpy_allocates_it(tmp_path) -> None:
    body = '[grid]\n"seabed.rock_east" = { start = 0.0, stop = 1.0, num = 10000000000 }\n'
    text, peak = _refused(write_sweep(tmp_path, body))
    assert 'grid."seabed.rock_east".num = 10000000000 is invalid' in text
    assert "at most 1000000" in text and peak < 20e6


def test_a_huge_sample_count_is_refused(tmp_path) -> None:
    body = (
        "seed = 1\ncases = 1000000000000\n"
        '[sample."seabed.rock_east"]\ndistribution = "uniform"\nlow = 0.0\nhigh = 5.0\n'
    )
    text, peak = _refused(write_sweep(tmp_path, body))
    assert "cases = 1000000000000 (list 1 x grid 1 x sample 1000000000000)" in text
    assert peak < 20e6


def test_the_case_limit_is_an_environment_setting(tmp_path, monkeypatch) -> None:
    path = write_sweep(tmp_path, '[grid]\n"seabed.rock_east" = [0.0, 1.0, 2.0, 3.0]\n')
    monkeypatch.setenv("GROUNDSIM_MAX_SWEEP_CASES", "3")
    with pytest.raises(SweepError, match=r"cases = 4 .* at most 3 cases"):
        load_sweep(path)
    monkeypatch.setenv("GROUNDSIM_MAX_SWEEP_CASES", "4")
    assert load_sweep(path).n_cases == 4


@pytest.mark.parametrize("value", ["0", "-5", "abc", "nan", "inf", "2.5"])
def test_a_bad_case_limit_is_an_error_naming_the_variable(tmp_path, monkeypatch, value) -> None:
    monkeypatch.setenv("GROUNDSIM_MAX_SWEEP_CASES", value)
    path = write_sweep(tmp_path, '[grid]\n"seabed.rock_east" = [0.0]\n')
    with pytest.raises(SweepError) as info:
        load_sweep(path)
    assert f"environment GROUNDSIM_MAX_SWEEP_CASES = {value!r} is invalid" in str(info.value)
    assert "a whole number >= 1" in str(info.value)


def test_the_memory_estimate_follows_what_a_design_takes(tmp_path) -> None:
    n, keys = 20_000, ["seabed.rock_east", "seabed.rock_depth", "ship.initial_surge_velocity"]
    body = f"seed = 2\ncases = {n}\n" + "".join(
        f'[sample."{k}"]\ndistribution = "uniform"\nlow = 4.0\nhigh = 6.0\n' for k in keys
    )
    sweep = load_sweep(write_sweep(tmp_path, body), check_keys=False)
    tracemalloc.start()
    try:
        cases = sweep.cases()
        plan = [(c, ATTEMPTS_NEW, 0) for c in cases]  # the runner's plan holds one per case
        taken = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert len(plan) == n
    ratio = design_bytes(n, len(keys)) / taken
    assert 0.8 < ratio < 1.5, ratio  # an estimate that neither flatters nor cries wolf


# --- distributions ---------------------------------------------------------------------------
def _sample_sweep(tmp_path: Path, table: str, cases: int = 3) -> Path:
    body = f'seed = 7\ncases = {cases}\n[sample."seabed.rock_east"]\n{table}'
    return write_sweep(tmp_path, body)


@pytest.mark.parametrize(
    ("table", "shown"),
    [
        ('distribution = "lognormal"\nmean = 1e308\nstd = 1.0\n', "'mean': 1e+308"),
        ('distribution = "lognormal"\nmean = 1.0\nstd = 1e308\n', "'std': 1e+308"),
        ('distribution = "lognormal"\nmu = 0.0\nsigma = 1000.0\n', "'sigma': 1000.0"),
        ('distribution = "lognormal"\nmu = 1e308\nsigma = 1.0\n', "'mu': 1e+308"),
        ('distribution = "normal"\nmean = 1e308\nstd = 1e308\n', "'std': 1e+308"),
        ('distribution = "uniform"\nlow = -1e308\nhigh = 1e308\n', "'high': 1e+308"),
    ],
    ids=["lognormal-mean", "lognormal-std", "lognormal-sigma", "lognormal-mu", "normal", "uniform"],
)
def test_parameters_that_overflow_a_double_are_one_located_error(tmp_path, table, shown) -> None:
    path = _sample_sweep(tmp_path, table)
    with pytest.raises(SweepError) as info:
        load_sweep(path, check_keys=False)
    text = str(info.value)
    assert text.startswith(f'{path}: sample."seabed.rock_east" = {{') and shown in text, text
    assert "finite doubles" in text and "\n" not in text


@pytest.mark.parametrize(
    ("table", "to_z"),
    [
        ('distribution = "normal"\nmean = 0.0\nstd = 1.0\nmin = 40.0\nmax = 50.0\n', float),
        (
            'distribution = "normal"\nmean = 0.0\nstd = 1.0\nmin = -50.0\nmax = -40.0\n',
            lambda x: -x,
        ),
        (  # ln X ~ N(1, 2) truncated to [1 + 2 * 40, 1 + 2 * 50]
            'distribution = "lognormal"\nmu = 1.0\nsigma = 2.0\n'
            f"min = {math.exp(81.0)!r}\nmax = {math.exp(101.0)!r}\n",
            lambda x: (math.log(x) - 1.0) / 2.0,
        ),
    ],
    ids=["normal-right-tail", "normal-left-tail", "lognormal-right-tail"],
)
def test_a_normal_truncated_far_in_its_tail_is_sampled_correctly(tmp_path, table, to_z) -> None:
    n = 400
    cases = load_sweep(_sample_sweep(tmp_path, table, n), check_keys=False).cases()
    z = np.array([to_z(c.inputs["seabed.rock_east"]) for c in cases])
    # the standard normal truncated to [40, 50]: the mass above 50 is exp(-450) of that above
    # 40, so it is the one-sided truncation, mean phi(a)/Q(a) = sqrt(2/pi)/erfcx(a/sqrt 2)
    # and variance 1 + a*mean - mean**2 (about 0.025**2)
    a = 40.0
    mean = math.sqrt(2.0 / math.pi) / special.erfcx(a / math.sqrt(2.0))
    std = math.sqrt(1.0 + a * mean - mean * mean)
    assert z.min() >= a - 1e-9 and z.max() <= 50.0 + 1e-9
    assert len(set(z.tolist())) == n  # not one bound for every case
    # random design: the sample mean is within 4 standard errors (a 6e-5 chance to miss)
    assert abs(z.mean() - mean) < 4.0 * std / math.sqrt(n), (z.mean(), mean)
    assert 0.5 * std < z.std() < 1.5 * std


# --- files that are not what they say ------------------------------------------------------
def _cli_error(tmp_path: Path, path: Path, env: dict[str, str] | None = None) -> str:
    res = subprocess.run(
        [*CLI, str(path), "--out", str(tmp_path / "out"), "--workers", "0"],
        cwd=REPO,
        env={**os.environ, **(env or {})},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2, res.stderr[-3000:]
    assert "Traceback" not in res.stderr and res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.startswith("groundsim sweep: error: ")
    assert not (tmp_path / "out").exists()  # refused before anything was written
    return res.stderr


def test_a_latin1_sweep_file_is_one_line_naming_the_file_and_the_byte(tmp_path) -> None:
    path = write_sweep(tmp_path, "")
    path.write_bytes(b'base = "rock.toml"\ntitle = "Sch\xe4rengrund"\n')  # Latin-1 a-umlaut
    err = _cli_error(tmp_path, path)
    assert f"{path}: line 2, column 13 (byte offset 31) in the value of title: byte 0xe4" in err


def test_a_latin1_base_scenario_is_one_line_naming_the_base_file(tmp_path) -> None:
    path = write_sweep(tmp_path, '[grid]\n"seabed.rock_east" = [1.0]\n')
    base = tmp_path / "rock.toml"
    base.write_bytes(base.read_bytes().replace(b"sweep tests", b"\xe9preuve"))
    err = _cli_error(tmp_path, path)
    assert str(base) in err and "byte 0xe9 is not UTF-8" in err


def test_design_limits_reach_the_user_as_one_line(tmp_path) -> None:
    err = _cli_error(tmp_path, write_sweep(tmp_path, GRID_9M))
    assert "cases = 9000000" in err and "GROUNDSIM_MAX_SWEEP_CASES" in err
    lognormal = 'distribution = "lognormal"\nmu = 0.0\nsigma = 1000.0\n'
    err = _cli_error(tmp_path, _sample_sweep(tmp_path, lognormal))
    assert "'sigma': 1000.0" in err
    err = _cli_error(tmp_path, write_sweep(tmp_path, GRID_9M), {"GROUNDSIM_MAX_SWEEP_CASES": "x"})
    assert "environment GROUNDSIM_MAX_SWEEP_CASES = 'x' is invalid" in err
