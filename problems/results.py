"""Results as data: a saved result folder back as an :class:`~problems.solve.Outcome`.

:func:`load` reads a result folder (what ``ocp solve`` or ``Outcome.save`` wrote) into an
Outcome whose :class:`~ocp.solution.Solution` has the model's state and control names, so
``out.solution.state("x")`` and ``out.solution.control("Omega")`` work as on a fresh solve.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fluid_ocp.models.curves import from_dict as curve_from_dict
from fluid_ocp.models.reduced import layout_names
from fluid_ocp.ocp.mesh import Mesh
from fluid_ocp.ocp.solution import Solution

from .build import build
from .spec import ProblemError, validate
from .store import SavedFileError, load_result, read_csv
from .tables import (CONTROL_COLUMNS, COSTATE_COLUMNS, TRAJECTORY_COLUMNS, TRAJECTORY_SAMPLES,
                     result_tables)

def load(folder) -> "Outcome":  # noqa: F821  (problems.solve.Outcome)
    """A saved result folder as an :class:`~problems.solve.Outcome`.

    Parameters
    ----------
    folder : str or Path
        A result folder: what ``ocp solve`` writes (``results/NAME``), ``Outcome.save`` writes,
        or one point of a sweep (``results/NAME-sweep/000_gamma+0.000000``).

    Returns
    -------
    Outcome
        ``record`` is solution.json as saved; ``trajectory``, ``controls``, ``costates`` the
        tables; ``solution`` a :class:`~ocp.solution.Solution` with ``t``, ``x``, ``u``,
        ``objective``, ``status`` (the engine's), ``tf``, the costates and H at their points,
        and ``state_names`` / ``control_names``. Its states and controls at the nodes are the
        saved ones exactly; between the nodes ``solution.state(t)`` interpolates the saved
        samples (8 per interval) linearly and ``solution.control(t)`` holds each interval's
        control (polynomial controls of collocation come back held). A failed solve loads too,
        with its status (its numbers may be NaN).

    Raises
    ------
    SavedFileError
        A missing, truncated or unreadable file, or a sweep folder (load one of its points);
        the message names the file.
    """
    from .solve import Outcome

    folder = Path(folder)
    if (folder / "sweep.csv").is_file() and not (folder / "solution.json").is_file():
        raise SavedFileError(f"{folder}: a sweep folder, not a result folder; load one of its "
                             "points (a folder NNN_...)")
    if not folder.is_dir():
        raise SavedFileError(f"{folder}: no such result folder")
    record, traj, ctrl = load_result(folder, finite=False)      # a failed solve may hold NaN
    path = folder / "costates.csv"
    costates = read_csv(path, COSTATE_COLUMNS) if path.is_file() else None
    try:
        spec = validate(record["problem"], str(folder / "solution.json"))
    except (KeyError, TypeError) as exc:
        raise SavedFileError(f"{folder / 'solution.json'}: no problem to rebuild "
                             f"({type(exc).__name__}: {exc})") from None
    except ProblemError as exc:
        raise SavedFileError(f"{folder / 'solution.json'}: its problem no longer validates: "
                             f"{exc.key}: {exc.reason}") from None
    solution = saved_solution(record, traj, ctrl, costates)
    tables = result_tables(_rows(traj, TRAJECTORY_COLUMNS), _rows(ctrl, CONTROL_COLUMNS),
                           None if costates is None else _rows(costates, COSTATE_COLUMNS))
    return Outcome(build(spec), solution, record, tables)


def _rows(columns: dict, names) -> np.ndarray:
    return np.column_stack([columns[n] for n in names])


def _number(value) -> float:
    return float("nan") if value is None else float(value)


def saved_solution(record: dict, traj: dict, ctrl: dict, costates: dict | None = None) -> Solution:
    """The :class:`~ocp.solution.Solution` of a saved record and its tables (see :func:`load`),
    in the model's layout on the record's curve (a fixed mass: three states, one control)."""
    try:
        state_names, control_names = layout_names(curve_from_dict(record["curve"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise SavedFileError(f"solution.json: curve unreadable ({type(exc).__name__}: {exc})") from None
    t = np.append(ctrl["t_start"], ctrl["t_end"][-1])
    samples = traj["t"]
    Z = np.column_stack([traj[k] for k in state_names])
    x = Z[::TRAJECTORY_SAMPLES]
    u = np.column_stack([ctrl[k] for k in control_names])
    tf = _number(record["final_time"])

    def dense(times):
        times = np.atleast_1d(np.asarray(times, float))
        return np.column_stack([np.interp(times, samples, column) for column in Z.T])

    nx = len(state_names)
    if costates is not None:
        points_t = costates["t"]
        points = np.column_stack([costates[f"lambda_{k}"] for k in state_names])
        H = costates["H"]
        H_u = np.column_stack([costates[f"dH_d{k}"] for k in control_names])
    else:
        points_t, points, H, H_u = np.zeros(0), np.zeros((0, nx)), np.zeros(0), None
    shooting = record.get("method") == "multiple-shooting"   # its costate points are the nodes'
    status = record.get("engine_status", record.get("status"))
    timings = record.get("timings") or {}
    steps = np.diff(t)
    return Solution(
        status=status, success=bool(record.get("converged", status in ("solved", "acceptable"))),
        return_status=record.get("return_status") or "", objective=_number(record.get("objective")),
        tf=tf, t=t, x=x, u=u, method=record.get("method"), options=dict(record.get("options") or {}),
        mesh=Mesh(tuple(steps)) if steps.size and np.all(steps > 0) else None,
        stats={"iterations": record.get("iterations"), **timings,
               "box_refinement": record.get("box_refinement")},
        costate_t=points_t if shooting else np.zeros(0),
        costate=points if shooting else np.zeros((0, nx)),
        costate_points_t=points_t, costate_points=points, hamiltonian=H, hamiltonian_u=H_u,
        hamiltonian_spread=_number(record.get("hamiltonian_spread")),
        hamiltonian_arc_spread=_number(record.get("hamiltonian_arc_spread")),
        verification=dict(record.get("verification") or {}),
        history=list(record.get("refinement") or []), multistart=record.get("multistart"),
        message=record.get("message") or "", attempts=list(record.get("attempts") or []),
        dense=dense, state_names=tuple(state_names), control_names=tuple(control_names))
