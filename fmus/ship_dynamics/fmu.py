"""ShipDynamics FMU: thin pythonfmu adapter around ``ShipModel`` (``model.py``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from pythonfmu.enums import Fmi2Status

from ..common.fmi.fmu_base import GroundsimSlave, tuple_getter
from .model import ShipModel, ship_model
from .model_card import CARD
from .parameters import CONTACT_SLOT_INPUTS, DAMPING_INPUTS, INPUTS, OUTPUT_NAMES, VARIABLES


class ShipDynamics(GroundsimSlave):
    MODEL_NAME = CARD.model_name
    MODEL_DESCRIPTION = (
        "6-DoF ship external dynamics for grounding: rigid body with constant added mass "
        "(Popov/Soeding/Clarke) or potential-flow radiation (Cummins' equation with a "
        "state-space fluid memory), linear hydrostatic restoring, out-of-plane linear damping, "
        "Clarke manoeuvring derivatives with cross-flow drag, u|u| resistance, constant thrust "
        "and a rudder; contact and external loads as inputs (body frame); fixed-step RK4 with "
        "energy accumulators for the energy balance."
    )
    DIRECT_FEEDTHROUGH = False
    DEFAULT_EXPERIMENT = (0.0, 40.0, 0.05)
    VARIABLES = VARIABLES

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._in = self.refs(*(v.name for v in INPUTS))
        self._inputs_of = tuple_getter(self._in)
        self._out = self.refs(*OUTPUT_NAMES)
        slots = self.refs(*(v.name for v in CONTACT_SLOT_INPUTS))
        #: value references of contact slots 2..: (fx, fy, fz, px, py, pz) per slot
        self._slots = tuple(tuple(slots[j : j + 6]) for j in range(0, len(slots), 6))
        self._damping = self.refs(*(v.name for v in DAMPING_INPUTS))
        self._damping_of = tuple_getter(self._damping)
        #: the force components of contact slots 2..: all zero while no further contact
        self._slot_forces_of = tuple_getter(tuple(r for slot in self._slots for r in slot[:3]))

    def create_model(self, parameters: dict[str, Any]) -> ShipModel:
        model = ship_model(parameters)
        if model.fluid_memory is not None:
            self.log(f"{self.MODEL_NAME}: {model.fluid_memory.report.summary()}", Fmi2Status.ok)
        return model

    def update_outputs(self) -> None:
        values = self.values
        for ref, x in zip(self._out, self.model.output_values()):
            values[ref] = x

    def advance(self, time: float, step_size: float) -> None:
        v = self.values
        x = self._inputs_of(v)  # contact force, point, external force, moment; rudder, thrust
        loads = (x[0:3], x[3:6], x[6:9], x[9:12])
        if any(self._slot_forces_of(v)):  # an unused slot holds its start value 0
            further = [
                ((v[a], v[b], v[c]), (v[d], v[e], v[f]))
                for a, b, c, d, e, f in self._slots
                if v[a] or v[b] or v[c]
            ]
            loads = (*loads, further)
        damping = self._damping_of(v)
        if any(damping):  # a stiff external damper (a soft bed): integrated with the ship
            matrix = np.array(damping, dtype=float).reshape(6, 6)
            self.model.advance(step_size, x[12], x[13], loads, damping=matrix)
        else:
            self.model.advance(step_size, x[12], x[13], loads)
        self.update_outputs()
