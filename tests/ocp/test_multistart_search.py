"""The global search (ocp.search.strategy.search) on problems with known basins."""
import casadi as ca
import numpy as np
import pytest

from fluid_ocp.ocp import OCP, Discretization, SolverOptions
from fluid_ocp.ocp import Transcription
from fluid_ocp.ocp.guess import linear_guess
from fluid_ocp.ocp.search import strategy
from fluid_ocp.ocp.search.cluster import cluster
from fluid_ocp.ocp.search.strategy import Search, search

# x' = u, |u| <= 2, x(0) = 0, tf = 1; minimize phi(x(1)) = (x^2 - 1)^2 + 0.3 x.
# Two local minima: x(1) near -1 (phi ~ -0.30, the lower) and near +1 (phi ~ +0.30).
_ROOTS = np.sort(np.roots([4.0, 0.0, -4.0, 0.3]).real)           # phi'(x) = 4x(x^2 - 1) + 0.3
LOW, HIGH = ((r**2 - 1) ** 2 + 0.3 * r for r in (_ROOTS[0], _ROOTS[2]))
UNVERIFIED = SolverOptions(verify=False)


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


def _run(levels, jobs=1, starts=None, **config):
    n = starts or len(levels)
    return search(two_basins, Starts(levels), mesh=8, jobs=jobs, solver=UNVERIFIED,
                  config=Search(**{"min_starts": n, "max_starts": n, **config}))


def test_search_finds_the_lower_basin_from_a_single_start():
    sol = _run([1.5, 0.9, 1.2, -1.0])
    assert sol.success and sol.objective == pytest.approx(LOW, abs=1e-8)
    ms = sol.multistart
    assert [round(o["objective"], 3) for o in ms["optima"]] == [round(LOW, 3), round(HIGH, 3)]
    assert ms["reached_best"] == 1 and ms["best"] == 3


def test_a_best_reached_by_one_start_is_unconfirmed():
    ms = _run([1.5, 0.9, 1.2, -1.0]).multistart
    assert ms["missed"] == 1.0 and ms["confirmed"] is False


def test_a_best_reached_by_two_starts_is_no_evidence_yet():
    ms = _run([1.5, -0.5, 1.2, -1.0]).multistart
    assert ms["reached_best"] == 2 and ms["tail_starts"] == 2 and ms["missed"] == 1.0
    assert ms["confirmed"] is False


def test_the_chance_of_a_missed_basin_is_w_over_n_minus_one_in_the_tail():
    # 12 starts, 6 of them in the lower basin (the tail of 2 % holds those 6, one optimum)
    ms = _run([1.5, -0.5] * 6).multistart
    assert (ms["tail_starts"], ms["tail_optima"]) == (6, 1)
    assert ms["missed"] == pytest.approx(1 / 5) and ms["confirmed"] is False
    ms = _run([-0.5] * 22).multistart
    assert ms["missed"] == pytest.approx(1 / 21) and ms["confirmed"] is True


def test_the_screen_stops_by_its_rule_the_same_for_any_jobs():
    # every start in the same basin: 1 / (n - 1) <= 0.05 first at n = 24 (decisions at 16, 24)
    for jobs in (1, 2):
        sol = search(two_basins, Starts([-0.5]), mesh=8, jobs=jobs, solver=UNVERIFIED,
                     config=Search(min_starts=16, max_starts=100, batch=8))
        assert sol.multistart["starts"] == 24 and sol.multistart["stopped_at"]["missed"] <= 0.05


def test_the_work_cap_stops_the_screen():
    sol = search(two_basins, Starts([1.5, -1.0]), mesh=8, solver=UNVERIFIED,
                 config=Search(min_starts=2, max_starts=100, batch=2, max_work=1))
    assert sol.multistart["starts"] == 2 and sol.multistart["stopped_at"]["work"] > 1


def test_same_result_for_any_number_of_jobs():
    one, two = _run([1.5, -0.5, 1.2, -1.0], jobs=1), _run([1.5, -0.5, 1.2, -1.0], jobs=2)
    assert one.multistart["objectives"] == two.multistart["objectives"]
    assert one.objective == two.objective


