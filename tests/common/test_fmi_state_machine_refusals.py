"""GroundsimSlave keeps to the FMI 2.0 co-simulation state machine (docs/fmu_base.md section 5).

Reference: FMI 2.0.4 section 4.2.4, the table of which function may be called in which state,
and its footnotes for fmi2SetXXX: in instantiated a variable with initial exact or approx (and
inputs), in initializationMode one with initial exact and inputs, once initialised (state
stepComplete) only inputs and tunable parameters; never an output or a calculated parameter,
and nothing after fmi2Terminate. fmi2DoStep only once initialised. Section 2.1.3: after
fmi2Error a master may go on from an FMU state saved before (fmi2SetFMUstate) or reset.

pythonfmu 0.7 cannot return fmi2Error from Python (any exception becomes fmi2Fatal and
releases the Python slave), so a refused call returns a non-fatal status, logs an error
naming the call, the variable and the state, applies nothing and puts the instance in the
error state: the next fmi2DoStep returns fmi2Discard. That is what is checked here, through
fmpy's raw FMI functions on the built FMUs (statuses as integers: 0 OK, 2 discard, 4 fatal).
"""

from __future__ import annotations

import ctypes
import shutil
from typing import Any

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2FMUstate,
)
from groundsim.fmus.common.fmi.fmu_base import (
    INITIALIZATION_MODE,
    INSTANTIATED,
    STEP_COMPLETE,
    GroundsimSlave,
    settable_states,
)
from groundsim.fmus.common.variables import parameter, real_input, real_output
from support.fmi_callbacks import collecting_callbacks

OK, DISCARD, ERROR = 0, 2, 3
H = 0.05
MASS = 5.05e7  # ShipDynamics' default displacement mass, kg


@pytest.fixture(scope="module")
def unzipped(build_model_fmu, tmp_path_factory):
    """model folder -> (fmu path, extracted folder), extracted on first use."""
    folders: dict[str, tuple[Any, str]] = {}

    def get(model: str) -> tuple[Any, str]:
        if model not in folders:
            path = build_model_fmu(model)
            out = tmp_path_factory.mktemp(model)
            folders[model] = (path, extract(str(path), unzipdir=str(out)))
        return folders[model]

    yield get
    for _, folder in folders.values():
        shutil.rmtree(folder, ignore_errors=True)


class Raw:
    """One FMU instance driven through fmpy's raw FMI functions (statuses as integers), with
    its log captured as (status, message)."""

    def __init__(self, unzipped, model: str, name: str = "a") -> None:
        path, folder = unzipped(model)
        md = read_model_description(str(path))
        self.vars = {v.name: v for v in md.modelVariables}
        self.log: list[tuple[int, str]] = []
        self._cb = collecting_callbacks(lambda status, text: self.log.append((status, text)))
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=folder,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self._cb, loggingOn=True)
        self.c = self.slave.component
        self.fn = self.slave._functions

    def call(self, function: str, *args: Any) -> int:
        return self.fn[function](self.c, *args)

    def setup(self) -> int:
        return self.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)

    def initialise(self) -> None:
        assert self.setup() == OK
        assert self.call("fmi2EnterInitializationMode") == OK
        assert self.call("fmi2ExitInitializationMode") == OK
        assert self.errors() == []

    def step(self, t: float) -> int:
        return self.call("fmi2DoStep", t, H, 1)

    def set(self, name: str, value: Any) -> int:
        v = self.vars[name]
        vr = (ctypes.c_uint * 1)(v.valueReference)
        if v.type == "Real":
            return self.call("fmi2SetReal", vr, 1, (ctypes.c_double * 1)(value))
        if v.type == "Integer":
            return self.call("fmi2SetInteger", vr, 1, (ctypes.c_int * 1)(value))
        if v.type == "Boolean":
            return self.call("fmi2SetBoolean", vr, 1, (ctypes.c_int * 1)(int(value)))
        return self.call("fmi2SetString", vr, 1, (ctypes.c_char_p * 1)(value.encode()))

    def get(self, name: str) -> Any:
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type == "Real":
            return self.slave.getReal(vr)[0]
        if v.type == "Boolean":
            return self.slave.getBoolean(vr)[0]
        if v.type == "Integer":
            return self.slave.getInteger(vr)[0]
        return self.slave.getString(vr)[0].decode()

    def outputs(self) -> list[float]:
        reals = [v.valueReference for v in self.vars.values() if v.causality == "output"]
        reals = [vr for vr in reals if self._type(vr) == "Real"]
        return self.slave.getReal(reals)

    def _type(self, vr: int) -> str:
        return next(v.type for v in self.vars.values() if v.valueReference == vr)

    def get_state(self) -> Any:
        state = fmi2FMUstate()
        assert self.call("fmi2GetFMUstate", ctypes.byref(state)) == OK
        return state

    def errors(self) -> list[str]:
        return [m for s, m in self.log if s >= ERROR]

    def close(self) -> None:
        self.slave.freeInstance()


