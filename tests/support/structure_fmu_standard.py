"""FMI 2.0 checks every structural FMU must pass, shared by the BottomStructure and
TabulatedStructure test folders (each chooses its model with a ``model`` fixture): fmpy
validation with no message plus the project's unit/description/state checks, the common
structural ports (docs/ports.md), exact FMU state save/restore (in memory and serialised),
direct feedthrough, the default experiment, and the FMU giving the very numbers of the
FMI-free model it adapts."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
)
from groundsim.fmus.bottom_structure.model import BottomStructureModel
from groundsim.fmus.bottom_structure.parameters import INPUT_NAMES, OUTPUT_NAMES
from groundsim.fmus.tabulated_structure.model import TabulatedStructureModel
from groundsim.orchestrator.fmu_checks import fmu_problems

from support.fmi_callbacks import collecting_callbacks

MODELS = {"bottom_structure": BottomStructureModel, "tabulated_structure": TabulatedStructureModel}
NAMES = {"bottom_structure": "BottomStructure", "tabulated_structure": "TabulatedStructure"}

MESSAGES: list[str] = []


#: one callback structure for the module (fmpy's logger proxy keeps a global pointer)
CALLBACKS = collecting_callbacks(lambda status, text: MESSAGES.append(text))
#: instances that returned fmi2Fatal may not be freed (FMI 2.0); kept until the process ends
_FATAL: list = []


@pytest.fixture(scope="module")
def unzipped(build_model_fmu, tmp_path_factory):
    folders = {
        m: extract(str(build_model_fmu(m)), unzipdir=str(tmp_path_factory.mktemp(m)))
        for m in MODELS
    }
    yield folders
    for folder in folders.values():
        shutil.rmtree(folder, ignore_errors=True)


def instantiate(path, unzipdir, name, reals=None, strings=None):
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    fmu.instantiate(callbacks=CALLBACKS, loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for key, value in (reals or {}).items():
        fmu.setReal([vr[key]], [value])
    for key, value in (strings or {}).items():
        fmu.setString([vr[key]], [value])
    return fmu, vr


def inputs_at(t: float) -> list[float]:
    return [
        1.8 * math.sin(0.25 * t),
        -3.0 * t,
        5.0 + 0.2 * t,
        11.0,
        3.0,
        -0.2,
        0.05 * math.cos(0.25 * t),
    ]


def test_passes_validation_with_exact_ports(build_model_fmu, model):
    path = build_model_fmu(model)
    assert fmu_problems(path) == []
    md = read_model_description(str(path))
    assert md.modelName == NAMES[model]
    ports = [
        (v.name, v.causality, v.type, v.unit)
        for v in md.modelVariables
        if v.causality in ("input", "output")
    ]
    expected = [
        (n, "input", "Real", "m" if "point" in n or n == "penetration" else "m/s")
        for n in INPUT_NAMES
    ]
    assert ports[: len(INPUT_NAMES)] == expected
    assert [p[0] for p in ports[len(INPUT_NAMES) :]] == list(OUTPUT_NAMES)
    experiment = md.defaultExperiment
    assert float(experiment.stopTime) == 40.0 and float(experiment.stepSize) == 0.05


def test_fmu_outputs_equal_direct_model_and_state_restores_exactly(
    build_model_fmu, unzipped, model
):
    path = build_model_fmu(model)
    fmu, vr = instantiate(path, unzipped[model], f"{model}-state")
    fmu.exitInitializationMode()
    inp = [vr[n] for n in INPUT_NAMES]
    out = [vr[n] for n in OUTPUT_NAMES[:-1]]  # Reals
    flag = vr["inner_bottom_breached"]
    direct = MODELS[model]({})
    h = 0.05
    history = []
    saved = serial = None
    for k in range(120):
        t = k * h
        u = inputs_at(t)
        fmu.setReal(inp, u)
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        direct.update(u[0], np.array(u[1:4]), np.array(u[4:7]), h)
        values = fmu.getReal(out)
        assert values == pytest.approx(list(direct.outputs().values())[:-1], rel=1e-13, abs=1e-9)
        history.append(values + [fmu.getBoolean([flag])[0]])
        if k == 59:
            saved = fmu.getFMUstate()
            serial = fmu.serializeFMUstate(saved)
    assert history[-1][3] > 0.0  # something was dissipated
    # restore in memory and replay the second half: identical outputs
    for state in (saved, fmu.deSerializeFMUstate(serial)):
        fmu.setFMUstate(state)
        for k in range(60, 120):
            t = k * h
            fmu.setReal(inp, inputs_at(t))
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            assert fmu.getReal(out) + [fmu.getBoolean([flag])[0]] == history[k]
    fmu.freeFMUstate(saved)
    fmu.terminate()
    fmu.freeInstance()
    # the model's own state is JSON-safe and restores exactly
    state = json.loads(json.dumps(direct.get_state()))
    again = MODELS[model]({})
    again.set_state(state)
    assert again.outputs() == direct.outputs()
    p, v = np.array([1.0, 5.0, 0.0]), np.array([2.0, 0.1, 0.0])
    assert np.array_equal(again.force(1.3, p, v), direct.force(1.3, p, v))


def test_direct_feedthrough_force_follows_inputs_before_the_step(build_model_fmu, unzipped, model):
    """Outputs declared dependent on inputs: setting inputs updates the force at once (from
    the committed state), as a Jacobi or iterative master expects; energies wait for doStep."""
    path = build_model_fmu(model)
    fmu, vr = instantiate(path, unzipped[model], f"{model}-feedthrough")
    fmu.exitInitializationMode()
    inp = [vr[n] for n in INPUT_NAMES]
    force_refs = [vr[f"contact_force_{c}"] for c in "xyz"]
    u = [1.2, 0.5, 5.0, 11.0, 3.0, 0.0, 0.0]
    fmu.setReal(inp, u)
    expected = MODELS[model]({}).force(u[0], np.array(u[1:4]), np.array(u[4:7]))
    assert fmu.getReal(force_refs) == pytest.approx(list(expected), rel=1e-14)
    assert fmu.getReal([vr["dissipated_energy"]]) == [0.0]
    fmu.terminate()
    fmu.freeInstance()


def test_default_experiment_runs_with_zero_force(build_model_fmu, model):
    from fmpy import simulate_fmu

    result = simulate_fmu(str(build_model_fmu(model)))
    assert float(result["time"][-1]) == pytest.approx(40.0)
    for name in ("contact_force_x", "contact_force_z", "dissipated_energy"):
        assert np.all(result[name] == 0.0)
