"""Screen-then-polish multistart (ocp.search.multistart.search) on a problem with two known basins."""
import casadi as ca
import numpy as np
import pytest

from fluid_ocp.ocp import OCP
from fluid_ocp.ocp.guess import linear_guess
from fluid_ocp.ocp.search.multistart import cluster, search

# x' = u, |u| <= 2, x(0) = 0, tf = 1; minimize phi(x(1)) = (x^2 - 1)^2 + 0.3 x.
# Two local minima: x(1) near -1 (phi ~ -0.30, the lower) and near +1 (phi ~ +0.30).
_ROOTS = np.sort(np.roots([4.0, 0.0, -4.0, 0.3]).real)           # phi'(x) = 4x(x^2 - 1) + 0.3
LOW, HIGH = ((r**2 - 1) ** 2 + 0.3 * r for r in (_ROOTS[0], _ROOTS[2]))


def two_basins() -> OCP:
    x, u, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    f = ca.Function("f", [x, u, p], [u])
    x0, xf, tf = ca.SX.sym("x0"), ca.SX.sym("xf"), ca.SX.sym("tf")
    phi = ca.Function("phi", [x0, xf, tf, p], [(xf**2 - 1) ** 2 + 0.3 * xf])
    return OCP(f, 1.0, u_lb=-2.0, u_ub=2.0, x0_lb=[0.0], x0_ub=[0.0], mayer=phi, name="two-basins")


class Starts:
    """Start i: constant control LEVELS[i] (only one of them in the lower basin, x(1) < 0)."""

    def __init__(self, levels):
        self.levels = levels

    def __call__(self, problem, i):
        return linear_guess(problem, u=[self.levels[i % len(self.levels)]])


def _run(levels, jobs=1, starts=None):
    return search(two_basins, Starts(levels), mesh=8, min_starts=starts or len(levels), jobs=jobs,
                  verify=False)


def test_search_finds_the_lower_basin_from_a_single_start():
    sol = _run([1.5, 0.9, 1.2, -1.0])
    assert sol.success and sol.objective == pytest.approx(LOW, abs=1e-8)
    ms = sol.multistart
    assert [round(o["objective"], 3) for o in ms["optima"]] == [round(LOW, 3), round(HIGH, 3)]
    assert ms["reached_best"] == 1 and ms["best"] == 3


def test_a_best_reached_by_one_start_is_unconfirmed():
    assert _run([1.5, 0.9, 1.2, -1.0]).multistart["confirmed"] is False


def test_a_best_reached_by_two_starts_is_confirmed():
    ms = _run([1.5, -0.5, 1.2, -1.0]).multistart
    assert ms["reached_best"] == 2 and ms["confirmed"] is True


def test_same_result_for_any_number_of_jobs():
    one, two = _run([1.5, -0.5, 1.2, -1.0], jobs=1), _run([1.5, -0.5, 1.2, -1.0], jobs=2)
    assert one.multistart["objectives"] == two.multistart["objectives"]
    assert one.objective == two.objective


def test_budget_runs_at_least_the_minimum_and_more_while_it_lasts():
    sol = search(two_basins, Starts([1.5, -1.0]), mesh=8, min_starts=2, max_starts=6, budget=60.0,
                 verify=False)
    assert sol.multistart["starts"] == 6
    sol = search(two_basins, Starts([1.5, -1.0]), mesh=8, min_starts=2, max_starts=6, budget=1e-9,
                 verify=False)
    assert sol.multistart["starts"] == 2


def test_cluster_groups_objectives_within_the_relative_tolerance():
    values = np.array([2.0, 1.0, 1.00005, np.nan, 1.5, 2.0001])
    assert cluster(values, 1e-4) == [[1, 2], [4], [0, 5]]


def _growth() -> OCP:
    """x' = x + u, |u| <= 1, x(0) = 2, tf = 1, minimize x(1): u = -1, x(t) = 1 + e^t."""
    x, u, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    x0, xf, tf = ca.SX.sym("x0"), ca.SX.sym("xf"), ca.SX.sym("tf")
    return OCP(ca.Function("f", [x, u, p], [x + u]), 1.0, u_lb=-1.0, u_ub=1.0, x0_lb=[2.0], x0_ub=[2.0],
               mayer=ca.Function("m", [x0, xf, tf, p], [xf]), name="growth")


def _rk4_end(steps: int) -> float:
    """x(1) of `steps` classical RK4 steps of x' = x - 1 from 2 (closed form of the scheme)."""
    h = 1.0 / steps
    return 1.0 + (1 + h + h**2 / 2 + h**3 / 6 + h**4 / 24) ** steps


