"""The ``ocp`` command line: list, solve, sweep, verify, plot.

Exit codes: 0 solved (or verified), 1 the solve failed or the check did not pass (a result
is still written, with its status) or the result could not be written (e.g. a full disk), 2 bad
input (nothing written), 3 an internal error, 130 interrupted (SIGINT), 143 terminated (SIGTERM).
"""
from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import signal
import sys
import threading
import warnings
from pathlib import Path

from fluid_ocp.problems.status import VERIFY_TOLERANCE

from .args import _STAGE, InputError, add_compile_flag, add_quiet_flag, check_flags, load_spec, solving

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143          # 128 + SIGINT, 128 + SIGTERM
EXTRA_COMMANDS = {}   # filled by the modules that add their own sub-commands


class _Version(argparse.Action):
    """``ocp --version``: the installed distribution's version, looked up only when asked."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from fluid_ocp.ocp._version import package_version

        print(f"ocp (fluid-ocp) {package_version()}")
        parser.exit()


def _parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="ocp", description="Optimal control of a body in an ideal fluid with circulation, "
        "steered by an internal mass and a rotor (Vetchanin & Kilin 2017).")
    top.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    top.add_argument("--version", action=_Version, help="print the version and exit")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sub.add_parser("list", help="named problems with a one-line description",
                   description="List the named problems shipped in problems/.")

    solve = sub.add_parser("solve", help="solve a named problem or a problem file",
                           description="Solve NAME (see `ocp list`) or FILE.toml and write "
                           "results/NAME/ (solution.json, trajectory.csv, controls.csv, plots).")
    _problem_args(solve)
    solve.add_argument("--out", type=Path, help="result folder (default results/NAME)")
    solve.add_argument("--plots", action=argparse.BooleanOptionalAction, default=True,
                       help="draw path and time plots, PNG and PDF (default; --no-plots: data "
                       "files only, `ocp plot DIR` draws them later)")

    sweep = sub.add_parser("sweep", help="sweep the circulation Gamma (or any key), tracking every branch",
                           description="Solve NAME for each Gamma of START:STOP:COUNT (or each point "
                           "of a --grid); each point keeps the best of its own multistart and of "
                           "continuation from each neighbour, rounds repeated until no point "
                           "improves; writes sweep.csv, sweep.nc (the sweep as one dataset, with "
                           "the extra [data]), one folder per point and sweep.png.")
    _problem_args(sweep, gamma=False)
    sweep.add_argument("--gamma", metavar="START:STOP:COUNT",
                       help="Gamma values, e.g. -1:1:21 (contains 0 exactly)")
    sweep.add_argument("--grid", action="append", default=[], metavar="KEY=START:STOP:COUNT",
                       help="a grid axis over any problem key, e.g. Gamma=0:2:11 or target.x=0.2:0.6:5 "
                       "(repeatable: the product grid)")
    sweep.add_argument("--jobs", type=int,
                       help="processes (default the number of cores; at most 4 x the cores, never more "
                       "than a round's solves; the table is the same for any number)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="run the solves on a Dask distributed scheduler (extra [dask]); "
                       "--out must be on a filesystem the workers share")
    sweep.add_argument("--chains", type=int, default=1,
                       help="kept for old command lines; no longer changes anything (every point "
                       "is continued from both neighbours, the table is the same for any value)")
    sweep.add_argument("--resume", action="store_true",
                       help="keep solves already done in --out, recompute missing or failed ones")
    sweep.add_argument("--out", type=Path, help="sweep folder (default results/NAME-sweep)")

    verify = sub.add_parser("verify", help="re-simulate saved controls in the full model",
                            description="Re-simulate the controls of a result (or of every point "
                            "of a sweep) in the full momentum-form model and print the deviation "
                            "from the saved trajectory and from the target or holding point.")
    verify.add_argument("dir", type=Path, help="a result folder or a sweep folder")
    verify.add_argument("--tol", type=float, default=VERIFY_TOLERANCE,
                        help=f"largest full-model deviation accepted (default {VERIFY_TOLERANCE:g})")

    plot = sub.add_parser("plot", help="redraw the plots of saved results",
                          description="Redraw path/time plots of a result, or the sweep plot.")
    plot.add_argument("dir", type=Path, help="a result folder or a sweep folder")

    from . import analysis
    EXTRA_COMMANDS.update(analysis.add_parsers(sub))
    return top


def _problem_args(p: argparse.ArgumentParser, gamma: bool = True):
    p.add_argument("problem", metavar="NAME|FILE.toml", help="a named problem or a problem file")
    from fluid_ocp.problems.spec import METHOD_CHOICES

    p.add_argument("--method", choices=METHOD_CHOICES,
                   help="transcription; both: every start by both, the best kept")
    p.add_argument("--intervals", type=int, help="number of intervals N")
    p.add_argument("--degree", type=int, help="collocation degree (1-9)")
    if gamma:
        p.add_argument("--gamma", type=float, help="circulation Gamma (overrides parameters.Gamma)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a problem key, e.g. bounds.sdot_max=2 or target.x=0.5 (repeatable)")
    p.add_argument("--starts", type=int, help="number of initial guesses (multistart; a transfer "
                   "runs at least this many and more while --budget lasts)")
    p.add_argument("--budget", type=float, metavar="SECONDS",
                   help="wall time of a transfer's screening of starts (default solver.budget)")
    if gamma:                      # `ocp sweep` has its own --jobs (processes over chains)
        p.add_argument("--jobs", type=int, help="processes of a transfer's multistart "
                       "(default solver.jobs, else the number of cores)")
    p.add_argument("--refine", action="store_true", default=None, help="refine the mesh")
    p.add_argument("--max-seconds", type=float, help="wall-time limit of each IPOPT run")
    p.add_argument("--max-iter", type=int, help="IPOPT iteration limit")
    p.add_argument("--verbose", action="store_true", help="let IPOPT print")
    add_compile_flag(p)
    add_quiet_flag(p)


def _solve_kwargs(args) -> dict:
    return dict(method=args.method, intervals=args.intervals, degree=args.degree,
                starts=args.starts, refine=args.refine, max_seconds=args.max_seconds,
                max_iter=args.max_iter, verbose=args.verbose, compile=args.compile)


def cmd_list(args) -> int:
    from fluid_ocp.problems import load_problem, names

    width = max(map(len, names()))
    for name in names():
        print(f"{name:<{width}}  {load_problem(name).description}")
    return EXIT_OK


def cmd_solve(args) -> int:
    from fluid_ocp.problems.solve import solve
    from fluid_ocp.problems.store import check_destination

    spec = load_spec(args)
    check_flags(spec, args)
    out = args.out or Path("results") / spec.name
    check_destination(out, "result")      # before the solve: a refused --out creates nothing
    solving()
    from .progress import Progress

    starts = args.starts or spec.solver["starts"]
    runs = starts * (2 if (args.method or spec.solver["method"]) == "both" else 1)
    with Progress(f"{spec.name} starts", runs, quiet=args.quiet, unit="run") as bar:
        result = solve(spec, progress=bar, **_solve_kwargs(args), budget=args.budget, jobs=args.jobs)
        bar.phase("write" + (" and plot" if args.plots else ""), 1)
        result.save(out, draw=_plotter() if args.plots else None)      # Outcome.save
        bar(1, 1)
    r = result.record
    status = r["status"] if r["success"] else f"{r['status']} ({r.get('message') or r.get('return_status')})"
    print(f"{spec.name}: {status}  objective {r['objective']:.8g}  T {r['final_time']:.6g}  "
          f"iterations {r['iterations']}  solve {r['timings']['t_solve']:.2f}s  "
          f"full-model deviation {r['verification'].get('full_model_max_deviation', float('nan')):.2e}")
    if r.get("status_reason"):
        print(f"  {r['status']}: {r['status_reason']}")
    if len(r.get("attempts") or []) > 1:
        print(f"  {len(r['attempts'])} attempts: " + "; ".join(
            f"{a['change']} -> {a['status']}" for a in r["attempts"]))
    if r.get("multistart"):
        print(f"  {how_sure(r['multistart'])}")
    print(f"  wrote {out}/")
    return EXIT_OK if r["success"] else EXIT_FAILED


def _plotter():
    """cli.plots.save_result_plots, imported only when something is drawn (matplotlib is slow to load)."""
    from .plots import save_result_plots

    return save_result_plots


def how_sure(ms: dict) -> str:
    """The multistart line of `ocp solve` (:func:`fluid_ocp.problems.solve.search_text`)."""
    from fluid_ocp.problems.solve import search_text

    return search_text(ms)


def cmd_sweep(args) -> int:
    from fluid_ocp.problems.store import check_destination
    from fluid_ocp.problems.sweep import check_size, parse_axis, parse_range, run_sweep

    from .sweep import SweepProgress, drawer

    if args.chains < 1:
        raise InputError(f"--chains: must be >= 1, got {args.chains}")
    axes = [("parameters.Gamma", parse_range(args.gamma))] if args.gamma else []
    axes += [parse_axis(text) for text in args.grid]
    if not axes:
        raise InputError("give --gamma START:STOP:COUNT or at least one --grid KEY=START:STOP:COUNT")
    if len({k for k, _ in axes}) != len(axes):
        raise InputError("a key is swept twice")
    check_size(axes)
    spec = load_spec(args)
    check_flags(spec, args)
    for key, values in axes:      # every point is validated before anything is solved
        for value in values:
            spec.with_overrides({key: value}, source="--gamma" if args.gamma and key == "parameters.Gamma" else "--grid")
    if args.scheduler:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise InputError("--scheduler needs Dask: python -m pip install -e \".[dask]\"") from None
    out = args.out or Path("results") / f"{spec.name}-sweep"
    check_destination(out, "sweep")
    solving()
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    rows = run_sweep(spec, axes, out, jobs=jobs, chains=args.chains, resume=args.resume,
                     solve_kwargs={**_solve_kwargs(args), "jobs": 1,
                                  # deterministic points: exactly the starts asked for, unless a
                                  # --budget is given (a wall-clock budget depends on the machine)
                                  "budget": 0.0 if args.budget is None else args.budget},
                     scheduler=args.scheduler,     # sweep --jobs runs chains in processes
                     progress=SweepProgress(spec.name, enabled=not args.quiet),
                     draw=drawer(spec.name))
    failed = [r for r in rows if not r["success"]]
    print(f"{spec.name}: {len(rows) - len(failed)}/{len(rows)} points solved; wrote {out}/sweep.csv")
    return EXIT_OK if not failed else EXIT_FAILED


def cmd_verify(args) -> int:
    from fluid_ocp.problems.recheck import verdict
    from fluid_ocp.problems.store import SavedFileError, verify_folder

    if not (math.isfinite(args.tol) and args.tol >= 0):
        raise InputError(f"--tol: must be a finite number >= 0, got {args.tol}")
    folders = _result_folders(args.dir)
    if not folders:
        raise InputError(f"{args.dir}: a sweep without any point folder; nothing to verify")
    failed = 0
    for folder in folders:
        try:
            report = verify_folder(folder)
        except SavedFileError as exc:          # fails closed: a file that cannot be checked
            print(f"{folder}: FAILED: {exc}")
            failed += 1
            continue
        box = report.get("full_model_box_deviation")        # holds: max |x - x*|, |y - y*|
        print(f"{folder}: full-model deviation from the saved trajectory {report['deviation']:.3e}; "
              f"{report['goal_label']} {report['goal']:.3e}"
              + (f"; largest per-axis box deviation {max(box):.3e}" if box else ""))
        for problem in verdict(report, args.tol):
            print(f"{folder}: FAILED: {problem}")
        failed += bool(verdict(report, args.tol))
    return EXIT_OK if not failed else EXIT_FAILED


def cmd_plot(args) -> int:
    from .plots import replot

    for folder in _result_folders(args.dir, sweep_itself=True):
        replot(folder)
        print(f"plotted {folder}")
    return EXIT_OK


def _result_folders(folder: Path, sweep_itself: bool = False) -> list[Path]:
    if (folder / "solution.json").is_file():
        return [folder]
    if (folder / "sweep.csv").is_file():
        subs = sorted(p.parent for p in folder.glob("*/solution.json"))
        return ([folder] if sweep_itself else []) + subs
    raise InputError(f"{folder}: not a result folder (no solution.json) nor a sweep (no sweep.csv)")


COMMANDS = {"list": cmd_list, "solve": cmd_solve, "sweep": cmd_sweep, "verify": cmd_verify,
            "plot": cmd_plot}


def _attach_negative_values(argv: list[str]) -> list[str]:
    """``--gamma -1:1:21`` -> ``--gamma=-1:1:21``.

    argparse reads a value that starts with "-" as the next option unless it looks like a plain
    negative number, so a sweep range from a negative Gamma would be refused.
    """
    out, i = [], 0
    while i < len(argv):
        item = argv[i]
        if (item.startswith("--") and "=" not in item and i + 1 < len(argv)
                and re.match(r"-\.?\d", argv[i + 1])):
            out.append(f"{item}={argv[i + 1]}")
            i += 2
        else:
            out.append(item)
            i += 1
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    _plain_streams()
    args = _parser().parse_args(_attach_negative_values(argv))
    from fluid_ocp.problems import terminate_on_sigterm

    _STAGE["solving"] = False
    here = threading.current_thread() is threading.main_thread()   # signals are set only there
    previous = signal.getsignal(signal.SIGTERM) if here else None
    if here:
        terminate_on_sigterm()         # SIGTERM raises, so workers and temporaries are cleaned up
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_line(args.command)
            return _run(args)
    finally:
        if here:
            signal.signal(signal.SIGTERM, previous)


def _run(args) -> int:
    """The command, its errors mapped to one line and an exit code."""
    from fluid_ocp.problems import ProblemError, Terminated
    from fluid_ocp.problems.store import OutputError, SavedFileError, WriteError

    try:
        return {**COMMANDS, **EXTRA_COMMANDS}[args.command](args)
    except (ProblemError, InputError, OutputError, SavedFileError) as exc:
        print(f"ocp {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except WriteError as exc:         # e.g. a full disk: the solve ran, its folder could not be written
        print(f"ocp {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        print(f"ocp {args.command}: {what}; finished results are kept", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
    except BrokenPipeError:           # e.g. `ocp solve ... | head -1`
        sys.stdout = open(os.devnull, "w")
        return EXIT_OK
    except (OSError, KeyError, ValueError) as exc:
        if args.debug:
            raise
        if _STAGE["solving"]:             # not the input's fault: it was checked before
            print(f"ocp {args.command}: internal error after the solve started: "
                  f"{type(exc).__name__}: {exc} (run with --debug for the traceback)", file=sys.stderr)
            return EXIT_INTERNAL
        print(f"ocp {args.command}: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except Exception as exc:          # a bug: one line here, the traceback with --debug
        if args.debug:
            raise
        print(f"ocp {args.command}: internal error: {type(exc).__name__}: {exc} "
              f"(run with --debug for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


def _plain_streams() -> None:
    """Never fail on printing a name the terminal's encoding cannot show (e.g. a non-ASCII
    folder under PYTHONIOENCODING=ascii): such characters are printed as escapes."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            with contextlib.suppress(ValueError, OSError):
                reconfigure(errors="backslashreplace")


def _warning_line(command: str):
    """A ``warnings.showwarning`` that prints one line: ``ocp COMMAND: warning: message``."""
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"ocp {command}: warning: {message}", file=sys.stderr)
    return show


if __name__ == "__main__":
    sys.exit(main())