def _refusal(raw: Raw, *words: str) -> str:
    """The one error message of the refusal, which must name every word."""
    errors = raw.errors()
    assert len(errors) == 1, raw.log
    assert all(w in errors[0] for w in words), (words, errors[0])
    return errors[0]


# --- setters --------------------------------------------------------------------------------
def test_a_fixed_parameter_set_after_initialisation_is_refused_and_no_restore_applies_it(
    unzipped,
) -> None:
    """The defect this guards: the value was accepted (OK), ignored by the running model and
    then applied by the next fmi2SetFMUstate, so a master that rolls back changed the ship."""
    ship, reference = Raw(unzipped, "ship_dynamics", "a"), Raw(unzipped, "ship_dynamics", "ref")
    try:
        for raw in (ship, reference):
            raw.initialise()
            assert raw.step(0.0) == OK
        status = ship.set("mass", 1.0e8)
        assert status < 4  # non-fatal: with pythonfmu 0.7 it is fmi2OK (module docstring)
        message = _refusal(
            ship, "fmi2SetReal", "'mass' = 100000000.0", "stepComplete", "fixed parameter"
        )
        assert "instantiated and initializationMode" in message
        assert ship.get("mass") == MASS
        ship.log.clear()
        assert ship.step(H) == DISCARD
        _refusal(ship, "fmi2DoStep", "error state", "fmi2SetReal")

        # a state taken after the refusal holds the old mass; restoring it leaves the error state
        ship.log.clear()
        state = ship.get_state()
        assert ship.call("fmi2SetFMUstate", state) == OK
        assert ship.get("mass") == MASS
        assert ship.step(H) == OK
        assert reference.step(H) == OK
        assert ship.outputs() == reference.outputs()
        assert ship.errors() == []
        ship.call("fmi2FreeFMUstate", ctypes.byref(state))
    finally:
        ship.close()
        reference.close()


@pytest.mark.parametrize(
    ("model", "name", "value", "when", "kind"),
    [
        # a String fixed parameter once initialised
        ("seabed", "seabed_type", "soft", STEP_COMPLETE, "fixed parameter"),
        # a Boolean output once initialised
        ("bottom_structure", "inner_bottom_breached", True, STEP_COMPLETE, "output"),
        # a Real output already in initialisation mode
        ("ship_dynamics", "north", 3.0, INITIALIZATION_MODE, "output"),
        # a Real output before initialisation
        ("tabulated_structure", "contact_force_z", 1.0, INSTANTIATED, "output"),
        # an input after fmi2Terminate
        ("ship_dynamics", "rudder_angle", 0.1, "terminated", "input"),
    ],
)
def test_setting_what_the_state_does_not_allow_is_refused_naming_variable_and_state(
    unzipped, model, name, value, when, kind
) -> None:
    raw = Raw(unzipped, model)
    try:
        if when != INSTANTIATED:
            assert raw.setup() == OK
            assert raw.call("fmi2EnterInitializationMode") == OK
        if when in (STEP_COMPLETE, "terminated"):
            assert raw.call("fmi2ExitInitializationMode") == OK
        if when == "terminated":
            assert raw.call("fmi2Terminate") == OK
        before = raw.get(name)
        assert before != value
        assert raw.errors() == []
        assert raw.set(name, value) < 4
        _refusal(raw, f"'{name}'", repr(value), f"state {when}", kind)
        assert raw.get(name) == before
        if when == STEP_COMPLETE:  # once initialised the error state stops the next step
            raw.log.clear()
            assert raw.step(0.0) == DISCARD
            _refusal(raw, "fmi2DoStep", "error state")
    finally:
        raw.close()


