"""TabulatedStructure FMU: thin pythonfmu adapter around ``TabulatedStructureModel``."""

from __future__ import annotations

import math
from typing import Any

from fmus.common.fmu_base import GroundsimSlave
from fmus.tabulated_structure.tabulated_model import TabulatedStructureModel
from fmus.tabulated_structure.tabulated_parameters import INPUT_NAMES, OUTPUT_NAMES, VARIABLES


class TabulatedStructure(GroundsimSlave):
    MODEL_NAME = "TabulatedStructure"
    MODEL_DESCRIPTION = (
        "Double-bottom resistance from a CSV table of horizontal and vertical force (and "
        "friction share, split angle, damage width) versus penetration, e.g. from an FE raking "
        "analysis; same ports as BottomStructure, so a scenario swaps it in unchanged. An empty "
        "table_file uses the bundled SYNTHETIC example table (generated from the upper-bound "
        "BottomStructure model, not FE data)."
    )
    DIRECT_FEEDTHROUGH = True
    DEFAULT_EXPERIMENT = (0.0, 40.0, 0.05)
    GUID = "c2d94e1b-7f35-4a86-b0e2-59a6d3f18c47"
    VARIABLES = VARIABLES

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._in = self.refs(*INPUT_NAMES)
        self._out = self.refs(*OUTPUT_NAMES)

    def create_model(self, parameters: dict[str, Any]) -> TabulatedStructureModel:
        # an empty table_file resolves to the bundled example next to tabulated_model.py,
        # which the FMU ships under resources/fmus/tabulated_structure/
        return TabulatedStructureModel(parameters)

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
        self.model.update(
            values[i[0]],
            (values[i[1]], values[i[2]], values[i[3]]),
            (values[i[4]], values[i[5]], values[i[6]]),
            step_size,
        )
        self.update_outputs()
