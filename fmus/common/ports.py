"""The public ports of docs/ports.md section 2, defined once for every FMU that has them.

Third-party users, the OSP/SSP exports and the orchestrator's default wiring rely on these
names; an FMU that replaces one of ours (say a structural model from FE results) must offer the
same ports. The ship's pose and velocity outputs are the seabed's inputs by the same names,
and both structural FMUs share the structure ports, so each is written here only.
"""

from __future__ import annotations

from .variables import Variable, boolean_output, real_input, real_output

#: (name, unit, description) of the 12 pose and velocity ports: ShipDynamics outputs them,
#: the Seabed takes them as inputs
POSE_PORTS: tuple[tuple[str, str, str], ...] = (
    ("north", "m", "north position of the body origin (NED earth frame)"),
    ("east", "m", "east position of the body origin (NED earth frame)"),
    ("down", "m", "down position of the body origin (0 = initial equilibrium)"),
    ("roll", "rad", "roll angle phi (zyx Euler)"),
    ("pitch", "rad", "pitch angle theta (zyx Euler, bow up positive)"),
    ("yaw", "rad", "heading psi (zyx Euler, 0 = north)"),
    ("surge_velocity", "m/s", "body-frame velocity of the origin u, x"),
    ("sway_velocity", "m/s", "body-frame velocity of the origin v, y"),
    ("heave_velocity", "m/s", "body-frame velocity of the origin w, z"),
    ("roll_rate", "rad/s", "body-frame angular velocity p"),
    ("pitch_rate", "rad/s", "body-frame angular velocity q"),
    ("yaw_rate", "rad/s", "body-frame angular velocity r"),
)
POSE_NAMES: tuple[str, ...] = tuple(name for name, _, _ in POSE_PORTS)


def pose_outputs() -> tuple[Variable, ...]:
    """The pose ports as outputs (ShipDynamics)."""
    return tuple(real_output(n, u, d) for n, u, d in POSE_PORTS)


def pose_inputs() -> tuple[Variable, ...]:
    """The pose ports as inputs (Seabed), fed by ShipDynamics."""
    return tuple(real_input(n, u, f"{d}, from ShipDynamics") for n, u, d in POSE_PORTS)


#: contacts the ship takes at once: one structural model per rock, each feeding one slot of
#: contact inputs (docs/theory.md §6.11). Slot 1 is ``contact_force_<c>`` / ``contact_point_<c>``;
#: slot k >= 2 the same names with the suffix ``_k``. A fixed number because an FMI 2.0
#: modelDescription is fixed; unused slots stay at their start value 0 and cost the ship a
#: zero test each per step.
CONTACT_SLOTS = 8
#: the per-contact inputs of the ship: (stem, unit, description); stem + "_x" etc.
CONTACT_INPUT_STEMS: tuple[tuple[str, str, str], ...] = (
    ("contact_force", "N", "contact force on the hull"),
    ("contact_point", "m", "point of application of the contact force"),
)


def contact_slot_name(name: str, slot: int) -> str:
    """The ship input of contact ``slot`` (1-based) for a slot-1 name: ``contact_force_x`` of
    slot 3 is ``contact_force_x_3``."""
    if not 1 <= slot <= CONTACT_SLOTS:
        raise ValueError(f"contact slot {slot} is outside 1..{CONTACT_SLOTS}")
    return name if slot == 1 else f"{name}_{slot}"


def contact_slot_inputs() -> tuple[Variable, ...]:
    """The ship's inputs of contact slots 2..CONTACT_SLOTS (slot 1's are among its first
    inputs, unchanged): per slot force x, y, z then point x, y, z, body frame."""
    out = []
    for k in range(2, CONTACT_SLOTS + 1):
        for stem, unit, text in CONTACT_INPUT_STEMS:
            for c in ("x", "y", "z"):
                out.append(
                    real_input(
                        contact_slot_name(f"{stem}_{c}", k),
                        unit,
                        f"{text} of contact {k} (a second structural model, say), body {c}",
                    )
                )
    return tuple(out)


#: the load components (rows) and body velocities (columns) of an external load's damping
#: matrix C = -d(force, moment)/d(nu) (docs/theory.md §5.8)
DAMPING_ROWS = ("fx", "fy", "fz", "mx", "my", "mz")
DAMPING_COLUMNS = ("u", "v", "w", "p", "q", "r")


def damping_ports(stem: str) -> tuple[tuple[str, str], ...]:
    """(name, unit) of the 36 entries of a damping matrix, row by row: ``<stem>_fz_w`` is
    -d F_z / d w [N.s/m]; force rows over angular columns are in N.s/rad, moment rows in N.s
    over linear and N.m.s/rad over angular columns."""
    out = []
    for i, row in enumerate(DAMPING_ROWS):
        for j, column in enumerate(DAMPING_COLUMNS):
            unit = ("N.s/m", "N.s/rad", "N.s", "N.m.s/rad")[2 * (i >= 3) + (j >= 3)]
            out.append((f"{stem}_{row}_{column}", unit))
    return tuple(out)


