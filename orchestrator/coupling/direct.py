"""Direct mode: the same physics modules as the FMUs, in-process, without FMI.

Two couplings (``[master] direct_coupling``):

- ``"every_stage"`` (the default): no macro step. The seabed and the structure are evaluated
  inside the ship's RK4 integrator at every stage (``ShipModel.advance`` with a loads
  callable), and their path-dependent state (damage, soil loading history) is committed after
  every accepted internal sub-step. This is the reference for the co-simulation's coupling
  error (it has only the integrator's error, controlled by the ship's ``max_internal_step``),
  not a copy of the macro-step scheme; it evaluates the contact four times per sub-step, so
  on soft beds it is the slow path (docs/performance.md).
- ``"macro_step"``: the co-simulation's Gauss-Seidel scheme at the scenario's macro step,
  called in-process: the ship advances over the step under the loads of the step's start,
  then the seabed commits the new pose, then the structure. It makes the same calls with the
  same numbers as the FMUs do under the master's ``gauss-seidel`` algorithm, so it gives the
  same results bit for bit (tested), without the FMI layer's cost.

The recorded columns carry the same names as the co-simulation's ("<instance>.<port>"), so
summaries, plots and comparisons treat both alike.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from groundsim.fmus import model_cards
from groundsim.fmus.common.variables import Variable, check_parameters
from groundsim.fmus.seabed.model import outputs_by_name
from groundsim.fmus.ship_dynamics import model as ship_physics
from groundsim.orchestrator.coupling import stop
from groundsim.orchestrator.results.run_result import (
    COMPLETE,
    INCOMPLETE,
    INTERRUPTED,
    RunResult,
    TimeSeries,
)

_ZERO3 = (0.0, 0.0, 0.0)


class DirectModeError(ValueError):
    """A scenario the direct mode cannot run as written (refused before it starts)."""


def _physics(model: str) -> tuple[type, tuple[Variable, ...]]:
    """(physics class, VARIABLES) of a groundsim model, from its model card."""
    card = model_cards().get(model)
    if card is None:
        raise KeyError(f"direct mode knows the models {', '.join(model_cards())}, not {model!r}")
    return card.physics_class(), card.variables()


def output_names(variables: tuple[Variable, ...]) -> list[str]:
    return [v.name for v in variables if v.causality == "output"]


@dataclass
class Contact:
    """A further rock's seabed and structure (``[[seabed.rock]]`` beyond the first): it feeds
    the ship's contact slot of its number."""

    seabed: Any
    structure: Any
    seabed_name: str
    structure_name: str


