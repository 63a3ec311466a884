"""Progress of long commands on stderr: a tqdm bar on a terminal, plain lines in a pipe.

The solvers know nothing of this: they call a hook ``progress(done, total, best)`` (see
:func:`ocp.search.multistart.multistart`) and the command line hands them a :class:`Progress`.
On a terminal the bar shows done/total, elapsed time, ETA and the best objective so far; when
stderr is not a terminal (a pipe, a log file, CI) one plain line is written per step (never a
carriage return); ``quiet`` writes nothing. While a display is open, the engine's one-line
reports of a kernel compile ("compiling kernels for ... (once)", logged by
:mod:`ocp.derivatives.codegen`) are written on the same stream.
"""
from __future__ import annotations

import logging
import math
import sys
import time

#: The engine's logger of kernel compiles (ocp.derivatives.codegen), shown while a display is open.
COMPILE_LOGGER = "fluid_ocp.ocp.derivatives.codegen"


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """A progress display for ``total`` steps (None: unknown).

    Parameters
    ----------
    desc : str
        What is being done, e.g. ``"transfer-circle starts"``.
    total : int, optional
        Steps planned; a hook call may change it.
    quiet : bool
        Write nothing.
    stream : file, optional
        Default ``sys.stderr``.
    unit : str
        Name of one step in the bar ("start", "point").
    """

    def __init__(self, desc: str, total: int | None = None, *, quiet: bool = False, stream=None,
                 unit: str = "step"):
        self.desc, self.total, self.quiet, self.unit = desc, total, quiet, unit
        self.stream = sys.stderr if stream is None else stream
        self.done, self.t0 = 0, time.perf_counter()
        self._bar = None
        if not quiet and _isatty(self.stream):
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=desc, unit=unit, file=self.stream, leave=True,
                             dynamic_ncols=True)
        self._compiles = None if quiet else _CompileLines(self)

    def __call__(self, done: int, total: int | None = None, best: float | None = None,
                 note: str | None = None) -> None:
        """The hook: ``done`` of ``total`` finished, ``best`` objective so far, a short note."""
        self.done = int(done)
        if total is not None:
            self.total = int(total)
        if self.quiet:
            return
        extra = []
        if best is not None and math.isfinite(best):
            extra.append(f"best {best:.6g}")
        if note:
            extra.append(note)
        if self._bar is not None:
            if self._bar.total != self.total:
                self._bar.total = self.total
            self._bar.n = self.done
            self._bar.set_postfix_str(", ".join(extra), refresh=False)
            self._bar.refresh()
            return
        self.stream.write(self._line(extra) + "\n")
        self.stream.flush()

    def phase(self, name: str, total: int | None = None) -> None:
        """A new phase of the work (a search's "screen", "hops", "polish", ...): the display
        starts again for it, named after it, with its own total and ETA."""
        self._close_bar()
        base = getattr(self, "_base", None) or self.desc
        self._base = base
        self.desc, self.total, self.done, self.t0 = f"{base} {name}", total, 0, time.perf_counter()
        if not self.quiet and _isatty(self.stream):
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=self.desc, unit=self.unit, file=self.stream,
                             leave=True, dynamic_ncols=True)

    def step(self, best: float | None = None, note: str | None = None) -> None:
        """One more step done."""
        self(self.done + 1, None, best, note)

    def write(self, text: str, file=None) -> None:
        """Print a line (to ``file``, default stdout) without breaking the bar."""
        file = sys.stdout if file is None else file
        if self._bar is not None:
            self._bar.write(text, file=file)
        else:
            print(text, file=file, flush=True)

    def _line(self, extra) -> str:
        from tqdm import tqdm

        elapsed = time.perf_counter() - self.t0
        parts = [f"{self.desc}: {self.done}/{self.total if self.total is not None else '?'}",
                 f"elapsed {tqdm.format_interval(elapsed)}"]
        if self.total and 0 < self.done < self.total:
            parts.append(f"eta {tqdm.format_interval(elapsed / self.done * (self.total - self.done))}")
        return "  ".join(parts + extra)

    def close(self) -> None:
        if self._compiles is not None:
            self._compiles.detach()
            self._compiles = None
        self._close_bar()

    def _close_bar(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class _CompileLines(logging.Handler):
    """Writes the engine's compile records as lines of a :class:`Progress` (on its stream)."""

    def __init__(self, progress: Progress):
        super().__init__(logging.INFO)
        self.progress = progress
        self.logger = logging.getLogger(COMPILE_LOGGER)
        self.level_before = self.logger.level
        self.logger.setLevel(logging.INFO)
        self.logger.addHandler(self)

    def emit(self, record) -> None:
        self.progress.write(record.getMessage(), file=self.progress.stream)

    def detach(self) -> None:
        self.logger.removeHandler(self)
        self.logger.setLevel(self.level_before)


def add_quiet_flag(p) -> None:
    """``--quiet``: no progress on stderr (the summary on stdout stays)."""
    p.add_argument("--quiet", "-q", action="store_true",
                   help="no progress display on stderr (it is a bar on a terminal, plain lines otherwise)")
