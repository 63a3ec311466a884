"""Parameter sweeps that track every branch: at each point the best of its own multistart and
of continuation from each neighbour.

A sweep is a grid over one or more problem keys (``--gamma`` is the grid over
``parameters.Gamma``; ``--grid KEY=START:STOP:COUNT`` adds any key). The algorithm is
:func:`ocp.search.continuation.track_branches`: round 0 solves every point with a cold multistart;
each later round warm-starts the neighbours (both ways along every axis) of each point that
improved, and continues every new local optimum in its direction, until nothing is left. The solves of a round are independent, so ``jobs``
processes or a Dask cluster (``scheduler``) run them side by side and the table is the same
for any of them.

Every solve is its own result folder under ``tries/`` written atomically, each warm start is
rebuilt from the origin's saved files, and each point folder is a copy of its best try; so a
killed sweep keeps what finished and ``resume`` recomputes only missing or failed solves,
repeating exactly what an uninterrupted sweep would have done. sweep.csv is rewritten after
every round.
"""
from __future__ import annotations

import itertools
from pathlib import Path
from typing import Callable, Protocol

import numpy as np

from fluid_ocp.models.parameters import NAMES
from fluid_ocp.ocp.search.continuation import MULTISTART, Task, Tracked, Try, track_branches
from fluid_ocp.ocp.search.pool import Pool, PoolError
from fluid_ocp.ocp.solution import jsonable

from .spec import ProblemError
from .store import FolderStore, SavedFileError

OUTCOME_COLUMNS = ("status", "success", "objective", "final_time", "iterations", "solve_seconds",
                   "max_defect")
# where each point's best came from (ocp.search.continuation): the winning source, the round it was
# found in, the solves tried at the point, the spread of the sources' bests and its > 1 % flag
TRACK_COLUMNS = ("source", "round", "tries", "spread", "disagree")
SWEEP_COLUMNS = ("gamma", *OUTCOME_COLUMNS, *TRACK_COLUMNS, "objective_multistart",
                 "objective_gamma_up", "objective_gamma_down")   # the columns of a Gamma sweep
SHORT = {"parameters.Gamma": "gamma"}          # column names of common keys
MAX_POINTS = 10000       # points of a sweep (one axis, or the product of the --grid axes)
# starts of each point's own multistart unless --starts says otherwise (at least the problem
# file's solver.starts): then a point is never worse than a 16-start cold solve of it, since
# that solve is one of its sources (benchmarks/sweep_optimality.py checks it)
POINT_STARTS = 16


def column(key: str) -> str:
    return SHORT.get(key, key)


def axis_columns(header) -> list[str]:
    """The swept keys among the columns of sweep.csv (all but the outcome and tracking ones)."""
    return [k for k in header if k not in OUTCOME_COLUMNS and k not in TRACK_COLUMNS
            and not k.startswith("objective_") and k != "error"]


def parse_range(text: str, what: str = "--gamma") -> list[float]:
    """START:STOP:COUNT -> COUNT values (rounded to 12 digits so that 0 is exactly 0)."""
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ProblemError(what, text, "expected START:STOP:COUNT, e.g. -1:1:21") from None
    if not (1 <= count <= MAX_POINTS and np.isfinite(start) and np.isfinite(stop)):
        raise ProblemError(what, text, f"COUNT must be in [1, {MAX_POINTS}] and START, STOP finite")
    values = [float(np.round(g, 12)) + 0.0 for g in np.linspace(start, stop, count)]
    if len(set(values)) != len(values):
        raise ProblemError(what, text, "the values must be distinct (START and STOP differ, by more "
                           "than 1e-12 per step)")
    return values



def parse_axis(text: str) -> tuple[str, list[float]]:
    """KEY=START:STOP:COUNT; a bare parameter name (Gamma) means parameters.NAME."""
    key, sep, values = text.partition("=")
    if not sep or not key:
        raise ProblemError("--grid", text, "expected KEY=START:STOP:COUNT, e.g. Gamma=0:2:11")
    key = key.strip()
    if key in NAMES:
        key = f"parameters.{key}"
    return key, parse_range(values.strip(), f"--grid {key}")


def check_size(axes) -> None:
    """Refuse a product grid of more than MAX_POINTS points (before anything is created)."""
    n = int(np.prod([len(v) for _, v in axes], dtype=float))
    if n > MAX_POINTS:
        raise ProblemError("--grid", " x ".join(str(len(v)) for _, v in axes),
                           f"{n} points, above the {MAX_POINTS} a sweep may have")


def grid_points(axes: list[tuple[str, list[float]]]) -> list[dict]:
    """All points of the product grid, in product order (the index of each point)."""
    keys = [k for k, _ in axes]
    return [dict(zip(keys, combo)) for combo in itertools.product(*(v for _, v in axes))]


def point_folder(out: Path, i: int, point: dict) -> Path:
    label = "_".join(f"{column(k).split('.')[-1]}{v:+.6f}" for k, v in point.items())
    return out / f"{i:03d}_{label}"


