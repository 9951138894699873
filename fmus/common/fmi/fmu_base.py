"""The FMI glue shared by every groundsim FMU: a thin base class on pythonfmu's ``Fmi2Slave``.

A model FMU subclasses ``GroundsimSlave``, lists its ``VARIABLES`` (see ``fmus.common.variables``)
and implements three hooks:

- ``create_model(parameters)``: build the FMI-free physics object from checked parameters;
- ``update_outputs()``: write the outputs from the model's current state (after initialisation
  and after an FMU state is restored);
- ``advance(time, step_size)``: read the inputs, advance the physics, write the outputs.

What the base class guarantees, so every FMU gets it the same way (docs/fmu_base.md section 3):

- a complete modelDescription: UnitDefinitions for every unit in use, a unit and description on
  every variable, explicit causality/variability/initial, min/max of parameters, complete
  Outputs and InitialUnknowns (with the direct feedthrough the model declares), a
  DefaultExperiment, canGetAndSetFMUstate / canSerializeFMUstate, and a GUID derived from the
  interface (``interface_guid``: same model name and variables, same GUID);
- parameter validation at initialisation: a bad value logs an error naming the parameter, its
  value and the allowed range, and initialisation fails (pythonfmu maps the raised exception to
  a non-OK status; with pythonfmu 0.7 that is fmi2Fatal, see docs/fmu_base.md);
- no NaN or inf ever leaves ``do_step``: a non-finite input is rejected before the model sees
  it; a non-finite output (or an exception in the model) restores the outputs of the start of
  the step and refuses further steps until an FMU state is restored. Each logs an error and
  returns fmi2Discard (pythonfmu's only non-fatal failure status of fmi2DoStep);
- a complete FMU state: every variable value plus the model's own hidden state
  (``model.get_state()``), JSON-serialisable, restored exactly;
- variable access through one flat list indexed by value reference, which keeps the per-call
  cost of getReal/setReal at a list comprehension (the hot path of every master);
- the FMI 2.0 co-simulation state machine: a setter on a variable that is not settable in the
  current state (a fixed parameter after initialisation, an output, ...) or a call the state
  does not permit (fmi2DoStep before fmi2ExitInitializationMode or after fmi2Terminate,
  fmi2EnterInitializationMode twice, ...) is refused: nothing is applied, an error naming the
  call, the variable and the state is logged, and the instance enters the error state, in
  which fmi2DoStep returns fmi2Discard until an FMU state is restored or the instance is
  reset. pythonfmu 0.7 cannot return fmi2Error from Python (every exception becomes fmi2Fatal
  and destroys the Python slave), so the refused call itself returns fmi2OK, or fmi2Discard
  for fmi2DoStep (docs/fmu_base.md section 5).
"""

from __future__ import annotations

import datetime
import json
import math
import operator
import re
import uuid
from collections.abc import Callable
from typing import Any, ClassVar
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from ..units import unit_definition
from ..variables import ParameterError, Variable, check_parameters

#: modelDescription path -> (variable names, GUID) (instances of one FMU parse it once)
_MD_NAMES: dict[str, tuple[list[str], str | None]] = {}
#: the name attribute of each ScalarVariable element, and the entities an attribute may use
_VARIABLE_NAME = re.compile(r"<ScalarVariable\s[^>]*?\bname\s*=\s*[\"']([^\"']*)[\"']")
_XML_QUOTES = {"&quot;": '"', "&apos;": "'"}


def _unescape(text: str) -> str:
    """An attribute value's text with the five predefined XML entities replaced, as
    ``xml.sax.saxutils.unescape(text, _XML_QUOTES)`` does (same replacements, same order,
    ``&amp;`` last); that module imports ``urllib.request`` and with it http, email, ssl and
    socket, 20-45 ms of every FMU's first instantiation in a process."""
    text = text.replace("&lt;", "<").replace("&gt;", ">")
    for entity, character in _XML_QUOTES.items():
        text = text.replace(entity, character)
    return text.replace("&amp;", "&")


