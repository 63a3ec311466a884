"""Figures a journal would take: captions outside the figure, 300 dpi PNG beside the PDF,
pi-multiples on angle axes, the sweep's axis named after the optimum."""
import math
import struct
import zlib

import pytest

from fluid_ocp.cli import analysis_plots, plots, style
from fluid_ocp.problems.figures import figure

CHEAP = ("fig2", "fig3", "fig5", "fig7")


def png_dpi(path) -> tuple[float, float]:
    """Pixels per inch from the PNG's pHYs chunk."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos = 8
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        assert zlib.crc32(kind + body) == struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])[0]
        if kind == b"pHYs":
            x, y, unit = struct.unpack(">IIB", body)
            assert unit == 1                      # per metre
            return x * 0.0254, y * 0.0254
        pos += 12 + length
    raise AssertionError("no pHYs chunk")


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    """name -> (figure data, the Figure, folder it was saved to) for the cheap figures."""
    folder = tmp_path_factory.mktemp("figs")
    out = {}
    for name in CHEAP:
        d = figure(name)
        fig = analysis_plots.plot_figure(name, d)
        style.save(fig, folder, name)
        out[name] = (d, fig, folder)
    return out


@pytest.mark.parametrize("name", CHEAP)
def test_caption_is_in_the_data_not_in_the_figure(drawn, name):
    d, fig, _ = drawn[name]
    assert d["caption"].startswith(f"Fig. {name[3:]}:")
    texts = [ax.get_title(loc) for ax in fig.axes for loc in ("left", "center", "right")]
    texts += [t.get_text() for t in fig.texts] + [fig._suptitle.get_text() if fig._suptitle else ""]
    assert not any("Fig." in t for t in texts)
    assert d["caption"] not in texts


@pytest.mark.parametrize("name", CHEAP)
def test_png_is_300_dpi_beside_a_pdf(drawn, name):
    _, _, folder = drawn[name]
    assert png_dpi(folder / f"{name}.png") == pytest.approx((300, 300), abs=0.5)
    assert (folder / f"{name}.pdf").read_bytes()[:5] == b"%PDF-"


@pytest.mark.parametrize("name", ["fig3", "fig5"])
def test_angles_scales_apart_each_panel_labelled(drawn, name):
    """psi, phi and Omega never share an axis; every panel has a y label."""
    _, fig, _ = drawn[name]
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert all(labels) and len(labels) == len(set(labels)) * (2 if name == "fig5" else 1)


def test_phi0_in_pi_multiples_in_fig5_titles(drawn):
    _, fig, _ = drawn["fig5"]
    titles = [ax.get_title("left") for ax in fig.axes if ax.get_title("left")]
    assert titles == ["a) φ₀ = 0", "b) φ₀ = π"]


@pytest.mark.parametrize("value, text", [(math.pi, "π"), (-math.pi / 4, "−π/4"), (1.5 * math.pi, "3π/2"),
                                         (0.0, "0"), (0.1, "0.1"), (-2 * math.pi, "−2π")])
def test_pi_text(value, text):
    assert style.pi_text(value) == text


@pytest.mark.parametrize("rows, symbol", [
    ([{"objective": 5.3, "final_time": 5.3, "success": True}], "T*"),
    ([{"objective": 0.06, "final_time": 10.0, "success": True}], "J*"),
])
def test_sweep_axis_names_the_optimum(rows, symbol):
    assert plots.optimum_symbol(rows) == symbol


def test_ocp_figures_writes_captions_to_figures_json(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "figs"
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "figures", "--only", "fig2,fig4", "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    figures = json.loads((out / "figures.json").read_text())["figures"]
    assert set(figures) == {"fig2", "fig4"}
    assert figures["fig4"]["caption"].startswith("Fig. 4: phase curves")
    assert png_dpi(out / "fig4.png") == pytest.approx((300, 300), abs=0.5)
