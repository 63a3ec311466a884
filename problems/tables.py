"""The results tables of a solve, named by the model's state, control and level-set names.

This layer fills them (:func:`problems.solve.outcome`), so it owns their schema; ``cli``
only writes them to CSV and reads them back for plots. Every table has the layout of the
moving-mass model, ``STATE = (x, y, alpha, s)`` and ``CONTROLS = (sdot, Omega)`` from
``models.reduced``: a fixed mass (Theorem 1) gets s = s' = 0 and NaN where it has no costate
or switching function, so one set of files and plots serves every curve.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fluid_ocp.models.reduced import CONTROLS, LEVEL_SET, MASS, STATE, VELOCITY

TRAJECTORY_SAMPLES = 8   # dense samples per interval in trajectory.csv (the nodes among them)
TRAJECTORY_COLUMNS = ("t", *STATE, *CONTROLS, *MASS, *VELOCITY)
CONTROL_COLUMNS = ("t_start", "t_end", *CONTROLS)
COSTATE_COLUMNS = ("t", *(f"lambda_{s}" for s in STATE), "H", *(f"dH_d{c}" for c in CONTROLS))
LEVEL_SET_NAMES = LEVEL_SET


@dataclass(frozen=True)
class Table:
    """Rows of named columns. ``table["alpha"]`` is a column, ``table.select("x", "y")`` an
    (n, 2) array; no caller needs to know a column's position.

    Attributes
    ----------
    columns : tuple of str
    rows : ndarray, shape (n, len(columns))
    """

    columns: tuple[str, ...]
    rows: np.ndarray

    def __post_init__(self):
        rows = np.atleast_2d(np.asarray(self.rows, dtype=float))
        if rows.shape[1] != len(self.columns):
            raise ValueError(f"table: {rows.shape[1]} columns of data for {len(self.columns)} names")
        object.__setattr__(self, "rows", rows)

    def __getitem__(self, name: str) -> np.ndarray:
        if not isinstance(name, str):
            raise TypeError("table: index columns by name, e.g. table['alpha']")
        try:
            return self.rows[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"table: no column {name!r} (columns: {', '.join(self.columns)})") from None

    def __contains__(self, name) -> bool:
        """``"H" in table``: the table has that column (so a Table reads like the dict of columns
        the plot functions of ``fluid_ocp.cli.plots`` take)."""
        return name in self.columns

    def select(self, *names: str) -> np.ndarray:
        """The named columns side by side, shape (n, len(names))."""
        return np.column_stack([self[n] for n in names])

    def __len__(self) -> int:
        return len(self.rows)


@dataclass(frozen=True)
class ResultTables:
    """trajectory.csv (dense samples), controls.csv (zero-order hold per interval) and
    costates.csv (the engine's costate points; None when there are none)."""

    trajectory: Table
    controls: Table
    costates: Table | None = None


def result_tables(trajectory, controls, costates=None) -> ResultTables:
    """Name the arrays of :data:`TRAJECTORY_COLUMNS`, :data:`CONTROL_COLUMNS`, :data:`COSTATE_COLUMNS`."""
    return ResultTables(Table(TRAJECTORY_COLUMNS, trajectory), Table(CONTROL_COLUMNS, controls),
                        None if costates is None else Table(COSTATE_COLUMNS, costates))
