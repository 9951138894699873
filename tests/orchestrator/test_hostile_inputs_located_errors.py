"""Inputs that used to end in a traceback, a memory error or a misleading message get one
located line before anything is built: a scenario file that is not UTF-8, a run whose output
buffer or step count is absurd, a hull mesh too fine for memory (its estimate checked against
the memory a real build takes), SSP values that are not numbers; and an OSP export into the
folder that already holds one of the scenario's FMUs works."""

from __future__ import annotations

import tracemalloc
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest
import tomllib
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.common.variables import check_parameters
from groundsim.fmus.seabed.model import SeabedModel
from groundsim.fmus.seabed.parameters import VARIABLES as SEABED_VARIABLES
from groundsim.fmus.seabed.parameters import estimated_mesh_bytes
from groundsim.orchestrator.cli import main
from groundsim.orchestrator.interop.osp import export_osp
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import (
    MAX_MACRO_STEPS,
    ScenarioError,
    estimated_output_bytes,
    load_scenario,
    parse_scenario,
)

REPO = Path(__file__).resolve().parents[2]
ROCK = REPO / "examples" / "rock_grounding.toml"
SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
GS_NS = "https://groundsim.example/SSP/MasterAnnotation"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"


def _rock(**master: float) -> dict:
    data = tomllib.loads(ROCK.read_text())
    data["master"] = {**data["master"], **master}
    return data


def _error(data: dict) -> str:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, ROCK)
    message = str(info.value)
    assert message.startswith(f"{ROCK}: ") and "\n" not in message
    return message


def _cli_error(capsys, *argv: str) -> str:
    """The one line ``groundsim`` prints for a user error (exit status 2, no traceback)."""
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert err.startswith("groundsim: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


# --- a scenario file that is not UTF-8 ------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "where"),
    [
        (b'title = "Gr\xf8nland"\n[ship]\n', "line 1, column 12 (byte offset 11) in the value of title"),
        (b"[ship]\nbreadth = 32.2  # B\xe6redygtig\n", "line 2, column 20 (byte offset 26) in a comment"),
        (b"[master]\nend_time = 4.0\n[ship]\nname = 'Sk\xe5l'\n", "line 4, column 11 (byte offset 41) in the value of ship.name"),
    ],
)  # fmt: skip
def test_a_latin1_file_names_the_file_line_and_byte(
    tmp_path, capsys, text: bytes, where: str
) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {where}: byte 0x"), message
    assert "is not UTF-8" in message and "allowed: UTF-8 text" in message
    assert str(path) in _cli_error(capsys, "run", str(path), "--out", str(tmp_path / "o"))
    assert not (tmp_path / "o").exists()


# --- the output buffer and the number of macro steps ----------------------------------------------
@pytest.mark.parametrize("end_time", [1e9, 1e300])
def test_an_end_time_whose_output_buffer_cannot_fit_is_refused(end_time: float) -> None:
    message = _error(_rock(end_time=end_time, output_interval=0.02))
    assert f"master.end_time = {end_time!r} is invalid: recording" in message
    assert "GROUNDSIM_MAX_OUTPUT_BYTES" in message and "TiB of memory" in message
    assert "allowed: end_time <= " in message


def test_the_output_estimate_bounds_a_real_run_and_the_limit_is_a_setting(
    private_cache, monkeypatch
) -> None:
    data = _rock(end_time=0.1, output_interval=0.02)
    data["controls"]["thrust_ratio"] = [[0.0, 1.0], [1.0, 0.5]]  # a table: recorded as well
    scenario = parse_scenario(data, ROCK)
    rows, columns, need = estimated_output_bytes(scenario.master, scenario.fmus)
    result = run_scenario(scenario, plots=False)
    assert result.complete, result.error
    assert rows == len(result.timeseries) == 6
    assert columns == len(result.timeseries.columns) + 1  # + time: every column counted
    assert need == rows * columns * 8
    monkeypatch.setenv("GROUNDSIM_MAX_OUTPUT_BYTES", str(need - 1))
    assert "above the limit of" in _error(data)
    monkeypatch.setenv("GROUNDSIM_MAX_OUTPUT_BYTES", "lots")
    with pytest.raises(ScenarioError, match="environment GROUNDSIM_MAX_OUTPUT_BYTES = 'lots'"):
        parse_scenario(data, ROCK)


