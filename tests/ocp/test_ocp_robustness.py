"""The engine on problems it has never seen: default guess, MUMPS setup, status, retries."""
import importlib.util
import json
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from fluid_ocp import ocp
BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


def _literature():
    spec = importlib.util.spec_from_file_location("literature_problems", BENCH / "literature_problems.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


STEERING = _literature().steering()   # Betts' linear tangent steering, T* = 0.55457088
NO_RETRY = ocp.Retry(count=0)


@pytest.mark.parametrize("intervals", [200, 400])
def test_steering_solves_with_collocation_from_the_default_guess(intervals):
    """Legendre degree 3 at N = 200 and 400 used to stop after one iteration in
    Restoration_Failed (MUMPS: INFO(1) = -9, then 'singular' under every regularization)."""
    sol = ocp.solve(STEERING.problem, method="collocation", intervals=intervals, degree=3,
                    verify=False)
    assert sol.status == "solved" and len(sol.attempts) == 1   # no retry was needed
    assert abs(sol.tf - 0.5546) < 1e-4
    assert abs(sol.tf - STEERING.optimum) < 1e-5


def test_steering_solves_from_the_zero_control_guess_without_retries():
    """The root cause was MUMPS's value-based permutation at a KKT matrix with vanishing
    entries (sin u at u = 0), not the guess: the old zero-control, mid-bounds start solves."""
    pr = STEERING.problem
    guess = ocp.linear_guess(pr, tf=0.5 * sum(pr.tf_bounds), u=[0.0])
    sol = ocp.solve(pr, method="collocation", intervals=200, guess=guess, retry=NO_RETRY, verify=False)
    assert sol.status == "solved" and abs(sol.tf - STEERING.optimum) < 1e-5


def test_default_control_leaves_zero_where_the_control_acts_at_zero():
    """Control-affine dynamics keep u = 0; sin/cos of u get a non-zero interior value."""
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 0)
    affine = ocp.OCP(ca.Function("f", [x, u, p], [ca.vertcat(x[1], u)]), 1.0, u_lb=-1, u_ub=1)
    assert ocp.default_control(affine) == pytest.approx([0.0])
    steering = ocp.default_control(STEERING.problem)
    assert steering[0] != 0.0 and abs(steering[0]) < np.pi / 2


BRACHISTOCHRONE = _literature().brachistochrone()   # Bryson & Ho's cycloid, T* = pi


def test_default_control_takes_the_side_of_the_middle_that_heads_for_the_target():
    """u in [0, pi] enters through cos u: at 55 % of the range (u > pi/2) the body decelerates
    from rest and goes backwards, at 45 % it accelerates toward (pi, 2)."""
    pr = BRACHISTOCHRONE.problem
    assert ocp.default_control(pr) == pytest.approx([0.45 * np.pi])
    assert ocp.target_miss(pr, [0.45 * np.pi]) < ocp.target_miss(pr, [0.55 * np.pi])


def test_brachistochrone_by_shooting_reaches_the_cycloid_from_the_default_guess():
    """From u = 0.55 pi multiple shooting ended "solved" at T = 6.444 (v < 0) at N = 50, 200
    and 400. N = 200: piecewise-constant controls are 1.3e-4 off at N = 50 (h^2)."""
    sol = ocp.solve(BRACHISTOCHRONE.problem, method="multiple-shooting", intervals=200,
                    retry=NO_RETRY, verify=False)
    assert sol.status == "solved" and abs(sol.tf - np.pi) < 1e-4


def test_final_time_guess_is_fitted_to_the_dynamics_not_the_middle_of_the_bounds():
    """Steering: the straight line to (5, 45, 0) under a ~100 acceleration takes ~0.46, not 5.005."""
    assert STEERING.problem.tf_guess == pytest.approx(0.4612, abs=1e-3)


