"""A hull from a table of offsets, as a closed panel mesh in the body frame (docs/theory.md §4.8).

The table is a CSV file, the way a lines plan's offsets are tabulated:

- first row: a label cell (ignored), then the waterline heights above the keel (baseline) [m],
  strictly increasing, the first >= 0;
- every further row: the station's x [m] measured forward from the aft perpendicular
  (strictly increasing down the table), then the half-breadths [m] at the waterlines: a
  number >= 0, or an empty cell or "-" where the waterline does not cut the station (read as
  half-breadth 0: the surface meets the centre plane there);
- blank lines and lines starting with "#" are skipped.

``load_offsets`` places it in the body frame (docs/ports.md §1: origin amidships, Lpp/2
forward of the aft perpendicular, on the centreline at the design waterline; x forward, y
starboard, z down), so a waterline at height h lies at z = T - h, and joins the offsets into a
closed, outward-wound mesh: port and starboard sides through the offsets (the node of a zero
half-breadth shared by both), flat bottom at the first waterline, flat deck at the last and
flat ends at the first and last stations. Errors (``OffsetsTableError``) name the file, the row
and column (1-based, as a spreadsheet shows them) and the bad value.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .hull_mesh import HullMesh, MeshFileError

#: what a cell holds where the waterline does not cut the station (besides an empty cell)
MISSING = "-"


class OffsetsTableError(MeshFileError):
    """An offsets table that cannot be used; the message names the file, row, column, value."""


def _number(where: str, row: int, column: int, text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise OffsetsTableError(
            f"{where}: row {row}, column {column}: {what} {text!r} is not a number"
        ) from None
    if not math.isfinite(value):
        raise OffsetsTableError(
            f"{where}: row {row}, column {column}: {what} {text!r} is not finite"
        )
    return value


class OffsetsTable(NamedTuple):
    """An offsets table as read: ``stations`` x from the AP (n,) [m], ``heights`` of the
    waterlines above the keel (m,) [m], ``half_breadths`` (n, m) [m] (0 where the waterline
    does not cut the station) and ``rows``, the file's line number of each station."""

    stations: np.ndarray
    heights: np.ndarray
    half_breadths: np.ndarray
    rows: tuple[int, ...]


