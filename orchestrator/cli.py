"""The ``groundsim`` command line.

    groundsim run SCENARIO [--out DIR] [--algorithm NAME] [--step H] [--direct]
                  [--direct-coupling every_stage|macro_step] [--no-plots]
    groundsim plot RESULTS_DIR
    groundsim build-fmus --out DIR
    groundsim sweep SWEEP --out DIR [--workers N] ...     groundsim report DIR
    groundsim export-osp SCENARIO DIR                      groundsim export-ssp SCENARIO FILE
    groundsim host-env   (shell exports for native FMI hosts such as ecos)

User errors (bad scenario, missing file) print one line ``groundsim: error: ...`` and exit
with status 2, without a traceback; a run that ends incomplete exits with status 1 after
writing what it computed. A progress bar with ETA is shown on a terminal; logs are quiet
unless ``-v``.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from groundsim.orchestrator.coupling import stop
from groundsim.orchestrator.coupling.algorithms import ALGORITHMS
from groundsim.orchestrator.coupling.connections import CouplingError
from groundsim.orchestrator.coupling.master import FmuLoadError, exit_process
from groundsim.orchestrator.results.folder import ResultsFolder, ResultsFolderError
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import ScenarioError, load_scenario

# Each other command imports its own machinery (sweeps and Dask, OSP/SSP export, plotting,
# the FMU builder) when it runs: a plain `groundsim run` then does not pay for them (about
# 0.1 s of a 1-s command).

EXIT_INCOMPLETE = 1
EXIT_USAGE = 2

#: summary rows of the results table: key, label, unit, scale
_TABLE = (
    ("stopping_distance", "stopping distance", "m", 1.0),
    ("max_penetration", "max penetration", "m", 1.0),
    ("damage_length", "damage length", "m", 1.0),
    ("damage_width", "damage width", "m", 1.0),
    ("dissipated_energy", "dissipated energy", "MJ", 1e-6),
    ("friction_energy", "friction energy", "MJ", 1e-6),
    ("initial_kinetic_energy", "initial kinetic energy", "MJ", 1e-6),
    ("energy_balance_error", "energy balance error", "%", 100.0),
    ("inner_bottom_breached", "inner bottom breached", "", 1.0),
    ("final_heel", "final heel", "deg", 57.29577951308232),
    ("final_trim", "final trim", "deg", 57.29577951308232),
    ("max_bow_rise", "max bow rise", "m", 1.0),
)


def summary_table(summary: dict[str, Any]) -> str:
    """A short aligned text table of the summary values."""
    lines = []
    for key, label, unit, scale in _TABLE:
        if key not in summary:
            continue
        value = summary[key]
        if isinstance(value, bool) or value is None:
            text = str(value).lower() if value is not None else "n/a"
        else:
            text = f"{float(value) * scale:.4g}"
        lines.append(f"  {label:<24} {text:>12} {unit}")
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="groundsim", description="Two-way coupled ship grounding co-simulation."
    )
    p.add_argument("-v", "--verbose", action="store_true", help="show log messages")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scenario file (TOML, or an .ssp archive)")
    r.add_argument("scenario", type=Path)
    r.add_argument(
        "--out", type=Path, default=None, help="results folder (default: results/<name>)"
    )
    r.add_argument(
        "--algorithm",
        choices=sorted(ALGORITHMS),
        default=None,
        help="coupling algorithm (overrides [master].algorithm)",
    )
    r.add_argument(
        "--step",
        type=float,
        default=None,
        help="macro step [s] (overrides the file; the output interval is kept if it is a "
        "multiple of it, else every step is recorded)",
    )
    r.add_argument("--direct", action="store_true", help="direct mode (no FMI)")
    r.add_argument(
        "--direct-coupling",
        choices=("every_stage", "macro_step"),
        default=None,
        help="direct mode's coupling (implies --direct; overrides [master].direct_coupling): "
        "every_stage = the coupling-free reference, macro_step = the co-simulation's "
        "Gauss-Seidel results without FMI",
    )
    r.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    pl = sub.add_parser("plot", help="(re)draw the plots of a results folder")
    pl.add_argument("results", type=Path)
    b = sub.add_parser("build-fmus", help="build every FMU from source")
    b.add_argument("--out", type=Path, required=True)
    _add_sweep_commands(sub)
    _add_interop_commands(sub)
    return p


class _UserError(Exception):
    pass


def _cmd_run(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    if args.direct_coupling is not None:
        args.direct = True
        scenario = scenario.with_values({"master.direct_coupling": args.direct_coupling})
    out = args.out or Path("results") / args.scenario.stem
    result = run_scenario(
        scenario,
        out,
        algorithm=args.algorithm,
        macro_step=args.step,
        direct=args.direct,
        progress=True,
        plots=not args.no_plots,
    )
    mode = (
        f"direct, {scenario.master.direct_coupling}" if args.direct else f"FMI, {result.algorithm}"
    )
    print(
        f"{scenario.title}: {result.status} ({mode}, macro step {result.macro_step:g} s, "
        f"wall {result.wall_time:.2f} s)"
    )
    if result.summary:
        print(summary_table(result.summary))
    print(f"results in {out}")
    if not result.complete:
        print(f"groundsim: run {result.status}: {result.error}", file=sys.stderr)
        return EXIT_INCOMPLETE
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from groundsim.orchestrator.results.plots import plot_results
    from groundsim.orchestrator.results.store import read_results

    try:
        ts, summary, record = read_results(args.results)
    except FileNotFoundError as error:
        raise _UserError(str(error)) from None
    scenario = None
    if record.get("scenario") and Path(record["scenario"]).is_file():
        try:
            scenario = load_scenario(record["scenario"])
        except ScenarioError:
            scenario = None  # the file changed since the run: plot without its particulars
    if len(ts) < 2:
        raise _UserError(f"{args.results}: fewer than two output rows, nothing to plot")
    folder = ResultsFolder(args.results).lock()  # not while a run replaces the folder
    try:
        for path in plot_results(ts, args.results, scenario=scenario, summary=summary):
            print(path)
    finally:
        folder.close()
    return 0


def _cmd_build(args: argparse.Namespace) -> int:
    from groundsim.orchestrator.fmu_build import build_all

    for path in build_all(args.out):
        print(path)
    return 0


# --- sweeps -------------------------------------------------------------------------------------
def _add_sweep_commands(subparsers: Any) -> None:
    """Register ``sweep`` and ``report``."""
    p = subparsers.add_parser(
        "sweep",
        help="run a parametric/probabilistic sweep of a scenario (resumable)",
        description="Run every case of SWEEP (a sweep TOML file) on Dask worker processes; "
        "re-running the same command resumes.",
    )
    p.add_argument("sweep", type=Path, help="sweep file (TOML)")
    p.add_argument("--out", type=Path, required=True, help="output folder (resumed if it exists)")
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes of the embedded Dask LocalCluster (default: CPU count; "
        "0: run in this process without Dask)",
    )
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    p.add_argument(
        "--direct",
        action="store_true",
        help="direct mode (no FMI): the same physics in-process; not faster",
    )
    p.add_argument(
        "--no-retry-failed",
        action="store_true",
        help="do not rerun cases recorded as failed by an earlier run",
    )
    p.add_argument(
        "--summary-only",
        action="store_true",
        help="keep each case's summary and run record but not its time series",
    )
    p.add_argument(
        "--runner",
        default=None,
        help="custom case runner 'package.module:function' (scenario, direct=...) -> RunResult",
    )
    p.set_defaults(func=_cmd_sweep)

    r = subparsers.add_parser(
        "report",
        help="histograms, breach probability and sensitivities of a sweep's results",
        description="Write PNG plots and report.md into DIR (a sweep output folder).",
    )
    r.add_argument("dir", type=Path, help="sweep output folder")
    r.add_argument("--confidence", type=float, default=0.95, help="confidence level (0.95)")
    r.set_defaults(func=_cmd_report)


def _cmd_sweep(args: Any) -> int:
    from groundsim.orchestrator.sweeps.design import SweepError
    from groundsim.orchestrator.sweeps.runner import run_sweep

    if logging.getLogger().getEffectiveLevel() > logging.DEBUG:  # quiet unless groundsim -v
        import distributed  # noqa: F401  (its import configures its loggers: then override)

        for name in ("distributed", "distributed.scheduler", "distributed.nanny"):
            logging.getLogger(name).setLevel(logging.ERROR)

    try:
        outcome = run_sweep(
            args.sweep,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            direct=args.direct,
            progress=True,
            runner=args.runner,
            retry_failed=not args.no_retry_failed,
            timeseries=not args.summary_only,
        )
    except (SweepError, ScenarioError) as error:
        print(f"groundsim sweep: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "groundsim sweep: interrupted; finished cases are kept, run the same command to resume",
            file=sys.stderr,
        )
        return 130
    print(
        f"{outcome.n_cases} cases: {outcome.complete} complete, {outcome.failed} failed, "
        f"{outcome.invalid} invalid, {outcome.missing} missing; {outcome.ran} run now, "
        f"{outcome.skipped} skipped; {outcome.wall_time:.1f} s; table {outcome.table}"
    )
    if outcome.interrupted:  # a signal's stop request: entry_point reports 143 for SIGTERM
        print(
            "groundsim sweep: interrupted; finished cases are kept, run the same command to resume",
            file=sys.stderr,
        )
        return 130
    return 0 if outcome.missing == 0 else 1


def _cmd_report(args: Any) -> int:
    from groundsim.orchestrator.sweeps.report import make_report

    try:
        path = make_report(args.dir, confidence=args.confidence)
    except (FileNotFoundError, ValueError) as error:
        print(f"groundsim report: error: {error}", file=sys.stderr)
        return 2
    print(f"report: {path}")
    return 0


# --- interop -------------------------------------------------------------------------------------
def _add_interop_commands(subparsers: Any) -> None:
    """Register ``export-osp``, ``export-ssp`` and ``host-env`` on the ``groundsim`` subparsers
    object."""
    p = subparsers.add_parser(
        "export-osp",
        help="write the system as an OSP folder (OspSystemStructure.xml, FMUs, OSP-IS files)",
        description="Copy the scenario's FMUs into DIR and write OspSystemStructure.xml and "
        "<Model>_OspModelDescription.xml for OSP libcosim (docs/interop.md).",
    )
    p.add_argument("scenario", type=Path, help="scenario file (TOML or .ssp)")
    p.add_argument("dir", type=Path, help="output folder (created)")
    p.add_argument(
        "--group-connections",
        action="store_true",
        help="connect whole variable groups (mechanical ports, positions) as "
        "VariableGroupConnections where they match",
    )
    p.set_defaults(func=_cmd_export_osp)
    s = subparsers.add_parser(
        "export-ssp",
        help="write the system as an SSP 1.0 archive (.ssp)",
        description="Write FILE.ssp: SystemStructure.ssd, the FMUs under resources/ and one "
        ".ssv parameter set per component (docs/interop.md).",
    )
    s.add_argument("scenario", type=Path, help="scenario file (TOML or .ssp)")
    s.add_argument("file", type=Path, help="archive to write (.ssp)")
    s.set_defaults(func=_cmd_export_ssp)
    h = subparsers.add_parser(
        "host-env",
        help="print the environment a native FMI host (ecos, cosim) needs to load the FMUs",
        description="Print LD_PRELOAD (libpython), PYTHONHOME and PYTHONPATH (numpy, scipy) as "
        'shell export lines: eval "$(groundsim host-env)"; ecos simulate ... '
        "(docs/interop.md, Native hosts).",
    )
    h.set_defaults(func=_cmd_host_env)


def _cmd_export_osp(args: Any) -> int:
    from groundsim.orchestrator.interop.osp import export_osp
    from groundsim.orchestrator.ssd import InteropError

    try:
        path = export_osp(args.scenario, args.dir, groups=args.group_connections)
    except InteropError as error:
        print(f"groundsim: error: {error}", file=sys.stderr)
        return 2
    print(path)
    return 0


def _cmd_host_env(args: Any) -> int:
    import shlex

    from groundsim.orchestrator.interop.host_env import HostEnvError, host_env

    try:
        env = host_env()
    except HostEnvError as error:
        print(f"groundsim: error: {error}", file=sys.stderr)
        return 2
    for name, value in env.items():
        print(f"export {name}={shlex.quote(value)}")
    return 0


def _cmd_export_ssp(args: Any) -> int:
    from groundsim.orchestrator.interop.ssp import export_ssp
    from groundsim.orchestrator.ssd import InteropError

    if args.file.suffix.lower() != ".ssp":
        print(f"groundsim: error: {args.file}: the archive name must end in .ssp", file=sys.stderr)
        return 2
    try:
        path = export_ssp(args.scenario, args.file)
    except InteropError as error:
        print(f"groundsim: error: {error}", file=sys.stderr)
        return 2
    print(path)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``groundsim`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    commands = {"run": _cmd_run, "plot": _cmd_plot, "build-fmus": _cmd_build}
    try:
        return commands.get(args.command, getattr(args, "func", None))(args)
    except (
        ScenarioError,
        CouplingError,
        FmuLoadError,
        ResultsFolderError,
        _UserError,
        FileNotFoundError,
    ) as error:
        print(f"groundsim: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("groundsim: interrupted", file=sys.stderr)
        return 130


#: exit status after a signal: 128 + its number, the shell's convention
EXIT_SIGNALLED = {signal.SIGINT: 130, signal.SIGTERM: 143}


def _on_signal(signum: int, frame: Any) -> None:  # pragma: no cover - signal handler
    """SIGINT (Ctrl-C) and SIGTERM (timeout, batch schedulers, docker stop) stop the run at
    the next macro step, between FMU calls; a second one stops at once."""
    if stop.stop_requested():
        raise KeyboardInterrupt
    stop.request_stop(signum)


def entry_point() -> None:  # pragma: no cover - process exit
    """The ``groundsim`` console script: ``main``, then ``exit_process`` (no native teardown)."""
    for signum in EXIT_SIGNALLED:
        signal.signal(signum, _on_signal)
    code = main()
    if stop.REQUESTS:
        code = EXIT_SIGNALLED[signal.Signals(stop.REQUESTS[0])]
    exit_process(code)


if __name__ == "__main__":  # pragma: no cover
    entry_point()
