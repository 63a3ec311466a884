"""The fatrop backend (ocp.solvers.fatrop): the same NLP as IPOPT's, laid out stage by stage.

Each test compares the two NLP solvers on one transcription (one property each): both are
interior-point methods on the same KKT conditions, so at a strict local optimum they agree
to the solvers' tolerance (1e-8), far inside the 1e-6 asserted here.
"""
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from ocp_cases import (KNOWN_OPTIMA, METHODS, bryson_denham, known_case, linear_quadratic,
                       linear_quadratic_coupled, min_time_double_integrator)

from fluid_ocp import ocp
from fluid_ocp.ocp.derivatives import codegen
from fluid_ocp.ocp.solvers.fatrop import StageNLP, compiled_kernel

SAME = 1e-6       # relative agreement of the two solvers' optima
FATROP = ocp.SolverOptions(nlp="fatrop")
UNVERIFIED = ocp.SolverOptions(nlp="fatrop", verify=False)


def _both(problem, method, n, guess=None):
    tr = ocp.make_transcription(problem, n, ocp.Discretization(method=method))
    return tr.solve(guess), tr.solve(guess, solver=FATROP)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", sorted(KNOWN_OPTIMA))
def test_fatrop_reaches_ipopt_optimum_on_known_optima(case, method):
    problem, start = known_case(case)
    ipopt, fatrop = _both(problem, method, 30, start)
    assert ipopt.status == "solved" and fatrop.status == "solved", fatrop.return_status
    assert abs(fatrop.objective - ipopt.objective) <= SAME * abs(ipopt.objective)


@pytest.mark.parametrize("method", METHODS)
def test_fatrop_costates_match_ipopt_on_linear_quadratic(method):
    """Multipliers map back with CasADi's sign (the gap-closing rows are negated for fatrop)."""
    ipopt, fatrop = _both(linear_quadratic(), method, 20)
    scale = np.max(np.abs(ipopt.costate))
    assert np.max(np.abs(fatrop.costate - ipopt.costate)) <= 1e-4 * scale
    assert np.max(np.abs(fatrop.costate_points - ipopt.costate_points)) <= 1e-4 * np.max(
        np.abs(ipopt.costate_points))


def test_fatrop_reaches_ipopt_optimum_on_named_transfer_from_same_start():
    """transfer-circle (free final time, 1 RK4 step, N = 30), both cold from IPOPT's optimum.

    The fluid transfers have many local optima; from the straight-line start the two
    solvers' different steps can end in different ones, so the common start is IPOPT's
    optimum without its multipliers (a cold start for both).
    """
    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build

    built = build(load_problem("transfer-circle"))
    tr = ocp.make_transcription(built.problem, 30, ocp.Discretization(substeps=1))
    first = tr.solve(built.guess)
    assert first.success
    start = replace(ocp.from_solution(first), lam_x=None, lam_g=None)
    ipopt, fatrop = tr.solve(start), tr.solve(start, solver=FATROP)
    assert ipopt.success and fatrop.status == "solved", fatrop.return_status
    assert abs(fatrop.objective - ipopt.objective) <= SAME * abs(ipopt.objective)


@pytest.mark.parametrize("method", METHODS)
def test_stage_layout_round_trips_the_engine_vector(method):
    """Engine w -> stage order (final time once per stage) -> engine w is the identity."""
    tr = ocp.make_transcription(min_time_double_integrator(), 7, ocp.Discretization(method=method))
    stage = StageNLP(tr)
    w = np.arange(tr.w_layout.size, dtype=float)
    x, *_ = stage.to_stage(w, tr.lbw, tr.ubw, tr.lbg, tr.ubg)
    back, _, _ = stage.to_engine(x, np.zeros_like(x), np.zeros(stage.g_index.size),
                                 tr.w_layout.size, tr.g_layout.size)
    np.testing.assert_array_equal(back, w)
    nz = tr.w_layout.shapes["Z"][0]
    assert stage.nx == [3] * 8 and stage.nu == [1 + nz] * 7 + [0]


def test_fatrop_iteration_limit_is_a_status():
    sol = ocp.make_transcription(bryson_denham(), 20, ocp.Discretization(method="collocation")).solve(
        solver=ocp.SolverOptions(nlp="fatrop", ipopt={"max_iter": 2}))
    assert sol.status == "iteration_limit" and not sol.success
    assert sol.return_status.startswith("fatrop:")


def test_fatrop_unsupported_structure_is_a_failed_result():
    """A boundary condition coupling x(0) and x(tf) has no stage: a status, not a raise."""
    problem = linear_quadratic_coupled()
    sol = ocp.make_transcription(problem, 10).solve(solver=FATROP)
    assert sol.status == "failed" and "couples" in sol.return_status
    assert np.isnan(sol.objective)


