"""Seabed FMU: thin adapter of ``SeabedModel`` (``model.py``) (FMI 2.0 CS).

The master sets the pose/velocity inputs for the END of the step before calling
do_step(t, h) (Gauss-Seidel order ship -> seabed -> structure), so do_step commits that pose
(soil history, soil work) and writes the outputs at it. Outputs depend algebraically on the
inputs (direct feedthrough).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..common.fmi.fmu_base import GroundsimSlave, tuple_getter
from .model import DAMPING_NAMES, SeabedModel, SeabedOutputs
from .model_card import CARD
from .parameters import INPUT_NAMES, VARIABLES


class Seabed(GroundsimSlave):
    MODEL_NAME = CARD.model_name
    MODEL_DESCRIPTION = (
        "groundsim Seabed: where the ground is relative to the hull. Rock: rounded-tip cone, "
        "paraboloid, truncated cone, ridge or mesh; vertical-ray contact search from the tip on "
        "a hull panel mesh with cartesian sub-blocks (Taimuri et al. 2022), optionally the "
        "whole rock surface against the hull's underside, giving penetration, clearance, "
        "contact point and contact-point velocity. "
        "Soft: Pedersen (1994) soil reaction (pore pressure, drained rupture, friction) "
        "integrated over the buried hull panels on a bilinear slope, as force and moment."
    )
    DIRECT_FEEDTHROUGH = True
    DEFAULT_EXPERIMENT = (0.0, 40.0, 0.05)
    VARIABLES = VARIABLES

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._inputs = self.refs(*INPUT_NAMES)
        self._inputs_of = tuple_getter(self._inputs)
        (
            self._penetration,
            self._clearance,
            self._in_contact,
            self._soil_work,
        ) = self.refs("penetration", "clearance", "in_contact", "soil_work")
        self._point = self.refs("contact_point_x", "contact_point_y", "contact_point_z")
        self._velocity = self.refs("contact_velocity_x", "contact_velocity_y", "contact_velocity_z")
        self._force = self.refs("soil_force_x", "soil_force_y", "soil_force_z")
        self._moment = self.refs("soil_moment_x", "soil_moment_y", "soil_moment_z")
        self._damping = self.refs(*DAMPING_NAMES)
        self._written_damping: Any = None

    def create_model(self, parameters: dict[str, Any]) -> SeabedModel:
        return SeabedModel(parameters)

    def _pose(self) -> tuple[np.ndarray, np.ndarray]:
        x = self._inputs_of(self.values)
        return np.array(x[:6], dtype=float), np.array(x[6:], dtype=float)

    def _write(self, out: SeabedOutputs) -> None:
        values = self.values
        values[self._penetration] = out.penetration
        values[self._clearance] = out.clearance
        values[self._in_contact] = out.in_contact
        values[self._soil_work] = self.model.soil_work
        for refs, vector in (
            (self._point, out.contact_point),
            (self._velocity, out.contact_velocity),
            (self._force, out.soil_force),
            (self._moment, out.soil_moment),
        ):
            x, y, z = vector.tolist()
            values[refs[0]] = x
            values[refs[1]] = y
            values[refs[2]] = z
        damping = self.model.damping
        if damping is not self._written_damping:  # a new matrix (zero stays zero: no writes)
            for ref, c in zip(self._damping, damping.ravel().tolist()):
                values[ref] = c
            self._written_damping = damping

    def update_outputs(self) -> None:
        # at the end of initialisation the initial pose starts the history; at any later call
        # (e.g. after a state restore) the outputs are only re-evaluated
        eta, nu = self._pose()
        model = self.model
        self._write(model.evaluate(eta, nu) if model.started else model.start(eta, nu))

    def advance(self, time: float, step_size: float) -> None:
        eta, nu = self._pose()
        self._write(self.model.commit(eta, nu, step_size))
