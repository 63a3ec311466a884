"""CPU and wall time of drawing one result's plots (path + time, PNG and PDF), median of runs.

    python benchmarks/plot_cost.py RESULT_DIR [--runs 5]

RESULT_DIR is a folder written by `ocp solve` (e.g. results/transfer-circle). Prints the
matplotlib import cost (a fresh interpreter) and the drawing cost (after the import).
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", type=Path)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    probe = ("import time; c = time.process_time(); import cli.plots; "   # matplotlib and its deps
             "print(time.process_time() - c)")
    imports = [float(subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                                    check=True).stdout) for _ in range(3)]
    from fluid_ocp.cli import plots, style
    from fluid_ocp.problems.store import load_result, read_csv

    solution, traj, ctrl = load_result(args.folder)
    cpu, wall = [], []
    path = args.folder / "costates.csv"
    costates = read_csv(path) if path.is_file() else None
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.runs):
            w, c = time.perf_counter(), time.process_time()
            for stem, fig in plots.result_figures(solution, traj, ctrl, costates).items():
                style.save(fig, Path(tmp), stem)
            cpu.append(time.process_time() - c)
            wall.append(time.perf_counter() - w)
    print(f"import cli.plots (matplotlib): cpu {statistics.median(imports):.3f} s (median of 3)")
    print(f"draw path + time, png + pdf:   cpu {statistics.median(cpu):.3f} s, wall "
          f"{statistics.median(wall):.3f} s (median of {args.runs})")


if __name__ == "__main__":
    main()
