"""One style for every figure the command line draws (journal-ready, cheap to save).

* Figures are built without pyplot (``matplotlib.figure.Figure`` on the Agg canvas): no global
  figure manager, nothing to close, and the import is lighter.
* Sizes are journal column widths (:data:`SINGLE` 3.5 in, :data:`DOUBLE` 7.2 in); fonts 8-9 pt.
* The plotting functions (``cli.plots``, ``cli.analysis_plots``) build and return a Figure and
  write nothing; :func:`save` (called by the command line) lays the figure out once, unless it
  carries its own layout engine, then writes PNG at :data:`DPI` (300) and PDF from the same
  figure, each under a temporary name renamed into place. No ``bbox_inches="tight"``: that
  draws every figure twice per file.
* Colours are Okabe & Ito's (:data:`OKABE_ITO`), told apart under the common colour-vision
  deficiencies, and never the only difference: each role of :data:`LINES` (the paper's member,
  the optimizer, a bound, ...) also has its own line style, width or marker, so a figure
  reads the same in greyscale.
* Captions belong in ``figures.json`` and the README, never in titles; a panel title is at most
  its letter ("a)") and the values that tell the panels apart.
* :func:`pi_axis` puts ticks at multiples of pi/2 (or pi/4) and labels them "π/2", "−π", ...;
  :func:`pi_text` writes a number that way when it is one ("φ₀ = π").
"""
from __future__ import annotations

import contextlib
import functools
import math
import os
import tempfile
from fractions import Fraction
from pathlib import Path

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, MultipleLocator

DPI = 300
FORMATS = ("png", "pdf")
SINGLE, DOUBLE = 3.5, 7.2          # inches: one and two journal columns
#: Okabe & Ito, "Color Universal Design" (2008): eight colours that stay apart under
#: deuteranopia, protanopia and tritanopia.
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky blue": "#56B4E9", "bluish green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "reddish purple": "#CC79A7"}
GREY = "#808080"               # neutral: outlines, switching functions (not a data colour)
_C = OKABE_ITO

#: role -> the keywords of its line (``ax.plot(t, y, **style.line("optimal"))``): within one
#: axes no two roles share a style, so none is told apart by hue alone.
LINES = {
    "analytic": dict(color=_C["blue"], ls="-", lw=1.6),                 # the paper's member
    "matched": dict(color=_C["bluish green"], ls=":", lw=1.6),           # the member through the optimizer's start
    "best": dict(color=_C["reddish purple"], ls="-.", lw=1.3),           # the best member of a scan
    "optimal": dict(color=_C["vermillion"], ls="-", lw=0.9, marker="o", ms=2.5),
    "difference": dict(color=_C["black"], ls="-", lw=0.9),
    "bound": dict(color=_C["black"], ls="--", lw=0.8),
    "switching": dict(color=GREY, ls=":", lw=0.9),
    "path": dict(color=_C["blue"], ls="-", lw=1.5),
    "outline": dict(color=GREY, ls="-", lw=0.6),
    "mass": dict(color=_C["vermillion"], ls="-", lw=0.8, marker="o", ms=3),
    "curve": dict(color=_C["blue"], ls="-", lw=0.9),                    # level sets of a phase portrait
    "numerical": dict(color=_C["vermillion"], ls="none", marker="o", ms=3.2, mec="k", mew=0.3),
    "solved": dict(color=_C["blue"], ls="-", lw=1.2, marker="o", ms=3),
    "failed": dict(color=_C["vermillion"], ls="none", marker="x", ms=5, mew=1.2),
}
#: how a caption names a role's line (keep beside LINES: a caption must say what the figure shows)
LOOKS = {"analytic": "solid", "matched": "dotted", "best": "dash-dot", "optimal": "thin, dots"}
#: further series of one axes (the sweep's branches, the figures' panels a, b, ...), in order
SERIES = (dict(color=_C["orange"], ls="--", marker="v", ms=3), dict(color=_C["sky blue"], ls=":", marker="^", ms=3),
          dict(color=_C["reddish purple"], ls="-.", marker="s", ms=3), dict(color=_C["bluish green"], ls="--", marker="D", ms=3))
