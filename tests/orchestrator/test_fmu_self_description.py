"""Built FMUs describe themselves: bounds in the modelDescription, a GUID derived from the
interface, and a documentation/ folder.

References: FMI 2.0 section 2.1 (an FMU's optional ``documentation/index.html`` is the entry
point of its documentation), section 2.2.1 (the GUID ties the modelDescription to the code),
section 2.2.7 (min/max of a Real); fmpy's validation plus ``fmu_problems``; the variable specs
and model cards the FMUs are built from.
"""

from __future__ import annotations

import re
import shutil
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
)
from groundsim.fmus import model_cards
from groundsim.orchestrator.fmu_build import (
    binary_platforms,
    build_fmu,
    build_package_fmu,
    fmu_sources,
)
from groundsim.orchestrator.fmu_checks import fmu_problems
from support.fmi_callbacks import collecting_callbacks
from support.toy_build import SLAVES, TOY_DIR

FOLDERS = sorted(fmu_sources())
CARDS = {card.folder: card for card in model_cards().values()}

#: instances that returned fmi2Fatal stay alive until the process ends (FMI 2.0 allows no
#: further call on them; see tests/ship_dynamics/test_fmu_against_fmi_standard.py)
_FATAL: list[object] = []


def _read(path, member: str) -> str:
    with zipfile.ZipFile(path) as archive:
        return archive.read(member).decode("utf-8")


def _first_column(page: ElementTree.Element) -> set[str]:
    return {(row.find("td").text or "") for row in page.iter("tr") if row.find("td") is not None}


@pytest.mark.parametrize("folder", FOLDERS)
def test_fmu_passes_validation_with_its_documentation(build_model_fmu, folder) -> None:
    path = build_model_fmu(folder)
    assert fmu_problems(path) == []
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
    assert {"documentation/index.html", "documentation/README.md"} <= names


@pytest.mark.parametrize("folder", FOLDERS)
def test_documentation_names_every_variable_with_unit_and_range(build_model_fmu, folder):
    path = build_model_fmu(folder)
    md = read_model_description(str(path))
    text = _read(path, "documentation/index.html")
    assert text.startswith('<!DOCTYPE html>\n<html lang="en">')
    page = ElementTree.fromstring(text)  # plain HTML that is also well-formed XML
    assert page.tag == "html" and page.find("head/title") is not None
    cells = _first_column(page)
    assert {v.name for v in md.modelVariables} <= cells
    readme = _read(path, "documentation/README.md")
    for v in md.modelVariables:
        assert f"| {v.name} |" in readme, v.name
    rows = {
        tds[0].text: [td.text or "" for td in tds]
        for row in page.iter("tr")
        if len(tds := row.findall("td")) == 6
    }
    for spec in CARDS[folder].variables():
        if spec.causality == "parameter":
            name, type_, unit, _start, allowed, description = rows[spec.name]
            assert (type_, allowed, description) == (
                spec.type,
                spec.allowed_text(),
                spec.description,
            )
            assert unit == (spec.unit if spec.type == "Real" else "")


@pytest.mark.parametrize("folder", FOLDERS)
def test_documentation_says_what_a_host_needs(build_model_fmu, folder) -> None:
    path = build_model_fmu(folder)
    md = read_model_description(str(path))
    text = _read(path, "documentation/index.html")
    card = CARDS[folder]
    with zipfile.ZipFile(path) as archive:
        shipped = {n.split("/")[1] for n in archive.namelist() if n.startswith("binaries/")}
        imports_scipy = any(
            re.search(r"^\s*(import|from) scipy\b", archive.read(n).decode(), re.MULTILINE)
            for n in archive.namelist()
            if n.endswith(".py") and "/pythonfmu/" not in n
        )
    assert shipped == set(binary_platforms()) == {"linux64", "win64"}
    for platform in shipped:
        assert f"binaries/{platform}/{md.coSimulation.modelIdentifier}" in text
    version = sys.version_info
    assert f"CPython {version.major}.{version.minor}.{version.micro}" in text
    assert "resources/pythonfmu/" in text and "pythonfmu 0.7" in text
    for variable in ("LD_PRELOAD", "PYTHONHOME", "PYTHONPATH", "libpython", "host-env"):
        assert variable in text, variable
    assert re.search(r"<td>numpy</td><td>\d", text)
    assert ("<td>scipy</td>" in text) == imports_scipy
    assert card.theory in text and card.summary in text
    assert md.guid in text


