"""A results folder that always holds exactly one run.

``ResultsFolder(path)`` is used around a run:

1. **before any work** it takes an exclusive lock on the folder (a hidden lock file beside it,
   ``.<name>.lock``, ``fcntl.flock``): a second run into the same folder is refused at once
   with the process that holds it; it refuses a path that is a file, and a folder that exists
   but is not a groundsim results folder (it would be replaced: a mistyped ``--out ~`` must
   not delete a home folder); and it creates the staging folder ``.<name>.partial-*`` beside
   the target, which also proves the parent writable before anything is computed;
2. the run writes every file into the staging folder;
3. ``commit()`` swaps it in: the old folder is renamed aside (``.<name>.old-*``), the staging
   folder renamed to the target, the old one deleted. At every moment the target is either
   the old run or the new one, never a mixture; a kill between the two renames leaves the
   old run aside, which the next run into the folder puts back before it starts.

Leaving without ``commit`` (an error before anything was computed) deletes the staging folder
and leaves the old run untouched. The lock is released when the folder is closed, or by the
operating system when the process dies, so a killed run never blocks the next one.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
import uuid
from pathlib import Path
from types import TracebackType

from groundsim.orchestrator.results.files import umask_mode

try:  # POSIX; on other systems the folder is still replaced atomically, but not locked
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

#: the file whose presence makes a folder a groundsim results folder (replaceable)
RUN_RECORD = "run.json"


class ResultsFolderError(Exception):
    """A results folder that cannot be used: in use, not a folder, not ours, not writable."""


def is_results_folder(path: Path) -> bool:
    """True for a groundsim results folder, or an empty folder (both may be replaced)."""
    if not path.is_dir():
        return False
    return (path / RUN_RECORD).is_file() or not any(path.iterdir())


def _hidden(path: Path, kind: str) -> str:
    return f".{path.name}.{kind}"


def recover(path: Path) -> None:
    """Put back an old run that a killed swap left aside, delete stale staging folders.

    Call only while holding the folder's lock (no other writer is then at work)."""
    parent = path.parent
    if not parent.is_dir():
        return
    partial, old = _hidden(path, "partial") + "-", _hidden(path, "old") + "-"
    aside = []
    for p in sorted(parent.iterdir()):  # prefixes, not glob: a folder name may hold [ or *
        if p.name.startswith(partial):
            shutil.rmtree(p, ignore_errors=True)
        elif p.name.startswith(old):
            aside.append(p)
    for p in aside:
        if not path.exists():
            os.replace(p, path)  # the swap died between its two renames: the old run is it
        else:
            shutil.rmtree(p, ignore_errors=True)


class ResultsFolder:
    """The lock, the checks and the atomic swap of one run's results folder (module doc)."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path).absolute()
        self.staging: Path | None = None
        self._lock_fd: int | None = None
        self.committed = False

    # --- before the run ----------------------------------------------------------------------
    def open(self) -> ResultsFolder:
        path = self.path
        parent = path.parent
        for above in (parent, *parent.parents):
            if above.exists():
                if not above.is_dir():
                    raise ResultsFolderError(
                        f"results folder {path}: {above} is a file, not a folder"
                    )
                break
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise ResultsFolderError(
                f"results folder {path}: cannot create its parent folder: {error.strerror}"
            ) from None
        self._lock()
        try:
            recover(path)
            if path.exists() and not path.is_dir():
                raise ResultsFolderError(
                    f"results folder {path} is a file, not a folder; give a new or "
                    "empty folder, or an earlier results folder to replace"
                )
            if path.is_dir() and not is_results_folder(path):
                raise ResultsFolderError(
                    f"results folder {path} exists and is not a groundsim results folder "
                    f"(no {RUN_RECORD}); it would be replaced: give a new or empty folder, "
                    "or an earlier results folder"
                )
            try:
                self.staging = Path(
                    tempfile.mkdtemp(prefix=_hidden(path, "partial") + "-", dir=parent)
                )
                os.chmod(self.staging, umask_mode(0o777))
            except OSError as error:
                raise ResultsFolderError(
                    f"results folder {path}: cannot write in {parent}: {error.strerror}"
                ) from None
        except BaseException:
            self.close()
            raise
        return self

    def _lock(self) -> None:
        if fcntl is None:  # pragma: no cover - Windows
            return
        lock_path = self.path.parent / _hidden(self.path, "lock")
        try:
            fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            raise ResultsFolderError(
                f"results folder {self.path}: cannot write in {self.path.parent}: {error.strerror}"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as error:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "?"
            os.close(fd)
            if error.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise ResultsFolderError(
                    f"results folder {self.path} is in use by another run (process {holder}); "
                    "wait for it to end or give another --out"
                ) from None
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        self._lock_fd = fd

    # --- after the run -----------------------------------------------------------------------
    def commit(self) -> Path:
        """Swap the staging folder in for the target; returns the target path."""
        if self.staging is None:
            raise RuntimeError("ResultsFolder.commit() before open()")
        path = self.path
        aside = None
        if path.exists():
            # a fresh name beside it: one rename away from the target, found by recover()
            aside = path.parent / f"{_hidden(path, 'old')}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
            os.replace(path, aside)
        os.replace(self.staging, path)
        self.staging = None
        if aside is not None:
            shutil.rmtree(aside, ignore_errors=True)
        self.committed = True
        return path

    def close(self) -> None:
        """Delete an uncommitted staging folder and release the lock."""
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging = None
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # releases the flock
            self._lock_fd = None

    def lock(self) -> ResultsFolder:
        """Only take the lock (and put back a run a killed swap left aside): for commands
        that add files to an existing results folder, such as ``groundsim plot``."""
        self._lock()
        try:
            recover(self.path)
        except BaseException:
            self.close()
            raise
        return self

    def __enter__(self) -> ResultsFolder:
        return self.open()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
