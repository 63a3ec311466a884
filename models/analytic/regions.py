"""Where, and for how long, the body can be held at a point (Props. 4.1-4.3).

The rest circle r = sigma (Prop. 4.1, eq. fixed) splits the plane: inside (r < sigma) both
partial-stabilization schemes can hold the body indefinitely with bounded controls, outside
(r > sigma) only for a finite time (Props. 4.2, 4.3). With bounds |Omega| <= Omega_max and
rho <= rho_max, :func:`holding_time` gives how long a given control lasts.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..parameters import Parameters
from .geometry import point_geometry

REGIONS = ("inside", "on", "outside")
SCHEMES = ("rho", "phi")


def region_of(r: float, sigma: float, tol: float = 1e-12) -> str:
    """"inside" (r < sigma), "on" (|r - sigma| <= tol max(sigma, 1)) or "outside"."""
    if abs(r - sigma) <= tol * max(sigma, 1.0):
        return "on"
    return "inside" if r < sigma else "outside"


def classify(params: Parameters, x: float, y: float, *, tol: float = 1e-12,
             level_set=None) -> str:
    """Region of the point (x, y) relative to the rest circle r = sigma.

    Parameters
    ----------
    params : Parameters
    x, y : float
    tol : float
        Relative tolerance of "on".
    level_set : (p_x, p_y, K), optional
        Default: the rest level set.

    Returns
    -------
    {"inside", "on", "outside"}
    """
    g = point_geometry(params, x, y, level_set)
    return region_of(g.r, g.sigma, tol)


def indefinite_holding_possible(params: Parameters, x: float, y: float, scheme: str, *,
                                phi0: float | None = None, tol: float = 1e-12,
                                level_set=None) -> bool:
    """Whether bounded controls of ``scheme`` can hold the body at (x, y) for all t >= 0.

    scheme "rho" (mass on a circle, Prop. 4.2, Appendix A): inside or on r = sigma.
    scheme "phi" (mass on a line phi = phi0, Prop. 4.3, Appendix B): with phi0 given, inside
    with sin phi0 = 0 (case B.1.1, periodic) or on r = sigma with sin phi0 < 0 (case B.2.2.2,
    delta = -1: a stable family of fixed points, reached in infinite time); every other line
    lets rho or Omega grow without bound. With phi0 = None: whether some line works, i.e.
    inside or on.
    """
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    region = classify(params, x, y, tol=tol, level_set=level_set)
    if scheme == "rho" or phi0 is None:
        return region in ("inside", "on")
    s = math.sin(phi0)
    if region == "inside":
        return abs(s) <= tol
    if region == "on":
        return s < -tol
    return False


def holding_time(control, omega_max: float = math.inf, rho_max: float = math.inf,
                 samples: int = 4001, sdot_max: float = math.inf) -> float:
    """How long ``control`` keeps |Omega| <= omega_max, rho <= rho_max and |s'| <= sdot_max.

    Parameters
    ----------
    control : HoldingControl
    omega_max, rho_max : float
        Bounds on the rotor speed and on the mass distance from the body origin.
    sdot_max : float
        Bound on the mass speed along its curve: |phi_dot| (rad per time unit) for the circle
        scheme "rho" (s = phi - phi_bar), |rho_dot| for the slider scheme "phi" (s = +-rho).
    samples : int
        Grid on which a first violation is bracketed (then refined by Brent's method);
        a violation shorter than the grid spacing can be missed.

    Returns
    -------
    float
        inf if the bounds hold for all t >= 0; otherwise the first time one is reached,
        or ``control.end_time`` where the solution ends within the bounds (rho -> 0 with
        bounded Omega, case B.2.2.3 with -2 <= delta < -1).

    Raises
    ------
    ValueError
        If the control neither is bounded for all time nor reaches a bound within the
        horizon it was computed on (compute it with a longer t_max or a larger rho_stop).
    """
    def excess(t):
        s = control.evaluate(np.atleast_1d(t))
        sdot = s.phi_dot if control.scheme == "rho" else s.rho_dot
        ratio = np.maximum(np.maximum(np.abs(s.Omega) / omega_max, np.abs(s.rho) / rho_max),
                           np.abs(sdot) / sdot_max)
        return np.where(np.isfinite(ratio), ratio, np.inf) - 1.0

    if excess(0.0)[0] > 0.0:
        return 0.0
    end = control.end_time
    if control.period is not None:
        t = np.linspace(0.0, control.period, samples)
    elif math.isfinite(end):
        stop = min(end, control.horizon)
        s = np.linspace(0.0, 1.0, samples)
        t = np.concatenate([end * (1.0 - (1.0 - s[:-1]) ** 2), end * (1.0 - np.logspace(-7, -15, 60))])
        t = np.unique(np.clip(t, 0.0, stop))
    else:       # closed forms valid for all t are scanned over their sample grid
        t = np.linspace(0.0, control.horizon if math.isfinite(control.horizon) else control.t[-1], samples)
    g = excess(t)
    over = np.nonzero(g > 0.0)[0]
    if over.size:
        i = over[0]
        return float(brentq(lambda u: float(excess(u)[0]), t[i - 1], t[i], xtol=1e-16 * max(1.0, t[i]),
                            rtol=1e-15))
    if control.indefinite:
        return math.inf
    if math.isfinite(end) and control.horizon >= end * (1.0 - 1e-6):
        # the solution ends (rho -> 0 or Omega -> inf) within the bounds; an ODE control stops
        # a little short of end_time (rho floor), which bounds the error of this answer
        return end
    if math.isfinite(end):
        raise ValueError("bounds not reached before the ODE stopped; use method='closed' or "
                         "larger bounds")
    raise ValueError("bounds not reached within the computed horizon; compute the control with a "
                     "longer t_max or a larger rho_stop")
