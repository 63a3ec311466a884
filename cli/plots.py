"""Plots of saved results. Each ``plot_*`` function builds and returns a
``matplotlib.figure.Figure`` and writes nothing; the command line saves them (PNG at 300 dpi
and PDF, :func:`cli.style.save`) through :func:`save_result_plots` and :func:`replot`.
Only drawing: every number comes from the files, or from an Outcome's record and tables
(``result_figures(out.record, out.trajectory, out.controls, out.costates)``: a Table reads like
the dict of columns). Style and sizes are cli.style's; captions are in results/README.md."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import style


def _number(v) -> float:
    """A saved number; null (a non-finite value, e.g. the objective of a failed solve) is NaN."""
    return float("nan") if v is None else float(v)


def angle_axis(ax, values, axis: str = "y") -> None:
    """pi-multiple ticks on an angle axis whose range is at least pi/2."""
    finite = np.asarray(values, float)
    finite = finite[np.isfinite(finite)]
    span = float(np.ptp(finite)) if finite.size else 0.0
    if span >= math.pi:
        style.pi_axis(ax, axis, 0.5 if span < 4 * math.pi else 1.0)
    elif span >= 0.5 * math.pi:
        style.pi_axis(ax, axis, 0.25)


def _body_outline(shell, x, y, alpha, n=60):
    a, b = (shell["a"], shell["b"]) if shell else (0.1, 0.1)
    th = np.linspace(0, 2 * np.pi, n)
    xi, eta = a * np.cos(th), b * np.sin(th)
    c, s = np.cos(alpha), np.sin(alpha)
    return x + c * xi - s * eta, y + s * xi + c * eta


@style.styled
def plot_path(solution: dict, traj: dict, instants: int = 4):
    """The body's path with the rest circle (r = sigma), the disc r < sigma, and the shell
    outline and the mass at ``instants`` times, each outline labelled with its t.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.patches import Circle

    geo = solution["geometry"]
    fig, ax = style.figure(style.DOUBLE * 0.6, 4.6)
    if geo.get("rest_radius"):
        cx, cy = geo["rest_centre"]
        ax.add_patch(Circle((cx, cy), geo["rest_radius"], color=style.COLORS["rest"], alpha=0.12,
                            label="disc r < σ (indefinite holding)"))
        ax.add_patch(Circle((cx, cy), geo["rest_radius"], fill=False, color=style.COLORS["rest"], lw=1.2,
                            label="rest circle r = σ"))
    ax.plot(traj["x"], traj["y"], **style.line("path"),
            label=f"body centre O₁, T = {_number(solution['final_time']):.4g}")
    t = traj["t"]
    snaps = np.linspace(0, len(t) - 1, instants).astype(int)
    centres = np.column_stack([traj["x"][snaps], traj["y"][snaps]])
    middle = centres.mean(axis=0)
    for n, k in enumerate(snaps):
        x, y, al = traj["x"][k], traj["y"][k], traj["alpha"][k]
        ox, oy = _body_outline(solution.get("shell"), x, y, al)
        ax.plot(ox, oy, **style.line("outline"), label="shell outline at the time beside it" if n == 0 else None)
        c, s = np.cos(al), np.sin(al)
        mx, my = x + c * traj["xi"][k] - s * traj["eta"][k], y + s * traj["xi"][k] + c * traj["eta"][k]
        ax.plot([x, mx], [y, my], **style.line("mass"), markevery=[1],
                label="internal mass, joined to O₁" if n == 0 else None)
        _time_label(ax, ox, oy, (x, y), middle, t[k])
    goal = solution.get("target") or solution.get("point")
    if goal:
        ax.plot(*goal, "*", color=style.COLORS["target"], ms=10,
                label="target" if "target" in solution else "holding point")
    ax.plot(traj["x"][0], traj["y"][0], "o", color=style.COLORS["start"], ms=4, label="start")
    ax.set_aspect("equal")
    ax.margins(0.14)                  # room for the time labels outside the outlines
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    style.legend_above(ax, ncol=2)
    return fig


def _time_label(ax, ox, oy, centre, middle, t):
    """"t = ..." beside an outline, at its point farthest along the direction from the middle of
    all snapshots to this one (outward, so the labels of overlapping outlines part)."""
    d = np.asarray(centre, float) - middle
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-12 else np.array([0.0, 1.0])
    i = int(np.argmax((ox - centre[0]) * d[0] + (oy - centre[1]) * d[1]))
    ax.annotate(f"t = {t:.3g}", (ox[i], oy[i]), textcoords="offset points", xytext=4 * d,
                ha="left" if d[0] > 0.3 else "right" if d[0] < -0.3 else "center",
                va="bottom" if d[1] > 0.3 else "top" if d[1] < -0.3 else "center",
                fontsize=7, color="0.3")


