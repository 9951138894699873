"""FMI adapter shared by the structural FMUs (same ports, different physics).

A structural model offers ``force(penetration, point, velocity)`` (no state change),
``update(penetration, point, velocity, dt)`` (commit a step) and ``outputs()`` (the
``STRUCTURE_OUTPUTS`` by name, in that order). The adapter gives it direct feedthrough:
setting new inputs updates the contact-force outputs at once, as the modelDescription declares,
while the committed state changes only in ``do_step``.
"""

from __future__ import annotations

import math
from typing import Any

from ..ports import STRUCTURE_INPUTS, STRUCTURE_OUTPUTS
from .fmu_base import GroundsimSlave, tuple_getter


class StructureSlave(GroundsimSlave):
    """Base of BottomStructure and TabulatedStructure: subclasses set the class attributes
    of ``GroundsimSlave`` and ``create_model``."""

    DIRECT_FEEDTHROUGH = True

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._in = self.refs(*(v.name for v in STRUCTURE_INPUTS))
        self._out = self.refs(*(v.name for v in STRUCTURE_OUTPUTS))
        self._inputs_of = tuple_getter(self._in)
        self._force_refs = self._out[:3]

    def _inputs(self) -> tuple[float, tuple[float, float, float], tuple[float, float, float]]:
        v, i = self.values, self._in
        return v[i[0]], (v[i[1]], v[i[2]], v[i[3]]), (v[i[4]], v[i[5]], v[i[6]])

    def update_outputs(self) -> None:
        values = self.values
        for ref, value in zip(self._out, self.model.outputs().values()):
            values[ref] = value

    def set_real(self, vrs: list[int], values: list[float]) -> bool:
        # direct feedthrough: the force follows new inputs at once (committed state unchanged);
        # a refused call (GroundsimSlave's state machine) changed no input, so nothing follows
        if not super().set_real(vrs, values):
            return False
        if self.model is not None and self._failure is None:
            v = self.values
            if not math.isfinite(sum(self._inputs_of(v))):
                return True  # non-finite inputs: do_step rejects them with a message
            force = self.model.force(*self._inputs())
            if hasattr(force, "tolist"):  # an array: its items as Python floats in one call
                force = force.tolist()
            for ref, f in zip(self._force_refs, force):
                v[ref] = float(f)
        return True

    def advance(self, time: float, step_size: float) -> None:
        self.model.update(*self._inputs(), step_size)
        self.update_outputs()
