"""`ocp sweep`'s display: progress per round on stderr and the sweep plot. The sweep itself
(grid, neighbours, branch tracking, resume, the table) is :mod:`problems.sweep`."""
from __future__ import annotations

from pathlib import Path

from fluid_ocp.problems.sweep import column


class SweepProgress:
    """The sweep's progress on stderr (cli.progress), one display per round: points done,
    elapsed, ETA and the last point's source and outcome; plain lines in a pipe.

    It is the ``progress`` of :func:`problems.sweep.run_sweep`.
    """

    def __init__(self, name: str = "sweep", enabled: bool = True):
        self.name, self.enabled, self.bar = name, enabled, None

    def start(self, round_: int, total: int):
        from .progress import Progress

        self.done()
        what = "multistart" if round_ == 0 else f"round {round_}"
        self.bar = Progress(f"{self.name} sweep {what}", total, quiet=not self.enabled, unit="point")

    def step(self, point: dict, t):
        where = ", ".join(f"{column(k)}={v:+.4g}" for k, v in point.items())
        self.bar.step(note=f"{where} {t.task.source} {'ok' if t.success else 'failed'}")

    def done(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def drawer(name: str):
    """The ``draw`` of :func:`problems.sweep.run_sweep`: the sweep plot (cli.plots.plot_sweep)."""
    def draw(out: Path, rows: list[dict], key: str, branches: list[str]):
        from . import plots, style

        style.save(plots.plot_sweep(rows, key, branches=branches), out, "sweep")
    return draw
