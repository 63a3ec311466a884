"""Polynomial controls in collocation (discontinuous or continuous), and states and controls by name."""
import casadi as ca
import numpy as np
import pytest

from fluid_ocp import ocp
from ocp_cases import bryson_denham

#: IPOPT relaxes bounds by bound_relax_factor = 1e-8: x <= l + 1e-8 lowers J* = 4/(9 l) by
#: 4/(9 l^2) * 1e-8 = 3.6e-7, the floor of every error below.
RELAXATION = 4.0 / (9.0 * (1.0 / 9.0) ** 2) * 1e-8


def _bryson_denham_error(intervals, degree, controls):
    sol = ocp.solve(bryson_denham(), method="collocation", intervals=intervals, degree=degree,
                    controls=controls, verify=False)
    assert sol.status == "solved"
    return abs(sol.objective - 4.0)


@pytest.mark.parametrize("controls", ["polynomial", "continuous"])
@pytest.mark.parametrize("intervals", [6, 12, 24])
def test_bryson_denham_is_exact_with_cubic_states_and_polynomial_controls(intervals, controls):
    """N a multiple of 3 puts the arc junctions (t = 1/3, 2/3) on nodes; on each arc x is
    cubic and u linear (and u* is continuous, 0 at the junctions), which degree-3 collocation
    with polynomial controls, continuous or not, represents."""
    assert _bryson_denham_error(intervals, 3, controls) < 1.1 * RELAXATION


def _node_jumps(sol):
    """|u(t_k+) - u(t_k-)| at the inner nodes, from the control polynomials on either side."""
    t, eps = sol.t[1:-1], 1e-12
    return np.max(np.abs(sol.control(t + eps) - sol.control(t - eps)))


@pytest.mark.parametrize("controls, continuous", [("continuous", True), ("polynomial", False)])
def test_continuous_controls_do_not_jump_at_the_nodes(controls, continuous):
    """Bryson-Denham at N = 12, degree 3: the continuous option's polynomials meet at every
    node to 1e-9 (|u'| <= 18 moves u by 4e-11 over the 2e-12 probe); the discontinuous
    option's jump there by 2e-5."""
    sol = ocp.solve(bryson_denham(), method="collocation", intervals=12, degree=3,
                    controls=controls, verify=False)
    assert sol.status == "solved"
    assert (_node_jumps(sol) < 1e-9) == continuous


def test_continuous_controls_need_a_polynomial_of_degree_one_at_least():
    with pytest.raises(ValueError, match="degree >= 2"):
        ocp.solve(bryson_denham(), method="collocation", intervals=4, degree=1, controls="continuous")


@pytest.mark.parametrize("intervals", [6, 12, 24])
def test_bryson_denham_with_constant_controls_is_a_staircase(intervals):
    """The same grids with one control per interval: J - 4 = O(h^2), 0.31 at N = 6."""
    assert _bryson_denham_error(intervals, 3, "constant") > 0.5 * (6.0 / intervals) ** 2 * 0.3


@pytest.mark.parametrize("controls, low, high", [("polynomial", 2.9, 3.6), ("continuous", 2.9, 3.6),
                                                 ("constant", 1.95, 2.25)])
def test_bryson_denham_convergence_order(controls, low, high):
    """Degree 2 (quadratic states, cannot hold the cubic): polynomial controls, continuous
    or not, converge at the order of the collocation (2d - 1 = 3 on these arcs), constant
    controls at 2."""
    grid = [6, 12, 24, 48]
    errors = np.array([_bryson_denham_error(n, 2, controls) for n in grid]) - RELAXATION
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > low) & (orders < high)), orders


def _lq():
    """x' = u, x(0) = 1, min 1/2 int_0^1 x^2 + u^2: J* = tanh(1)/2, u*(t) = -sinh(1-t)/cosh(1)."""
    x, u, p = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    return ocp.OCP(ca.Function("f", [x, u, p], [u]), 1.0, x0_lb=[1], x0_ub=[1],
                   lagrange=ca.Function("L", [x, u, p], [0.5 * (x**2 + u**2)]),
                   state_names=["position"], control_names=["speed"])


