"""The search judged on the generated family: the default ``ocp solve`` of every case against
its reference optimum, and the distribution of gaps, wall times and starts.

Each case (benchmarks/family/, made by benchmarks/family.py) is solved by the command a user
runs, ``ocp solve FILE --no-plots``, in a fresh process (the wall time includes start-up,
building, the search, the re-simulation checks and writing the result). The references are
benchmarks/family_reference.json (benchmarks/family_reference.py: long searches; each value
is stored with its command), or a lower optimum found since (a case's ``lower``, each with
its command, engine commit and full-model status): the reference is the best optimum known. Printed per case: objective, reference, gap, wall and CPU time,
starts, and how sure the search said it was; then the summary the search is judged by: the
share of cases within 0.1 % of the reference (target at least 90 %), the worst gap (target
below 1 %), the median and largest wall time (targets 10 s and 30 s on a 2-core machine with
a warm kernel cache), the Gamma = 0 cases on their own, and the answers called "confirmed"
that lie more than 0.1 % above their reference (target: at most 5 % of the confirmed ones).

    python benchmarks/family_bench.py [--only family-03] [--seeds 0 1 2] [--json OUT] [ocp solve flags]

``--seeds``: every case once per search seed (``--set solver.seed=S``; the seed draws the
random starts and the hops' moves). On one seed a case whose best basin is rare is a lottery
(family-17: +0.7 % with seed 0, +4.2 % with seed 1, same engine); the summary of each seed and
of all of them together says how much of a figure is luck.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from family import files  # noqa: E402
from optimality import run_case  # noqa: E402

REFERENCE = HERE / "family_reference.json"
WITHIN = 1e-3              # "within 0.1 %" of the reference
SHARE = 0.9                # ... on at least 90 % of the cases
WORST = 1e-2               # every case within 1 %
MEDIAN_WALL, MAX_WALL = 10.0, 30.0
WRONG_CONFIRMED = 0.05     # at most 5 % of the confirmed answers more than 0.1 % high


def best_known(row: dict) -> float | None:
    """A case's reference: the long search's optimum, or the lowest found since (``lower``)."""
    values = [row.get("objective")] + [lo["objective"] for lo in row.get("lower", [])]
    values = [v for v in values if v is not None]
    return min(values) if values else None


def gap(objective, reference) -> float:
    if objective is None or reference is None:
        return math.inf
    return (objective - reference) / abs(reference)


def _sure(row: dict) -> str:
    """How sure the search said it was, and its phases' seconds."""
    if row.get("missed") is None:
        return ""
    sec = row.get("seconds") or {}
    phases = " ".join(f"{k} {sec[k]:.1f}" for k in ("screen", "hop", "polish") if k in sec)
    return f"missed {100 * row['missed']:.0f} %{' (confirmed)' if row.get('confirmed') else ''}  [{phases}]"


def summary(rows: list[dict]) -> list[str]:
    """The lines the search is judged by (the gaps over the cases that have a reference)."""
    missing = [r["case"] for r in rows if r.get("reference") is None]
    rows = [r for r in rows if r.get("reference") is not None] if len(missing) < len(rows) else rows
    gaps = [r["gap"] for r in rows]
    walls = [r["wall"] for r in rows]
    within = sum(g <= WITHIN for g in gaps)
    confirmed = [r for r in rows if r.get("confirmed")]
    wrong = [r for r in confirmed if r["gap"] > WITHIN]
    zero = [r for r in rows if r["gamma"] == 0.0]
    lines = [
        f"within 0.1 %: {within}/{len(rows)} ({100 * within / len(rows):.0f} %, target {100 * SHARE:.0f} %); "
        f"worst gap {100 * max(gaps):.3f} % (target < {100 * WORST:g} %)",
        f"wall: median {statistics.median(walls):.1f} s, max {max(walls):.1f} s "
        f"(targets {MEDIAN_WALL:g} s, {MAX_WALL:g} s); starts: median "
        f"{statistics.median([r['starts'] or 0 for r in rows]):g}, "
        f"range {min(r['starts'] or 0 for r in rows)}-{max(r['starts'] or 0 for r in rows)}",
        f"confirmed: {len(confirmed)}/{len(rows)}, of them more than 0.1 % above the reference: "
        f"{len(wrong)} (target at most {100 * WRONG_CONFIRMED:g} % of the confirmed)",
    ]
    if missing:
        lines.append(f"no reference yet (left out of the figures above): {', '.join(missing)}")
    if zero:
        lines.append(f"Gamma = 0: {sum(r['gap'] <= WITHIN for r in zero)}/{len(zero)} within 0.1 %, "
                     f"worst {100 * max(r['gap'] for r in zero):.3f} %, median wall "
                     f"{statistics.median([r['wall'] for r in zero]):.1f} s")
    return lines


