"""Physics-based starts of a transfer: plans built from the gait library (models.gaits).

A plan turns the body with the rotor at its bound until a gait's net motion points at the
target, then swims with that gait for distance / speed. Every gait of the library and its
mirror image gives one plan; plans are ranked by their horizon, and the shortest horizon is
the transfer-time estimate. The starts take the plans in a diversity-first order
(:func:`diverse_order`: one plan of each gait family and sign variant before a second one).
Spins (the rotor at its bound, the mass at a constant speed; closed curves only) come after the
first SPIN_AFTER plans. After the plans come seeded constant-control starts (random
levels of s' and Omega with per-interval noise and random horizons), an endless sequence so
that a longer search budget simply runs more of them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fluid_ocp import ocp
from fluid_ocp.models.gaits import Gait, NetMotion, library, mirror, mirror_sign, net_motion
from fluid_ocp.ocp.numeric import numeric

__all__ = ["Plan", "plans", "horizon_estimate", "StartSequence", "gait_periods", "diverse_order"]

PLAN_RTOL = 1e-7          # the library only ranks plans; the solver does the accurate work
MAX_PERIODS = 400         # a gait slower than distance / 400 periods is not a plan
NEAR = 2.0                # diverse_order: plans up to NEAR x the shortest horizon come first
# a start's simulation: fixed RK4 steps (ocp.guess.simulate_guess(steps=...)), STEPS_PER_PERIOD
# per gait period, at least MIN_STEPS and at most MAX_STEPS (a start is a start: DOP853 spent
# up to 3.8 s on one fast gait of transfer-circle, the fixed steps 0.02 s)
STEPS_PER_PERIOD = 16
MIN_STEPS = 400
MAX_STEPS = 4000
# seeded starts: horizons SEEDED_HORIZON x the plans' estimate x exp(U(-0.4, 0.9)); the
# estimate (turn, then swim with one gait) is 1.7-2x the optima found, and the seeded starts
# land closer with shorter horizons: median screened objective of 100 seeded starts (N = 50),
# factor 1 -> 0.5: transfer-circle 7.76 -> 5.32, transfer-slider 9.23 -> 6.77, transfer-gamma0
# 15.3 -> 10.2 (0.35: 5.23, 6.76, 9.35)
SEEDED_HORIZON = 0.4
# spins (closed curves): the rotor at +-Omega_max and the mass at SPIN_SPEEDS x sdot_max, for
# SPIN_HORIZONS x the estimate, after the first SPIN_AFTER plans. transfer-gamma0's best basin
# (the rotor at its bound throughout, the mass on a singular arc) was reached by 2 of 1000
# plans and seeded starts; of 48 spins (6 speeds, 2 rotor signs, 4 horizons) one reached it,
# s' = 0.25 sdot_max, Omega = -Omega_max, 0.7 x the estimate; with these 8 the default solve
# of transfer-gamma0 went from 8.04918 to 8.03287 (python benchmarks/optimality.py)
SPIN_SPEEDS = (0.25, -0.25, 0.75, -0.75)
SPIN_HORIZONS = (0.7,)
SPIN_AFTER = 16
# switched spins (closed curves), after the spins: the mass slow (SWITCH_SPEEDS x sdot_max) and
# the rotor at one bound, then at the other from SWITCH_AT of the horizon (SWITCH_HORIZONS x the
# estimate). At Gamma = 0 a transfer's optima have the rotor bang-bang (it enters the dynamics
# linearly) with the mass on a singular arc; the constant spins above have no switch, and on the
# generated family the best basin of family-14 (a rotor switch near mid-horizon, s' = -0.14
# sdot_max) was reached by 3 of 1000 starts and by 1 of these 8 (benchmarks/family_bench.py)
SWITCH_SPEEDS = (0.25, -0.25)
SWITCH_AT = 0.5
SWITCH_HORIZONS = (0.7, 1.0)


@dataclass(frozen=True)
class Plan:
    """Turn for `turn` time units with the rotor at `rotor`, then swim `periods` periods of `gait`."""

    gait: Gait
    motion: NetMotion
    turn: float
    rotor: float
    periods: float

    @property
    def horizon(self) -> float:
        return self.turn + self.periods * self.gait.period

    def control(self, t: float) -> np.ndarray:
        if t < self.turn:
            return np.array([0.0, self.rotor])
        return self.gait.control(t - self.turn)


def gait_periods(spec) -> tuple[list[float], float, float | None]:
    """Periods tried, the stroke limit of s, and the circling period (closed curves only).

    A closed curve (circle): fractions of one revolution 2 pi / sdot_max. A slider: fractions
    of the full-stroke period 4 (s_max - |s0|) / sdot_max.
    """
    sdot = spec.bounds["sdot_max"]
    if math.isfinite(spec.curve.s_max):
        s0 = spec.start.get("s", 0.0)
        stroke = spec.curve.s_max - (abs(s0) if isinstance(s0, (int, float)) else 0.0)
        full = 4 * stroke / sdot
        return [full * k for k in (0.25, 0.5, 0.75, 1.0)], stroke, None
    rev = 2 * math.pi / sdot
    return [rev * k for k in (0.125, 0.25, 0.5, 1.0, 1.5)], math.inf, rev


def _start_state(problem) -> np.ndarray:
    return np.where(np.isfinite(problem.x0_lb), problem.x0_lb, 0.0)


def plans(spec, model, p, z0) -> list[Plan]:
    """Every gait's plan for the transfer of `spec` from z0 = (x, y, alpha, s), shortest first.

    p: the model parameters (p_x, p_y, K, Gamma).
    """
    sdot, Om = spec.bounds["sdot_max"], spec.bounds["Omega_max"]
    periods, stroke, circling = gait_periods(spec)
    gaits = library(sdot, Om, periods, stroke=stroke, circling_period=circling)
    sign = mirror_sign(spec.curve)
    if sign is not None:
        gaits += [mirror(g, sign) for g in gaits]
    gaits = list(dict.fromkeys(gaits))               # drop duplicates, keep the order
    f, p = numeric(model.f), list(p)
    ix, iy, ia = (model.state_names.index(k) for k in ("x", "y", "alpha"))
    target = np.array([spec.target["x"] - z0[ix], spec.target["y"] - z0[iy]])
    V2 = model.fields(z0, p)[2]                      # the rotor's field (eq. kinem_1)
    turn_rate = float(np.asarray(V2).ravel()[ia]) * Om    # alpha' under Omega = Omega_max
    out = []
    for gait in gaits:
        try:
            motion = net_motion(f, p, gait, z0, rtol=PLAN_RTOL, atol=1e-9)
        except (RuntimeError, FloatingPointError):
            continue
        plan = _plan(gait, motion, target, float(z0[ia]), turn_rate, Om)
        if plan is not None:
            out.append(plan)
    out.sort(key=lambda pl: pl.horizon)
    return out


def _plan(gait: Gait, motion: NetMotion, target, alpha0: float, turn_rate: float, Om: float):
    """Periods to cover the distance (chords of repeated rigid motions) and the turn before."""
    dist = float(np.hypot(*target))
    d, delta = motion.displacement, motion.rotation
    if np.hypot(*d) < 1e-12:
        return None
    chord, prev, heading = np.zeros(2), 0.0, 0.0
    for n in range(1, MAX_PERIODS + 1):
        c, s = math.cos((n - 1) * delta), math.sin((n - 1) * delta)
        chord = chord + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])
        length = float(np.hypot(*chord))
        if length >= dist:
            periods = n - 1 + (dist - prev) / max(length - prev, 1e-12)
            heading = math.atan2(chord[1], chord[0])
            break
        prev = length
    else:
        return None
    # turn so that the body-frame chord points at the target
    angle = math.remainder(math.atan2(target[1], target[0]) - heading - alpha0, 2 * math.pi)
    if abs(turn_rate) < 1e-12:
        return Plan(gait, motion, 0.0, 0.0, periods) if abs(angle) < 1e-9 else None
    rotor = math.copysign(Om, angle * turn_rate)
    return Plan(gait, motion, abs(angle / turn_rate), rotor, periods)


def _sign(v: float) -> int:
    return 0 if abs(v) < 1e-12 else (1 if v > 0 else -1)


def _family(pl: Plan) -> tuple:
    """A plan's family: circling or reciprocating, and the gait period."""
    g = pl.gait
    return (abs(g.sdot[0]) > 0, round(g.period, 9))


