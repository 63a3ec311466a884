"""Warm starts, status mapping, verification defects, refinement, multistart, build time."""

import json

import numpy as np
import pytest

from fluid_ocp import ocp
from ocp_cases import (METHODS, brachistochrone, double_integrator_dynamics, linear_quadratic,
                       min_time_double_integrator, stiff_tracking)
from shared import load_benchmark


def _brachistochrone_guess(problem):
    return ocp.simulate_guess(problem, lambda t: [0.8], tf=3.0)


@pytest.mark.parametrize("method", METHODS)
def test_warm_start_same_grid_converges_in_few_iterations(method):
    problem = brachistochrone()
    cold = ocp.solve(problem, method=method, intervals=30, guess=_brachistochrone_guess(problem))
    assert cold.success and cold.stats["iterations"] > 5
    warm = ocp.solve(problem, method=method, intervals=30, guess=ocp.from_solution(cold))
    assert warm.success
    assert warm.stats["iterations"] <= 5
    assert abs(warm.tf - cold.tf) < 1e-8
    # a slightly moved target, same grid: multipliers still make it quick
    moved = ocp.OCP(problem.dynamics, problem.tf, u_lb=problem.u_lb, u_ub=problem.u_ub,
                    x0_lb=problem.x0_lb, x0_ub=problem.x0_ub,
                    xf_lb=[np.pi + 0.01, 2, -np.inf], xf_ub=[np.pi + 0.01, 2, np.inf],
                    mayer=problem.mayer, tf_guess=3.0)
    nearby = ocp.solve(moved, method=method, intervals=30, guess=ocp.from_solution(cold))
    assert nearby.success and nearby.stats["iterations"] < cold.stats["iterations"]


@pytest.mark.parametrize("method", METHODS)
def test_infeasible_problem_reports_status(method):
    """Reaching rest at x = 10 in t = 1 with |u| <= 1 is impossible (max reach 1/4)."""
    problem = ocp.OCP(double_integrator_dynamics(), 1.0, u_lb=-1, u_ub=1, x0_lb=[0, 0],
                      x0_ub=[0, 0], xf_lb=[10, 0], xf_ub=[10, 0])
    sol = ocp.solve(problem, method=method, intervals=10)
    assert sol.status in ("infeasible", "failed")
    assert not sol.success
    assert sol.verification["terminal_violation"] > 1.0
    json.dumps(sol.to_dict(), allow_nan=False)


@pytest.mark.parametrize("method", METHODS)
def test_iteration_limit_status(method):
    problem = brachistochrone()
    sol = ocp.solve(problem, method=method, intervals=10, guess=_brachistochrone_guess(problem),
                    ipopt={"max_iter": 2})
    assert sol.status == "iteration_limit" and not sol.success
    assert sol.stats["iterations"] == 2


def test_status_mapping_table():
    assert ocp.map_status("Solve_Succeeded") == "solved"
    assert ocp.map_status("Solved_To_Acceptable_Level") == "acceptable"
    assert ocp.map_status("Infeasible_Problem_Detected") == "infeasible"
    assert ocp.map_status("Maximum_Iterations_Exceeded") == "iteration_limit"
    assert ocp.map_status("Maximum_CpuTime_Exceeded") == "time_limit"
    assert ocp.map_status("Maximum_WallTime_Exceeded") == "time_limit"
    assert ocp.map_status("Restoration_Failed") == "failed"


