"""Gamma sweeps with continuation: each point warm-starts from its solved neighbour.

The grid is cut into ``chains`` contiguous continuation chains (default one); ``jobs``
processes run chains side by side. Results depend on the chains, never on the jobs. Every
point is its own result folder written atomically, so a killed sweep keeps what finished
and ``--resume`` recomputes only missing or failed points; sweep.csv is rebuilt from the
point folders, so it is the same whether or not the sweep was interrupted.
"""
from __future__ import annotations

import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from .results import csv_text, load_result, write_text_atomic

SWEEP_COLUMNS = ("gamma", "status", "success", "objective", "final_time", "iterations",
                 "solve_seconds", "max_defect")


class GridError(ValueError):
    pass


def parse_grid(text: str) -> list[float]:
    """START:STOP:COUNT -> COUNT values (rounded to 12 digits so that 0 is exactly 0)."""
    from problems import ProblemError

    parts = text.split(":")
    try:
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise ProblemError("--gamma", text, "expected START:STOP:COUNT, e.g. -1:1:21") from None
    if count < 1 or not (np.isfinite(start) and np.isfinite(stop)):
        raise ProblemError("--gamma", text, "COUNT must be >= 1 and START, STOP finite")
    return [float(np.round(g, 12)) + 0.0 for g in np.linspace(start, stop, count)]


def point_folder(out: Path, i: int, gamma: float) -> Path:
    return out / f"{i:03d}_gamma_{gamma:+.6f}"


def _row(gamma: float, record: dict) -> dict:
    return {"gamma": gamma, "status": record["status"], "success": bool(record["success"]),
            "objective": record["objective"], "final_time": record["final_time"],
            "iterations": record["iterations"], "solve_seconds": record["timings"]["t_solve"],
            "max_defect": record["verification"].get("max_defect")}


def _saved(folder: Path) -> dict | None:
    try:
        return json.loads((folder / "solution.json").read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None


def _guess_from_folder(folder: Path):
    """A warm start rebuilt from a saved point: nodes and zero-order-hold controls."""
    from ocp.guess import Guess

    solution, traj, ctrl = load_result(folder)
    t, Z = traj["t"], np.column_stack([traj[k] for k in ("x", "y", "alpha", "s")])
    edges, U = ctrl["t_start"], np.column_stack([ctrl["sdot"], ctrl["Omega"]])

    def state(ts):
        return np.column_stack([np.interp(np.atleast_1d(ts), t, Z[:, j]) for j in range(4)])

    def control(ts):
        k = np.clip(np.searchsorted(edges, np.atleast_1d(ts), side="right") - 1, 0, len(U) - 1)
        return U[k]

    return Guess(state, control, float(solution["final_time"]))


def run_chain(spec, chain: list[tuple[int, float]], out: Path, resume: bool, solve_kwargs: dict,
              progress=None) -> list[tuple[int, dict]]:
    """Solve the points of one chain in order, each warm-started from the previous success."""
    from problems.solve import solve

    from .store import write_outcome

    rows, guess = [], None
    for n, (i, gamma) in enumerate(chain):
        folder = point_folder(out, i, gamma)
        saved = _saved(folder) if resume else None
        if saved is not None and saved.get("success"):
            rows.append((i, _row(gamma, saved)))
            guess = _guess_from_folder(folder)
        else:
            kwargs = dict(solve_kwargs)
            if guess is not None:      # continuation: the neighbour first, then --starts - 1 more
                kwargs["starts"] = kwargs.get("starts") or 1
            result = solve(spec.with_overrides({"parameters.Gamma": gamma}), guess=guess, **kwargs)
            record = write_outcome(folder, result, plot=False)
            rows.append((i, _row(gamma, record)))
            if result.solution.success:
                # from the files, not from memory: a resumed sweep then starts each point from
                # exactly the guess an uninterrupted sweep used
                guess = _guess_from_folder(folder)
        if progress:
            progress(rows[-1][1])
    return rows


def _chains(gammas: list[float], chains: int) -> list[list[tuple[int, float]]]:
    indexed = list(enumerate(gammas))
    return [list(c) for c in np.array_split(np.array(indexed, dtype=object), min(chains, len(gammas))) if len(c)]


def run_sweep(spec, gammas, out: Path, jobs: int = 1, chains: int = 1, resume: bool = False,
              solve_kwargs: dict | None = None) -> list[dict]:
    """Run the sweep and write sweep.csv and sweep.png into ``out``."""
    from . import plots

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    solve_kwargs = solve_kwargs or {}
    parts = [[(int(i), float(g)) for i, g in c] for c in _chains(gammas, chains)]
    bar = _Progress(len(gammas))
    results: dict[int, dict] = {}
    if jobs == 1 or len(parts) == 1:
        for chain in parts:
            results.update(run_chain(spec, chain, out, resume, solve_kwargs, bar.step))
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(parts))) as pool:
            futures = [pool.submit(run_chain, spec, c, out, resume, solve_kwargs) for c in parts]
            for fut in as_completed(futures):
                for i, row in fut.result():
                    results[i] = row
                    bar.step(row)
    rows = [results[i] for i in sorted(results)]
    write_sweep(out, rows)
    plots.plot_sweep(out, rows, spec.name)
    bar.done()
    return rows


def write_sweep(out: Path, rows: list[dict]):
    lines = [",".join(SWEEP_COLUMNS)]
    for r in rows:
        lines.append(",".join("" if r[c] is None else (repr(float(r[c])) if isinstance(r[c], float) else str(r[c]))
                              for c in SWEEP_COLUMNS))
    write_text_atomic(out / "sweep.csv", "\n".join(lines) + "\n")


def read_sweep(path: Path) -> list[dict]:
    text = Path(path).read_text(encoding="utf-8").strip().splitlines()
    header = text[0].split(",")
    rows = []
    for line in text[1:]:
        v = dict(zip(header, line.split(",")))
        rows.append({"gamma": float(v["gamma"]), "status": v["status"], "success": v["success"] == "True",
                     "objective": float(v["objective"]) if v["objective"] else None,
                     "final_time": float(v["final_time"]) if v["final_time"] else None,
                     "iterations": int(v["iterations"]) if v["iterations"] else None,
                     "solve_seconds": float(v["solve_seconds"]) if v["solve_seconds"] else None,
                     "max_defect": float(v["max_defect"]) if v["max_defect"] else None})
    return rows


class _Progress:
    """A one-line progress bar on stderr."""

    def __init__(self, total: int):
        self.total, self.count = total, 0

    def step(self, row: dict):
        self.count += 1
        filled = int(30 * self.count / self.total)
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {self.count}/{self.total}  "
                         f"Gamma={row['gamma']:+.4f} {row['status']:<16}")
        sys.stderr.flush()

    def done(self):
        sys.stderr.write("\n")
