"""The result of a solve: trajectory, status, statistics, diagnostics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional

import numpy as np

__all__ = ["Solution", "STATUS", "MESSAGES", "map_status", "status_message", "jsonable",
           "format_summary", "format_html"]

#: IPOPT ``return_status`` -> engine status (anything else is "failed").
STATUS = {
    "Solve_Succeeded": "solved",
    "Solved_To_Acceptable_Level": "acceptable",
    "Infeasible_Problem_Detected": "infeasible",
    "Maximum_Iterations_Exceeded": "iteration_limit",
    "Maximum_CpuTime_Exceeded": "time_limit",
    "Maximum_WallTime_Exceeded": "time_limit",
    "User_Requested_Stop": "interrupted",        # Ctrl-C under a caller's own SIGINT handler
}


#: What an IPOPT ``return_status`` means, in one line (the start of `Solution.message`).
MESSAGES = {
    "Solve_Succeeded": "optimal point found to the requested tolerance",
    "Solved_To_Acceptable_Level": "stopped at a point within the acceptable tolerances",
    "Infeasible_Problem_Detected": "converged to a point of locally minimal constraint violation "
                                   "(the problem may be infeasible from this guess)",
    "Search_Direction_Becomes_Too_Small": "search direction too small to make progress",
    "Diverging_Iterates": "iterates diverged (an unbounded variable grew without limit)",
    "User_Requested_Stop": "stopped by a callback",
    "Feasible_Point_Found": "feasible point found",
    "Maximum_Iterations_Exceeded": "iteration limit reached",
    "Maximum_CpuTime_Exceeded": "CPU time limit reached",
    "Maximum_WallTime_Exceeded": "wall time limit reached",
    "Restoration_Failed": "the restoration phase could not reduce the constraint violation",
    "Error_In_Step_Computation": "the linear solver could not compute a step (KKT matrix singular "
                                 "under every regularization)",
    "Not_Enough_Degrees_Of_Freedom": "more equality constraints than free variables",
    "Invalid_Problem_Definition": "invalid problem definition",
    "Invalid_Option": "invalid IPOPT option",
    "Invalid_Number_Detected": "NaN or Inf in a function or derivative evaluation",
    "Unrecoverable_Exception": "unrecoverable exception inside IPOPT",
    "NonIpopt_Exception_Thrown": "exception outside IPOPT (e.g. in a function evaluation)",
    "Insufficient_Memory": "not enough memory",
    "Internal_Error": "IPOPT internal error",
}


def status_message(return_status: str, iterations: int = 0, violation: float = float("nan")) -> str:
    """One line saying how a solve ended: raw status, iterations, meaning, last violation.

    Parameters
    ----------
    return_status : str
        The solver's raw return status (IPOPT's, or ``"exception: ..."``).
    iterations : int
        Iterations done.
    violation : float
        Constraint violation of the last iterate (omitted when NaN).

    Returns
    -------
    str
        E.g. ``"Restoration_Failed after 1 iteration: the restoration phase could not reduce
        the constraint violation (constraint violation 2.3e+00)"``.
    """
    raw = str(return_status).splitlines()[0] if return_status else "no return status"
    meaning = MESSAGES.get(raw, "")
    plural = "" if iterations == 1 else "s"
    line = f"{raw} after {int(iterations)} iteration{plural}" + (f": {meaning}" if meaning else "")
    if np.isfinite(violation):
        line += f" (constraint violation {violation:.1e})"
    return line


def map_status(return_status: str) -> str:
    """Map an IPOPT return status to one of the engine's status strings.

    Parameters
    ----------
    return_status : str
        ``solver.stats()["return_status"]``.

    Returns
    -------
    str
        One of "solved", "acceptable", "infeasible", "iteration_limit",
        "time_limit", "interrupted", "failed".
    """
    return STATUS.get(str(return_status), "failed")


def _jsonable(value):
    """Recursively convert to JSON-safe builtins (non-finite floats become None)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


#: Public name of the JSON conversion, for writers of result files.
jsonable = _jsonable


