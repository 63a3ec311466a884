"""Saved results back into the model: the full-model re-check and the warm start of a sweep.

A result folder holds a record (solution.json) and the tables of :mod:`problems.tables`
(trajectory.csv, controls.csv, read back by column name). This module rebuilds the parameters,
the curve and the level set from the record and either re-simulates the saved controls in the
full model (:func:`recheck`, behind ``ocp verify``) or turns the tables into a
:class:`~ocp.guess.Guess` in the layout of the model on the saved curve (:func:`saved_guess`:
four states and two controls for a moving mass, three and one for a fixed one). ``cli`` only
reads the files, calls these and prints.
"""
from __future__ import annotations

import numpy as np

from fluid_ocp.models.curves import from_dict
from fluid_ocp.models.parameters import Parameters
from fluid_ocp.models.reduced import CONTROLS, LEVEL_SET, STATE, layout_names

from .full_check import deviations
from .holdbox import box_reason
from .spec import HOLD_DEFAULTS


class RecordError(ValueError):
    """A saved record that cannot be read back. ``part`` names the file at fault:
    ``"record"`` (solution.json) or ``"controls"`` (controls.csv)."""

    def __init__(self, part: str, message: str):
        super().__init__(message)
        self.part = part


def _setup(record: dict):
    """Parameters, curve, level set, goal and target tolerance of a saved record."""
    try:
        params = Parameters.from_dict(record["parameters"])
        curve = from_dict(record["curve"])
        level_set = [float(record["level_set"][k]) for k in LEVEL_SET]
        goal = {k: [float(v) for v in record[k]] for k in ("target", "point") if k in record}
        limit = float(((record.get("problem") or {}).get("target") or {}).get("tolerance", 0.0))
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise RecordError("record", f"{type(exc).__name__}: {exc}") from None
    if not goal:
        raise RecordError("record", "neither a target nor a point")
    return params, curve, level_set, goal, limit


def recheck(record: dict, traj, ctrl) -> dict:
    """Re-simulate a saved result's controls in the full model.

    Parameters
    ----------
    record : dict
        The solution record (solution.json).
    traj, ctrl : mapping of column name to array
        trajectory.csv and controls.csv (:data:`problems.tables.TRAJECTORY_COLUMNS`,
        :data:`problems.tables.CONTROL_COLUMNS`).

    Returns
    -------
    dict
        :func:`problems.full_check.deviations` plus ``deviation`` (the largest node deviation),
        ``goal_label``, ``goal`` (distance to the target, or the largest drift from the held
        point), ``goal_limit`` (the target's tolerance; None for holding), and what the record
        claims that the re-check refutes: ``box_reason`` (a hold that leaves its box,
        :func:`problems.holdbox.box_reason`) and ``objective_reason`` (an objective that is not
        that of the controls, :func:`objective_reason`), each None when it holds.

    Raises
    ------
    RecordError
        An unreadable record, or a re-simulation that fails (e.g. a non-finite right-hand side).
    """
    params, curve, level_set, goal, limit = _setup(record)
    t_grid = np.append(ctrl["t_start"], ctrl["t_end"][-1])
    U = np.column_stack([ctrl[k] for k in CONTROLS])
    # the saved trajectory at the grid nodes (every TRAJECTORY_SAMPLES-th row, and the last)
    idx = [int(np.argmin(np.abs(traj["t"] - t))) for t in t_grid]
    Z = np.column_stack([traj[k][idx] for k in STATE])
    try:
        dev = deviations(params, curve, level_set, t_grid, Z, U, goal)
    except (RuntimeError, FloatingPointError) as exc:
        raise RecordError("controls", f"the full-model re-simulation failed: {exc}") from None
    if "target" in goal:
        label, value = "distance to target", dev["full_model_distance_to_target"]
    else:
        label, value, limit = "largest drift from the point", dev["full_model_max_drift_from_point"], None
    try:
        claims = {"box_reason": box_reason({**record, "verification": dev}),
                  "objective_reason": objective_reason(record, ctrl)}
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise RecordError("record", f"{type(exc).__name__}: {exc}") from None
    return {"deviation": dev["full_model_max_deviation"], "goal_label": label, "goal": value,
            "goal_limit": limit, **dev, **claims}


