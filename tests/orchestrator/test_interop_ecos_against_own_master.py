"""Our FMUs in ecos (ecospy's ``ecos`` program, a native C++ co-simulation host) against our
own runs of the same FMUs.

ecos is not a Python host: it loads pythonfmu FMUs only with ``groundsim host-env``'s
environment (checked below: without it the process dies at load). Two systems:

(a) ShipDynamics alone, 2 s at 0.02 s, against ``fmpy.simulate_fmu`` of the same FMU file:
    with its default values (the ship sails straight ahead), and with 20 degrees of rudder, an
    initial heel and an initial heave velocity (the ship turns, rolls and heaves), the values
    given to ecos as an SSP parameter set.
(b) The reference case (examples/rock_grounding.toml, the hard-grounding case of
    docs/reference_cases.md section 4) exported with ``export_ssp`` and shortened to 10 s
    (contact starts after about 4 s; by 10 s the rock has torn more than 10 m of bottom,
    checked below), Jacobi at 0.02 s, against our Jacobi master (``run_scenario``).

What is compared, and why it is aligned as it is:

- **Full precision: every output, every row, 1e-9 relative.** ecos' CSV file cannot show
  that: it prints Reals with six decimals (``std::to_string``). ``run_ecos(exact=True)`` adds
  a recorder FMU connected to every output (it feeds nothing back) that writes the values ecos
  exchanges at each communication point with 17 digits. These are compared with our runs at
  the same communication points: rows 1..N of every output of the coupled system (and its
  row 0 for ShipDynamics, which starts from its parameters), all rows of the single FMU. In
  practice they agree bit for bit; 1e-9 is the tolerance asked for.
- **ecos' own CSV, to its resolution.** Every value must equal our value printed as ecos
  prints it (``"%f"``): exact equality of six-decimal numbers, rows 1..N (row 0 of a fed FMU
  is computed by ecos from its upstream's start values, as in libcosim). ecos writes a row
  after setting the new inputs and reading the outputs again, so an output with direct
  feedthrough that our FMU updates when an input is set (the structure's ``contact_force_*``,
  ``StructureSlave.set_real``) holds at ``t`` the value for the inputs of ``t``, which our
  master records at ``t + h`` (it records right after the step: the force the ship receives
  next). Those three columns are compared one row shifted, and shown to differ unshifted.
- The summary (max penetration, stopping distance, damage, energies) of the recorded series
  equals our Jacobi master's to 1e-9 relative.
- ecos applies an SSP parameter set only by name and only one: ``run_ecos`` renames every
  component's set to one name. Checked: every Real parameter of the archive appears with its
  value in ecos' CSV, including ShipDynamics' radii of gyration, whose FMU defaults are NaN.
"""

from __future__ import annotations

import shlex
import sys
import tempfile
from contextlib import redirect_stdout
from io import StringIO
from pathlib import Path

import numpy as np
import pytest
from groundsim.orchestrator.interop.ecos import ecos_available, run_ecos
from groundsim.orchestrator.interop.host_env import host_env
from groundsim.orchestrator.interop.ssp import export_ssp
from groundsim.orchestrator.results.summary import summarize_timeseries
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.ssd import InteropError, read_ssd
from support.interop_reference import MACRO_STEP, MODELS, jacobi_reference_scenario

pytestmark = pytest.mark.skipif(ecos_available() is not None, reason=str(ecos_available()))

H = MACRO_STEP
END = 10.0
SHIP_END = 2.0
TURNING = {"rudder_angle": 0.35, "initial_roll": 0.05, "initial_heave_velocity": 0.2}
#: outputs that our FMUs update when an input is set (direct feedthrough, StructureSlave)
FEEDTHROUGH = [f"BottomStructure.contact_force_{a}" for a in "xyz"]
SUMMARY_KEYS = (
    "stopping_distance",
    "max_penetration",
    "damage_length",
    "damage_width",
    "dissipated_energy",
    "friction_energy",
    "max_bow_rise",
)


