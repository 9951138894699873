"""Damage and energy bookkeeping shared by every structural model (FMI-free).

Whatever its mechanics, a structural model reports the same outputs (``STRUCTURE_OUTPUTS`` of
``fmus.common.ports``): the force it returns, the plastic/fracture and friction energies it has
accumulated, the plan-view extent of the damage, the largest penetration, the split angle and
the breach flag. This mixin keeps that record, its FMU state and the outputs in one place, so
BottomStructure and TabulatedStructure cannot drift apart in what "damage length" means.

The damage extent is the bounding box (body x, y) of the footprints recorded so far:
``damage_length = x_max - x_min``, ``damage_width = y_max - y_min`` (docs/theory.md §6.6).
"""

from __future__ import annotations

from typing import Any

from fmus.common.ports import STRUCTURE_OUTPUTS
from fmus.common.variables import parameter

#: the parameter every structural model uses to fade its resistance out near zero sliding
#: speed, so that nothing divides by a speed that goes to zero as the ship stops
VELOCITY_REGULARISATION = parameter(
    "velocity_regularisation",
    0.01,
    "m/s",
    "speed below which the resistance fades smoothly to zero (no division by speed)",
    minimum=0.0,
    min_exclusive=True,
)

_OUTPUT_NAMES = tuple(v.name for v in STRUCTURE_OUTPUTS)


class DamageRecord:
    """Mixin: the reported damage state of a structural model (attributes on the model)."""

    _DAMAGE_FLOATS = (
        "x_min",
        "x_max",
        "y_min",
        "y_max",
        "max_penetration",
        "dissipated_energy",
        "friction_energy",
        "split_angle",
    )

    def reset_damage(self, split_angle: float = 0.0) -> None:
        self.started = False
        self.x_min = self.x_max = self.y_min = self.y_max = 0.0
        self.max_penetration = 0.0
        self.dissipated_energy = 0.0
        self.friction_energy = 0.0
        self.split_angle = split_angle
        self.breached = False
        self.force_vector = [0.0, 0.0, 0.0]

    def add_energy(self, plastic_power: float, friction_power: float, dt: float) -> None:
        """Accumulate the powers [W] of the force just returned over a committed step."""
        self.dissipated_energy += plastic_power * dt
        self.friction_energy += friction_power * dt

    def record_footprint(self, x: float, y: float, half_width: float, penetration: float) -> None:
        """Grow the damage extent by the footprint at (x, y) [body, m] and note the depth."""
        if not self.started:
            self.started = True
            self.x_min, self.x_max = x - half_width, x + half_width
            self.y_min, self.y_max = y - half_width, y + half_width
        else:
            self.x_min = min(self.x_min, x - half_width)
            self.x_max = max(self.x_max, x + half_width)
            self.y_min = min(self.y_min, y - half_width)
            self.y_max = max(self.y_max, y + half_width)
        if penetration > self.max_penetration:
            self.max_penetration = penetration

    def damage_state(self) -> dict[str, Any]:
        state: dict[str, Any] = {name: getattr(self, name) for name in self._DAMAGE_FLOATS}
        state.update(
            started=self.started, breached=self.breached, force_vector=list(self.force_vector)
        )
        return state

    def set_damage_state(self, state: dict[str, Any]) -> None:
        for name in self._DAMAGE_FLOATS:
            setattr(self, name, float(state[name]))
        self.started = bool(state["started"])
        self.breached = bool(state["breached"])
        self.force_vector = [float(f) for f in state["force_vector"]]

    def outputs(self) -> dict[str, float | bool]:
        """The structure outputs by port name, in ``STRUCTURE_OUTPUTS`` order."""
        fx, fy, fz = self.force_vector
        values: dict[str, float | bool] = {
            "contact_force_x": fx,
            "contact_force_y": fy,
            "contact_force_z": fz,
            "dissipated_energy": self.dissipated_energy,
            "friction_energy": self.friction_energy,
            "damage_length": self.x_max - self.x_min if self.started else 0.0,
            "damage_width": self.y_max - self.y_min if self.started else 0.0,
            "max_penetration": self.max_penetration,
            "split_angle": self.split_angle,
            "inner_bottom_breached": self.breached,
        }
        assert tuple(values) == _OUTPUT_NAMES
        return values
