"""Figures every reader can read: plotting functions return Figures and write nothing; Okabe-Ito
colours that stay apart under colour-vision deficiencies, never the only difference between two
lines; a difference column where the compare plot's curves overlap; time labels on the path's
snapshots; no label on the holdmap's rest circle; the phase portraits' integrated dots visible.

The data are small synthetic records laid out as the saved files are (the plots read nothing
else), so these tests need no solve.
"""
import itertools
import math

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from fluid_ocp.cli import analysis_plots, plots, style
from fluid_ocp.problems.compare import ANALYTIC_COLUMNS, OPTIMAL_POLAR_COLUMNS
from fluid_ocp.problems.figures import figure

T = 4.7
SNAPSHOT_TIMES = ("t = 0", "t = 1.57", "t = 3.13", "t = 4.7")      # 4 instants of 301 samples on [0, 4.7]


def solution_and_files():
    """A transfer's solution.json (the keys the plots read) and its three tables."""
    t = np.linspace(0.0, T, 301)
    s = 2.0 * np.sin(1.3 * t)
    traj = {"t": t, "x": 0.4 * t / T + 0.05 * np.sin(3 * t), "y": 0.2 * (t / T) ** 2,
            "alpha": 0.6 * np.sin(t), "s": s, "xi": 0.3 * np.cos(s), "eta": 0.3 * np.sin(s)}
    edges = np.linspace(0.0, T, 48)
    mid = 0.5 * (edges[:-1] + edges[1:])
    controls = {"t_start": edges[:-1], "t_end": edges[1:], "sdot": 3.0 * np.sign(np.sin(2 * mid)),
                "Omega": 3.0 * np.sign(np.cos(1.5 * mid))}
    costates = {"t": edges, "dH_dsdot": -0.2 * np.sin(2 * edges), "dH_dOmega": -0.1 * np.cos(1.5 * edges)}
    solution = {"geometry": {"rest_centre": [0.2, -0.1], "rest_radius": math.hypot(0.2, 0.1)},
                "final_time": T, "target": [0.4, 0.2], "shell": {"a": 0.5, "b": 0.5},
                "bounds": {"sdot_max": 3.0, "Omega_max": 3.0}, "s_limits": []}
    return solution, traj, controls, costates


def sweep_rows():
    rows = []
    for k, g in enumerate(np.linspace(-1, 1, 7)):
        ok = k != 3
        rows.append({"gamma": g, "objective": 5 + g ** 2 if ok else None, "final_time": 5 + g ** 2 if ok else None,
                     "success": ok, "objective_gamma_up": 5.1 + g ** 2, "objective_gamma_down": 5.2 + g ** 2})
    return rows


OFFSET = 1e-3          # the optimizer = the best member + OFFSET in psi, phi, Omega (psi also + 2 pi)


def compare_tables():
    """record, analytic, optimal, matched, best as problems.compare gives them (rho constant)."""
    t = np.linspace(0.0, 12.0, 241)
    def member(psi0, phi0, omega0):
        psi, phi, Om = psi0 + 0.1 * t, phi0 + 0.05 * t, omega0 + 0.01 * np.sin(t)
        return np.column_stack([t, psi, phi, np.ones_like(t), Om, np.cos(phi), np.sin(phi), psi - phi])
    analytic, best = member(0.0, 0.0, -1.5), member(2.2, -0.3, -0.15)
    matched = best.copy()
    o = best[:, :5] + [0.0, OFFSET + 2 * math.pi, OFFSET, 0.0, OFFSET]   # psi a turn further on; rho the same
    optimal = np.column_stack([o, np.zeros_like(t), best[:, 7], best[:, 2]])
    methods = {"analytic": {"member": "branch 1, ψ0 = 0", "effort": 0.06, "full_model_drift": 1e-12},
               "analytic_matched": {"holding_time": math.inf},
               "analytic_best": {"member": "branch 1, ψ0 = 2.2", "effort": 0.0541},
               "optimal": {"status": "solved", "effort": 0.0536, "full_model_drift": 1.4e-4}}
    record = {"name": "fig3", "methods": methods, "bounds": {"Omega_max": 3.0},
              "geometry": {"r_over_sigma": 0.63, "region": "inside"}}
    return record, analytic, optimal, matched, best


def holdmap_rows():
    """5 x 5 grid with spacing sigma around the rest circle, as problems.holdmap lays it out."""
    cx, cy, sigma = 0.2, -0.1, math.hypot(0.2, 0.1)
    rows = []
    for i, j in itertools.product(range(5), range(5)):
        r = math.hypot(i - 2, j - 2)
        inside = r <= 1 + 1e-9
        rows.append({"x": cx + (j - 2) * sigma, "y": cy + (2 - i) * sigma,
                     "analytic_time": math.inf if inside else 14.2 / r, "optimal_time": 20.0 if inside else 14.6 / r})
    settings = {"horizon_max": 20.0, "rest_centre": (cx, cy), "rest_radius": sigma}
    return rows, settings