@dataclass
class DirectSystem:
    """The three physics models wired as docs/ports.md section 4 shows, without FMI;
    ``contacts``: the further rocks' seabed-structure pairs (``coupling.contact_groups``)."""

    ship: Any
    seabed: Any
    structure: Any | None
    instance_names: tuple[str, str, str | None] = ("ShipDynamics", "Seabed", "BottomStructure")
    contacts: list[Contact] = field(default_factory=list)

    @classmethod
    def from_parameters(
        cls,
        ship: Mapping[str, Any],
        seabed: Mapping[str, Any],
        structure: Mapping[str, Any] | None,
        structure_kind: str | None = "BottomStructure",
        instance_names: tuple[str, str, str | None] | None = None,
    ) -> DirectSystem:
        """Check every parameter with the FMUs' own specs, then build the models."""
        _, ship_variables = _physics("ShipDynamics")
        seabed_class, seabed_variables = _physics("Seabed")
        # ship_model: with its hydrodynamic database where hydrodynamics = "potential_flow"
        ship_model = ship_physics.ship_model(check_parameters(ship_variables, ship))
        seabed_model = seabed_class(check_parameters(seabed_variables, seabed))
        structure_model = None
        if structure_kind is not None and structure is not None:
            card = model_cards().get(structure_kind)
            if card is None or card.role != "structure":
                structures = [n for n, c in model_cards().items() if c.role == "structure"]
                raise KeyError(
                    f"direct mode knows the structures {', '.join(structures)}, "
                    f"not {structure_kind!r}"
                )
            model_class, variables = _physics(structure_kind)
            structure_model = model_class(check_parameters(variables, structure))
        names = instance_names or (
            "ShipDynamics",
            "Seabed",
            structure_kind if structure_model is not None else None,
        )
        return cls(ship_model, seabed_model, structure_model, names)

    # --- coupling, evaluated at every RK stage ---------------------------------------------
    def loads(self, eta: np.ndarray, nu: np.ndarray) -> tuple:
        s = self.seabed.evaluate(eta, nu)
        force = _ZERO3
        if self.structure is not None:
            force = self.structure.force(s.penetration, s.contact_point, s.contact_velocity)
        if not self.contacts:
            return force, s.contact_point, s.soil_force, s.soil_moment
        pairs = []
        for c in self.contacts:
            r = c.seabed.evaluate(eta, nu)
            f = c.structure.force(r.penetration, r.contact_point, r.contact_velocity)
            pairs.append((f, r.contact_point))
        return slot_loads(self.structure is not None, force, s, pairs)

    def commit(self, eta: np.ndarray, nu: np.ndarray, h: float) -> None:
        s = self.seabed.commit(eta, nu, h)  # outputs at the accepted end-of-step pose
        if self.structure is not None:
            self.structure.update(s.penetration, s.contact_point, s.contact_velocity, h)
        for c in self.contacts:
            r = c.seabed.commit(eta, nu, h)
            c.structure.update(r.penetration, r.contact_point, r.contact_velocity, h)

    def start(self) -> None:
        """Begin the seabeds' history at the initial pose (as the FMU does at initialisation)."""
        self.seabed.start(self.ship.eta, self.ship.nu)
        for c in self.contacts:
            c.seabed.start(self.ship.eta, self.ship.nu)

    # --- recording -------------------------------------------------------------------------
    def output_values(
        self, seabed: Any | None = None, further_outputs: list[Any] | None = None
    ) -> dict[str, float]:
        """Every output by column name; ``seabed`` (and ``further_outputs``, the further
        rocks' seabeds): the outputs of their last commit (the FMUs' outputs), else they are
        evaluated at the ship's pose."""
        ship_name, seabed_name, structure_name = self.instance_names
        values = {f"{ship_name}.{k}": float(v) for k, v in self.ship.outputs().items()}
        if seabed is not None:
            seabed_out = outputs_by_name(seabed, self.seabed.soil_work, self.seabed.damping)
        else:
            seabed_out = self.seabed.outputs(self.ship.eta, self.ship.nu)
        values.update({f"{seabed_name}.{k}": float(v) for k, v in seabed_out.items()})
        if self.structure is not None:
            values.update(
                {f"{structure_name}.{k}": float(v) for k, v in self.structure.outputs().items()}
            )
        for i, c in enumerate(self.contacts):
            if further_outputs is not None:
                out = outputs_by_name(further_outputs[i], c.seabed.soil_work, c.seabed.damping)
            else:
                out = c.seabed.outputs(self.ship.eta, self.ship.nu)
            values.update({f"{c.seabed_name}.{k}": float(v) for k, v in out.items()})
            values.update(
                {f"{c.structure_name}.{k}": float(v) for k, v in c.structure.outputs().items()}
            )
        return values


def slot_loads(has_structure: bool, force: Any, bed: Any, pairs: list[tuple[Any, Any]]) -> tuple:
    """The ship's loads with further contacts, slot by slot as the FMUs are wired: a rock bed's
    own seabed and structure take slot 1 and ``pairs`` (force, point) slots 2..; under a soft
    bed (no structure of its own) the first pair takes slot 1 and the bed gives the soil
    reaction only."""
    if not has_structure:
        force, point = pairs[0]
        pairs = pairs[1:]
    else:
        point = bed.contact_point
    first = (
        tuple(float(x) for x in force),
        tuple(float(x) for x in point),
        tuple(float(x) for x in bed.soil_force),
        tuple(float(x) for x in bed.soil_moment),
    )
    more = further_contacts(pairs)
    return (*first, more) if more else first


def further_contacts(pairs: list[tuple[Any, Any]]) -> list[tuple[tuple, tuple]]:
    """The ship's further-contact loads from (force, point) pairs, as its FMU reads its
    contact slots: a slot whose force is zero is skipped (so both give the same sums)."""
    out = []
    for force, point in pairs:
        fx, fy, fz = (float(x) for x in force)
        if fx or fy or fz:
            out.append(((fx, fy, fz), tuple(float(x) for x in point)))
    return out


