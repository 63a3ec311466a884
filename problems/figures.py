"""The data of the paper's figures (Vetchanin & Kilin 2017, Appendices A and B), from the code.

Each function returns a dict of arrays and the numbers that define the case; ``cli/analysis_plots``
only draws them. Figure numbers follow the order of the paper's figure environments:

* Fig. 2 (no_dreif): the regions r < sigma / r > sigma in the plane (Prop. 4.1), fig3 set.
* Fig. 3 (internal_contol): psi, phi, Omega of Appendix A, branch 1, from the named problem
  ``fig3`` (chi = 0.1, zeta = 0.2, lambda = 1, I_r = m = 1, rho_bar = 1, b_bar = 2, (0.1, 0)).
* Fig. 4 (phase_traj): phi_dot(phi) of eq. phi_phase (with m rho_bar, see docs/errata.md) for
  r/sigma = 1.1 and beta = (r^2 - sigma^2)/(m rho_bar sigma) = 0.5, the two motion patterns
  phi in (-pi/2, pi/2) and (pi/2, 3pi/2). The point is the named problem ``hold-outside``
  (r/sigma = 1.1, fig3 set); beta = 0.5 then fixes rho_bar (the paper gives no other values).
* Fig. 5 (PhiOmega): phi(t), Omega(t) of those two patterns (phi0 = 0 and pi, branch 1).
* Fig. 6 (internal_fb1): rho(t), psi(t), Omega(t) of Appendix B, case B.1.1 (phi0 = 0), at the
  fig3 point (the paper gives no values; rho0 = 1, psi0 = 0 here).
* Figs. 7-10 (Phase_port10-13): phase portraits in (psi, rho) of eq. phi_eq1 with the paper's
  (r, sigma, phi0): Fig. 7 r = sigma, phi0 = pi; Fig. 8 r = 1, sigma = 0.5, phi0 = 0;
  Fig. 9 sigma = 1.5, phi0 = 0.1, r = 0.1 and 1; Fig. 10 delta = -0.5, -1, -1.1 (sigma = 1,
  phi0 = -pi/4, r from delta = sigma sin phi0 / sqrt(r^2 - sigma^2 cos^2 phi0)).
  The curves are level sets of the integral G = rho exp(-F(psi)) (eq. rho_psi_int, with the
  corrected wrap term of eq. arb_Phi0_121); one trajectory per panel is also integrated from
  eq. phi_eq1 and drawn as dots on top, so the picture checks itself.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from fluid_ocp.models.analytic import appendix_a
from fluid_ocp.models.analytic import appendix_b
from fluid_ocp.models.analytic import phi_const, point_geometry, rho_const
from fluid_ocp.models.parameters import fig3 as fig3_set

from . import load_problem

NAMES = ("fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "fig10")
RHO_PLOT_MAX = 4.0


def _generic(sigma: float, r: float):
    """fig3's inertias with lambda = 1, zeta = sigma, chi = 0 (phi_bar = 0) and the point at
    distance r from the rest centre (sigma, 0) along x (psi_bar = 0)."""
    return fig3_set().replace(mu=sigma, nu=0.0, name="generic"), (sigma + r, 0.0)


def fig2() -> dict:
    spec3, out = load_problem("fig3"), load_problem("hold-outside")
    prm = spec3.params
    return {"centre": prm.rest_centre, "radius": prm.rest_radius,
            "points": {"fig3 (r/σ = 0.63)": tuple(spec3.hold["point"]),
                       "hold-outside (r/σ = 1.1)": tuple(out.hold["point"])},
            "caption": "Fig. 2: regions of Prop. 4.2/4.3: indefinite holding inside and on r = σ (fig3 set)"}


def fig3() -> dict:
    spec = load_problem("fig3")
    x, y = map(float, spec.hold["point"])
    c = rho_const(spec.params, spec.curve.radius, x, y, branch=1, psi0=0.0, periods=1.0, samples=1201)
    return {"t": c.t, "psi": c.psi, "phi": c.phi, "Omega": c.Omega, "period": c.period,
            "peak_abs_Omega": float(np.abs(c.Omega).max()),
            "caption": f"Fig. 3: ψ, φ, Ω (Appendix A, branch 1, problem fig3); period {c.period:.4g}, "
                       f"max|Ω| = {np.abs(c.Omega).max():.5g}"}


def _fig45_case(beta: float = 0.5):
    spec = load_problem("hold-outside")
    x, y = map(float, spec.hold["point"])
    g = point_geometry(spec.params, x, y)
    rho_bar = (g.r**2 - g.sigma**2) / (beta * spec.params.m * g.sigma)
    return spec, (x, y), g, rho_bar


def fig4(beta: float = 0.5) -> dict:
    spec, _, g, rho_bar = _fig45_case(beta)
    m, r, sigma = spec.params.m, g.r, g.sigma
    rates = appendix_a.polar_rates(m, rho_bar, r, sigma)
    out = {"beta": beta, "r_over_sigma": r / sigma, "rho_bar": rho_bar}
    u = 0.5 - 0.5 * np.cos(np.linspace(0.0, math.pi, 801))
    for branch in (1, 2):
        for key, lo in (("a", -0.5 * math.pi), ("b", 0.5 * math.pi)):
            phi = lo + 1e-4 + (math.pi - 2e-4) * u
            psi = appendix_a.psi_of_phi(phi, sigma / r, branch)
            out[f"phi_{key}{branch}"] = phi
            out[f"phidot_{key}{branch}"] = rates(psi, phi, rho_bar)[1]
    out["caption"] = (f"Fig. 4: phase curves φ̇(φ), r/σ = {r / sigma:.3g}, β = {beta:g} "
                      f"(ρ̄ = {rho_bar:.4g}); solid branch 1 (eq. phi_phase), dashed branch 2")
    return out


def fig5(beta: float = 0.5) -> dict:
    spec, (x, y), g, rho_bar = _fig45_case(beta)
    out = {"beta": beta, "rho_bar": rho_bar}
    for key, phi0 in (("a", 0.0), ("b", math.pi)):
        c = rho_const(spec.params, rho_bar, x, y, branch=1, phi0=phi0, samples=1201)
        out[f"t_{key}"], out[f"phi_{key}"], out[f"Omega_{key}"] = c.t, c.phi, c.Omega
        out[f"end_{key}"] = c.end_time
    out["caption"] = (f"Fig. 5: φ(t), Ω(t) for β = {beta:g}, branch 1: a) φ₀ = 0 → −π/2 at "
                      f"t = {out['end_a']:.4g}, b) φ₀ = π → 3π/2 at t = {out['end_b']:.4g}")
    return out


def fig6() -> dict:
    spec = load_problem("fig3")
    x, y = map(float, spec.hold["point"])
    c = phi_const(spec.params, 0.0, x, y, 1.0, psi0=0.0, method="closed", periods=2.0, samples=1201)
    return {"t": c.t, "rho": c.rho, "psi": c.psi, "Omega": c.Omega, "period": c.period,
            "caption": f"Fig. 6: ρ, ψ, Ω for φ₀ = 0 (case B.1.1, fig3 point, ρ₀ = 1); period {c.period:.4g}"}


def _portrait(r: float, sigma: float, phi0: float, rho_refs, psi_ref=None, n: int = 1500) -> dict:
    """Level curves of G = rho exp(-F(psi)) through (psi_ref, rho_ref) on each interval of
    psi in [-pi, pi) between zeros of r cos psi + sigma cos phi0, plus one ODE trajectory."""
    label, info = appendix_b.regime(r, sigma, phi0)
    h = lambda p: r * np.cos(p) + sigma * math.cos(phi0)
    # interval ends: zeros of h on [-pi, pi], cos psi = -kappa (the asymptotes / fixed points)
    kappa = sigma * math.cos(phi0) / r
    roots = [] if abs(kappa) > 1.0 + 1e-12 else sorted({math.acos(max(-1.0, min(1.0, -kappa))),
                                                       -math.acos(max(-1.0, min(1.0, -kappa)))})
    cuts = [-math.pi] + [z for z in roots if -math.pi < z < math.pi] + [math.pi]
    curves = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b - a < 1e-6:
            continue
        psi = (a + (b - a) * (0.5 - 0.5 * np.cos(np.linspace(0.0, math.pi, n))))[1:-1]   # dense at the ends
        ref = 0.5 * (a + b) if psi_ref is None else psi_ref
        if not a < ref < b:
            ref = 0.5 * (a + b)
        F = appendix_b.F_antiderivative(psi, r, sigma, phi0)
        F_ref = float(appendix_b.F_antiderivative(ref, r, sigma, phi0))
        for rho_ref in rho_refs:
            rho = rho_ref * np.exp(F - F_ref)
            rho = np.where(rho <= RHO_PLOT_MAX * 1.5, rho, np.nan)
            psidot_sign = float(np.sign(h(ref)))          # m rho psi' = h(psi), rho > 0
            curves.append((psi, rho, psidot_sign))
    # one trajectory of eq. phi_eq1 for the self-check
    prm, point = _generic(sigma, r)
    psi0 = 0.5 * (cuts[0] + cuts[1]) if len(cuts) > 2 else 0.0
    with warnings.catch_warnings():       # the collapse-time quadrature of B.2.2.3 may warn
        warnings.simplefilter("ignore")
        c = phi_const(prm, phi0, *point, float(rho_refs[len(rho_refs) // 2]), psi0=psi0,
                      method="ode", t_max=30.0, rho_stop=RHO_PLOT_MAX * 1.5, samples=400)
    wrapped = (c.psi + math.pi) % (2 * math.pi) - math.pi
    return {"curves": curves, "ode_psi": wrapped, "ode_rho": c.rho, "regime": label,
            "info": {k: v for k, v in info.items() if isinstance(v, float)},
            "r": r, "sigma": sigma, "phi0": phi0, "asymptotes": cuts[1:-1]}


def fig7() -> dict:
    p = _portrait(1.0, 1.0, math.pi, [0.1, 0.2, 0.4, 0.8, 1.6], psi_ref=math.pi)
    return {"panels": [p], "caption": "Fig. 7: phase trajectories, φ₀ = π, r/σ = 1 (case B.1.2); curves: level sets of G (eq. rho_psi_int), dots: eq. phi_eq1 integrated"}


def fig8() -> dict:
    p = _portrait(1.0, 0.5, 0.0, [0.1, 0.2, 0.4, 0.8, 1.6], psi_ref=0.0)
    return {"panels": [p], "caption": "Fig. 8: phase trajectories, φ₀ = 0, r = 1, σ = 0.5 (case B.1.3); curves: level sets of G (eq. rho_psi_int), dots: eq. phi_eq1 integrated"}


def fig9() -> dict:
    panels = []
    for r in (0.1, 1.0):
        q = appendix_b.growth_factor(r, 1.5, 0.1)
        n = int(math.log(35.0) / math.log(q) * 3) + 1        # levels 0.1 ... 3.5, three per turn
        refs = [0.1 * q ** (k / 3.0) for k in range(n)]
        panels.append(_portrait(r, 1.5, 0.1, refs, psi_ref=0.0))
    return {"panels": panels, "titles": ["a) r = 0.1", "b) r = 1"],
            "caption": "Fig. 9: phase portraits, σ = 1.5, φ₀ = 0.1 (case B.2.1): a) r = 0.1, b) r = 1; curves: level sets of G (eq. rho_psi_int), dots: eq. phi_eq1 integrated"}


def fig10() -> dict:
    panels, titles = [], []
    phi0, sigma = -0.25 * math.pi, 1.0
    for delta in (-0.5, -1.0, -1.1):
        r = math.sqrt((sigma * math.cos(phi0)) ** 2 + (sigma * math.sin(phi0) / delta) ** 2)
        if abs(delta + 1.0) < 1e-12:
            r = sigma
        panels.append(_portrait(r, sigma, phi0, [0.1, 0.2, 0.4, 0.8, 1.6]))
        titles.append(f"δ = {delta:g} (r = {r:.4g})".replace("-", "−"))
    return {"panels": panels, "titles": titles,
            "caption": "Fig. 10: phase portraits, σ = 1, φ₀ = −π/4: a) δ = −0.5, b) δ = −1, c) δ = −1.1; curves: level sets of G (eq. rho_psi_int), dots: eq. phi_eq1 integrated"}


def figure(name: str) -> dict:
    """The data of one figure (see :data:`NAMES`)."""
    funcs = {"fig2": fig2, "fig3": fig3, "fig4": fig4, "fig5": fig5, "fig6": fig6, "fig7": fig7,
             "fig8": fig8, "fig9": fig9, "fig10": fig10}
    if name not in funcs:
        raise KeyError(name)
    return funcs[name]()
