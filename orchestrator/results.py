"""Results of a run: the time series, the run record, and the results folder on disk.

A results folder holds

- ``timeseries.csv``: a header row of column names (``time`` then ``<Instance>.<variable>``),
  then one row per output time; Booleans as 0/1;
- ``units.json``: column name -> unit;
- ``summary.json``: the summary quantities of the validation README (``orchestrator.summary``);
- ``run.json``: status ("complete" | "incomplete"), error, scenario path, algorithm, macro step,
  wall time, coupling statistics, FMU log messages, versions;
- PNG plots (``orchestrator.plots``).

Every file is written atomically (temporary name in the same folder, then ``os.replace``), so a
reader never sees half a file, and a run that fails midway still leaves a consistent folder
with what it computed and ``run.json`` saying "incomplete".
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import tempfile
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

COMPLETE = "complete"
INCOMPLETE = "incomplete"


@dataclass
class TimeSeries:
    """Output times and one numpy column per recorded variable ("<Instance>.<variable>")."""

    time: np.ndarray
    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.time = np.asarray(self.time, dtype=float)
        n = len(self.time)
        for name, col in self.columns.items():
            if len(col) != n:
                raise ValueError(f"column {name!r} has {len(col)} rows, time has {n}")

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(
                f"no column {name!r} in the time series; columns: {', '.join(self.columns)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name == "time" or name in self.columns

    def __len__(self) -> int:
        return len(self.time)

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def get(self, name: str, default: Any = None) -> Any:
        return self.columns.get(name, default)

    def instance(self, instance: str) -> dict[str, np.ndarray]:
        """Columns of one instance, keyed by variable name."""
        prefix = instance + "."
        return {k[len(prefix) :]: v for k, v in self.columns.items() if k.startswith(prefix)}

    # --- CSV -------------------------------------------------------------------------------
    def to_csv_text(self) -> str:
        names = ["time", *self.columns]
        data = np.column_stack([self.time, *self.columns.values()]) if len(self) else None
        buf = io.StringIO()
        buf.write(",".join(names) + "\n")
        if data is not None:
            np.savetxt(buf, data, delimiter=",", fmt="%.17g")
        return buf.getvalue()

    def write_csv(self, path: Path | str, units_path: Path | str | None = None) -> None:
        atomic_write_text(Path(path), self.to_csv_text())
        if units_path is not None:
            atomic_write_text(Path(units_path), json.dumps(self.units, indent=1) + "\n")

    @classmethod
    def read_csv(cls, path: Path | str, units_path: Path | str | None = None) -> TimeSeries:
        path = Path(path)
        with path.open(newline="") as f:
            header = next(csv.reader(f))
        if not header or header[0] != "time":
            raise ValueError(f"{path}: first column must be 'time', got {header[:1]}")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if data.size == 0:
            data = np.zeros((0, len(header)))
        units = {}
        if units_path is not None and Path(units_path).is_file():
            units = json.loads(Path(units_path).read_text())
        return cls(data[:, 0], {n: data[:, i] for i, n in enumerate(header) if i}, units)


@dataclass
class RunResult:
    """Everything a run produced. ``status`` is "complete" or "incomplete" (then ``error``)."""

    timeseries: TimeSeries
    status: str = COMPLETE
    error: str | None = None
    wall_time: float = 0.0
    algorithm: str = ""
    macro_step: float = 0.0
    end_time: float = 0.0
    summary: dict[str, Any] | None = None
    out_dir: Path | None = None
    scenario_path: Path | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    messages: list[str] = field(default_factory=list)
    mode: str = "fmi"

    @property
    def complete(self) -> bool:
        return self.status == COMPLETE

    def run_record(self) -> dict[str, Any]:
        """The content of ``run.json``."""
        return {
            "status": self.status,
            "error": self.error,
            "scenario": str(self.scenario_path) if self.scenario_path else None,
            "mode": self.mode,
            "algorithm": self.algorithm,
            "macro_step": self.macro_step,
            "end_time": self.end_time,
            "simulated_time": float(self.timeseries.time[-1]) if len(self.timeseries) else 0.0,
            "output_rows": len(self.timeseries),
            "wall_time": self.wall_time,
            "stats": _json_safe(self.stats),
            "fmu_messages": self.messages[-50:],
            "versions": versions(),
        }


def versions() -> dict[str, str]:
    import fmpy

    import orchestrator

    out = {
        "groundsim": orchestrator.__version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "fmpy": getattr(fmpy, "__version__", "?"),
    }
    try:
        import pythonfmu

        out["pythonfmu"] = pythonfmu.__version__
    except ImportError:  # pragma: no cover - pythonfmu is a dependency
        pass
    return out


def _json_safe(value: Any) -> Any:
    """Plain JSON values (numpy scalars/arrays to Python; NaN/inf to None)."""
    if isinstance(value, Mapping):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return _json_safe(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return x if math.isfinite(x) else None
    if isinstance(value, Path):
        return str(value)
    return value


def json_text(value: Any) -> str:
    return json.dumps(_json_safe(value), indent=2, allow_nan=False) + "\n"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def write_results(
    out_dir: Path | str, result: RunResult, *, plots: bool = True, scenario: Any = None
) -> list[Path]:
    """Write the results folder; returns the files written.

    The time series and ``run.json`` come first, so even a failing plot or summary leaves the
    numbers on disk; a plotting error is recorded in ``run.json`` rather than raised.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result.out_dir = out
    written = []
    ts = result.timeseries
    ts.write_csv(out / "timeseries.csv", out / "units.json")
    written += [out / "timeseries.csv", out / "units.json"]
    if result.summary is not None:
        atomic_write_text(out / "summary.json", json_text(result.summary))
        written.append(out / "summary.json")
    record = result.run_record()
    atomic_write_text(out / "run.json", json_text(record))
    written.append(out / "run.json")
    if plots and len(ts) > 1:
        try:
            from orchestrator.plots import plot_results

            written += plot_results(ts, out, scenario=scenario, summary=result.summary)
        except Exception as error:  # plots must never lose the numbers
            record["plot_error"] = f"{type(error).__name__}: {error}"
            atomic_write_text(out / "run.json", json_text(record))
    return written


def read_results(out_dir: Path | str) -> tuple[TimeSeries, dict[str, Any], dict[str, Any]]:
    """(time series, summary or {}, run record) of a results folder."""
    out = Path(out_dir)
    if not (out / "timeseries.csv").is_file():
        raise FileNotFoundError(f"{out} is not a results folder: no timeseries.csv")
    ts = TimeSeries.read_csv(out / "timeseries.csv", out / "units.json")
    summary = (
        json.loads((out / "summary.json").read_text()) if (out / "summary.json").is_file() else {}
    )
    record = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else {}
    return ts, summary, record