@pytest.mark.parametrize("jobs", [1, 2])
def test_the_screen_uses_its_own_options_and_the_result_the_problems(jobs):
    sol = search(_growth, Starts([-0.5]), mesh=8, min_starts=1, jobs=jobs, substeps=4,
                 screen_options={"substeps": 1}, polish=1, max_passes=1, verify=False)
    screened = sol.multistart["objectives"][0]
    # 1 RK4 step per interval (to IPOPT's accuracy: the control ends ~1e-9 inside its bound)
    assert screened == pytest.approx(_rk4_end(8), abs=1e-7)
    assert abs(_rk4_end(8) - _rk4_end(32)) > 40 * 1e-7                # 5e-6: visible
    assert abs(sol.objective - (1 + np.e)) < abs(screened - (1 + np.e)) / 100


def _two_basins_drifting() -> OCP:
    """two_basins with x' = u + 0.1 x^2: RK4 is no longer exact, so every refinement pass splits."""
    x, u, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    x0, xf, tf = ca.SX.sym("x0"), ca.SX.sym("xf"), ca.SX.sym("tf")
    phi = ca.Function("phi", [x0, xf, tf, p], [(xf**2 - 1) ** 2 + 0.3 * xf])
    return OCP(ca.Function("f", [x, u, p], [u + 0.1 * x**2]), 1.0, u_lb=-2.0, u_ub=2.0,
               x0_lb=[0.0], x0_ub=[0.0], mayer=phi, name="two-basins-drifting")


@pytest.mark.parametrize("finish, intervals", [(1, [8, 32]), (None, [32, 32])])
def test_a_staged_polish_finishes_only_the_lowest_candidates(finish, intervals):
    sol = search(_two_basins_drifting, Starts([1.5, -1.0]), mesh=8, min_starts=2, polish=2, finish=finish,
                 first_passes=1, max_passes=3, tol=1e-14, verify=False)
    ms = sol.multistart
    assert sorted(p["intervals"] for p in ms["polished"]) == intervals     # 8 -> 16 -> 32
    assert len(sol.history) == (1 + 2 if finish else 3)
    assert sol.objective < 0                                             # the lower basin


def _ripples() -> OCP:
    """x' = u, |u| <= 2, x(0) = 0, tf = 1; minimize cos(6 x(1)) + 0.5 (x(1) - 2)^2: local minima
    about 1.05 apart in x(1); the lowest one near x(1) = 1.6."""
    x, u, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    x0, xf, tf = ca.SX.sym("x0"), ca.SX.sym("xf"), ca.SX.sym("tf")
    phi = ca.Function("phi", [x0, xf, tf, p], [ca.cos(6 * xf) + 0.5 * (xf - 2) ** 2])
    return OCP(ca.Function("f", [x, u, p], [u]), 1.0, u_lb=-2.0, u_ub=2.0, x0_lb=[0.0], x0_ub=[0.0],
               mayer=phi, name="ripples")


def _ripple_minimum(lo, hi):
    from scipy.optimize import minimize_scalar
    return minimize_scalar(lambda x: np.cos(6 * x) + 0.5 * (x - 2) ** 2, bounds=(lo, hi), method="bounded").fun


@pytest.mark.parametrize("jobs", [1, 2])
def test_hops_reach_a_basin_no_start_reached(jobs):
    # both starts end in the basin near x(1) = 0.5; perturbations of its optimum reach lower ones
    kw = dict(mesh=8, min_starts=2, jobs=jobs, verify=False)
    without = search(_ripples, Starts([0.5, 0.4]), **kw)
    assert without.objective == pytest.approx(_ripple_minimum(0.2, 0.9), abs=1e-7)
    sol = search(_ripples, Starts([0.5, 0.4]), hops=20, hop_heads=1, seed=3, **kw)
    ms = sol.multistart
    assert sol.objective == pytest.approx(_ripple_minimum(1.2, 1.9), abs=1e-7)   # the lowest
    assert ms["best"] == ms["starts"]                       # hop 0: index starts + 0
    assert ms["hops"][0]["tries"] == 20 and ms["hops"][0]["accepted"] >= 1


def test_same_result_with_the_spawn_start_method(monkeypatch):
    """Where fork is missing the pool spawns: the problem, the starts and the tasks pickle, and
    the search gives what it gives in one process."""
    from fluid_ocp.ocp.search import pool

    monkeypatch.setattr(pool, "START_METHOD", "spawn")
    one, spawned = _run([1.5, -0.5, 1.2, -1.0], jobs=1), _run([1.5, -0.5, 1.2, -1.0], jobs=2)
    assert one.multistart["objectives"] == spawned.multistart["objectives"]
    assert one.objective == spawned.objective
