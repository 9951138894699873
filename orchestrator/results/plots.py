"""PNG plots of a run (matplotlib, Agg backend), written atomically into the results folder.

- ``track.png``: plan view (east to the right, north up) of the body-origin track, the hull
  outline at the start and at the end, and the rock(s);
- ``penetration_forces.png``: penetration and clearance, contact force components and soil
  force components against time;
- ``energy.png``: energy partition against time: the energy put in (initial kinetic +
  potential energy + propulsion work) and the stacked sinks (kinetic, potential, hydrodynamic
  dissipation, structural dissipation, friction, soil work);
- ``damage.png``: the damage footprint on the hull bottom in plan view (body frame, x forward,
  y starboard): the hull outline from the ship particulars, the girders, the contact-point
  history while in contact, and the damage band of the final damage length and width.

Model roles are found by their ports (as in ``results.summary``), so any instance names
and a swapped structure FMU plot the same way.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from groundsim.fmus.seabed.contact_search import CLEARANCE_NO_HULL
from groundsim.orchestrator.results.files import atomic_write_bytes
from groundsim.orchestrator.results.run_result import TimeSeries


def _contacts(
    ts: TimeSeries, scenario: Any, seabed: str | None, structure: str | None
) -> list[tuple[str | None, str | None, str]]:
    """(seabed, structure, name) of every rock contact: the scenario's [[seabed.rock]] pairs,
    else the one seabed and structure of the run."""
    rocks = getattr(scenario, "rocks", None) or []
    pairs = [(r.seabed, r.structure, f"rock {r.rock}") for r in rocks]
    pairs = [p for p in pairs if f"{p[0]}.penetration" in ts.columns]
    return pairs or [(seabed, structure, "")]


def _sum(ts: TimeSeries, port: str, zero: np.ndarray) -> np.ndarray:
    """The sum of ``port`` over every instance that has it (several rocks' structures)."""
    suffix = "." + port
    total = zero
    for name, values in ts.columns.items():
        if name.endswith(suffix):
            total = total + np.asarray(values, dtype=float)
    return total


def _instance_with(ts: TimeSeries, port: str) -> str | None:
    suffix = "." + port
    for name in ts.columns:
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return None


def _col(ts: TimeSeries, inst: str | None, port: str) -> np.ndarray | None:
    if inst is None:
        return None
    return ts.columns.get(f"{inst}.{port}")


def _save(fig: Any, path: Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write_bytes(path, buf.getvalue())
    return path


def hull_outline(length_pp: float, breadth: float, n: int = 60) -> np.ndarray:
    """Waterline outline (body x, y) of a simple hull: parallel mid-body, a bow tapering over
    the forward 20 % of Lpp (elliptic), a stern tapering to a transom of 60 % B over the aft
    10 %. Closed polygon, shape (m, 2). Only for drawing."""
    half_l, half_b = 0.5 * length_pp, 0.5 * breadth
    bow_start = half_l - 0.2 * length_pp
    stern_end = -half_l + 0.1 * length_pp
    xs = np.linspace(-half_l, half_l, n)
    ys = np.full(n, half_b)
    fwd = xs > bow_start
    s = (xs[fwd] - bow_start) / (half_l - bow_start)
    ys[fwd] = half_b * np.sqrt(np.clip(1.0 - s**2, 0.0, 1.0))
    aft = xs < stern_end
    s = (stern_end - xs[aft]) / (stern_end + half_l)
    ys[aft] = half_b * (1.0 - 0.4 * s**2)
    upper = np.column_stack([xs, ys])
    lower = np.column_stack([xs[::-1], -ys[::-1]])
    return np.vstack([upper, lower, upper[:1]])


def _scenario_values(scenario: Any) -> tuple[dict[str, Any], list[dict[str, Any]], dict[str, Any]]:
    """(ship, seabeds, structure) parameter dicts of a scenario (empty when not known)."""
    if scenario is None:
        return {}, [], {}
    ship = dict(getattr(scenario, "ship", {}) or {})
    seabeds = []
    structure: dict[str, Any] = {}
    for spec in getattr(scenario, "fmus", []):
        complete = dict(getattr(spec, "complete", {}) or {})
        if "rock_north" in complete or "seabed_type" in complete:
            seabeds.append(complete)
        if spec.role == "structure":
            structure = complete
    return ship, seabeds, structure


def plot_results(
    ts: TimeSeries,
    out_dir: Path | str,
    *,
    scenario: Any = None,
    summary: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Write the four PNG plots into ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    ship_p, seabeds, structure_p = _scenario_values(scenario)
    ship = _instance_with(ts, "kinetic_energy")
    seabed = _instance_with(ts, "clearance")
    structure = _instance_with(ts, "dissipated_energy")
    contacts = _contacts(ts, scenario, seabed, structure)
    several = len(contacts) > 1
    t = ts.time
    written: list[Path] = []
    length_pp = float(ship_p.get("length_pp", 174.0))
    breadth = float(ship_p.get("breadth", 32.2))
    outline = hull_outline(length_pp, breadth)

    # --- track --------------------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(7, 7))
    north, east, yaw = (_col(ts, ship, k) for k in ("north", "east", "yaw"))
    if north is not None and east is not None:
        ax.plot(east, north, "b-", lw=1.5, label="body origin track")
        for k, style, label in ((0, "k--", "hull at start"), (-1, "k-", "hull at end")):
            psi = float(yaw[k]) if yaw is not None else 0.0
            c, s = math.cos(psi), math.sin(psi)
            xn = north[k] + c * outline[:, 0] - s * outline[:, 1]
            ye = east[k] + s * outline[:, 0] + c * outline[:, 1]
            ax.plot(ye, xn, style, lw=0.8, label=label)
    rocks = [sb for sb in seabeds if sb.get("seabed_type", "rock") == "rock" and "rock_north" in sb]
    for i, sb in enumerate(rocks):
        ax.plot(sb.get("rock_east", 0.0), sb["rock_north"], "r^", ms=10)
        ax.annotate(
            "rock" if len(rocks) == 1 else f"rock {i + 1}",
            (sb.get("rock_east", 0.0), sb["rock_north"]),
            textcoords="offset points",
            xytext=(6, 4),
            fontsize=8,
            color="r",
        )
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    ax.set_title("Track in plan view")
    fig.tight_layout()
    written.append(_save(fig, out / "track.png"))
    plt.close(fig)

    # --- penetration and forces ------------------------------------------------------------
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    if seabed not in {bed for bed, _, _ in contacts}:  # a soft bed under rocks
        furrow = _col(ts, seabed, "penetration")
        if furrow is not None:
            axes[0].plot(t, furrow, "k-", lw=0.8, label="soil penetration (furrow depth)")
    for rock_bed, rock_structure, name in contacts:
        tag = f" ({name})" if several else ""
        rock_pen = _col(ts, rock_bed, "penetration")
        if rock_pen is not None:
            axes[0].plot(t, rock_pen, label="penetration" + tag)
        clear = _col(ts, rock_bed, "clearance")
        if clear is not None:
            # the reporting cap (no hull above the rock tip) is not a distance: leave it out
            shown = np.where(np.asarray(clear) >= CLEARANCE_NO_HULL, np.nan, clear)
            axes[0].plot(t, shown, "--", label="clearance (hull above the rock tip)" + tag)
        mp = _col(ts, rock_structure, "max_penetration")
        if mp is not None:
            axes[0].plot(t, mp, ":", label="max penetration" + tag)
        for c in "xyz":
            f = _col(ts, rock_structure, f"contact_force_{c}")
            if f is not None:
                axes[1].plot(t, f / 1e6, label=f"contact force {c}" + tag)
    axes[0].set_ylabel("[m]")
    for c in "xyz":
        f = _col(ts, seabed, f"soil_force_{c}")
        if f is not None and np.any(f):
            axes[2].plot(t, f / 1e6, label=f"soil force {c}")
    axes[1].set_ylabel("contact force [MN]\n(body frame)")
    axes[2].set_ylabel("soil force [MN]\n(body frame)")
    if not axes[2].get_legend_handles_labels()[0]:
        axes[2].text(
            0.5,
            0.5,
            "no soil reaction (rock or no soil contact)",
            ha="center",
            va="center",
            transform=axes[2].transAxes,
            color="0.4",
        )
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(loc="best", fontsize=8)
    axes[0].set_title("Penetration and forces")
    fig.tight_layout()
    written.append(_save(fig, out / "penetration_forces.png"))
    plt.close(fig)

    # --- energy ----------------------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(8, 5))
    zero = np.zeros(len(t))

    def e(inst: str | None, port: str) -> np.ndarray:
        x = _col(ts, inst, port)
        return zero if x is None else x

    ke, pe = e(ship, "kinetic_energy"), e(ship, "potential_energy")
    sinks = [
        ("kinetic", ke),
        ("potential", pe),
        ("hydrodynamic damping", e(ship, "hydrodynamic_dissipation")),
        ("structural (plastic + fracture)", _sum(ts, "dissipated_energy", zero)),
        ("friction", _sum(ts, "friction_energy", zero)),
        ("soil work", _sum(ts, "soil_work", zero)),
    ]
    sinks = [(n, v) for n, v in sinks if np.any(v)]
    if sinks:
        ax.stackplot(t, *[v / 1e6 for _, v in sinks], labels=[n for n, _ in sinks], alpha=0.8)
    energy_in = ke[0] + pe[0] + e(ship, "propulsion_work")
    ax.plot(t, energy_in / 1e6, "k--", lw=1.2, label="initial KE + PE + propulsion work")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [MJ]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    title = "Energy partition"
    if summary and summary.get("energy_balance_error") is not None:
        title += f" (balance error {100 * float(summary['energy_balance_error']):.2f} %)"
    ax.set_title(title)
    fig.tight_layout()
    written.append(_save(fig, out / "energy.png"))
    plt.close(fig)

    # --- damage footprint -----------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.plot(outline[:, 0], outline[:, 1], "k-", lw=1.0, label="hull outline (waterline)")
    girders = structure_p.get("girder_positions", "")
    if isinstance(girders, str) and girders.strip():
        for j, y in enumerate(float(g) for g in girders.replace(",", " ").split()):
            ax.axhline(y, color="0.6", lw=0.6, ls="--", label="girders" if j == 0 else None)
    colours = ("r", "tab:orange", "m", "tab:brown", "c", "y", "tab:olive", "tab:pink")
    for k, (rock_bed, rock_structure, name) in enumerate(contacts):
        colour = colours[k % len(colours)]
        tag = f"{name}: " if several else ""
        cx, cy = _col(ts, rock_bed, "contact_point_x"), _col(ts, rock_bed, "contact_point_y")
        contact = _col(ts, rock_bed, "in_contact")
        rock_pen = _col(ts, rock_bed, "penetration")
        if cx is None or cy is None:
            continue
        if contact is not None:
            mask = contact > 0.5
        else:
            mask = rock_pen > 0 if rock_pen is not None else None
        if mask is None or not np.any(mask):
            continue
        ax.plot(cx[mask], cy[mask], ".", color=colour, ms=2, label=tag + "contact point history")
        width = _col(ts, rock_structure, "damage_width")
        length = _col(ts, rock_structure, "damage_length")
        if width is not None and length is not None and width[-1] > 0:
            order = np.argsort(cx[mask], kind="stable")
            xs, ys = cx[mask][order], cy[mask][order]
            half = 0.5 * float(width[-1])
            ax.fill_between(
                xs,
                ys - half,
                ys + half,
                color=colour,
                alpha=0.3,
                label=f"{tag}damage {length[-1]:.1f} m long, {width[-1]:.2f} m wide",
            )
    ax.set_xlabel("body x (forward) [m]")
    ax.set_ylabel("body y (starboard) [m]")
    ax.invert_yaxis()  # starboard down when looking from above with the bow to the right
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Damage footprint on the hull bottom (plan view from above)")
    fig.tight_layout()
    written.append(_save(fig, out / "damage.png"))
    plt.close(fig)
    return written
