"""Problem validation, mesh, layout, collocation tables, guesses, dense output."""

import casadi as ca
import numpy as np
import pytest

from fluid_ocp import ocp
from fluid_ocp.ocp import OCP
from fluid_ocp.ocp.guess import simulate_guess
from fluid_ocp.ocp.layout import Layout
from fluid_ocp.ocp.integrators import rk4_step
from ocp_cases import (METHODS, brachistochrone, double_integrator_dynamics, forced_pendulum,
                       min_time_double_integrator)


def test_problem_validation_errors():
    f = double_integrator_dynamics()
    with pytest.raises(ValueError, match="x_lb must have 2"):
        ocp.OCP(f, 1.0, x_lb=[0, 0, 0])
    with pytest.raises(ValueError, match="tf"):
        ocp.OCP(f, -1.0)
    with pytest.raises(ValueError, match="tf bounds"):
        ocp.OCP(f, (2.0, 1.0))
    with pytest.raises(ValueError, match="u_lb > u_ub"):
        ocp.OCP(f, 1.0, u_lb=1, u_ub=-1)
    with pytest.raises(ValueError, match="x0 bounds"):
        ocp.OCP(f, 1.0, x_ub=[1, 1], x0_lb=[2, 0], x0_ub=[2, 0])
    with pytest.raises(ValueError, match="p must have 0"):
        ocp.OCP(f, 1.0, p=[1.0])
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 0)
    with pytest.raises(ValueError, match="lagrange output"):
        ocp.OCP(f, 1.0, lagrange=ca.Function("L", [x, u, p], [x]))
    with pytest.raises(ValueError, match="dynamics output"):
        ocp.OCP(ca.Function("f", [x, u, p], [u]), 1.0)
    with pytest.raises(ValueError, match="casadi.Function"):
        ocp.OCP(lambda x, u, p: x, 1.0)


def test_problem_defaults_and_sizes():
    pr = min_time_double_integrator(1.0)
    assert (pr.nx, pr.nu, pr.n_p, pr.ng, pr.nr) == (2, 1, 0, 0, 0)
    assert pr.free_time and pr.tf_bounds == (0.1, 10.0) and pr.tf_initial == 1.5
    assert np.all(np.isinf(pr.x_lb))


def test_mesh_split_and_nodes():
    mesh = ocp.Mesh.uniform(4).split([False, True, False, False])
    assert mesh.intervals == 5
    assert np.allclose(mesh.array, [0.25, 0.125, 0.125, 0.25, 0.25])
    assert mesh.nodes[0] == 0.0 and mesh.nodes[-1] == 1.0
    with pytest.raises(ValueError):
        ocp.Mesh((1.0, -1.0))


@pytest.mark.parametrize("mesh", [ocp.Mesh.uniform(7),
                                  ocp.Mesh.uniform(7).split([False] * 6 + [True]).split([True] + [False] * 7)])
def test_a_mesh_rebuilt_from_its_fractions_is_the_same_mesh(mesh):
    # seven sevenths sum to 1 - 2.2e-16 in floating point: renormalized again, the fractions
    # move by an ulp and the rebuilt mesh has another grid signature (no warm start, no revive)
    assert ocp.Mesh(mesh.fractions) == mesh
    assert ocp.Mesh(ocp.Mesh(mesh.fractions).fractions).fractions == mesh.fractions
    assert sum(mesh.fractions) == pytest.approx(1.0, abs=1e-15)


def test_layout_round_trip():
    layout = Layout("w", [("X", (2, 3)), ("Z", (0, 2)), ("U", (1, 2)), ("tf", (1, 1))])
    X = np.arange(6.0).reshape(2, 3)
    vec = layout.pack_num(X=X, U=[[7.0, 8.0]], tf=9.0)
    assert vec.tolist() == [0, 3, 1, 4, 2, 5, 7, 8, 9]
    back = layout.unpack_num(vec)
    assert np.array_equal(back["X"], X) and back["tf"][0, 0] == 9.0


def test_layout_indices_are_each_blocks_positions_column_major():
    layout = Layout("w", [("X", (2, 3)), ("Z", (0, 2)), ("U", (1, 2)), ("tf", (1, 1))])
    idx = layout.indices()
    assert idx["X"].tolist() == [[0, 2, 4], [1, 3, 5]] and idx["Z"].shape == (0, 2)
    assert idx["U"].tolist() == [[6, 7]] and idx["tf"].tolist() == [[8]]
    vec = np.arange(10.0, 19.0)
    assert all(np.array_equal(vec[idx[k]], v) for k, v in layout.unpack_num(vec).items())
    with pytest.raises(ValueError):           # shared by every caller: read-only
        idx["X"][0, 0] = 3


