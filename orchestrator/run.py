"""Run a scenario: FMI co-simulation through the fmpy master, or the direct mode.

``run_scenario`` is the one entry point of the CLI, master scripts and sweeps. Masters are
cached per process by system layout (FMU files, connections, order), so a sweep that runs
many variants of one scenario reuses the same FMU instances (reset between runs).
"""

from __future__ import annotations

import sys
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from groundsim.orchestrator.coupling.master import Master
from groundsim.orchestrator.coupling.time_grid import steps_per_output
from groundsim.orchestrator.fmu_build import ensure_fmus
from groundsim.orchestrator.results.folder import ResultsFolder
from groundsim.orchestrator.results.run_result import INCOMPLETE, RunResult, TimeSeries
from groundsim.orchestrator.results.store import write_results
from groundsim.orchestrator.results.summary import summarize
from groundsim.orchestrator.scenario import Scenario, ScenarioError, load_scenario

_MASTERS: OrderedDict[tuple[Any, ...], Master] = OrderedDict()
_MAX_MASTERS = 4
#: FMU files of groundsim's own build cache (``ensure_fmus``): built from this source tree,
#: whose modelDescriptions the tests validate, so loading them skips the schema check
_BUILT: set[Path] = set()
#: one case at a time per process: pythonfmu FMUs share one interpreter and the cached masters
#: are not thread-safe, so cases on a worker started with several threads serialise on it
RUN_LOCK = threading.Lock()


def scenario_fmu_paths(
    scenario: Scenario, fmus: Mapping[str, Path | str] | None = None
) -> dict[str, Path]:
    """Instance name -> FMU file: foreign paths as given, our models from ``fmus`` (model ->
    path) or the build cache (``orchestrator.fmu_build.ensure_fmus``)."""
    built: Mapping[str, Path | str] | None = fmus
    out: dict[str, Path] = {}
    for spec in scenario.fmus:
        if spec.fmu_path is not None:
            out[spec.name] = spec.fmu_path
            continue
        if built is None or spec.model not in built:
            own = ensure_fmus()
            _BUILT.update(Path(p).resolve() for p in own.values())
            built = {**own, **(fmus or {})}
        if spec.model not in built:
            raise ScenarioError(
                f"no FMU built for model {spec.model} (instance {spec.name}); built: "
                + ", ".join(built)
            )
        out[spec.name] = Path(built[spec.model])
    return out


def master_for(scenario: Scenario, fmu_paths: Mapping[str, Path]) -> Master:
    """A (cached) master for this scenario's system layout."""
    key = (
        tuple((name, str(Path(p).resolve())) for name, p in fmu_paths.items()),
        tuple(scenario.connections_to_add),
        tuple(scenario.connections_to_remove),
        tuple(scenario.master.order or ()),
        scenario.master.start,
        scenario.default_wiring,
    )
    master = _MASTERS.get(key)
    if master is not None:
        _MASTERS.move_to_end(key)
        return master
    start = scenario.master.start or (scenario.role("ship").name if scenario.role("ship") else None)
    master = Master(
        fmu_paths,
        prevalidated=[p for p in fmu_paths.values() if Path(p).resolve() in _BUILT],
        add=scenario.connections_to_add,
        remove=scenario.connections_to_remove,
        order=scenario.master.order,
        start=start,
        default_wiring=scenario.default_wiring,
    )
    _MASTERS[key] = master
    while len(_MASTERS) > _MAX_MASTERS:
        _, old = _MASTERS.popitem(last=False)
        old.close()
    return master


def close_masters() -> None:
    """Free every cached master (FMU instances)."""
    while _MASTERS:
        _, m = _MASTERS.popitem()
        m.close()


def _progress_callback(enabled: bool, end_time: float) -> tuple[Callable | None, Callable]:
    """(callback(t, end), close()) : a tqdm bar with ETA on a terminal, else nothing."""
    if not enabled or not sys.stderr.isatty():
        return None, lambda: None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None, lambda: None
    bar = tqdm(
        total=end_time,
        unit="s sim",
        desc="simulating",
        leave=False,
        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]",
    )

    def update(t: float, end: float | None = None) -> None:  # (t) or (t, end) callers
        bar.n = t
        bar.refresh()

    return update, bar.close


