"""GroundsimSlave behaviour a host relies on beyond fmpy validation.

References: FMI 2.0 section 3.2.3 (outputs of InitialUnknowns are available in
initialisation mode, which libcosim uses to exchange initial values), and the FMU's own
modelDescription (value references must mean the variables it lists).
"""

from __future__ import annotations

import shutil
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def _instance(path, name="a"):
    md = read_model_description(str(path))
    unzip = extract(str(path))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzip,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return slave, vr, unzip


def test_outputs_are_the_initial_ones_already_in_initialisation_mode(build_model_fmu) -> None:
    slave, vr, unzip = _instance(build_model_fmu("ship_dynamics"))
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.setReal([vr["initial_north"], vr["initial_surge_velocity"]], [12.5, 3.0])
        slave.enterInitializationMode()
        during = slave.getReal([vr["north"], vr["surge_velocity"]])
        slave.exitInitializationMode()
        after = slave.getReal([vr["north"], vr["surge_velocity"]])
        assert during == after == [12.5, 3.0]
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)


def test_a_modelDescription_that_does_not_match_the_loaded_code_is_refused(
    build_model_fmu, tmp_path
) -> None:
    original = build_model_fmu("ship_dynamics")
    tampered = tmp_path / "ShipDynamics.fmu"
    with zipfile.ZipFile(original) as src, zipfile.ZipFile(tampered, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                # two variables swapped: the value references would mean other quantities
                text = data.decode()
                text = text.replace('name="north"', 'name="@@"').replace(
                    'name="east"', 'name="north"'
                )
                data = text.replace('name="@@"', 'name="east"').encode()
            dst.writestr(item, data)
    slave, _, unzip = _instance(tampered)
    try:
        with pytest.raises(Exception, match="fmi2Instantiate|instantiat"):
            slave.instantiate()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)
