"""The condensed active-set SQP (ocp.solvers.sqp): IPOPT's optima in a few iterations from a warm start.

The SQP is a local method: on a convex problem it is exact from any start (one QP), on the
others it is started near an optimum, which is what sweeps and refinement give it. Each test
compares it with IPOPT on one transcription.
"""
from dataclasses import replace

import numpy as np
import pytest
from ocp_cases import (KNOWN_OPTIMA, METHODS, brachistochrone, bryson_denham, known_case,
                       linear_quadratic,
                       linear_quadratic_coupled)

from fluid_ocp import ocp
from fluid_ocp.ocp.solvers import sqp

SAME = 1e-6       # relative agreement of the two solvers' optima (both stop at a 1e-8 residual)


@pytest.mark.parametrize("method", METHODS)
def test_sqp_solves_the_linear_quadratic_problem_in_one_step_with_ipopt_costates(method):
    """A convex QP: the first QP step is the optimum, from the cold start and zero multipliers."""
    tr = ocp.make_transcription(linear_quadratic(), method, 20)
    ipopt, qp = tr.solve(), tr.solve(nlp="sqp")
    assert qp.status == "solved" and qp.stats["iterations"] == 1, qp.return_status
    assert abs(qp.objective - ipopt.objective) <= SAME * abs(ipopt.objective)
    scale = np.max(np.abs(ipopt.costate))
    assert np.max(np.abs(qp.costate - ipopt.costate)) <= 1e-4 * scale


def test_sqp_keeps_a_boundary_row_that_couples_both_ends():
    """x(tf) = x(0) / 2 is a general row of the condensed QP (not a bound): held to 1e-10."""
    problem = linear_quadratic_coupled()
    tr = ocp.make_transcription(problem, "multiple-shooting", 10)
    ipopt, qp = tr.solve(), tr.solve(nlp="sqp")
    assert qp.status == "solved", qp.return_status
    assert abs(qp.objective - ipopt.objective) <= SAME * abs(ipopt.objective)
    assert abs(qp.x[-1, 0] - 0.5) <= 1e-10
    np.testing.assert_allclose(qp.costate, ipopt.costate, atol=1e-6 * np.max(np.abs(ipopt.costate)))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", sorted(KNOWN_OPTIMA))
def test_sqp_returns_to_ipopt_optimum_from_a_perturbed_warm_start(case, method):
    """IPOPT's solution, every variable moved by 1e-3 of its size (bounds kept), multipliers kept."""
    problem, start = known_case(case)
    tr = ocp.make_transcription(problem, method, 30)
    ipopt = tr.solve(start)
    assert ipopt.status == "solved"
    warm = ocp.from_solution(ipopt)
    rng = np.random.default_rng(1)
    w = np.clip(warm.w * (1 + 1e-3 * rng.standard_normal(warm.w.size)), tr.lbw, tr.ubw)
    qp = tr.solve(replace(warm, w=w), nlp="sqp")
    assert qp.status == "solved", qp.return_status
    assert qp.stats["iterations"] <= 6
    assert abs(qp.objective - ipopt.objective) <= SAME * abs(ipopt.objective)


def test_sqp_follows_the_gamma_sweep_of_a_named_transfer():
    """transfer-circle, N = 50, one RK4 step: Gamma -1 (IPOPT, cold) -> -0.9 -> -0.8 by the SQP.

    Each point ends at IPOPT's optimum from the same start (3.207193, 3.357848), in 4 SQP
    iterations against IPOPT's 10 (``python benchmarks/fatrop_split.py --sweep 21``).
    """
    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build

    def transcription(gamma):
        built = build(load_problem("transfer-circle").with_overrides({"parameters.Gamma": gamma}))
        return built, ocp.make_transcription(built.problem, "multiple-shooting", 50, substeps=1)

    built, tr = transcription(-1.0)
    guess = ocp.from_solution(tr.solve(built.guess, verify=False))
    for gamma in (-0.9, -0.8):
        _, tr = transcription(gamma)
        ipopt, qp = tr.solve(guess), tr.solve(guess, nlp="sqp")
        assert qp.status == "solved", qp.return_status
        assert qp.stats["iterations"] <= 5 < ipopt.stats["iterations"]
        assert abs(qp.objective - ipopt.objective) <= SAME * abs(ipopt.objective)
        # the independent re-simulation sees the same trajectory (its RK4-step error, not 0)
        for key in ("max_defect", "terminal_violation"):
            assert abs(qp.verification[key] - ipopt.verification[key]) <= 1e-7, key
        guess = ocp.from_solution(qp)


def test_sqp_iteration_limit_is_a_status():
    """The brachistochrone (nonlinear) is not solved in one step from its sliding start."""
    problem = brachistochrone()
    sol = ocp.make_transcription(problem, "collocation", 20).solve(
        ocp.simulate_guess(problem, lambda t: [0.8], tf=3.0), nlp="sqp", ipopt={"max_iter": 1},
        sqp={"fallback": False})
    assert sol.status == "iteration_limit" and not sol.success
    assert sol.return_status == "sqp: iteration limit" and np.isnan(sol.objective)


def test_a_failed_sqp_hands_over_to_ipopt_from_the_same_start_and_counts_both():
    problem = brachistochrone()
    tr = ocp.make_transcription(problem, "collocation", 20)
    start = ocp.simulate_guess(problem, lambda t: [0.8], tf=3.0)
    alone = tr.solve(start)
    sol = tr.solve(start, nlp="sqp", sqp={"max_iter": 1})
    assert sol.status == "solved" and sol.objective == alone.objective
    assert sol.stats["sqp"]["status"] == "iteration_limit"
    assert sol.stats["iterations"] == alone.stats["iterations"] + 1