@style.styled
def plot_time(solution: dict, traj: dict, controls: dict, costates: dict | None = None):
    """States and controls against time, with their bounds; with the costates, each control's
    switching function -dH/du on a second axis (the optimal control has its sign on bang arcs).

    Returns
    -------
    matplotlib.figure.Figure
    """
    b = solution["bounds"]
    fig, axes = style.figure(style.DOUBLE, 5.0, 3, 2, sharex=True)
    t = traj["t"]
    for ax, key, label in zip(axes[:, 0], ("x", "y", "alpha"), ("x", "y", "α")):
        ax.plot(t, traj[key])
        ax.set_ylabel(label)
    angle_axis(axes[2, 0], traj["alpha"])
    ax = axes[0, 1]
    ax.plot(t, traj["s"])
    for lim in solution.get("s_limits", []):
        if lim is not None:
            ax.axhline(lim, **style.line("bound"))
    ax.set_ylabel("s")
    edges = np.append(controls["t_start"], controls["t_end"][-1:])
    grey = style.LINES["switching"]["color"]
    for ax, key, bound, label in ((axes[1, 1], "sdot", b["sdot_max"], "ṡ"),
                                  (axes[2, 1], "Omega", b["Omega_max"], "Ω")):
        ax.stairs(controls[key], edges, baseline=None)
        ax.axhline(bound, **style.line("bound"))
        ax.axhline(-bound, **style.line("bound"))
        ax.set_ylabel(label)
        if costates is not None and f"dH_d{key}" in costates:
            sigma = -np.asarray(costates[f"dH_d{key}"])
            top = float(np.nanmax(np.abs(sigma))) if np.isfinite(sigma).any() else 0.0
            if bound > 0:                                     # (0 for the s' of a fixed mass)
                ax.set_ylim(-1.15 * bound, 1.15 * bound)      # both zeros on one line
            twin = ax.twinx()
            twin.grid(False)
            twin.spines["right"].set_visible(True)
            twin.plot(costates["t"], sigma, **style.line("switching"))
            twin.axhline(0.0, color=grey, lw=0.5)
            if top > 0:
                twin.set_ylim(-1.15 * top, 1.15 * top)
            twin.set_ylabel(f"−∂H/∂{label}", color=grey)
            twin.tick_params(axis="y", labelcolor=grey, labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t")
    return fig


def optimum_symbol(rows: list[dict]) -> str:
    """"T*" when every solved point's objective is its final time (a time-optimal problem), else "J*"."""
    pairs = [(r["objective"], r.get("final_time")) for r in rows if r["success"]]
    pairs = [(j, t) for j, t in pairs if j is not None and t is not None]
    if pairs and all(math.isclose(j, t, rel_tol=1e-9, abs_tol=1e-12) for j, t in pairs):
        return "T*"
    return "J*"


def _branch_label(column: str) -> str:
    """objective_gamma_up -> 'continued up in gamma' (from the lower neighbour)."""
    source = column.removeprefix("objective_")
    key, _, direction = source.rpartition("_")
    return f"continued {direction} in {key}" if direction in ("up", "down") else source


@style.styled
def plot_sweep(rows: list[dict], key: str = "gamma", branches=()):
    """The optimum against the swept key (Gamma by default), failed points marked.

    ``branches``: columns of the other sources' best values (e.g. ``objective_gamma_up``),
    drawn faintly behind the best envelope, each in its own line style and marker.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = style.figure(style.SINGLE * 1.3, 3.0)
    g = np.array([r[key] for r in rows])
    drawn = 0
    for column in branches:
        b = np.array([np.nan if r.get(column) is None else r[column] for r in rows], float)
        if np.isfinite(b).any():
            ax.plot(g, b, **style.SERIES[drawn % len(style.SERIES)], lw=0.8, alpha=0.5,
                    label=_branch_label(column))
            drawn += 1
    obj = np.array([r["objective"] if r["objective"] is not None else np.nan for r in rows], float)
    ok = np.array([r["success"] for r in rows], bool)
    ax.plot(g[ok], obj[ok], **style.line("solved"), label="best (solved)" if branches else "solved")
    if (~ok).any():
        ax.plot(g[~ok], np.where(np.isfinite(obj[~ok]), obj[~ok], np.nanmin(obj) if ok.any() else 0),
                **style.line("failed"), label="not converged")
    ax.set_xlabel("Γ" if key == "gamma" else key)
    ax.set_ylabel(optimum_symbol(rows))
    if drawn or (~ok).any():
        style.legend_above(ax, ncol=2)
    return fig


def result_figures(solution: dict, traj: dict, controls: dict, costates: dict | None = None) -> dict:
    """{"path": Figure, "time": Figure} of one result (``costates`` for the switching
    functions; None when the folder has no costates.csv)."""
    return {"path": plot_path(solution, traj), "time": plot_time(solution, traj, controls, costates)}


# -- the command line's savers: the only functions here that write files ----------------------
def save_result_plots(folder: Path, solution: dict, traj: dict, controls: dict):
    """Draw and save path.png/.pdf and time.png/.pdf into a result folder (costates.csv, when
    present, for the switching functions): the ``draw`` of :func:`problems.store.write_outcome`."""
    from fluid_ocp.problems.store import read_csv

    path = Path(folder) / "costates.csv"     # absent in folders written before it existed
    costates = read_csv(path) if path.is_file() else None
    for stem, fig in result_figures(solution, traj, controls, costates).items():
        style.save(fig, folder, stem)


def replot(folder: Path):
    """Redraw the plots of a result folder, or the plot of a sweep folder."""
    from fluid_ocp.problems.store import SavedFileError, load_result, marker_kind
    from fluid_ocp.problems.sweep import axis_columns, read_sweep

    folder = Path(folder)
    if (folder / "sweep.csv").is_file() and not (folder / "solution.json").is_file():
        rows = read_sweep(folder / "sweep.csv")
        if not rows:          # a plot drawn before would show points the table no longer has
            if marker_kind(folder) == "sweep":
                for stale in style.FORMATS:
                    (folder / f"sweep.{stale}").unlink(missing_ok=True)
            raise SavedFileError(f"{folder / 'sweep.csv'}: no points (only its header); nothing "
                                 "to plot, and no sweep plot is kept")
        keys = axis_columns(rows[0])
        if len(keys) == 1:
            style.save(plot_sweep(rows, keys[0], branches=[k for k in rows[0] if k.startswith("objective_")]),
                       folder, "sweep")
        return
    save_result_plots(folder, *load_result(folder, finite=False))   # a failed solve may hold NaN