#: (class, model name, feedthrough) -> (its VARIABLES, their GUID)
_GUIDS: dict[tuple[Any, ...], tuple[tuple[Variable, ...], uuid.UUID]] = {}
#: the guid attribute of the root element fmiModelDescription (the first element of the file)
_GUID_ATTRIBUTE = re.compile(r"<fmiModelDescription\b[^>]*?\sguid\s*=\s*[\"']([^\"']*)[\"']")

#: namespace of the GUIDs of groundsim FMUs (``interface_guid``); never change it, or every
#: FMU gets a new GUID
GUID_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "urn:groundsim:fmi2:model-interface")

_PY_VARIABLE = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}


def tuple_getter(refs: tuple[int, ...]) -> Callable[[list[Any]], tuple[Any, ...]]:
    """``values -> tuple(values[i] for i in refs)`` as one C call (``operator.itemgetter``,
    which returns a bare item for one index: that case is wrapped). The adapters and the step
    read their inputs and outputs through these (a list comprehension per call cost 2-4 us
    on the 92 inputs of ShipDynamics)."""
    if len(refs) == 1:
        (only,) = refs
        return lambda values: (values[only],)
    if not refs:
        return lambda values: ()
    return operator.itemgetter(*refs)


# States of the FMI 2.0 co-simulation state machine (FMI 2.0.4 section 4.2.4) the base tracks;
# stepComplete stands for slaveInitialized (pythonfmu's fmi2DoStep is synchronous). The error
# state is tracked apart (``GroundsimSlave._error``): it can be entered from any of these.
INSTANTIATED = "instantiated"
INITIALIZATION_MODE = "initializationMode"
STEP_COMPLETE = "stepComplete"
TERMINATED = "terminated"
STATES = (INSTANTIATED, INITIALIZATION_MODE, STEP_COMPLETE, TERMINATED)

_STATE_TEXT = {
    INSTANTIATED: "instantiated (before fmi2EnterInitializationMode)",
    INITIALIZATION_MODE: (
        "initializationMode (between fmi2EnterInitializationMode and fmi2ExitInitializationMode)"
    ),
    STEP_COMPLETE: "stepComplete (initialised: after fmi2ExitInitializationMode)",
    TERMINATED: "terminated (after fmi2Terminate)",
}

#: the states in which each life-cycle call is permitted (FMI 2.0 section 4.2.4); fmi2Terminate
#: is permitted in the error state too, fmi2Reset and the FMU-state calls in every state
PERMITTED_STATES: dict[str, tuple[str, ...]] = {
    "fmi2SetupExperiment": (INSTANTIATED,),
    "fmi2EnterInitializationMode": (INSTANTIATED,),
    "fmi2ExitInitializationMode": (INITIALIZATION_MODE,),
    "fmi2DoStep": (STEP_COMPLETE,),
    "fmi2Terminate": (STEP_COMPLETE,),
}

_KIND = {
    "parameter": "parameter",
    "calculatedParameter": "calculated parameter",
    "input": "input",
    "output": "output",
    "local": "local variable",
    "independent": "independent variable",
}


def initial_of(var: Variable) -> str | None:
    """The ``initial`` attribute ``to_xml`` writes for ``var`` (None: not written, as for
    inputs, where FMI 2.0 does not allow it)."""
    if var.causality == "parameter":
        return "exact"
    if var.causality == "input":
        return None
    return "calculated"


def settable_states(causality: str, variability: str, initial: str | None) -> tuple[str, ...]:
    """The states in which fmi2Set{Real,Integer,Boolean,String} may set a variable (FMI 2.0
    section 4.2.4, footnotes of the fmi2SetXXX row): instantiated for ``initial`` exact or
    approx (and inputs, whose start a master sets before initialisation), initializationMode
    for ``initial`` exact and inputs, stepComplete for inputs and tunable parameters only;
    never a constant, nor in terminated or the error state."""
    if variability == "constant":
        return ()
    states = []
    if initial in ("exact", "approx") or causality == "input":
        states.append(INSTANTIATED)
    if initial == "exact" or causality == "input":
        states.append(INITIALIZATION_MODE)
    if causality == "input" or (causality == "parameter" and variability == "tunable"):
        states.append(STEP_COMPLETE)
    return tuple(states)


