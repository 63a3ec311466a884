"""Small test problems for the ocp engine (imported by tests/ocp and tests/bench; tests/conftest.py
puts this folder on sys.path)."""

import casadi as ca
import numpy as np

from fluid_ocp.ocp import OCP

METHODS = ("multiple-shooting", "collocation")


def _symbols(nx, nu, n_p=0):
    return ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("p", n_p)


def _mayer_tf(nx, n_p=0):
    x0, xf, tf, p = ca.SX.sym("x0", nx), ca.SX.sym("xf", nx), ca.SX.sym("tf"), ca.SX.sym("p", n_p)
    return ca.Function("mayer", [x0, xf, tf, p], [tf])


def double_integrator_dynamics():
    x, u, p = _symbols(2, 1)
    return ca.Function("f", [x, u, p], [ca.vertcat(x[1], u)])


def min_time_double_integrator(d=1.0, brake=1.0):
    """x'' = u, -brake <= u <= 1, rest at 0 -> rest at d, minimize tf.

    Bang-bang: u = 1 for t1 = sqrt(2 d b / (b + 1)), then u = -b for t1 / b, with b = brake:
    T* = t1 (1 + 1/b) = 2 sqrt(d) for b = 1 (switch at T*/2), sqrt(3 d) for b = 2 (at 2 T*/3).
    """
    return OCP(double_integrator_dynamics(), (0.1, 10.0), u_lb=-brake, u_ub=1,
               x0_lb=[0, 0], x0_ub=[0, 0], xf_lb=[d, 0], xf_ub=[d, 0],
               mayer=_mayer_tf(2), tf_guess=1.5 * np.sqrt(d), name="min-time-di")


def bryson_denham(ell=1.0 / 9.0):
    """x'' = u, x(0)=x(1)=0, v(0)=1, v(1)=-1, x <= ell, J = 1/2 int u^2."""
    x, u, p = _symbols(2, 1)
    lagrange = ca.Function("L", [x, u, p], [0.5 * u**2])
    return OCP(double_integrator_dynamics(), 1.0, x_ub=[ell, np.inf],
               x0_lb=[0, 1], x0_ub=[0, 1], xf_lb=[0, -1], xf_ub=[0, -1],
               lagrange=lagrange, name="bryson-denham")


def brachistochrone(g=1.0, target=(np.pi, 2.0)):
    """x' = v sin(th), y' = v cos(th) (y down), v' = g cos(th); min tf to `target`."""
    x, u, p = _symbols(3, 1)
    f = ca.Function("f", [x, u, p], [ca.vertcat(x[2] * ca.sin(u), x[2] * ca.cos(u), g * ca.cos(u))])
    return OCP(f, (0.5, 10.0), u_lb=0.0, u_ub=np.pi, x0_lb=[0, 0, 0], x0_ub=[0, 0, 0],
               xf_lb=[target[0], target[1], -np.inf], xf_ub=[target[0], target[1], np.inf],
               mayer=_mayer_tf(3), tf_guess=3.0, name="brachistochrone")


def forced_pendulum(T=4.0, u=0.5):
    """Pendulum with the control fixed by its bounds: a pure simulation, J = int x1^2."""
    x, uu, p = _symbols(2, 1)
    f = ca.Function("f", [x, uu, p], [ca.vertcat(x[1], -ca.sin(x[0]) + uu)])
    lagrange = ca.Function("L", [x, uu, p], [x[0] ** 2])
    return OCP(f, T, u_lb=u, u_ub=u, x0_lb=[1, 0], x0_ub=[1, 0], lagrange=lagrange, name="pendulum")


def linear_quadratic(T=1.0):
    """x' = u, x(0) = 1, J = 1/2 int (x^2 + u^2), x(T) free.

    x = cosh(T-t)/cosh(T), costate lambda = sinh(T-t)/cosh(T), u = -lambda.
    """
    x, u, p = _symbols(1, 1)
    f = ca.Function("f", [x, u, p], [u])
    lagrange = ca.Function("L", [x, u, p], [0.5 * (x**2 + u**2)])
    return OCP(f, T, x0_lb=1.0, x0_ub=1.0, lagrange=lagrange, name="lq")



def linear_quadratic_coupled(ratio=0.5):
    """:func:`linear_quadratic` with the boundary row x(T) = ratio x(0), coupling both ends."""
    pr = linear_quadratic()
    x0, xf, tf, p = ca.SX.sym("x0"), ca.SX.sym("xf"), ca.SX.sym("tf"), ca.SX.sym("p", 0)
    coupled = ca.Function("boundary", [x0, xf, tf, p], [xf - ratio * x0])
    return OCP(pr.dynamics, 1.0, x0_lb=1.0, x0_ub=1.0, lagrange=pr.lagrange,
               boundary=coupled, r_lb=0.0, r_ub=0.0, name="lq-coupled")

def lq_costate(t, T=1.0):
    return np.sinh(T - t) / np.cosh(T)


def lq_state(t, T=1.0):
    return np.cosh(T - t) / np.cosh(T)


def stiff_tracking(k=10.0, T=2.0):
    """x' = -k (x^3 - u) ... a stiff-ish nonlinear relaxation, J = int (x-1)^2 + 0.1 u^2."""
    x, u, p = _symbols(1, 1)
    f = ca.Function("f", [x, u, p], [-k * (x**3 - u)])
    lagrange = ca.Function("L", [x, u, p], [(x - 1) ** 2 + 0.1 * u**2])
    return OCP(f, T, x0_lb=1.5, x0_ub=1.5, u_lb=-2, u_ub=2, lagrange=lagrange, name="stiff")



def _sliding_start(problem):
    """The brachistochrone's start: the default straight line is singular for shooting (v = 0
    everywhere), so slide with a constant control."""
    from fluid_ocp import ocp

    return ocp.simulate_guess(problem, lambda t: [0.8], tf=3.0)


#: the engine's known-optima problems: name -> (problem factory, start from the problem or None)
KNOWN_OPTIMA = {
    "min-time-di": (min_time_double_integrator, None),
    "bryson-denham": (bryson_denham, None),
    "brachistochrone": (brachistochrone, _sliding_start),
}


def known_case(name):
    """(problem, start or None) of :data:`KNOWN_OPTIMA`'s entry `name`."""
    make, start = KNOWN_OPTIMA[name]
    problem = make()
    return problem, None if start is None else start(problem)
