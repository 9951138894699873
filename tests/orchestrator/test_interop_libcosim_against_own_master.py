"""The exported OSP system run in OSP libcosim (libcosimpy) against our own fmpy master.

Reference case: the hard-grounding reference case of docs/reference_cases.md section 4,
examples/rock_grounding.toml, shortened to 10 s of simulated time so the test stays fast
(contact starts after about 4 s; by 10 s the rock has torn more than 10 m of bottom, checked
below). Same FMUs, same macro step 0.02 s.

- libcosim's fixed-step algorithm is Jacobi (every simulator steps on the previous
  communication point's inputs), so its summary must equal our Jacobi master's: tolerance
  0.5 %; in practice they agree to rounding.
- Against our Gauss-Seidel master the two differ by the coupling error of their schemes.
  Both are first order in the macro step, so the error of each at h is estimated by
  Richardson extrapolation from its own runs at h and h/2: e(h) ~ 2 |S(h) - S(h/2)|. The
  libcosim-vs-Gauss-Seidel difference must lie within 2 (e_J + e_GS) (a factor 2 of safety on
  a first-order estimate), plus a floor at rounding level.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from groundsim.orchestrator.interop.osp import export_osp, libcosim_available, run_libcosim
from groundsim.orchestrator.results.summary import summarize_timeseries
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario
from support.interop_reference import EXAMPLE, MACRO_STEP, MODELS, jacobi_reference_scenario

pytestmark = pytest.mark.skipif(libcosim_available() is not None, reason=str(libcosim_available()))

H = MACRO_STEP
END = 10.0


def reference_scenario():
    return jacobi_reference_scenario(END)


#: compared summary quantities and their absolute floors (rounding level of each)
KEYS = {
    "stopping_distance": 1e-9,
    "max_penetration": 1e-9,
    "damage_length": 1e-9,
    "damage_width": 1e-9,
    "dissipated_energy": 1e-3,
    "friction_energy": 1e-3,
    "initial_kinetic_energy": 1e-3,
    "final_heel": 1e-9,
    "max_bow_rise": 1e-9,
}


@pytest.fixture(scope="module")
def fmus(build_model_fmu) -> dict[str, Path]:
    return {p.stem: p for p in (build_model_fmu(m) for m in MODELS)}


@pytest.fixture(scope="module")
def scenario():
    return reference_scenario()


@pytest.fixture(scope="module")
def libcosim_summary(scenario, fmus, tmp_path_factory):
    config = export_osp(scenario, tmp_path_factory.mktemp("osp"), fmus=fmus)
    result = run_libcosim(config)
    assert result.complete, result.error
    assert result.timeseries.time[-1] == pytest.approx(END)
    ts = result.timeseries
    return summarize(ts.time, ts.columns, scenario)


def summarize(time, columns, scenario):
    ship = scenario.ship
    return summarize_timeseries(time, columns, length_pp=ship["length_pp"], draught=ship["draught"])


def ours(scenario, fmus, algorithm, h):
    result = run_scenario(scenario, algorithm=algorithm, macro_step=h, fmus=fmus, plots=False)
    assert result.complete, result.error
    return result.summary


def test_group_connections_run_the_same_system_in_libcosim(scenario, fmus, tmp_path):
    """OSP VariableGroupConnections (mechanical ports, positions) instead of single ones:
    libcosim must build the same system, so the time series are identical."""
    short = scenario.with_values({"master.end_time": 6.0})
    plain = run_libcosim(export_osp(short, tmp_path / "plain", fmus=fmus)).timeseries
    grouped = run_libcosim(export_osp(short, tmp_path / "groups", fmus=fmus, groups=True))
    assert grouped.complete, grouped.error
    for name in plain.names:
        assert (grouped.timeseries[name] == plain[name]).all(), name


def test_contact_happens_in_the_shortened_case(libcosim_summary):
    assert libcosim_summary["damage_length"] > 10.0
    assert libcosim_summary["max_penetration"] > 0.5


def test_libcosim_equals_our_jacobi_master_within_half_a_percent(libcosim_summary, scenario, fmus):
    jacobi = ours(scenario, fmus, "jacobi", H)
    for key, floor in KEYS.items():
        a, b = libcosim_summary[key], jacobi[key]
        assert abs(a - b) <= 0.005 * max(abs(a), abs(b)) + floor, (key, a, b)
    assert libcosim_summary["inner_bottom_breached"] == jacobi["inner_bottom_breached"]


def test_libcosim_differs_from_gauss_seidel_by_the_predicted_coupling_error(
    libcosim_summary, scenario, fmus
):
    gs_h, gs_h2 = (
        ours(scenario, fmus, "gauss-seidel", H),
        ours(scenario, fmus, "gauss-seidel", H / 2),
    )
    j_h, j_h2 = ours(scenario, fmus, "jacobi", H), ours(scenario, fmus, "jacobi", H / 2)
    for key, floor in KEYS.items():
        e_gs = 2.0 * abs(gs_h[key] - gs_h2[key])
        e_j = 2.0 * abs(j_h[key] - j_h2[key])
        diff = abs(libcosim_summary[key] - gs_h[key])
        assert diff <= 2.0 * (e_gs + e_j) + floor, (key, diff, e_gs, e_j)


def toy_scenario(toy_fmus, tmp_path, **values):
    from support.toy_scenarios import toy_scenario_text

    path = tmp_path / "toys.toml"
    text = toy_scenario_text(toy_fmus["ToyMass"], toy_fmus["ToySpring"], output_interval=0.01)
    path.write_text(text)
    return load_scenario(path).with_values({"master.algorithm": "jacobi", **values})


def test_toy_system_in_libcosim_equals_our_jacobi_master_step_by_step(toy_fmus, tmp_path):
    """Two masses and a spring (foreign FMUs, exact per-step integration): libcosim and our
    Jacobi master exchange the same values at the same points, so every row after the
    initial one agrees to rounding (the initial row differs as explained in the SSP tests)."""
    scenario = toy_scenario(toy_fmus, tmp_path)
    ours_ts = run_scenario(scenario, plots=False).timeseries
    lib = run_libcosim(export_osp(scenario, tmp_path / "osp")).timeseries
    assert len(lib) == len(ours_ts) == 201
    for name in ours_ts.names:
        assert abs(lib[name][1:] - ours_ts[name][1:]).max() <= 1e-12, name


def test_an_fmu_failure_in_libcosim_ends_the_run_incomplete_with_rows_kept(toy_fmus, tmp_path):
    scenario = toy_scenario(toy_fmus, tmp_path, **{"fmu[1].fail_time": 0.5})
    result = run_libcosim(export_osp(scenario, tmp_path / "osp"))
    assert not result.complete
    assert "B" in result.error and "0.5" in result.error
    assert result.timeseries.time[-1] == pytest.approx(0.5)


def test_libcosim_runs_our_fmus_under_a_tmpdir_pythonfmu_cannot_load_from(toy_fmus, tmp_path):
    """libcosim unpacks the FMUs under TMPDIR; with non-ASCII letters, % or # there a
    pythonfmu FMU crashed the process (SIGSEGV): run in a fresh interpreter so a crash is a
    failure, not the end of the test session."""
    folder = export_osp(toy_scenario(toy_fmus, tmp_path), tmp_path / "osp")
    unsafe = tmp_path / "é%#x"
    unsafe.mkdir()
    code = (
        "from groundsim.orchestrator.interop.osp import run_libcosim\n"
        "from groundsim import exit_process\n"
        f"r = run_libcosim({str(folder)!r})\n"
        "print(r.status, len(r.timeseries), flush=True)\n"
        "exit_process(0)\n"
    )
    env = {**os.environ, "TMPDIR": str(unsafe)}
    run = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, (run.returncode, run.stderr[-2000:])
    assert run.stdout.split() == ["complete", "201"]
    assert list(unsafe.iterdir()) == []


def test_two_rocks_in_libcosim_equal_our_jacobi_master(fmus, tmp_path):
    """Several rocks are two more instances and the contact-slot wiring (docs/ports.md
    section 4.1), written into the OSP system as plain connections: libcosim must run the
    same system, rock by rock (each structure's record within 0.5 %)."""
    scenario = load_scenario(Path(EXAMPLE).parent / "rock_two_rocks_raking.toml").with_values(
        {
            "master.end_time": 22.0,  # the second rock is met at 17.5 s
            "master.macro_step": H,
            "master.output_interval": H,
            "master.algorithm": "jacobi",
        }
    )
    result = run_libcosim(export_osp(scenario, tmp_path / "two", fmus=fmus))
    assert result.complete, result.error
    theirs = summarize(result.timeseries.time, result.timeseries.columns, scenario)
    jacobi = ours(scenario, fmus, "jacobi", H)
    assert theirs["BottomStructure_rock2.damage_length"] > 1.0  # the second rock is met
    for key in ("damage_length", "dissipated_energy", "friction_energy", "max_penetration"):
        for prefix in ("", "BottomStructure.", "BottomStructure_rock2."):
            a, b = theirs[prefix + key], jacobi[prefix + key]
            assert abs(a - b) <= 0.005 * max(abs(a), abs(b)) + KEYS[key], (prefix + key, a, b)