def test_a_clock_cap_cuts_the_screen_and_says_so():
    sol = search(two_basins, Starts([1.5, -1.0]), mesh=8, solver=UNVERIFIED,
                 config=Search(min_starts=2, max_starts=6, batch=2, max_seconds=60.0))
    assert sol.multistart["starts"] == 6 and sol.multistart["cut"] is False
    sol = search(two_basins, Starts([1.5, -1.0]), mesh=8, solver=UNVERIFIED,
                 config=Search(min_starts=2, max_starts=6, batch=2, max_seconds=1e-9))
    assert sol.multistart["starts"] == 2 and sol.multistart["cut"] is True


def test_the_answer_is_the_best_polished_run_never_solved_again(monkeypatch):
    """A re-solve of the winner in the parent can jump to a worse basin (issue 23, defect 1):
    here any solve after the polish jumps to the upper basin, and the answer must not move."""
    polish = strategy._polish
    after = {"polished": False}

    def polish_then_jump(*args, **kwargs):
        out = polish(*args, **kwargs)
        after["polished"] = True
        return out
    solve = Transcription.solve

    def jumping(self, guess=None, **kwargs):
        if after["polished"]:
            guess = linear_guess(self.problem, u=[1.5])        # lands in the upper basin
        return solve(self, guess, **kwargs)
    monkeypatch.setattr(strategy, "_polish", polish_then_jump)
    monkeypatch.setattr(Transcription, "solve", jumping)
    sol = _run([1.5, -1.0])
    best = min(p["objective"] for p in sol.multistart["polished"])
    assert sol.objective == best == pytest.approx(LOW, abs=1e-8)
    assert sol.state(0.5).shape == (1,)                        # the dense state is attached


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
    sol = search(_growth, Starts([-0.5]), mesh=8, jobs=jobs, discretization=Discretization(substeps=4),
                 screen=Discretization(substeps=1), solver=UNVERIFIED,
                 config=Search(min_starts=1, max_starts=1, pilot=1, polish=1, max_passes=1))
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
    sol = search(_two_basins_drifting, Starts([1.5, -1.0]), mesh=8, solver=UNVERIFIED,
                 config=Search(min_starts=2, max_starts=2, pilot=2, polish=2, finish=finish,
                               first_passes=1, max_passes=3, tol=1e-14, polish_within=1.0))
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
    kw = dict(mesh=8, jobs=jobs, solver=UNVERIFIED)
    one = dict(min_starts=2, max_starts=2, pilot=2)
    without = search(_ripples, Starts([0.5, 0.4]), config=Search(**one, hops=0), **kw)
    assert without.objective == pytest.approx(_ripple_minimum(0.2, 0.9), abs=1e-7)
    sol = search(_ripples, Starts([0.5, 0.4]),
                 config=Search(**one, hops=20, hop_heads=1, seed=3, patience=None), **kw)
    ms = sol.multistart
    assert sol.objective == pytest.approx(_ripple_minimum(1.2, 1.9), abs=1e-7)   # the lowest
    assert ms["best"] == ms["starts"]                       # hop 0: index starts + 0
    assert ms["hops"][0]["tries"] == 20 and ms["hops"][0]["accepted"] >= 1


def test_a_hop_chain_ends_after_its_patience_runs_out():
    # from the lowest ripple no perturbation finds anything lower: the chain stops after 3 tries
    kw = dict(mesh=8, solver=UNVERIFIED)
    sol = search(_ripples, Starts([1.6]), config=Search(min_starts=1, max_starts=1, pilot=1, hops=20,
                                                         hop_heads=1, seed=3, patience=3), **kw)
    assert sol.objective == pytest.approx(_ripple_minimum(1.2, 1.9), abs=1e-7)
    assert sol.multistart["hops"][0]["tries"] == 3 and sol.multistart["hops"][0]["accepted"] == 0


def test_same_result_with_the_spawn_start_method(monkeypatch):
    """Where fork is missing the pool spawns: the problem, the starts and the tasks pickle, and
    the search gives what it gives in one process."""
    from fluid_ocp.ocp.search import pool

    monkeypatch.setattr(pool, "START_METHOD", "spawn")
    one, spawned = _run([1.5, -0.5, 1.2, -1.0], jobs=1), _run([1.5, -0.5, 1.2, -1.0], jobs=2)
    assert one.multistart["objectives"] == spawned.multistart["objectives"]
    assert one.objective == spawned.objective