def _drive(
    first: Mapping[str, float],
    n_steps: int,
    h: float,
    every: int,
    advance: Callable[[float], None],
    record: Callable[[], Mapping[str, float]],
    progress: Callable[[float], None] | None,
) -> tuple[np.ndarray, dict[str, np.ndarray], str, str | None]:
    """The recording loop of both couplings: ``advance(t)`` steps from t to t + ``h``; every
    ``every``-th step ``record()`` gives a row. On a failure midway (status "incomplete") or a
    stop request (status "interrupted") the rows computed so far are returned with the error
    message, so nothing is lost. Returns (time, columns, status, error or None)."""
    names = list(first)
    data = np.full((n_steps // every + 1, len(names)), np.nan)
    data[0] = [first[n] for n in names]
    rows, status, error = 1, COMPLETE, None
    for n in range(n_steps):
        t = n * h
        if stop.REQUESTS:  # a signal asked to stop: keep the rows computed so far
            status, error = INTERRUPTED, f"interrupted by {stop.reason()} at t = {t:g} s"
            break
        try:
            advance(t)
            if (n + 1) % every:
                continue
            values = record()
            row = [values[k] for k in names]
            if not all(math.isfinite(x) for x in row):
                raise FloatingPointError(f"non-finite output at t = {t + h:g} s")
        except Exception as exc:  # keep what was computed, report the failure
            status, error = INCOMPLETE, f"direct mode failed at t = {t:g} s: {exc}"
            break
        data[rows] = row
        rows += 1
        if progress is not None:
            progress((n + 1) * h)
    time = np.arange(rows) * (every * h)
    return time, {k: data[:rows, i] for i, k in enumerate(names)}, status, error


def simulate(
    system: DirectSystem,
    end_time: float,
    output_interval: float,
    controls: Callable[[float], tuple[float, float]],
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, dict[str, np.ndarray], str, str | None]:
    """Integrate to ``end_time`` with the every-stage coupling; returns (time, columns,
    status, error or None), as ``_drive``. ``controls(t) -> (rudder_angle, thrust_ratio)`` is
    held over each output interval."""
    h = float(output_interval)

    def advance(t: float) -> None:
        rudder, thrust = controls(t)
        system.ship.advance(h, rudder, thrust, system.loads, system.commit)

    system.start()
    n_out = int(round(end_time / h))
    return _drive(system.output_values(), n_out, h, 1, advance, system.output_values, progress)


def simulate_macro_step(
    system: DirectSystem,
    end_time: float,
    macro_step: float,
    output_interval: float,
    controls: Callable[[float], tuple[float, float]],
    progress: Callable[[float], None] | None = None,
) -> tuple[np.ndarray, dict[str, np.ndarray], str, str | None]:
    """The master's Gauss-Seidel loop (ship, then seabed, then structure) with the physics
    called directly; returns what ``simulate`` returns. ``controls(t)`` is taken at the start
    of every macro step, as the master evaluates its tables."""
    h = float(macro_step)
    ship, seabed, structure = system.ship, system.seabed, system.structure
    # initialisation as the master's initial sweep: the seabed starts its history at the
    # initial pose, the structure takes the seabed's outputs there (direct feedthrough)
    s = seabed.start(ship.eta, ship.nu)
    force: Any = _ZERO3
    if structure is not None:
        force = structure.force(s.penetration, s.contact_point, s.contact_velocity)
    contacts = system.contacts
    further = [c.seabed.start(ship.eta, ship.nu) for c in contacts]
    further_force = [
        c.structure.force(r.penetration, r.contact_point, r.contact_velocity)
        for c, r in zip(contacts, further)
    ]

    def advance(t: float) -> None:
        nonlocal s, force
        rudder, thrust = controls(t)
        if contacts:
            pairs = [(f, r.contact_point) for f, r in zip(further_force, further)]
            loads = slot_loads(structure is not None, force, s, pairs)
        else:
            loads = (
                tuple(float(x) for x in force),
                tuple(float(x) for x in s.contact_point),
                tuple(float(x) for x in s.soil_force),
                tuple(float(x) for x in s.soil_moment),
            )
        # a soft bed's damping matrix, as the FMI wiring passes it (zero: the loads are held)
        damping = seabed.damping if seabed.damping.any() else None
        ship.advance(h, rudder, thrust, loads, damping=damping)
        s = seabed.commit(ship.eta, ship.nu, h)
        if structure is not None:
            force = structure.force(s.penetration, s.contact_point, s.contact_velocity)
            structure.update(s.penetration, s.contact_point, s.contact_velocity, h)
        for i, c in enumerate(contacts):
            r = further[i] = c.seabed.commit(ship.eta, ship.nu, h)
            further_force[i] = c.structure.force(r.penetration, r.contact_point, r.contact_velocity)
            c.structure.update(r.penetration, r.contact_point, r.contact_velocity, h)

    n_steps = int(round(end_time / h))
    every = int(round(output_interval / h))
    return _drive(
        system.output_values(s, further),
        n_steps,
        h,
        every,
        advance,
        lambda: system.output_values(s, further),
        progress,
    )


def _control_function(controls: Mapping[str, Any]) -> Callable[[float], tuple[float, float]]:
    """``controls(t) -> (rudder_angle, thrust_ratio)`` from the scenario's [controls]
    (a constant, or a (times, values) table interpolated linearly as the master does)."""

    def value(key: str, default: float) -> Callable[[float], float]:
        spec = controls.get(key, default)
        if isinstance(spec, tuple):
            times, values = np.asarray(spec[0], float), np.asarray(spec[1], float)
            return lambda t: float(np.interp(t, times, values))
        return lambda t, x=float(spec): x

    rudder, thrust = value("rudder_angle", 0.0), value("thrust_ratio", 1.0)
    return lambda t: (rudder(t), thrust(t))


def run_direct(scenario: Any, progress: Callable[..., None] | None = None) -> Any:
    """Run a validated ``orchestrator.scenario.Scenario`` in direct mode -> ``RunResult``.

    Uses the scenario's ship, seabed and structure parameters (already complete and checked)
    and its end time and output interval; with ``[master] direct_coupling = "every_stage"``
    the integration step is the ship's ``max_internal_step``, not the macro step, with
    ``"macro_step"`` the master's Gauss-Seidel loop at the macro step (module docstring).
    """
    import time as _time

    wall = _time.perf_counter()
    ship, seabed, structure = (scenario.role(r) for r in ("ship", "seabed", "structure"))
    if ship is None or seabed is None:
        raise DirectModeError("direct mode needs a [ship] and a [seabed]")
    extra = [s.name for s in scenario.fmus if s.role is None]
    if extra:
        raise DirectModeError(
            "direct mode runs one ship, seabed and structure (docs/ports.md section 4) only; "
            f"this scenario adds {', '.join(extra)}: run it through FMI"
        )
    changed = [f"adds {c}" for c in scenario.add_connections] + [
        f"removes {c}" for c in scenario.remove_connections
    ]
    if changed or not scenario.default_wiring:
        raise DirectModeError(
            "direct mode couples the models as the default wiring does (docs/ports.md section "
            "4); this scenario changes the connections ("
            + ("; ".join(changed) or "no default wiring")
            + "): run it through FMI"
        )
    m = scenario.master
    default_order = [s.name for s in (ship, seabed, structure) if s is not None]
    if m.direct_coupling == "macro_step" and m.order is not None and m.order != default_order:
        raise DirectModeError(
            f"direct_coupling = 'macro_step' runs the order {' -> '.join(default_order)}; "
            f"this scenario's [master] order is {' -> '.join(m.order)}: run it through FMI"
        )
    for spec in (ship, seabed, structure):
        if spec is not None and spec.fmu_path is not None:
            raise DirectModeError(
                f"direct mode needs groundsim's own models; {spec.name} is a foreign FMU "
                f"({spec.fmu_path}): run it through FMI"
            )
    rocks = list(getattr(scenario, "rocks", []))
    if rocks and m.order is not None:
        raise DirectModeError(
            "direct mode runs several rocks in the default order; this scenario gives a "
            f"[master] order ({' -> '.join(m.order)}): run it through FMI"
        )
    own_structure = structure
    if rocks and rocks[0].seabed != seabed.name:
        own_structure = None  # a soft bed under rocks: the first rock takes slot 1
    system = DirectSystem.from_parameters(
        ship.complete,
        seabed.complete,
        own_structure.complete if own_structure is not None else None,
        own_structure.model if own_structure is not None else None,
        (ship.name, seabed.name, own_structure.name if own_structure is not None else None),
    )
    for rock in rocks:
        if rock.seabed == seabed.name:
            continue
        rock_seabed, rock_structure = (
            scenario.instance(rock.seabed),
            scenario.instance(rock.structure),
        )
        if rock_structure.fmu_path is not None:
            raise DirectModeError(
                f"direct mode needs groundsim's own models; {rock_structure.name} is a foreign "
                f"FMU ({rock_structure.fmu_path}): run it through FMI"
            )
        pair = DirectSystem.from_parameters(
            ship.complete, rock_seabed.complete, rock_structure.complete, rock_structure.model
        )
        system.contacts.append(
            Contact(pair.seabed, pair.structure, rock_seabed.name, rock_structure.name)
        )
    report = None
    if progress is not None:
        report = lambda t: progress(t, m.end_time)  # noqa: E731
    controls = _control_function(scenario.controls)
    if m.direct_coupling == "macro_step":
        time, columns, status, error = simulate_macro_step(
            system, m.end_time, m.macro_step, m.output_interval, controls, report
        )
    else:
        time, columns, status, error = simulate(
            system, m.end_time, m.output_interval, controls, report
        )
    if rocks:  # the co-simulation's column order: instances as the scenario declares them
        rank = {spec.name: i for i, spec in enumerate(scenario.fmus)}
        columns = dict(sorted(columns.items(), key=lambda item: rank[item[0].partition(".")[0]]))
    return RunResult(
        timeseries=TimeSeries(time, columns),
        status=status,
        error=error,
        wall_time=_time.perf_counter() - wall,
        algorithm="direct",
        macro_step=m.macro_step,
        end_time=m.end_time,
        mode="direct",
    )
