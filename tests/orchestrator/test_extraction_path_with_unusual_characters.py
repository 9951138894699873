"""FMU files are extracted where pythonfmu 0.7 can load them, whatever TMPDIR is.

Reference: fmpy gives ``fmuResourceLocation`` as ``pathlib.Path.as_uri()`` (RFC 8089 / RFC 3986:
every byte outside ``[A-Za-z0-9._~/-]`` percent-encoded), and pythonfmu 0.7's
``fmi2Instantiate`` only strips ``file://`` and decodes ``%20`` (its ``fmi2.cpp``). From a
folder with another escape in its URI (non-ASCII, ``%``, ``#``) pythonfmu finds no slave class
and the process dies with SIGSEGV; the master must then extract into a private fallback
folder (``orchestrator/coupling/master.py``, ``extraction_folder``; docs/interop.md).
The crash would kill the test process, so the runs happen in fresh interpreters.
"""

from __future__ import annotations

import json
import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from groundsim.orchestrator.coupling import master

ROCK = Path(__file__).resolve().parents[2] / "examples" / "rock_grounding.toml"
END = 1.0
FALLBACK_NOTE = "extracting FMU files under"


def _short_rock_scenario(folder: Path) -> Path:
    text = ROCK.read_text(encoding="utf-8")
    text, n = re.subn(r"(?m)^end_time\s*=.*$", f"end_time = {END}", text)
    assert n == 1
    path = folder / "rock_short.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("name", "falls_back"),
    [("é%#x", True), ("with space", False)],
)
def test_a_run_completes_with_tmpdir_of_unusual_characters(
    tmp_path, private_cache, name, falls_back
) -> None:
    tmpdir = tmp_path / name
    tmpdir.mkdir()
    scenario = _short_rock_scenario(tmp_path)
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "groundsim.orchestrator.cli", "-v", "run", str(scenario)]
        + ["--no-plots", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env={
            **os.environ,
            "GROUNDSIM_CACHE": str(private_cache),
            "TMPDIR": str(tmpdir),
            "GROUNDSIM_EXTRACTION_CACHE": "0",  # extract per process, under TMPDIR
        },
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-3000:])
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "complete", record
    assert record["simulated_time"] == pytest.approx(END)
    assert record["output_rows"] > 1
    # spaces are decoded by pythonfmu, so only the other folder needs the fallback
    assert (FALLBACK_NOTE in proc.stderr) is falls_back, proc.stderr[-3000:]
    assert not [p for p in tmpdir.iterdir() if p.name.startswith("groundsim_fmu_")]


@pytest.mark.parametrize(
    ("folder", "safe"),
    [
        ("/tmp/plain-1.2_x~y", True),
        ("/tmp/with space", True),
        ("/tmp/é", False),
        ("/tmp/a%b", False),
        ("/tmp/a#b", False),
        ("/tmp/a%20b", False),  # a literal "%20" is encoded as %2520, which is not decoded
        ("/tmp/a?b", False),
    ],
)
def test_uri_safe_folder_is_what_pythonfmu_reads_back(folder, safe) -> None:
    assert master.uri_safe_folder(folder) is safe


@pytest.fixture()
def fresh_choice(monkeypatch):
    monkeypatch.setattr(master, "_EXTRACTION_CHOICE", {})
    monkeypatch.setattr(master, "_EXTRACTION_ROOT", [None])


def test_an_unusable_tmpdir_falls_back_to_a_private_folder(
    tmp_path, monkeypatch, fresh_choice
) -> None:
    weird = tmp_path / "dask-é#"
    weird.mkdir()
    planted_target = tmp_path / "elsewhere"
    planted_target.mkdir()
    planted = tmp_path / "planted"
    planted.symlink_to(planted_target)  # a link of the fallback's name must not be used
    own = tmp_path / "own"
    monkeypatch.setattr(master, "_fallback_folders", lambda: [planted, own])
    master.set_extraction_root(weird)
    chosen = master.extraction_folder()
    assert chosen == str(own)
    assert master.uri_safe_folder(chosen)
    st = os.lstat(chosen)
    assert stat.S_ISDIR(st.st_mode) and stat.S_IMODE(st.st_mode) == 0o700
    assert st.st_uid == os.getuid()


def test_a_usable_root_is_kept_and_none_usable_is_an_error(
    tmp_path, monkeypatch, fresh_choice
) -> None:
    master.set_extraction_root(tmp_path)
    assert master.extraction_folder() == str(tmp_path)
    weird = tmp_path / "%"
    weird.mkdir()
    master.set_extraction_root(weird)
    monkeypatch.setattr(master, "_fallback_folders", lambda: [tmp_path / "é"])
    with pytest.raises(master.FmuLoadError, match="cannot extract FMU files.*Set TMPDIR"):
        master.extraction_folder()