def _row(point: dict, record: dict) -> dict:
    row = {column(k): v for k, v in point.items()}
    row.update(status=record["status"], success=bool(record["success"]),
               objective=record["objective"], final_time=record["final_time"],
               iterations=record["iterations"], solve_seconds=record["timings"]["t_solve"],
               max_defect=record["verification"].get("max_defect"))
    return row


class Store(Protocol):
    """What a sweep reads and writes: one result folder per solve (:class:`problems.store.FolderStore`
    is the one on a filesystem). It must pickle: the solves run in worker processes."""

    def check(self, dest: Path, kind: str) -> None:
        """Raise :class:`problems.store.OutputError` if ``dest`` may not be written."""

    def open(self, dest: Path, kind: str):
        """A context: the folder ``dest`` created (or reused) and held by this process alone
        until it ends (a second writer is refused with :class:`problems.store.OutputError`)."""

    def record(self, folder: Path) -> dict:
        """A result's record (solution.json), failed or not."""

    def load(self, folder: Path) -> tuple[dict, dict, dict]:
        """A result's record and tables, complete and finite, else :class:`SavedFileError`."""

    def guess(self, folder: Path):
        """The warm start a saved result gives (an ``ocp.Guess``)."""

    def write(self, folder: Path, outcome) -> dict:
        """Write a solve's result folder; its record."""

    def copy(self, source: Path, dest: Path) -> None:
        """Make ``dest`` a copy of the result ``source``."""

    def write_text(self, path: Path, text: str) -> None:
        """Write a file atomically (sweep.csv)."""


FOLDERS = FolderStore()


def _saved(store: Store, folder: Path, spec) -> dict | None:
    """The record of a point solved before, if its files are complete, finite and of this very
    problem; None (recompute it) otherwise."""
    try:
        solution, _, _ = store.load(folder)
    except SavedFileError:
        return None
    return solution if solution.get("problem") == jsonable(spec.data) else None


def neighbours(axes) -> Callable[[int], list[tuple[int, str]]]:
    """``sources(j)``: the grid neighbours of point j along every axis, with the direction.

    ``"gamma_up"`` is the neighbour at the lower Gamma (continuation going up in Gamma),
    ``"gamma_down"`` the one at the higher Gamma, whichever way the axis runs (``1:0:3`` is
    a descending grid).
    """
    shape = [len(v) for _, v in axes]
    labels = [_axis_label(k) for k, _ in axes]
    values = [list(v) for _, v in axes]

    def sources(j: int) -> list[tuple[int, str]]:
        at = np.unravel_index(j, shape)
        out = []
        for a, label in enumerate(labels):
            for step in (-1, 1):
                k = list(at)
                k[a] += step
                if 0 <= k[a] < shape[a]:
                    direction = "up" if values[a][k[a]] < values[a][at[a]] else "down"
                    out.append((int(np.ravel_multi_index(k, shape)), f"{label}_{direction}"))
        return out
    return sources


def source_labels(axes) -> list[str]:
    """Every source a point can be reached from: the multistart, then each axis both ways."""
    return [MULTISTART] + [f"{_axis_label(k)}_{d}" for k, _ in axes for d in ("up", "down")]


def _axis_label(key: str) -> str:
    return column(key).split(".")[-1]


def try_folder(out: Path, task: Task, point: dict) -> Path:
    name = f"r{task.round:02d}_{task.source}" + (f"_{task.branch}" if task.branch else "")
    return Path(out) / "tries" / point_folder(Path(out), task.point, point).name / name


def run_task(spec, point: dict, task: Task, out, resume: bool, solve_kwargs: dict,
             store: Store = FOLDERS) -> Try:
    """Solve one task of the sweep into its own folder under ``out/tries``.

    A multistart task is a cold solve with the sweep's settings; a continuation task is one
    warm solve from the origin's best, rebuilt from its saved files (so a resumed sweep starts
    from exactly the guess an uninterrupted one used).
    """
    from .solve import solve

    folder = try_folder(out, task, point)
    saved = _saved(store, folder, spec.with_overrides(point)) if resume else None
    if saved is None or not saved.get("success"):
        kwargs = dict(solve_kwargs)
        guess = None
        if task.seed is not None:
            guess = store.guess(Path(task.seed))
            kwargs["starts"] = 1
        try:
            result = solve(spec.with_overrides(point), guess=guess, **kwargs)
        except ValueError as exc:   # a point the problem cannot take (e.g. outside a range)
            return Try(task, False, float("nan"), {"error": str(exc)})
        saved = store.write(folder, result)
    objective = saved["objective"]
    return Try(task, bool(saved["success"]), float("nan") if objective is None else float(objective),
               str(folder))


