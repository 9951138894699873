"""The results summary of a grounding run (exactly the keys of docs/reference_cases.md §4).

Works on the recorded time series only, so a co-simulation, the direct mode and a foreign
master's results (libcosim, SSP) are summarised by the same code. Model roles are found by
their ports, not by instance names, so a swapped structural FMU is summarised the same way:

- ship: the instance with a ``kinetic_energy`` output;
- seabed: the instance with a ``clearance`` output;
- structure: the instance with a ``dissipated_energy`` output (absent in soft grounding).

Several rocks (one seabed and one structure per rock, docs/theory.md §6.11): every instance
with a ``clearance`` output is a seabed and every one with ``dissipated_energy`` a structure.
The energies add up, ``damage_length`` is the sum of the structures' (each keeps its own
damage record), ``damage_width`` and ``max_penetration`` the largest, and the bottom is
breached if any is; each structure's own record is added as ``<instance>.<quantity>``
(``PER_STRUCTURE_KEYS``).

Definitions (docs/scenarios.md, section "Summary"):

- ``stopping_distance`` [m]: horizontal path length of the body origin from the first contact
  until the surge speed falls below 0.05 m/s, or to the end of the run (0 without contact);
- ``max_penetration`` [m]: the structure's ``max_penetration`` (rock) or the largest seabed
  ``penetration`` (soft soil: the furrow depth);
- ``damage_length``, ``damage_width`` [m], ``inner_bottom_breached``: the structure's final
  values (0 / false without a structure);
- ``dissipated_energy`` [J]: plastic and fracture energy of the structure plus the work
  absorbed by the soil; ``friction_energy`` [J]: the structure's friction energy;
- ``initial_kinetic_energy`` [J];
- ``energy_balance_error`` [-]: |E_in - E_out| / E_in with E_in = KE0 + PE0 + propulsion
  work and E_out = KE + PE + hydrodynamic dissipation + dissipated + friction energy. The
  contact energy is taken from the structure's side and the ship's energies from the ship's
  side, so the error measures both integration and coupling error;
- ``final_heel``, ``final_trim`` [rad]: final roll and pitch angles;
- ``max_bow_rise`` [m]: the largest upward displacement of the forward perpendicular at the
  keel (x = Lpp/2, y = 0, z = T in the body frame) relative to its initial position.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.ship_dynamics.parameters import VARIABLES

SUMMARY_KEYS = (
    "stopping_distance",
    "max_penetration",
    "damage_length",
    "damage_width",
    "dissipated_energy",
    "friction_energy",
    "initial_kinetic_energy",
    "energy_balance_error",
    "inner_bottom_breached",
    "final_heel",
    "final_trim",
    "max_bow_rise",
)

#: each structure's own record in a summary of several (``<instance>.<key>``)
PER_STRUCTURE_KEYS = (
    "damage_length",
    "damage_width",
    "max_penetration",
    "dissipated_energy",
    "friction_energy",
    "inner_bottom_breached",
)

#: surge speed below which the ship counts as stopped [m/s] (docs/scenarios.md, "Summary")
STOPPED_SPEED = 0.05


def find_instance(columns: Mapping[str, np.ndarray], port: str) -> str | None:
    """The instance name owning output ``port`` (first in column order), or None."""
    suffix = "." + port
    for name in columns:
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return None


def find_instances(columns: Mapping[str, np.ndarray], port: str) -> list[str]:
    """Every instance name owning output ``port``, in column order."""
    suffix = "." + port
    return [name[: -len(suffix)] for name in columns if name.endswith(suffix)]


def _last(x: np.ndarray) -> float:
    return float(x[-1]) if len(x) else 0.0


def summarize(scenario: object, timeseries: object) -> dict[str, float | bool]:
    """Summary of a run: ``timeseries`` has ``.time`` and ``.columns``; the scenario gives the
    ship's ``length_pp`` and ``draught`` (``scenario.ship`` mapping, or the FMU defaults)."""
    ship = getattr(scenario, "ship", None) or {}
    length_pp = ship.get("length_pp") if hasattr(ship, "get") else None
    draught = ship.get("draught") if hasattr(ship, "get") else None
    if length_pp is None or draught is None:
        defaults = {v.name: v.start for v in VARIABLES}
        length_pp = defaults["length_pp"] if length_pp is None else length_pp
        draught = defaults["draught"] if draught is None else draught
    return summarize_timeseries(
        timeseries.time, timeseries.columns, length_pp=float(length_pp), draught=float(draught)
    )