@pytest.mark.parametrize("method,coarse,fine", [
    ("multiple-shooting", dict(intervals=20, substeps=2), dict(intervals=40, substeps=8)),
    ("collocation", dict(intervals=10, degree=1), dict(intervals=40, degree=5)),
])
def test_resimulation_defect_small_when_converged_large_when_coarse(method, coarse, fine):
    """x' = -10 (x^3 - u), x(0) = 1.5: eigenvalue ~ -30 x^2. A coarse grid (RK4 steps with
    lambda*dt ~ 2, or implicit midpoint on 10 intervals) still solves as an NLP but is far
    from the true flow; the independent DOP853 re-simulation exposes it."""
    problem = stiff_tracking()
    bad = ocp.solve(problem, method=method, **coarse)
    good = ocp.solve(problem, method=method, **fine)
    assert bad.success and good.success
    assert bad.verification["max_defect"] > 1e-2
    assert good.verification["max_defect"] < 1e-5
    assert good.verification["max_defect_global"] < 1e-5
    assert good.verification["terminal_violation"] == 0.0


@pytest.mark.parametrize("method,options", [("multiple-shooting", dict(substeps=2)),
                                            ("collocation", dict(degree=2))])
def test_refinement_reaches_tolerance_with_nonuniform_mesh(method, options):
    problem = stiff_tracking()
    sol = ocp.solve(problem, method=method, intervals=20 if method == "multiple-shooting" else 10,
                    refine=True, tol=1e-5, max_passes=8, **options)
    assert sol.success
    history = sol.history
    assert len(history) >= 2
    assert history[0]["max_error"] > 1e-5 >= history[-1]["max_error"]
    assert np.max(sol.verification["interval_defects_rel"]) <= 1e-5
    assert [h["intervals"] for h in history] == sorted(h["intervals"] for h in history)
    assert np.ptp(sol.mesh.array) > 0  # refined where the dynamics are fast only


def test_multistart_reports_all_starts_and_is_deterministic():
    problem = min_time_double_integrator(1.0)
    runs = [ocp.solve(problem, intervals=10, starts=3, seed=7, methods=METHODS, verify=False)
            for _ in range(2)]
    report = runs[0].multistart
    assert report["starts"] == 6 and len(report["objectives"]) == 6
    assert report["methods"] == list(METHODS) * 3
    assert report["objectives"] == runs[1].multistart["objectives"]
    assert runs[0].objective == report["spread"]["min"]
    assert abs(report["spread"]["min"] - 2.0) < 1e-6 and report["spread"]["relative"] < 1e-6
    json.dumps(runs[0].to_dict(), allow_nan=False)


def test_multistart_guess_builders_are_used():
    problem = min_time_double_integrator(1.0)
    calls = []

    def builder(prob, rng):
        calls.append(rng.standard_normal())
        return ocp.linear_guess(prob, tf=2.5)

    sol = ocp.multistart(problem, starts=2, builders=[builder], mesh=10,
                         solver=ocp.SolverOptions(verify=False))
    assert len(calls) == 1 and sol.multistart["starts"] == 2


def test_time_limit_status():
    problem = brachistochrone()
    sol = ocp.solve(problem, intervals=20, guess=_brachistochrone_guess(problem), max_seconds=1e-6)
    assert sol.status == "time_limit" and not sol.success


def _corrected_in_log(text: str) -> int:
    """Iterations whose lg(rg) column (IPOPT's log, column 7) shows a Hessian regularization."""
    rows = [line.split() for line in text.splitlines()]
    return sum(1 for r in rows if len(r) >= 10 and r[0].rstrip("r").isdigit() and r[6] != "-")


@pytest.mark.parametrize("method", METHODS)
def test_inertia_corrections_counted_as_ipopt_logs_them(method, capfd):
    """A convex LQ problem needs none; a non-convex one needs some, as many as IPOPT prints."""
    lq = ocp.solve(linear_quadratic(), method=method, intervals=20)
    assert lq.success and lq.stats["inertia_corrections"] == 0
    capfd.readouterr()
    sol = ocp.solve(load_benchmark("build_time").benchmark_problem(), method=method, intervals=20, verbose=True,
                    ipopt={"print_level": 5})
    logged = _corrected_in_log(capfd.readouterr().out)
    assert sol.success
    assert 0 < sol.stats["inertia_corrections"] <= sol.stats["iterations"]
    assert sol.stats["inertia_corrections"] == logged
