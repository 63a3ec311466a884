"""Join a validated problem to the reduced model and the OCP engine.

Every kind shares the same pieces: the model (eq. kinem_1 with p = (p_x, p_y, K, Gamma, the
body's and the curve's numbers), so that bodies on one kind of curve share compiled kernels),
control bounds |s'| <= sdot_max, |Omega| <= Omega_max, the mass limits of the curve, and the
effort integrand s'^2 + w Omega^2. A kind only chooses its boundary conditions, path
constraint and objective.

The paper states no optimal-control problem (it proves controllability and builds holding
controls). Everything marked PROJECT'S CHOICE below is this toolbox's own formulation, not the
paper's: the objectives (minimum time; effort int s'^2 + w Omega^2 with w = 0.1; the longest
holding time with a 1e-4 effort term), the control bounds, and the holding box
|x - x*|, |y - y*| <= tol in place of the paper's exact x = x*, y = y* (why: docs/model-notes.md,
"The holding box").
"""
from __future__ import annotations

import json
import math
from collections import OrderedDict
from dataclasses import dataclass

import casadi as ca
import numpy as np

from fluid_ocp import ocp
from fluid_ocp.models.reduced import ReducedModel

from .spec import ProblemSpec
from .starts import StartSequence, horizon_estimate, plans


@dataclass(frozen=True, eq=False)
class Built:
    """A problem ready for the engine, with the default initial guess of its kind."""

    spec: ProblemSpec
    model: ReducedModel
    problem: ocp.OCP
    guess: ocp.Guess | None = None
    plans: tuple = ()               # transfers: gait plans, shortest horizon first (problems.starts)

    @property
    def p(self) -> list[float]:
        return list(self.problem.p)


# the gait plans of the problems built last in this process, by problem: planning integrates
# every gait of the library (0.6 s for transfer-circle), and a sweep's worker builds the same
# point again for every continuation solve there
PLAN_MEMO = 32
_plan_memo: "OrderedDict[str, tuple]" = OrderedDict()


def gait_plans(spec: ProblemSpec, model: ReducedModel, p, z0) -> tuple:
    """:func:`problems.starts.plans` of a transfer, remembered for the last :data:`PLAN_MEMO`
    problems (the plans depend on the problem's data, its parameter and curve objects and the
    start only, all in the key; they are immutable)."""
    key = json.dumps([spec.data, repr(spec.params), repr(spec.curve), repr(spec.shell),
                      list(map(float, z0))], sort_keys=True, default=repr)
    if key in _plan_memo:
        _plan_memo.move_to_end(key)
        return _plan_memo[key]
    found = tuple(plans(spec, model, p, np.array(z0, float)))
    _plan_memo[key] = found
    while len(_plan_memo) > PLAN_MEMO:
        _plan_memo.popitem(last=False)
    return found


def _effort(model: ReducedModel, weight: float, scale: float = 1.0) -> ca.Function:
    """PROJECT'S CHOICE: the holding effort s'^2 + w Omega^2 (the paper minimizes nothing);
    w Omega^2 alone for a fixed mass."""
    z, u, p = model.z, model.u, model.p
    sdot_sq = u[0] ** 2 if model.V1 is not None else 0.0
    return ca.Function("effort", [z, u, p], [scale * (sdot_sq + weight * u[-1] ** 2)])  # scale int s'^2 + w Omega^2


def _hold_path(model: ReducedModel, point) -> ca.Function:
    """PROJECT'S CHOICE: (x - x*, y - y*), bounded by the holding box +-tol (paper: exactly 0)."""
    z, u, p = model.z, model.u, model.p
    return ca.Function("hold", [z, u, p], [z[:2] - ca.DM(point)])


def _time(model: ReducedModel, sign: float) -> ca.Function:
    """PROJECT'S CHOICE: the final time, minimized (sign 1) or maximized (sign -1)."""
    z0, zf, tf, p = ca.SX.sym("z0", model.nz), ca.SX.sym("zf", model.nz), ca.SX.sym("tf"), model.p
    return ca.Function("final_time", [z0, zf, tf, p], [sign * tf])


def _free_or(value, default):
    """(lb, ub) of a start component: fixed at a number, free when "free"."""
    value = default if value is None else value
    return (-math.inf, math.inf) if value == "free" else (float(value), float(value))


