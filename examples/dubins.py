"""A Dubins car in minimum time: one start can stop at a local optimum.

A car drives at unit speed and turns at a rate |omega| <= 1 (turning radius 1):

    x' = cos(theta),  y' = sin(theta),  theta' = omega.

From the origin heading east it must reach (0, 2) heading west: a U-turn into the lane two
units to the left. The shortest path is the left half circle of radius 1, T* = pi. But the
problem has other local optima, and a local solver ends in whichever basin its start lies in:
a start turning left finds pi, a start turning right ends on a long right-hand loop, and the
engine's default start (the straight line between the end points) on a third optimum. The
global search (`fluid_ocp.ocp.search.strategy.search`) screens many starts, hops and polishes,
and finds the half circle, saying how sure it is (see the docs' "How sure an answer is").

    python examples/dubins.py
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from fluid_ocp import ocp
from fluid_ocp.ocp.search.strategy import Search, search

TARGET = (0.0, 2.0, math.pi)     # (x, y, theta) at the end
INTERVALS = 40


def dubins(target=TARGET) -> ocp.OCP:
    """The minimum-time Dubins car from the origin heading east to `target`."""
    x, u, p = ca.SX.sym("x", 3), ca.SX.sym("u"), ca.SX.sym("p", 0)   # p: no parameters
    dynamics = ca.Function("f", [x, u, p], [ca.vertcat(ca.cos(x[2]), ca.sin(x[2]), u)])
    x0, xf, tf = ca.SX.sym("x0", 3), ca.SX.sym("xf", 3), ca.SX.sym("tf")
    return ocp.OCP(dynamics, (0.1, 20.0), u_lb=-1, u_ub=1,
                   x0_lb=[0, 0, 0], x0_ub=[0, 0, 0], xf_lb=list(target), xf_ub=list(target),
                   mayer=ca.Function("T", [x0, xf, tf, p], [tf]), name="dubins",
                   state_names=["x", "y", "theta"], control_names=["omega"])


def turning(problem: ocp.OCP, rate: float, horizon: float) -> ocp.Guess:
    """A start: the car simulated with a constant turn rate over `horizon`."""
    return ocp.simulate_guess(problem, lambda t: np.full((np.size(t), 1), rate), tf=horizon)


def random_start(problem: ocp.OCP, i: int) -> ocp.Guess:
    """The search's i-th start: a random constant turn rate and horizon, seeded by i only."""
    rng = np.random.default_rng(i)
    return turning(problem, rng.uniform(-1.0, 1.0), rng.uniform(2.0, 12.0))


#: a small search for a small problem (the fluid transfers use the defaults of Search())
SEARCH = Search(min_starts=16, max_starts=48, batch=8, hops=2, hop_heads=2, polish=2, finish=1,
                first_passes=1, max_passes=2, switches=None)


def main() -> dict:
    problem = dubins()
    single = {
        "left turn": ocp.solve(problem, INTERVALS, guess=turning(problem, 0.6, 3.0)),
        "right turn": ocp.solve(problem, INTERVALS, guess=turning(problem, -0.6, 8.0)),
        "default guess": ocp.solve(problem, INTERVALS),
    }
    for name, sol in single.items():
        print(f"one start, {name:<13}: {sol.status:<10} T = {sol.tf:.6f}")
    found = search(lambda: problem, random_start, mesh=INTERVALS, config=SEARCH)
    ms = found.multistart
    print(f"the search            : {found.status:<10} T = {found.tf:.6f}  (pi = {math.pi:.6f})")
    print(f"  {ms['starts']} starts; optima found: "
          + ", ".join(f"{o['objective']:.4f} x{o['count']}" for o in ms["optima"]))
    print(f"  the best reached by {ms['reached_best']} starts; estimated chance that a lower "
          f"optimum was missed: {100 * ms['missed']:.0f} % "
          f"({'confirmed' if ms['confirmed'] else 'unconfirmed'})")
    return {"single": {k: s.tf for k, s in single.items()}, "search": found.tf,
            "success": {k: s.success for k, s in single.items()} | {"search": found.success},
            "multistart": ms}


if __name__ == "__main__":
    main()
