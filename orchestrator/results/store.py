"""Results of a run: the time series, the run record, and the results folder on disk.

A results folder holds

- ``timeseries.csv``: a header row of column names (``time`` then ``<Instance>.<variable>``),
  then one row per output time; Booleans as 0/1;
- ``units.json``: column name -> unit;
- ``summary.json``: the summary quantities of docs/scenarios.md, "Summary" (``results.summary``);
- ``run.json``: status ("complete" | "incomplete" | "interrupted"), error, scenario path, algorithm, macro step,
  wall time, coupling statistics, FMU log messages, versions;
- PNG plots (``results.plots``).

Every file is written atomically (temporary name in the same folder, then ``os.replace``), so a
reader never sees half a file, and a run that fails midway still leaves a consistent folder
with what it computed and ``run.json`` saying "incomplete". ``run_scenario`` writes the folder
through ``results.folder.ResultsFolder``, which locks it, stages it and replaces it whole.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from groundsim.orchestrator.results.files import atomic_write_text, json_text
from groundsim.orchestrator.results.plots import plot_results
from groundsim.orchestrator.results.run_result import RunResult, TimeSeries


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
