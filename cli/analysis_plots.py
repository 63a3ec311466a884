"""Plots of `ocp compare`, `ocp holdmap` and `ocp figures` (drawing only; the numbers come
from problems.compare, problems.holdmap and problems.figures). Each function builds and returns
a ``matplotlib.figure.Figure`` and writes nothing; the command line saves it
(:func:`cli.style.save`). Style is cli.style's; captions go to figures.json / comparison.json /
holdmap.json and the README, never into the figure."""
from __future__ import annotations

import math

import numpy as np

from . import style
from .style import pi_axis, pi_text


# -- ocp compare ---------------------------------------------------------------------------
POLAR = (("ψ", "psi"), ("φ", "phi"), ("ρ", "rho"), ("Ω", "Omega"))   # labels and columns of the polar tables


def _named(analytic, optimal, matched, best):
    """The polar tables of problems.compare by column name (ANALYTIC_COLUMNS for the analytic
    members, OPTIMAL_POLAR_COLUMNS for the optimizer)."""
    from fluid_ocp.problems.compare import ANALYTIC_COLUMNS, OPTIMAL_POLAR_COLUMNS
    from fluid_ocp.problems.tables import Table

    def name(a, columns):
        return a if a is None or isinstance(a, Table) else Table(columns, a)
    return (name(analytic, ANALYTIC_COLUMNS), name(optimal, OPTIMAL_POLAR_COLUMNS),
            name(matched, ANALYTIC_COLUMNS), name(best, ANALYTIC_COLUMNS))


def constant_panels(analytic, optimal, matched=None, best=None) -> dict:
    """{label: value} of psi, phi, rho when constant on every curve (rho = rho_bar on a circle,
    phi = phi0 on a slider): such a variable gets no panel, the caption gives its value."""
    analytic, optimal, matched, best = _named(analytic, optimal, matched, best)
    out = {}
    for label, k in POLAR[:3]:
        cols = [analytic[k], optimal[k]] + [c[k] for c in (matched, best) if c is not None]
        if _constant(*cols):
            out[label] = float(np.asarray(analytic[k], float)[0])
    return out


#: the optimizer's curve lies on its reference when the two stay within this fraction of the
#: panel's height (the span of every curve drawn in it) of each other
OVERLAP = 0.1


def difference_shown(analytic, optimal, best=None) -> bool:
    """Whether compare.png gets its column of optimal − reference (the best member, else the
    paper's): when in every panel the optimizer's curve lies on its reference, within
    :data:`OVERLAP` of the height the paper's member, the best member and the optimizer span
    there, so that the plot alone cannot tell them apart."""
    analytic, optimal, _, best = _named(analytic, optimal, None, best)
    reference = best if best is not None else analytic
    constant = constant_panels(analytic, optimal, None, best)
    for label, k in POLAR:
        if label in constant:
            continue
        d = _difference(optimal["t"], optimal[k], reference["t"], reference[k], angle=label in ("ψ", "φ"))
        values = np.concatenate([np.asarray(c[k], float) for c in (analytic, optimal, best) if c is not None])
        height = float(np.ptp(values[np.isfinite(values)]))
        if not (np.isfinite(d).any() and np.nanmax(np.abs(d)) <= OVERLAP * height):
            return False
    return True


def compare_caption(record: dict, constant: dict | None = None, difference: bool = False) -> str:
    """The caption of compare.png (written to comparison.json; the figure has no title);
    ``difference``: the figure has the column of :func:`difference_shown`."""
    m, g = record["methods"], record["geometry"]
    shown = ", ".join(label for label, _ in POLAR if label not in (constant or {}))
    text = (f"{record['name']}: {shown} of the paper's analytic member "
            f"({m['analytic']['member']}; {style.LOOKS['analytic']}), "
            + (f"of the analytic member through the optimizer's start ({style.LOOKS['matched']}), " if "analytic_matched" in m else "")
            + (f"of the best analytic member ({m['analytic_best']['member']}; {style.LOOKS['best']}), " if "analytic_best" in m else "")
            + f"and of the optimizer ({style.LOOKS['optimal']}), r/σ = {g['r_over_sigma']:.3g} ({g['region']})"
            + (f"; right: optimal − {_reference_name(m)}" if difference else "") + "; effort analytic "
            f"{m['analytic']['effort']:.4g}"
            + (f", best member {m['analytic_best']['effort']:.4g}" if "analytic_best" in m else "")
            + f", optimal {m['optimal']['effort']:.4g}; full model: the paper's member "
            f"{deviation_text(m['analytic'], record['tolerance'])}, the optimizer "
            f"{deviation_text(m['optimal'], record['tolerance'])}")
    for label, value in (constant or {}).items():
        text += f"; {label} = {pi_text(value) if label != 'ρ' else f'{value:.4g}'} on every curve (no panel)"
    if m.get("analytic_matched", {}).get("holding_time") == 0:
        text += "; the analytic member through the optimizer's start is out of the bounds at t = 0"
    return text


