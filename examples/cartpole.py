"""A cart-pole swing-up with polynomial controls (collocation controls of degree > 0).

A pole hinged on a cart starts hanging down at rest; a horizontal force u on the cart must
bring the pole upright over the cart moved by d = 1, at rest, in T = 2, with least effort
int u^2 dt (the problem and its numbers are those of M. Kelly, "An introduction to trajectory
optimization", SIAM Review 59(4), 2017: cart 1 kg, pole 0.3 kg and 0.5 m, |u| <= 20 N, the cart
within |x| <= 2 m).

Collocation of degree 3 with `controls="polynomial"` keeps a control value at each of the three
collocation points of an interval: the control is a polynomial of degree 2 there, as smooth as
the optimal force, where piecewise-constant controls converge only as h^2. The script solves
both on coarse and fine grids against a fine polynomial reference.

    python examples/cartpole.py
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from fluid_ocp import ocp


def cartpole(m1=1.0, m2=0.3, length=0.5, g=9.81, d=1.0, T=2.0, u_max=20.0, x_max=2.0) -> ocp.OCP:
    """Swing-up: states (cart, angle, their speeds; angle 0 hanging down), control the force."""
    x, u, p = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("p", 0)   # p: no parameters
    angle, v, w = x[1], x[2], x[3]
    s, c = ca.sin(angle), ca.cos(angle)
    cart_acc = (length * m2 * s * w**2 + u + m2 * g * c * s) / (m1 + m2 * (1 - c**2))
    pole_acc = -(length * m2 * c * s * w**2 + u * c + (m1 + m2) * g * s) / (length * (m1 + m2 * (1 - c**2)))
    dynamics = ca.Function("f", [x, u, p], [ca.vertcat(v, w, cart_acc, pole_acc)])
    inf = np.inf                                  # the angle and the speeds are free
    return ocp.OCP(dynamics, T, x_lb=[-x_max, -inf, -inf, -inf], x_ub=[x_max, inf, inf, inf],
                   u_lb=-u_max, u_ub=u_max, x0_lb=[0, 0, 0, 0], x0_ub=[0, 0, 0, 0],
                   xf_lb=[d, math.pi, 0, 0], xf_ub=[d, math.pi, 0, 0],
                   lagrange=ca.Function("L", [x, u, p], [u**2]), name="cart-pole",
                   state_names=["cart", "angle", "cart_speed", "pole_speed"],
                   control_names=["force"])


def solve(problem, intervals: int, controls: str) -> ocp.Solution:
    return ocp.solve(problem, intervals, method="collocation", degree=3, controls=controls)


def main(grids=(10, 20, 40), reference: int = 80) -> dict:
    problem = cartpole()
    best = solve(problem, reference, "polynomial")
    print(f"reference: polynomial controls, N = {reference}: J = {best.objective:.8f}")
    print(f"{'N':>4} {'controls':<11} {'status':<8} {'J':>12} {'J - J_ref':>10} {'max defect':>10}")
    results = {}
    for n in grids:
        for controls in ("constant", "polynomial"):
            sol = solve(problem, n, controls)
            results[(n, controls)] = sol
            print(f"{n:>4} {controls:<11} {sol.status:<8} {sol.objective:>12.8f} "
                  f"{sol.objective - best.objective:>10.2e} {sol.verification['max_defect']:>10.1e}")
    # inside one interval the polynomial control moves; the constant one does not
    sol = results[(grids[-1], "polynomial")]
    k = len(sol.t) // 3
    inside = np.linspace(sol.t[k], sol.t[k + 1], 5)[1:-1]
    print(f"force inside interval {k} ({sol.t[k]:.3f} to {sol.t[k + 1]:.3f}):",
          np.array2string(sol.control("force", at=inside), precision=4))
    return {"reference": best, "solutions": results, "inside": sol.control("force", at=inside)}


if __name__ == "__main__":
    main()