def test_two_builds_of_the_same_sources_have_the_same_guid(build_model_fmu, tmp_path):
    first = read_model_description(str(build_model_fmu("ship_dynamics")))
    again = read_model_description(str(build_fmu("ship_dynamics", tmp_path / "again")))
    assert again.guid == first.guid
    guids = {read_model_description(str(build_model_fmu(f))).guid for f in FOLDERS}
    assert len(guids) == len(FOLDERS)


def test_a_model_with_one_more_parameter_gets_another_guid(tmp_path) -> None:
    original = TOY_DIR / "toy_mass"
    extended = tmp_path / "src" / "toy_mass"
    shutil.copytree(original, extended, ignore=shutil.ignore_patterns("__pycache__"))
    source = (extended / "fmu.py").read_text()
    marker = '        parameter("v0", 0.0, "m/s", "initial velocity"),\n'
    assert marker in source
    (extended / "fmu.py").write_text(
        source.replace(marker, marker + '        parameter("damping", 0.0, "N.s/m", "damping"),\n')
    )
    a = build_package_fmu(original, SLAVES["toy_mass"], tmp_path / "a")
    b = build_package_fmu(original, SLAVES["toy_mass"], tmp_path / "b")
    c = build_package_fmu(extended, SLAVES["toy_mass"], tmp_path / "c")
    guid = {k: read_model_description(str(p)).guid for k, p in {"a": a, "b": b, "c": c}.items()}
    assert guid["a"] == guid["b"] != guid["c"]
    # a model without a card is documented too, from its class alone
    for path in (a, c):
        assert fmu_problems(path) == []
        page = ElementTree.fromstring(_read(path, "documentation/index.html"))
        assert {v.name for v in read_model_description(str(path)).modelVariables} <= (
            _first_column(page)
        )


@pytest.mark.parametrize("folder", FOLDERS)
def test_min_max_in_the_modelDescription_are_the_spec_bounds(build_model_fmu, folder):
    md = read_model_description(str(build_model_fmu(folder)))
    written = {v.name: v for v in md.modelVariables}
    for spec in CARDS[folder].variables():
        if spec.causality != "parameter" or spec.type != "Real":
            continue
        v = written[spec.name]
        for got, want in ((v.min, spec.minimum), (v.max, spec.maximum)):
            assert (None if got is None else float(got)) == want, spec.name


def heavy_ship_messages(path: str) -> list[list]:
    """(status, message) pairs the ShipDynamics FMU at ``path`` logs when initialised with a
    mass above its bound (run in a fresh interpreter by the test below)."""
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages: list[list] = []
    callbacks = collecting_callbacks(lambda status, text: messages.append([status, text]))
    unzipped = extract(str(path))
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="heavy",
    )
    _FATAL.append((fmu, callbacks))
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["mass"]], [1.0e10])
    try:
        fmu.exitInitializationMode()
    except Exception as error:
        messages.append([-1, str(error)])
    shutil.rmtree(unzipped, ignore_errors=True)  # the fatal instance is never used again
    return messages


def test_a_value_above_a_new_bound_fails_initialisation_naming_it(build_model_fmu) -> None:
    """ShipDynamics mass above rho C_B L B T at the ends of the ranges (docs/theory.md §1.1).
    In a fresh interpreter: pythonfmu 0.7 leaves a process unfit for more FMUs after a few
    fatal initialisations."""
    import json
    import subprocess
    import sys

    here = Path(__file__).resolve().parent
    code = (
        f"import json, os, sys; sys.path.insert(0, r'{here}')\n"
        "from test_fmu_self_description import heavy_ship_messages\n"
        "print(json.dumps(heavy_ship_messages(sys.argv[1])))\n"
        "sys.stdout.flush(); os._exit(0)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, str(build_model_fmu("ship_dynamics"))],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    messages = json.loads(proc.stdout.strip().splitlines()[-1])
    assert any("fmi2ExitInitializationMode" in text for status, text in messages if status == -1)
    errors = [text for status, text in messages if status >= 3]
    assert any("'mass'" in t and "allowed (0, 7.2e+09] kg" in t for t in errors), messages
