"""Results as data: named states and controls, the short reprs and one N in the summaries."""
import numpy as np
import pytest

from fluid_ocp.problems import load_problem, names
from fluid_ocp.problems.build import build
from fluid_ocp.problems.solve import solve

SMALL = {"solver.intervals": 12, "solver.starts": 1}


@pytest.fixture(scope="module")
def fresh():
    return solve(load_problem("transfer-circle").with_overrides(SMALL))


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


@pytest.mark.parametrize("name", names())
def test_every_named_problems_repr_is_short(name):
    text = repr(load_problem(name))
    assert len(text.splitlines()) == 7 and len(text) < 500
    assert f"'{name}'" in text and "{" not in text