def test_multistart_goes_on_after_fatrop_failures():
    """Every start stopped by the iteration limit is reported; the call returns."""
    sol = ocp.solve(bryson_denham(), intervals=15, starts=3, nlp="fatrop", ipopt={"max_iter": 2})
    assert sol.multistart["statuses"] == ["iteration_limit"] * 3


def test_fatrop_exception_is_a_failed_result():
    """A start fatrop cannot evaluate (NaN states) raises inside CasADi: a status, not a raise."""
    nan_start = ocp.Guess(state=lambda t: np.full((np.size(t), 2), np.nan),
                          control=lambda t: np.zeros((np.size(t), 1)), tf=1.0)
    sol = ocp.make_transcription(bryson_denham(), 10).solve(nan_start, solver=FATROP)
    assert sol.status == "failed" and "exception" in sol.return_status
    assert np.isnan(sol.objective)


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
@pytest.mark.parametrize("method", METHODS)
def test_fatrop_compiled_kernel_derivatives_equal_casadi_ad(method):
    """The compiled kernel with its own Jacobian and Hessian (ocp.solvers.fatrop.compiled_kernel)
    gives fatrop the same iterates as CasADi's AD of the symbolic kernel (the "casadi" route:
    the default stage derivatives never differentiate the kernel)."""
    runs = []
    for compile in (False, True):
        tr = ocp.make_transcription(bryson_denham(), 15, ocp.Discretization(method=method, compile=compile))
        assert (compiled_kernel(tr) is not None) == compile
        runs.append(tr.solve(solver=replace(UNVERIFIED, fatrop_derivatives="casadi")))
    plain, compiled = runs
    assert compiled.status == "solved"
    assert compiled.stats["iterations"] == plain.stats["iterations"]
    assert abs(compiled.objective - plain.objective) <= 1e-10 * abs(plain.objective)
    np.testing.assert_allclose(compiled.costate, plain.costate, rtol=0, atol=1e-8)


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
@pytest.mark.parametrize("method", METHODS)
def test_fatrop_on_compiled_kernels_compiles_only_its_lagrangian(method, tmp_path, monkeypatch):
    """With the stage derivatives (the default) the stage NLP's values come from IPOPT's own
    compiled kernel: fatrop adds interval_lag and end_lag to the cache, not the kernel again with
    its derivatives, and takes the iterations of the uncompiled route."""
    from fluid_ocp.ocp.derivatives import structured

    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path))
    structured.forget()
    tr = ocp.make_transcription(bryson_denham(), 15, ocp.Discretization(method=method, compile=True))
    before = codegen.STATS["compiled"]
    compiled = tr.solve(solver=UNVERIFIED)
    assert codegen.STATS["compiled"] - before == 2
    structured.forget()
    plain = ocp.make_transcription(bryson_denham(), 15, ocp.Discretization(method=method)).solve(
        solver=UNVERIFIED)
    assert compiled.status == "solved"
    assert compiled.stats["iterations"] == plain.stats["iterations"]
    assert abs(compiled.objective - plain.objective) <= 1e-10 * abs(plain.objective)


