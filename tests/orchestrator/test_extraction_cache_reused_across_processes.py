"""An FMU file is extracted once per content into the extraction cache (``<cache>/extracted``,
a private folder) and every later load reuses that entry, in this process and in the next:
``release_fmus`` leaves it, TMPDIR gets nothing, and ``GROUNDSIM_EXTRACTION_CACHE=0`` goes
back to one folder per process (``orchestrator/coupling/master.py``, ``load_fmu_file``)."""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from groundsim.orchestrator.coupling import master


@pytest.fixture()
def fresh_files(monkeypatch):
    monkeypatch.setattr(master, "_FILES", {})
    monkeypatch.delenv(master.EXTRACTION_CACHE_SETTING, raising=False)


def test_a_file_is_extracted_once_and_kept(tmp_path, monkeypatch, toy_fmus, fresh_files) -> None:
    monkeypatch.setenv("GROUNDSIM_CACHE", str(tmp_path / "cache"))
    path = toy_fmus["ToyMass"]
    first = master.load_fmu_file(path)
    root = tmp_path / "cache" / "extracted"
    assert Path(first.unzip_dir).parent == root and not first.owned
    assert stat.S_IMODE(os.lstat(root).st_mode) == 0o700
    assert (Path(first.unzip_dir) / "modelDescription.xml").is_file()
    master._FILES.clear()
    again = master.load_fmu_file(path)  # as a new process would: same entry, model read back
    assert again.unzip_dir == first.unzip_dir
    assert again.model_description.guid == first.model_description.guid
    assert [v.name for v in again.model_description.modelVariables] == [
        v.name for v in first.model_description.modelVariables
    ]
    master.release_fmus()
    assert Path(first.unzip_dir).is_dir()  # kept for the next process
    assert sorted(p.name for p in root.iterdir()) == [Path(first.unzip_dir).name]


def test_switched_off_it_extracts_per_process(tmp_path, monkeypatch, toy_fmus, fresh_files):
    monkeypatch.setenv("GROUNDSIM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv(master.EXTRACTION_CACHE_SETTING, "0")
    monkeypatch.setattr(master, "_EXTRACTION_ROOT", [str(tmp_path / "tmp")])
    (tmp_path / "tmp").mkdir()
    f = master.load_fmu_file(toy_fmus["ToyMass"])
    assert f.owned and Path(f.unzip_dir).parent == tmp_path / "tmp"
    master.release_fmus()
    assert not Path(f.unzip_dir).exists()
    assert not (tmp_path / "cache" / "extracted").exists()


def test_an_old_unused_entry_is_pruned_when_a_new_one_is_made(
    tmp_path, monkeypatch, toy_fmus, fresh_files
) -> None:
    monkeypatch.setenv("GROUNDSIM_CACHE", str(tmp_path / "cache"))
    old = master.load_fmu_file(toy_fmus["ToyMass"])
    ancient = os.path.getmtime(old.unzip_dir) - master.EXTRACTION_CACHE_MAX_AGE_S - 60
    os.utime(old.unzip_dir, (ancient, ancient))
    new = master.load_fmu_file(toy_fmus["ToySpring"])
    assert Path(new.unzip_dir).is_dir() and not Path(old.unzip_dir).exists()


def test_a_run_in_a_new_process_reuses_the_entries(tmp_path, private_cache) -> None:
    rock = Path(__file__).resolve().parents[2] / "examples" / "rock_grounding.toml"
    text, n = re.subn(r"(?m)^end_time\s*=.*$", "end_time = 0.2", rock.read_text("utf-8"))
    assert n == 1
    scenario = tmp_path / "rock_short.toml"
    scenario.write_text(text, encoding="utf-8")
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    env = {**os.environ, "TMPDIR": str(tmpdir)}
    env.pop(master.EXTRACTION_CACHE_SETTING, None)
    cmd = [sys.executable, "-m", "groundsim.orchestrator.cli", "run", str(scenario)]
    cmd += ["--no-plots"]
    entries = []
    for n in range(2):
        proc = subprocess.run(
            cmd + ["--out", str(tmp_path / f"out{n}")], env=env, capture_output=True, text=True
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        entries.append(sorted((private_cache / "extracted").iterdir()))
    assert len(entries[0]) >= 3 and entries[1] == entries[0]
    assert list(tmpdir.iterdir()) == []
