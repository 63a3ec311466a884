"""What the sub-commands share: bad-input errors, the stage of a run, the common flags and the
problem with its command-line overrides (cli.main and cli.analysis both use them)."""
from __future__ import annotations

import argparse
import math


class InputError(Exception):
    """Bad input from the command line; reported as one line with exit code 2."""


_STAGE = {"solving": False}


def solving() -> None:
    """Mark that a command starts to solve: from here an unexpected exception is an internal
    error (exit 3), never "bad input" (exit 2), since the input was checked before."""
    _STAGE["solving"] = True


def add_quiet_flag(p: argparse.ArgumentParser):
    from .progress import add_quiet_flag as add

    add(p)


def add_compile_flag(p: argparse.ArgumentParser):
    p.add_argument("--compile", action=argparse.BooleanOptionalAction, default=None,
                   help="compile the interval kernels to C, cached on disk (a one-time cost of "
                   "up to ~20 s per model and discretization, then 3-10x faster solves; default: "
                   "$OCP_COMPILE, else off; a transfer's multistart search and a sweep's warm solves "
                   "compile unless --no-compile or OCP_COMPILE=0)")


def load_spec(args):
    """The validated spec with --set and --gamma applied (raises ProblemError)."""
    from fluid_ocp.problems import ProblemError, load_problem, parse_value

    spec = load_problem(args.problem)
    overrides = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ProblemError("--set", item, "expected KEY=VALUE, e.g. bounds.sdot_max=2")
        overrides[key.strip()] = parse_value(value.strip())
    if overrides:                 # an error about these keys is --set's, not the problem file's
        spec = spec.with_overrides(overrides, source="--set")
    if getattr(args, "gamma", None) is not None and not isinstance(args.gamma, str):
        spec = spec.with_overrides({"parameters.Gamma": args.gamma}, source="--gamma")
    return spec


#: Solver flags and the problem-file keys whose schema (problems/spec.py) validates them.
FLAG_KEYS = {"intervals": "solver.intervals", "degree": "solver.degree",
             "starts": "solver.starts", "max_iter": "solver.max_iter", "budget": "solver.budget"}


def check_flags(spec, args) -> None:
    """Validate the solver flags with the problem schema (one set of ranges), naming the flag."""
    from fluid_ocp.problems import ProblemError

    given = {key: getattr(args, attr) for attr, key in FLAG_KEYS.items()
             if getattr(args, attr, None) is not None}
    try:
        spec.with_overrides(given)
    except ProblemError as exc:
        flags = {key: attr for attr, key in FLAG_KEYS.items()}
        if exc.key not in flags:
            raise
        raise InputError(f"--{flags[exc.key].replace('_', '-')}: {exc.reason}") from None
    _check_jobs(spec, args)
    seconds = getattr(args, "max_seconds", None)
    if seconds is not None and not (math.isfinite(seconds) and seconds > 0):
        raise InputError(f"--max-seconds: must be > 0, got {seconds}")


def _check_jobs(spec, args) -> None:
    """--jobs (or the problem file's solver.jobs) within the pool's bound, 4 x the cores."""
    from fluid_ocp.problems import check_jobs

    jobs, what = getattr(args, "jobs", None), "--jobs"
    if jobs is None and args.command == "solve" and spec.solver["jobs"] is not None:
        jobs, what = spec.solver["jobs"], f"{spec.source}: solver.jobs"
    if jobs is not None:
        try:
            check_jobs(jobs, what)
        except ValueError as exc:
            raise InputError(str(exc)) from None
