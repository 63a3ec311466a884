"""The baselines solve the same NLP as the project: same optimum from the same guess."""
import pytest

from fluid_ocp import ocp
from fluid_ocp.problems import load_problem
from fluid_ocp.problems.build import build
from shared import load_benchmark

opti_baseline = load_benchmark("opti_baseline")
rockit_baseline = load_benchmark("rockit_baseline")

CASES = [("transfer-circle", "multiple-shooting"), ("transfer-circle", "collocation"),
         ("hold-circle", "collocation")]


def _project(built, method, n, guess):
    sv = built.spec.solver
    return ocp.solve(built.problem, n, guess, method=method, substeps=sv["substeps"], degree=sv["degree"],
                     ipopt={"max_iter": sv["max_iter"]}, verify=False, compile=False)


@pytest.mark.parametrize("name, method", CASES)
def test_opti_baseline_reaches_the_project_optimum(name, method):
    built = build(load_problem(name))
    guess = built.guess or ocp.linear_guess(built.problem)
    mine = _project(built, method, 8, guess)
    sv = built.spec.solver
    base = opti_baseline.solve_opti(built.problem, method, 8, guess=guess, substeps=sv["substeps"],
                                    degree=sv["degree"], ipopt={"max_iter": sv["max_iter"]})
    assert mine.success and base["success"]
    assert abs(base["objective"] - mine.objective) <= 1e-6 * max(1.0, abs(mine.objective))


@pytest.mark.skipif(rockit_baseline.available() is not None, reason="rockit not installed")
def test_rockit_baseline_reaches_the_project_optimum():
    built = build(load_problem("transfer-circle"))
    guess = ocp.linear_guess(built.problem)
    mine = _project(built, "multiple-shooting", 8, guess)
    base = rockit_baseline.solve_rockit(built.problem, "multiple-shooting", 8, guess=guess,
                                        substeps=built.spec.solver["substeps"], ipopt={"max_iter": 3000})
    assert base["success"]
    assert abs(base["objective"] - mine.objective) <= 1e-6 * max(1.0, abs(mine.objective))


def test_opti_baseline_command_prints_both_ratios(capsys):
    """``python benchmarks/opti_baseline.py``: Opti, IPOPT and fatrop on one problem, Opti's
    per-iteration and per-solve ratios over each NLP solver."""
    assert opti_baseline.main(["--intervals", "6", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert "Opti / ipopt" in out and "Opti / fatrop" in out and out.count("per iteration") == 2
