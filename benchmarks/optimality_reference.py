"""Reference optima of the optimality benchmark: one large multistart per transfer (slow).

Each case is screened from STARTS starts (the gait plans, then seeded ones) on a grid twice
as fine as the default solve's, with the default search's screen (one RK4 step per interval,
compiled kernels), with no time budget; the best POLISH optima are refined with switch
refinement. A stored reference that is lower than the new run's optimum is kept. Writes
benchmarks/optimality_reference.json with the values, the command and the date. Run it in
the background; 1000 starts take about a minute per case on 2 cores.

    python benchmarks/optimality_reference.py [--starts 60] [--only LABEL] [--jobs 2] [--out FILE]
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from optimality_cases import CASES, HERE, load_case  # noqa: E402

OUT = HERE / "optimality_reference.json"


def reference(spec, starts: int, factor: int, polish: int, jobs: int = 1) -> dict:
    from fluid_ocp.ocp.search.multistart import search
    from fluid_ocp.problems.build import build, start_sequence
    from fluid_ocp.problems.solve import SCREEN_SUBSTEPS, screening_intervals

    built = build(spec)
    if not built.plans:          # e.g. a fixed mass: no gait plans, the default is no search
        return None
    n, why = screening_intervals(built, spec.solver["intervals"])
    sv = spec.solver
    t0 = time.perf_counter()
    sol = search(lambda: built.problem, start_sequence(built), method=sv["method"],
                 mesh=factor * n, min_starts=starts, budget=None, jobs=jobs, polish=polish,
                 switches=0.25, max_passes=6, degree=sv["degree"], scheme=sv["scheme"],
                 substeps=sv["substeps"], ipopt={"max_iter": sv["max_iter"]}, progress=_progress(t0),
                 screen_options={"substeps": min(SCREEN_SUBSTEPS, sv["substeps"])}, compile=True)
    ms = sol.multistart
    return {"objective": sol.objective, "status": sol.status, "intervals": int(sol.u.shape[0]),
            "screen_intervals": factor * n, "starts": ms["starts"], "reached_best": ms["reached_best"],
            "optima": len(ms["optima"]), "polished": ms["polished"],
            # the screened objective of every start (NaN: failed), to judge a start order offline
            "screened": [round(v, 9) if math.isfinite(v) else None for v in ms["objectives"]],
            "seconds": time.perf_counter() - t0}


def _progress(t0):
    """A progress line every 10 screened starts (the log of a background run)."""
    def show(done, total, best):
        if done % 10 == 0 or done == total:
            print(f"  {done}/{total} screened, best {best}, {time.perf_counter() - t0:.0f} s", flush=True)
    return show


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=60)
    ap.add_argument("--factor", type=int, default=2, help="screening grid / default screening grid")
    ap.add_argument("--polish", type=int, default=4)
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (the result does not depend on it)")
    ap.add_argument("--only", action="append", default=[])
    ap.add_argument("--out", type=Path, default=OUT, help="the json updated (default: the stored reference)")
    args = ap.parse_args(argv)
    out = args.out
    data = json.loads(out.read_text()) if out.exists() else {"cases": {}}
    for label, problem, overrides in CASES:
        if args.only and label not in args.only:
            continue
        row = reference(load_case(problem, overrides), args.starts, args.factor, args.polish, args.jobs)
        if row is None:
            print(f"{label}: no gait plans (no search to compare), skipped", flush=True)
            continue
        row.update(command=" ".join(["python", "benchmarks/optimality_reference.py", *(argv or sys.argv[1:])]),
                   date=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"))
        stored = data["cases"].get(label)
        # the best optimum known: a stored reference that is lower stays (with its command)
        kept = stored is not None and math.isfinite(stored.get("objective") or math.nan) and not (
            row["objective"] < stored["objective"])
        if not kept:
            data["cases"][label] = row
            out.write_text(json.dumps(data, indent=1) + "\n")      # after every case: partial runs count
        print(f"{label}: {row['objective']:.8g} ({row['status']}, {row['starts']} starts, "
              f"{row['reached_best']} reached it, N = {row['intervals']}, {row['seconds']:.0f} s)"
              + (f"; the stored {stored['objective']:.8g} is lower or equal and stays" if kept else ""),
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