STAGE_CASES = {"min-time-di": min_time_double_integrator, "bryson-denham": bryson_denham}


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", sorted(STAGE_CASES))
def test_stage_derivatives_equal_casadi_ad_of_the_stage_nlp(case, method):
    """Jacobian, Lagrangian gradient and full Hessian assembled from the interval's own
    derivatives (ocp.derivatives.stage) against CasADi's AD of the stage NLP, at a random
    point with random multipliers."""
    from fluid_ocp.ocp.derivatives.stage import StageDerivatives

    tr = ocp.make_transcription(STAGE_CASES[case](), 6, ocp.Discretization(method=method))
    stage = StageNLP(tr)
    sd = StageDerivatives(stage)
    x, p, f, g = (stage.nlp[k] for k in ("x", "p", "f", "g"))
    sigma, lam = ca.MX.sym("sigma"), ca.MX.sym("lam", g.numel())
    lag = sigma * f + ca.dot(lam, g)
    ad = ca.Function("ad", [x, p, sigma, lam], [ca.jacobian(g, x), ca.gradient(lag, x),
                                                ca.hessian(lag, x)[0]])
    rng = np.random.default_rng(3)
    w, lv = rng.uniform(0.5, 1.5, x.numel()), rng.standard_normal(g.numel())
    J, grad, H = (np.array(v) for v in ad(w, tr.problem.p, 0.7, lv))
    np.testing.assert_allclose(np.array(sd.jac_g(w, tr.problem.p)), J, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.array(sd.grad_lag(w, tr.problem.p, 0.7, lv)).ravel(), grad.ravel(),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.array(sd.hess_lag(w, tr.problem.p, 0.7, lv)), H, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_fatrop_structured_derivatives_give_the_same_iterates(method):
    """fatrop with the stage derivatives takes the same iterations to the same point as with
    CasADi's AD of the stage NLP."""
    runs = []
    for mode in ("casadi", "structured"):
        tr = ocp.make_transcription(bryson_denham(), 15, ocp.Discretization(method=method))
        runs.append(tr.solve(solver=replace(UNVERIFIED, fatrop_derivatives=mode)))
    ad, structured = runs
    assert structured.status == "solved"
    assert structured.stats["iterations"] == ad.stats["iterations"]
    assert abs(structured.objective - ad.objective) <= 1e-8 * abs(ad.objective)
    np.testing.assert_allclose(structured.w, ad.w, rtol=0, atol=1e-8)


def _nonlinear_free_time_problem():
    """Van der Pol, free final time, a nonlinear Lagrange term, a nonlinear path constraint, a
    boundary condition at tf and a parameter: every part of the interval and end Lagrangians."""
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 1)
    f = ca.Function("f", [x, u, p], [ca.vertcat(x[1], p[0] * (1 - x[0] ** 2) * x[1] - x[0] + u)])
    lagrange = ca.Function("L", [x, u, p], [x[0] ** 2 * x[1] ** 2 + u ** 2])
    path = ca.Function("g", [x, u, p], [x[0] * x[1] * p[0]])      # fatrop: no control at the last node
    x0, xf, tf = ca.SX.sym("x0", 2), ca.SX.sym("xf", 2), ca.SX.sym("tf")
    boundary = ca.Function("r", [x0, xf, tf, p], [xf[0] ** 2 + xf[1] ** 2 - tf])
    mayer = ca.Function("mayer", [x0, xf, tf, p], [tf ** 2 + xf[0] * xf[1]])
    return ocp.OCP(f, (0.5, 5.0), u_lb=-1, u_ub=1, x0_lb=[0, 1], x0_ub=[0, 1], path=path, g_ub=0.5,
                   boundary=boundary, lagrange=lagrange, mayer=mayer, p=[1.3], tf_guess=2.0)


@pytest.mark.parametrize("compile", [False, pytest.param(True, marks=pytest.mark.skipif(
    codegen.compiler() is None, reason="no C compiler"))])