def deviation_text(entry: dict, tolerance: float) -> str:
    """How far the full model leaves the point, as the hold is judged: the optimizer's largest
    per-axis deviation (its box is |x - x*|, |y - y*| <= tolerance) against the tolerance and the
    slack problems.holdbox allows; an analytic member (held exactly, no box) by its distance."""
    from fluid_ocp.problems.holdbox import BOX_SLACK

    box = entry.get("full_model_box_deviation")
    if box:
        return (f"per-axis deviation {max(box):.4e} against the tolerance {tolerance:.0e} "
                f"(+{100 * BOX_SLACK:g} % allowed)")
    return f"distance from the point {entry['full_model_drift']:.2e}"


def _reference_name(methods: dict) -> str:
    """What the difference column subtracts: the best member when there is one, else the paper's."""
    return "the best member" if "analytic_best" in methods else "the paper's member"


def _constant(*columns, rtol=1e-9) -> bool:
    values = np.concatenate([np.asarray(c, float) for c in columns])
    values = values[np.isfinite(values)]
    return values.size > 0 and float(np.ptp(values)) <= rtol * max(1.0, float(np.abs(values).max()))


@style.styled
def plot_compare(record: dict, analytic: np.ndarray, optimal: np.ndarray,
                 matched: np.ndarray | None = None, best: np.ndarray | None = None):
    """psi, phi, rho, Omega against t: analytic (paper's member), analytic through the
    optimizer's start, the best analytic member, and the optimizer's solution mapped to the
    same polar variables; beside each panel, optimal minus the best member (the paper's member
    when there is no best) when the two lie on top of each other (:func:`difference_shown`).
    A variable constant on every curve (:func:`constant_panels`) gets no panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    m = record["methods"]
    if matched is not None and m.get("analytic_matched", {}).get("holding_time") == 0:
        matched = None      # out of the bounds at its very start: nothing to draw, said in the caption
    analytic, optimal, matched, best = _named(analytic, optimal, matched, best)
    constant = constant_panels(analytic, optimal, matched, best)
    panels = [(label, k) for label, k in POLAR if label not in constant]
    reference = best if best is not None else analytic
    difference = difference_shown(analytic, optimal, best)
    fig, axes = style.figure(style.DOUBLE, 1.5 * len(panels) + 0.6, len(panels), 2 if difference else 1,
                             sharex=True, squeeze=False, gridspec_kw={"width_ratios": (2.3, 1.0) if difference else (1,)})
    marks = max(1, len(optimal["t"]) // 24)                 # about 24 markers along the optimizer's curve
    for row, (label, k) in zip(axes, panels):
        ax = row[0]
        ax.plot(analytic["t"], analytic[k], **style.line("analytic"),
                label="analytic: the paper's member")      # the members are named in the caption
        if matched is not None:
            ax.plot(matched["t"], matched[k], **style.line("matched"), label="analytic: through the optimizer's start")
        if best is not None:
            ax.plot(best["t"], best[k], **style.line("best"), label="analytic: the best member")
        ax.plot(optimal["t"], optimal[k], **style.line("optimal"), markevery=marks,
                drawstyle="steps-post" if label == "Ω" else "default",   # Omega: the zero-order hold
                label=f"optimal ({m['optimal']['status']})")
        if label == "Ω":
            b = record["bounds"]["Omega_max"]
            lo, hi = ax.get_ylim()
            for v in (-b, b):
                if lo - 0.2 * abs(hi - lo) <= v <= hi + 0.2 * abs(hi - lo):
                    ax.axhline(v, **style.line("bound"))
        if label in ("ψ", "φ"):
            cols = [analytic[k], optimal[k]] + [c[k] for c in (matched, best) if c is not None]
            from .plots import angle_axis

            angle_axis(ax, np.concatenate(cols))
        ax.set_ylabel(label)
        if difference:
            dax = row[1]
            dax.plot(optimal["t"], _difference(optimal["t"], optimal[k], reference["t"], reference[k],
                                               angle=label in ("ψ", "φ")), **style.line("difference"))
            dax.axhline(0.0, color=style.GREY, lw=0.5)
            dax.set_ylabel(f"Δ{label}")
            dax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
    if difference:
        axes[0, 1].set_title(f"optimal − {_reference_name(m).removeprefix('the ')}", loc="left")
    for ax in axes[-1]:
        ax.set_xlabel("t")
    style.legend_above(axes[0, 0], ncol=2)
    return fig


def _difference(t, y, t_ref, y_ref, angle: bool = False) -> np.ndarray:
    """y - y_ref at the times t (y_ref interpolated; NaN outside its time span), angles wrapped
    to (-pi, pi]."""
    ref = np.interp(t, t_ref, y_ref, left=np.nan, right=np.nan)
    d = np.asarray(y, float) - ref
    return -np.remainder(-d + math.pi, 2 * math.pi) + math.pi if angle else d


# -- ocp holdmap ---------------------------------------------------------------------------
def holdmap_caption(settings: dict) -> str:
    """The caption of holdmap.png (written to holdmap.json; the figure has no title)."""
    b = settings["bounds"]
    return (f"{settings['name']}: longest holding time at each grid point with |ṡ| ≤ {b['sdot_max']:g}, "
            f"|Ω| ≤ {b['Omega_max']:g}, tolerance {settings['tolerance']:g}, capped at "
            f"{settings['horizon_max']:g}: a) the Appendix-A family, b) the optimizer; dashed: the rest "
            f"circle r = σ")


#: holdmap markers: the diameter (points) on a 5 x 5 grid, smaller on finer grids; values are
#: written inside a marker only when it is at least LABEL_MIN points across
MARKER_PT, LABEL_MIN = 19.0, 12.0


@style.styled
def plot_holdmap(rows: list, settings: dict):
    """Analytic and optimal holding times on the grid, the rest circle r = sigma drawn under the
    markers and each value written inside its marker (so no label crosses the circle).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    from matplotlib.patches import Circle

    cap = settings["horizon_max"]
    fig, axes = style.figure(style.DOUBLE, 3.4, 1, 2, sharey=True, layout="constrained")
    x = np.array([r["x"] for r in rows])
    y = np.array([r["y"] for r in rows])
    cmap = matplotlib.colormaps["viridis"]          # luminance rises with the value: no hue needed
    norm = matplotlib.colors.Normalize(0.0, cap)
    diameter = MARKER_PT * min(1.0, 5.0 / max(len(np.unique(x)), 1))
    for ax, key, title in ((axes[0], "analytic_time", "a) analytic (Appendix A family)"),
                           (axes[1], "optimal_time", "b) optimizer")):
        vals = np.array([r[key] for r in rows], float)
        capped = np.where(np.isfinite(vals), np.minimum(vals, cap), cap)
        known = ~np.isnan(vals)
        sc = ax.scatter(x[known], y[known], c=capped[known], cmap=cmap, norm=norm, s=diameter ** 2,
                        edgecolors="k", linewidths=0.5, zorder=3)
        if diameter >= LABEL_MIN:
            for xi, yi, v, c in zip(x, y, vals, capped):
                text = "—" if np.isnan(v) else ("∞" if not np.isfinite(v) else
                                                (f"≥{cap:g}" if v >= cap * (1 - 1e-6) else f"{v:.3g}"))
                dark = np.isfinite(c) and _luminance(cmap(norm(c))) < 0.4
                ax.text(xi, yi, text, ha="center", va="center", fontsize=5.5, zorder=4,
                        color="w" if dark else "k")
        cx, cy = settings["rest_centre"]
        ax.add_patch(Circle((cx, cy), settings["rest_radius"], fill=False, ls="--", lw=1.2,
                            color=style.OKABE_ITO["vermillion"], zorder=2))
        ax.set_aspect("equal")
        ax.margins(0.1)
        ax.set_title(title, loc="left")
        ax.set_xlabel("x")
        ax.grid(False)
    axes[0].set_ylabel("y")
    fig.colorbar(sc, ax=list(axes), shrink=0.85, label=f"holding time T (capped at {cap:g})")
    return fig


