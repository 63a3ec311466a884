"""The reduced extended system on the level set of the first integrals (eq. kinem_1).

    z' = V0(z) + V1(z) s' + V2(z) Omega,   z = (x, y, alpha, s),  u = (s', Omega)

With the mass fixed in the body (curve ``Fixed``, Theorem 1) the system is eq. rot_cont,

    q' = V0(q) + V2(q) Omega,   q = (x, y, alpha),  u = (Omega,)

(the paper calls the rotor field V1 there; here it keeps the name V2 of the moving-mass model,
and ``V1`` is None). Every number is a symbolic parameter: the level set (p_x, p_y, K), the
circulation Gamma, the body's coefficients (:data:`BODY`) and the curve's
(``Curve.coefficients``), p = (p_x, p_y, K, Gamma, m, I_r, a1, a2, b_bar, rho, mu, nu, curve...).
So one Function, and one compiled kernel, serves a whole Gamma sweep and every body on a kind
of curve (:attr:`ReducedModel.structure`; a zero coefficient, e.g. the offset of a slider
through the centre, is structure and folds away). The third
integral is used in its regular form (docs/model-notes.md), so Gamma = 0 is exact, with no
1/lambda anywhere.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import casadi as ca
import numpy as np

from .curves import Curve
from .full import gyro, inertia_solve, momenta_on_level_set
from .parameters import Parameters

STATE = ("x", "y", "alpha", "s")
CONTROLS = ("sdot", "Omega")
ROTOR_STATE = ("x", "y", "alpha")        # the mass fixed in the body (Theorem 1)
ROTOR_CONTROLS = ("Omega",)
PARAMS = ("px", "py", "K", "Gamma")
LEVEL_SET = PARAMS[:3]                     # the first integrals (eq. exp_int)
#: The body's numbers in p after PARAMS, as eq. kinem_1 reads them (Section 2): the mass m, the
#: rotor's I_r, the inertia coefficients a1, a2, b_bar (eq. polar_eq) and rho, mu, nu of
#: lambda = rho Gamma, zeta = rho Gamma mu, chi = rho Gamma nu
BODY = ("m", "I_r", "a1", "a2", "b_bar", "rho", "mu", "nu")
VELOCITY = ("v1", "v2", "omega")           # body-frame velocities w (eq. veloc)
MASS = ("xi", "eta")                       # the mass position in the body frame


def lift_velocity(w, c, sn):
    """Q w: the body-frame velocities w = (v1, v2, omega) as (x', y', alpha') (eq. kinem_1)."""
    v1, v2, omega = w
    return v1 * c - v2 * sn, v1 * sn + v2 * c, omega


def layout_names(curve: Curve) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(state names, control names) of the reduced model on ``curve``: :data:`STATE`,
    :data:`CONTROLS` for a moving mass, :data:`ROTOR_STATE`, :data:`ROTOR_CONTROLS` for a fixed one."""
    return (STATE, CONTROLS) if curve.moving else (ROTOR_STATE, ROTOR_CONTROLS)


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """Symbolic reduced model of a parameter set and a mass curve.

    Attributes
    ----------
    f : ``<structure>(z[nz], u[nu], p[np]) -> zdot[nz]`` (eq. kinem_1; eq. rot_cont for a fixed mass)
    fields : ``fields(z[nz], p[np]) -> (V0, V1, V2)`` (without V1 for a fixed mass)
    state_names, control_names : :data:`STATE`, :data:`CONTROLS` for a moving mass,
        :data:`ROTOR_STATE`, :data:`ROTOR_CONTROLS` for a fixed one (nz = 4, nu = 2 or 3, 1).
    param_names : :data:`PARAMS`, :data:`BODY` and the curve's coefficients: the entries of p
        (np of them), whose values :meth:`parameters` gives.

    Notes
    -----
    The functions depend on `params` and on the curve's numbers only through p, except for the
    curve's zero coefficients, which are structure (they fold away): two models on curves of one
    kind with the same zero coefficients are the same functions, whatever the bodies.
    """

    params: Parameters
    curve: Curve
    z: ca.SX = field(init=False, repr=False)
    p: ca.SX = field(init=False, repr=False)
    V0: ca.SX = field(init=False, repr=False)
    V1: ca.SX = field(init=False, repr=False)
    V2: ca.SX = field(init=False, repr=False)

    def __post_init__(self):
        moving = self.curve.moving
        state_names, control_names = layout_names(self.curve)
        object.__setattr__(self, "state_names", state_names)
        object.__setattr__(self, "control_names", control_names)
        param_names = (*PARAMS, *BODY, *self.curve.coefficients)
        object.__setattr__(self, "param_names", param_names)
        z, p = ca.SX.sym("z", len(state_names)), ca.SX.sym("p", len(param_names))
        x, y, alpha = z[0], z[1], z[2]
        s = z[3] if moving else 0.0
        px, py, K, Gamma = p[0], p[1], p[2], p[3]
        # the body's coefficients as symbols, read where inertia_solve and gyro read Parameters
        prm = SimpleNamespace(**{k: p[len(PARAMS) + i] for i, k in enumerate(BODY)})
        lam = prm.rho * Gamma
        zeta, chi = lam * prm.mu, lam * prm.nu
        # a curve's zero coefficients (a slider through the centre, a mass fixed at the origin)
        # are part of its kind, not numbers: they fold away, as they did when every number was
        curve_c = [0.0 if v == 0.0 else p[len(PARAMS) + len(BODY) + i]
                   for i, v in enumerate(self.curve.values())]
        xi, eta, dxi, deta = self.curve.derivatives(ca.SX.sym("s") if not moving else s, curve_c)
        c, sn = ca.cos(alpha), ca.sin(alpha)

        def lift(r1, r2, r3, ds):
            """R (r1, r2, r3, ds) with R = diag(Q A^-1, 1) (eq. kinem_1); no ds for a fixed mass."""
            w = inertia_solve(prm, xi, eta, r1, r2, r3)
            return ca.vertcat(*lift_velocity(w, c, sn), *([ds] if moving else []))

        P1, P2, P3 = momenta_on_level_set(prm, x, y, alpha, (px, py, K), lam=lam, chi=chi, zeta=zeta)
        # u per unit control: gyro() is linear in (xi_dot, eta_dot, Omega)
        g1 = gyro(prm, xi, eta, dxi, deta, 0.0)       # d u / d s'
        g2 = gyro(prm, xi, eta, 0.0, 0.0, 1.0)        # d u / d Omega
        V0 = lift(P1, P2, P3, 0.0)                     # drift
        V1 = lift(-g1[0], -g1[1], -g1[2], 1.0) if moving else None
        V2 = lift(-g2[0], -g2[1], -g2[2], 0.0)
        for name, value in (("z", z), ("p", p), ("V0", V0), ("V1", V1), ("V2", V2)):
            object.__setattr__(self, name, value)
        # body-frame velocities w = A^-1 (P - u) (eq. veloc), for the results files
        u = ca.SX.sym("u", len(control_names))
        u_sdot, u_Omega = (u[0], u[1]) if moving else (0.0, u[0])
        w = inertia_solve(prm, xi, eta, *(P - g1[i] * u_sdot - g2[i] * u_Omega
                                           for i, P in enumerate((P1, P2, P3))))
        object.__setattr__(self, "_velocity", ca.Function(
            "veloc", [z, u, p], [ca.vertcat(*w), ca.vertcat(xi, eta)], ["z", "u", "p"], ["w", "mass"]))
        # kinem_1 = V0 + V1 s' + V2 Omega, formed as ONE solve A^-1 (P - u) (A^-1 is linear): the
        # same field with a third of the divisions, which every NLP evaluation and derivative pays
        zdot = ca.vertcat(*lift_velocity(w, c, sn), *([u_sdot] if moving else []))
        object.__setattr__(self, "_f", ca.Function(self.structure, [z, u, p], [zdot], ["z", "u", "p"], ["zdot"]))

    @property
    def nz(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.control_names)

    @property
    def u(self) -> ca.SX:
        return ca.SX.sym("u", self.nu)

    @property
    def f(self) -> ca.Function:
        """``<structure>(z, u, p) -> zdot``: eq. kinem_1 (eq. rot_cont for a fixed mass)."""
        return self._f

    @property
    def velocity(self) -> ca.Function:
        """``veloc(z, u, p) -> (w = (v1, v2, omega), mass = (xi, eta))`` (eq. veloc)."""
        return self._velocity

    @property
    def fields(self) -> ca.Function:
        named = {k: v for k, v in (("V0", self.V0), ("V1", self.V1), ("V2", self.V2)) if v is not None}
        return ca.Function("fields", [self.z, self.p], list(named.values()), ["z", "p"], list(named))

    @property
    def structure(self) -> str:
        """The model on its kind of curve, ``kinem_1_circle``, ... (``rot_cont_fixed`` for a
        fixed mass): the name of :attr:`f`. Two models of one structure are the same functions
        when the curves also have the same zero coefficients (a slider through the centre)."""
        return f"{'kinem_1' if self.curve.moving else 'rot_cont'}_{self.curve.kind}"

    def parameters(self, level_set=None, Gamma: float | None = None) -> list[float]:
        """The p vector (:attr:`param_names`): the level set (default the rest level set), Gamma
        (default the parameter set's), the body's coefficients and the curve's numbers."""
        Gamma = self.params.Gamma if Gamma is None else Gamma
        level_set = self.params.replace(Gamma=Gamma).rest_level_set if level_set is None else level_set
        body = [getattr(self.params, k) for k in BODY]
        return [*map(float, level_set), float(Gamma), *map(float, body), *map(float, self.curve.values())]

    def curve_layout(self, Z, U):
        """States and controls in the layout of :data:`STATE`, :data:`CONTROLS` (rows of
        arrays of shape (n, nz), (m, nu)): a fixed mass gets s = 0 and s' = 0 (it never moves,
        so the full model, which carries s, sees the same system)."""
        Z, U = np.atleast_2d(np.asarray(Z, float)), np.atleast_2d(np.asarray(U, float))
        if self.curve.moving:
            return Z, U
        return (np.column_stack([Z, np.zeros(len(Z))]), np.column_stack([np.zeros(len(U)), U]))

    def mass(self) -> ca.Function:
        """``mass(s, sdot) -> (xi, eta, xi_dot, eta_dot)``: the curve in time, for the full model."""
        s, sdot = ca.SX.sym("s"), ca.SX.sym("sdot")
        xi, eta, dxi, deta = self.curve.derivatives(s)
        return ca.Function("mass", [s, sdot], [ca.vertcat(xi, eta, dxi * sdot, deta * sdot)],
                           ["s", "sdot"], ["mass"])