def _signs(pl: Plan) -> tuple:
    """The signs of s' and Omega (mean if nonzero, else amplitude) and of the turn: the mirror
    images and sign variants of a family."""
    g = pl.gait
    return (_sign(g.sdot[0] or g.sdot[1]), _sign(g.Omega[0] or g.Omega[1]), _sign(pl.rotor))


def _interleave(items: list, keys) -> list:
    """Round-robin over the groups of keys[0] (groups in order of first appearance), each group
    itself interleaved by keys[1:]: the first items of the result all differ in keys[0]."""
    if not keys or len(items) < 2:
        return list(items)
    groups: dict = {}
    for it in items:
        groups.setdefault(keys[0](it), []).append(it)
    lanes = [_interleave(g, keys[1:]) for g in groups.values()]
    return [lane[r] for r in range(max(map(len, lanes))) for lane in lanes if r < len(lane)]


def diverse_order(plan_list: list[Plan], near: float = NEAR) -> list[Plan]:
    """The plans reordered so that the first ones cover different basins.

    From a list sorted by horizon: the plans whose horizon is within `near` x the shortest
    first, then the others; each part round-robin over the families (circling /
    reciprocating, gait period), and inside a family over the sign variants (s', Omega, turn
    direction: the mirror images), each in horizon order. Plans that look alike (same family,
    same signs, neighbouring phases) are far apart in the result; the shortest plan stays first.
    """
    if not plan_list:
        return []
    cut = near * plan_list[0].horizon
    keys = [_family, _signs]
    return (_interleave([pl for pl in plan_list if pl.horizon <= cut], keys)
            + _interleave([pl for pl in plan_list if pl.horizon > cut], keys))