_VELOCITY = "velocity of the hull material point at the contact relative to the seabed"

#: inputs of every structural FMU (BottomStructure, TabulatedStructure, a user's own)
STRUCTURE_INPUTS: tuple[Variable, ...] = (
    real_input("penetration", "m", "penetration of the rock tip into the hull (>= 0)"),
    real_input("contact_point_x", "m", "contact point x (body frame)"),
    real_input("contact_point_y", "m", "contact point y (body frame)"),
    real_input("contact_point_z", "m", "contact point z (body frame)"),
    real_input("contact_velocity_x", "m/s", f"x {_VELOCITY} (body)"),
    real_input("contact_velocity_y", "m/s", f"y {_VELOCITY} (body)"),
    real_input("contact_velocity_z", "m/s", f"z {_VELOCITY} (body)"),
)

#: outputs of every structural FMU
STRUCTURE_OUTPUTS: tuple[Variable, ...] = (
    real_output("contact_force_x", "N", "contact force on the hull, x (body frame)"),
    real_output("contact_force_y", "N", "contact force on the hull, y (body frame)"),
    real_output("contact_force_z", "N", "contact force on the hull, z (body frame, down)"),
    real_output("dissipated_energy", "J", "energy dissipated by plastic work and fracture"),
    real_output("friction_energy", "J", "energy dissipated by friction rock/steel"),
    real_output("damage_length", "m", "length (body x extent) of the damaged bottom"),
    real_output("damage_width", "m", "width (body y extent) of the damaged bottom"),
    real_output("max_penetration", "m", "largest penetration reached so far"),
    real_output("split_angle", "rad", "split angle of the torn plating (last step)"),
    boolean_output("inner_bottom_breached", "true once the inner bottom has been torn"),
)


# --- the swap contract: what any FMU must offer to take a role (docs/ports.md section 3) ------
_XYZ = ("x", "y", "z")


def _triad(stem: str, unit: str) -> dict[str, tuple[str, str]]:
    return {f"{stem}_{c}": ("Real", unit) for c in _XYZ}


#: role -> causality -> port name -> (type, unit) that every FMU in that role must have
REQUIRED_PORTS: dict[str, dict[str, dict[str, tuple[str, str]]]] = {
    "ship": {
        "output": {
            **{name: ("Real", unit) for name, unit, _ in POSE_PORTS},
            "kinetic_energy": ("Real", "J"),
        },
        "input": {**_triad("contact_force", "N"), **_triad("contact_point", "m")},
    },
    "seabed": {
        "input": {name: ("Real", unit) for name, unit, _ in POSE_PORTS},
        "output": {
            "penetration": ("Real", "m"),
            **_triad("contact_point", "m"),
            **_triad("contact_velocity", "m/s"),
            "in_contact": ("Boolean", ""),
            "clearance": ("Real", "m"),
        },
    },
    "structure": {
        "input": {"penetration": ("Real", "m")},
        "output": {
            **_triad("contact_force", "N"),
            "dissipated_energy": ("Real", "J"),
            "friction_energy": ("Real", "J"),
        },
    },
}

#: extra ports a soft sea bed needs: the soil reaction from the seabed into the ship
SOFT_BED_PORTS: dict[str, dict[str, dict[str, tuple[str, str]]]] = {
    "ship": {"input": {**_triad("external_force", "N"), **_triad("external_moment", "N.m")}},
    "seabed": {"output": {**_triad("soil_force", "N"), **_triad("soil_moment", "N.m")}},
}


def missing_ports(
    role: str,
    ports: dict[str, tuple[str, str, str]],
    *,
    soft_bed: bool = False,
) -> list[str]:
    """What a model lacks to take ``role``: one line per required port that is absent or has
    another causality, type or unit. ``ports``: name -> (causality, type, unit)."""
    wanted = [REQUIRED_PORTS[role]]
    if soft_bed and role in SOFT_BED_PORTS:
        wanted.append(SOFT_BED_PORTS[role])
    problems = []
    for table in wanted:
        for causality, names in table.items():
            for name, (type_, unit) in names.items():
                shown = f"{causality} {name} ({type_}{', ' + unit if unit else ''})"
                have = ports.get(name)
                if have is None:
                    problems.append(f"no {shown}")
                elif have[0] != causality:
                    problems.append(f"{name} is an {have[0]}, not an {causality}")
                elif have[1] != type_:
                    problems.append(f"{name} is {have[1]}, not {type_}")
                elif type_ == "Real" and have[2] != unit:
                    problems.append(f"{name} is in {have[2]!r}, not {unit!r}")
    return problems
