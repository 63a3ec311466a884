"""How far is each point of a default ``ocp sweep`` from the best value known at that point?

The benchmark (issue 12, the sweep part of deliverable 6; a script, not a timed test):

1. runs the default sweep (``problems.sweep.run_sweep`` with the problem file's solver settings,
   as ``ocp sweep NAME --gamma RANGE`` does) into a temporary folder;
2. solves every point cold with ``--cold-starts`` starts (16 by default);
3. reads the stored reference (a per-point multistart with many starts, made once with
   ``--make-reference`` and stored in benchmarks/ with the command that made it);

and prints, per point, the sweep's value, which source won, the 16-start value, the reference,
and the gap to the best of all three; then the worst gap against the 0.1 % target and whether
the sweep is never worse than the 16-start cold solve (to 1e-6 relative).

    python benchmarks/sweep_optimality.py                    # the benchmark
    python benchmarks/sweep_optimality.py --make-reference   # the stored reference (slow)
"""
from __future__ import annotations

import argparse
import json
import shlex
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
TARGET = 1e-3          # every point within 0.1 % of the best value known
SAME = 1e-6            # "never worse than the 16-start cold solve", to this relative tolerance


def reference_path(name: str) -> Path:
    return HERE / f"sweep_reference_{name}.json"


def cold(args):
    """One point solved cold with ``starts`` starts: (objective or NaN, status)."""
    from fluid_ocp import problems
    from fluid_ocp.problems.solve import solve

    name, gamma, starts, compile_ = args
    spec = problems.load_problem(name).with_overrides({"parameters.Gamma": gamma})
    r = solve(spec, starts=starts, compile=compile_).record
    return (float(r["objective"]) if r["success"] else float("nan")), r["status"]


def cold_all(name, gammas, starts, jobs, compile_):
    work = [(name, g, starts, compile_) for g in gammas]
    if jobs == 1:
        return [cold(w) for w in work]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(cold, work))


def make_reference(opts, gammas):
    t0 = time.perf_counter()
    values = cold_all(opts.problem, gammas, opts.starts, opts.jobs, opts.compile)
    from fluid_ocp import problems
    spec = problems.load_problem(opts.problem)
    data = {
        "what": f"per-point cold multistart, {opts.starts} starts, the problem file's solver "
                "settings otherwise (problems.solve.solve(spec, starts=...))",
        "command": "python benchmarks/sweep_optimality.py " + shlex.join(sys.argv[1:]),
        "problem": opts.problem,
        "intervals": spec.solver["intervals"],
        "method": spec.solver["method"],
        "starts": opts.starts,
        "gamma": gammas,
        "objective": [v for v, _ in values],
        "status": [s for _, s in values],
        "wall_seconds": round(time.perf_counter() - t0, 1),
    }
    path = reference_path(opts.problem)
    path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {path} ({data['wall_seconds']} s)")


def benchmark(opts, gammas) -> int:
    from fluid_ocp.problems.sweep import run_sweep
    from fluid_ocp import problems
    path = reference_path(opts.problem)
    spec = problems.load_problem(opts.problem)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as out:
        rows = run_sweep(spec, gammas, Path(out), jobs=opts.jobs,
                         solve_kwargs={"compile": opts.compile})
    t_sweep = time.perf_counter() - t0
    t0 = time.perf_counter()
    cold16 = [v for v, _ in cold_all(opts.problem, gammas, opts.cold_starts, opts.jobs, opts.compile)]
    t_cold = time.perf_counter() - t0
    ref = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None  # read last
    if ref is None or ref["gamma"] != gammas:
        print(f"no reference for Gamma = {opts.gamma} in {path.name} (make it with --make-reference): "
              "gaps against the sweep and the cold solves only")
        ref = {"starts": "no", "objective": [None] * len(gammas)}
    print(f"{opts.problem}, Gamma {opts.gamma} ({len(gammas)} points), N = {spec.solver['intervals']}: "
          f"default sweep {t_sweep:.1f} s wall; {opts.cold_starts}-start cold solves {t_cold:.1f} s; "
          f"reference: {ref['starts']}-start multistart ({path.name})")
    print(f"{'gamma':>7} {'sweep':>10} {'source':>12} {'cold' + str(opts.cold_starts):>10} "
          f"{'reference':>10} {'best':>10} {'gap':>9} {'vs cold':>8}")
    gaps, worse = [], 0
    for row, c, r in zip(rows, cold16, ref["objective"]):
        s = row["objective"] if row["success"] else float("nan")
        known = np.array([s, c, np.nan if r is None else r], float)
        best = np.nanmin(known) if np.isfinite(known).any() else np.nan
        gap = s / best - 1 if np.isfinite(s) else np.inf
        bad = not np.isfinite(s) or (np.isfinite(c) and s > c * (1 + SAME))
        worse += bad
        gaps.append(gap)
        print(f"{row['gamma']:>7.3f} {s:>10.6g} {row.get('source') or '-':>12} {c:>10.6g} "
              f"{np.nan if r is None else r:>10.6g} {best:>10.6g} {100 * gap:>8.3f}% "
              f"{'WORSE' if bad else 'ok':>8}")
    worst = max(gaps)
    print(f"worst gap per point {100 * worst:.3f} % (target {100 * TARGET:.1f} %): "
          f"{'met' if worst <= TARGET else 'NOT met'}; "
          f"never worse than the {opts.cold_starts}-start cold solve: "
          f"{'yes' if not worse else f'no, at {worse} point(s)'}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="transfer-circle")
    parser.add_argument("--gamma", default="-1:1:11", help="START:STOP:COUNT (default -1:1:11)")
    parser.add_argument("--make-reference", action="store_true",
                        help="solve every point with --starts starts and store the reference")
    parser.add_argument("--starts", type=int, default=48, help="starts of the reference (48)")
    parser.add_argument("--cold-starts", type=int, default=16, help="starts of the cold check (16)")
    parser.add_argument("--jobs", type=int, default=1, help="processes (default 1)")
    parser.add_argument("--compile", action="store_true", help="compiled kernels (same optimum)")
    opts = parser.parse_args(argv)
    from fluid_ocp.problems.sweep import parse_range

    gammas = parse_range(opts.gamma)
    if opts.make_reference:
        make_reference(opts, gammas)
        return 0
    return benchmark(opts, gammas)


if __name__ == "__main__":
    sys.exit(main())
