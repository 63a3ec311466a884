"""Results as data: named states and controls, save and load of a result, the short reprs and
one N in the summaries."""
import numpy as np
import pytest

import fluid_ocp
from fluid_ocp.problems import load_problem
from fluid_ocp.problems.build import build
from fluid_ocp.problems.solve import Outcome, solve
from fluid_ocp.problems.store import MARKER, OutputError, SavedFileError

SMALL = {"solver.intervals": 12, "solver.starts": 1}


@pytest.fixture(scope="module")
def fresh():
    return solve(load_problem("transfer-circle").with_overrides(SMALL))


@pytest.fixture(scope="module")
def loaded(fresh, tmp_path_factory):
    folder = tmp_path_factory.mktemp("result") / "r"
    fresh.save(folder)
    return folder, fluid_ocp.load(folder)


@pytest.mark.parametrize("name, states, controls", [
    ("transfer-circle", ("x", "y", "alpha", "s"), ("sdot", "Omega")),
    ("hold-slider", ("x", "y", "alpha", "s"), ("sdot", "Omega")),
    ("transfer-rotor", ("x", "y", "alpha"), ("Omega",)),        # a fixed mass has no s, no s'
])
def test_every_named_problem_names_the_models_states_and_controls(name, states, controls):
    problem = build(load_problem(name)).problem
    assert (problem.state_names, problem.control_names) == (states, controls)


def test_a_fresh_solution_is_read_by_state_and_control_name(fresh):
    sol = fresh.solution
    assert fresh.record["success"]
    # multiple shooting: the dense state at a node is the node's state (the last is the end of
    # the last interval, within the continuity defect of the node)
    np.testing.assert_array_equal(sol.state("x")[:-1], sol.x[:-1, 0])
    assert abs(sol.state("y")[-1] - 0.2) < 1e-6               # the target's y
    np.testing.assert_array_equal(sol.control("Omega"), sol.u[:, 1])
    np.testing.assert_array_equal(sol.control("sdot"), sol.u[:, 0])


def test_a_saved_result_loads_back_to_1e_12(fresh, loaded):
    _, back = loaded
    a, b = fresh.solution, back.solution
    assert isinstance(back, Outcome)
    assert b.objective == pytest.approx(a.objective, rel=1e-12, abs=0)
    assert b.tf == pytest.approx(a.tf, rel=1e-12, abs=0)
    for key in ("t", "x", "u"):
        assert getattr(b, key).shape == getattr(a, key).shape, key
        np.testing.assert_allclose(getattr(b, key), getattr(a, key), rtol=1e-12, atol=1e-12, err_msg=key)
    assert (b.status, b.success, b.return_status) == (a.status, a.success, a.return_status)
    assert back.record["status"] == fresh.record["status"] == "solved"
    assert back.record["objective"] == fresh.record["objective"]


def test_a_loaded_solution_has_the_same_states_and_controls_by_name(fresh, loaded):
    _, back = loaded
    a, b = fresh.solution, back.solution
    assert (b.state_names, b.control_names) == (a.state_names, a.control_names)
    for i, name in enumerate(a.state_names):
        np.testing.assert_allclose(b.state(name), a.x[:, i], rtol=0, atol=1e-12, err_msg=name)
    for name in a.control_names:
        np.testing.assert_allclose(b.control(name), a.control(name), rtol=0, atol=1e-12, err_msg=name)
    # between the nodes: the saved samples, 8 per interval (linear between them)
    at = fresh.trajectory["t"]
    np.testing.assert_allclose(b.state("alpha", at=at), fresh.trajectory["alpha"], rtol=0, atol=1e-12)
    mid = 0.5 * (at[3] + at[4])
    assert b.state("x", at=mid) == pytest.approx(0.5 * (fresh.trajectory["x"][3] + fresh.trajectory["x"][4]),
                                                  abs=1e-12)


def test_a_loaded_outcome_has_the_tables_costates_and_summary_of_the_saved_one(fresh, loaded):
    _, back = loaded
    for name in ("trajectory", "controls", "costates"):
        a, b = getattr(fresh, name), getattr(back, name)
        assert a.columns == b.columns
        np.testing.assert_allclose(b.rows, a.rows, rtol=0, atol=1e-12, equal_nan=True, err_msg=name)
    np.testing.assert_allclose(back.solution.hamiltonian, fresh.solution.hamiltonian, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.solution.costate_points, fresh.solution.costate_points, rtol=0, atol=1e-12)
    assert repr(back) == repr(fresh)
    assert repr(back.solution) == repr(fresh.solution)
    assert back.built.spec.data == fresh.built.spec.data


def test_save_writes_the_data_files_of_ocp_solve_and_refuses_a_foreign_folder(fresh, loaded, tmp_path):
    folder, _ = loaded
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        [MARKER, "solution.json", "trajectory.csv", "controls.csv", "costates.csv"])
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me\n")
    with pytest.raises(OutputError, match="refusing to replace"):
        fresh.save(foreign)
    assert sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]


def test_ocp_solve_writes_its_folder_through_outcome_save(tmp_path, monkeypatch):
    from fluid_ocp.cli.main import main

    calls = []
    save = Outcome.save

    def spy(self, folder, draw=None):
        calls.append((folder, draw))
        return save(self, folder, draw=draw)

    monkeypatch.setattr(Outcome, "save", spy)
    out = tmp_path / "cli"
    assert main(["solve", "transfer-circle", "--intervals", "12", "--starts", "1", "--no-plots",
                 "--quiet", "--out", str(out)]) == 0
    assert calls == [(out, None)]
    again = fluid_ocp.load(out)
    assert again.record["success"] and again.solution.state("x")[0] == 0.0


