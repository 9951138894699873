"""Test-only case runner for the sweep tests where the physics is not the point.

``stub_runner(scenario, direct=...)`` returns a ``RunResult`` whose summary is a closed-form
function of the scenario's speed, rock offset and rock depth, so expected values are known.
Special speeds trigger the failure paths:

- ``ship.initial_surge_velocity == 6.5``: an incomplete run with an FMU-like error;
- ``ship.initial_surge_velocity == 6.75``: the process exits at once (a dying worker);
- ``ship.initial_surge_velocity == 6.25`` with ``GROUNDSIM_STUB_HANG`` set: the run goes on
  until a stop is requested (``coupling.stop``, what the master checks between steps).

A run with a stop requested (at its start, or while it hangs) ends as the master's does:
status "interrupted", or, with ``GROUNDSIM_STUB_HANG=incomplete``, as older masters reported
it: "incomplete" with an error that starts "interrupted".

Environment: ``GROUNDSIM_STUB_LOG`` (a file: one JSON line of inputs appended per call, from
any process, when the call starts), ``GROUNDSIM_STUB_SLEEP`` (seconds to sleep per call).
"""

from __future__ import annotations

import json
import os
import time
from typing import Any

import numpy as np
from groundsim.orchestrator.coupling import stop
from groundsim.orchestrator.results.run_result import (
    COMPLETE,
    INCOMPLETE,
    INTERRUPTED,
    RunResult,
    TimeSeries,
)

FAIL_SPEED = 6.5
DIE_SPEED = 6.75
HANG_SPEED = 6.25
#: a hanging case gives up waiting for its stop after this long (a test that never signals)
HANG_LIMIT_S = 120.0


def expected_summary(speed: float, east: float, depth: float) -> dict[str, Any]:
    overlap = max(0.0, 16.1 - abs(east))  # half breadth of the reference ship
    return {
        "damage_length": 10.0 * speed * overlap / 16.1,
        "damage_width": 0.5 * overlap,
        "max_penetration": max(0.0, 11.0 - depth),
        "dissipated_energy": 1e6 * speed**2 * overlap,
        "inner_bottom_breached": depth < 9.0,
    }


def stub_runner(scenario: Any, *, direct: bool = False) -> RunResult:
    speed = float(scenario.ship["initial_surge_velocity"])
    east = float(scenario.seabed["rock_east"])
    depth = float(scenario.seabed["rock_depth"])
    log = os.environ.get("GROUNDSIM_STUB_LOG")
    if log:
        with open(log, "a", encoding="utf-8") as f:
            f.write(json.dumps([speed, east, depth, os.getpid()]) + "\n")
    delay = float(os.environ.get("GROUNDSIM_STUB_SLEEP", "0") or 0)
    if delay:
        time.sleep(delay)
    if speed == DIE_SPEED:
        os._exit(3)
    hang = os.environ.get("GROUNDSIM_STUB_HANG")
    # like the master, which looks at the stop request before every step, the first included
    if stop.stop_requested() or (speed == HANG_SPEED and hang and _wait_for_stop()):
        t = np.linspace(0.0, 0.5, 2)
        return RunResult(
            timeseries=TimeSeries(t, {"Stub.speed": np.full(2, speed)}),
            status=INCOMPLETE if hang == "incomplete" else INTERRUPTED,
            error=f"interrupted by {stop.reason()} at t = 0.5 s",
            mode="direct" if direct else "fmi",
        )
    t = np.linspace(0.0, 1.0, 3)
    ts = TimeSeries(t, {"Stub.speed": np.full(3, speed)}, {"Stub.speed": "m/s"})
    if speed == FAIL_SPEED:
        return RunResult(
            timeseries=TimeSeries(t[:2], {"Stub.speed": np.full(2, speed)}),
            status=INCOMPLETE,
            error="FMU Seabed: fmi2DoStep failed (error) at t = 0.5 s: stub failure",
            mode="direct" if direct else "fmi",
        )
    return RunResult(
        timeseries=ts,
        status=COMPLETE,
        summary=expected_summary(speed, east, depth),
        mode="direct" if direct else "fmi",
    )


def _wait_for_stop() -> bool:
    """Step until a stop is requested, like the master; False if none came in time."""
    end = time.monotonic() + HANG_LIMIT_S
    while time.monotonic() < end:
        if stop.stop_requested():
            return True
        time.sleep(0.01)
    return False


def fmu_cache_sizes() -> tuple[int, int]:
    """(cached masters, extracted FMU files) of this process (run on Dask workers)."""
    from groundsim.orchestrator.coupling.master import _FILES
    from groundsim.orchestrator.run import _MASTERS

    return len(_MASTERS), len(_FILES)
