"""The ShipDynamics FMU through fmpy (docs/fmu_base.md section 3).

References: the FMI 2.0 standard as checked by fmpy's validation (plus our unit/description/
state checks), the ShipModel itself for identical outputs (the FMU only adapts), and the
parameter bounds declared in fmus.ship_dynamics.parameters.
"""

from __future__ import annotations

import math
import shutil

import fmpy
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
)
from groundsim.fmus.ship_dynamics.parameters import (
    CONTACT_SLOT_INPUTS,
    DAMPING_INPUTS,
    INPUTS,
    OUTPUT_NAMES,
    PARAMETERS,
)
from groundsim.orchestrator.fmu_checks import fmu_problems
from support.fmi_callbacks import collecting_callbacks


@pytest.fixture(scope="module")
def fmu_path(build_model_fmu):
    return build_model_fmu("ship_dynamics")


@pytest.fixture(scope="module")
def unzipped(fmu_path, tmp_path_factory):
    folder = extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("ship_fmu")))
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


class Instance:
    """One fmpy FMU2Slave of the ShipDynamics FMU with its log captured."""

    def __init__(self, fmu_path, unzipped, name: str, parameters: dict | None = None):
        md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self._callbacks = collecting_callbacks(
            lambda status, text: self.messages.append((status, text))
        )
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for key, value in (parameters or {}).items():
            self.fmu.setReal([self.vr[key]], [value])
        self.out = [self.vr[n] for n in OUTPUT_NAMES]
        self.inp = [self.vr[v.name] for v in INPUTS]

    def initialise(self) -> None:
        self.fmu.exitInitializationMode()

    def step(self, t: float, h: float, inputs: list[float] | None = None) -> list[float]:
        if inputs is not None:
            self.fmu.setReal(self.inp, inputs)
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return self.fmu.getReal(self.out)

    def outputs(self) -> list[float]:
        return self.fmu.getReal(self.out)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()


TURN = [0.0] * 12 + [0.3, 1.0]  # rudder 0.3 rad, thrust_ratio 1

#: instances that returned fmi2Fatal: FMI 2.0 allows no further call on them, not even
#: fmi2FreeInstance (pythonfmu 0.7 crashes the process after a few such calls), so they are
#: kept alive (with their logger callbacks) until the process ends
_FATAL_INSTANCES: list[Instance] = []


def test_fmu_passes_validation(fmu_path):
    assert fmu_problems(fmu_path) == []
    md = read_model_description(str(fmu_path))
    names = [v.name for v in md.modelVariables]
    expected = [v.name for v in PARAMETERS + INPUTS] + list(OUTPUT_NAMES)
    expected += [v.name for v in CONTACT_SLOT_INPUTS + DAMPING_INPUTS]  # after the outputs
    assert names == expected
    assert md.modelName == "ShipDynamics"
    experiment = md.defaultExperiment
    assert float(experiment.stopTime) == 40.0 and float(experiment.stepSize) == 0.05


def test_simulate_from_default_experiment(fmu_path):
    result = fmpy.simulate_fmu(str(fmu_path))
    assert result["time"][-1] == pytest.approx(40.0)
    assert result["north"][-1] == pytest.approx(200.0, rel=1e-6)  # 5 m/s held for 40 s
    assert all(math.isfinite(x) for name in OUTPUT_NAMES for x in result[name])


def test_state_save_restore_and_serialize(fmu_path, unzipped):
    ship = Instance(fmu_path, unzipped, "a")
    try:
        ship.initialise()
        t, h = 0.0, 0.05
        for _ in range(100):
            ship.step(t, h, TURN)
            t += h
        t1 = t
        state = ship.fmu.getFMUstate()
        serialized = ship.fmu.serializeFMUstate(state)
        first = []
        for _ in range(100):
            first.append(ship.step(t, h, TURN))
            t += h
        ship.fmu.setFMUstate(state)
        t = t1
        again = []
        for _ in range(100):
            again.append(ship.step(t, h, TURN))
            t += h
        assert again == first
        ship.fmu.setFMUstate(ship.fmu.deSerializeFMUstate(serialized))
        t = t1
        third = []
        for _ in range(100):
            third.append(ship.step(t, h, TURN))
            t += h
        assert third == first
        ship.fmu.freeFMUstate(state)
    finally:
        ship.close()


def test_two_instances_are_independent(fmu_path, unzipped):
    a = Instance(fmu_path, unzipped, "a")
    b = Instance(fmu_path, unzipped, "b", {"initial_surge_velocity": 2.0})
    solo = Instance(fmu_path, unzipped, "solo")
    try:
        for inst in (a, b, solo):
            inst.initialise()
        t = 0.0
        for _ in range(50):
            out_a = a.step(t, 0.05, TURN)
            b.step(t, 0.05, [0.0] * 12 + [-0.3, 0.0])
            out_solo = solo.step(t, 0.05, TURN)
            t += 0.05
        assert out_a == out_solo  # b's different parameters and inputs never leak into a
        assert b.outputs()[6] < 2.0  # b coasts down at its own speed
    finally:
        for inst in (a, b, solo):
            inst.close()


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("mass", -1.0e7),
        ("length_pp", -174.0),
        ("gm_transverse", 0.0),
        ("gm_longitudinal", -1.0),
        ("damping_ratio_roll", 1.0),
        ("damping_ratio_heave", -0.1),
        ("max_internal_step", 0.0),
        ("max_internal_step", 10.0),
        ("max_internal_step", math.nan),
    ],
)
def test_bad_parameter_fails_initialisation_naming_it(fmu_path, unzipped, name, value):
    ship = Instance(fmu_path, unzipped, "bad", {name: value})
    _FATAL_INSTANCES.append(ship)
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        ship.initialise()
    errors = [text for status, text in ship.messages if status >= 3]
    assert any(f"'{name}'" in text and "allowed" in text for text in errors), ship.messages


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_rejected(fmu_path, unzipped, bad):
    ship = Instance(fmu_path, unzipped, "nan")
    try:
        ship.initialise()
        before = ship.step(0.0, 0.05, [0.0] * 12 + [0.0, 1.0])
        inputs = [0.0] * 12 + [0.0, 1.0]
        inputs[2] = bad  # contact_force_z
        ship.fmu.setReal(ship.inp, inputs)
        with pytest.raises(Exception, match="fmi2DoStep failed"):
            ship.fmu.doStep(currentCommunicationPoint=0.05, communicationStepSize=0.05)
        after = ship.outputs()
        assert all(math.isfinite(x) for x in after)
        assert after == before
        assert any("contact_force_z" in text for status, text in ship.messages if status >= 2)
    finally:
        ship.close()


def test_fmu_outputs_equal_direct_model(fmu_path, unzipped, make_ship):
    """The adapter adds nothing: FMU outputs are the ShipModel's, bit for bit."""
    ship = Instance(fmu_path, unzipped, "direct")
    model = make_ship()
    try:
        ship.initialise()
        t = 0.0
        loads = ((1.0e5, 0.0, -2.0e6), (80.0, 5.0, 11.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0e6))
        inputs = [*loads[0], *loads[1], *loads[2], *loads[3], 0.2, 0.8]
        for _ in range(40):
            out = ship.step(t, 0.05, inputs)
            model.advance(0.05, 0.2, 0.8, loads)
            t += 0.05
        assert out == list(model.output_values())
    finally:
        ship.close()
