"""BottomStructure FMU: thin pythonfmu adapter around ``BottomStructureModel``."""

from __future__ import annotations

import math
from typing import Any

from fmus.bottom_structure.bottom_structure_model import BottomStructureModel
from fmus.bottom_structure.structure_parameters import INPUT_NAMES, OUTPUT_NAMES, VARIABLES
from fmus.common.fmu_base import GroundsimSlave


class BottomStructure(GroundsimSlave):
    MODEL_NAME = "BottomStructure"
    MODEL_DESCRIPTION = (
        "Closed-form upper-bound resistance of a double bottom (outer and inner plating with "
        "smeared longitudinal stiffeners, longitudinal girders, transverse floors) raked by a "
        "rounded-tip conical rock: plate tearing with curling flaps at a split angle chosen to "
        "minimise the resistance at every step, girder and floor concertina crushing, inner "
        "bottom denting and breach, friction from one contact-pressure picture. Keeps the "
        "damage path (extent, crushed floors, breach) and the dissipated energies as state."
    )
    DIRECT_FEEDTHROUGH = True
    DEFAULT_EXPERIMENT = (0.0, 40.0, 0.05)
    GUID = "6a0f3d52-3b8e-4f0c-9d57-2c1b8e4a7f10"
    VARIABLES = VARIABLES

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._in = self.refs(*INPUT_NAMES)
        self._out = self.refs(*OUTPUT_NAMES)

    def create_model(self, parameters: dict[str, Any]) -> BottomStructureModel:
        return BottomStructureModel(parameters)

    def update_outputs(self) -> None:
        values = self.values
        for ref, value in zip(self._out, self.model.outputs().values()):
            values[ref] = value

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        # direct feedthrough: the force follows new inputs at once (committed state unchanged)
        super().set_real(vrs, values)
        if self.model is not None and self._failure is None:
            v = self.values
            i = self._in
            if not math.isfinite(sum([v[k] for k in i])):
                return  # non-finite inputs: do_step rejects them with a message
            force = self.model.force(
                v[i[0]], (v[i[1]], v[i[2]], v[i[3]]), (v[i[4]], v[i[5]], v[i[6]])
            )
            for ref, f in zip(self._out[:3], force):
                v[ref] = float(f)

    def advance(self, time: float, step_size: float) -> None:
        values = self.values
        i = self._in
        penetration = values[i[0]]
        point = (values[i[1]], values[i[2]], values[i[3]])
        velocity = (values[i[4]], values[i[5]], values[i[6]])
        self.model.update(penetration, point, velocity, step_size)
        self.update_outputs()
