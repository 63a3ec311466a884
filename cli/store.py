"""Write, re-check and redraw result folders (the layout is in results/README.md)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .results import (SavedFileError, csv_text, load_result, staged_folder, versions,
                      write_json_atomic, write_text_atomic)


def write_outcome(folder: Path, outcome, plot: bool = True):
    """The complete result folder of one solve, renamed into place at the end."""
    record = {**outcome.record, "versions": versions()}
    with staged_folder(folder) as tmp:
        write_json_atomic(tmp / "solution.json", record)
        for name, table in (("trajectory", outcome.trajectory), ("controls", outcome.controls),
                            ("costates", outcome.costates)):
            if table is not None:
                write_text_atomic(tmp / f"{name}.csv", csv_text(table.columns, table.rows))
        if plot:
            draw_result(tmp)
    return record


def draw_result(folder: Path):
    """Draw and save path.png/.pdf and time.png/.pdf of a result folder from its files
    (costates.csv, when present, for the switching functions)."""
    from . import plots, style              # matplotlib only when something is drawn
    from .results import read_csv

    solution, traj, ctrl = load_result(folder, finite=False)   # a failed solve may hold NaN
    path = Path(folder) / "costates.csv"     # absent in folders written before it existed
    costates = read_csv(path) if path.is_file() else None
    for stem, fig in plots.result_figures(solution, traj, ctrl, costates).items():
        style.save(fig, folder, stem)


def verify_folder(folder: Path) -> dict:
    """Re-simulate a saved result in the full model (:func:`problems.recheck.recheck`).

    Raises :class:`~cli.results.SavedFileError` (naming the file) for a missing, truncated or
    non-finite file. ``goal_limit`` is the target's tolerance (None for holding).
    """
    from fluid_ocp.problems.recheck import RecordError, recheck

    solution, traj, ctrl = load_result(folder)
    try:
        return recheck(solution, traj, ctrl)
    except RecordError as exc:
        raise SavedFileError(f"{faulty_file(folder, exc)}: {exc}") from None


def faulty_file(folder: Path, exc) -> Path:
    """The file a :class:`~problems.recheck.RecordError` is about."""
    return Path(folder) / ("controls.csv" if exc.part == "controls" else "solution.json")


def verdict(report: dict, tol: float) -> list[str]:
    """What fails in a verification report at tolerance ``tol`` (empty: it passes).

    Fails closed: a NaN deviation or distance fails, whatever ``tol``.
    """
    problems = []
    dev = report["deviation"]
    if not (np.isfinite(dev) and dev <= tol):
        problems.append(f"full-model deviation {dev:.3e} above --tol {tol:g}")
    if not np.isfinite(report["goal"]):
        problems.append(f"{report['goal_label']} is {report['goal']}")
    elif report["goal_limit"] is not None and report["goal"] > report["goal_limit"] + tol:
        problems.append(f"{report['goal_label']} {report['goal']:.3e} above the target tolerance "
                        f"{report['goal_limit']:g} + --tol {tol:g}")
    return problems


def replot(folder: Path):
    """Redraw the plots of a result folder, or the plot of a sweep folder."""
    folder = Path(folder)
    if (folder / "sweep.csv").is_file() and not (folder / "solution.json").is_file():
        from . import plots, style
        from .sweep import axis_columns, read_sweep

        rows = read_sweep(folder / "sweep.csv")
        keys = axis_columns(rows[0]) if rows else []
        if len(keys) == 1:
            style.save(plots.plot_sweep(rows, keys[0], branches=[k for k in rows[0] if k.startswith("objective_")]),
                       folder, "sweep")
        return
    draw_result(folder)
