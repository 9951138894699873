"""Dask worker plugin of the sweeps (kept apart so that importing ``orchestrator.sweep_runner``,
which every ``groundsim`` command does, does not import dask.distributed)."""

from __future__ import annotations

from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin


class CloseMastersPlugin(WorkerPlugin):
    """Free a worker's cached FMU instances (``orchestrator.run.close_masters``) when the
    worker closes.

    Dask's worker processes end without running ``atexit`` handlers, so without this the
    instances are never freed with ``fmi2FreeInstance``. The case lock keeps a running case
    from being freed under it. (An occasional abort "corrupted double-linked list" at worker
    process exit, after every result was delivered, persists with this plugin: it is not from
    the cached masters.)"""

    name = "groundsim-close-masters"
    idempotent = True

    def teardown(self, worker: Any) -> None:
        from orchestrator.run import close_masters
        from orchestrator.sweep_runner import _RUN_LOCK

        with _RUN_LOCK:
            try:
                close_masters()
            except Exception:  # pragma: no cover - best effort at shutdown
                pass