def relative_error(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    scale = np.maximum(np.abs(a), np.abs(b))
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(same, 0.0, np.abs(a - b) / np.where(scale > 0, scale, 1.0))
    return float(np.nan_to_num(rel, nan=np.inf).max(initial=0.0))


def as_ecos_prints(values: np.ndarray) -> np.ndarray:
    """``values`` as ecos writes them (C++ std::to_string: printf "%f"), read back."""
    return np.array([float(f"{x:f}") for x in values])


# --- the environment ----------------------------------------------------------------------------
def test_host_env_names_this_interpreters_libpython_and_packages():
    import numpy
    import scipy
    from groundsim.orchestrator.cli import main

    env = host_env()
    assert set(env) == {"LD_PRELOAD", "PYTHONHOME", "PYTHONPATH"}
    lib = Path(env["LD_PRELOAD"])
    assert lib.is_file() and lib.name.startswith("libpython"), lib
    assert env["PYTHONHOME"].split(":")[0] == sys.base_prefix
    folders = env["PYTHONPATH"].split(":")
    for module in (numpy, scipy):
        assert str(Path(module.__file__).resolve().parents[1]) in folders
    out = StringIO()
    with redirect_stdout(out):
        assert main(["host-env"]) == 0
    printed = dict(
        shlex.split(line)[1].split("=", 1) for line in out.getvalue().splitlines() if line
    )
    assert printed == env


def test_without_the_host_env_ecos_cannot_load_a_pythonfmu_fmu(build_model_fmu, tmp_path):
    run = run_ecos(
        build_model_fmu("ship_dynamics"),
        end_time=0.2,
        step_size=H,
        work_dir=tmp_path,
        env={"LD_PRELOAD": "", "PYTHONHOME": "", "PYTHONPATH": ""},
    )
    assert run.returncode != 0 and not run.complete  # SIGSEGV here (status -11)


# --- (a) one FMU -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ship_fmu(build_model_fmu) -> Path:
    return build_model_fmu("ship_dynamics")


def fmpy_run(fmu: Path, start_values: dict) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    from fmpy import read_model_description, simulate_fmu

    md = read_model_description(str(fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    rows = simulate_fmu(
        str(fmu),
        start_values=start_values,
        stop_time=SHIP_END,
        step_size=H,
        output_interval=H,
        output=outputs,
    )
    return np.asarray(rows["time"]), {n: np.asarray(rows[n], dtype=float) for n in outputs}


def test_one_fmu_in_ecos_writes_fmpys_values_to_six_decimals(ship_fmu, tmp_path):
    time, ref = fmpy_run(ship_fmu, {})
    run = run_ecos(ship_fmu, end_time=SHIP_END, step_size=H, work_dir=tmp_path)
    assert run.complete, run.log
    assert len(run.csv) == len(time) == round(SHIP_END / H) + 1
    assert np.abs(run.csv.time - time).max() < 1e-12
    for name, values in ref.items():
        column = run.csv[f"ShipDynamics.{name}"]
        assert np.array_equal(column, as_ecos_prints(values), equal_nan=True), name


def test_one_fmu_in_ecos_equals_fmpy_to_1e_9_at_full_precision(ship_fmu, tmp_path):
    time, ref = fmpy_run(ship_fmu, TURNING)
    run = run_ecos(
        ship_fmu,
        end_time=SHIP_END,
        step_size=H,
        work_dir=tmp_path,
        exact=True,
        start_values=TURNING,
    )
    assert run.complete, run.log
    rec = run.recorded
    assert rec is not None and len(rec) == len(time)
    assert relative_error(rec.time, time) <= 1e-9
    assert abs(ref["yaw"][-1]) > 1e-4 and np.ptp(ref["roll"]) > 0.01  # it turns and rolls
    for name, values in ref.items():
        assert relative_error(rec[f"ShipDynamics.{name}"], values) <= 1e-9, name
        csv = run.csv[f"ShipDynamics.{name}"]
        assert np.array_equal(csv, as_ecos_prints(values), equal_nan=True), name


# --- (b) the exported reference system ---------------------------------------------------------------
@pytest.fixture(scope="module")
def fmus(build_model_fmu) -> dict[str, Path]:
    return {p.stem: p for p in (build_model_fmu(m) for m in MODELS)}


@pytest.fixture(scope="module")
def scenario():
    return jacobi_reference_scenario(END)


@pytest.fixture(scope="module")
def archive(scenario, fmus, tmp_path_factory) -> Path:
    return export_ssp(scenario, tmp_path_factory.mktemp("ssp") / "rock.ssp", fmus=fmus)


@pytest.fixture(scope="module")
def real_parameters(archive) -> dict[str, float]:
    return {
        f"{c.name}.{name}": value
        for c in read_ssd(archive).components
        for name, (type_, value) in c.parameters.items()
        if type_ == "Real"
    }


@pytest.fixture(scope="module")
def ecos_run(archive, real_parameters, tmp_path_factory):
    run = run_ecos(
        archive,
        end_time=END,
        work_dir=tmp_path_factory.mktemp("ecos"),
        exact=True,
        csv_extra=list(real_parameters),
    )
    assert run.complete, run.log
    return run


@pytest.fixture(scope="module")
def ours(scenario, fmus):
    result = run_scenario(scenario, algorithm="jacobi", fmus=fmus, plots=False)
    assert result.complete, result.error
    return result.timeseries


def summarize(ts, scenario):
    ship = scenario.ship
    return summarize_timeseries(
        ts.time, ts.columns, length_pp=ship["length_pp"], draught=ship["draught"]
    )


def test_ecos_applies_every_parameter_of_the_archive(ecos_run, real_parameters, ship_fmu):
    from fmpy import read_model_description

    defaults = {v.name: v.start for v in read_model_description(str(ship_fmu)).modelVariables}
    assert np.isnan(float(defaults["radius_of_gyration_roll"]))  # so the check means something
    for column, value in real_parameters.items():
        got = ecos_run.csv[column][0]
        assert got == float(f"{value:f}") or (np.isnan(got) and np.isnan(value)), column
    assert ecos_run.csv["ShipDynamics.radius_of_gyration_roll"][0] == 11.27


def test_contact_happens_in_the_shortened_case(ecos_run, scenario):
    summary = summarize(ecos_run.recorded, scenario)
    assert summary["damage_length"] > 10.0
    assert summary["max_penetration"] > 0.5


def test_ecos_exchanges_our_jacobi_masters_values_to_1e_9(ecos_run, ours):
    rec = ecos_run.recorded
    assert len(rec) == len(ours) == round(END / H) + 1
    assert set(rec.names) == set(ours.names)
    assert relative_error(rec.time, ours.time) <= 1e-9
    for name in ours.names:
        first = 0 if name.startswith("ShipDynamics.") else 1
        assert relative_error(rec[name][first:], ours[name][first:]) <= 1e-9, name


def test_ecos_csv_is_our_jacobi_master_to_six_decimals_feedthrough_one_row_early(ecos_run, ours):
    csv = ecos_run.csv
    for name in ours.names:
        if name in FEEDTHROUGH:
            # the row at t holds the force for the inputs of t: ours one row later
            assert np.array_equal(csv[name][:-1], as_ecos_prints(ours[name][1:])), name
            assert not np.array_equal(csv[name][1:], as_ecos_prints(ours[name][1:])), name
        else:
            expected = as_ecos_prints(ours[name][1:])
            assert np.array_equal(csv[name][1:], expected, equal_nan=True), name


def test_ecos_summary_equals_our_jacobi_masters(ecos_run, ours, scenario):
    a, b = summarize(ecos_run.recorded, scenario), summarize(ours, scenario)
    for key in SUMMARY_KEYS:
        assert relative_error(np.array([a[key]]), np.array([b[key]])) <= 1e-9, (key, a, b)
    assert a["inner_bottom_breached"] == b["inner_bottom_breached"]


def test_a_work_dir_pythonfmu_cannot_load_from_is_refused_before_ecos_runs(ship_fmu, tmp_path):
    unsafe = tmp_path / "é%#x"
    with pytest.raises(InteropError, match=r"work_dir .*characters other than"):
        run_ecos(ship_fmu, end_time=SHIP_END, step_size=H, work_dir=unsafe)
    assert not unsafe.exists()


def test_the_default_work_folder_avoids_an_unsafe_tmpdir(ship_fmu, tmp_path, monkeypatch):
    unsafe = tmp_path / "é%#x"
    unsafe.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(unsafe))  # TMPDIR=.../é%#x
    run = run_ecos(ship_fmu, end_time=SHIP_END, step_size=H)
    assert run.complete, run.log
    assert len(run.csv) == round(SHIP_END / H) + 1
    assert list(unsafe.iterdir()) == []
