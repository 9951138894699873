"""The ship as loaded: hydrostatics and floating equilibrium from the hull, for a scenario.

``[ship] hydrostatics`` chooses where ShipDynamics' hydrostatic parameters come from:

- ``"scenario"`` (default): as typed in [ship], or the model defaults (the 174 m reference
  ship); nothing is computed, and run.json records the values used;
- ``"hull"``: from the hull mesh the Seabed uses (generated from the particulars, or the
  user's mesh file), for the loading of [ship]: the loader finds the floating equilibrium
  (down, heel, trim) and derives ``waterplane_coefficient``, ``x_f``, ``gm_transverse`` and
  ``gm_longitudinal`` from the exact hydrostatic stiffness there, sets the equilibrium pose
  (``equilibrium_*``) and starts the ship at rest in it (``initial_down``, ``initial_roll``,
  ``initial_pitch`` unless given). A value the user gives is used, and a warning names both
  values when it disagrees with the hull by more than ``AGREEMENT``.

The loading, with ``hydrostatics = "hull"``, is one of

- ``mass`` (and ``x_g``, ``y_g``, ``z_g``): the equilibrium follows;
- ``trim`` [m, by the stern: draught aft − draught forward at the perpendiculars] with the
  design ``draught`` as the mean draught: ``mass`` and ``x_g`` follow (``y_g`` = 0);
- neither: the ship floats upright at its design draught (``trim`` = 0).

Physics: ``fmus.ship_dynamics.hydrostatics`` (docs/theory.md section 9). The mapping of the
stiffness onto the model's parameters is docs/theory.md section 9.9.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

#: where the hydrostatic parameters come from (``[ship] hydrostatics``)
SOURCES = ("scenario", "hull")
#: keys of [ship] that the loader reads itself (not ShipDynamics parameters)
LOADING_KEYS = {
    "hydrostatics": 'where the hydrostatics come from: "scenario" (typed or default) or "hull"',
    "trim": "trim by the stern [m] at the design draught (hydrostatics = 'hull'; mass follows)",
    "y_g": "transverse position of the centre of gravity [m] (hydrostatics = 'hull')",
}
#: the parameters derived from the hull (given ones are compared with it)
DERIVED = ("waterplane_coefficient", "x_f", "gm_transverse", "gm_longitudinal")
#: what the scenario source records
SCENARIO_VALUES = ("mass", "x_g", "z_g", "draught", *DERIVED)
#: a given value disagrees with the hull beyond: relative, for C_wp and GM (5 %, about the
#: spread of a hand calculation from hydrostatic curves); x_f absolute as a fraction of Lpp
#: (0.5 %, the tolerance of a trim calculation, docs/theory.md section 9.9)
AGREEMENT = {"relative": 0.05, "x_f_fraction_of_length": 0.005}
#: largest |y_g| as a fraction of the breadth (a heel of the order of ten degrees): beyond it
#: the linear restoring about the equilibrium, which has no heel-heave coupling, is not valid
MAX_Y_G_FRACTION = 0.05


class LoadingError(ValueError):
    """A loading that cannot be: ``key`` (key path), ``value``, ``allowed`` (for the message)."""

    def __init__(self, key: str, value: Any, allowed: str) -> None:
        super().__init__(f"{key} = {value!r}: {allowed}")
        self.key, self.value, self.allowed = key, value, allowed


def scenario_record(ship: Mapping[str, Any]) -> dict[str, Any]:
    """run.json's ``hydrostatics`` for ``hydrostatics = "scenario"``: the values used."""
    return {"source": "scenario", **{k: ship[k] for k in SCENARIO_VALUES if k in ship}}


