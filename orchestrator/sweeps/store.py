"""A sweep's output folder: one record per case, the table of all cases, the sweep's metadata.

Layout (docs/sweeps.md)::

    <out>/sweep.json          the sweep's design and mode (a resume must match it)
    <out>/cases/<id>/         one folder per finished case: case.json (+ time series)
    <out>/table.csv           one row per case, rebuilt from the case records
    <out>/table_columns.json  the type of each table column (text columns stay text)

Case folders are written beside their final name and renamed into place, so a killed sweep
never leaves a half-written case; ``clean_partial`` removes what such a kill left over.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import math
import os
import shutil
import uuid
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from groundsim.orchestrator.results.files import atomic_write_text, json_text
from groundsim.orchestrator.results.summary import SUMMARY_KEYS
from groundsim.orchestrator.sweeps.design import Sweep, SweepError

log = logging.getLogger("groundsim.sweep")

CASES_DIR = "cases"
CASE_FILE = "case.json"
SWEEP_FILE = "sweep.json"
TABLE_CSV = "table.csv"
TABLE_PARQUET = "table.parquet"
TABLE_COLUMNS = "table_columns.json"

#: the column types ``table_columns.json`` records (``column_types``)
TEXT, BOOLEAN, INTEGER, NUMBER, JSON, MIXED, EMPTY = (
    "text",
    "boolean",
    "integer",
    "number",
    "json",
    "mixed",
    "empty",
)

#: the files a case folder drops with ``timeseries=False`` (summary-only sweeps)
TIMESERIES = ("timeseries.csv", "units.json")

FAILED = "failed"
INVALID = "invalid"


def case_dir(out_dir: Path, case_id: str) -> Path:
    return out_dir / CASES_DIR / case_id


def write_case(out_dir: Path, record: Mapping[str, Any], files: Mapping[str, bytes]) -> Path:
    """Write one case folder atomically: temporary folder, then rename into place.

    An existing folder of the same case (a failure being replaced) is renamed aside first and
    deleted after, so at every moment the case is either complete on disk or absent.
    """
    cases = out_dir / CASES_DIR
    cases.mkdir(parents=True, exist_ok=True)
    case_id = record["case_id"]
    tag = uuid.uuid4().hex[:8]
    tmp = cases / f".tmp-{case_id}-{tag}"
    tmp.mkdir()
    try:
        for name, data in files.items():
            if name == CASE_FILE or "/" in name or name.startswith("."):
                continue
            (tmp / name).write_bytes(data)
        (tmp / CASE_FILE).write_text(json_text(record), encoding="utf-8")
        final = cases / case_id
        old = None
        if final.exists():
            old = cases / f".old-{case_id}-{tag}"
            os.replace(final, old)
        os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return final


def clean_partial(out_dir: Path) -> None:
    """Remove what an interrupted writer left: temporary folders; restore an aside folder
    whose replacement never landed."""
    cases = out_dir / CASES_DIR
    if not cases.is_dir():
        return
    for p in cases.iterdir():
        if p.name.startswith(".tmp-"):
            shutil.rmtree(p, ignore_errors=True)
        elif p.name.startswith(".old-"):
            case_id = p.name[len(".old-") :].rsplit("-", 1)[0]
            if (cases / case_id).exists():
                shutil.rmtree(p, ignore_errors=True)
            else:
                os.replace(p, cases / case_id)


def read_records(out_dir: Path) -> dict[str, dict[str, Any]]:
    """case id -> case record, for every case folder on disk."""
    cases = Path(out_dir) / CASES_DIR
    out: dict[str, dict[str, Any]] = {}
    if not cases.is_dir():
        return out
    for p in sorted(cases.iterdir()):
        f = p / CASE_FILE
        if p.name.startswith(".") or not f.is_file():
            continue
        try:
            out[p.name] = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError):  # cannot happen with atomic writes; treat as absent
            log.warning("ignoring unreadable case record %s", f)
    return out


# --- the table -------------------------------------------------------------------------------
TABLE_FIXED = ("case", "index", "status", "attempts", "error")


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return " ".join(str(value).split())


def table_rows(out_dir: Path) -> tuple[list[str], list[dict[str, Any]]]:
    """(columns, rows) of the sweep table from the case folders, rows in case order."""
    out_dir = Path(out_dir)
    meta = read_sweep_meta(out_dir)
    varied = list(meta.get("definition", {}).get("varied_keys", [])) if meta else []
    records = sorted(read_records(out_dir).values(), key=lambda r: r["index"])
    summary_keys = list(SUMMARY_KEYS)
    for r in records:
        for k in r.get("summary") or {}:
            if k not in summary_keys:
                summary_keys.append(k)
        for k in r.get("inputs", {}):
            if k not in varied:
                varied.append(k)
    columns = [*TABLE_FIXED, *varied, *summary_keys]
    rows = []
    for r in records:
        row: dict[str, Any] = {
            "case": r["case_id"],
            "index": r["index"],
            "status": r["status"],
            "attempts": r.get("attempts", 1),
            "error": r.get("error"),
        }
        for k in varied:
            row[k] = r.get("inputs", {}).get(k)
        summary = r.get("summary") or {}
        for k in summary_keys:
            row[k] = summary.get(k)
        rows.append(row)
    return columns, rows


def column_types(columns: list[str], rows: list[dict[str, Any]]) -> dict[str, str]:
    """column -> the type of its values: "text" (every value a string, a category such as a
    rock shape), "boolean", "integer", "number", "json" (lists, tables), "mixed" or "empty"
    (no value at all); empty cells (None) do not count."""
    out = {}
    for c in columns:
        values = [row[c] for row in rows if row.get(c) is not None]
        if not values:
            kind = EMPTY
        elif all(isinstance(v, str) for v in values):
            kind = TEXT
        elif all(isinstance(v, bool) for v in values):
            kind = BOOLEAN
        elif all(isinstance(v, int) and not isinstance(v, bool) for v in values):
            kind = INTEGER
        elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            kind = NUMBER
        elif all(isinstance(v, (list, dict)) for v in values):
            kind = JSON
        else:
            kind = MIXED
        out[c] = kind
    return out


def build_table(out_dir: Path | str) -> Path:
    """(Re)write ``table.csv`` (and ``table.parquet`` with pyarrow) from the case folders.

    The table holds only what determines a case and what it computed (no wall times, no
    worker names), so the same sweep with the same seed gives byte-identical tables.
    ``table_columns.json`` beside it records each column's type, so ``read_table`` gives a
    text column back as text even where a value looks like a number ("1", "nan", "True").
    """
    out_dir = Path(out_dir)
    columns, rows = table_rows(out_dir)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_cell(row[c]) for c in columns])
    path = out_dir / TABLE_CSV
    atomic_write_text(path, buf.getvalue())
    atomic_write_text(out_dir / TABLE_COLUMNS, json_text({"columns": column_types(columns, rows)}))
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return path
    data = {}
    for c in columns:
        values = [row[c] for row in rows]
        if any(isinstance(v, (list, dict)) for v in values):
            values = [None if v is None else json.dumps(v) for v in values]
        if any(isinstance(v, str) for v in values) and not all(
            isinstance(v, str) or v is None for v in values
        ):
            values = [None if v is None else str(v) for v in values]
        data[c] = values
    tmp = out_dir / f".{TABLE_PARQUET}.{uuid.uuid4().hex[:8]}.tmp"
    pq.write_table(pa.table(data), tmp)
    os.replace(tmp, out_dir / TABLE_PARQUET)
    return path


def _parse_cell(text: str) -> Any:
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_column_types(path: Path | str) -> dict[str, str]:
    """column -> type from the ``table_columns.json`` beside the ``table.csv`` at ``path``
    (``{}`` when there is none: a table written before the types were recorded)."""
    f = Path(path).parent / TABLE_COLUMNS
    if not f.is_file():
        return {}
    try:
        types = json.loads(f.read_text(encoding="utf-8")).get("columns", {})
    except (OSError, ValueError, AttributeError):
        log.warning("ignoring unreadable column types %s", f)
        return {}
    return {str(k): str(v) for k, v in types.items()} if isinstance(types, dict) else {}


def read_table(path: Path | str) -> tuple[list[str], list[dict[str, Any]]]:
    """(columns, rows) of a ``table.csv``; numbers, booleans and empty cells (None) parsed,
    text columns (``table_columns.json``) kept as text."""
    text = {"case", "error"} | {c for c, t in read_column_types(path).items() if t == TEXT}
    with Path(path).open(newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        columns = next(reader)
        rows = [
            {c: ((v or None) if c in text else _parse_cell(v)) for c, v in zip(columns, r)}
            for r in reader
        ]
    for row in rows:
        if row.get("error") == "":
            row["error"] = None
    return columns, rows


# --- sweep metadata --------------------------------------------------------------------------
def read_sweep_meta(out_dir: Path) -> dict[str, Any] | None:
    f = Path(out_dir) / SWEEP_FILE
    if not f.is_file():
        return None
    return json.loads(f.read_text(encoding="utf-8"))


def _check_or_write_meta(out_dir: Path, sweep: Sweep, mode: str) -> None:
    meta = read_sweep_meta(out_dir)
    fingerprint = sweep.fingerprint()
    if meta is not None:
        if meta.get("fingerprint") != fingerprint or meta.get("mode") != mode:
            raise SweepError(
                f"{out_dir} holds the results of another sweep (fingerprint "
                f"{meta.get('fingerprint')}, mode {meta.get('mode')}; this one: {fingerprint}, "
                f"mode {mode}): choose a new --out folder, or delete that one to start again"
            )
        return
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(
        out_dir / SWEEP_FILE,
        json_text({"fingerprint": fingerprint, "mode": mode, "definition": sweep.definition()}),
    )
