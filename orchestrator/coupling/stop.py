"""Requests to stop a run at the next macro step, set by signal handlers (``groundsim``'s
SIGINT and SIGTERM): the master and the direct mode check them between steps, so a run is
never interrupted inside an FMU's code, keeps every row it computed, and ends marked
``"interrupted"``."""

from __future__ import annotations

import signal

#: the signal numbers received since the process started (empty: no stop requested)
REQUESTS: list[int] = []


def request_stop(signum: int) -> None:
    REQUESTS.append(signum)


def stop_requested() -> bool:
    return bool(REQUESTS)


def reason() -> str:
    """What asked the run to stop, for its record: the first signal's name, or "the user"
    (a KeyboardInterrupt without a signal handler, e.g. Ctrl-C in a Python session)."""
    if not REQUESTS:
        return "the user"
    try:
        return signal.Signals(REQUESTS[0]).name
    except ValueError:
        return f"signal {REQUESTS[0]}"