def _states_text(states: list[str] | tuple[str, ...]) -> str:
    if len(states) == 1:
        return f"state {states[0]}"
    return "states " + ", ".join(states[:-1]) + " and " + states[-1]


def format_real(x: float) -> str:
    """xs:double lexical form (NaN and INF as the XML schema spells them): the shortest text
    that reads back as the same double (``repr``; 16 significant digits are not always
    enough: pi/2 would read back as a larger number)."""
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "INF" if x > 0 else "-INF"
    return repr(float(x))


def _format_start(var: Variable) -> str:
    if var.type == "Real":
        return format_real(float(var.start))
    if var.type == "Boolean":
        return "true" if var.start else "false"
    return str(var.start)


def _format_bound(x: float | None) -> str | None:
    return None if x is None else format_real(float(x))


def interface_text(
    model_name: str, variables: tuple[Variable, ...], direct_feedthrough: bool = False
) -> str:
    """Canonical JSON of a model's interface: what a host binds to by value reference.

    The model name and, per variable in value-reference order, its name, causality,
    variability, type, unit, start (as written in the modelDescription), bounds (min, max and
    whether each is exclusive), choices and the NaN-means-derived flag, plus whether outputs
    depend directly on inputs (the ModelStructure). Descriptions and the DefaultExperiment are
    documentation, not interface, and are left out.
    """
    specs = [
        {
            "name": v.name,
            "causality": v.causality,
            "variability": v.variability,
            "type": v.type,
            "unit": v.unit if v.type == "Real" else "",
            "start": _format_start(v),
            "min": _format_bound(v.minimum),
            "max": _format_bound(v.maximum),
            "min_exclusive": v.min_exclusive,
            "max_exclusive": v.max_exclusive,
            "choices": list(v.choices),
            "auto": v.auto,
        }
        for v in variables
    ]
    document = {
        "fmiVersion": "2.0",
        "modelName": model_name,
        "directFeedthrough": bool(direct_feedthrough),
        "variables": specs,
    }
    return json.dumps(document, sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def interface_guid(
    model_name: str, variables: tuple[Variable, ...], direct_feedthrough: bool = False
) -> uuid.UUID:
    """The FMU's GUID: a name-based UUID (RFC 4122 version 5) of ``interface_text``.

    Two builds of the same interface get the same GUID on any machine; a changed model name,
    variable (name, causality, type, unit, start, bounds, order) or feedthrough gets another.
    """
    return uuid.uuid5(GUID_NAMESPACE, interface_text(model_name, variables, direct_feedthrough))


class GroundsimSlave(Fmi2Slave):
    """Base class of all groundsim FMUs; see the module docstring for the contract."""

    #: the FMU's modelName and modelIdentifier
    MODEL_NAME: ClassVar[str] = ""
    #: one paragraph for the modelDescription
    MODEL_DESCRIPTION: ClassVar[str] = ""
    #: every variable, parameters first by convention; order fixes the value references
    VARIABLES: ClassVar[tuple[Variable, ...]] = ()
    #: whether outputs depend directly (algebraically) on inputs within a step
    DIRECT_FEEDTHROUGH: ClassVar[bool] = False
    #: start, stop, step of the DefaultExperiment
    DEFAULT_EXPERIMENT: ClassVar[tuple[float, float, float]] = (0.0, 10.0, 0.05)
    #: ignored, kept only so that older adapters that still set it load: the GUID is derived
    #: from the interface (``interface_guid``), never taken from a class attribute
    GUID: ClassVar[str] = ""

    author = "groundsim developers"
    license = "MIT"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.modelName = self.MODEL_NAME
        self.description = self.MODEL_DESCRIPTION
        self.guid = type(self).model_guid()
        start, stop, step = self.DEFAULT_EXPERIMENT
        self.default_experiment = DefaultExperiment(
            start_time=start, stop_time=stop, step_size=step
        )
        variables = self.VARIABLES
        self.values: list[Any] = [v.start for v in variables]
        self.value_reference = {v.name: i for i, v in enumerate(variables)}
        self._types = tuple(v.type for v in variables)
        self._parameter_refs = tuple(
            i for i, v in enumerate(variables) if v.causality == "parameter"
        )
        self._real_input_refs = tuple(
            i for i, v in enumerate(variables) if v.causality == "input" and v.type == "Real"
        )
        self._real_output_refs = tuple(
            i for i, v in enumerate(variables) if v.causality == "output" and v.type == "Real"
        )
        self._real_inputs_of = tuple_getter(self._real_input_refs)
        self._real_outputs_of = tuple_getter(self._real_output_refs)
        #: value references by type (the getters' type check: one set operation per call)
        self._refs_of_type = {
            t: frozenset(i for i, v in enumerate(variables) if v.type == t) for t in _PY_VARIABLE
        }
        self.model: Any = None
        self.parameters: dict[str, Any] = {}
        self._parameter_key: tuple[Any, ...] | None = None
        self._failure: str | None = None
        # what each state lets fmi2SetXXX set: state -> type -> value references
        self._settable_in = {
            state: {
                t: frozenset(
                    i
                    for i, v in enumerate(variables)
                    if v.type == t
                    and state in settable_states(v.causality, v.variability, initial_of(v))
                )
                for t in _PY_VARIABLE
            }
            for state in STATES
        }
        self._nothing_settable = {t: frozenset() for t in _PY_VARIABLE}
        #: the FMI 2.0 state; pythonfmu's fmi2Reset builds a new slave, so reset is instantiated
        self._state = INSTANTIATED
        self._initializing = False  # state == initializationMode, kept for the getters' speed
        self._settable = self._settable_in[INSTANTIATED]
        #: why the instance is in the error state (None: it is not)
        self._error: str | None = None
        self._check_model_description()
        for i, v in enumerate(variables):
            self.register_variable(
                _PY_VARIABLE[v.type](
                    v.name,
                    causality=getattr(Fmi2Causality, v.causality),
                    variability=getattr(Fmi2Variability, v.variability),
                    description=v.description,
                    getter=lambda i=i: self.values[i],
                    setter=lambda x, i=i: self.values.__setitem__(i, x),
                )
            )

    @classmethod
    def model_guid(cls) -> uuid.UUID:
        """This model's GUID, derived from ``MODEL_NAME``, ``VARIABLES`` and
        ``DIRECT_FEEDTHROUGH`` (``interface_guid``; the ``GUID`` attribute is ignored)."""
        # the interface text is a JSON of every variable: made once per class and interface
        key = (cls, cls.MODEL_NAME, cls.DIRECT_FEEDTHROUGH)
        cached = _GUIDS.get(key)
        if cached is None or cached[0] is not cls.VARIABLES:
            cached = _GUIDS[key] = (
                cls.VARIABLES,
                interface_guid(cls.MODEL_NAME, cls.VARIABLES, cls.DIRECT_FEEDTHROUGH),
            )
        return cached[1]

    def _check_model_description(self) -> None:
        """Refuse to run when the loaded adapter does not match this FMU's modelDescription.

        pythonfmu FMUs share one interpreter: in a process that has already imported another
        copy of groundsim's ``fmus`` package (another version of the FMU, or the source tree),
        the slave may run that copy's code, and value references would silently mean other
        variables. The names in value-reference order must equal the FMU's own, and so must
        the GUID (derived from the interface: a changed unit, start or bound changes it).
        """
        if not self.resources:
            return
        from pathlib import Path

        md = Path(self.resources).parent / "modelDescription.xml"
        known = _MD_NAMES.get(str(md))
        if known is None:
            if not md.is_file():
                return  # being built: there is no modelDescription yet
            # the names in document order and the root's guid, read by pattern: parsing the
            # whole file cost 7 ms per instance (a tampered file can keep a stale GUID, so the
            # names are compared as well)
            text = md.read_text(encoding="utf-8", errors="replace")
            found = _GUID_ATTRIBUTE.search(text)
            known = (
                [_unescape(n) for n in _VARIABLE_NAME.findall(text)],
                None if found is None else found.group(1),
            )
            _MD_NAMES[str(md)] = known
        names, guid = known
        mismatch = None
        if names != [v.name for v in self.VARIABLES]:
            mismatch = "its variables differ"
        elif guid is not None and guid.strip("{}").lower() != str(self.guid):
            mismatch = f"its GUID {guid} is not the loaded interface's {self.guid}"
        if mismatch:
            raise RuntimeError(
                f"{self.MODEL_NAME}: this FMU's modelDescription ({md}) does not match the "
                f"adapter code loaded from {Path(__file__).parents[2]} ({mismatch}): another "
                "version of groundsim's fmus package is already imported in this process. "
                "Use FMUs built from the same sources, or run this FMU in its own process."
            )

    # --- hooks for the model adapters ------------------------------------------------------
    def create_model(self, parameters: dict[str, Any]) -> Any:
        raise NotImplementedError

    def update_outputs(self) -> None:
        raise NotImplementedError

    def advance(self, time: float, step_size: float) -> None:
        raise NotImplementedError

    # --- FMI 2.0 state machine -------------------------------------------------------------
    def _enter(self, state: str) -> None:
        self._state = state
        self._initializing = state == INITIALIZATION_MODE
        self._settable = self._nothing_settable if self._error else self._settable_in[state]

    def _refuse(self, call: str, subject: str, reason: str, effect: str) -> None:
        """Log that ``call`` (on ``subject``) was refused and why, and enter the error state
        (its first cause is kept).

        pythonfmu 0.7 turns any exception into fmi2Fatal and releases the Python slave, so a
        refusal cannot return fmi2Error; instead nothing is applied and the error state makes
        every fmi2DoStep return fmi2Discard until a master restores an FMU state or resets the
        instance (what FMI 2.0 lets a master do after fmi2Error)."""
        if self._error is not None:
            text = (
                f"{call}{subject} refused: the instance is in the error state since {self._error}"
            )
            self.log(f"{self.MODEL_NAME}: {text}; {effect}", Fmi2Status.error)
            return
        self._error = f"{call} was refused in state {self._state}"
        self._settable = self._nothing_settable
        self.log(
            f"{self.MODEL_NAME}: {call}{subject} refused in state {_STATE_TEXT[self._state]}: "
            f"{reason}; {effect}; the instance is now in the error state: fmi2DoStep returns "
            "fmi2Discard until an FMU state is restored (fmi2SetFMUstate) or the instance is "
            "reset (fmi2Reset)",
            Fmi2Status.error,
        )

    def _permitted(self, call: str, at: str = "") -> bool:
        """Whether ``call`` is permitted now; if not, log why and enter the error state."""
        allowed = PERMITTED_STATES[call]
        if self._error is not None and call == "fmi2Terminate":
            return True
        if self._error is None and self._state in allowed:
            return True
        self._refuse(
            call,
            at,
            f"it is permitted only in {_states_text([_STATE_TEXT[a] for a in allowed])}",
            "the step is not taken" if call == "fmi2DoStep" else "the call is ignored",
        )
        return False

    def _refuse_set(self, call: str, expected: str, vrs: list[int], values: list[Any]) -> bool:
        """Refuse a setter call of which some variable is not settable in this state."""
        self._check_type(vrs, expected)  # a wrong type stays the TypeError it always was
        settable = self._settable_in[self._state]
        given, reasons = [], []
        for vr, x in zip(vrs, values):
            if self._error is None and vr in settable:
                continue
            v = self.VARIABLES[vr]
            states = settable_states(v.causality, v.variability, initial_of(v))
            where = (
                f"settable only in {_states_text(states)}"
                if states
                else "never settable: the FMU calculates it"
            )
            given.append(f"'{v.name}' = {x!r}")
            reasons.append(
                f"'{v.name}' is a {v.variability} {_KIND.get(v.causality, v.causality)}, {where}"
            )
        more = f" and {len(given) - 5} more" if len(given) > 5 else ""
        self._refuse(
            call,
            f" of {', '.join(given[:5])}{more}",
            "; ".join(reasons[:5]) + more,
            f"none of the {len(vrs)} value(s) of this call is applied",
        )
        return False

    # --- FMI life cycle --------------------------------------------------------------------
    def setup_experiment(
        self, start_time: float, stop_time: float | None, tolerance: float | None
    ) -> None:
        self._permitted("fmi2SetupExperiment")

    def enter_initialization_mode(self) -> None:
        if self._permitted("fmi2EnterInitializationMode"):
            self._enter(INITIALIZATION_MODE)

    def _initial_outputs(self) -> None:
        """Outputs during initialisation mode, from the parameters and inputs set so far.

        Hosts such as libcosim exchange values in initialisation mode; the outputs must then be
        the initial ones, not the start values. The model's history is left untouched (its
        state is restored), and a parameter error is reported at exitInitializationMode.
        """
        try:
            key = tuple(self.values[i] for i in self._parameter_refs)
            if self.model is None or key != self._parameter_key:
                self._build_model()
            saved_state = self.model.get_state()
            self.update_outputs()
            self.model.set_state(saved_state)
        except Exception:  # noqa: BLE001 - reported with its message at exit
            pass

    def exit_initialization_mode(self) -> None:
        if not self._permitted("fmi2ExitInitializationMode"):
            return
        try:
            key = tuple(self.values[i] for i in self._parameter_refs)
            if self.model is None or key != self._parameter_key:
                self._build_model()
        except ParameterError as error:
            self.log(f"{self.MODEL_NAME}: {error}", Fmi2Status.error)
            raise
        except Exception as error:  # a model that refuses its parameters for another reason
            self.log(f"{self.MODEL_NAME}: initialisation failed: {error}", Fmi2Status.error)
            raise
        try:
            self.update_outputs()
        except Exception as error:  # an impossible start (e.g. the rock inside the hull)
            self.log(f"{self.MODEL_NAME}: initialisation failed: {error}", Fmi2Status.error)
            raise
        self._enter(STEP_COMPLETE)

    def terminate(self) -> None:
        if self._permitted("fmi2Terminate"):
            self._enter(TERMINATED)

    def _build_model(self) -> None:
        values = self.values
        variables = self.VARIABLES
        raw = {variables[i].name: values[i] for i in self._parameter_refs}
        self.parameters = check_parameters(variables, raw)
        self.model = self.create_model(self.parameters)
        self._parameter_key = tuple(values[i] for i in self._parameter_refs)

    def do_step(self, current_time: float, step_size: float) -> bool:
        values = self.values
        if self._state != STEP_COMPLETE or self._error is not None:
            return self._permitted("fmi2DoStep", f" at t = {current_time:g} s")
        if not (step_size > 0.0 and math.isfinite(step_size)):
            self.log(
                f"{self.MODEL_NAME}: communication step size {step_size!r} s is invalid: "
                "allowed (0, inf) s",
                Fmi2Status.error,
            )
            return False
        refs = self._real_input_refs
        if not math.isfinite(sum(self._real_inputs_of(values))):
            bad = [self.VARIABLES[i].name for i in refs if not math.isfinite(values[i])]
            self.log(
                f"{self.MODEL_NAME}: non-finite input(s) rejected at t = {current_time:g} s: "
                + ", ".join(f"{n} = {values[self.value_reference[n]]!r}" for n in bad),
                Fmi2Status.error,
            )
            return False
        if self._failure is not None:
            self.log(f"{self.MODEL_NAME}: {self._failure}", Fmi2Status.error)
            return False
        saved_values = list(values)
        try:
            self.advance(current_time, step_size)
        except Exception as error:
            values[:] = saved_values
            return self._fail(f"step at t = {current_time:g} s failed: {error}")
        out = self._real_output_refs
        if not math.isfinite(sum(self._real_outputs_of(values))):
            bad = [self.VARIABLES[i].name for i in out if not math.isfinite(values[i])]
            values[:] = saved_values
            return self._fail(
                f"step at t = {current_time:g} s produced non-finite output(s) {', '.join(bad)}"
            )
        return True

    def _fail(self, message: str) -> bool:
        # The outputs keep their last valid values; the model itself may be inconsistent, so
        # further steps are refused until an FMU state is restored or the instance is reset.
        self._failure = (
            f"{message}; outputs keep their values from the start of the step and further "
            "steps are refused until an earlier FMU state is restored"
        )
        self.log(f"{self.MODEL_NAME}: {self._failure}", Fmi2Status.error)
        return False

    # --- fast variable access (one list indexed by value reference) -------------------------
    def _check_type(self, vrs: list[int], expected: str) -> None:
        if self._refs_of_type[expected].issuperset(vrs):
            return
        types = self._types
        for vr in vrs:
            if types[vr] != expected:
                raise TypeError(f"variable with valueReference={vr} is not of type {expected}")

    # Getters are not checked against the state: refusing one would need an exception, which
    # pythonfmu turns into fmi2Fatal, and reading changes nothing. A setter returns whether its
    # values were applied (pythonfmu ignores the return value; StructureSlave uses it).
    def get_real(self, vrs: list[int]) -> list[float]:
        self._check_type(vrs, "Real")
        if self._initializing:
            self._initial_outputs()
        values = self.values
        return [values[vr] for vr in vrs]

    def set_real(self, vrs: list[int], values: list[float]) -> bool:
        # one set operation checks type, value reference and state at once (the hot path)
        if not self._settable["Real"].issuperset(vrs):
            return self._refuse_set("fmi2SetReal", "Real", vrs, values)
        store = self.values
        for vr, x in zip(vrs, values):
            store[vr] = x
        return True

    def get_boolean(self, vrs: list[int]) -> list[bool]:
        self._check_type(vrs, "Boolean")
        if self._initializing:
            self._initial_outputs()
        values = self.values
        return [bool(values[vr]) for vr in vrs]

    def set_boolean(self, vrs: list[int], values: list[bool]) -> bool:
        if not self._settable["Boolean"].issuperset(vrs):
            return self._refuse_set("fmi2SetBoolean", "Boolean", vrs, values)
        for vr, x in zip(vrs, values):
            self.values[vr] = bool(x)
        return True

    def get_integer(self, vrs: list[int]) -> list[int]:
        self._check_type(vrs, "Integer")
        return [int(self.values[vr]) for vr in vrs]

    def set_integer(self, vrs: list[int], values: list[int]) -> bool:
        if not self._settable["Integer"].issuperset(vrs):
            return self._refuse_set("fmi2SetInteger", "Integer", vrs, values)
        for vr, x in zip(vrs, values):
            self.values[vr] = int(x)
        return True

    def get_string(self, vrs: list[int]) -> list[str]:
        self._check_type(vrs, "String")
        return [str(self.values[vr]) for vr in vrs]

    def set_string(self, vrs: list[int], values: list[str]) -> bool:
        if not self._settable["String"].issuperset(vrs):
            return self._refuse_set("fmi2SetString", "String", vrs, values)
        for vr, x in zip(vrs, values):
            self.values[vr] = str(x)
        return True

    # --- named access for adapters ---------------------------------------------------------
    def refs(self, *names: str) -> tuple[int, ...]:
        """Value references of ``names`` (adapters resolve these once, in ``__init__``)."""
        return tuple(self.value_reference[n] for n in names)

    # --- FMU state -------------------------------------------------------------------------
    def _get_fmu_state(self) -> dict[str, Any]:
        return {
            "values": list(self.values),
            "model": None if self.model is None else self.model.get_state(),
            "state": self._state,
        }

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        # Restoring writes every value, fixed parameters included (legal in every state: it
        # is the FMU's own state coming back); refused values were never stored, so no state
        # holds one. The FMI state comes back too, and the error state is left. A state saved
        # before the state machine was tracked has none: it is initialised when it has a model.
        fmi_state = state.get("state") or (
            INSTANTIATED if state["model"] is None else STEP_COMPLETE
        )
        if fmi_state not in STATES:
            raise ValueError(f"FMU state has an unknown FMI state {fmi_state!r}; known: {STATES}")
        self.values[:] = state["values"]
        self._failure = None
        self._error = None
        self._enter(STATES[STATES.index(fmi_state)])
        if state["model"] is None:
            self.model = None
            return
        key = tuple(self.values[i] for i in self._parameter_refs)
        if self.model is None or key != self._parameter_key:
            self._build_model()
        self.model.set_state(state["model"])

    # --- modelDescription ------------------------------------------------------------------
    def to_xml(self, model_options: dict[str, str] | None = None) -> Element:
        root = super().to_xml(model_options or {})
        root.set("variableNamingConvention", "flat")
        root.set("numberOfEventIndicators", "0")
        root.set(
            "generationDateAndTime",
            datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        )
        cosim = root.find("CoSimulation")
        cosim.set("canHandleVariableCommunicationStepSize", "true")
        cosim.set("canGetAndSetFMUstate", "true")
        cosim.set("canSerializeFMUstate", "true")
        cosim.set("canBeInstantiatedOnlyOncePerProcess", "false")
        cosim.set("canInterpolateInputs", "false")
        # true, as pythonfmu sets it: the FMU runs only with a Python installation (numpy,
        # scipy) in the host, which is an execution tool in the sense of FMI 2.0 section 4.3.1
        cosim.set("needsExecutionTool", "true")
        for tag in ("ModelVariables", "ModelStructure"):
            node = root.find(tag)
            if node is not None:
                root.remove(node)
        # UnitDefinitions must come right after CoSimulation (FMI 2.0 schema order)
        units = sorted({v.unit for v in self.VARIABLES if v.type == "Real"})
        unit_node = Element("UnitDefinitions")
        for name in units:
            unit = SubElement(unit_node, "Unit", name=name)
            SubElement(unit, "BaseUnit", {k: str(e) for k, e in unit_definition(name).items()})
        root.insert(list(root).index(cosim) + 1, unit_node)

        variables = SubElement(root, "ModelVariables")
        output_indices: list[int] = []
        input_indices: list[int] = []
        for vr, var in enumerate(self.VARIABLES):
            attrib = {
                "name": var.name,
                "valueReference": str(vr),
                "description": var.description,
                "causality": var.causality,
                "variability": var.variability,
            }
            type_attrib: dict[str, str] = {}
            if var.causality == "parameter":
                attrib["initial"] = "exact"
                type_attrib["start"] = _format_start(var)
            elif var.causality == "input":
                type_attrib["start"] = _format_start(var)
                input_indices.append(vr + 1)
            else:
                attrib["initial"] = "calculated"
                output_indices.append(vr + 1)
            if var.type == "Real":
                type_attrib["unit"] = var.unit
                if var.minimum is not None:
                    type_attrib["min"] = format_real(var.minimum)
                if var.maximum is not None:
                    type_attrib["max"] = format_real(var.maximum)
            scalar = SubElement(variables, "ScalarVariable", attrib)
            SubElement(scalar, var.type, type_attrib)

        structure = SubElement(root, "ModelStructure")
        outputs = SubElement(structure, "Outputs")
        dependencies = " ".join(map(str, input_indices)) if self.DIRECT_FEEDTHROUGH else ""
        for index in output_indices:
            attrib = {"index": str(index), "dependencies": dependencies}
            if dependencies:
                attrib["dependenciesKind"] = " ".join(["dependent"] * len(input_indices))
            SubElement(outputs, "Unknown", attrib)
        initial = SubElement(structure, "InitialUnknowns")
        for index in output_indices:
            # initial outputs follow from the parameters (exact, listed first) alone
            params = [str(i + 1) for i in self._parameter_refs]
            attrib = {"index": str(index), "dependencies": " ".join(params)}
            if params:
                attrib["dependenciesKind"] = " ".join(["dependent"] * len(params))
            SubElement(initial, "Unknown", attrib)
        return root
