"""An FMU error mid-run ends the run cleanly: partial rows kept, status "incomplete", the FMU's
own logged message in the error, and the master usable again afterwards (reset)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from groundsim.orchestrator.coupling.master import Master
from groundsim.orchestrator.results.run_result import TimeSeries
from groundsim.orchestrator.results.store import read_results, write_results

PARAMS = {"A": {"mass": 1.0}, "B": {"mass": 2.0, "stiffness": 4.0, "x0": 0.1}}


@pytest.fixture(scope="module")
def master(toy_fmus):
    m = Master({"A": toy_fmus["ToyMass"], "B": toy_fmus["ToySpring"]})
    yield m
    m.close()


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi", "iterative-gauss-seidel"])
def test_failure_mid_run_keeps_rows_and_message(master: Master, algorithm: str, tmp_path) -> None:
    params = {"A": PARAMS["A"], "B": {**PARAMS["B"], "fail_time": 0.5}}
    r = master.run(1.0, 0.01, parameters=params, output_interval=0.05, algorithm=algorithm)
    assert r.status == "incomplete"
    assert "FMU B" in r.error and "fmi2DoStep" in r.error
    assert "toy spring broke at t = 0.5 s as requested" in r.error  # the FMU's own log
    assert r.timeseries.time[-1] == pytest.approx(0.5)
    assert len(r.timeseries) == 11
    complete = master.run(1.0, 0.01, parameters=PARAMS, output_interval=0.05, algorithm=algorithm)
    np.testing.assert_array_equal(r.timeseries["A.x_a"], complete.timeseries["A.x_a"][:11])

    write_results(tmp_path, r, plots=False)
    ts, summary, record = read_results(tmp_path)
    assert record["status"] == "incomplete"
    assert "toy spring broke" in record["error"]
    assert record["output_rows"] == 11
    np.testing.assert_array_equal(ts["A.x_a"], r.timeseries["A.x_a"])


def test_bad_parameter_fails_initialisation_with_the_located_message(master: Master) -> None:
    r = master.run(1.0, 0.01, parameters={"B": {"mass": -1.0}})
    assert r.status == "incomplete"
    assert "parameter 'mass' = -1.0 kg is invalid: allowed (0, inf) kg" in r.error
    assert len(r.timeseries) == 0
    good = master.run(1.0, 0.01, parameters=PARAMS)  # the fatal instance was re-instantiated
    assert good.complete, good.error


def test_unknown_variable_is_a_setup_error(master: Master) -> None:
    with pytest.raises(ValueError, match="B has no parameter 'massa'"):
        master.run(1.0, 0.01, parameters={"B": {"massa": 1.0}})
    assert master.run(1.0, 0.01, parameters=PARAMS).complete


def test_csv_round_trip_is_exact(tmp_path) -> None:
    rng = np.random.default_rng(1)
    ts = TimeSeries(
        np.arange(5) * 0.1,
        {"X.a": rng.normal(size=5), "X.b": rng.normal(size=5)},
        {"X.a": "m", "X.b": "N"},
    )
    ts.write_csv(tmp_path / "t.csv", tmp_path / "u.json")
    back = TimeSeries.read_csv(tmp_path / "t.csv", tmp_path / "u.json")
    np.testing.assert_array_equal(back.time, ts.time)
    for n in ts.names:
        np.testing.assert_array_equal(back[n], ts[n])
    assert back.units == ts.units
    assert json.loads((tmp_path / "u.json").read_text()) == ts.units
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "u.json"]  # no temp files


def test_real_ship_fmu_refuses_a_non_finite_input(private_cache) -> None:
    """Through the real ShipDynamics FMU: a NaN rudder angle (bypassing scenario validation,
    which refuses it) is rejected by the FMU at the first step; the error carries the FMU's
    message naming the input."""
    from groundsim.orchestrator.fmu_build import ensure_fmus

    with Master({"ShipDynamics": ensure_fmus()["ShipDynamics"]}) as m:
        r = m.run(1.0, 0.1, start_values={"ShipDynamics": {"rudder_angle": float("nan")}})
        assert r.status == "incomplete"
        assert "FMU ShipDynamics: fmi2DoStep failed (discard) at t = 0 s" in r.error
        assert "rudder_angle = nan" in r.error
        assert len(r.timeseries) == 1  # the initial row
        ok = m.run(1.0, 0.1)
        assert ok.complete, ok.error
        assert ok.timeseries["ShipDynamics.north"][-1] > 0.0


def test_fmu_without_a_binary_for_this_platform_is_a_clear_error(toy_fmus, tmp_path) -> None:
    import zipfile

    from groundsim.orchestrator.coupling.master import FmuLoadError

    stripped = tmp_path / "ToyMass.fmu"
    with zipfile.ZipFile(toy_fmus["ToyMass"]) as src, zipfile.ZipFile(stripped, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item))
    with pytest.raises(FmuLoadError, match=r"no binary for this platform \(binaries/linux64"):
        Master({"A": stripped})
    with pytest.raises(FmuLoadError, match="does not exist"):
        Master({"A": tmp_path / "nothing.fmu"})


def test_loading_an_fmu_does_not_swap_pythonfmu_for_its_bundled_copy(toy_fmus, tmp_path) -> None:
    """Regression: a pythonfmu FMU puts its own copy of pythonfmu (without binaries) on
    sys.path; if the host had not imported pythonfmu yet, FMUs built later in the same
    process lacked binaries/ and poisoned the build cache. Fresh interpreter: load an FMU
    through the master first, then build one; it must carry binaries/linux64."""
    import subprocess
    import sys
    import zipfile

    code = (
        f"import sys; sys.path.insert(0, r'{Path(__file__).resolve().parents[1]}')\n"
        "from groundsim.orchestrator.coupling.master import Master\n"
        f"m = Master({{'A': r'{toy_fmus['ToyMass']}'}})\n"
        "import pythonfmu; print(pythonfmu.__file__)\n"
        "from support.toy_build import build_toy_fmu\n"
        "from pathlib import Path\n"
        f"print(build_toy_fmu('toy_spring', Path(r'{tmp_path}')))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout.split()
    assert "resources" not in out[0], out[0]
    names = zipfile.ZipFile(out[1]).namelist()
    assert "binaries/linux64/ToySpring.so" in names


def test_ctrl_c_keeps_the_rows(master: Master) -> None:
    from groundsim.orchestrator.coupling.algorithms import GaussSeidel

    class Interrupted(GaussSeidel):
        count = 0

        def step(self, system, t, h):
            if self.count == 20:
                raise KeyboardInterrupt
            self.count += 1
            super().step(system, t, h)

    r = master.run(1.0, 0.01, parameters=PARAMS, algorithm=Interrupted())
    assert r.status == "interrupted" and "interrupted by the user at t = 0.2 s" in r.error
    assert len(r.timeseries) == 21