#: problems.build's hold-longest objective: -T + LONGEST_EFFORT_SCALE x the effort
LONGEST_EFFORT_SCALE = 1e-4
#: Relative difference (to max(1, |J|)) within which a saved objective matches its controls
OBJECTIVE_MATCH = 1e-9


def saved_objective(record: dict, ctrl) -> float:
    """The objective of the record's problem at its saved controls (problems.build's): T for a
    transfer, the effort int s'^2 + w Omega^2 dt for a hold (zero-order-hold controls, so the
    sum over intervals is exact), -T + :data:`LONGEST_EFFORT_SCALE` x the effort for the
    longest hold."""
    kind = record.get("kind")
    tf = float(record["final_time"])
    if kind == "transfer":
        return tf
    weight = float({**HOLD_DEFAULTS, **(record.get("hold") or {})}["weight"])
    sdot, omega = (np.asarray(ctrl[k], float) for k in CONTROLS)
    effort = float(np.sum((sdot ** 2 + weight * omega ** 2) * (ctrl["t_end"] - ctrl["t_start"])))
    if kind == "hold":
        return effort
    if kind == "hold-longest":
        return -tf + LONGEST_EFFORT_SCALE * effort
    raise RecordError("record", f"unknown kind {kind!r}")


def objective_reason(record: dict, ctrl) -> str | None:
    """Why the objective solution.json claims is not that of its controls (None: it is, or a
    failed solve claims none)."""
    claimed = record.get("objective")
    if claimed is None:
        return "solution.json claims success but no objective" if record.get("success") else None
    actual = saved_objective(record, ctrl)
    if isinstance(claimed, bool) or not isinstance(claimed, (int, float)) or not (
            abs(claimed - actual) <= OBJECTIVE_MATCH * max(1.0, abs(actual))):
        return (f"objective {claimed!r} in solution.json is not the {record.get('kind')}'s "
                f"objective of its controls and final time, {actual:.10g}")
    return None


def saved_guess(record: dict, traj, ctrl):
    """A warm start from a saved result: states interpolated linearly between the saved samples,
    controls held per interval, in the state and control layout of the model on the record's
    curve (``models.reduced.layout_names``).

    Parameters
    ----------
    record, traj, ctrl
        As in :func:`recheck`.

    Returns
    -------
    ocp.guess.Guess
    """
    from fluid_ocp.ocp.guess import Guess

    try:
        state_names, control_names = layout_names(from_dict(record["curve"]))
        tf = float(record["final_time"])
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise RecordError("record", f"{type(exc).__name__}: {exc}") from None
    t, Z = traj["t"], np.column_stack([traj[k] for k in state_names])
    edges, U = ctrl["t_start"], np.column_stack([ctrl[k] for k in control_names])

    def state(ts):
        ts = np.atleast_1d(ts)
        return np.column_stack([np.interp(ts, t, column) for column in Z.T])

    def control(ts):
        k = np.clip(np.searchsorted(edges, np.atleast_1d(ts), side="right") - 1, 0, len(U) - 1)
        return U[k]

    return Guess(state, control, tf)


def verdict(report: dict, tol: float) -> list[str]:
    """What fails in a verification report at tolerance ``tol`` (empty: it passes).

    Fails closed: a NaN deviation or distance fails, whatever ``tol``; so does a hold whose
    re-simulation leaves its box (:func:`problems.holdbox.box_reason`, the rule ``ocp solve``
    applies) and an objective that is not that of the saved controls (:func:`objective_reason`).
    """
    problems = []
    dev = report["deviation"]
    if not (np.isfinite(dev) and dev <= tol):
        problems.append(f"full-model deviation {dev:.3e} above --tol {tol:g}")
    if not np.isfinite(report["goal"]):
        problems.append(f"{report['goal_label']} is {report['goal']}")
    elif report["goal_limit"] is not None and report["goal"] > report["goal_limit"] + tol:
        problems.append(f"{report['goal_label']} {report['goal']:.3e} above the target tolerance "
                        f"{report['goal_limit']:g} + --tol {tol:g}")
    problems += [report[k] for k in ("box_reason", "objective_reason") if report.get(k)]
    return problems