def hull_loading(
    ship: Mapping[str, Any],
    given: set[str],
    hull_parameters: Mapping[str, Any],
    *,
    trim: float | None = None,
    y_g: float = 0.0,
    section: str = "ship",
) -> tuple[dict[str, Any], dict[str, Any], list[str]]:
    """(ShipDynamics parameters to set, run.json record, warnings) for ``hydrostatics = "hull"``.

    ``ship``: the ship's complete parameters; ``given``: the keys the user gave;
    ``hull_parameters``: the Seabed's complete parameters (its hull keys). Raises
    ``LoadingError`` naming the key for a loading that cannot float or is unstable.
    """
    from groundsim.fmus.common.constants import GRAVITY
    from groundsim.fmus.seabed.model import build_hull
    from groundsim.fmus.ship_dynamics.hydrostatics import (
        floating_equilibrium,
        loading_for_draughts,
    )

    rho, g = float(ship["water_density"]), GRAVITY
    lpp, breadth, draught = (float(ship[k]) for k in ("length_pp", "breadth", "draught"))
    z_g = float(ship["z_g"])
    if abs(y_g) > MAX_Y_G_FRACTION * breadth:
        raise LoadingError(
            f"{section}.y_g",
            y_g,
            f"|y_g| <= {MAX_Y_G_FRACTION * breadth:g} m ({MAX_Y_G_FRACTION:g} breadth): the "
            "restoring is linear about the equilibrium and has no heel-heave coupling",
        )
    if trim is not None and "mass" in given:
        raise LoadingError(
            f"{section}.trim",
            trim,
            "not together with mass: give the mass (the draughts follow) or the trim at the "
            "design draught (the mass follows)",
        )
    if trim is not None and "x_g" in given:
        raise LoadingError(
            f"{section}.x_g", ship["x_g"], "left out with trim: x_g follows from the trim"
        )
    try:
        mesh = build_hull(hull_parameters).mesh
    except (OSError, ValueError) as error:
        raise LoadingError(
            f"{section}.hydrostatics", "hull", f"a hull that can be built: {error}"
        ) from None
    vertices, triangles = mesh.vertices, mesh.triangles
    if "mass" in given:
        mass, x_g = float(ship["mass"]), float(ship["x_g"])
        how = "mass"
    else:
        loading = loading_for_draughts(
            vertices, triangles, draught, 0.0 if trim is None else trim, z_g, rho, length_pp=lpp
        )
        mass, x_g, y_g = loading.mass, loading.x_g, loading.y_g
        how = "trim" if trim is not None else "design draught"
    try:
        eq = floating_equilibrium(vertices, triangles, mass, (x_g, y_g, z_g), rho, length_pp=lpp)
    except ValueError as error:
        raise LoadingError(
            f"{section}.mass", mass, f"a mass the hull floats with: {error}"
        ) from None
    h = eq.hydrostatics
    k = eq.stiffness
    volume = mass / rho
    # the model's coefficients from the exact stiffness (docs/theory.md section 9.9)
    derived = {
        "waterplane_coefficient": k[0, 0] / (rho * g * lpp * breadth),
        "x_f": -k[0, 2] / k[0, 0],
        "gm_transverse": k[1, 1] / (rho * g * volume),
        "gm_longitudinal": (k[2, 2] - k[0, 2] ** 2 / k[0, 0]) / (rho * g * volume),
    }
    if not eq.stable or derived["gm_transverse"] <= 0.0:
        raise LoadingError(
            f"{section}.z_g",
            z_g,
            f"a centre of gravity low enough to float upright: GM_T = {derived['gm_transverse']:.3g}"
            f" m at KG = {h.kg:.3g} m, KM = {h.kb + h.bm_t:.3g} m (lower G: a larger z_g, z down)",
        )
    warnings: list[str] = []
    params: dict[str, Any] = {}
    for name, value in derived.items():
        if name in given:
            typed = float(ship[name])
            if _disagrees(name, typed, value, lpp):
                warnings.append(
                    f"{section}.{name} = {typed:g} disagrees with the hull's {value:.4g} "
                    f"(docs/theory.md section 9.9); the given value is used"
                )
        else:
            params[name] = float(value)
    if "mass" not in given:
        params["mass"] = float(mass)
        params["x_g"] = float(x_g)
    pose = eq.pose
    params.update(
        equilibrium_down=float(pose.heave),
        equilibrium_roll=float(pose.heel),
        equilibrium_pitch=float(pose.trim),
    )
    for name, value in (
        ("initial_down", pose.heave),
        ("initial_roll", pose.heel),
        ("initial_pitch", pose.trim),
    ):
        if name not in given:
            params[name] = float(value)
    record = {
        "source": "hull",
        "hull": str(hull_parameters.get("hull_mesh_file") or "generated from the particulars"),
        "panels": int(len(triangles)),
        "loading": how,
        "mass": float(mass),
        "x_g": float(x_g),
        "y_g": float(y_g),
        "z_g": z_g,
        "volume": float(h.volume),
        "displacement": float(h.displacement),
        "lcb": float(h.x_b),
        "kb": float(h.kb),
        "kg": float(h.kg) if h.kg is not None else None,
        "waterplane_area": float(h.waterplane_area),
        "bm_t": float(h.bm_t),
        "bm_l": float(h.bm_l),
        "mean_draught": float(eq.mean_draught),
        "trim": float(eq.trim_by_stern),
        "heel": float(pose.heel),
        "pose": {"down": float(pose.heave), "roll": float(pose.heel), "pitch": float(pose.trim)},
        "derived": {n: float(v) for n, v in derived.items()},
        "used": {n: float(ship[n]) if n in given else float(derived[n]) for n in derived},
        "given": sorted(n for n in derived if n in given),
        "warnings": warnings,
    }
    return params, record, warnings


def _disagrees(name: str, typed: float, hull: float, length: float) -> bool:
    if name == "x_f":
        return abs(typed - hull) > AGREEMENT["x_f_fraction_of_length"] * length
    return abs(typed - hull) > AGREEMENT["relative"] * abs(hull)


def check_source(value: Any) -> str | None:
    """None if ``value`` is a valid ``hydrostatics`` source, else what is allowed."""
    if isinstance(value, str) and value in SOURCES:
        return None
    return "one of " + ", ".join(f'"{s}"' for s in SOURCES)