@dataclass(eq=False)
class Solution:
    """Solution of a transcribed OCP (also returned for failed solves).

    Attributes
    ----------
    status : str
        "solved", "acceptable", "infeasible", "iteration_limit", "time_limit" or "failed".
    success : bool
        True for "solved" and "acceptable".
    return_status : str
        Raw IPOPT status.
    message : str
        One line: the raw status, iterations, what it means and the last constraint
        violation (see :func:`status_message`).
    objective : float
        NaN unless the solve succeeded (a failed run has no objective, never 0.0).
    tf : float
        Final time.
    t : ndarray, shape (N+1,)
        Node times (the grid).
    x : ndarray, shape (N+1, nx)
        States at the nodes.
    u : ndarray, shape (N, nu)
        One control per interval: the piecewise-constant value, or (polynomial controls
        of collocation) the value at the interval's middle; `control` gives the exact one.
    method : str
        Transcription name; `options` holds its settings, `mesh` the mesh.
    stats : dict
        ``iterations``, ``t_build``, ``t_solve``, ``t_eval`` (seconds), all
        ``t_wall_*`` entries of ``solver.stats()``, ``compiled`` (kernels ran as C) and ``inertia_corrections`` (iterations
        in which IPOPT regularized the Hessian, each with an extra KKT factorization).
    costate_t, costate : ndarray, shapes (N,), (N, nx)
        Costate estimates at ``t[1:]`` from the continuity multipliers.
    costate_points_t, costate_points : ndarray
        Costates where the Hamiltonian is evaluated (interval ends for shooting,
        collocation points for collocation).
    hamiltonian : ndarray
        ``H = L + lambda^T f`` at `costate_points_t`.
    hamiltonian_spread : float
        ``max(H) - min(H)`` (constant H expected for autonomous problems).
    hamiltonian_u : ndarray, shape (n_points, nu)
        ``dH/du`` at `costate_points_t` (the switching functions of a control-affine
        problem): the optimal control minimizes H, so a control is at its upper bound where
        this is negative and at its lower bound where it is positive.
    hamiltonian_arc_spread : float
        The largest spread of H over a run of points with the same control (an arc of a
        bang-bang solution, or one collocation interval); NaN if no run has two points.
        Piecewise-constant controls can switch only at grid nodes, so H jumps at a switch
        that falls inside an interval even when the costates are exact: a small arc spread
        beside a large `hamiltonian_spread` says "refine the mesh at the switches", not
        "the costates are wrong".
    verification : dict
        Independent re-simulation report, see :func:`ocp.verify.verify`.
    history : list of dict
        Mesh refinement passes (empty without refinement).
    multistart : dict or None
        Multistart report (None for a single start).
    attempts : list of dict
        The retry policy's attempts (:class:`ocp.search.retry.Retry`), in order, the last
        one being this solution; empty when no retry policy ran.
    w, lam_x, lam_g : ndarray
        Raw primal point and multipliers; `signature` identifies the grid.
    dense, dense_control : callable or None
        ``times -> (len, nx)`` state and ``times -> (len, nu)`` control of the transcription
        (`dense_control` None: piecewise-constant `u`).
    state_names, control_names : tuple of str or None
        From ``OCP.state_names`` / ``control_names``; :meth:`state` and :meth:`control`
        accept them.
    """

    status: str
    success: bool
    return_status: str
    objective: float
    tf: float
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    method: str
    options: Dict[str, Any]
    mesh: Any
    stats: Dict[str, Any]
    costate_t: np.ndarray = field(repr=False)
    costate: np.ndarray = field(repr=False)
    costate_points_t: np.ndarray = field(repr=False)
    costate_points: np.ndarray = field(repr=False)
    hamiltonian: np.ndarray = field(repr=False)
    hamiltonian_spread: float = float("nan")
    hamiltonian_arc_spread: float = float("nan")
    hamiltonian_u: Optional[np.ndarray] = field(default=None, repr=False)
    verification: Dict[str, Any] = field(default_factory=dict, repr=False)
    history: List[Dict[str, Any]] = field(default_factory=list, repr=False)
    multistart: Optional[Dict[str, Any]] = field(default=None, repr=False)
    message: str = ""
    attempts: List[Dict[str, Any]] = field(default_factory=list, repr=False)
    w: Optional[np.ndarray] = field(default=None, repr=False)
    lam_x: Optional[np.ndarray] = field(default=None, repr=False)
    lam_g: Optional[np.ndarray] = field(default=None, repr=False)
    signature: Optional[tuple] = field(default=None, repr=False)
    dense: Optional[Callable[[np.ndarray], np.ndarray]] = field(default=None, repr=False)
    dense_control: Optional[Callable[[np.ndarray], np.ndarray]] = field(default=None, repr=False)
    state_names: Optional[tuple] = None
    control_names: Optional[tuple] = None

    @property
    def intervals(self) -> int:
        """Number of mesh intervals N."""
        return self.u.shape[0]

    @staticmethod
    def _index(names, name, what):
        if not names or name not in names:
            raise KeyError(f"no {what} named {name!r}; the {what}s are {list(names or [])}")
        return list(names).index(name)

    def state(self, t, at=None):
        """Dense state, faithful to the transcription; or one state by name.

        Parameters
        ----------
        t : float, array_like or str
            Times in [0, tf] (clipped); or the name of a state (``OCP.state_names``).
        at : float or array_like, optional
            With a name: the times (default: the nodes ``t``).

        Returns
        -------
        ndarray
            Shape (nx,) for a scalar `t`, else (len(t), nx); with a name, that state's
            column (a float for a scalar `at`).
        """
        if isinstance(t, str):
            i = self._index(self.state_names, t, "state")
            values = self.state(self.t if at is None else at)
            return values[..., i]
        times = np.atleast_1d(np.asarray(t, dtype=float))
        values = self.dense(np.clip(times, 0.0, self.tf))
        return values[0] if np.ndim(t) == 0 else values

    def control(self, t, at=None):
        """The control (zero-order hold, or the transcription's polynomial); or one control
        by name (``OCP.control_names``) at times `at` (default: the interval starts).

        Returns shape (nu,) for scalar `t`, else (len(t), nu); with a name, that column.
        """
        if isinstance(t, str):
            i = self._index(self.control_names, t, "control")
            values = self.control(self.t[:-1] if at is None else at)
            return values[..., i]
        times = np.atleast_1d(np.asarray(t, dtype=float))
        if self.dense_control is not None:
            values = self.dense_control(np.clip(times, 0.0, self.tf))
        else:
            k = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, self.intervals - 1)
            values = self.u[k]
        return values[0] if np.ndim(t) == 0 else values

    def summary_fields(self) -> Dict[str, Any]:
        """The labelled values of :meth:`summary` and of the notebook table (None: left out)."""
        return {
            "status": status_text(self.status, self.return_status, getattr(self, "message", None)),
            "objective": self.objective,
            "T": self.tf,
            "iterations": self.stats.get("iterations"),
            "time": self.stats.get("t_solve"),
            "method": f"{self.method}, N = {self.intervals}",
            "max defect": self.verification.get("max_defect"),
            "starts": starts_text(self.multistart),
        }

    def summary(self) -> str:
        """A few lines for people: status, objective, T, iterations, time, verification, starts.

        Like SciPy's ``OptimizeResult`` printout; no arrays. ``repr(sol)`` is the same text.
        """
        return format_summary("Solution", self.summary_fields())

    def __repr__(self) -> str:
        return self.summary()

    def _repr_html_(self) -> str:
        """The summary as a two-column table, for Jupyter."""
        return format_html("Solution", self.summary_fields())

    def to_dict(self) -> Dict[str, Any]:
        """JSON-safe summary (arrays become lists, non-finite floats None)."""
        keys = ("status", "success", "return_status", "objective", "tf", "t", "x", "u", "method",
                "options", "stats", "costate_t", "costate", "hamiltonian_spread", "hamiltonian_arc_spread",
                "verification", "history", "multistart", "message", "attempts", "state_names",
                "control_names")
        out = {key: getattr(self, key) for key in keys}
        out["mesh"] = list(self.mesh.fractions) if self.mesh is not None else None
        return _jsonable(out)