def _report(rows: list[dict]) -> None:
    """The summary; with several seeds, each seed's and then all of them together."""
    seeds = sorted({r.get("seed") for r in rows}, key=lambda s: (s is None, s))
    if len(seeds) > 1:
        for seed in seeds:
            print(f"seed {seed}:")
            print("\n".join("  " + line for line in summary([r for r in rows if r.get("seed") == seed])))
        print(f"all {len(seeds)} seeds together ({len(rows)} solves):")
    print("\n".join(summary(rows)))


def main(argv=None) -> int:
    from fluid_ocp.problems import load_problem

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", default=[])
    ap.add_argument("--seeds", type=int, nargs="+", default=None, metavar="S",
                    help="run every case once per search seed (default: the problem files' own)")
    ap.add_argument("--json", type=Path, help="write the rows here (objectives, walls, how sure)")
    ap.add_argument("--summary", type=Path, metavar="JSON",
                    help="no solves: the summary of rows written by --json, against the stored references")
    args, extra = ap.parse_known_args(argv)
    refs = json.loads(REFERENCE.read_text())["cases"] if REFERENCE.exists() else {}
    if args.summary:
        try:
            rows = json.loads(args.summary.read_text())
        except (OSError, ValueError) as exc:
            print(f"family_bench: {args.summary}: cannot read the rows ({type(exc).__name__}: {exc})",
                  file=sys.stderr)
            return 2
        for row in rows:
            row["reference"] = best_known(refs.get(row["case"], {}))
            row["gap"] = gap(row["objective"], row["reference"])
        _report(rows)
        return 0
    print(f"{'case':<10} {'Gamma':>6} {'objective':>11} {'reference':>11} {'gap %':>7} {'wall s':>6} "
          f"{'cpu s':>6} {'starts':>6}  how sure")
    rows = []
    for seed, path in [(s, p) for s in (args.seeds or [None]) for p in files()]:
        if args.only and path.stem not in args.only:
            continue
        gamma = float(load_problem(str(path)).params.Gamma)
        seeded = [] if seed is None else [f"--set=solver.seed={seed}"]
        row = run_case(str(path), {}, ["--no-plots", *seeded, *extra])
        ref = best_known(refs.get(path.stem, {}))
        row.update(case=path.stem, gamma=gamma, reference=ref, gap=gap(row["objective"], ref), seed=seed)
        rows.append(row)
        label = path.stem if seed is None else f"{path.stem}/{seed}"
        print(f"{label:<10} {gamma:>6.3g} {row['objective'] or math.nan:>11.7g} {ref or math.nan:>11.7g} "
              f"{100 * row['gap']:>7.3f} {row['wall']:>6.1f} {row['cpu']:>6.1f} {row['starts'] or '-':>6}  "
              f"{_sure(row)}", flush=True)
        if row["exit"] not in (0, 1):
            print(f"  exit {row['exit']}: {row['stderr']}")
    if rows:
        _report(rows)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