def test_more_macro_steps_than_the_cap_are_refused() -> None:
    # 1.5e9 steps of 0.02 s, recorded every 1000 s: a small buffer, but days of stepping
    message = _error(_rock(end_time=3e7, output_interval=1000.0))
    assert "master.end_time = 30000000.0 is invalid: 1.5e+09 macro steps" in message
    assert (
        f"at most {MAX_MACRO_STEPS:.0e} macro steps" in message and "end_time <= 2e+07 s" in message
    )
    # a step count no float can hold is refused the same way, not by an OverflowError
    message = _error(_rock(end_time=1e10, macro_step=1e-300, output_interval=1e-300))
    assert "master.end_time = 10000000000.0 is invalid: at most" in message


# --- the hull mesh and the contact grid -----------------------------------------------------------
def test_a_mesh_too_fine_for_memory_is_refused_with_the_estimate() -> None:
    data = _rock()
    data["seabed"]["mesh_resolution"] = 0.05  # inside the parameter's range
    message = _error(data)
    assert (
        "seabed.mesh_resolution = 0.05 is invalid: the hull mesh of about 13.7 million panels"
        in message
    )
    assert "GiB of memory, above the limit of 4 GiB (GROUNDSIM_MAX_MESH_BYTES)" in message
    assert "allowed: mesh_resolution >= 0.074 m for this hull" in message
    data["seabed"]["mesh_resolution"] = 0.074  # what the message allows is allowed
    parse_scenario(data, ROCK)


def test_a_contact_grid_too_fine_for_memory_blames_its_block_size(capsys, tmp_path) -> None:
    data = _rock()
    data["seabed"].update(mesh_resolution=0.5, contact_block_size=0.02)
    message = _error(data)
    assert "seabed.contact_block_size = 0.02 is invalid: its contact grid of about" in message
    assert "allowed: contact_block_size >= " in message
    path = tmp_path / "grid.toml"
    path.write_text(
        ROCK.read_text().replace("rock_depth = 9.5", "rock_depth = 9.5\ncontact_block_size = 0.02")
    )
    assert "seabed.contact_block_size = 0.02" in _cli_error(capsys, "run", str(path))


@pytest.mark.parametrize(
    ("given", "resolutions"),
    [
        ({"seabed_type": "rock"}, (1.0, 0.5)),
        ({"seabed_type": "soft"}, (0.5,)),
        ({"seabed_type": "rock", "rock_contact_search": "surface"}, (2.0, 0.5)),
        (
            {
                "seabed_type": "rock",
                "rock_contact_search": "surface",
                "contact_surface_spacing": 0.1,
            },
            (2.0,),
        ),
    ],
)
def test_the_mesh_estimate_is_within_a_factor_1_5_of_a_real_build(given, resolutions) -> None:
    """Peak memory (tracemalloc: every numpy buffer) of generating the hull and building the
    Seabed on it: the contact grid on a rock (and the underside height field of the
    whole-surface search), the soil tables on a soft bed."""
    generate_hull(resolution=8.0)  # imports and first-call allocations outside the measurement
    for resolution in resolutions:
        p = check_parameters(SEABED_VARIABLES, {**given, "mesh_resolution": resolution})
        estimate = estimated_mesh_bytes(p)
        tracemalloc.start()
        try:
            mesh = generate_hull(resolution=resolution)
            model = SeabedModel.from_mesh(mesh, **given)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        assert abs(estimate.panels / mesh.n_triangles - 1.0) < 0.02
        assert 1 / 1.5 < estimate.total_bytes / peak < 1.5, (resolution, estimate, peak)
        del model, mesh


# --- SSP values that are not numbers --------------------------------------------------------------
def _ssd(experiment: str = "", inline: str = "", binding: str = "") -> str:
    bindings = ""
    if inline or binding:
        values = (
            f'<ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>'
            f"{inline}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>"
            if inline
            else ""
        )
        source = f' source="{binding}"' if binding else ""
        bindings = (
            f"<ssd:ParameterBindings><ssd:ParameterBinding{source}>{values}"
            "</ssd:ParameterBinding></ssd:ParameterBindings>"
        )
    return (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription '
        f'xmlns:ssd="{SSD_NS}" xmlns:ssv="{SSV_NS}" xmlns:ssc="{SSC_NS}" xmlns:gs="{GS_NS}" '
        'name="typed" version="1.0"><ssd:System name="s"><ssd:Elements>'
        '<ssd:Component name="Ship" source="resources/Ship.fmu" '
        f'type="application/x-fmu-sharedlibrary">{bindings}</ssd:Component></ssd:Elements>'
        f"</ssd:System>{experiment}</ssd:SystemStructureDescription>\n"
    )