def test_polynomial_controls_make_the_smooth_lq_objective_exact():
    """J at N = 4 is within 1e-8 of tanh(1)/2; constant controls miss it by 1.5e-3."""
    sol = ocp.solve(_lq(), method="collocation", intervals=4, degree=3, controls="polynomial")
    assert abs(sol.objective - 0.5 * np.tanh(1.0)) < 1e-8


def test_polynomial_control_converges_to_the_optimal_control_at_third_order():
    """The degree-2 control polynomial (d = 3) approximates u* to O(h^3) everywhere."""
    t = np.linspace(0.0, 1.0, 1001)
    exact = -np.sinh(1.0 - t) / np.cosh(1.0)
    errors = []
    for n in (4, 8, 16):
        sol = ocp.solve(_lq(), method="collocation", intervals=n, degree=3, controls="polynomial")
        errors.append(np.max(np.abs(sol.control(t)[:, 0] - exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 2.8) & (orders < 3.2)), orders


def test_verification_resimulates_the_control_polynomial():
    """The independent re-simulation uses the polynomial, not a zero-order hold of it."""
    sol = ocp.solve(_lq(), method="collocation", intervals=4, degree=3, controls="polynomial")
    assert sol.verification["max_defect"] < 1e-9


def test_unknown_control_parametrization_is_rejected():
    with pytest.raises(ValueError, match="controls must be one of"):
        ocp.solve(_lq(), method="collocation", intervals=4, controls="spline")


@pytest.mark.parametrize("method", ["multiple-shooting", "collocation"])
def test_states_and_controls_by_name(method):
    sol = ocp.solve(_lq(), method=method, intervals=8)
    assert np.allclose(sol.state("position"), sol.x[:, 0], rtol=0, atol=1e-12)
    assert sol.state("position", 0.0) == pytest.approx(1.0)
    assert np.array_equal(sol.control("speed"), sol.u[:, 0])
    saved = sol.to_dict()
    assert saved["state_names"] == ["position"] and saved["control_names"] == ["speed"]
    with pytest.raises(KeyError, match="no state named 'velocity'"):
        sol.state("velocity")


def test_names_must_match_the_dimensions():
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 0)
    f = ca.Function("f", [x, u, p], [ca.vertcat(x[1], u)])
    with pytest.raises(ValueError, match="state_names must be 2 distinct names"):
        ocp.OCP(f, 1.0, state_names=["x", "x"])


def _timed(path=False):
    """x' = u + t, x(0) = 0, x(1) = 1, min int u^2: int u = 1/2, so u* = 1/2, J* = 1/4.
    With the path constraint u <= 1 - t (tight everywhere): u* = 1 - t, J* = 1/3."""
    x, u, p, t = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0), ca.SX.sym("t")
    extra = {"path": ca.Function("g", [x, u, p, t], [u - (1 - t)])} if path else {}
    return ocp.OCP(ca.Function("f", [x, u, p, t], [u + t]), 1.0, x0_lb=[0], x0_ub=[0], xf_lb=[1],
                   xf_ub=[1], lagrange=ca.Function("L", [x, u, p], [u**2]), state_names=["x"], **extra)


@pytest.mark.parametrize("method", ["multiple-shooting", "collocation"])
def test_time_argument_of_the_dynamics(method):
    sol = ocp.solve(_timed(), method=method, intervals=10)
    assert sol.status == "solved" and abs(sol.objective - 0.25) < 1e-10
    assert sol.x.shape[1] == 2 and np.allclose(sol.state("t"), sol.t, atol=1e-12)


def test_time_argument_of_a_path_constraint():
    sol = ocp.solve(_timed(path=True), method="collocation", intervals=5, controls="polynomial",
                    retry=ocp.Retry(count=0))
    t = np.linspace(0.0, 1.0, 51)
    assert sol.status == "solved" and abs(sol.objective - 1.0 / 3.0) < 1e-8
    assert np.max(np.abs(sol.control(t)[:, 0] - (1.0 - t))) < 1e-6
