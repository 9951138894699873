"""Co-simulation (coupling) algorithms behind one small interface.

An algorithm advances the coupled system over one macro step ``[t, t + h]`` using the
system's per-instance primitives (``set_inputs``, ``do_step``, ``get_outputs``, ``get_state``,
``set_state``, ``free_state``, each one batched FMI call) in ``system.order``.
``get_outputs`` reads the outputs that feed a connection; the master reads the others
itself before it records a row. A new algorithm
is a new subclass of ``CouplingAlgorithm`` registered in ``ALGORITHMS``.

- ``GaussSeidel``: in execution order, each instance takes its inputs from the newest outputs
  (for the groundsim loop: ship with the structure's and seabed's outputs at t, then seabed
  with the ship's at t + h, then structure with the seabed's at t + h). First order in h.
- ``Jacobi``: every instance takes its inputs from the outputs at t, then all step, then all
  outputs are read. First order in h, parallel in principle, usually a larger error.
- ``IterativeGaussSeidel``: saves every FMU's state at t, runs a Gauss-Seidel sweep, and while
  the coupling signals (every connected output) changed more than ``atol + rtol*|value|``
  between two sweeps, rolls all FMUs back to t and sweeps again. From the second sweep on, an
  FMU that integrates its inputs over the step (no output depends directly on an input, as
  its modelDescription declares: the ship) holds the mean of its sources' values at t and
  their newest values at t + h (``input_rule="trapezoidal"``, the default: the converged step
  is the trapezoidal rule in the coupling, second order in h); FMUs with direct feedthrough
  take the newest values, which belong to t + h. ``input_rule="end"`` holds the newest values
  for every FMU (the implicit-Euler fixed point, first order). Stops at ``max_iterations``
  sweeps (the step is then counted in ``stats()['unconverged_steps']``). States are freed
  every step.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np


def integrates_inputs(instance: Any) -> bool:
    """Whether no output of ``instance`` depends directly on an input (its modelDescription
    lists ``dependencies=""`` for every output): it integrates its inputs over a step."""
    outputs = instance.file.model_description.outputs
    return bool(outputs) and all(
        u.dependencies is not None and len(u.dependencies) == 0 for u in outputs
    )


class CouplingAlgorithm(ABC):
    """Advances a coupled system over one macro step."""

    #: name used in scenarios and the CLI
    name: str = ""
    #: whether the algorithm needs fmi2Get/SetFMUstate
    needs_fmu_state: bool = False

    def setup(self, system: Any) -> None:  # noqa: B027 - optional hook
        """Called once per run after initialisation."""

    @abstractmethod
    def step(self, system: Any, t: float, h: float) -> None:
        """Advance every instance from ``t`` to ``t + h`` and leave their outputs read."""

    def stats(self) -> dict[str, Any]:
        return {}


class GaussSeidel(CouplingAlgorithm):
    name = "gauss-seidel"

    def step(self, system: Any, t: float, h: float) -> None:
        for inst in system.order:
            inst.set_inputs()
            inst.do_step(t, h)
            inst.get_outputs()


class Jacobi(CouplingAlgorithm):
    name = "jacobi"

    def step(self, system: Any, t: float, h: float) -> None:
        order = system.order
        for inst in order:
            inst.set_inputs()
        for inst in order:
            inst.do_step(t, h)
        for inst in order:
            inst.get_outputs()


class IterativeGaussSeidel(CouplingAlgorithm):
    name = "iterative-gauss-seidel"
    needs_fmu_state = True

    def __init__(
        self,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_iterations: int = 10,
        input_rule: str = "trapezoidal",
    ) -> None:
        if input_rule not in ("trapezoidal", "end"):
            raise ValueError(
                f"input_rule = {input_rule!r} is invalid: allowed 'trapezoidal' or 'end'"
            )
        self.input_rule = input_rule
        self._integrating: tuple[bool, ...] | None = None
        self._buffers: tuple[np.ndarray, np.ndarray] | None = None
        if not rtol >= 0.0 or not atol >= 0.0 or rtol + atol <= 0.0:
            raise ValueError(
                f"iteration tolerances rtol = {rtol!r}, atol = {atol!r} are invalid: "
                "allowed rtol >= 0, atol >= 0, not both 0"
            )
        if int(max_iterations) != max_iterations or max_iterations < 1:
            raise ValueError(
                f"max_iterations = {max_iterations!r} is invalid: allowed an integer >= 1"
            )
        self.rtol = float(rtol)
        self.atol = float(atol)
        self.max_iterations = int(max_iterations)
        self.setup(None)

    def setup(self, system: Any) -> None:
        self.iterations = 0
        self.steps = 0
        self.unconverged = 0
        self.worst_iterations = 0

    def _integrates(self, system: Any) -> tuple[bool, ...]:
        if self._integrating is None or len(self._integrating) != len(system.order):
            rule = self.input_rule == "trapezoidal"
            self._integrating = tuple(rule and integrates_inputs(i) for i in system.order)
        return self._integrating

    def step(self, system: Any, t: float, h: float) -> None:
        order = system.order
        integrating = self._integrates(system)
        states: list[Any] = []
        start = newest = None
        if any(integrating):
            # two buffers reused across steps: the signals at t, and the newest during a blend
            n = len(system.real_signals)
            if self._buffers is None or len(self._buffers[0]) != n:
                self._buffers = (np.empty(n), np.empty(n))
            start, newest = self._buffers
            np.copyto(start, system.real_signals)
        try:
            for inst in order:
                states.append(inst.get_state())
            previous: tuple[np.ndarray, np.ndarray] | None = None
            k = 0
            converged = False
            while k < self.max_iterations:
                if k:
                    for inst, state in zip(order, states):
                        inst.set_state(state)
                for inst, mean_inputs in zip(order, integrating):
                    if k and mean_inputs:
                        # the inputs are gathered from the signal buffer in place: blend it
                        # to the mean of t and t + h for this FMU only, then put it back
                        signals = system.real_signals
                        np.copyto(newest, signals)
                        signals += start
                        signals *= 0.5
                        inst.set_inputs()
                        signals[:] = newest
                    else:
                        inst.set_inputs()
                    inst.do_step(t, h, False)
                    inst.get_outputs()
                k += 1
                current = system.coupling_values()
                if previous is not None:
                    real, ints = current
                    if np.all(
                        np.abs(real - previous[0]) <= self.atol + self.rtol * np.abs(real)
                    ) and np.array_equal(ints, previous[1]):
                        converged = True
                        break
                previous = current
        finally:
            for inst, state in zip(order, states):
                inst.free_state(state)
        self.steps += 1
        self.iterations += k
        self.worst_iterations = max(self.worst_iterations, k)
        if not converged and self.max_iterations > 1:
            self.unconverged += 1

    def stats(self) -> dict[str, Any]:
        return {
            "input_rule": self.input_rule,
            "iterations_mean": self.iterations / self.steps if self.steps else 0.0,
            "iterations_max": self.worst_iterations,
            "unconverged_steps": self.unconverged,
            "rtol": self.rtol,
            "atol": self.atol,
            "max_iterations": self.max_iterations,
        }


ALGORITHMS: dict[str, type[CouplingAlgorithm]] = {
    cls.name: cls for cls in (GaussSeidel, Jacobi, IterativeGaussSeidel)
}


def algorithm_key(name: str) -> str:
    """The registry key of an algorithm name as users write it (case, ``_`` for ``-``)."""
    return name.strip().lower().replace("_", "-")


def make_algorithm(name: str, **options: Any) -> CouplingAlgorithm:
    """The algorithm called ``name`` (see ``ALGORITHMS``) with its options."""
    key = algorithm_key(name)
    if key not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}: allowed {', '.join(ALGORITHMS)}")
    cls = ALGORITHMS[key]
    if options and cls is not IterativeGaussSeidel:
        options = {}  # tolerance options only concern the iterative algorithm
    return cls(**options)
