"""Ports and parameters of the TabulatedStructure FMU.

The ports repeat those of BottomStructure (DESIGN.md section 2) because each FMU ships only its
own package and fmus/common; tests/bottom_structure checks that both lists stay identical.
"""

from __future__ import annotations

from fmus.common.variables import (
    Variable,
    boolean_output,
    parameter,
    real_input,
    real_output,
)

PARAMETERS: tuple[Variable, ...] = (
    parameter(
        "table_file",
        "",
        "",
        "CSV resistance table (columns penetration [m], horizontal_force [N], vertical_force "
        "[N], optional friction_fraction [-], split_angle [rad], damage_width [m]); empty = the "
        "bundled synthetic example (generated from the upper-bound BottomStructure model)",
    ),
    parameter(
        "inner_bottom_breach_penetration",
        2.4,
        "m",
        "penetration at which the inner bottom counts as breached",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "velocity_regularisation",
        0.01,
        "m/s",
        "speed below which the resistance fades smoothly to zero (no division by speed)",
        minimum=0.0,
        min_exclusive=True,
    ),
)

INPUTS: tuple[Variable, ...] = (
    real_input("penetration", "m", "penetration of the rock tip into the hull (>= 0)"),
    real_input("contact_point_x", "m", "contact point x (body frame)"),
    real_input("contact_point_y", "m", "contact point y (body frame)"),
    real_input("contact_point_z", "m", "contact point z (body frame)"),
    real_input(
        "contact_velocity_x",
        "m/s",
        "x velocity of the hull material point at the contact relative to the seabed (body)",
    ),
    real_input(
        "contact_velocity_y",
        "m/s",
        "y velocity of the hull material point at the contact relative to the seabed (body)",
    ),
    real_input(
        "contact_velocity_z",
        "m/s",
        "z velocity of the hull material point at the contact relative to the seabed (body)",
    ),
)

OUTPUTS: tuple[Variable, ...] = (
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

VARIABLES: tuple[Variable, ...] = PARAMETERS + INPUTS + OUTPUTS

INPUT_NAMES = tuple(v.name for v in INPUTS)
OUTPUT_NAMES = tuple(v.name for v in OUTPUTS)