def every_figure():
    """name -> Figure, one of each plotting function (and the cheap paper figures)."""
    solution, traj, controls, costates = solution_and_files()
    rows = sweep_rows()
    figs = plots.result_figures(solution, traj, controls, costates)
    figs["sweep"] = plots.plot_sweep(rows, "gamma", branches=["objective_gamma_up", "objective_gamma_down"])
    figs["compare"] = analysis_plots.plot_compare(*compare_tables())
    figs["holdmap"] = analysis_plots.plot_holdmap(*holdmap_rows())
    for name in ("fig2", "fig3", "fig4", "fig5", "fig7", "fig10"):
        figs[name] = analysis_plots.plot_figure(name, figure(name))
    return figs


@pytest.fixture(scope="module")
def figs():
    return every_figure()


def test_plot_functions_return_figures_and_write_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    figs = every_figure()
    assert all(isinstance(f, Figure) for f in figs.values()) and len(figs) == 11
    assert list(tmp_path.iterdir()) == []


def test_the_save_helper_writes_png_and_pdf(tmp_path, figs):
    style.save(figs["path"], tmp_path, "path")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.pdf", "path.png"]


def _look(line) -> tuple:
    """What tells a line apart besides its colour: line style, marker, and width by factors of 2."""
    return line.get_linestyle(), line.get_marker(), round(math.log2(line.get_linewidth()))


@pytest.mark.parametrize("name", ["path", "time", "sweep", "compare", "holdmap", "fig2", "fig3", "fig4",
                                  "fig5", "fig7", "fig10"])
def test_no_two_lines_of_an_axes_differ_by_hue_alone(figs, name):
    for ax in figs[name].axes:
        colours = {}
        for line in ax.lines:
            if line.get_linestyle() == "None" and line.get_marker() in ("None", "", None):
                continue
            colours.setdefault(_look(line), set()).add(to_rgb(line.get_color()))
        assert all(len(c) == 1 for c in colours.values()), (name, colours)


# Machado, Oliveira & Fernandes (2009), full severity, on linear RGB
CVD = {"deuteranopia": [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413],
                        [-0.011820, 0.042940, 0.968881]],
       "protanopia": [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216],
                      [-0.003882, -0.048116, 1.051998]]}


