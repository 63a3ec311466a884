"""A Gamma sweep of transfer-circle built to start on a worse branch ends on the better one.

The per-point multistart is made deliberately poor at every point but the last: it starts
from the first gait (mass circling at +sdot_max, rotor at +Omega_max), which lands on a local
optimum 30-60 % above the others at N = 16. Plain continuation up from the first point stays
on that branch; tracking (ocp.search.continuation) must carry the last point's branch down to every
point.
"""
import numpy as np
import pytest

from fluid_ocp import problems
from fluid_ocp.ocp.search.continuation import Try, track_branches
from fluid_ocp.ocp.guess import from_solution
from fluid_ocp.problems.build import build, gait_builders
from fluid_ocp.problems.solve import solve

GAMMAS = [0.0, 0.1, 0.2, 0.3]
N = 16


def spec_at(i):
    # 16 RK4 steps per interval: the coarse points pass the full-model check (honest status)
    return problems.load_problem("transfer-circle").with_overrides({"parameters.Gamma": GAMMAS[i],
                                                                    "solver.substeps": 16})


def poor_guess(spec):
    built = build(spec)
    return gait_builders(built)[0](built.problem, np.random.default_rng(0))


def solve_from(i, guess):
    out = solve(spec_at(i), intervals=N, starts=1, guess=guess)
    return out.record, from_solution(out.solution, multipliers=False)


def run(tasks):
    tries = []
    for t in tasks:
        if t.seed is None:     # the "multistart": poor everywhere but at the last point
            guess = poor_guess(spec_at(t.point)) if t.point < len(GAMMAS) - 1 else None
        else:
            guess = t.seed
        record, warm = solve_from(t.point, guess)
        tries.append(Try(t, record["success"], record["objective"], warm))
    return tries


def sources(j):
    return [(i, d) for i, d in ((j - 1, "up"), (j + 1, "down")) if 0 <= i < len(GAMMAS)]


def chain(points, first_guess):
    """Plain continuation along ``points``: each warm-started from the previous one."""
    values, guess = [], first_guess
    for i in points:
        record, guess = solve_from(i, guess)
        assert record["success"], (GAMMAS[i], record["status"])
        values.append(record["objective"])
    return values


@pytest.fixture(scope="module")
def tracked():
    return track_branches(range(len(GAMMAS)), sources, run)


def test_plain_continuation_from_the_poor_end_stays_on_the_worse_branch(tracked):
    worse = chain(range(len(GAMMAS)), poor_guess(spec_at(0)))
    best = [tracked.best[i].objective for i in range(len(GAMMAS))]
    assert all(w > b * 1.01 for w, b in zip(worse, best)), (worse, best)


def test_tracking_ends_on_the_better_branch_at_every_point(tracked):
    better = chain(range(len(GAMMAS) - 1, -1, -1), None)[::-1]   # continuation down from the last
    best = [tracked.best[i].objective for i in range(len(GAMMAS))]
    assert all(tracked.best[i].success for i in range(len(GAMMAS)))
    assert all(b <= v * (1 + 1e-6) for b, v in zip(best, better)), (best, better)
    # and every point but the last was won by continuation, not by its (poor) multistart
    assert all(tracked.best[i].task.source != "multistart" for i in range(len(GAMMAS) - 1))


@pytest.mark.parametrize("asked, runs", [(None, True), (True, True), (False, False)])
def test_a_sweeps_warm_solves_compile_unless_told_not_to(monkeypatch, tmp_path, asked, runs):
    """Continuation solves are many, like a search's: compiled kernels by default (as
    problems.solve.search_compile says), pure CasADi with --no-compile; one start each."""
    from fluid_ocp.ocp.search.continuation import Task
    from fluid_ocp.problems import solve as solve_module
    from fluid_ocp.problems import sweep

    monkeypatch.delenv("OCP_COMPILE", raising=False)
    seen = {}

    def fake_solve(spec, guess=None, **kwargs):
        seen.update(kwargs, guess=guess)
        raise ValueError("stop here")          # run_task turns it into a failed try

    class Store:
        def guess(self, path):
            return f"guess from {path.name}"

    monkeypatch.setattr(solve_module, "solve", fake_solve)
    warm = Task(1, "gamma_up", 1, origin=0, seed=str(tmp_path / "r00_multistart.json"))
    t = sweep.run_task(spec_at(1), {"parameters.Gamma": GAMMAS[1]}, warm, tmp_path, False,
                       {"starts": 16, "compile": asked}, Store())
    assert not t.success and t.handle == {"error": "stop here"}
    assert seen["compile"] is runs and seen["starts"] == 1 and seen["guess"] == "guess from r00_multistart.json"
    seen.clear()
    sweep.run_task(spec_at(1), {"parameters.Gamma": GAMMAS[1]}, Task(1, "multistart", 0), tmp_path, False,
                   {"starts": 16, "compile": asked}, Store())
    assert seen["compile"] is asked and seen["starts"] == 16      # the cold search decides itself