def run_sweep(spec, axes, out: Path, jobs: int = 1, chains: int = 1, resume: bool = False,
              solve_kwargs: dict | None = None, scheduler: str | None = None,
              progress=None, draw=None, store: Store = FOLDERS) -> list[dict]:
    """Run the sweep over ``axes`` (a list of (key, values), or a list of Gamma values).

    Every point keeps the best of its own multistart and of continuation from each neighbour
    (:func:`ocp.search.continuation.track_branches`); the solves of a round run on ``jobs``
    processes or on the Dask ``scheduler``. ``chains`` is accepted for compatibility and no
    longer changes anything: the table is the same for any ``chains``, ``jobs`` or scheduler.
    Writes sweep.csv (rows in grid order) into ``out`` through ``store``; returns the rows.

    ``progress``: an object with ``start(round, tasks)``, ``step(point, try)`` and ``done()``
    (the command line's display), or None. ``draw(out, rows, column, branches)``: called at
    the end of a one-axis sweep to draw it (``column`` is the swept key's column in the rows,
    ``branches`` the columns of each source's best).
    """
    if axes and not isinstance(axes[0], tuple):
        axes = [("parameters.Gamma", list(axes))]
    out = Path(out)
    points = grid_points(axes)
    solve_kwargs = dict(solve_kwargs or {})
    if solve_kwargs.get("starts") is None:
        solve_kwargs["starts"] = max(spec.solver["starts"], POINT_STARTS)
    labels = source_labels(axes)
    columns = [column(k) for k, _ in axes] + list(OUTCOME_COLUMNS) + list(TRACK_COLUMNS) + \
        [f"objective_{label}" for label in labels]
    bar = progress or _Silent()

    def save(_round, state: Tracked):
        """After every round: the point folders hold each point's best; sweep.csv is rewritten."""
        rows = [_tracked_row(store, out, points[i], i, state) for i in sorted(state.best)]
        write_sweep(out, rows, columns, store)
        return rows

    store.check(out, "sweep")
    try:        # the pool first: a scheduler that does not answer leaves nothing on disk
        pool = Pool(jobs, scheduler=scheduler)
    except PoolError as exc:
        raise ProblemError("--scheduler", exc.address, exc.reason) from None
    with pool, store.open(out, "sweep"):
        def run(tasks: list[Task]) -> list[Try]:
            bar.start(tasks[0].round, len(tasks))
            args = [(spec, points[t.point], t, str(out), resume, solve_kwargs, store) for t in tasks]
            return pool.map(run_task, args, lambda t: bar.step(points[t.task.point], t))

        state = track_branches(range(len(points)), neighbours(axes), run, on_round=save)
        rows = save(None, state)
        if len(axes) == 1 and draw is not None:
            draw(out, rows, column(axes[0][0]), [f"objective_{label}" for label in labels])
    bar.done()
    return rows


class _Silent:
    """No progress display."""

    def start(self, round_: int, total: int):
        pass

    def step(self, point: dict, t: Try):
        pass

    def done(self):
        pass


def _tracked_row(store: Store, out: Path, point: dict, i: int, state: Tracked) -> dict:
    """The row of point i: its best try (copied into the point folder) and where it came from."""
    best = state.best[i]
    if isinstance(best.handle, dict):          # the point could not even be built
        return {**{column(k): v for k, v in point.items()}, "status": "invalid", "success": False,
                **dict.fromkeys(OUTCOME_COLUMNS[2:]), "error": best.handle["error"]}
    folder = point_folder(out, i, point)
    store.copy(Path(best.handle), folder)
    row = _row(point, store.record(folder))
    row.update(source=best.task.source, round=best.task.round, tries=len(state.tries[i]),
               spread=state.spread(i), disagree=state.disagree(i),
               **{f"objective_{s}": v for s, v in state.by_source(i).items()})
    return row


def write_sweep(out: Path, rows: list[dict], columns=SWEEP_COLUMNS, store: Store = FOLDERS):
    def cell(v):
        if v is None or (isinstance(v, (float, np.floating)) and not np.isfinite(v)):
            return ""                      # e.g. the objective of a failed point
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)
    lines = [",".join(columns)] + [",".join(cell(r.get(c)) for c in columns) for r in rows]
    store.write_text(out / "sweep.csv", "\n".join(lines) + "\n")


def read_sweep(path: Path) -> list[dict]:
    """The rows of a sweep.csv (:class:`SavedFileError` naming the file if it is not one)."""
    try:
        text = Path(path).read_text(encoding="utf-8").strip().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise SavedFileError(f"{path}: unreadable ({type(exc).__name__}: {exc})") from None
    if not text or not {"status", "success", "objective"} <= set(text[0].split(",")):
        raise SavedFileError(f"{path}: not a sweep table (no header with status, success, objective)")
    header = text[0].split(",")
    rows = []
    for n, line in enumerate(text[1:], start=2):
        if len(line.split(",")) != len(header):
            raise SavedFileError(f"{path}: line {n}: expected {len(header)} cells")
        try:
            rows.append(_sweep_row(header, line))
        except ValueError as exc:
            raise SavedFileError(f"{path}: line {n}: {exc}") from None
    return rows


def _sweep_row(header: list[str], line: str) -> dict:
    row = {}
    for key, value in zip(header, line.split(",")):
        if key in ("status", "source", "error"):
            row[key] = value
        elif key in ("success", "disagree"):
            row[key] = value == "True"
        elif key in ("iterations", "round", "tries"):
            row[key] = int(value) if value else None
        else:
            row[key] = float(value) if value else None
    return row