def _luminance(rgba) -> float:
    """Relative luminance of an sRGB colour (WCAG): picks white or black text on a marker."""
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgba[:3]]
    return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]


# -- ocp figures ---------------------------------------------------------------------------
def _fig2(d, ax):
    from matplotlib.patches import Circle

    cx, cy = d["centre"]
    ax.add_patch(Circle((cx, cy), d["radius"], color=style.COLORS["rest"], alpha=0.15))
    ax.add_patch(Circle((cx, cy), d["radius"], fill=False, color=style.COLORS["rest"], lw=1.5))
    ax.plot(cx, cy, "k+")
    for (label, (px, py)), marker, colour in zip(d["points"].items(), "osD^",
                                                 ("blue", "vermillion", "orange", "reddish purple")):
        ax.plot(px, py, marker, color=style.OKABE_ITO[colour], ms=4.5, label=label)
    ax.text(cx, cy + 0.3 * d["radius"], "r < σ", ha="center")
    ax.text(cx + 1.25 * d["radius"], cy + 1.0 * d["radius"], "r > σ", ha="center")
    ax.set_xlim(cx - 2 * d["radius"], cx + 2 * d["radius"])
    ax.set_ylim(cy - 2 * d["radius"], cy + 2 * d["radius"])
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    style.legend_above(ax, ncol=1)


