"""Reference optima of the generated family (benchmarks/family.py): long searches, run rarely.

Each case is screened from 1000 starts (the gait plans, the spins, then seeded starts) on the
default's screen grid (problems.solve.screen_grid: the horizon found by the first starts sets
it; ``--factor`` makes it finer), with no stopping rule, no work cap and no clock; from the 8
lowest distinct screened optima 30 basin hops each (a case whose starts are expensive stops at
a work cap, MAX_WORK, of 15x the default search's: "1000 starts or equivalent"); the 6 lowest distinct optima of
the screen and the hops are refined (switch refinement, 6 passes). A stored reference that is
lower stays: the file holds the best optimum known of each case, with the command, the engine
commit and the date of the run that found it. Any run of any search may lower a reference
(``--offer FILE.json``, a benchmark output with per-case objectives and polished solutions
verified as the search verifies its own).

    python benchmarks/family_reference.py [--starts 1000] [--only family-03] [--jobs 2]

About 2-10 minutes per case on 2 cores; run it in the background.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from family import files  # noqa: E402

OUT = HERE / "family_reference.json"
HOPS = 30
# the screen's work cap (solver iterations x intervals): 15x the default search's, so that a
# case whose starts cost 50x the cheapest still ends; 1000 cheap starts stay below it
MAX_WORK = 30_000_000


def commit() -> str:
    """The engine's commit (of the installed fluid_ocp's checkout), for the record."""
    import fluid_ocp.ocp as engine

    try:
        return subprocess.run(["git", "-C", str(Path(engine.__file__).parent), "rev-parse", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def reference(spec, starts: int, factor: float, jobs: int, max_work: int | None = MAX_WORK) -> dict | None:
    from fluid_ocp.ocp import Discretization, SolverOptions
    from fluid_ocp.ocp.search.strategy import Search, search
    from fluid_ocp.problems.build import build, start_sequence
    from fluid_ocp.problems.solve import screen_grid

    built = build(spec)
    if not built.plans:
        return None
    sv = spec.solver
    config = Search(min_starts=starts, max_starts=starts, stop_at=0.0, max_work=max_work, polish=6,
                    hops=HOPS, hop_heads=8, seed=sv["seed"], switches=0.25, max_passes=6)
    t0 = time.perf_counter()
    sol = search(lambda: built.problem, start_sequence(built), config=config,
                 jobs=jobs, grid=screen_grid(built, sv["intervals"], resolution=factor),
                 horizon=built.plans[0].horizon,
                 discretization=Discretization(method=sv["method"], degree=sv["degree"],
                                               scheme=sv["scheme"], substeps=sv["substeps"],
                                               compile=True),
                 solver=SolverOptions(ipopt={"max_iter": sv["max_iter"]}),
                 progress=_progress(t0))
    ms = sol.multistart
    return {"objective": float(sol.objective), "status": sol.status, "intervals": int(sol.u.shape[0]),
            "screen": ms["regrids"], "starts": ms["starts"], "hops": HOPS * len(ms["hops"]),
            "reached_best": ms["reached_best"], "optima": len(ms["optima"]),
            "polished": ms["polished"], "seconds": round(time.perf_counter() - t0, 1),
            # the screened objective of every start (None: failed), to study start orders offline
            "screened": [round(v, 9) if math.isfinite(v) else None for v in ms["objectives"]]}


def _progress(t0):
    def show(done, total, best):
        if done % 50 == 0 or done == total:
            print(f"  {done}/{total} screened, best {best}, {time.perf_counter() - t0:.0f} s", flush=True)
    return show


def store(label: str, row: dict, out: Path = OUT) -> bool:
    """Keep `row` as the reference of `label` unless the stored one is lower; True if kept."""
    data = json.loads(out.read_text()) if out.exists() else {"cases": {}}
    stored = data["cases"].get(label)
    if stored is not None and math.isfinite(stored.get("objective") or math.nan) and not (
            row["objective"] < stored["objective"]):
        return False
    data["cases"][label] = row
    data["cases"] = dict(sorted(data["cases"].items()))
    out.write_text(json.dumps(data, indent=1) + "\n")
    return True


def main(argv=None) -> int:
    from fluid_ocp.problems import load_problem

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=1000)
    ap.add_argument("--factor", type=float, default=1.0,
                    help="resolution of the screen's grid over the default's (problems.solve.screen_grid)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--max-work", type=int, default=MAX_WORK, help="the screen's work cap (0: none)")
    ap.add_argument("--only", action="append", default=[])
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    command = " ".join(["python", "benchmarks/family_reference.py", *(argv or sys.argv[1:])])
    for path in files():
        if args.only and path.stem not in args.only:
            continue
        print(f"{path.stem}:", flush=True)
        row = reference(load_problem(str(path)), args.starts, args.factor, args.jobs, args.max_work or None)
        if row is None:
            print(f"{path.stem}: no gait plans, skipped", flush=True)
            continue
        row.update(command=command, engine=commit(),
                   date=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"))
        kept = store(path.stem, row, args.out)
        print(f"{path.stem}: {row['objective']:.8g} ({row['status']}, {row['starts']} starts, "
              f"{row['reached_best']} reached it, N = {row['intervals']}, {row['seconds']:.0f} s)"
              + ("" if kept else "; a lower stored reference stays"), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