def _lab(colour, deficiency):
    """CIELAB (D65) of an sRGB colour as seen with the deficiency."""
    c = np.asarray(to_rgb(colour))
    linear = np.clip(np.array(CVD[deficiency]) @ np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4), 0, 1)
    X = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ linear
    X = X / np.array([0.95047, 1.0, 1.08883])
    f = np.where(X > (6 / 29) ** 3, np.cbrt(X), X / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


@pytest.mark.parametrize("deficiency", CVD)
def test_the_compare_colours_stay_apart_under_red_green_deficiencies(deficiency):
    """The four curves of the compare plot: smallest colour difference (CIE76) 17.9 under
    deuteranopia and 22.7 under protanopia; the tab: colours used before came to 7.3 and 5.7
    (red and green one olive, blue and purple one colour)."""
    colours = [style.LINES[r]["color"] for r in ("analytic", "matched", "best", "optimal")]
    gaps = [np.linalg.norm(_lab(a, deficiency) - _lab(b, deficiency)) for a, b in itertools.combinations(colours, 2)]
    assert min(gaps) >= 15.0
    assert set(colours) <= set(style.OKABE_ITO.values())


def test_compare_plot_has_a_difference_column_of_optimal_minus_best(figs):
    fig = figs["compare"]
    left, right = fig.axes[0::2], fig.axes[1::2]
    assert [a.get_ylabel() for a in left] == ["ψ", "φ", "Ω"]          # rho is constant: no panel
    assert [a.get_ylabel() for a in right] == ["Δψ", "Δφ", "ΔΩ"]
    assert right[0].get_title(loc="left") == "optimal − best member"
    for ax in right:                               # psi a turn further on: wrapped back to OFFSET
        assert np.asarray(ax.lines[0].get_ydata()) == pytest.approx(OFFSET, abs=1e-12)


def test_no_difference_column_where_the_optimizer_does_not_lie_on_its_reference():
    """hold-outside: the optimizer's psi is pi away from the best member's (no overlap to
    resolve), so the figure keeps one column and the caption names no difference."""
    record, analytic, optimal, matched, best = compare_tables()
    optimal = optimal.copy()
    optimal[:, 1] = best[:, 1] + 1.0                      # psi 1 away: 23 % of that panel's height 4.4
    assert not analysis_plots.difference_shown(analytic, optimal, best=best)
    fig = analysis_plots.plot_compare(record, analytic, optimal, matched, best)
    assert len(fig.axes) == 3 and all(not a.get_ylabel().startswith("Δ") for a in fig.axes)
    record = {**record, "tolerance": 1e-4}
    assert "right: optimal" not in analysis_plots.compare_caption(record, {}, difference=False)
    assert "right: optimal − the best member" in analysis_plots.compare_caption(record, {}, difference=True)


def test_compare_difference_is_nan_where_the_reference_has_no_value():
    t_ref = np.array([0.0, 1.0, 2.0])
    d = analysis_plots._difference(np.array([0.5, 3.0]), np.array([1.0, 1.0]), t_ref, np.array([0.0, 0.2, 0.4]))
    assert d[0] == pytest.approx(0.9) and math.isnan(d[1])


def test_path_snapshots_are_labelled_with_their_times_inside_the_axes(figs, tmp_path):
    fig = figs["path"]
    style.save(fig, tmp_path, "path")              # laid out as saved
    ax = fig.axes[0]
    labels = [t for t in ax.texts if t.get_text().startswith("t = ")]
    assert tuple(t.get_text() for t in labels) == SNAPSHOT_TIMES
    box = ax.get_window_extent()
    renderer = fig.canvas.get_renderer()
    for text in labels:
        e = text.get_window_extent(renderer)
        assert box.x0 <= e.x0 and e.x1 <= box.x1 and box.y0 <= e.y0 and e.y1 <= box.y1, text.get_text()


def test_path_legend_names_the_shell_outlines_and_the_mass(figs):
    texts = [t.get_text() for t in figs["path"].axes[0].get_legend().get_texts()]
    assert "shell outline at the time beside it" in texts and "internal mass, joined to O₁" in texts


def test_holdmap_values_sit_inside_their_markers_above_the_rest_circle(figs, tmp_path):
    fig = figs["holdmap"]
    style.save(fig, tmp_path, "holdmap")
    renderer = fig.canvas.get_renderer()
    rows, _ = holdmap_rows()
    radius = analysis_plots.MARKER_PT / 2 * fig.dpi / 72
    for ax in fig.axes[:2]:
        circle, = ax.patches
        markers, = ax.collections
        assert circle.get_zorder() < markers.get_zorder() < min(t.get_zorder() for t in ax.texts)
        assert sorted({t.get_text() for t in ax.texts}) in (["10", "5.02", "6.35", "7.1", "∞"],
                                                           ["10.3", "5.16", "6.53", "7.3", "≥20"])
        boxes = []
        for text, row in zip(ax.texts, rows):
            cx, cy = ax.transData.transform((row["x"], row["y"]))
            e = text.get_window_extent(renderer)
            corners = [(e.x0, e.y0), (e.x0, e.y1), (e.x1, e.y0), (e.x1, e.y1)]
            assert max(math.hypot(x - cx, y - cy) for x, y in corners) <= radius, text.get_text()
            boxes.append(e)
        assert not any(a.overlaps(b) for a, b in itertools.combinations(boxes, 2))


@pytest.mark.parametrize("name", ["fig7", "fig10"])
def test_portrait_dots_are_large_spaced_and_on_top_of_the_curves(figs, name):
    for ax in figs[name].axes:
        dots = [ln for ln in ax.lines if ln.get_linestyle() == "None"]
        curves = [ln for ln in ax.lines if ln.get_linestyle() == "-"]
        assert len(dots) == 1 and dots[0].get_markersize() >= 3
        assert dots[0].get_zorder() > max(c.get_zorder() for c in curves)
        u = np.asarray(dots[0].get_xdata()) / (2 * math.pi)
        v = np.asarray(dots[0].get_ydata()) / analysis_plots.RHO_MAX
        assert len(u) >= 5 and np.hypot(np.diff(u), np.diff(v)).min() >= analysis_plots.DOT_SPACING


def test_the_compare_caption_names_the_line_styles_the_figure_draws():
    words = {"-": "solid", ":": "dotted", "-.": "dash-dot", "--": "dashed"}
    for role in ("analytic", "matched", "best"):
        assert style.LOOKS[role] == words[style.LINES[role]["ls"]]
    optimal = style.LINES["optimal"]
    assert style.LOOKS["optimal"] == "thin, dots" and optimal["lw"] < 1 and optimal["marker"] == "o"