def summarize_timeseries(
    time: np.ndarray,
    columns: Mapping[str, np.ndarray],
    *,
    length_pp: float,
    draught: float,
) -> dict[str, float | bool]:
    """Summary dictionary with ``SUMMARY_KEYS`` from a recorded time series (and, with several
    structures, ``PER_STRUCTURE_KEYS`` of each as ``<instance>.<key>``)."""
    time = np.asarray(time, dtype=float)
    ship = find_instance(columns, "kinetic_energy")
    if ship is None:
        raise KeyError("no ship instance (an FMU with a 'kinetic_energy' output) in the results")
    seabeds = find_instances(columns, "clearance")
    structures = find_instances(columns, "dissipated_energy")
    seabed = seabeds[0] if seabeds else None

    def col(instance: str | None, port: str, default: float = 0.0) -> np.ndarray:
        if instance is None or f"{instance}.{port}" not in columns:
            return np.full(len(time), default)
        return np.asarray(columns[f"{instance}.{port}"], dtype=float)

    north, east = col(ship, "north"), col(ship, "east")
    surge = col(ship, "surge_velocity")
    in_contact = col(seabed, "in_contact") > 0.5
    for other in seabeds[1:]:
        in_contact |= col(other, "in_contact") > 0.5
    stopping_distance = 0.0
    if in_contact.any():
        first = int(np.argmax(in_contact))
        after = np.nonzero(np.abs(surge[first:]) < STOPPED_SPEED)[0]
        last = first + int(after[0]) if len(after) else len(time) - 1
        steps = np.hypot(np.diff(north[first : last + 1]), np.diff(east[first : last + 1]))
        stopping_distance = float(steps.sum())

    def final(quantity: str) -> list[float]:
        return [_last(col(s, quantity)) for s in structures]

    if structures:
        max_penetration = max(
            float(np.max(col(s, "max_penetration"), initial=0.0)) for s in structures
        )
    else:
        max_penetration = float(np.max(col(seabed, "penetration"), initial=0.0))

    ke = col(ship, "kinetic_energy")
    pe = col(ship, "potential_energy")
    hydro = col(ship, "hydrodynamic_dissipation")
    propulsion = col(ship, "propulsion_work")
    dissipated = sum(final("dissipated_energy"), 0.0)
    for bed in seabeds or [None]:
        dissipated += _last(col(bed, "soil_work"))
    friction = sum(final("friction_energy"), 0.0)
    energy_in = ke[0] + pe[0] + propulsion[-1]
    energy_out = ke[-1] + pe[-1] + hydro[-1] + dissipated + friction
    balance = abs(energy_in - energy_out) / energy_in if energy_in > 0 else 0.0

    down = col(ship, "down")
    roll, pitch, yaw = col(ship, "roll"), col(ship, "pitch"), col(ship, "yaw")
    keel_fp = np.array([0.5 * length_pp, 0.0, draught])
    fp_down = np.array(
        [
            d + rotation_body_to_earth(r, p, y)[2] @ keel_fp
            for d, r, p, y in zip(down, roll, pitch, yaw)
        ]
    )
    rise = fp_down[0] - fp_down if len(fp_down) else np.zeros(1)

    summary: dict[str, float | bool] = {
        "stopping_distance": stopping_distance,
        "max_penetration": max_penetration,
        "damage_length": float(sum(final("damage_length"), 0.0)),
        "damage_width": max(final("damage_width"), default=0.0),
        "dissipated_energy": float(dissipated),
        "friction_energy": float(friction),
        "initial_kinetic_energy": float(ke[0]),
        "energy_balance_error": float(balance),
        "inner_bottom_breached": any(b > 0.5 for b in final("inner_bottom_breached")),
        "final_heel": _last(roll),
        "final_trim": _last(pitch),
        "max_bow_rise": float(max(0.0, np.max(rise))),
    }
    if len(structures) > 1:
        for s in structures:
            for key in PER_STRUCTURE_KEYS:
                if key == "max_penetration":
                    value: float | bool = float(np.max(col(s, key), initial=0.0))
                elif key == "inner_bottom_breached":
                    value = _last(col(s, key)) > 0.5
                else:
                    value = _last(col(s, key))
                summary[f"{s}.{key}"] = value
    return summary