def horizon_estimate(plan_list: list[Plan], tf_bounds) -> float | None:
    """The shortest plan's horizon inside the tf bounds (None without a plan)."""
    if not plan_list:
        return None
    lo, hi = tf_bounds
    return float(np.clip(plan_list[0].horizon, lo, hi))


class StartSequence:
    """The i-th start of a transfer: the straight line at the estimated horizon (i = 0), the
    gait plans (in :func:`diverse_order` unless `diverse` is False: then by horizon), then
    seeded constant-control starts.

    Picklable by value (a spec and a seed); ``start(problem, i)`` builds the guess from the
    problem the caller built, so parallel workers can build it themselves. Start i depends
    on (seed, i) only, never on which process runs it.
    """

    def __init__(self, plan_list: list[Plan], spec, seed: int, horizon: float, diverse: bool = True):
        self.plans = diverse_order(plan_list) if diverse else list(plan_list)
        self.sdot, self.Om = spec.bounds["sdot_max"], spec.bounds["Omega_max"]
        self.bounded = math.isfinite(spec.curve.s_max)
        self.stroke = gait_periods(spec)[1]
        self.seed, self.horizon = seed, horizon
        # spins (a closed curve only): the rotor at its bound, the mass at a constant fraction
        # of its top speed, for fractions of the estimated horizon
        self.spins = [] if self.bounded else [
            (c, om, f, None) for f in SPIN_HORIZONS for om in (1.0, -1.0) for c in SPIN_SPEEDS] + [
            (c, om, f, SWITCH_AT) for f in SWITCH_HORIZONS for om in (1.0, -1.0) for c in SWITCH_SPEEDS]

    def _kind(self, i: int) -> tuple[str, int]:
        """("line" | "plan" | "spin" | "seeded", index within its kind) of start i: the straight
        line, SPIN_AFTER plans, the spins, the other plans, then seeded starts."""
        if i == 0:
            return "line", 0
        i -= 1
        head = min(SPIN_AFTER, len(self.plans))
        if i < head:
            return "plan", i
        i -= head
        if i < len(self.spins):
            return "spin", i
        i -= len(self.spins)
        if i < len(self.plans) - head:
            return "plan", head + i
        return "seeded", i - (len(self.plans) - head)

    def describe(self, i: int) -> str:
        kind, i = self._kind(i)
        if kind == "line":
            return f"straight line, horizon {self.horizon:.3g}"
        if kind == "spin":
            c, om, f, at = self.spins[i]
            switch = "" if at is None else f", then {-om:g} Omega_max from {at:g} of it"
            return f"spin {i}: s' = {c:g} sdot_max, Omega = {om:g} Omega_max, horizon {f:g} x estimate{switch}"
        if kind == "plan":
            pl = self.plans[i]
            return f"plan {i}: turn {pl.turn:.3g}, gait T={pl.gait.period:.3g}, {pl.periods:.3g} periods"
        return f"seeded {i}"

    def __call__(self, problem, i: int) -> ocp.Guess:
        x0 = _start_state(problem)
        lo, hi = problem.tf_bounds
        kind, i = self._kind(i)
        if kind == "line":    # measured: the best start of transfer-gamma0 (8.4506 vs 8.4287)
            return ocp.guess.linear_guess(problem, tf=float(np.clip(self.horizon, lo, hi)))
        if kind == "spin":
            c, om, f, at = self.spins[i]
            tf = float(np.clip(f * self.horizon, lo, hi))
            switch = math.inf if at is None else at * tf
            return ocp.guess.simulate_guess(
                problem, lambda t: np.array([c * self.sdot, (om if t < switch else -om) * self.Om]),
                tf=tf, x0=x0, steps=MIN_STEPS)
        if kind == "plan":
            pl = self.plans[i]
            tf = float(np.clip(pl.horizon, lo, hi))
            steps = min(MAX_STEPS, max(MIN_STEPS, math.ceil(STEPS_PER_PERIOD * tf / pl.gait.period)))
            return ocp.guess.simulate_guess(problem, pl.control, tf=tf, x0=x0, steps=steps)
        rng = np.random.default_rng([self.seed, len(self.plans) + i])   # as before the spins
        return ocp.guess.simulate_guess(problem, self._seeded(rng), tf=self._seeded_tf(rng, lo, hi),
                                        x0=x0, steps=MIN_STEPS)

    def _seeded_tf(self, rng, lo, hi) -> float:
        return float(np.clip(SEEDED_HORIZON * self.horizon * math.exp(rng.uniform(-0.4, 0.9)), lo, hi))

    def _seeded(self, rng):
        """Constant s' in {+-1, +-2} sdot_max / 2 and Omega in {0, +-Omega_max / 2} with noise
        on 32 pieces; on a bounded curve s' reciprocates over the stroke instead."""
        level = np.array([rng.choice([-2, -1, 1, 2]) * self.sdot / 2, rng.choice([-1, 0, 1]) * self.Om / 2])
        noise = rng.normal(0.0, 0.25, (32, 2)) * np.array([self.sdot, self.Om])
        span = self.horizon * 2.5
        T = 4 * self.stroke / abs(level[0]) if self.bounded else math.inf
        bound = np.array([self.sdot, self.Om])

        def control(t):
            u = level + noise[min(int(32 * t / span), 31)]
            if self.bounded:
                u[0] = level[0] * (1.0 if math.cos(2 * math.pi * t / T) >= 0 else -1.0)
            return np.clip(u, -bound, bound)
        return control