def status_text(status: str, raw: Optional[str] = None, message: Optional[str] = None) -> str:
    text = f"{status} ({raw})" if raw and raw != status else str(status)
    return f"{text}: {message}" if message else text


def starts_text(ms: Optional[Dict[str, Any]]) -> Optional[str]:
    """"6 (local optima 5.31 to 11.3)" from a multistart report, None for a single start."""
    if not ms:
        return None
    spread = ms.get("spread") or {}
    lo, hi = spread.get("min"), spread.get("max")
    if lo is None or not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{ms.get('starts')} (none succeeded)"
    return f"{ms.get('starts')} (local optima {lo:.6g} to {hi:.6g})"


def format_summary(title: str, fields: Dict[str, Any]) -> str:
    """``title`` and one ``key: value`` line per field that is not None (floats to 8 digits,
    times in seconds), right-aligned keys as in SciPy's result printout.

    Parameters
    ----------
    title : str
        First line, e.g. ``"Solution"``.
    fields : dict
        Ordered ``{label: value}``; None values are left out.

    Returns
    -------
    str
    """
    rows = [(k, v) for k, v in fields.items() if v is not None]
    width = max((len(k) for k, _ in rows), default=0)
    return "\n".join([title] + [f"  {k:>{width}}: {field_text(k, v)}" for k, v in rows])


def field_text(key: str, value: Any) -> str:
    """One value of a summary as text: floats to 8 digits, deviations as 1.234e-05, the solve
    time in seconds."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        if key == "time":
            return f"{float(value):.3g} s"
        return f"{float(value):.3e}" if key in ("max defect", "full-model deviation") else f"{float(value):.8g}"
    return str(value)


def format_html(title: str, fields: Dict[str, Any]) -> str:
    """The fields of :func:`format_summary` as a small HTML table (Jupyter's ``_repr_html_``):
    the title as its caption, one row per field that is not None, the same texts.

    Parameters
    ----------
    title : str
    fields : dict
        Ordered ``{label: value}``; None values are left out.

    Returns
    -------
    str
    """
    from html import escape

    rows = "".join(f"<tr><th style=\"text-align:right\">{escape(k)}</th>"
                   f"<td style=\"text-align:left\">{escape(field_text(k, v))}</td></tr>"
                   for k, v in fields.items() if v is not None)
    return f"<table><caption style=\"text-align:left\"><b>{escape(title)}</b></caption>{rows}</table>"