def read_offsets(path: str | Path) -> OffsetsTable:
    """The offsets table in the CSV file ``path``, checked cell by cell (see the module
    docstring); raises ``OffsetsTableError`` naming the file, row, column and value."""
    path = Path(path)
    where = f"offsets table '{path}'"
    if not path.is_file():
        raise OffsetsTableError(f"{where}: no such file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as error:
        raise OffsetsTableError(
            f"{where}: not UTF-8 text (byte {error.start}: {error.reason})"
        ) from None
    rows = [
        (reader.line_num, cells)
        for reader in [csv.reader(text.splitlines())]
        for cells in reader
        if any(c.strip() for c in cells) and not cells[0].lstrip().startswith("#")
    ]
    if len(rows) < 3:
        raise OffsetsTableError(
            f"{where}: {max(len(rows) - 1, 0)} station row(s): a header row of waterline "
            "heights and at least two stations are needed"
        )
    header_row, header = rows[0]
    columns = len(header)
    if columns < 3:
        raise OffsetsTableError(
            f"{where}: row {header_row}: {columns - 1} waterline height(s): at least two needed"
        )
    heights = np.array(
        [
            _number(where, header_row, j + 1, header[j].strip(), "waterline height")
            for j in range(1, columns)
        ]
    )
    if heights[0] < 0.0:
        raise OffsetsTableError(
            f"{where}: row {header_row}, column 2: waterline height {header[1].strip()!r} m is "
            "below the keel: heights are measured up from the keel (>= 0)"
        )
    for j in range(1, len(heights)):
        if not heights[j] > heights[j - 1]:
            raise OffsetsTableError(
                f"{where}: row {header_row}, column {j + 2}: waterline height "
                f"{header[j + 1].strip()!r} m does not exceed the previous one "
                f"({heights[j - 1]:g} m): heights must increase strictly"
            )
    stations, offsets = [], []
    for line, cells in rows[1:]:
        if len(cells) != columns:
            raise OffsetsTableError(
                f"{where}: row {line}: {len(cells)} cells, the header row has {columns} (ragged "
                "row: one station x and one half-breadth per waterline, empty or '-' where the "
                "waterline does not cut the station)"
            )
        x = _number(where, line, 1, cells[0].strip(), "station x")
        if stations and not x > stations[-1]:
            raise OffsetsTableError(
                f"{where}: row {line}, column 1: station x {cells[0].strip()!r} m does not "
                f"exceed the previous station ({stations[-1]:g} m): stations must increase "
                "strictly, measured forward from the aft perpendicular"
            )
        half_breadths = []
        for j, cell in enumerate(cells[1:], start=2):
            cell = cell.strip()
            if cell in ("", MISSING):
                half_breadths.append(0.0)
                continue
            y = _number(where, line, j, cell, "half-breadth")
            if y < 0.0:
                raise OffsetsTableError(
                    f"{where}: row {line}, column {j}: half-breadth {cell!r} m is negative "
                    f"(station x {x:g} m, waterline {heights[j - 2]:g} m): offsets are "
                    "half-breadths from the centre plane, >= 0"
                )
            half_breadths.append(y)
        stations.append(x)
        offsets.append(half_breadths)
    return OffsetsTable(
        np.array(stations), heights, np.array(offsets), tuple(line for line, _ in rows[1:])
    )


def _check_shape(
    where: str, rows: tuple[int, ...], stations: np.ndarray, heights: np.ndarray, y: np.ndarray
) -> None:
    """The cut cells of each station and of each waterline must be contiguous, and all of them
    one piece: a zero between two cut cells, or cut cells meeting only at a corner, would pinch
    the hull onto the centre plane, where no closed surface can follow it (two volumes
    meeting along a line or at a point)."""
    if not np.any(y > 0.0):
        raise OffsetsTableError(f"{where}: every half-breadth is zero or missing: no hull")
    for axis, name in ((1, "station"), (0, "waterline")):
        cut = y > 0.0 if axis == 1 else (y > 0.0).T
        for k, line in enumerate(cut):
            index = np.flatnonzero(line)
            if len(index) and index[-1] - index[0] + 1 != len(index):
                gap = int(index[0] + np.flatnonzero(~line[index[0] : index[-1] + 1])[0])
                i, j = (k, gap) if axis == 1 else (gap, k)
                raise OffsetsTableError(
                    f"{where}: row {rows[i]}, column {j + 2}: half-breadth 0 (or missing) "
                    f"between cut cells of the same {name} (station x {stations[i]:g} m, "
                    f"waterline {heights[j]:g} m): the hull would pinch onto the centre plane; "
                    "the cells a waterline cuts must be contiguous along each station and "
                    "each waterline"
                )
    # one piece: cut cells joined through neighbours along a station or a waterline (cells
    # touching only at a corner would join two hulls at a point)
    cut = y > 0.0
    start = tuple(int(k) for k in np.argwhere(cut)[0])
    seen, todo = {start}, [start]
    while todo:
        i, j = todo.pop()
        for k in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= k[0] < cut.shape[0] and 0 <= k[1] < cut.shape[1] and cut[k] and k not in seen:
                seen.add(k)
                todo.append(k)
    if len(seen) < int(cut.sum()):
        i, j = next(tuple(int(v) for v in k) for k in np.argwhere(cut) if tuple(k) not in seen)
        raise OffsetsTableError(
            f"{where}: row {rows[i]}, column {j + 2}: the cut cells form more than one piece "
            f"(station x {stations[i]:g} m, waterline {heights[j]:g} m is not joined to row "
            f"{rows[start[0]]}, column {start[1] + 2} through neighbouring cut cells of a "
            "station or a waterline): one table, one closed hull"
        )


def offsets_mesh(
    stations: np.ndarray,
    heights: np.ndarray,
    half_breadths: np.ndarray,
    *,
    length_pp: float,
    draught: float,
    name: str = "offsets hull",
) -> HullMesh:
    """Closed, outward mesh through the offsets ``half_breadths`` (n stations, m waterlines)
    at ``stations`` (x from the AP) and ``heights`` (above the keel), in the body frame of a
    ship of ``length_pp`` floating at ``draught``."""
    n, m = half_breadths.shape
    y = np.asarray(half_breadths, dtype=float)
    gx, gz = np.meshgrid(
        np.asarray(stations, float) - 0.5 * length_pp,
        draught - np.asarray(heights, float),
        indexing="ij",
    )
    # starboard vertex of every node; a port vertex only where the half-breadth is not zero
    starboard = np.arange(n * m).reshape(n, m)
    port = starboard.copy()
    off = y > 0.0
    port[off] = n * m + np.arange(int(off.sum()))
    vertices = np.concatenate(
        (
            np.stack((gx.ravel(), y.ravel(), gz.ravel()), axis=1),
            np.stack((gx[off], -y[off], gz[off]), axis=1),
        )
    )
    s, p = starboard, port
    # sides: quad (i, j) with a = (i, j), b = (i + 1, j), c = (i, j + 1), d = (i + 1, j + 1);
    # starboard (a, b, d), (a, d, c) face +y (z falls as j rises), port mirrored and reversed
    a, b = s[:-1, :-1].ravel(), s[1:, :-1].ravel()
    c, d = s[:-1, 1:].ravel(), s[1:, 1:].ravel()
    pa, pb = p[:-1, :-1].ravel(), p[1:, :-1].ravel()
    pc, pd = p[:-1, 1:].ravel(), p[1:, 1:].ravel()
    on_plane = np.concatenate((~off.ravel(), np.zeros(int(off.sum()), dtype=bool)))  # per vertex
    sides = [np.stack(t, axis=1) for t in ((a, b, d), (a, d, c))]
    sides += [np.stack(t, axis=1) for t in ((pa, pd, pb), (pa, pc, pd))]
    # a side triangle with all three vertices on the centre plane lies in it twice (starboard
    # and port, opposite normals) and encloses nothing: left out
    sides = [t[~on_plane[t].all(axis=1)] for t in sides]
    # flat closings: bottom (j = 0, faces +z), deck (j = m - 1, faces -z), aft end (i = 0,
    # faces -x), fore end (i = n - 1, faces +x); each a ladder of trapezoids across the
    # centre plane, wound against the sides' boundary edges
    s0, s1, p0, p1 = s[:-1, 0], s[1:, 0], p[:-1, 0], p[1:, 0]
    closings = [(s1, s0, p0), (s1, p0, p1)]
    s0, s1, p0, p1 = s[:-1, -1], s[1:, -1], p[:-1, -1], p[1:, -1]
    closings += [(s0, s1, p1), (s0, p1, p0)]
    s0, s1, p0, p1 = s[0, :-1], s[0, 1:], p[0, :-1], p[0, 1:]
    closings += [(s0, s1, p1), (s0, p1, p0)]
    s0, s1, p0, p1 = s[-1, :-1], s[-1, 1:], p[-1, :-1], p[-1, 1:]
    closings += [(s1, s0, p0), (s1, p0, p1)]
    faces = np.concatenate(sides + [np.stack(t, axis=1) for t in closings])
    # where a half-breadth is zero its two vertices are one: those trapezoids are triangles
    distinct = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 2] != faces[:, 0])
    )
    faces = faces[distinct]
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return HullMesh(vertices[used], remap[faces], name=name)


