"""Parameter sweeps that track every branch: at each point the best of its own multistart and
of continuation from each neighbour.

A sweep is a grid over one or more problem keys (``--gamma`` is the grid over
``parameters.Gamma``; ``--grid KEY=START:STOP:COUNT`` adds any key). The algorithm is
:func:`ocp.search.continuation.track_branches`: round 0 solves every point with a cold multistart;
each later round warm-starts the neighbours (both ways along every axis) of each point that
improved, and continues every new local optimum in its direction while it lies within
:data:`FOLLOW_WITHIN` (20 %) of its point's best, until nothing is left. The solves of a round are independent, so ``jobs``
processes or a Dask cluster (``scheduler``) run them side by side and the table is the same
for any of them.

Every solve is its own file under ``tries/`` written atomically (the record and tables of a
result folder in one file, :func:`problems.store.write_try`), each warm start is rebuilt from
the origin's saved file, and each point folder is the result folder of its best try; so a
killed sweep keeps what finished and ``resume`` recomputes only missing or failed solves,
repeating exactly what an uninterrupted sweep would have done. sweep.csv and the dataset
sweep.nc (:func:`problems.results.sweep_dataset`, with the extra [data]) are rewritten after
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
# a branch reached by continuation is followed on only while it lies within FOLLOW_WITHIN of its
# point's best (ocp.search.continuation.track_branches(follow_within=...)): in the 11-point
# transfer-circle sweep (ocp sweep transfer-circle --gamma=-1:1:11, 0.2.0) the followed branches
# lay up to 177 % above their points' final bests, 60 of its 86 continuation solves more than
# 5 % above, and every point's best came from its multistart or from round 1; the widest
# crossing seen is the branch of Gamma = 0.2's best (8.6725), 13 % above Gamma = 0's best one
# point away and 3 % above Gamma = 0.4's. Replaying that sweep's stored solves through the
# tracking (the same table at 0.5, 0.2, 0.1 and 0.05): 97 solves in 10 rounds -> 67 in 7 at 0.2
FOLLOW_WITHIN = 0.2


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
    """What a sweep reads and writes: one file per solve (a try) and one result folder per point
    (:class:`problems.store.FolderStore` is the one on a filesystem). It must pickle: the solves
    run in worker processes."""

    def check(self, dest: Path, kind: str) -> None:
        """Raise :class:`problems.store.OutputError` if ``dest`` may not be written."""

    def open(self, dest: Path, kind: str):
        """A context: the folder ``dest`` created (or reused) and held by this process alone
        until it ends (a second writer is refused with :class:`problems.store.OutputError`)."""

    def write(self, path: Path, outcome) -> dict:
        """Write a solve as the try ``path``; its record."""

    def load(self, path: Path, finite: bool = True) -> tuple[dict, dict, dict]:
        """A try's record and tables, complete (and finite), else :class:`SavedFileError`."""

    def guess(self, path: Path):
        """The warm start a try gives (an ``ocp.Guess``)."""

    def publish(self, path: Path, folder: Path) -> None:
        """Make ``folder`` the result folder of the try ``path``."""

    def record(self, folder: Path) -> dict:
        """A result folder's record (solution.json), failed or not."""

    def write_text(self, path: Path, text: str) -> None:
        """Write a file atomically (sweep.csv)."""

    def write_bytes(self, path: Path, data: bytes) -> None:
        """Write a file atomically (sweep.nc)."""

    def discard(self, path: Path) -> None:
        """Remove a file of the sweep if it is there (a dataset that could not be rewritten)."""


FOLDERS = FolderStore()


def _saved(store: Store, path: Path, spec) -> dict | None:
    """The record of a try solved before, if its file is complete, finite and of this very
    problem; None (recompute it) otherwise."""
    try:
        solution, _, _ = store.load(path)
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


def try_file(out: Path, task: Task, point: dict) -> Path:
    """``out/tries/POINT/rRR_SOURCE[_BRANCH].json``: the file of one solve of the sweep."""
    name = f"r{task.round:02d}_{task.source}" + (f"_{task.branch}" if task.branch else "")
    return Path(out) / "tries" / point_folder(Path(out), task.point, point).name / f"{name}.json"


