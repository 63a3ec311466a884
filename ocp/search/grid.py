"""The screen's grid, from the horizon it has to cover.

A screen ranks basins, so its grid must resolve what the optima do: control changes as short
as ``control_step`` apart (intervals), and dynamics integrated with RK4 steps no longer than
``integration_step`` (substeps of multiple shooting). With a free final time both depend on
the horizon, which is only estimated before the first starts are solved: the search takes the
grid for the estimate, screens its first starts, and screens again on the grid of the
horizon they found when it differs (:func:`ocp.search.strategy.search`). A screen on a grid
too coarse for its horizon is worse than slow: its RK4 steps spanning a whole stroke of the
dynamics, the optimizer ranks integration artefacts (measured on a generated body: 55 with one
step per interval of the estimated grid, 90 with steps of a sixth of the stroke).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

__all__ = ["ScreenGrid"]


@dataclass(frozen=True)
class ScreenGrid:
    """Intervals and RK4 substeps of a screen as functions of its horizon.

    Attributes
    ----------
    control_step : float
        Longest interval (time units): the screen resolves control changes this far apart.
    integration_step : float, optional
        Longest RK4 step of multiple shooting (None: one step per interval).
    min_intervals, max_intervals : int
        Bounds on the intervals (the largest grid the screen may cost).
    regrid : float
        Screen again only when the horizon found asks for more than `regrid` times the
        intervals or substeps screened (a finer grid than needed is only slower).
    """

    control_step: float
    integration_step: Optional[float] = None
    min_intervals: int = 40
    max_intervals: int = 200
    regrid: float = 1.25

    def __post_init__(self):
        if not (self.control_step > 0 and math.isfinite(self.control_step)):
            raise ValueError(f"ScreenGrid.control_step must be > 0, got {self.control_step}")
        if self.integration_step is not None and not self.integration_step > 0:
            raise ValueError(f"ScreenGrid.integration_step must be > 0, got {self.integration_step}")
        if not 1 <= self.min_intervals <= self.max_intervals:
            raise ValueError("ScreenGrid needs 1 <= min_intervals <= max_intervals")
        if self.regrid < 1:
            raise ValueError("ScreenGrid.regrid must be >= 1")

    def at(self, horizon: float) -> tuple[int, int]:
        """(intervals, substeps) for a horizon."""
        n = min(max(math.ceil(horizon / self.control_step), self.min_intervals), self.max_intervals)
        if self.integration_step is None:
            return n, 1
        return n, max(1, math.ceil(horizon / n / self.integration_step))

    def finer(self, grid: tuple[int, int], horizon: float) -> Optional[tuple[int, int]]:
        """The grid of `horizon` when it asks for more than `regrid` x `grid`, else None."""
        need = self.at(horizon)
        if need[0] > self.regrid * grid[0] or need[1] > grid[1]:
            return need
        return None

    def describe(self, grid: tuple[int, int], horizon: float) -> str:
        n, m = grid
        return (f"N = {n} with {m} RK4 step{'s' if m > 1 else ''} per interval for the horizon "
                f"{horizon:.3g}: intervals of at most {self.control_step:.3g}"
                + (f", steps of at most {self.integration_step:.3g}" if self.integration_step else ""))