def test_a_failed_solve_saves_and_loads_with_its_status(tmp_path):
    failed = solve(load_problem("transfer-circle").with_overrides(SMALL), max_iter=3)
    assert failed.record["status"] == "iteration_limit" and not failed.record["success"]
    failed.save(tmp_path / "failed")
    back = fluid_ocp.load(tmp_path / "failed")
    assert back.record["status"] == "iteration_limit" and back.solution.status == "iteration_limit"
    assert np.isnan(back.solution.objective) and not back.solution.success
    np.testing.assert_allclose(back.solution.u, failed.solution.u, rtol=0, atol=1e-12)


def test_the_plot_functions_take_an_outcome_and_return_figures_writing_nothing(loaded, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    from fluid_ocp.cli.plots import result_figures

    folder, back = loaded
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in folder.iterdir())
    figures = result_figures(back.record, back.trajectory, back.controls, back.costates)
    assert sorted(figures) == ["path", "time"] and all(isinstance(f, Figure) for f in figures.values())
    path_axes = figures["path"].axes[0]
    x, y = path_axes.lines[0].get_data()                  # the body's path: the saved samples
    np.testing.assert_array_equal(x, back.trajectory["x"])
    assert len(figures["time"].axes) == 6 + 2             # 3 x 2 panels, 2 switching-function twins
    assert list(tmp_path.iterdir()) == [] and sorted(p.name for p in folder.iterdir()) == before


@pytest.mark.parametrize("what", ["missing", "empty", "sweep"])
def test_loading_what_is_not_a_result_folder_names_it_in_one_line(tmp_path, what):
    folder = tmp_path / what
    if what != "missing":
        folder.mkdir()
    if what == "sweep":
        (folder / "sweep.csv").write_text("gamma,status,success,objective\n")
    with pytest.raises(SavedFileError) as info:
        fluid_ocp.load(folder)
    message = str(info.value)
    assert message.startswith(str(folder)) and "\n" not in message
    if what == "sweep":
        assert "load_sweep" in message


# -- one N, reprs --------------------------------------------------------------------------
def test_the_summaries_state_the_solutions_own_grid_and_what_it_was_refined_from():
    out = solve(load_problem("transfer-circle").with_overrides(SMALL), refine=True)
    n = out.solution.intervals
    assert n > 12 and n == out.record["options"]["mesh_intervals"] == len(out.controls)
    assert f"multiple-shooting, N = {n} (refined from 12)" in out.summary()
    assert f"multiple-shooting, N = {n}\n" in out.solution.summary() + "\n"
    assert "N = 12" not in out.summary().replace("refined from 12", "")


def test_an_unrefined_summary_gives_one_n(fresh):
    assert "multiple-shooting, N = 12\n" in fresh.summary() and "refined" not in fresh.summary()


@pytest.mark.parametrize("which", ["outcome", "solution"])
def test_the_notebook_table_holds_the_summary_fields(fresh, which):
    obj = fresh if which == "outcome" else fresh.solution
    html = obj._repr_html_()
    assert html.startswith("<table>") and html.endswith("</table>")
    assert html.count("<tr>") == len([v for v in obj.summary_fields().values() if v is not None])
    assert f"<td style=\"text-align:left\">{fresh.record['objective']:.8g}</td>" in html
    assert "N = 12" in html and "status" in html
    assert len(html) < 2000


def test_the_notebook_table_escapes_its_text():
    from fluid_ocp.ocp.solution import format_html

    assert "<b>a &lt;b&gt;</b>" in format_html("a <b>", {"k": "x & y"})
    assert "<td style=\"text-align:left\">x &amp; y</td>" in format_html("t", {"k": "x & y", "none": None})
    assert "none" not in format_html("t", {"k": 1, "none": None})


def test_a_problem_specs_repr_is_a_few_lines_naming_what_matters():
    text = repr(load_problem("transfer-circle"))
    lines = text.splitlines()
    assert lines[0].startswith("ProblemSpec 'transfer-circle' (transfer) from ")
    assert lines[1:] == ["  body: parameter set fig3; shell radius = 0.5",
                         "  curve: circle, radius = 0.3",
                         "  Γ: 1",
                         "  target: (0.4, 0.2)",
                         "  bounds: sdot_max = 3, Omega_max = 3",
                         "  solver: multiple-shooting, N = 50, 6 starts, tf in [0, 40], ipopt"]


def test_a_hold_specs_repr_gives_the_point_horizon_box_and_overrides():
    spec = load_problem("hold-slider").with_overrides({"parameters.Gamma": 0.5, "solver.intervals": 20})
    text = repr(spec)
    assert "  Γ: 0.5" in text
    assert "  hold: point (0.1, 0), horizon 6, box ± 0.0001, weight 0.1" in text
    assert "  solver: collocation (degree 3), N = 20, 1 start," in text
    assert "  curve: slider, angle = 0, offset = [0, 0], s_max = 1.2" in text


@pytest.mark.parametrize("name", fluid_ocp.names())
def test_every_named_problems_repr_is_short(name):
    text = repr(load_problem(name))
    assert len(text.splitlines()) == 7 and len(text) < 500
    assert f"'{name}'" in text and "{" not in text