def _stacked(fig_axes, t, series, angles=()):
    """One panel per variable (their scales differ), sharing t; angle panels in pi-multiples."""
    for ax, (label, y) in zip(fig_axes, series):
        ax.plot(t, y)
        ax.set_ylabel(label)
        if label in angles:
            from .plots import angle_axis

            angle_axis(ax, y)
    fig_axes[-1].set_xlabel("t")


def _fig4(d, ax):
    # a) and b) lie on different ranges of phi; b) also carries markers, so no pair of curves
    # differs by hue alone
    for key, look in (("a", dict(color=style.OKABE_ITO["blue"])),
                      ("b", dict(color=style.OKABE_ITO["vermillion"], marker="s", ms=2.5, markevery=(20, 60)))):
        for branch, ls in ((1, "-"), (2, "--")):
            ax.plot(d[f"phi_{key}{branch}"], d[f"phidot_{key}{branch}"], ls=ls, lw=1.2, **look,
                    label=f"{key}) φ ∈ {'(−π/2, π/2)' if key == 'a' else '(π/2, 3π/2)'}, branch {branch}")
    for v in (-0.5 * math.pi, 0.5 * math.pi, 1.5 * math.pi):
        ax.axvline(v, color="k", ls=":", lw=0.8)
    ax.set_ylim(-8, 8)
    pi_axis(ax, "x", 0.5)
    ax.set_xlabel("φ")
    ax.set_ylabel("φ̇")
    style.legend_above(ax, ncol=2)


def _fig5(d, axes):
    """Column a) and b): phi on top (pi-multiples), Omega below (clipped where it diverges)."""
    for col, (key, phi0) in enumerate((("a", 0.0), ("b", math.pi))):
        t, phi, Om = d[f"t_{key}"], d[f"phi_{key}"], d[f"Omega_{key}"]
        end = d[f"end_{key}"]
        core = t <= 0.95 * end                      # Omega diverges at the end time
        lo, hi = float(Om[core].min()), float(Om[core].max())
        pad = 0.3 * max(hi - lo, 1e-3)
        top, bottom = axes[0, col], axes[1, col]
        top.plot(t, phi)
        top.set_title(f"{key}) φ₀ = {pi_text(phi0)}", loc="left")
        pi_axis(top, "y", 0.25)
        top.set_ylabel("φ")
        bottom.plot(t, np.clip(Om, lo - 2 * pad, hi + 2 * pad), color=style.OKABE_ITO["vermillion"])
        bottom.set_ylim(lo - pad, hi + pad)
        bottom.set_ylabel("Ω")
        bottom.set_xlabel("t")
        for ax in (top, bottom):
            ax.axvline(end, color="k", ls=":", lw=0.8)