def test_inputs_and_parameters_are_settable_where_the_standard_allows(unzipped) -> None:
    """The refusals above must not catch what FMI 2.0 permits: parameters and inputs before
    and during initialisation, inputs once initialised."""
    raw = Raw(unzipped, "ship_dynamics")
    try:
        assert raw.set("mass", 6.0e7) == OK
        assert raw.set("rudder_angle", 0.05) == OK
        assert raw.setup() == OK
        assert raw.call("fmi2EnterInitializationMode") == OK
        assert raw.set("draught", 10.0) == OK
        assert raw.set("rudder_angle", 0.1) == OK
        assert raw.call("fmi2ExitInitializationMode") == OK
        assert raw.set("rudder_angle", 0.2) == OK
        assert raw.step(0.0) == OK
        assert (raw.get("mass"), raw.get("draught"), raw.get("rudder_angle")) == (
            6.0e7,
            10.0,
            0.2,
        )
        assert raw.errors() == []
    finally:
        raw.close()


# --- life-cycle calls out of order ---------------------------------------------------------
def _enter(raw: Raw) -> None:
    assert raw.setup() == OK
    assert raw.call("fmi2EnterInitializationMode") == OK


def _initialised(raw: Raw) -> None:
    raw.initialise()


DO_STEP = ("fmi2DoStep", 0.0, H, 1)
CASES = {
    # name: (calls that are permitted, the refused call, words its message must name)
    "doStep before initialisation": (lambda r: None, DO_STEP, "state instantiated"),
    "doStep in initialisation mode": (
        lambda r: (_enter(r), r.get("north")),  # outputs computed: the model exists
        DO_STEP,
        "state initializationMode",
    ),
    "doStep after terminate": (
        lambda r: (_initialised(r), r.call("fmi2Terminate")),
        DO_STEP,
        "state terminated",
    ),
    "enterInitializationMode twice": (
        _enter,
        ("fmi2EnterInitializationMode",),
        "state initializationMode",
    ),
    "exitInitializationMode twice": (
        _initialised,
        ("fmi2ExitInitializationMode",),
        "state stepComplete",
    ),
    "exitInitializationMode without enter": (
        lambda r: r.setup(),
        ("fmi2ExitInitializationMode",),
        "state instantiated",
    ),
    "setupExperiment in initialisation mode": (
        _enter,
        ("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0),
        "state initializationMode",
    ),
    "terminate before initialisation": (
        lambda r: None,
        ("fmi2Terminate",),
        "state instantiated",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_call_outside_the_state_machine_is_refused_and_the_error_state_stops_steps(
    unzipped, case
) -> None:
    before, (function, *args), state = CASES[case]
    raw = Raw(unzipped, "ship_dynamics")
    try:
        before(raw)
        assert raw.errors() == []
        status = raw.call(function, *args)
        # fmi2DoStep: fmi2Discard; the others: fmi2OK (pythonfmu 0.7 has no fmi2Error path)
        assert status == (DISCARD if function == "fmi2DoStep" else OK)
        _refusal(raw, function, state, "refused", "permitted only in", "error state")
        # whatever follows, no step is taken until a restore or a reset
        raw.log.clear()
        raw.call("fmi2EnterInitializationMode")
        raw.call("fmi2ExitInitializationMode")
        assert raw.step(0.0) == DISCARD
        assert any("error state since" in m for m in raw.errors())
    finally:
        raw.close()


# --- the ways back: reset and restore --------------------------------------------------------
def test_reset_returns_a_refused_instance_to_instantiated(unzipped) -> None:
    raw = Raw(unzipped, "ship_dynamics")
    try:
        raw.initialise()
        assert raw.step(0.0) == OK
        raw.set("mass", 1.0e8)
        assert raw.step(H) == DISCARD
        raw.log.clear()
        assert raw.call("fmi2Reset") == OK
        # instantiated again: a fixed parameter may be set, and it is used
        assert raw.set("mass", 6.0e7) == OK
        raw.initialise()
        assert raw.get("mass") == 6.0e7
        assert raw.step(0.0) == OK
        assert raw.errors() == []
    finally:
        raw.close()


def test_restoring_a_state_restores_fixed_parameters_and_the_state_it_was_taken_in(
    unzipped,
) -> None:
    """fmi2SetFMUstate writes fixed parameters (legal: it is the FMU's own state), into
    another instance too, and brings back the FMI state: after fmi2Terminate a restored
    stepComplete state steps again."""
    a, b = Raw(unzipped, "ship_dynamics", "a"), Raw(unzipped, "ship_dynamics", "b")
    try:
        assert a.set("mass", 6.0e7) == OK
        a.initialise()
        b.initialise()
        for n in range(3):
            assert a.step(n * H) == OK
        state = a.get_state()
        size = ctypes.c_size_t()
        assert a.call("fmi2SerializedFMUstateSize", state, ctypes.byref(size)) == OK
        data = (ctypes.c_char * size.value)()
        assert a.call("fmi2SerializeFMUstate", state, data, size) == OK

        copy = fmi2FMUstate()
        assert b.call("fmi2DeSerializeFMUstate", data, size, ctypes.byref(copy)) == OK
        assert b.call("fmi2SetFMUstate", copy) == OK
        assert b.get("mass") == 6.0e7
        assert a.step(3 * H) == OK
        assert b.step(3 * H) == OK
        assert b.outputs() == a.outputs()

        assert a.call("fmi2Terminate") == OK
        assert a.call("fmi2SetFMUstate", state) == OK
        assert a.step(3 * H) == OK
        assert a.outputs() == b.outputs()
        assert a.errors() == [] and b.errors() == []
        a.call("fmi2FreeFMUstate", ctypes.byref(state))
        b.call("fmi2FreeFMUstate", ctypes.byref(copy))
    finally:
        a.close()
        b.close()


# --- the rule itself, and an Integer variable (no groundsim FMU has one) ------------------
INST, INIT, STEP = INSTANTIATED, INITIALIZATION_MODE, STEP_COMPLETE


@pytest.mark.parametrize(
    ("causality", "variability", "initial", "states"),
    [
        ("parameter", "fixed", "exact", (INST, INIT)),
        ("parameter", "tunable", "exact", (INST, INIT, STEP)),
        ("calculatedParameter", "fixed", "calculated", ()),
        ("calculatedParameter", "tunable", "approx", (INST,)),
        ("input", "continuous", None, (INST, INIT, STEP)),
        ("input", "discrete", None, (INST, INIT, STEP)),
        ("output", "continuous", "calculated", ()),
        ("output", "discrete", "exact", (INST, INIT)),
        ("local", "continuous", "approx", (INST,)),
        ("output", "constant", "exact", ()),
    ],
)
def test_settable_states_follow_the_fmi2_table(causality, variability, initial, states) -> None:
    assert settable_states(causality, variability, initial) == states


class _Counter(GroundsimSlave):
    MODEL_NAME = "Counter"
    MODEL_DESCRIPTION = "test-only counter"
    VARIABLES = (
        parameter("start_count", 2, "1", "count at t = 0", type="Integer"),
        real_input("rate", "1/s", "counting rate"),
        real_output("count", "1", "count"),
    )

    def create_model(self, parameters):
        return {"count": float(parameters["start_count"])}

    def update_outputs(self):
        self.values[2] = self.model["count"]

    def advance(self, time, step_size):
        self.model["count"] += self.values[1] * step_size
        self.update_outputs()


def test_an_integer_fixed_parameter_is_refused_once_initialised() -> None:
    slave = _Counter(instance_name="counter")
    assert slave.set_integer([0], [5]) is True
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    assert slave.get_integer([0]) == [5]
    assert slave.log_queue == []
    assert slave.set_integer([0], [7]) is False
    assert slave.get_integer([0]) == [5]
    (message,) = [m.msg for m in slave.log_queue]
    assert "fmi2SetInteger" in message and "'start_count' = 7" in message
    assert "state stepComplete" in message
    assert slave.do_step(0.0, 1.0) is False