def _ssv(value: str) -> str:
    return (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<ssv:ParameterSet xmlns:ssv="{SSV_NS}" '
        'version="1.0" name="Ship"><ssv:Parameters><ssv:Parameter name="breadth">'
        f'<ssv:Real value="{value}" unit="m"/></ssv:Parameter></ssv:Parameters>'
        "</ssv:ParameterSet>\n"
    )


def _archive(path: Path, ssd: str, members: dict[str, str] | None = None) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.writestr("resources/Ship.fmu", b"read only after the system file")
        for name, text in (members or {}).items():
            z.writestr(name, text)
    return path


def test_a_parameter_value_that_is_not_a_number_names_file_element_and_attribute(
    tmp_path, private_cache, capsys
) -> None:
    ssd = _ssd(binding="resources/Ship.ssv")
    path = _archive(tmp_path / "abc.ssp", ssd, {"resources/Ship.ssv": _ssv("abc")})
    message = _cli_error(capsys, "run", str(path))
    assert (
        f"{path}:resources/Ship.ssv: ssv:Parameter 'breadth': ssv:Real value = 'abc' is "
        "invalid: a number (xs:double" in message
    )
    path = _archive(tmp_path / "us.ssp", ssd, {"resources/Ship.ssv": _ssv("3_2")})
    with pytest.raises(ScenarioError, match=r"ssv:Real value = '3_2' is invalid: a number"):
        load_scenario(path)


@pytest.mark.parametrize(
    ("experiment", "inline", "fragment"),
    [
        ('<ssd:DefaultExperiment startTime="x"/>', "", "ssd:DefaultExperiment startTime = 'x' is invalid: a number"),
        ('<ssd:DefaultExperiment stopTime="forty"/>', "", "ssd:DefaultExperiment stopTime = 'forty' is invalid"),
        (
            '<ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation type="org.groundsim.master">'
            '<gs:Master max_iterations="1.5"/></ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>',
            "",
            "gs:Master max_iterations = '1.5' is invalid: an integer",
        ),
        ("", '<ssv:Parameter name="draught"><ssv:Real value="deep"/></ssv:Parameter>', "ssv:Parameter 'draught': ssv:Real value = 'deep'"),
        ("", '<ssv:Parameter name="n"><ssv:Integer value="2.5"/></ssv:Parameter>', "ssv:Parameter 'n': ssv:Integer value = '2.5' is invalid: an integer"),
    ],
)  # fmt: skip
def test_a_bare_ssd_with_a_malformed_number_names_its_element(
    tmp_path, private_cache, experiment: str, inline: str, fragment: str
) -> None:
    path = tmp_path / "system.ssd"
    path.write_text(_ssd(experiment, inline))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f"{path}: {fragment}"), str(info.value)


# --- exporting into the folder of a foreign FMU ---------------------------------------------------
def test_export_osp_into_the_folder_of_a_foreign_fmu(
    tmp_path, private_cache, build_model_fmu, capsys
) -> None:
    """The foreign structure FMU lies in the export folder, under the file name our Seabed FMU
    has too: it is used where it is, not copied onto itself, and our Seabed is not copied over it."""
    folder = tmp_path / "osp"
    folder.mkdir()
    foreign = folder / "Seabed.fmu"
    foreign.write_bytes(build_model_fmu("bottom_structure").read_bytes())
    original = foreign.read_bytes()
    scenario = tmp_path / "case.toml"
    scenario.write_text(
        ROCK.read_text().replace('fmu = "BottomStructure"', 'fmu = "osp/Seabed.fmu"')
    )
    assert main(["export-osp", str(scenario), str(folder)]) == 0, capsys.readouterr().err
    assert foreign.read_bytes() == original
    root = ET.parse(folder / "OspSystemStructure.xml").getroot()
    sources = {el.get("name"): el.get("source") for el in root.iter() if el.get("source")}
    assert sources["BottomStructure"] == "Seabed.fmu"
    assert sources["Seabed"] != "Seabed.fmu" and (folder / sources["Seabed"]).is_file()
    # twice: every FMU of the system now lies in the folder, and each stays as it is
    copies = {p.name: p.read_bytes() for p in folder.glob("*.fmu")}
    assert set(copies) == set(sources.values())
    export_osp(load_scenario(scenario), folder)
    assert {p.name: p.read_bytes() for p in folder.glob("*.fmu")} == copies