def build(spec: ProblemSpec) -> Built:
    """The OCP of a problem spec: states z = (x, y, alpha, s), controls (s', Omega); for a
    fixed mass (Theorem 1) states (x, y, alpha) and the one control Omega."""
    model = ReducedModel(spec.params, spec.curve)
    moving = spec.curve.moving
    bounds, start, solver = spec.bounds, spec.start, spec.solver
    p = model.parameters(spec.level_set(), spec.params.Gamma)
    # PROJECT'S CHOICE: control bounds
    u_max = np.array([bounds["sdot_max"], bounds["Omega_max"]] if moving else [bounds["Omega_max"]])
    s_lb, s_ub = ([spec.curve.s_min], [spec.curve.s_max]) if moving else ([], [])
    x_lb = [-math.inf, -math.inf, -math.inf, *s_lb]
    x_ub = [math.inf, math.inf, math.inf, *s_ub]
    free_end = [-math.inf] * (model.nz - 2), [math.inf] * (model.nz - 2)
    # the model's names (x, y, alpha, s | sdot, Omega; a fixed mass has no s, no sdot), so that
    # sol.state("x") and sol.control("Omega") work on every solve of a named problem
    common = dict(dynamics=model.f, p=p, u_lb=-u_max, u_ub=u_max, x_lb=x_lb, x_ub=x_ub, name=spec.name,
                  state_names=model.state_names, control_names=model.control_names)

    if spec.kind == "transfer":
        tol = spec.target.get("tolerance", 0.0)
        target = np.array([spec.target["x"], spec.target["y"]])
        a0, s0 = _free_or(start.get("alpha"), 0.0), _free_or(start.get("s"), 0.0)
        x0 = [start.get("x", 0.0), start.get("y", 0.0)]
        z0 = [*x0, *(v[0] if math.isfinite(v[0]) else 0.0 for v in (a0, s0))]
        # gait plans need a moving mass (a fixed one keeps the gaits of gait_controls)
        found = gait_plans(spec, model, p, z0) if spec.curve.moving else ()
        tf_bounds = (solver["tf_min"], solver["tf_max"])
        problem = ocp.OCP(
            **common, tf=tf_bounds,
            tf_guess=(horizon_estimate(found, _inside(tf_bounds))
                      or _transfer_time_guess(spec, target)),
            x0_lb=[*x0, a0[0], s0[0]][:model.nz], x0_ub=[*x0, a0[1], s0[1]][:model.nz],
            xf_lb=[*(target - tol), *free_end[0]], xf_ub=[*(target + tol), *free_end[1]],
            mayer=_time(model, 1.0))
    else:
        hold = spec.hold
        point = list(map(float, hold["point"]))
        tol = hold["tolerance"]
        a0, s0 = _free_or(start.get("alpha"), "free"), _free_or(start.get("s"), "free")
        weight = hold["weight"]
        if spec.kind == "hold":
            extra = dict(tf=float(hold["horizon"]), lagrange=_effort(model, weight))
        else:  # PROJECT'S CHOICE hold-longest: maximise the horizon; a small effort term keeps controls regular
            horizon_max = float(hold["horizon_max"])
            extra = dict(tf=(max(solver["tf_min"], 1e-3), horizon_max), tf_guess=0.5 * horizon_max,
                         mayer=_time(model, -1.0), lagrange=_effort(model, weight, scale=1e-4))
        problem = ocp.OCP(
            **common, **extra, path=_hold_path(model, point), g_lb=[-tol, -tol], g_ub=[tol, tol],
            x0_lb=[*point, a0[0], s0[0]][:model.nz], x0_ub=[*point, a0[1], s0[1]][:model.nz])
        return Built(spec, model, problem, _hold_guess(spec, problem, point))
    return Built(spec, model, problem, plans=found)


def _inside(bounds) -> tuple[float, float]:
    """Bounds shrunk by 1 % of their span: a tf guess must lie strictly inside."""
    lo, hi = bounds
    return lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo)