def _portrait(p, ax, title=None):
    curve = style.line("curve")
    for psi, rho, direction in p["curves"]:
        ax.plot(psi, rho, **curve)
        ok = np.nonzero(np.isfinite(rho) & (rho < RHO_MAX))[0]
        if ok.size > 10:         # an arrow in the direction of motion along the curve
            i = ok[len(ok) // 2]
            j = min(i + 5, len(psi) - 1) if direction > 0 else max(i - 5, 0)
            ax.annotate("", xy=(psi[j], rho[j]), xytext=(psi[i], rho[i]),
                        arrowprops=dict(arrowstyle="->", color=curve["color"], lw=curve["lw"]))
    keep = _spaced(p["ode_psi"], p["ode_rho"], (2 * math.pi, RHO_MAX), DOT_SPACING)
    ax.plot(p["ode_psi"][keep], p["ode_rho"][keep], **style.line("numerical"), zorder=3)   # on top of the curves
    for v in p["asymptotes"]:
        ax.axvline(v, color="k", ls=":", lw=0.8)
    ax.set_xlim(-math.pi, math.pi)
    ax.set_ylim(0, RHO_MAX)
    pi_axis(ax, "x", 0.5)
    ax.set_xlabel("ψ")
    ax.set_ylabel("ρ")
    ax.set_title(title or f"r = {p['r']:g}, σ = {p['sigma']:g}, φ₀ = {pi_text(p['phi0'])}", loc="left")


RHO_MAX = 4.0          # the rho range of the phase portraits
DOT_SPACING = 0.025    # the integrated trajectory's dots: at least this far apart (fraction of the axes)


def _spaced(x, y, scale, spacing) -> np.ndarray:
    """Indices of the points of (x, y) kept so that each is at least ``spacing`` from the last
    kept one, in axes fractions (x / scale[0], y / scale[1]); non-finite points are dropped.
    Samples of an integrated trajectory crowd where it is slow; spaced, each dot shows."""
    keep, last = [], None
    for i, (u, v) in enumerate(zip(np.asarray(x, float) / scale[0], np.asarray(y, float) / scale[1])):
        if not (np.isfinite(u) and np.isfinite(v)):
            continue
        if last is None or math.hypot(u - last[0], v - last[1]) >= spacing:
            keep.append(i)
            last = (u, v)
    return np.array(keep, int)


@style.styled
def plot_figure(name: str, d: dict):
    """One figure of problems.figures (no title: the caption is ``d["caption"]``, written to
    figures.json).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if name == "fig2":
        fig, ax = style.figure(style.SINGLE, 4.0)
        _fig2(d, ax)
    elif name == "fig3":
        fig, axes = style.figure(style.DOUBLE * 0.8, 4.2, 3, 1, sharex=True)
        _stacked(axes, d["t"], (("ψ", d["psi"]), ("φ", d["phi"]), ("Ω", d["Omega"])), angles=("ψ", "φ"))
    elif name == "fig4":
        fig, ax = style.figure(style.DOUBLE * 0.8, 3.4)
        _fig4(d, ax)
    elif name == "fig5":
        fig, axes = style.figure(style.DOUBLE, 3.6, 2, 2, sharex="col")
        _fig5(d, axes)
    elif name == "fig6":
        fig, axes = style.figure(style.DOUBLE * 0.8, 4.2, 3, 1, sharex=True)
        _stacked(axes, d["t"], (("ρ", d["rho"]), ("ψ", d["psi"]), ("Ω", d["Omega"])), angles=("ψ",))
    else:
        panels = d["panels"]
        fig, axes = style.figure(min(style.DOUBLE, 3.2 * len(panels)) if len(panels) > 1 else style.SINGLE * 1.3,
                                 3.2, 1, len(panels), squeeze=False)
        letters = "abcdefgh"
        titles = d.get("titles") or [None] * len(panels)
        for k, (ax, p, title) in enumerate(zip(axes[0], panels, titles)):
            if title is None and len(panels) > 1:
                title = f"r = {p['r']:g}"
            if title is not None and len(panels) > 1 and not title[:2] == f"{letters[k]})":
                title = f"{letters[k]}) {title}"
            _portrait(p, ax, title)        # no legend: the caption says what the dots are
    return fig
