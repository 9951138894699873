"""A results folder always holds exactly one run: a new run replaces the folder as a whole
(no stale plot, summary or record of the run before), a second run into a folder in use is
refused at once, and an ``--out`` that cannot be a results folder is refused before any work.
Runs use the two toy FMUs (fast); the CLI cases run the real console entry point."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from groundsim.orchestrator import run as run_module
from groundsim.orchestrator.results.folder import ResultsFolder, ResultsFolderError
from groundsim.orchestrator.results.run_result import INCOMPLETE, RunResult, TimeSeries
from support.toy_scenarios import toy_scenario_text

from groundsim import run_scenario

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture()
def toy(tmp_path, toy_fmus) -> Path:
    path = tmp_path / "toy.toml"
    path.write_text(toy_scenario_text(toy_fmus["ToyMass"], toy_fmus["ToySpring"]))
    return path


def _names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_a_new_run_replaces_the_folder_as_a_whole(tmp_path, toy) -> None:
    out = tmp_path / "out"
    run_scenario(toy, out, plots=True)
    assert any(n.endswith(".png") for n in _names(out)), _names(out)
    result = run_scenario(toy, out, plots=False)
    assert result.complete and result.out_dir == out.absolute()
    assert _names(out) == ["run.json", "timeseries.csv", "units.json"]  # no stale PNG
    # nothing left beside it but the lock file
    assert _names(tmp_path) == [".out.lock", "out", "toy.toml"]


def test_a_failed_run_leaves_no_file_of_the_run_before(tmp_path, toy, monkeypatch) -> None:
    out = tmp_path / "out"
    run_scenario(toy, out, plots=False)
    assert (out / "timeseries.csv").read_text().count("\n") > 2

    def fails_at_initialisation(scenario, direct, fmus, progress) -> RunResult:
        return RunResult(TimeSeries([], {}), status=INCOMPLETE, error="B: fmi2Fatal at init")

    monkeypatch.setattr(run_module, "_run", fails_at_initialisation)
    result = run_scenario(toy, out, plots=False)
    assert not result.complete
    assert "fmi2Fatal" in (out / "run.json").read_text()
    assert (out / "timeseries.csv").read_text().count("\n") == 1  # its own: a header only
    assert not (out / "summary.json").exists()


def test_an_error_before_running_leaves_the_earlier_run_untouched(
    tmp_path, toy, monkeypatch
) -> None:
    out = tmp_path / "out"
    run_scenario(toy, out, plots=False)
    before = {n: (out / n).read_bytes() for n in _names(out)}

    def raises(*args: object) -> RunResult:
        raise ValueError("a set-up error before the first step")

    monkeypatch.setattr(run_module, "_run", raises)
    with pytest.raises(ValueError, match="set-up error"):
        run_scenario(toy, out, plots=False)
    assert {n: (out / n).read_bytes() for n in _names(out)} == before
    assert _names(tmp_path) == [".out.lock", "out", "toy.toml"]


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda p: p.write_text("x"), "is a file, not a folder"),
        (lambda p: (p.mkdir(), (p / "thesis.tex").write_text("x")), "not a groundsim results"),
    ],
    ids=["a file", "a folder of something else"],
)
def test_an_out_that_cannot_be_a_results_folder_is_refused_before_any_work(
    tmp_path, toy, monkeypatch, make, fragment
) -> None:
    out = tmp_path / "out"
    make(out)
    monkeypatch.setattr(run_module, "_run", lambda *a: pytest.fail("the run started"))
    with pytest.raises(ResultsFolderError, match=fragment) as info:
        run_scenario(toy, out)
    assert str(out) in str(info.value)
    if out.is_dir():
        assert _names(out) == ["thesis.tex"]


def test_an_out_below_a_file_is_refused_before_any_work(tmp_path, toy, monkeypatch) -> None:
    (tmp_path / "plain").write_text("x")
    monkeypatch.setattr(run_module, "_run", lambda *a: pytest.fail("the run started"))
    with pytest.raises(ResultsFolderError, match=r"plain is a file, not a folder"):
        run_scenario(toy, tmp_path / "plain" / "out")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_an_out_in_a_read_only_folder_is_refused_before_any_work(
    tmp_path, toy, monkeypatch
) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    monkeypatch.setattr(run_module, "_run", lambda *a: pytest.fail("the run started"))
    try:
        with pytest.raises(ResultsFolderError, match="cannot write in"):
            run_scenario(toy, ro / "out")
    finally:
        ro.chmod(0o755)


def _hold_lock(folder: Path) -> subprocess.Popen:
    """Another process holding the folder's lock, as a second ``groundsim run`` would."""
    code = textwrap.dedent(
        f"""
        import sys, time
        from groundsim.orchestrator.results.folder import ResultsFolder
        ResultsFolder({str(folder)!r}).lock()
        print("locked", flush=True)
        time.sleep(60)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_a_second_run_into_a_folder_in_use_is_refused_with_the_holder(tmp_path, toy) -> None:
    out = tmp_path / "out"
    holder = _hold_lock(out)
    try:
        with pytest.raises(
            ResultsFolderError, match=rf"in use by another run \(process {holder.pid}\)"
        ):
            run_scenario(toy, out)
        cli = subprocess.run(
            [sys.executable, "-m", "groundsim.orchestrator.cli", "run", str(toy)]
            + ["--out", str(out), "--no-plots"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert cli.returncode == 2, cli.stderr
        assert cli.stderr.startswith("groundsim: error: results folder") and "in use" in cli.stderr
        assert "Traceback" not in cli.stderr
    finally:
        holder.kill()
        holder.wait()
    assert run_scenario(toy, out, plots=False).complete  # the lock died with its process


def test_an_old_run_left_aside_by_a_killed_swap_is_put_back(tmp_path, toy) -> None:
    out = tmp_path / "out"
    run_scenario(toy, out, plots=False)
    record = (out / "run.json").read_bytes()
    # a swap killed between its two renames: the old run aside, the new one still staged
    os.replace(out, tmp_path / ".out.old-123-abcdef01")
    (tmp_path / ".out.partial-xyz").mkdir()
    ResultsFolder(out).lock().close()
    assert (out / "run.json").read_bytes() == record
    assert _names(tmp_path) == [".out.lock", "out", "toy.toml"]


def test_results_files_get_the_permissions_of_the_umask(tmp_path, toy) -> None:
    old = os.umask(0o027)
    try:
        run_scenario(toy, tmp_path / "out", plots=False)
    finally:
        os.umask(old)
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o750
    assert (tmp_path / "out" / "run.json").stat().st_mode & 0o777 == 0o640
