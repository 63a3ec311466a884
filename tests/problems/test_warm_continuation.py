"""Continuation in Gamma: the neighbour's primal-dual point (IPOPT warm start) against its
primal point alone, on transfer-circle (N = 30, one RK4 step)."""

import pytest

from fluid_ocp import ocp
from fluid_ocp.ocp.guess import from_solution
from fluid_ocp.problems import load_problem
from fluid_ocp.problems.build import _transfer_time_guess, build

#: (Gamma of the solved neighbour, Gamma of the new point)
STEPS = [(-1.0, -0.9), (0.0, 0.1), (0.4, 0.5)]
UNVERIFIED = ocp.SolverOptions(verify=False)


def _transcription(gamma):
    built = build(load_problem("transfer-circle").with_overrides({"parameters.Gamma": gamma}))
    return built, ocp.make_transcription(built.problem, 30, ocp.Discretization(substeps=1))


def _neighbour_start(built):
    """A fixed start for the solved neighbour: the straight line at the distance-over-speed
    horizon (the problem's default guess follows the gait plans, whose optimum may sit where
    the two warm starts part ways; this test is about the warm start, not that branch)."""
    spec = built.spec
    return ocp.linear_guess(built.problem, tf=_transfer_time_guess(spec, [spec.target["x"], spec.target["y"]]))


@pytest.fixture(scope="module")
def steps():
    out = []
    for g0, g1 in STEPS:
        built, tr0 = _transcription(g0)
        neighbour = tr0.solve(_neighbour_start(built), solver=UNVERIFIED)
        assert neighbour.success
        _, tr1 = _transcription(g1)
        out.append((tr1.solve(from_solution(neighbour), solver=UNVERIFIED),
                    tr1.solve(from_solution(neighbour, multipliers=False), solver=UNVERIFIED)))
    return out


@pytest.mark.parametrize("step", range(len(STEPS)))
def test_primal_dual_warm_start_reaches_the_primal_start_optimum(steps, step):
    primal_dual, primal = steps[step]
    assert primal_dual.success and primal.success
    assert primal_dual.objective == pytest.approx(primal.objective, rel=1e-6)


def test_primal_dual_warm_start_takes_fewer_iterations(steps):
    # measured 7 + 11 + 21 = 39 against 13 + 17 + 16 = 46 (ocp.solvers.ipopt.WARM_START)
    assert (sum(pd.stats["iterations"] for pd, _ in steps)
            < sum(p.stats["iterations"] for _, p in steps))
