"""Zip archives from outside (FMUs, SSP archives) opened safely.

An archive is data, not instructions: no member may land outside the folder it is extracted
into (absolute names, ``..`` parts and symbolic links are refused), and its size is bounded
before anything is written or read into memory: the declared uncompressed size of the whole
archive, and the compression ratio of every member (a small archive that inflates to gigabytes
is a zip bomb). The bytes actually inflated are counted too, so a member that lies about its
size stops at the limit.

The limits are environment settings (docs/reliability.md section 2):

- ``GROUNDSIM_MAX_ARCHIVE_BYTES``: uncompressed bytes one archive may hold (default 1 GiB);
- ``GROUNDSIM_MAX_COMPRESSION_RATIO``: uncompressed / compressed size of one member
  (default 200; members under 1 MiB are not held to it).
"""

from __future__ import annotations

import shutil
import stat
import zipfile
from pathlib import Path, PurePosixPath

from groundsim.orchestrator.limits import environment_limit

DEFAULT_MAX_ARCHIVE_BYTES = 1 << 30
DEFAULT_MAX_COMPRESSION_RATIO = 200.0
#: members smaller than this are not held to the ratio (tiny text files compress very well)
RATIO_FLOOR_BYTES = 1 << 20
_CHUNK = 1 << 20


class ArchiveError(ValueError):
    """An archive that cannot be opened safely; the message names it and says why."""


def max_archive_bytes() -> int:
    return int(
        environment_limit("GROUNDSIM_MAX_ARCHIVE_BYTES", DEFAULT_MAX_ARCHIVE_BYTES, ArchiveError)
    )


def max_compression_ratio() -> float:
    return environment_limit(
        "GROUNDSIM_MAX_COMPRESSION_RATIO", DEFAULT_MAX_COMPRESSION_RATIO, ArchiveError
    )


def check_member_name(name: str, where: str) -> PurePosixPath:
    """The parts of an archive member's or referenced file's name, refusing names that would
    leave their folder (absolute, a drive, ``..``)."""
    text = name.replace("\\", "/")
    pure = PurePosixPath(text)
    if not text or pure.is_absolute() or (len(text) > 1 and text[1] == ":"):
        raise ArchiveError(f"{where}: {name!r} is an absolute path; allowed: a relative name")
    if ".." in pure.parts:
        raise ArchiveError(f"{where}: {name!r} leaves the archive's folder ('..')")
    return pure


def member_path(root: Path, name: str, where: str) -> Path:
    """``root / name`` for an archive member or a referenced file, refusing names that leave
    ``root`` (``check_member_name``, and links resolved out of it)."""
    pure = check_member_name(name, where)
    target = (root / Path(*pure.parts)).resolve()
    if not target.is_relative_to(root.resolve()):
        raise ArchiveError(f"{where}: {name!r} leaves the archive's folder")
    return target


def check_archive(archive: zipfile.ZipFile, where: str) -> None:
    """Refuse links, names that leave the archive, and archives or members too large."""
    total = 0
    limit, ratio = max_archive_bytes(), max_compression_ratio()
    for info in archive.infolist():
        mode = info.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise ArchiveError(f"{where}: member {info.filename!r} is a symbolic link")
        check_member_name(info.filename, where)
        total += info.file_size
        if total > limit:
            raise ArchiveError(
                f"{where}: holds more than {limit} bytes uncompressed (at {info.filename!r}); "
                "allowed: GROUNDSIM_MAX_ARCHIVE_BYTES"
            )
        if info.file_size > RATIO_FLOOR_BYTES and info.file_size > ratio * max(
            info.compress_size, 1
        ):
            raise ArchiveError(
                f"{where}: member {info.filename!r} inflates {info.file_size / max(info.compress_size, 1):.0f}"
                f" times ({info.compress_size} -> {info.file_size} bytes); allowed: at most "
                f"{ratio:g} (GROUNDSIM_MAX_COMPRESSION_RATIO)"
            )


def read_member(archive: zipfile.ZipFile, name: str, where: str) -> bytes:
    """The bytes of one member, at most the archive limit (counted while inflating)."""
    limit = max_archive_bytes()
    out = bytearray()
    with archive.open(name) as src:
        while chunk := src.read(_CHUNK):
            out += chunk
            if len(out) > limit:
                raise ArchiveError(f"{where}: member {name!r} inflates past {limit} bytes")
    return bytes(out)


def copy_member(archive: zipfile.ZipFile, name: str, dest: Path, where: str) -> int:
    """Stream one member into ``dest`` (the archive limit counted while inflating)."""
    limit, written = max_archive_bytes(), 0
    with archive.open(name) as src, open(dest, "wb") as dst:
        while chunk := src.read(_CHUNK):
            written += len(chunk)
            if written > limit:
                raise ArchiveError(f"{where}: member {name!r} inflates past {limit} bytes")
            dst.write(chunk)
    return written


def extract_archive(path: Path | str, dest: Path | str) -> Path:
    """Extract the archive at ``path`` into ``dest`` (created), safely; returns ``dest``."""
    path, root = Path(path), Path(dest)
    where = str(path)
    try:
        with zipfile.ZipFile(path) as archive:
            check_archive(archive, where)
            root.mkdir(parents=True, exist_ok=True)
            # an empty folder holds no link a member could be resolved through, and the archive
            # holds none (check_archive): the checked name alone then keeps it inside, without
            # resolving every member's path (a third of the extraction time of our FMUs)
            fresh = not any(root.iterdir())
            base = root.resolve()
            folders: set[Path] = set()
            for info in archive.infolist():
                if fresh:
                    target = base.joinpath(*check_member_name(info.filename, where).parts)
                else:
                    target = member_path(root, info.filename, where)
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                if target.parent not in folders:
                    target.parent.mkdir(parents=True, exist_ok=True)
                    folders.add(target.parent)
                copy_member(archive, info.filename, target, where)
    except zipfile.BadZipFile as error:
        shutil.rmtree(root, ignore_errors=True)
        raise ArchiveError(f"{where}: not a zip archive ({error})") from None
    except BaseException:
        shutil.rmtree(root, ignore_errors=True)
        raise
    return root
