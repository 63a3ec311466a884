"""Every script and notebook in examples/ runs, and what it prints is right: each test checks a
closed form or a relation the example's numbers must satisfy, not only that it ran."""
import importlib.util
import math
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TESTED = {"literature.py", "dubins.py", "cartpole.py", "fluid.ipynb"}


def example(name: str):
    """examples/NAME.py imported as a module (its main() is the script)."""
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_has_a_test_here():
    shipped = {p.name for p in EXAMPLES.iterdir() if p.suffix in (".py", ".ipynb")}
    assert shipped == TESTED


def test_literature_problems_reach_their_published_optima(monkeypatch, tmp_path, capsys):
    monkeypatch.chdir(tmp_path)
    rows = example("literature").main()
    assert len(rows) == 18 and all(r["status"] == "solved" for r in rows)
    by = {(r["problem"], r["way"]): r["error"] for r in rows}
    # polynomial collocation at N = 50 is within 1e-5 of every published optimum
    assert max(e for (_, way), e in by.items() if way == "collocation") < 1e-5
    # piecewise-constant shooting is within its h^2 discretization error, 5e-3 at N = 50
    assert max(e for (_, way), e in by.items() if way == "shooting") < 5e-3
    # where the optimal control is smooth, polynomial controls are far closer
    for problem in ("bryson-denham", "planar-min-energy", "free-time-energy", "brachistochrone", "steering"):
        assert by[(problem, "collocation")] < by[(problem, "shooting")] / 100
    assert "bryson-denham" in capsys.readouterr().out


def test_dubins_one_start_stops_at_a_local_optimum_and_the_search_finds_the_half_circle(
        monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    result = example("dubins").main()
    single, found = result["single"], result["search"]
    assert all(result["success"].values())
    assert abs(single["left turn"] - math.pi) < 1e-5         # the half circle of radius 1, T* = pi
    assert single["right turn"] > single["left turn"] + 1.0    # another local optimum
    assert single["default guess"] > single["left turn"] + 0.1  # and the default start a third
    assert abs(found - math.pi) < 1e-5 and found <= min(single.values()) + 1e-6
    ms = result["multistart"]
    assert len(ms["optima"]) >= 3 and ms["reached_best"] >= 1
    assert ms["confirmed"] == (ms["missed"] <= 0.05)


def test_cartpole_polynomial_controls_converge_faster_than_constant_ones(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    result = example("cartpole").main()
    ref = result["reference"]
    assert ref.success and ref.verification["max_defect"] < 1e-6
    error = {key: abs(sol.objective - ref.objective) for key, sol in result["solutions"].items()}
    assert all(sol.success for sol in result["solutions"].values())
    for n in (20, 40):
        assert error[(n, "polynomial")] < error[(n, "constant")] / 50
    # constant controls converge as h^2: halving h divides the error by about 4
    assert 3.0 < error[(20, "constant")] / error[(40, "constant")] < 5.0
    assert error[(40, "polynomial")] < 1e-4
    inside = result["inside"]                          # the control moves inside an interval
    assert abs(inside[-1] - inside[0]) > 1e-3


@pytest.mark.slow
def test_fluid_notebook_solves_sweeps_compares_and_plots_inline(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    notebook = nbformat.read(EXAMPLES / "fluid.ipynb", as_version=4)
    # its own cells assert the relations (never worse than its own solve or the best analytic
    # member); a failing assert fails the execution
    nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 4                              # path, time, sweep, compare
    assert "Gamma = 0.50" in text and "analytic_best" in text and "full-model deviation" in text
    assert not any(tmp_path.iterdir())                   # nothing written where it ran