@pytest.mark.parametrize("scheme", ["legendre", "radau"])
@pytest.mark.parametrize("degree", [1, 4, 9])
def test_collocation_tables(scheme, degree):
    tab = ocp.collocation_scheme(degree, scheme)
    assert np.isclose(tab.B.sum(), 1.0) and np.isclose(tab.D.sum(), 1.0)
    # derivative of the constant is zero; of tau is one
    assert np.allclose(tab.C.sum(axis=0), 0.0) and np.allclose(tab.nodes @ tab.C, 1.0)
    # the quadrature integrates tau^(2d-1) (Legendre) / tau^(2d-2) (Radau) exactly
    k = 2 * degree - 1 if scheme == "legendre" else 2 * degree - 2
    assert np.isclose(tab.B @ tab.tau**k, 1.0 / (k + 1))
    with pytest.raises(ValueError):
        ocp.collocation_scheme(10, scheme)


def test_linear_and_simulated_guesses():
    pr = min_time_double_integrator(1.0)
    g = ocp.linear_guess(pr)
    assert np.allclose(g.state([0.0, g.tf]), [[0, 0], [1, 0]])
    assert np.allclose(g.control([0.3]), [[0.0]])
    sim = ocp.simulate_guess(pr, lambda t: [1.0], tf=2.0)
    t = np.array([0.5, 1.0, 2.0])
    assert np.allclose(sim.state(t), np.c_[t**2 / 2, t], atol=1e-8)
    noisy = ocp.perturb(g, np.random.default_rng(0), 0.1, pr.tf_bounds)
    again = ocp.perturb(g, np.random.default_rng(0), 0.1, pr.tf_bounds)
    assert noisy.tf == again.tf and np.allclose(noisy.state(t), again.state(t))
    assert not np.allclose(noisy.state(t), g.state(t))


def test_interpolated_warm_start_onto_a_new_grid():
    problem = brachistochrone()
    coarse = ocp.solve(problem, method="collocation", intervals=10,
                       guess=ocp.simulate_guess(problem, lambda t: [0.8], tf=3.0), verify=False)
    fine = ocp.solve(problem, method="multiple-shooting", intervals=20,
                     guess=ocp.from_solution(coarse), verify=False)
    assert fine.success and fine.stats["iterations"] <= coarse.stats["iterations"]


def test_shooting_dense_state_is_the_rk4_trajectory():
    pr = forced_pendulum()
    sol = ocp.solve(pr, method="multiple-shooting", intervals=8, substeps=3, verify=False)
    step = rk4_step(pr)
    k = 5
    h = sol.t[k + 1] - sol.t[k]
    x = ca.DM(sol.x[k])
    for j in range(1, 4):
        x = step(x, sol.u[k], pr.p, h / 3)[0]
        assert np.allclose(sol.state(sol.t[k] + j * h / 3), np.array(x).ravel(), atol=1e-12)
    assert np.allclose(sol.state(sol.t), sol.x, atol=1e-9)
    assert np.allclose(sol.control(sol.t[:-1] + 1e-9), sol.u)


@pytest.mark.parametrize("scheme", ["legendre", "radau"])
def test_collocation_dense_state_is_the_polynomial(scheme):
    """The interpolant satisfies x'(t_kj) = f(x(t_kj), u_k) at the collocation points."""
    pr = forced_pendulum()
    sol = ocp.solve(pr, method="collocation", intervals=8, degree=3, scheme=scheme,
                    ipopt={"tol": 1e-12}, verify=False)
    tab = ocp.collocation_scheme(3, scheme)
    k, h = 2, sol.t[3] - sol.t[2]
    for tau in tab.tau:
        tj, eps = sol.t[k] + tau * h, 1e-6
        slope = (sol.state(tj - eps) - sol.state(tj + eps if tau < 1 else tj)) / (
            -2 * eps if tau < 1 else -eps)
        f = np.array(pr.dynamics(sol.state(tj), sol.u[k], pr.p)).ravel()
        assert np.allclose(slope, f, atol=1e-5)
    assert np.allclose(sol.state(sol.t), sol.x, atol=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_solution_fields_and_json(method):
    import json

    sol = ocp.solve(min_time_double_integrator(1.0), method=method, intervals=10)
    assert sol.t.shape == (11,) and sol.x.shape == (11, 2) and sol.u.shape == (10, 1)
    assert sol.costate.shape == (10, 2)
    for key in ("iterations", "t_build", "t_solve", "t_eval"):
        assert key in sol.stats
    assert sol.stats["t_build"] > 0 and sol.stats["t_eval"] > 0
    assert set(sol.verification) >= {"max_defect", "max_defect_global", "terminal_violation"}
    data = json.loads(json.dumps(sol.to_dict(), allow_nan=False))
    assert data["status"] == "solved" and len(data["mesh"]) == 10


def test_path_constraint_enforced_at_collocation_points():
    """Min-time double integrator with a speed limit v <= 0.5 written as a path constraint."""
    base = min_time_double_integrator(1.0)
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 0)
    path = ca.Function("g", [x, u, p], [x[1]])
    problem = ocp.OCP(base.dynamics, (0.1, 10.0), u_lb=-1, u_ub=1, x0_lb=base.x0_lb,
                      x0_ub=base.x0_ub, xf_lb=base.xf_lb, xf_ub=base.xf_ub, path=path,
                      g_ub=0.5, mayer=base.mayer, tf_guess=3.0)
    sol = ocp.solve(problem, method="collocation", intervals=20, degree=3)
    assert sol.success
    dense = sol.state(np.linspace(0, sol.tf, 400))
    assert np.max(dense[:, 1]) <= 0.5 + 1e-6
    # accelerate 0.5 s, cruise, brake 0.5 s: tf = 1/0.5 + 0.5 = 2.5
    assert abs(sol.tf - 2.5) < 1e-3


