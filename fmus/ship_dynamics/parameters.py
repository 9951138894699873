"""Variables of the ShipDynamics FMU: parameters, then inputs, then outputs.

Ports: docs/ports.md section 2.1. Defaults are the project's hard-grounding reference ship
(docs/reference_cases.md section 4).
A Real parameter whose start is NaN (``auto=True``) is derived from the main particulars by
``fmus.ship_dynamics.hydrodynamics.derive_coefficients``; its description says how.
The direct mode of the orchestrator checks parameters against the same tuple
(``fmus.common.variables.check_parameters(VARIABLES, values)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..common.constants import SEAWATER_DENSITY
from ..common.hull import HULL_GEOMETRY_PARAMETERS
from ..common.ports import contact_slot_inputs, damping_ports, pose_outputs
from ..common.variables import (
    SHIP_BREADTH_MAX,
    SHIP_DRAUGHT_MAX,
    SHIP_LENGTH_MAX,
    WATER_DEPTH_MAX,
    Variable,
    parameter,
    real_input,
    real_output,
)

NAN = math.nan

#: the restoring models (``restoring``)
RESTORING_MODELS = ("linear", "nonlinear")

#: the hydrodynamic models (``hydrodynamics``, docs/theory.md sections 3.3 and 10)
HYDRODYNAMIC_MODELS = ("constant", "potential_flow")
#: largest order of one fluid-memory kernel's rational fit: Perez & Fossen (2009) identify
#: ship kernels with orders 2-10; above 12 the linearised least-squares fit loses more than
#: 8 digits (condition number 2e8 at 12, 2e11 at 16: docs/theory.md section 10.9)
FLUID_MEMORY_ORDER_MAX = 12

#: upper end of the water_density range [kg/m3]
WATER_DENSITY_MAX = 2000.0
#: largest waterplane_coefficient: A_wl / (Lpp B) of a trimmed ship or one with overhangs
#: exceeds 1 (a box at 10 deg trim: 1 / cos 10 deg = 1.015; a waterline 20 % longer than Lpp
#: at full breadth: 1.2); 1.5 leaves room for both (docs/theory.md section 9.9)
WATERPLANE_COEFFICIENT_MAX = 1.5
#: largest ship mass [kg]: the displacement rho C_B L B T at the upper ends of the ranges of
#: water_density, block_coefficient (1), length_pp, breadth and draught (docs/theory.md §1.1)
MASS_MAX = WATER_DENSITY_MAX * SHIP_LENGTH_MAX * SHIP_BREADTH_MAX * SHIP_DRAUGHT_MAX
#: plausible ship mass as a multiple of the displacement rho C_B L B T of the particulars: a
#: floating ship's mass is its displacement (ratio 1 for the hull the particulars describe);
#: a factor 2 either way allows particulars given roughly and refuses a mass in tonnes (1/1000)
#: or so small that the hull's added masses, which scale with rho L^4 and not with the mass,
#: leave the sway-yaw mass matrix indefinite (below about 0.15 displacements)
MASS_DISPLACEMENT_RATIO = (0.5, 2.0)


def displacement_mass(parameters: Mapping[str, Any]) -> float:
    """rho C_B L B T [kg] of complete ShipDynamics ``parameters``: the mass of the water the hull
    displaces at its draught."""
    p = parameters
    return float(
        p["water_density"] * p["block_coefficient"] * p["length_pp"] * p["breadth"] * p["draught"]
    )


def plausible_mass_range(parameters: Mapping[str, Any]) -> tuple[float, float]:
    """[kg] the masses ``MASS_DISPLACEMENT_RATIO`` allows for the particulars of ``parameters``:
    checked before anything is derived from the mass (added masses, inertias)."""
    displaced = displacement_mass(parameters)
    lo, hi = MASS_DISPLACEMENT_RATIO
    return lo * displaced, hi * displaced


def _positive(name: str, start: float, unit: str, description: str, **kw) -> Variable:
    return parameter(name, start, unit, description, minimum=0.0, min_exclusive=True, **kw)


def _auto(name: str, unit: str, description: str, **kw) -> Variable:
    """A parameter whose NaN start means: derive from the particulars (description says how)."""
    return parameter(name, NAN, unit, description, auto=True, **kw)


def _ratio(name: str, description: str) -> Variable:
    return _auto(name, "1", description, minimum=0.0)


def _clarke(name: str, description: str) -> Variable:
    return _auto(name, "1", description, minimum=-1.0, maximum=1.0)


PARAMETERS: tuple[Variable, ...] = (
    # main particulars and mass properties
    _positive("length_pp", 174.0, "m", "length between perpendiculars", maximum=SHIP_LENGTH_MAX),
    _positive("breadth", 32.2, "m", "moulded breadth", maximum=SHIP_BREADTH_MAX),
    _positive("draught", 11.0, "m", "draught (even keel)", maximum=SHIP_DRAUGHT_MAX),
    _positive("block_coefficient", 0.80, "1", "block coefficient C_B", maximum=1.0),
    _positive(
        "waterplane_coefficient",
        0.88,
        "1",
        "waterplane area coefficient C_WP = A_wl / (length_pp breadth); above 1 where the "
        "waterline is longer than Lpp (overhangs, trim)",
        maximum=WATERPLANE_COEFFICIENT_MAX,
    ),
    _positive("mass", 5.05e7, "kg", "ship mass = displacement mass", maximum=MASS_MAX),
    parameter(
        "x_g",
        0.0,
        "m",
        "longitudinal position of the centre of gravity (body x, forward)",
        minimum=-300.0,
        maximum=300.0,
    ),
    parameter(
        "z_g",
        -2.0,
        "m",
        "vertical position of the centre of gravity (body z, down)",
        minimum=-50.0,
        maximum=50.0,
    ),
    parameter(
        "x_f",
        0.0,
        "m",
        "longitudinal centre of flotation (body x, forward)",
        minimum=-300.0,
        maximum=300.0,
    ),
    _positive("gm_transverse", 2.5, "m", "transverse metacentric height GM_T", maximum=100.0),
    _positive(
        "gm_longitudinal", 180.0, "m", "longitudinal metacentric height GM_L", maximum=10000.0
    ),
    # the floating equilibrium: where the hydrostatic restoring vanishes (0: upright at the
    # design waterline; the scenario loader sets it from the hull, docs/theory.md section 9.6)
    parameter(
        "equilibrium_down",
        0.0,
        "m",
        "down position of the body origin at the floating equilibrium",
        minimum=-50.0,
        maximum=50.0,
    ),
    parameter(
        "equilibrium_roll",
        0.0,
        "rad",
        "roll angle (heel) at the floating equilibrium",
        minimum=-1.2,
        maximum=1.2,
    ),
    parameter(
        "equilibrium_pitch",
        0.0,
        "rad",
        "pitch angle at the floating equilibrium (positive: bow up, trimmed by the stern)",
        minimum=-1.0,
        maximum=1.0,
    ),
    parameter(
        "restoring",
        "linear",
        "1",
        "hydrostatic restoring: 'linear' about the equilibrium (from the coefficients above) "
        "or 'nonlinear' (the exact potential of weight and buoyancy on the hull built from the "
        "hull parameters, tabulated about the equilibrium; docs/theory.md section 9.10)",
        choices=RESTORING_MODELS,
    ),
    # radiation hydrodynamics (docs/theory.md sections 3.3, 3.5 and 10)
    parameter(
        "hydrodynamics",
        "constant",
        "1",
        "hydrodynamic model: 'constant' (constant added masses, guessed heave and pitch "
        "damping ratios) or 'potential_flow' (Cummins' equation: M_RB + A(inf), radiation "
        "memory fitted to the hull's potential-flow database; damping_ratio_heave and "
        "damping_ratio_pitch are then not used; docs/theory.md section 10)",
        choices=HYDRODYNAMIC_MODELS,
    ),
    parameter(
        "hydrodynamic_database",
        "",
        "1",
        "file of the hull's added mass and radiation damping for hydrodynamics = "
        "'potential_flow'; empty: computed from the hull (the same hull as the Seabed's)",
    ),
    parameter(
        "wamit_length_scale",
        1.0,
        "m",
        "WAMIT's length scale ULEN of a hydrodynamic_database given as a WAMIT .1 file (its "
        "coefficients are non-dimensionalised by rho ULEN^k); not used for other files",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "fluid_memory_max_order",
        8,
        "1",
        "largest order of the rational fit of one retardation function (potential_flow)",
        minimum=2,
        maximum=FLUID_MEMORY_ORDER_MAX,
    ),
    parameter(
        "fluid_memory_fit_tolerance",
        0.05,
        "1",
        "normalised RMS error in frequency at which a retardation function's fit stops "
        "raising its order; off-diagonal kernels smaller than this fraction of the diagonal "
        "ones are left out (potential_flow)",
        minimum=0.0,
        min_exclusive=True,
        maximum=0.5,
    ),
    # the hull, for restoring = 'nonlinear' (the same parameters as the Seabed's)
    *HULL_GEOMETRY_PARAMETERS,
    _auto(
        "radius_of_gyration_roll",
        "m",
        "roll radius of gyration about the CG; NaN: 0.35 breadth",
        minimum=0.0,
        min_exclusive=True,
    ),
    _auto(
        "radius_of_gyration_pitch",
        "m",
        "pitch radius of gyration about the CG; NaN: 0.25 length_pp",
        minimum=0.0,
        min_exclusive=True,
    ),
    _auto(
        "radius_of_gyration_yaw",
        "m",
        "yaw radius of gyration about the CG; NaN: 0.25 length_pp",
        minimum=0.0,
        min_exclusive=True,
    ),
    # out-of-plane damping
    parameter(
        "damping_ratio_heave",
        0.2,
        "1",
        "heave damping ratio zeta (D = 2 zeta omega (M+A))",
        minimum=0.0,
        maximum=1.0,
        max_exclusive=True,
    ),
    parameter(
        "damping_ratio_roll",
        0.05,
        "1",
        "roll damping ratio zeta (D = 2 zeta omega (I+A))",
        minimum=0.0,
        maximum=1.0,
        max_exclusive=True,
    ),
    parameter(
        "damping_ratio_pitch",
        0.2,
        "1",
        "pitch damping ratio zeta (D = 2 zeta omega (I+A))",
        minimum=0.0,
        maximum=1.0,
        max_exclusive=True,
    ),
    parameter(
        "water_density",
        SEAWATER_DENSITY,
        "kg/m3",
        "water density",
        minimum=500.0,
        maximum=WATER_DENSITY_MAX,
    ),
    parameter(
        "water_depth",
        NAN,
        "m",
        "depth of still water under the ship, uniform: shallow-water factors of the "
        "manoeuvring derivatives and the resistance (docs/theory.md section 3.12); must exceed "
        "the keel depth at the initial pose; NaN: deep water",
        minimum=0.0,
        min_exclusive=True,
        maximum=WATER_DEPTH_MAX,
        auto=True,
        nan_means="deep water",
    ),
    # added mass (ratios to mass or to the rigid-body inertia about the CG)
    _ratio("added_mass_ratio_surge", "surge added mass / mass; NaN: Soeding 2.7 rho V^(5/3)/L^2"),
    _ratio("added_mass_ratio_sway", "sway added mass / mass; NaN: Popov 2T/B"),
    _ratio(
        "added_mass_ratio_heave", "heave added mass / mass; NaN: Popov (2/3) B Cwp^2/(T Cb (1+Cwp))"
    ),
    _ratio("added_mass_ratio_roll", "roll added inertia / roll inertia about CG; NaN: Popov 0.25"),
    _ratio(
        "added_mass_ratio_pitch",
        "pitch added inertia / pitch inertia about CG; NaN: Popov B/(T (3-2Cwp)(3-Cwp))",
    ),
    _ratio(
        "added_mass_ratio_yaw", "yaw added inertia / yaw inertia about CG; NaN: Popov 0.3+0.05L/B"
    ),
    # Clarke et al. (1983) non-dimensional linear manoeuvring derivatives
    _clarke("clarke_y_rdot", "Y'_rdot (scale 0.5 rho L^4); NaN: Clarke et al. 1983"),
    _clarke("clarke_n_vdot", "N'_vdot (scale 0.5 rho L^4); NaN: Clarke et al. 1983"),
    _clarke("clarke_y_v", "Y'_v (scale 0.5 rho L^2 U); NaN: Clarke et al. 1983"),
    _clarke("clarke_y_r", "Y'_r (scale 0.5 rho L^3 U); NaN: Clarke et al. 1983"),
    _clarke("clarke_n_v", "N'_v (scale 0.5 rho L^3 U); NaN: Clarke et al. 1983"),
    _clarke("clarke_n_r", "N'_r (scale 0.5 rho L^4 U); NaN: Clarke et al. 1983"),
    parameter(
        "cross_flow_drag_coefficient",
        0.8,
        "1",
        "2-D cross-flow drag coefficient of the hull sections (sway/yaw at low speed)",
        minimum=0.0,
        maximum=5.0,
    ),
    _auto(
        "hull_lateral_force_depth",
        "m",
        "depth below the waterline of the hull lateral force (roll lever); NaN: draught/2",
        minimum=-50.0,
        maximum=50.0,
    ),
    # resistance and propulsion
    _auto(
        "wetted_surface",
        "m2",
        "wetted surface; NaN: Denny-Mumford 1.7 L T + V/T",
        minimum=0.0,
        min_exclusive=True,
    ),
    _auto(
        "form_factor",
        "1",
        "form factor k (C_T = (1+k) C_F + C_A); NaN: Watanabe",
        minimum=-0.5,
        maximum=2.0,
    ),
    parameter(
        "correlation_allowance",
        0.0,
        "1",
        "correlation allowance C_A added to C_T",
        minimum=-0.002,
        maximum=0.01,
    ),
    _auto(
        "total_resistance_coefficient",
        "1",
        "C_T of R = 0.5 rho S C_T u|u|; NaN: (1+k) C_F(ITTC-57 at the reference speed) + C_A",
        minimum=0.0,
        min_exclusive=True,
        maximum=0.1,
    ),
    _auto(
        "resistance_reference_speed",
        "m/s",
        "speed of the Reynolds number for C_F; NaN: max(|initial_surge_velocity|, 0.5 m/s)",
        minimum=0.0,
        min_exclusive=True,
        maximum=50.0,
    ),
    _auto(
        "propeller_diameter",
        "m",
        "propeller diameter (slipstream at the rudder); NaN: 0.7 draught",
        minimum=0.0,
        min_exclusive=True,
    ),
    parameter(
        "wake_fraction",
        0.35,
        "1",
        "effective wake fraction w at propeller and rudder",
        minimum=0.0,
        maximum=1.0,
        max_exclusive=True,
    ),
    # rudder
    _auto(
        "rudder_area", "m2", "rudder area; NaN: DNV minimum L T/100 (1 + 25 (B/L)^2)", minimum=0.0
    ),
    _positive(
        "rudder_aspect_ratio", 1.8, "1", "rudder aspect ratio (lift slope, Fujii)", maximum=10.0
    ),
    _auto(
        "rudder_x",
        "m",
        "rudder position (body x); NaN: -length_pp/2",
        minimum=-300.0,
        maximum=300.0,
    ),
    parameter(
        "rudder_flow_straightening",
        0.5,
        "1",
        "flow straightening factor of the lateral inflow at the rudder (MMG gamma_R)",
        minimum=0.0,
        maximum=1.0,
    ),
    # initial state
    parameter("initial_north", 0.0, "m", "initial north position of the body origin"),
    parameter("initial_east", 0.0, "m", "initial east position of the body origin"),
    parameter(
        "initial_down",
        0.0,
        "m",
        "initial down position of the body origin (0: at the design waterline)",
        minimum=-50.0,
        maximum=50.0,
    ),
    parameter("initial_roll", 0.0, "rad", "initial roll angle", minimum=-1.2, maximum=1.2),
    parameter("initial_pitch", 0.0, "rad", "initial pitch angle", minimum=-1.0, maximum=1.0),
    parameter("initial_yaw", 0.0, "rad", "initial heading (0 = north, pi/2 = east)"),
    parameter(
        "initial_surge_velocity",
        5.0,
        "m/s",
        "initial surge velocity; thrust_ratio 1 holds it in calm deep water",
        minimum=-30.0,
        maximum=30.0,
    ),
    parameter(
        "initial_sway_velocity", 0.0, "m/s", "initial sway velocity", minimum=-30.0, maximum=30.0
    ),
    parameter(
        "initial_heave_velocity", 0.0, "m/s", "initial heave velocity", minimum=-30.0, maximum=30.0
    ),
    parameter("initial_roll_rate", 0.0, "rad/s", "initial roll rate", minimum=-5.0, maximum=5.0),
    parameter("initial_pitch_rate", 0.0, "rad/s", "initial pitch rate", minimum=-5.0, maximum=5.0),
    parameter("initial_yaw_rate", 0.0, "rad/s", "initial yaw rate", minimum=-5.0, maximum=5.0),
    # numerics
    parameter(
        "max_internal_step", 0.05, "s", "largest internal RK4 sub-step", minimum=1.0e-5, maximum=0.5
    ),
)

INPUTS: tuple[Variable, ...] = (
    real_input("contact_force_x", "N", "contact force on the hull, body x"),
    real_input("contact_force_y", "N", "contact force on the hull, body y"),
    real_input("contact_force_z", "N", "contact force on the hull, body z (down)"),
    real_input("contact_point_x", "m", "point of application of the contact force, body x"),
    real_input("contact_point_y", "m", "point of application of the contact force, body y"),
    real_input("contact_point_z", "m", "point of application of the contact force, body z"),
    real_input("external_force_x", "N", "external force, body x, at the body origin"),
    real_input("external_force_y", "N", "external force, body y, at the body origin"),
    real_input("external_force_z", "N", "external force, body z, at the body origin"),
    real_input("external_moment_x", "N.m", "external moment about the body origin, body x"),
    real_input("external_moment_y", "N.m", "external moment about the body origin, body y"),
    real_input("external_moment_z", "N.m", "external moment about the body origin, body z"),
    real_input(
        "rudder_angle", "rad", "rudder angle (positive: trailing edge to port, ship turns to port)"
    ),
    real_input(
        "thrust_ratio",
        "1",
        "thrust / thrust holding the initial speed in calm deep water (0 = engine stopped)",
        start=1.0,
    ),
)

#: output port names in the order of ``ShipModel.output_values()``
OUTPUT_NAMES: tuple[str, ...] = (
    "north", "east", "down", "roll", "pitch", "yaw",
    "surge_velocity", "sway_velocity", "heave_velocity", "roll_rate", "pitch_rate", "yaw_rate",
    "kinetic_energy", "potential_energy", "hydrodynamic_dissipation", "propulsion_work",
    "contact_work", "external_work",
)  # fmt: skip

OUTPUTS: tuple[Variable, ...] = (
    *pose_outputs(),  # the 12 pose/velocity ports of docs/ports.md section 2.1 (fmus.common.ports)
    real_output("kinetic_energy", "J", "kinetic energy 0.5 nu^T (M_RB + M_A) nu"),
    real_output("potential_energy", "J", "restoring (hydrostatic) energy above the equilibrium"),
    real_output(
        "hydrodynamic_dissipation",
        "J",
        "minus the work of all hydrodynamic forces except thrust, since t = 0",
    ),
    real_output("propulsion_work", "J", "work done by the thrust since t = 0"),
    real_output("contact_work", "J", "work done on the ship by the contact force since t = 0"),
    real_output("external_work", "J", "work of the external force and moment since t = 0"),
)

#: contact slots 2.. (``fmus.common.ports.CONTACT_SLOTS``): after the outputs, so that every
#: earlier variable keeps its value reference
CONTACT_SLOT_INPUTS: tuple[Variable, ...] = contact_slot_inputs()

#: the external load's damping matrix C = -d(external force, moment)/d(nu) (a soft bed's
#: soil_damping): with it the ship integrates the external load as F - C (nu - nu_start)
#: over the step instead of holding it (docs/theory.md §5.8); all zero: held, as before
DAMPING_INPUTS: tuple[Variable, ...] = tuple(
    real_input(
        name,
        unit,
        f"damping -d {name.split('_')[2]} / d {name.split('_')[3]} of the external load at "
        "the step's start (body frame)",
    )
    for name, unit in damping_ports("external_damping")
)

VARIABLES: tuple[Variable, ...] = (
    PARAMETERS + INPUTS + OUTPUTS + CONTACT_SLOT_INPUTS + DAMPING_INPUTS
)

assert tuple(v.name for v in OUTPUTS) == OUTPUT_NAMES
