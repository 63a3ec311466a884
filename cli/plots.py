"""Plots of saved results (PNG at 300 dpi and PDF). Only drawing: every number comes from the
files. Style, sizes and saving are cli.style's; captions are in results/README.md."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import style


def _number(v) -> float:
    """A saved number; null (a non-finite value, e.g. the objective of a failed solve) is NaN."""
    return float("nan") if v is None else float(v)


def _save(fig, folder: Path, stem: str):
    style.save(fig, folder, stem)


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
def plot_path(folder: Path, solution: dict, traj: dict, instants: int = 4):
    """The body's path with the rest circle (r = sigma), the disc r < sigma, outlines and mass."""
    from matplotlib.patches import Circle

    geo = solution["geometry"]
    fig, ax = style.figure(style.DOUBLE * 0.6, 4.4)
    if geo.get("rest_radius"):
        cx, cy = geo["rest_centre"]
        ax.add_patch(Circle((cx, cy), geo["rest_radius"], color=style.COLORS["rest"], alpha=0.12,
                            label="disc r < σ (indefinite holding)"))
        ax.add_patch(Circle((cx, cy), geo["rest_radius"], fill=False, color=style.COLORS["rest"], lw=1.2,
                            label="rest circle r = σ"))
    ax.plot(traj["x"], traj["y"], color=style.COLORS["path"], lw=1.5,
            label=f"body centre O₁, T = {_number(solution['final_time']):.4g}")
    t = traj["t"]
    for k in np.linspace(0, len(t) - 1, instants).astype(int):
        x, y, al = traj["x"][k], traj["y"][k], traj["alpha"][k]
        ox, oy = _body_outline(solution.get("shell"), x, y, al)
        ax.plot(ox, oy, color="0.6", lw=0.6)
        c, s = np.cos(al), np.sin(al)
        mx, my = x + c * traj["xi"][k] - s * traj["eta"][k], y + s * traj["xi"][k] + c * traj["eta"][k]
        ax.plot([x, mx], [y, my], color="tab:red", lw=0.8)
        ax.plot(mx, my, "o", color="tab:red", ms=3)
    goal = solution.get("target") or solution.get("point")
    if goal:
        ax.plot(*goal, "k*", ms=10, label="target" if "target" in solution else "holding point")
    ax.plot(traj["x"][0], traj["y"][0], "ko", ms=4, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    style.legend_above(ax, ncol=2)
    _save(fig, folder, "path")


@style.styled
def plot_time(folder: Path, solution: dict, traj: dict, controls: dict, costates: dict | None = None):
    """States and controls against time, with their bounds; with the costates, each control's
    switching function -dH/du on a second axis (the optimal control has its sign on bang arcs)."""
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
            ax.axhline(lim, color="k", ls="--", lw=0.8)
    ax.set_ylabel("s")
    edges = np.append(controls["t_start"], controls["t_end"][-1:])
    for ax, key, bound, label in ((axes[1, 1], "sdot", b["sdot_max"], "ṡ"),
                                  (axes[2, 1], "Omega", b["Omega_max"], "Ω")):
        ax.stairs(controls[key], edges, baseline=None)
        ax.axhline(bound, color="k", ls="--", lw=0.8)
        ax.axhline(-bound, color="k", ls="--", lw=0.8)
        ax.set_ylabel(label)
        if costates is not None and f"dH_d{key}" in costates:
            sigma = -np.asarray(costates[f"dH_d{key}"])
            top = float(np.nanmax(np.abs(sigma))) if np.isfinite(sigma).any() else 0.0
            if bound > 0:                                     # (0 for the s' of a fixed mass)
                ax.set_ylim(-1.15 * bound, 1.15 * bound)      # both zeros on one line
            twin = ax.twinx()
            twin.grid(False)
            twin.spines["right"].set_visible(True)
            twin.plot(costates["t"], sigma, color=style.COLORS["switching"], lw=0.9, ls=":")
            twin.axhline(0.0, color=style.COLORS["switching"], lw=0.5)
            if top > 0:
                twin.set_ylim(-1.15 * top, 1.15 * top)
            twin.set_ylabel(f"−∂H/∂{label}", color=style.COLORS["switching"])
            twin.tick_params(axis="y", labelcolor=style.COLORS["switching"], labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t")
    _save(fig, folder, "time")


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
def plot_sweep(folder: Path, rows: list[dict], name: str, key: str = "gamma", branches=()):
    """The optimum against the swept key (Gamma by default), failed points marked.

    ``branches``: columns of the other sources' best values (e.g. ``objective_gamma_up``),
    drawn faintly behind the best envelope.
    """
    fig, ax = style.figure(style.SINGLE * 1.3, 3.0)
    g = np.array([r[key] for r in rows])
    drawn = 0
    for n, column in enumerate(branches):
        b = np.array([np.nan if r.get(column) is None else r[column] for r in rows], float)
        if np.isfinite(b).any():
            ax.plot(g, b, ".-", color=f"C{n + 1}", lw=0.8, alpha=0.35, label=_branch_label(column))
            drawn += 1
    obj = np.array([r["objective"] if r["objective"] is not None else np.nan for r in rows], float)
    ok = np.array([r["success"] for r in rows], bool)
    ax.plot(g[ok], obj[ok], "o-", ms=3, color="C0", label="best (solved)" if branches else "solved")
    if (~ok).any():
        ax.plot(g[~ok], np.where(np.isfinite(obj[~ok]), obj[~ok], np.nanmin(obj) if ok.any() else 0),
                "rx", label="not converged")
    ax.set_xlabel("Γ" if key == "gamma" else key)
    ax.set_ylabel(optimum_symbol(rows))
    if drawn or (~ok).any():
        style.legend_above(ax, ncol=2)
    _save(fig, folder, "sweep")


def plot_result(folder: Path, solution: dict, traj: dict, controls: dict):
    """Path and time plots of a result folder (costates.csv, when present, for the switching
    functions)."""
    from fluid_ocp.problems.store import read_csv

    plot_path(folder, solution, traj)
    path = Path(folder) / "costates.csv"     # absent in folders written before it existed
    plot_time(folder, solution, traj, controls, read_csv(path) if path.is_file() else None)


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
            plot_sweep(folder, rows, folder.name, keys[0],
                       branches=[k for k in rows[0] if k.startswith("objective_")])
        return
    plot_result(folder, *load_result(folder, finite=False))   # a failed solve may hold NaN
