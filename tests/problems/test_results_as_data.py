"""Results as data: named states and controls."""
import numpy as np
import pytest

from fluid_ocp.problems import load_problem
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