def run_scenario(
    scenario: Scenario | Path | str,
    out_dir: Path | str | None = None,
    *,
    algorithm: str | None = None,
    macro_step: float | None = None,
    direct: bool = False,
    progress: bool = False,
    fmus: Mapping[str, Path | str] | None = None,
    plots: bool = True,
) -> RunResult:
    """Run ``scenario`` (a ``Scenario`` or a TOML path); write ``out_dir`` if given.

    ``algorithm`` / ``macro_step`` override the scenario's [master] values (the override is
    validated like the file; with a new step the output interval is kept when it is a whole
    multiple of it, else every step is recorded). ``direct=True`` runs the in-process direct mode
    (``coupling.direct.run_direct``). ``fmus``: model identifier -> FMU path to use
    instead of the build cache. FMU failures do not raise: the result is "incomplete" with the
    error, and what was computed is written. Scenario errors raise ``ScenarioError``.

    ``out_dir`` is locked, checked and staged before any work (``results.folder``: a folder
    in use by another run, a file, a foreign folder or an unwritable parent raise
    ``ResultsFolderError``), and replaced as a whole when the run has been written, so it
    always holds exactly one run.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    overrides: dict[str, Any] = {}
    if algorithm is not None:
        overrides["master.algorithm"] = algorithm
    if macro_step is not None:
        overrides["master.macro_step"] = macro_step
        # keep the file's output interval when it is a whole multiple of the new step,
        # else record every step (a step study must not fail on the recording interval)
        given = scenario.data.get("master", {}).get("output_interval")
        if not isinstance(given, (int, float)) or steps_per_output(given, macro_step) is None:
            overrides["master.output_interval"] = macro_step
    if overrides:
        scenario = scenario.with_values(overrides)
    folder = ResultsFolder(out_dir).open() if out_dir is not None else None
    try:
        result = _run(scenario, direct, fmus, progress)
        if folder is not None:
            write_results(folder.staging, result, plots=plots, scenario=scenario)
            result.out_dir = folder.commit()
    finally:
        if folder is not None:
            folder.close()
    return result


def _run(
    scenario: Scenario, direct: bool, fmus: Mapping[str, Path | str] | None, progress: bool
) -> RunResult:
    m = scenario.master
    update, close_bar = _progress_callback(progress, m.end_time)
    try:
        if direct:
            result = _run_direct(scenario, update)
        else:
            paths = scenario_fmu_paths(scenario, fmus)
            master = master_for(scenario, paths)
            result = master.run(
                m.end_time,
                m.macro_step,
                algorithm=m.algorithm,
                algorithm_options=m.algorithm_options(),
                parameters={s.name: s.parameters for s in scenario.fmus},
                start_values={s.name: s.start_values for s in scenario.fmus},
                tables={f"{s.name}.{k}": v for s in scenario.fmus for k, v in s.tables.items()},
                output_interval=m.output_interval,
                progress=update,
            )
    finally:
        close_bar()
    result.scenario_path = scenario.path
    result.hydrostatics = scenario.hydrostatics
    result.water_depth = scenario.water_depth
    result.hydrodynamics = hydrodynamics_record(scenario)
    result.summary = summary_of(scenario, result)
    return result


def hydrodynamics_record(scenario: Scenario) -> dict[str, Any] | None:
    """run.json's ``"hydrodynamics"``: the ship's model and, for potential flow, where the
    database came from and the fluid memory's orders and fit errors (the fit is
    deterministic: this is the fit the FMU logged at initialisation). None without our
    ShipDynamics (a foreign ship FMU reports its own)."""
    spec = scenario.role("ship")
    if spec is None or spec.fmu_path is not None or spec.model != "ShipDynamics":
        return None
    params = spec.complete
    model = str(params.get("hydrodynamics", "constant"))
    if model != "potential_flow":
        return {"model": model}
    from groundsim.fmus.ship_dynamics.hydro_source import fluid_memory_record

    try:
        return {"model": model, **fluid_memory_record(params)}
    except Exception as error:  # a run that failed at the database: the record says why
        return {"model": model, "error": str(error)}


def _run_direct(scenario: Scenario, progress: Callable | None) -> RunResult:
    # imported here: the FMI runs never need the physics in this process (the FMUs carry
    # their own copies), and importing it costs a whole command about 0.1 s
    from groundsim.orchestrator.coupling import direct

    wall = time.perf_counter()
    try:
        return direct.run_direct(scenario, progress=progress)
    except ScenarioError:
        raise
    except direct.DirectModeError as error:  # refused before it ran: the scenario's fault
        raise ScenarioError(f"{scenario.path or 'scenario'}: {error}") from None
    except Exception as e:  # the direct mode's own failure: record it like an FMU failure
        return RunResult(
            timeseries=TimeSeries([], {}),
            status=INCOMPLETE,
            error=f"direct mode failed: {e}",
            wall_time=time.perf_counter() - wall,
            algorithm="direct",
            macro_step=scenario.master.macro_step,
            end_time=scenario.master.end_time,
            mode="direct",
        )


def summary_of(scenario: Scenario, result: RunResult) -> dict[str, Any] | None:
    """The summary dictionary (``results.summary``), or None when it cannot be made."""
    if len(result.timeseries) == 0:
        return None
    try:
        return summarize(scenario, result.timeseries)
    except (KeyError, ValueError, IndexError) as error:
        result.stats["summary_error"] = f"{type(error).__name__}: {error}"
        return None
