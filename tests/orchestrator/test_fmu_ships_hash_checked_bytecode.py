"""Every Python file an FMU ships has hash-checked bytecode beside it (PEP 552), valid for the
source byte for byte, so that a host that extracts the FMU into a new folder (every host, at
every load) imports the model without compiling it: checked on the archive's bytes and by
importing from a fresh extraction with ``python -v``, which names the file each code object
came from."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def seabed_fmu(build_model_fmu) -> Path:
    return build_model_fmu("seabed")


def test_each_shipped_source_has_bytecode_checked_against_its_hash(seabed_fmu) -> None:
    tag = sys.implementation.cache_tag
    with zipfile.ZipFile(seabed_fmu) as archive:
        names = archive.namelist()
        sources = [n for n in names if n.startswith("resources/") and n.endswith(".py")]
        assert len(sources) > 10
        for name in sources:
            folder, _, file = name.rpartition("/")
            pyc = archive.read(f"{folder}/__pycache__/{file[:-3]}.{tag}.pyc")
            assert pyc[:4] == importlib.util.MAGIC_NUMBER, name
            flags = int.from_bytes(pyc[4:8], "little")
            assert flags == 0b11, (name, flags)  # hash-based and checked
            assert pyc[8:16] == importlib.util.source_hash(archive.read(name)), name


def test_a_fresh_extraction_imports_the_model_from_its_bytecode(seabed_fmu, tmp_path) -> None:
    with zipfile.ZipFile(seabed_fmu) as archive:
        archive.extractall(tmp_path)  # new modification times, as every host's extraction
    resources = tmp_path / "resources"
    script = (resources / "slavemodule.txt").read_text().strip()
    package = script.removesuffix(".py").removesuffix("_slave")
    code = f"import sys; sys.path.insert(0, {str(resources)!r}); import {package}.seabed.fmu"
    run = subprocess.run(
        [sys.executable, "-B", "-v", "-c", code], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr[-2000:]
    origins = [
        line.split("'")[1]
        for line in run.stderr.splitlines()
        if line.startswith("# code object from '") and package in line
    ]
    assert len(origins) > 10, run.stderr[-2000:]
    compiled = [o for o in origins if not o.endswith(".pyc")]
    assert compiled == [], compiled