def _sqrt_problem():
    """x' = u, y' = sqrt(x), x: 1 -> 4 in T = 1, minimize int u^2: J* = 9 (u = 3)."""
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 0)
    f = ca.Function("f", [x, u, p], [ca.vertcat(u, ca.sqrt(x[0]))])
    return ocp.OCP(f, 1.0, x0_lb=[1, 0], x0_ub=[1, 0], xf_lb=[4, -np.inf], xf_ub=[4, np.inf],
                   lagrange=ca.Function("L", [x, u, p], [u**2]))


#: A user guess at x = -1, where sqrt(x) is NaN: IPOPT stops at its first evaluation.
NAN_GUESS = ocp.Guess(lambda t: np.tile([-1.0, 0.0], (np.size(t), 1)),
                      lambda t: np.zeros((np.size(t), 1)), 1.0)


def test_a_failing_solve_records_ipopt_status_and_message(tmp_path):
    sol = ocp.solve(_sqrt_problem(), intervals=10, guess=NAN_GUESS, retry=NO_RETRY)
    assert sol.status == "failed" and sol.return_status == "Invalid_Number_Detected"
    assert sol.message.startswith("Invalid_Number_Detected after 0 iterations: NaN or Inf")
    saved = json.loads(json.dumps(sol.to_dict()))
    assert saved["return_status"] == "Invalid_Number_Detected" and saved["message"] == sol.message


def test_an_iteration_limit_says_so_with_the_last_violation():
    sol = ocp.solve(STEERING.problem, method="collocation", intervals=20, ipopt={"max_iter": 2},
                    retry=NO_RETRY, verify=False)
    assert sol.status == "iteration_limit"
    assert sol.message.startswith("Maximum_Iterations_Exceeded after 2 iterations: iteration limit")
    assert "constraint violation" in sol.message


@pytest.mark.parametrize("method", ["multiple-shooting", "collocation"])
def test_retry_policy_recovers_a_failed_first_attempt(method):
    sol = ocp.solve(_sqrt_problem(), method=method, intervals=10, guess=NAN_GUESS)
    assert sol.success and abs(sol.objective - 9.0) < 1e-8
    first, last = sol.attempts[0], sol.attempts[-1]
    assert first["status"] == "failed" and first["return_status"] == "Invalid_Number_Detected"
    assert len(sol.attempts) >= 2 and last["status"] == "solved"
    assert [a["attempt"] for a in sol.attempts] == list(range(1, len(sol.attempts) + 1))


@pytest.mark.parametrize("method, other", [("multiple-shooting", "collocation"), ("collocation", "multiple-shooting")])
def test_a_retry_policy_tries_only_its_own_steps_in_its_order(method, other):
    policy = ocp.Retry(steps=("transcription", "default guess"), count=1)
    sol = ocp.solve(_sqrt_problem(), method=method, intervals=10, guess=NAN_GUESS, retry=policy)
    assert [a["change"] for a in sol.attempts] == ["as given", f"transcription {other}"]
    assert sol.attempts[1]["method"] == other and sol.attempts[0]["status"] == "failed"


def test_retry_budget_bounds_the_attempts():
    sol = ocp.solve(STEERING.problem, method="collocation", intervals=20, ipopt={"max_iter": 1},
                    retry=ocp.Retry(count=2), verify=False)
    assert not sol.success and len(sol.attempts) == 3
    assert sol.attempts[0]["change"] == "default guess" and sol.attempts[1]["change"] == "perturbed"


@pytest.mark.parametrize("method", ["multiple-shooting", "collocation"])
def test_scaled_solve_returns_the_same_optimum_and_costates_in_user_units(method):
    plain = ocp.solve(STEERING.problem, method=method, intervals=40, retry=NO_RETRY, verify=False)
    scaled = ocp.solve(STEERING.problem, method=method, intervals=40, retry=NO_RETRY, verify=False,
                       scaling=True)
    assert plain.success and scaled.success
    assert abs(scaled.tf - plain.tf) < 1e-9
    assert np.allclose(scaled.x, plain.x, atol=1e-6)
    assert np.allclose(scaled.costate, plain.costate, rtol=1e-5, atol=1e-8)
