"""A ``groundsim run`` ended by SIGTERM (a timeout, a batch scheduler, docker stop) or by
Ctrl-C (SIGINT) exits with the shell's status for that signal, keeps every row it computed in
its results folder marked "interrupted", and leaves none of its FMU extraction folders behind
in TMPDIR; a run that ends normally leaves none either."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from groundsim.orchestrator.fmu_build import ensure_fmus

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "examples" / "rock_grounding.toml"


@pytest.fixture()
def built(private_cache) -> Path:
    ensure_fmus()  # the run must not spend the test's time building
    return private_cache


def _start(tmp_path: Path, *extra: str) -> subprocess.Popen:
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    # per-process extraction into TMPDIR (the extraction cache off), whose folders must go
    env = {**os.environ, "TMPDIR": str(tmpdir), "GROUNDSIM_EXTRACTION_CACHE": "0"}
    cmd = [sys.executable, "-m", "groundsim.orchestrator.cli", "run", str(SCENARIO)]
    cmd += ["--out", str(tmp_path / "out"), "--no-plots", *extra]
    return subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )


def _extraction_folders(tmp_path: Path) -> list[str]:
    return sorted(p.name for p in (tmp_path / "tmp").iterdir())


def test_a_normal_run_leaves_nothing_in_tmpdir(tmp_path, built) -> None:
    proc = _start(tmp_path)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err.decode()[-2000:]
    assert _extraction_folders(tmp_path) == []


@pytest.mark.parametrize(
    ("sig", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["SIGTERM", "SIGINT"]
)
def test_a_signalled_run_exits_with_its_status_and_leaves_nothing(
    tmp_path, built, sig, status
) -> None:
    proc = _start(tmp_path, "--step", "0.002")  # 20 000 steps: long enough to be signalled
    deadline = time.monotonic() + 120
    folders: list[str] = []
    while time.monotonic() < deadline and proc.poll() is None:
        folders = _extraction_folders(tmp_path)
        if len(folders) >= 3:  # the three FMUs are extracted: the run is stepping
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be signalled"
    time.sleep(2.0)  # past initialisation (hull mesh, contact grid): some rows are computed
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == status, (proc.returncode, err.decode()[-2000:])
    assert _extraction_folders(tmp_path) == []
    record = json.loads((tmp_path / "out" / "run.json").read_text())
    assert record["status"] == "interrupted"
    assert record["error"].startswith(f"interrupted by {sig.name} at t = ")
    rows = (tmp_path / "out" / "timeseries.csv").read_text().splitlines()
    assert record["output_rows"] > 1 and len(rows) == record["output_rows"] + 1  # + header
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out", "tmp"]