def _open_edge(triangles: np.ndarray, n: int) -> tuple[int, int] | None:
    """First directed edge without its reverse twin, or used twice, else None."""
    start = triangles.ravel()
    end = triangles[:, (1, 2, 0)].ravel()
    forward = start * n + end
    unique, counts = np.unique(forward, return_counts=True)
    lonely = ~np.isin(end * n + start, unique)
    if lonely.any():
        k = int(np.flatnonzero(lonely)[0])
        return int(start[k]), int(end[k])
    if (counts > 1).any():
        edge = int(unique[np.flatnonzero(counts > 1)[0]])
        return edge // n, edge % n
    return None


def load_offsets(path: str | Path, *, length_pp: float, draught: float) -> HullMesh:
    """The hull of the offsets table ``path`` (CSV; see the module docstring) as a closed,
    outward-wound ``HullMesh`` in the body frame of a ship of ``length_pp`` [m] (the stations'
    x are from the aft perpendicular, body x = x - Lpp/2) floating upright at ``draught`` [m]
    (a waterline at height h above the keel lies at body z = draught - h).

    Raises ``OffsetsTableError`` (a ``MeshFileError``) naming the file, row, column and value:
    a cell that is not a number, a negative half-breadth, stations or waterlines that do not
    increase strictly, a row whose cell count differs from the header's, a draught outside the
    table's waterlines, a zero half-breadth between cut cells.
    """
    path = Path(path)
    where = f"offsets table '{path}'"
    for label, value in (("length_pp", length_pp), ("draught", draught)):
        if not (math.isfinite(value) and value > 0.0):
            raise OffsetsTableError(f"{where}: {label} = {value!r} m is invalid: allowed (0, inf)")
    stations, heights, y, rows = read_offsets(path)
    if not heights[0] < draught < heights[-1]:
        raise OffsetsTableError(
            f"{where}: draught = {draught!r} m is outside the table's waterlines "
            f"({heights[0]:g} to {heights[-1]:g} m above the keel): the hull must reach from "
            "below the waterline to a deck above it"
        )
    _check_shape(where, rows, stations, heights, y)
    mesh = offsets_mesh(stations, heights, y, length_pp=length_pp, draught=draught, name=str(path))
    edge = _open_edge(mesh.triangles, len(mesh.vertices))
    if edge is not None:  # guards the construction; the checks above should make it closed
        a, b = mesh.vertices[edge[0]], mesh.vertices[edge[1]]
        raise OffsetsTableError(
            f"{where}: the offsets do not close into one surface (edge from {a.round(3)} to "
            f"{b.round(3)} m has no opposite twin)"
        )
    if mesh.volume <= 0.0:
        raise OffsetsTableError(f"{where}: enclosed volume {mesh.volume:g} m3 is not positive")
    return mesh
