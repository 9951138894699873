"""Dask worker plugins of the sweeps (kept apart so that importing ``groundsim.orchestrator.sweeps.runner``,
which every ``groundsim`` command does, does not import dask.distributed)."""

from __future__ import annotations

import signal
import threading
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin
from groundsim.orchestrator.coupling import master
from groundsim.orchestrator.coupling.master import release_fmus
from groundsim.orchestrator.run import RUN_LOCK, close_masters


class CloseMastersPlugin(WorkerPlugin):
    """Free a worker's cached FMU instances (``groundsim.orchestrator.run.close_masters``) when the
    worker closes.

    Dask's worker processes end without running ``atexit`` handlers, so without this the
    instances are never freed with ``fmi2FreeInstance``. The case lock keeps a running case
    from being freed under it. (An occasional abort "corrupted double-linked list" at worker
    process exit, after every result was delivered, persists with this plugin: it is not from
    the cached masters.)"""

    name = "groundsim-close-masters"
    idempotent = True

    def setup(self, worker: Any) -> None:
        # extract FMUs inside the worker's own Dask folder: Dask deletes it when the worker
        # closes, and purges it when a killed worker left it behind
        master.set_extraction_root(worker.local_directory)

    def teardown(self, worker: Any) -> None:
        with RUN_LOCK:
            try:
                close_masters()
                release_fmus()  # and the extraction folders: no atexit hook runs here
            except Exception:  # pragma: no cover - best effort at shutdown
                pass


class IgnoreSigintPlugin(WorkerPlugin):
    """Make a worker process of the embedded LocalCluster ignore SIGINT.

    Ctrl-C reaches the whole process group, and a Dask worker process dies of SIGINT, losing
    its case. The sweep's own process stops the sweep instead (and asks the workers to stop
    their cases at the next step). The workers started with the cluster inherit an ignored
    SIGINT already; this covers the ones the nanny restarts after a worker died."""

    name = "groundsim-ignore-sigint"
    idempotent = True

    def setup(self, worker: Any) -> None:
        if threading.current_thread() is threading.main_thread():  # where a handler may be set
            signal.signal(signal.SIGINT, signal.SIG_IGN)
