"""Re-simulate saved controls in the full momentum-form model (the ground truth).

The optimizer works on the reduced model; this puts its piecewise-constant (s', Omega)
into eq. exp_full (state P, x, y, alpha, plus s) from the same start on the same level set,
with DOP853 at rtol 1e-11, and measures how far the body ends up from where the optimizer
said it would be.
"""
from __future__ import annotations

import numpy as np

from fluid_ocp.models import full
from fluid_ocp.models.parameters import Parameters
from fluid_ocp.models.reduced import STATE
from fluid_ocp.models.integrators import integrate_piecewise
from fluid_ocp.ocp.numeric import numeric


#: Columns of the full-model states of :func:`simulate_controls`: eq. exp_full's, then s
FULL_STATE = (*full.STATE, "s")
_POSITION = [FULL_STATE.index(k) for k in ("x", "y")]     # the body's position in FULL_STATE
_REDUCED = [FULL_STATE.index(k) for k in STATE]           # the reduced state in FULL_STATE
_Z_POSITION = [STATE.index(k) for k in ("x", "y")]         # the body's position in STATE


def simulate_controls(params: Parameters, curve, level_set, z0, t_grid, U, samples: int = 4):
    """Full-model states (:data:`FULL_STATE`) under zero-order-hold controls U.

    Returns (t, states sampled ``samples`` times per interval, states at the grid nodes).
    """
    x, y, alpha, s = map(float, z0)
    P0 = full.momenta_on_level_set(params, x, y, alpha, level_set)
    f = numeric(full.on_curve(params, curve))       # in-place calls: ~100x cheaper per RHS
    return integrate_piecewise(f, [*P0, x, y, alpha, s], t_grid, U, samples)


#: Full-model samples per interval when a hold box is checked over the whole horizon: the
#: sampled maximum of a smooth excursion then misses the true one by ~(1/16)^2/8 of its curvature
BOX_SAMPLES = 16


def box_by_interval(dense, point, intervals: int) -> np.ndarray:
    """Largest |x - x*|, |y - y*| of the dense full-model samples in each interval, (N, 2).

    ``dense`` holds the node state once and then ``samples`` states per interval (the layout
    of :func:`simulate_controls`); each interval's block includes its start node.
    """
    dev = np.abs(np.asarray(dense, float)[:, _POSITION] - np.asarray(point, float))
    per = (len(dev) - 1) // intervals
    blocks = np.concatenate([dev[:-1:per][:intervals, None, :],
                             dev[1:].reshape(intervals, per, 2)], axis=1)
    return blocks.max(axis=1)


def deviations(params: Parameters, curve, level_set, t_grid, Z, U, goal: dict) -> dict:
    """Compare a saved trajectory (nodes Z, controls U) with the full model.

    goal: ``{"target": [x, y]}`` for a transfer or ``{"point": [x, y]}`` for holding.
    Returns max node deviation in (x, y, alpha, s), final distance to the target or, for
    holding, the largest distance from the point and the largest per-axis deviation
    ``full_model_box_deviation`` = [max |x - x*|, max |y - y*|] over the whole horizon
    (:data:`BOX_SAMPLES` samples per interval), with its value per interval.
    """
    Z = np.asarray(Z, float)
    samples = BOX_SAMPLES if "point" in goal else 4
    t, dense, nodes = simulate_controls(params, curve, level_set, Z[0], t_grid, U, samples)
    out = {
        "full_model_max_deviation": float(np.abs(nodes[:, _REDUCED] - Z).max()),
        "full_model_max_position_deviation": float(np.hypot(*(nodes[:, _POSITION] - Z[:, _Z_POSITION]).T).max()),
        "integrals_drift": float(np.abs(full.first_integrals(params, nodes[:, :len(full.STATE)]) - level_set).max()),
    }
    if "target" in goal:
        out["full_model_distance_to_target"] = float(np.hypot(*(nodes[-1, _POSITION] - goal["target"])))
    if "point" in goal:
        out["full_model_max_drift_from_point"] = float(np.hypot(*(dense[:, _POSITION] - goal["point"]).T).max())
        per_interval = box_by_interval(dense, goal["point"], len(t_grid) - 1)
        out["full_model_box_deviation"] = per_interval.max(axis=0).tolist()
        out["full_model_box_by_interval"] = per_interval.max(axis=1).tolist()
    return out
