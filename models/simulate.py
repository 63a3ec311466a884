"""High-accuracy simulation of the full and reduced models under given control signals.

SciPy's DOP853 (rtol <= 1e-10) on CasADi right-hand sides, through :mod:`models.integrators`
(``integrate`` and ``integrate_piecewise`` are re-exported here).
"""
from __future__ import annotations

from . import full
from .integrators import RHS_CALLS_PER_INTERVAL, integrate, integrate_piecewise  # noqa: F401  (re-exported)
from .reduced import ReducedModel


def simulate_reduced(model: ReducedModel, z0, t_eval, controls, p=None, rtol: float = 1e-11,
                     atol: float = 1e-12):
    """Integrate eq. kinem_1 with controls(t) -> (s', Omega); p: ``model.parameters()`` by default."""
    f = model.f
    p = model.parameters() if p is None else p
    return integrate(lambda t, z: f(z, controls(t), p), z0, t_eval, rtol, atol)


def simulate_full_on_curve(model: ReducedModel, z0, t_eval, controls, level_set=None,
                           rtol: float = 1e-11, atol: float = 1e-12):
    """The full momentum-form model driven by the same (s', Omega) as the reduced model.

    The body starts at z0 = (x, y, alpha, s) with momenta on ``level_set`` (default: the
    rest level set). Returns (t, states) with states (P1, P2, P3, x, y, alpha, s).
    """
    x, y, alpha, s = map(float, z0)
    level_set = model.params.rest_level_set if level_set is None else level_set
    P0 = full.momenta_on_level_set(model.params, x, y, alpha, level_set)
    f = full.on_curve(model.params, model.curve)
    return integrate(lambda t, q: f(q, controls(t)), [*P0, x, y, alpha, s], t_eval, rtol, atol)