def run_task(spec, point: dict, task: Task, out, resume: bool, solve_kwargs: dict,
             store: Store = FOLDERS) -> Try:
    """Solve one task of the sweep into its own file under ``out/tries``.

    A multistart task is a cold solve with the sweep's settings; a continuation task is one
    warm solve from the origin's best, rebuilt from its saved file (so a resumed sweep starts
    from exactly the guess an uninterrupted one used).
    """
    from .solve import search_compile, solve

    folder = try_file(out, task, point)
    saved = _saved(store, folder, spec.with_overrides(point)) if resume else None
    if saved is None or not saved.get("success"):
        kwargs = dict(solve_kwargs)
        guess = None
        if task.seed is not None:
            guess = store.guess(Path(task.seed))
            kwargs["starts"] = 1
            # a sweep's warm solves are many, like a search's: compiled kernels unless told not
            # to (problems.solve.search_compile; the library is the one round 0's searches used):
            # a continuation solve of transfer-circle 0.68 -> 0.23 s, the same optimum
            kwargs["compile"] = search_compile(kwargs.get("compile"))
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
    Writes sweep.csv (rows in grid order) and sweep.nc (the dataset, with the extra [data])
    into ``out`` through ``store``; returns the rows (a :class:`SweepTable`).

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
        """After every round: the point folders hold each point's best; sweep.csv and the
        dataset sweep.nc are rewritten (a missing xarray is said once, at the end)."""
        rows = [_tracked_row(store, out, points[i], i, state) for i in sorted(state.best)]
        write_sweep(out, rows, columns, store)
        write_dataset(store, out, spec, axes, [(i, points[i]) for i in sorted(state.best)], rows,
                      state, warn=_round is None)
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

        state = track_branches(range(len(points)), neighbours(axes), run, on_round=save,
                               follow_within=FOLLOW_WITHIN)
        rows = SweepTable(save(None, state), [column(k) for k, _ in axes])
        if len(axes) == 1 and draw is not None:
            draw(out, rows, column(axes[0][0]), [f"objective_{label}" for label in labels])
    bar.done()
    return rows


class SweepTable(list):
    """The rows of a sweep (one dict per point, in grid order, as in sweep.csv), which a notebook
    shows as a short table: the swept keys, status, objective, final time, source and spread,
    the first and last :data:`HTML_ROWS` // 2 points of a longer sweep.

    Attributes
    ----------
    keys : list of str
        The swept keys' columns (``gamma``, ``target.x``).
    """

    HTML_ROWS = 20

    def __init__(self, rows=(), keys=()):
        super().__init__(rows)
        self.keys = list(keys)

    def _repr_html_(self) -> str:
        from html import escape

        columns = [*self.keys, "status", "objective", "final_time", "source", "spread"]

        def cell(v):
            if isinstance(v, float):
                return "" if not np.isfinite(v) else f"{v:.8g}"
            return "" if v is None else escape(str(v))
        shown = list(enumerate(self))
        half = self.HTML_ROWS // 2
        cut = len(shown) > self.HTML_ROWS
        if cut:
            shown = shown[:half] + [None] + shown[-half:]
        head = "".join(f"<th>{escape(c)}</th>" for c in ["", *columns])
        body = "".join(
            f"<tr><td colspan=\"{len(columns) + 1}\">... {len(self) - self.HTML_ROWS} more ...</td></tr>"
            if item is None else
            "<tr>" + f"<th>{item[0]}</th>" + "".join(f"<td>{cell(item[1].get(c))}</td>" for c in columns)
            + "</tr>" for item in shown)
        solved = sum(bool(r.get("success")) for r in self)
        caption = f"Sweep: {len(self)} points, {solved} solved"
        return f"<table><caption style=\"text-align:left\"><b>{caption}</b></caption>" \
               f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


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
    store.publish(Path(best.handle), folder)
    row = _row(point, store.record(folder))
    row.update(source=best.task.source, round=best.task.round, tries=len(state.tries[i]),
               spread=state.spread(i), disagree=state.disagree(i),
               **{f"objective_{s}": v for s, v in state.by_source(i).items()})
    return row


def write_dataset(store: Store, out: Path, spec, axes, points: list[tuple[int, dict]],
                  rows: list[dict], state: Tracked, warn: bool = False) -> bool:
    """Write sweep.nc, the sweep as one dataset (:func:`problems.results.sweep_dataset`): the
    table and each point's best trajectories on a common normalised time grid.

    Without xarray (the extra [data]) nothing is written, a stale sweep.nc is removed and, with
    ``warn``, a warning says how to get it; a sweep never fails for want of its dataset.
    Returns whether the dataset was written.
    """
    import warnings

    from fluid_ocp.ocp._version import package_version

    from .results import DATASET, dataset_bytes, sweep_dataset

    tables = []
    for i, point in points:
        best = state.best[i].handle
        if isinstance(best, dict):                      # the point could not even be built
            tables.append(None)
            continue
        _, traj, ctrl = store.load(Path(best), finite=False)
        tables.append((point_folder(out, i, point).name, traj, ctrl))
    attrs = {"problem": spec.name, "kind": spec.kind, "description": spec.description,
             "fluid_ocp_version": package_version()}
    try:
        ds = sweep_dataset(rows, [(column(k), k, list(v)) for k, v in axes], tables, attrs)
    except ImportError as exc:
        store.discard(out / DATASET)
        if warn:
            warnings.warn(f"{out / DATASET} not written: {exc}", stacklevel=2)
        return False
    store.write_bytes(out / DATASET, dataset_bytes(ds))
    return True


def write_sweep(out: Path, rows: list[dict], columns=SWEEP_COLUMNS, store: Store = FOLDERS):
    def cell(v):
        if v is None or (isinstance(v, (float, np.floating)) and not np.isfinite(v)):
            return ""                      # e.g. the objective of a failed point
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)
    lines = [",".join(columns)] + [",".join(cell(r.get(c)) for c in columns) for r in rows]
    store.write_text(out / "sweep.csv", "\n".join(lines) + "\n")


def read_sweep(path: Path) -> SweepTable:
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
    return SweepTable(rows, axis_columns(header))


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
