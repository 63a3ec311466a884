"""The structured NLP derivatives (ocp.derivatives.structured) equal CasADi's AD of the whole NLP."""
import casadi as ca
import numpy as np
import pytest

from fluid_ocp import ocp
from fluid_ocp.ocp.solvers.ipopt import nlpsol
from shared import load_benchmark

benchmark_problem = load_benchmark("build_time").benchmark_problem

METHODS = ("multiple-shooting", "collocation")
#: transcriptions: the two methods, and collocation with continuous controls (its linear
#: link rows between neighbouring intervals enter the Jacobian apart from the kernel's)
SETUPS = [(m, {}) for m in METHODS] + [("collocation", {"controls": "continuous"})]


def _fixed_time_problem():
    """Van der Pol on a fixed horizon with a path constraint and a boundary condition."""
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 1)
    f = ca.Function("f", [x, u, p], [ca.vertcat(x[1], p[0] * (1 - x[0] ** 2) * x[1] - x[0] + u)])
    lagrange = ca.Function("L", [x, u, p], [x[0] ** 2 * x[1] ** 2 + u ** 2])
    path = ca.Function("g", [x, u, p], [x[0] * u])
    x0, xf, tf = ca.SX.sym("x0", 2), ca.SX.sym("xf", 2), ca.SX.sym("tf")
    boundary = ca.Function("r", [x0, xf, tf, p], [xf[0] ** 2 + xf[1] ** 2 - x0[1]])
    return ocp.OCP(f, 3.0, u_lb=-1, u_ub=1, x0_lb=[0, 1], x0_ub=[0, 1], path=path, g_ub=0.5,
                   boundary=boundary, lagrange=lagrange, p=[1.3])


PROBLEMS = {"free-time": benchmark_problem, "fixed-time": _fixed_time_problem}


def _functions(problem, method, derivatives, **options):
    tr = ocp.make_transcription(problem, 7, ocp.Discretization(method=method, substeps=2, derivatives=derivatives,
                                                               compile=False, **options))
    solver = nlpsol(tr, {"print_level": 0, "sb": "yes"})
    return tr, {name: solver.get_function(name) for name in ("nlp_grad_f", "nlp_jac_g", "nlp_hess_l")}


@pytest.mark.parametrize("kind", sorted(PROBLEMS))
@pytest.mark.parametrize("method, options", SETUPS)
def test_structured_derivatives_equal_casadi_ad(method, options, kind):
    problem = PROBLEMS[kind]()
    tr, mine = _functions(problem, method, "structured", **options)
    _, ref = _functions(problem, method, "casadi", **options)
    assert tr.derivatives == "structured"
    rng = np.random.default_rng(3)
    w = np.clip(rng.uniform(-1, 1, tr.w_layout.size), tr.lbw, tr.ubw) + 0.1
    lam_g = rng.standard_normal(tr.g_layout.size)
    args = (w, problem.p)
    for name in ("nlp_grad_f", "nlp_jac_g"):
        for a, b in zip(mine[name](*args), ref[name](*args)):
            np.testing.assert_allclose(np.array(ca.densify(a)), np.array(ca.densify(b)),
                                       atol=1e-10, rtol=1e-10)
    h_mine = np.array(ca.densify(mine["nlp_hess_l"](*args, 0.7, lam_g)))
    h_ref = np.array(ca.densify(ref["nlp_hess_l"](*args, 0.7, lam_g)))
    np.testing.assert_allclose(h_mine, h_ref, atol=1e-10, rtol=1e-10)
    assert np.allclose(np.tril(h_mine, -1), 0.0)     # IPOPT's convention: upper triangle only