@pytest.mark.parametrize("method", METHODS)
def test_unexpanded_kernel_gives_the_same_solution(method):
    problem = min_time_double_integrator(1.0)
    expanded = ocp.solve(problem, method=method, intervals=10, verify=False)
    plain = ocp.solve(problem, method=method, intervals=10, expand=False, verify=False)
    assert plain.success and abs(plain.tf - expanded.tf) < 1e-7


def test_numeric_call_equals_the_ordinary_call():
    """ocp.numeric (Function.buffer) gives the ordinary call's values, fresh on every call."""
    from fluid_ocp.ocp.numeric import numeric

    x, u, A = ca.SX.sym("x", 3), ca.SX.sym("u", 2), ca.SX.sym("A", 2, 3)
    f = ca.Function("f", [x, u, A], [ca.vertcat(ca.sin(x[0]) * u[1], ca.mtimes(A, x) + u, x[2] ** 3)])
    g = numeric(f)
    rng = np.random.default_rng(3)
    first = None
    for _ in range(5):
        args = rng.normal(size=3), rng.normal(size=2), rng.normal(size=(2, 3))
        value = g(*args)
        np.testing.assert_allclose(value, np.array(f(*args)).ravel(), rtol=0, atol=1e-15)
        first = value if first is None else first
    assert not np.allclose(first, value)          # a copy, not the buffer itself
    # a structurally sparse output cannot live in a dense buffer: the ordinary call is used
    sparse = ca.Function("s", [x], [ca.vertcat(x[0], ca.SX(1, 1), x[1] * x[2])])
    assert not sparse.sparsity_out(0).is_dense()
    np.testing.assert_allclose(numeric(sparse)([1.0, 2.0, 3.0]), [1.0, 0.0, 6.0])
    with pytest.raises(TypeError):
        g(np.zeros(3))


def test_fixed_step_guess_is_classical_rk4():
    # x' = (x, t) with u = 1: x1' = x1 + u, x2' = t; RK4 integrates x2 exactly (t^2 / 2) and x1
    # with its closed-form amplification factor
    x, u, p, t = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 0), ca.SX.sym("t")
    f = ca.Function("f", [x, u, p, t], [ca.vertcat(x[0] + u, t)])
    pr = OCP(f, 2.0, u_lb=-1.0, u_ub=1.0, x0_lb=[0.0, 0.0], x0_ub=[0.0, 0.0], name="rk4-check")
    g = simulate_guess(pr, lambda s: [1.0], tf=2.0, steps=40)
    h = 2.0 / 40
    R = 1 + h + h**2 / 2 + h**3 / 6 + h**4 / 24
    end = g.state(2.0)[0]
    assert end[0] == pytest.approx(R**40 - 1.0, abs=1e-12)             # x1 = e^t - 1 under RK4
    assert end[1] == pytest.approx(2.0, abs=1e-12)                      # t^2 / 2 at t = 2
    adaptive = simulate_guess(pr, lambda s: [1.0], tf=2.0)
    assert np.abs(g.state([0.5, 1.3]) - adaptive.state([0.5, 1.3])).max() < 2e-3   # linear between steps


@pytest.mark.parametrize("value, setting", [("", None), ("1", True), (" Yes ", True), ("on", True),
                                            ("0", False), ("off", False), ("NO", False), ("junk", None)])
def test_ocp_compile_is_read_in_one_place(monkeypatch, value, setting):
    from fluid_ocp.ocp.transcriptions.base import compile_setting, default_compile
    from fluid_ocp.problems.solve import search_compile

    monkeypatch.setenv("OCP_COMPILE", value)
    assert compile_setting() is setting
    assert default_compile() is (setting is True)                 # single solves: off unless on
    assert search_compile(None) is (setting is not False)         # searches: on unless off
    assert search_compile(False) is False and search_compile(True) is True
