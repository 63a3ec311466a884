"""Periodic controls ("gaits") of the reduced model and their net motion per period.

A gait is a pair of square waves, each control ``mean + amplitude * sq(t / T - phase)`` with
``sq(tau) = sign(cos(2 pi tau))``: the cosine phase, so a reciprocating s' = a sq(t/T) keeps
the mass centred on its start, s in [s0 - a T/4, s0 + a T/4]. Over one period the body moves
by a rigid motion (the averaged, or net, motion of the gait): a displacement in the frame of
the body at the start and a rotation. Repeating the gait repeats that motion exactly when the
system is driftless (Gamma = 0, eq. kinem_1 with V0 = 0) and approximately otherwise.

The library here is model code only: it simulates a gait and lists gaits; planning a transfer
from them is :mod:`problems.starts`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .integrators import integrate_piecewise

__all__ = ["Gait", "NetMotion", "net_motion", "mirror", "mirror_sign", "library"]


@dataclass(frozen=True)
class Gait:
    """Square waves of (s', Omega) with period T.

    Parameters
    ----------
    period : float
        T > 0.
    sdot, Omega : (mean, amplitude)
        Each control is ``mean + amplitude * sq(t / T - phase)``.
    phase : (float, float)
        Phases of the two square waves, in periods.
    """

    period: float
    sdot: tuple[float, float]
    Omega: tuple[float, float]
    phase: tuple[float, float] = (0.0, 0.0)

    def segments(self, periods: int = 1, t0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(times, U): the piecewise-constant controls over `periods` periods from `t0`.

        ``U[k]`` holds on ``[times[k], times[k + 1]]``; times are exact switch instants.
        """
        T = self.period
        cuts = {0.0, 1.0}
        for ph in self.phase:                      # sign(cos(2 pi (tau - ph))) switches at ph +- 1/4
            for c in (ph + 0.25, ph + 0.75):
                cuts.add(c % 1.0)
        base = np.array(sorted(cuts))
        frac = np.unique(np.concatenate([base[:-1] + k for k in range(periods)] + [[float(periods)]]))
        mid = 0.5 * (frac[:-1] + frac[1:])
        U = np.column_stack([m + a * np.sign(np.cos(2 * math.pi * (mid - ph)))
                             for (m, a), ph in zip((self.sdot, self.Omega), self.phase)])
        return t0 + T * frac, U

    def control(self, t: float) -> np.ndarray:
        """(s', Omega) at time t (the right-continuous value at a switch)."""
        tau = t / self.period
        return np.array([m + a * (1.0 if math.cos(2 * math.pi * (tau - ph)) >= 0 else -1.0)
                         for (m, a), ph in zip((self.sdot, self.Omega), self.phase)])


@dataclass(frozen=True)
class NetMotion:
    """The rigid motion of one period: displacement (in the start's body frame), rotation, shape change."""

    displacement: np.ndarray        # (2,) in the body frame at the start of the period
    rotation: float                 # alpha(T) - alpha(0)
    shape: float                    # s(T) - s(0)
    period: float

    @property
    def speed(self) -> float:
        """Net distance per unit time over one period."""
        return float(np.hypot(*self.displacement)) / self.period


def net_motion(f, p, gait: Gait, z0, rtol: float = 1e-11, atol: float = 1e-12) -> NetMotion:
    """Simulate eq. kinem_1 over one period of `gait` from z0 = (x, y, alpha, s).

    Parameters
    ----------
    f : callable
        ``f(z, u, p) -> zdot`` (e.g. :func:`ocp.numeric.numeric` of ``ReducedModel.f``).
    p : sequence
        The model parameters (``ReducedModel.parameters``: p_x, p_y, K, Gamma, the body's and
        the curve's numbers).
    """
    times, U = gait.segments()
    _, _, nodes = integrate_piecewise(lambda z, u: f(z, u, p), z0, times, U, samples=1,
                                      rtol=rtol, atol=atol)
    z0, z1 = np.asarray(z0, float), nodes[-1]
    c, s = math.cos(z0[2]), math.sin(z0[2])
    dx, dy = z1[:2] - z0[:2]
    return NetMotion(np.array([c * dx + s * dy, -s * dx + c * dy]), float(z1[2] - z0[2]),
                     float(z1[3] - z0[3]), gait.period)


def mirror_sign(curve) -> float | None:
    """How s maps under the reflection eta -> -eta of the body frame: -1, +1 or None.

    -1 when the curve is symmetric with (xi, eta)(-s) = (xi, -eta)(s) (a circle about the
    origin); +1 when the curve lies on the xi axis (a slider along xi); None otherwise.
    """
    fn = curve.function()
    samples = np.linspace(-0.9, 1.1, 7) * 0.5
    pts = [np.asarray(fn(s)[:2], float).ravel() for s in samples]
    back = [np.asarray(fn(-s)[:2], float).ravel() for s in samples]
    if all(abs(a[0] - b[0]) < 1e-12 and abs(a[1] + b[1]) < 1e-12 for a, b in zip(pts, back)):
        return -1.0
    if all(abs(a[1]) < 1e-12 for a in pts):
        return 1.0
    return None


def mirror(gait: Gait, sign: float) -> Gait:
    """The mirror image of a gait under eta -> -eta: s' -> sign s', Omega -> -Omega.

    For a body symmetric about its xi axis at Gamma = 0, the mirrored gait moves the body by
    (dx, -dy) and turns it by -rotation (from alpha = 0 and a start s0 with sign s0 = s0).
    """
    return replace(gait, sdot=(sign * gait.sdot[0], sign * gait.sdot[1]),
                   Omega=(-gait.Omega[0], -gait.Omega[1]))


def library(sdot_max: float, Omega_max: float, periods, stroke: float = math.inf,
            circling_period: float | None = None, phases=(0.0, 0.125, 0.25, 0.375)) -> list[Gait]:
    """Bang-bang gaits at the control bounds.

    Reciprocating: s' = sdot_max sq(t/T), Omega = Omega_max sq(t/T - phase), for each period T
    in `periods` whose half-stroke sdot_max T / 4 fits in `stroke`, each phase, and both signs
    of Omega (the other signs are the same gaits shifted by half a period). Circling (a mass on
    a closed curve, when `circling_period` = 2 pi / sdot_max is given): s' = +-sdot_max with the
    rotor still, at +-Omega_max, or a square wave locked to the revolution.
    """
    gaits = []
    for T in periods:
        if sdot_max * T / 4 > stroke * (1 + 1e-12):
            continue
        for ph in phases:
            for om in (Omega_max, -Omega_max):
                gaits.append(Gait(T, (0.0, sdot_max), (0.0, om), (0.0, ph)))
    if circling_period is not None:
        T = circling_period
        for d in (sdot_max, -sdot_max):
            for om in ((0.0, 0.0), (Omega_max, 0.0), (-Omega_max, 0.0)):
                gaits.append(Gait(T, (d, 0.0), om))
            for ph in phases:
                gaits.append(Gait(T, (d, 0.0), (0.0, Omega_max), (0.0, ph)))
    return gaits