def test_sqp_non_finite_start_is_a_failed_result():
    nan_start = ocp.Guess(state=lambda t: np.full((np.size(t), 2), np.nan),
                          control=lambda t: np.zeros((np.size(t), 1)), tf=1.0)
    sol = ocp.make_transcription(bryson_denham(), "multiple-shooting", 10).solve(
        nan_start, nlp="sqp", sqp={"fallback": False})
    assert sol.status == "failed" and "non-finite" in sol.return_status
    assert np.isnan(sol.objective)


def test_bryson_denham_is_one_sqp_step():
    """Linear dynamics, quadratic cost, a state bound: a convex QP, solved by its first QP."""
    tr = ocp.make_transcription(bryson_denham(), "collocation", 20)
    ipopt, qp = tr.solve(), tr.solve(nlp="sqp")
    assert qp.status == "solved" and qp.stats["iterations"] == 1
    assert abs(qp.objective - ipopt.objective) <= SAME * abs(ipopt.objective)


def test_multistart_goes_on_after_sqp_failures():
    sol = ocp.solve(brachistochrone(), intervals=15, starts=3, nlp="sqp", ipopt={"max_iter": 1})
    assert len(sol.multistart["statuses"]) == 3
    assert set(sol.multistart["statuses"]) <= {"iteration_limit", "failed"}


def test_unknown_sqp_option_is_refused_by_name():
    tr = ocp.make_transcription(linear_quadratic(), "multiple-shooting", 5)
    with pytest.raises(ValueError, match="unknown sqp option.*'maxiter'"):
        tr.solve(nlp="sqp", sqp={"maxiter": 3})


def test_kkt_residual_sees_a_multiplier_of_the_wrong_sign():
    """At its lower bound a variable's multiplier must be <= 0 (CasADi's sign): +0.3 is off by 0.3."""
    lbw, ubw = np.array([0.0]), np.array([1.0])
    args = dict(jac=np.zeros((0, 1)), g=np.zeros(0), lam_g=np.zeros(0), lbw=lbw, ubw=ubw,
                lbg=np.zeros(0), ubg=np.zeros(0))
    w = np.array([0.0])
    assert sqp.kkt_residual(np.array([0.3]), w=w, lam_x=np.array([-0.3]), **args) == 0.0
    assert sqp.kkt_residual(np.array([-0.3]), w=w, lam_x=np.array([0.3]), **args) == pytest.approx(0.3)


def test_ocp_solve_passes_the_sqp_options_through():
    """ocp.solve(..., nlp="sqp", sqp=...) reaches the SQP: an iteration limit of 1 shows."""
    problem = brachistochrone()
    start = ocp.simulate_guess(problem, lambda t: [0.8], tf=3.0)
    sol = ocp.solve(problem, intervals=15, guess=start, nlp="sqp", retries=0,
                    sqp={"max_iter": 1, "fallback": False})
    assert sol.status == "iteration_limit" and sol.return_status == "sqp: iteration limit"


def test_sqp_on_casadi_derivatives_equals_the_structured_ones():
    """derivatives="casadi" (CasADi's AD of the whole NLP) takes the same steps: same optimum."""
    problem, start = known_case("brachistochrone")
    results = []
    for derivatives in ("structured", "casadi"):
        tr = ocp.make_transcription(problem, "multiple-shooting", 20, derivatives=derivatives)
        warm = ocp.from_solution(tr.solve(start))
        w = np.clip(warm.w * (1 + 1e-3 * np.cos(np.arange(warm.w.size))), tr.lbw, tr.ubw)
        results.append(tr.solve(replace(warm, w=w), nlp="sqp", sqp={"fallback": False}))
    assert all(r.status == "solved" for r in results)
    assert results[0].stats["iterations"] == results[1].stats["iterations"]
    assert abs(results[0].objective - results[1].objective) <= 1e-10 * abs(results[0].objective)


def test_reduced_hessian_has_the_inertia_of_the_lagrangian_on_the_dynamics_null_space():
    """Z' H Z (the SQP's condensing, structured derivatives) against N' H N with N an orthonormal
    basis of the dynamic rows' null space and H CasADi's AD of the whole NLP: the same inertia
    (Sylvester: Z = N T, T invertible), the count of negative eigenvalues included."""
    import casadi as ca
    import scipy.linalg as sla

    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build

    built = build(load_problem("transfer-circle"))
    tr = ocp.make_transcription(built.problem, "multiple-shooting", 20, substeps=1)
    sol = tr.solve(built.guess, verify=False)
    assert sol.success
    reduced = np.linalg.eigvalsh(sqp.reduced_hessian(tr, sol.w, sol.lam_g))
    nlp = tr.nlp
    lam = ca.MX.sym("lam", nlp["g"].shape[0])
    hess = ca.Function("h", [nlp["x"], nlp["p"], lam],
                       [ca.hessian(nlp["f"] + ca.dot(lam, nlp["g"]), nlp["x"])[0],
                        ca.jacobian(nlp["g"], nlp["x"])])
    H, J = (np.array(v.full()) for v in hess(sol.w, tr.problem.p, sol.lam_g))
    gi = tr.g_layout.indices()
    rows = np.concatenate([gi["defect"].ravel(), gi["collocation"].ravel()])
    null = sla.null_space(J[rows])
    direct = np.linalg.eigvalsh(null.T @ H @ null)
    tol = 1e-8 * np.abs(reduced).max()
    assert reduced.size == direct.size
    assert np.count_nonzero(reduced < -tol) == np.count_nonzero(direct < -tol) > 0
    assert np.count_nonzero(reduced > tol) == np.count_nonzero(direct > tol)
