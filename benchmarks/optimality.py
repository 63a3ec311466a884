"""Optimality benchmark: the default solve of every transfer against its reference optimum.

For each case of benchmarks/optimality_cases.py, runs the default ``ocp solve`` (in a fresh
process, so the wall time includes start-up and building) and prints its objective, the
reference objective stored in benchmarks/optimality_reference.json (made by
benchmarks/optimality_reference.py, whose command and date are stored beside the values),
the gap, the wall and CPU time, and how sure the search was.

    python benchmarks/optimality.py [--only LABEL] [ocp solve flags, e.g. --budget 8]
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from optimality_cases import CASES, HERE  # noqa: E402

REFERENCE = HERE / "optimality_reference.json"
TARGET_GAP = 1e-3          # the target: within 0.1 % of the reference
TARGET_WALL = 10.0         # seconds on a 2-core machine


def run_case(problem: str, overrides: dict, extra: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        sets = [f"--set=parameters.Gamma={v}" if k == "parameters.Gamma" else f"--set={k}={v}"
                for k, v in overrides.items()]
        cmd = [sys.executable, "-m", "fluid_ocp.cli.main", "solve", problem, *sets, *extra, "--out", f"{tmp}/out"]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        path = Path(tmp) / "out" / "solution.json"
        record = json.loads(path.read_text()) if path.exists() else {}
    ms = record.get("multistart") or {}
    return {"objective": record.get("objective", float("nan")), "status": record.get("status", "none"),
            "wall": wall, "cpu": cpu, "starts": ms.get("starts"), "reached_best": ms.get("reached_best"),
            "confirmed": ms.get("confirmed"), "missed": ms.get("missed"),
            "seconds": ms.get("seconds"), "hops": ms.get("hops"), "polished": ms.get("polished"),
            "screened": ms.get("objectives"), "regrids": ms.get("regrids"),
            "exit": proc.returncode, "stderr": proc.stderr.strip()[-200:]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", default=[])
    args, extra = ap.parse_known_args(argv)
    refs = json.loads(REFERENCE.read_text())["cases"] if REFERENCE.exists() else {}
    print(f"{'case':<22} {'default':>10} {'reference':>10} {'gap %':>7} {'wall s':>7} {'cpu s':>6} "
          f"{'starts':>6} {'at best':>7}  status")
    worst = 0.0
    for label, problem, overrides in CASES:
        if args.only and label not in args.only:
            continue
        row = run_case(problem, overrides, extra)
        ref = refs.get(label, {}).get("objective", float("nan"))
        gap = (row["objective"] - ref) / abs(ref)
        worst = max(worst, gap) if gap == gap else worst
        sure = "" if row["confirmed"] is None else ("" if row["confirmed"] else " (unconfirmed)")
        print(f"{label:<22} {row['objective']:>10.6g} {ref:>10.6g} {100 * gap:>7.3f} {row['wall']:>7.1f} "
              f"{row['cpu']:>6.1f} {row['starts'] or '-':>6} {row['reached_best'] or '-':>7}  "
              f"{row['status']}{sure}", flush=True)
        if row["exit"] not in (0, 1):
            print(f"  exit {row['exit']}: {row['stderr']}")
    print(f"worst gap {100 * worst:.3f} % (target {100 * TARGET_GAP:g} %, wall target {TARGET_WALL:g} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