@pytest.mark.parametrize("method", METHODS)
def test_interval_and_end_lagrangian_functions_equal_casadi_ad_of_the_kernel(method, compile):
    """interval_lag / end_lag (gradient and upper Hessian of one interval's and of the end
    term's Lagrangian, from one graph) against CasADi's MX AD of the kernel and the end terms."""
    pr = _nonlinear_free_time_problem()
    tr = ocp.make_transcription(pr, 4, ocp.Discretization(method=method, substeps=2, compile=compile))
    loc, F, rng = tr.local, tr.local.lagrangian(), np.random.default_rng(5)
    kernel = tr.kernel
    sym = [ca.MX.sym(kernel.name_in(i), kernel.sparsity_in(i)) for i in range(kernel.n_in())]
    x, x_next, u, h, p, z = sym
    defect, colloc, quad, path = kernel.call(sym)
    r = ca.vertcat(defect, colloc, path)
    lam, sigma = ca.MX.sym("lam", r.shape[0]), ca.MX.sym("sigma")
    v = ca.vertcat(x, x_next, u, z, h)
    lag = ca.dot(lam, r) + sigma * quad
    ref = ca.Function("ref", sym + [lam, sigma], [ca.gradient(lag, v), ca.hessian(lag, v)[0]])
    vals = [rng.uniform(0.5, 1.5, s.shape) for s in sym] + [rng.standard_normal(r.shape[0]), 0.7]
    grad, hess = (np.array(o) for o in F["interval_lag"](*vals))
    g_ref, h_ref = (np.array(ca.densify(o)) for o in ref(*vals))
    np.testing.assert_allclose(grad.ravel(), g_ref.ravel(), rtol=0, atol=1e-12)
    hr, hc = loc.hess
    np.testing.assert_allclose(hess.ravel(), h_ref[hr, hc], rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.triu(h_ref)[np.triu(h_ref) != 0].size, np.count_nonzero(hess), rtol=0)

    x0, xf, ul, tf = (ca.MX.sym(n, k) for n, k in (("x0", 2), ("xf", 2), ("u_last", 1), ("tf", 1)))
    r_end = ca.vertcat(pr.path(xf, ul, p), pr.boundary(x0, xf, tf, p))
    lam_e = ca.MX.sym("lam_end", r_end.shape[0])
    e = ca.vertcat(x0, xf, ul, tf)
    lag_e = ca.dot(lam_e, r_end) + sigma * pr.mayer(x0, xf, tf, p)
    ref_e = ca.Function("ref_e", [x0, xf, ul, tf, p, lam_e, sigma], [ca.gradient(lag_e, e), ca.hessian(lag_e, e)[0]])
    vals = [rng.uniform(0.5, 1.5, k) for k in (2, 2, 1, 1)] + [pr.p, rng.standard_normal(r_end.shape[0]), 0.7]
    grad, hess = (np.array(o) for o in F["end_lag"](*vals))
    g_ref, h_ref = (np.array(ca.densify(o)) for o in ref_e(*vals))
    np.testing.assert_allclose(grad.ravel(), g_ref.ravel(), rtol=0, atol=1e-12)
    ehr, ehc = loc.end_hess
    np.testing.assert_allclose(hess.ravel(), h_ref[ehr, ehc], rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", ["nonlinear-free-time", "nonlinear-mayer", "min-time-di"])
def test_fatrop_nlp_functions_equal_casadi_ad_of_the_stage_nlp(case, method):
    """The functions fatrop's plugin builds from the stage derivatives (nlp_f, nlp_g, nlp_jac_g,
    nlp_grad_f, nlp_hess_l: both its outputs) equal CasADi's AD of the stage NLP, at points visited in the
    order A, B, A, B (the callbacks memoize by input), and the reverse derivative's Jacobian,
    asked for every block (fatrop's Hessian never asks for J'), is exact too."""
    from fluid_ocp.ocp.derivatives.stage import StageDerivatives

    problem = {"nonlinear-free-time": _nonlinear_free_time_problem,
               # no quadrature: f's Hessian is the end term's alone, on its own nonzeros
               "nonlinear-mayer": lambda: replace(_nonlinear_free_time_problem(), lagrange=None),
               "min-time-di": min_time_double_integrator}[case]()
    tr = ocp.make_transcription(problem, 5, ocp.Discretization(method=method))
    tr.solve(solver=replace(UNVERIFIED, ipopt={"max_iter": 1}))
    state = tr.prepared("fatrop")
    solver = list(state.functions.values())[-1]
    assert isinstance(state.stage_derivatives, StageDerivatives)
    stage = state.stage
    x, p, f, g = (stage.nlp[k] for k in ("x", "p", "f", "g"))
    sigma, lam = ca.MX.sym("sigma"), ca.MX.sym("lam", g.numel())
    lag = sigma * f + ca.dot(lam, g)
    ref = {"nlp_f": ca.Function("r0", [x, p], [f]), "nlp_g": ca.Function("r0", [x, p], [g]),
           "nlp_jac_g": ca.Function("r1", [x, p], [g, ca.jacobian(g, x)]),
           "nlp_grad_f": ca.Function("r2", [x, p], [ca.gradient(f, x)]),
           "nlp_hess_l": ca.Function("r3", [x, p, sigma, lam], [ca.gradient(lag, x), ca.hessian(lag, x)[0]])}
    rng = np.random.default_rng(7)
    points = [(rng.uniform(0.5, 1.5, x.numel()), rng.uniform(0.5, 2.0), rng.standard_normal(g.numel()))
              for _ in range(2)]
    for w, s, lv in points + points:
        for name, fun in ref.items():
            args = (w, problem.p) + ((s, lv) if name == "nlp_hess_l" else ())
            mine, theirs = solver.get_function(name).call(list(args)), fun.call(list(args))
            assert len(mine) == len(theirs)
            for a, b in zip(mine, theirs):
                np.testing.assert_allclose(np.array(ca.densify(a)), np.array(ca.densify(b)), rtol=0, atol=1e-12)

    sd = state.stage_derivatives
    rev = sd._g._rev
    jac_rev = rev.jacobian()
    gx = ca.Function("gx", [x, p], [g])
    for w, s, lv in points + points:
        out = jac_rev(w, problem.p, gx(w, problem.p), lv, 0, 0)
        np.testing.assert_allclose(np.array(ca.densify(out[0])), np.array(sd.hess_lag(w, problem.p, 0, lv)),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.array(ca.densify(out[3])), np.array(sd.jac_g(w, problem.p)).T,
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.array(rev(w, problem.p, 0, lv)[0]).ravel(),
                                   np.array(sd.grad_lag(w, problem.p, 0, lv)).ravel(), rtol=0, atol=1e-12)