#: fills and patches
COLORS = {"rest": _C["bluish green"], "target": _C["black"], "start": _C["black"]}


def line(role: str, **overrides) -> dict:
    """The keywords of a role's line (:data:`LINES`), updated with ``overrides``."""
    return {**LINES[role], **overrides}


RC = {
    "font.size": 8, "axes.labelsize": 9, "axes.titlesize": 9, "legend.fontsize": 7,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "lines.linewidth": 1.2,
    "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.5,
    "legend.frameon": False, "savefig.dpi": DPI,
    "axes.spines.top": False, "axes.spines.right": False,
    "axes.prop_cycle": matplotlib.cycler(color=[_C[k] for k in (
        "blue", "vermillion", "bluish green", "reddish purple", "orange", "sky blue", "black")]),
}


def figure(width: float = DOUBLE, height: float = 3.0, nrows: int = 1, ncols: int = 1,
           layout: str | None = None, **kw):
    """A Figure on the Agg canvas and its axes (``subplots`` semantics, ``squeeze`` as given).

    ``layout``: a layout engine the figure keeps ("constrained"); None: :func:`save` lays it out.

    Returns
    -------
    (Figure, Axes or ndarray of Axes)
    """
    fig = Figure(figsize=(width, height), layout=layout)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **kw)


def styled(draw):
    """Run a drawing function under this module's rcParams (the caller's are left alone)."""
    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(RC):
            return draw(*args, **kwargs)
    return wrapper


def save(fig, folder: Path, stem: str, formats=FORMATS) -> None:
    """Write ``folder/stem.<fmt>`` for each format: one layout pass, PNG at 300 dpi, PDF.

    A figure with its own layout engine (e.g. ``layout="constrained"``, for a colour bar) keeps
    it; any other is laid out once here. Each file is written under a temporary name and
    renamed into place.
    """
    from fluid_ocp.problems.store import umask

    folder = Path(folder)
    if fig.get_layout_engine() is None:
        fig.tight_layout(pad=0.4)
    for ext in formats:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{stem}.", suffix=f".tmp.{ext}")  # unique
        os.close(fd)
        try:
            os.chmod(tmp, 0o666 & ~umask())            # mkstemp makes 0600
            fig.savefig(tmp, dpi=DPI, format=ext)
            os.replace(tmp, folder / f"{stem}.{ext}")
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise


def pi_text(value: float, max_denominator: int = 12) -> str:
    """``pi`` -> "π", ``-pi/4`` -> "−π/4", ``0`` -> "0"; other numbers with 3 significant digits."""
    frac = Fraction(value / math.pi).limit_denominator(max_denominator)
    if abs(float(frac) * math.pi - value) > 1e-9 * max(1.0, abs(value)):
        return f"{value:.3g}".replace("-", "−")
    if frac == 0:
        return "0"
    sign = "−" if frac < 0 else ""
    num, den = abs(frac.numerator), frac.denominator
    head = "π" if num == 1 else f"{num}π"
    return f"{sign}{head}" + (f"/{den}" if den != 1 else "")


def pi_axis(ax, axis: str = "y", step: float = 0.5) -> None:
    """Ticks at multiples of ``step`` pi on ``axis`` ("x" or "y"), labelled "π/2", "−π", ..."""
    target = ax.yaxis if axis == "y" else ax.xaxis
    target.set_major_locator(MultipleLocator(step * math.pi))
    target.set_major_formatter(FuncFormatter(lambda v, _pos: pi_text(v, 8)))


def legend_above(ax, ncol: int = 3, **kw) -> None:
    """The legend in a row above the axes, off the data."""
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.02, 1.0, 0.2), mode="expand", ncol=ncol,
              borderaxespad=0.0, **kw)


def legend_right(ax, **kw) -> None:
    """The legend to the right of the axes, off the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **kw)