def _hold_guess(spec: ProblemSpec, problem: ocp.OCP, point) -> ocp.Guess:
    """The body at the point, the mass still and away from the slider's centre.

    On a slider through the centre, rho = 0 is singular for holding (eq. phi_eq1 reads
    m rho psi' = r cos psi + sigma cos phi_0), so the guess puts the mass at 0.6 s_max.
    """
    s_guess = 0.6 * spec.curve.s_max if math.isfinite(spec.curve.s_max) else 0.0
    lo, hi = problem.x0_bounds()
    z = np.array([point[0], point[1], 0.0, s_guess])[:len(lo)]
    z = np.where(lo == hi, lo, z)
    nu = len(problem.u_lb)
    return ocp.Guess(lambda t: np.tile(z, (np.size(t), 1)),
                     lambda t: np.zeros((np.size(t), nu)), problem.tf_initial)


def _transfer_time_guess(spec: ProblemSpec, target) -> float:
    """A fallback guess of the transfer time (when no gait plan reaches the target): distance
    over a nominal swimming speed, inside the bounds.

    The nominal speed is what one revolution of the mass can shift the body: m r0 / (M + m + m_r)
    per period 2 pi / sdot_max, i.e. a speed of order m r0 sdot_max / (2 pi a1). The guess only
    seeds the solver; multistart and continuation do the real search.
    """
    prm, solver = spec.params, spec.solver
    lo, hi = solver["tf_min"], solver["tf_max"]
    if not spec.curve.moving:            # the rotor alone: no swimming speed to estimate
        return float(lo + 0.3 * (hi - lo))
    reach = getattr(spec.curve, "radius", None) or getattr(spec.curve, "s_max", None) or 0.3
    speed = prm.m * reach * spec.bounds["sdot_max"] / (2 * math.pi * min(prm.a1, prm.a2))
    guess = float(np.hypot(*target)) / max(speed, 1e-9)
    return float(np.clip(guess, lo + 0.05 * (hi - lo), lo + 0.6 * (hi - lo)))


def gait_builders(built: Built, count: int | None = None) -> list:
    """Multistart builders ``(problem, rng) -> Guess`` (simulated only when called).

    With `count`: the first `count` starts of :func:`start_sequence` (the gait plans; a fixed
    mass: the rotor gaits of :func:`gait_controls`). Without: the simple gaits of
    :func:`gait_controls` at the problem's horizon guess.
    """
    if count is not None and built.plans:
        seq = start_sequence(built)
        return [lambda pr, rng, i=i: seq(pr, i) for i in range(count)]
    problem = built.problem
    x0 = np.where(np.isfinite(problem.x0_lb), problem.x0_lb, 0.0)
    builders = [lambda pr, rng, c=c: ocp.guess.simulate_guess(pr, c, tf=problem.tf_initial, x0=x0)
                for c in gait_controls(built)]
    return builders if count is None else builders[:count]


def start_sequence(built: Built) -> StartSequence:
    """Gait plans, then seeded starts, of a transfer (:class:`problems.starts.StartSequence`)."""
    return StartSequence(list(built.plans), built.spec, built.spec.solver["seed"],
                         built.problem.tf_initial)


def gait_controls(built: Built) -> list:
    """Physics-based guesses: periodic gaits u(t) = (s'(t), Omega(t)).

    Circle: the mass circling at +-sdot_max with the rotor at +-Omega_max or still (6 gaits).
    Slider: the mass oscillating over its full stroke, s = s_max sin(w t), with the rotor at
    +-Omega_max or still (3 gaits, two phases each).
    Fixed mass: u(t) = (Omega(t),), the rotor at +-Omega_max, and square waves of +-Omega_max
    with 2 and 4 periods over the guessed horizon, both phases (6 gaits).
    """
    spec = built.spec
    Om = spec.bounds["Omega_max"]
    if not spec.curve.moving:
        w = [2 * math.pi * k / built.problem.tf_initial for k in (2, 4)]
        return ([lambda t, d=d: [d * Om] for d in (1.0, -1.0)]
                + [lambda t, d=d, wk=wk: [d * Om * math.copysign(1.0, math.sin(wk * t))]
                   for wk in w for d in (1.0, -1.0)])
    sdot = spec.bounds["sdot_max"]
    controls = []
    if math.isfinite(spec.curve.s_max):
        w = sdot / spec.curve.s_max
        for phase in (1.0, -1.0):
            for rotor in (Om, -Om, 0.0):
                controls.append(lambda t, ph=phase, r=rotor: [ph * sdot * math.cos(w * t), r])
    else:
        for direction in (1.0, -1.0):
            for rotor in (Om, -Om, 0.0):
                controls.append(lambda t, d=direction, r=rotor: [d * sdot, r])
    return controls
