"""The full momentum-form model: the ground truth everything else is checked on.

State (P1, P2, P3, x, y, alpha) with body-frame momenta P = A w + u (eq. exp_full written for
P, docs/model-notes.md); inputs (xi, eta, xi_dot, eta_dot, Omega). Only the rotor speed Omega enters
(through u), so jumps in Omega are harmless here. First integrals p_x, p_y, K: eq. exp_int.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .integrators import integrate
from .parameters import Parameters

STATE = ("P1", "P2", "P3", "x", "y", "alpha")
INPUTS = ("xi", "eta", "xi_dot", "eta_dot", "Omega")


def inertia_solve(p: Parameters, xi, eta, r1, r2, r3):
    """Solve A(xi, eta) w = r for w = (v1, v2, omega) by block elimination (A: Section 2).

    A = [[a1, 0, f], [0, a2, g], [f, g, b]], f = -m eta, g = m xi, b = b_bar + m (xi^2 + eta^2).
    The Schur complement b - f^2/a1 - g^2/a2 = b_bar + m ((1 - m/a1) eta^2 + (1 - m/a2) xi^2)
    is a sum of positive terms (a1, a2 > m). `p` needs m, a1, a2, b_bar: numbers, or the
    symbols of the reduced model's p, where 1/a1, m/a1, ... are formed once per evaluation.
    """
    i1, i2 = 1.0 / p.a1, 1.0 / p.a2          # multiply, do not divide (hot path)
    e1, e2 = p.m * i1, p.m * i2              # m/a1, m/a2
    q1, q2 = e1 * eta, e2 * xi               # -f/a1, g/a2
    schur = p.b_bar + p.m * ((1.0 - e1) * eta**2 + (1.0 - e2) * xi**2)
    omega = (r3 + q1 * r1 - q2 * r2) / schur
    return i1 * r1 + q1 * omega, i2 * r2 - q2 * omega, omega


def gyro(p: Parameters, xi, eta, xi_dot, eta_dot, Omega):
    """u = (m xi_dot, m eta_dot, m(xi eta_dot - eta xi_dot) + I_r Omega) (Section 2)."""
    return p.m * xi_dot, p.m * eta_dot, p.m * (xi * eta_dot - eta * xi_dot) + p.I_r * Omega


def momentum_from_velocity(p: Parameters, w, inp) -> np.ndarray:
    """P = A w + u."""
    v1, v2, omega = w
    xi, eta, xi_dot, eta_dot, Omega = inp
    u1, u2, u3 = gyro(p, xi, eta, xi_dot, eta_dot, Omega)
    f, g = -p.m * eta, p.m * xi
    b = p.b(xi, eta)
    return np.array([p.a1 * v1 + f * omega + u1, p.a2 * v2 + g * omega + u2,
                     f * v1 + g * v2 + b * omega + u3])


def velocity_from_momentum(p: Parameters, P, inp) -> np.ndarray:
    """w = A^-1 (P - u)."""
    xi, eta, xi_dot, eta_dot, Omega = inp
    u = gyro(p, xi, eta, xi_dot, eta_dot, Omega)
    return np.array(inertia_solve(p, xi, eta, P[0] - u[0], P[1] - u[1], P[2] - u[2]))


def first_integrals(p: Parameters, state) -> np.ndarray:
    """(p_x, p_y, K) of eq. exp_int; works on one state (6,) or on rows (n, 6)."""
    P1, P2, P3, x, y, alpha = np.moveaxis(np.asarray(state, dtype=float), -1, 0)
    c, s = np.cos(alpha), np.sin(alpha)
    px = (P1 - p.chi) * c - (P2 - p.zeta) * s + p.lam * y
    py = (P1 - p.chi) * s + (P2 - p.zeta) * c - p.lam * x
    K = P3 + 0.5 * p.lam * (x**2 + y**2) + x * py - y * px
    return np.stack([px, py, K], axis=-1)


def momenta_on_level_set(p: Parameters, x, y, alpha, level_set=None, lam=None, chi=None,
                         zeta=None):
    """P on the level set (p_x, p_y, K): eq. exp_int solved for P (eq. veloc's right side).

    Uses the regular third integral P3 = K - lambda/2 (x^2 + y^2) - x p_y + y p_x, exact at
    Gamma = 0 (docs/model-notes.md). Works on floats and on CasADi expressions; lam, chi, zeta default
    to the parameters' values (the reduced model passes symbolic ones).
    """
    px, py, K = p.rest_level_set if level_set is None else level_set
    lam = p.lam if lam is None else lam
    chi = p.chi if chi is None else chi
    zeta = p.zeta if zeta is None else zeta
    x_bar, y_bar = px - lam * y, py + lam * x
    c, s = (ca.cos(alpha), ca.sin(alpha)) if isinstance(alpha, (ca.SX, ca.MX)) else (np.cos(alpha), np.sin(alpha))
    P1 = x_bar * c + y_bar * s + chi
    P2 = -x_bar * s + y_bar * c + zeta
    P3 = K - 0.5 * lam * (x**2 + y**2) - x * py + y * px
    if isinstance(P1, (ca.SX, ca.MX)):
        return P1, P2, P3
    return np.array([P1, P2, P3], dtype=float)


def rhs_expr(p: Parameters, state, inp):
    """d/dt (P1, P2, P3, x, y, alpha) (eq. exp_full in momentum form) as an expression."""
    P1, P2, P3, x, y, alpha = (state[i] for i in range(6))
    xi, eta, xi_dot, eta_dot, Omega = (inp[i] for i in range(5))
    u1, u2, u3 = gyro(p, xi, eta, xi_dot, eta_dot, Omega)
    v1, v2, omega = inertia_solve(p, xi, eta, P1 - u1, P2 - u2, P3 - u3)
    lam, zeta, chi = p.lam, p.zeta, p.chi
    c, s = ca.cos(alpha), ca.sin(alpha)
    return ca.vertcat(
        omega * P2 - lam * v2 - zeta * omega,          # eq. exp_full, first line
        -omega * P1 + lam * v1 + chi * omega,          # second line
        v2 * P1 - v1 * P2 + zeta * v1 - chi * v2,      # third line
        v1 * c - v2 * s,                               # eq. kinem
        v1 * s + v2 * c,
        omega)


def rhs(p: Parameters) -> ca.Function:
    """``exp_full(state[6], inputs[5]) -> state_dot[6]``."""
    state, inp = ca.SX.sym("state", 6), ca.SX.sym("inputs", 5)
    return ca.Function("exp_full", [state, inp], [rhs_expr(p, state, inp)],
                       ["state", "inputs"], ["state_dot"])


def on_curve(p: Parameters, curve) -> ca.Function:
    """``exp_full_curve(state[7], u[2]) -> state_dot[7]``: the full model with the mass on a curve.

    state = (P1, P2, P3, x, y, alpha, s), u = (s', Omega): the same controls as the reduced model,
    with xi = xi(s), xi_dot = xi'(s) s' fed to eq. exp_full.
    """
    state, u = ca.SX.sym("state", 7), ca.SX.sym("u", 2)
    xi, eta, dxi, deta = curve.derivatives(state[6])
    inp = ca.vertcat(xi, eta, dxi * u[0], deta * u[0], u[1])
    return ca.Function("exp_full_curve", [state, u],
                       [ca.vertcat(rhs_expr(p, state[:6], inp), u[0])], ["state", "u"], ["state_dot"])


def simulate(p: Parameters, state0, t_eval, inputs, rtol: float = 1e-11, atol: float = 1e-12):
    """Integrate eq. exp_full with inputs(t) -> (xi, eta, xi_dot, eta_dot, Omega).

    Returns (t, states) with states of shape (len(t), 6). SciPy DOP853, dense in t_eval.
    """
    f = rhs(p)
    return integrate(lambda t, x: f(x, inputs(t)), state0, t_eval, rtol=rtol, atol=atol)
