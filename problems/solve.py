"""Solve a problem spec and turn the engine's Solution into the results contract.

The record built here is what ``solution.json`` holds: the problem as solved (parameters,
curve, level set, goal, bounds, method), the outcome (status, objective, iterations,
timings), both verifications (the engine's re-simulation of the reduced model and the full
momentum-form model), the multistart spread and the versions.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

import numpy as np

from fluid_ocp import ocp
from fluid_ocp.models.analytic.members import wrap_angle
from fluid_ocp.models.curves import Circle
from fluid_ocp.models.reduced import LEVEL_SET, STATE
from fluid_ocp.ocp.guess import Guess, from_solution
from fluid_ocp.ocp.search.multistart import multistart
from fluid_ocp.ocp.search.grid import ScreenGrid
from fluid_ocp.ocp.search.strategy import Search, search
from fluid_ocp.ocp.solution import format_html, format_summary, starts_text, status_text
from fluid_ocp.ocp.transcriptions.base import compile_setting

from .build import Built, build, gait_builders, start_sequence
from .full_check import deviations
from .holdbox import HOLD_KINDS, box_limit
from .seeds import start_guesses
from .starts import gait_periods
from .spec import ProblemError, ProblemSpec
from .status import SUCCESS, honest_status
from .tables import TRAJECTORY_SAMPLES, ResultTables, Table, result_tables

BOX_PASSES = 3           # at most this many re-solves to keep a hold in its box (_keep_in_box)
GAIT_RESOLUTION = 4        # screening intervals per period of the best gait
MAX_SCREEN_INTERVALS = 200
POLISH_SWITCHES = 0.25     # the polish also refines around bang-bang switches (ocp.search.refine)
# the screen only ranks basins, on a grid of its own (screen_grid) with compiled kernels; the
# polish and the result keep the problem's own settings. Its RK4 steps are at most a stroke /
# RK4_PER_STROKE: with one step per interval of the estimated grid, a generated body whose
# horizon was 6x the estimate screened at T = 55, at T = 90 with steps of a sixth of a stroke
RK4_PER_STROKE = 8
DEFAULT_SEARCH = Search()  # a transfer's search; solver.starts and solver.budget override


@dataclass(repr=False)
class Outcome:
    """A solve as the results contract sees it.

    Attributes
    ----------
    built : Built
    solution : ocp.Solution
        The engine's solution, in the model's own state and control order.
    record : dict
        The content of solution.json.
    tables : ResultTables
        trajectory, controls, costates as named tables (``problems.tables``).

    ``print(outcome)`` (or :meth:`summary`) gives a few lines: status, objective, T,
    iterations, solve time, both verifications and the starts; a notebook shows them as a
    table. :meth:`save` writes the result folder ``ocp solve`` writes, and
    :func:`problems.results.load` (``fluid_ocp.load``) reads one back into an Outcome.
    """

    built: Built
    solution: ocp.Solution
    record: dict
    tables: ResultTables

    @property
    def trajectory(self) -> Table:
        return self.tables.trajectory

    @property
    def controls(self) -> Table:
        return self.tables.controls

    @property
    def costates(self) -> Table | None:
        return self.tables.costates

    def save(self, folder, draw=None) -> dict:
        """Write the result folder of this solve: solution.json, trajectory.csv, controls.csv,
        costates.csv, what ``ocp solve --no-plots`` writes, through the same function
        (:func:`problems.store.write_outcome`: assembled aside and renamed into place whole).

        Parameters
        ----------
        folder : str or Path
            A new or empty folder, or a result folder written by fluid-ocp (it is replaced).
        draw : callable, optional
            ``draw(folder, record, trajectory, controls)`` draws plots into the folder before
            it is put in place; ``ocp solve`` passes ``fluid_ocp.cli.plots.save_result_plots``
            (``ocp plot FOLDER`` draws them later).

        Returns
        -------
        dict
            The record written (solution.json, with ``versions``).

        Raises
        ------
        problems.store.OutputError
            ``folder`` holds files fluid-ocp did not write (nothing is touched).
        problems.store.WriteError
            The folder could not be written (e.g. a full disk); what was there is intact.
        """
        from pathlib import Path

        from .store import write_outcome

        return write_outcome(Path(folder), self, draw=draw)

    def summary_fields(self) -> dict:
        """The labelled values of :meth:`summary` and of the notebook table (None: left out).

        N is the solution's own grid (``solution.intervals``), with the grid it was refined from
        when that differs (mesh refinement, a search's polish, a hold's box passes).
        """
        r, sol = self.record, self.solution
        return {
            "status": status_text(r["status"], sol.return_status,
                                  r.get("status_reason") or r.get("message")),
            "objective": _number(r["objective"]),
            "T": _number(r["final_time"]),
            "iterations": r["iterations"],
            "time": (r.get("timings") or {}).get("t_solve"),
            "method": f"{r['method']}, {grid_text(sol.intervals, r['options']['intervals'])}",
            "max defect": r["verification"].get("max_defect"),
            "full-model deviation": r["verification"].get("full_model_max_deviation"),
            "starts": starts_text(r.get("multistart")),
        }

    def summary(self) -> str:
        """Status, objective, T, iterations, time, verification and starts (no arrays)."""
        r = self.record
        return format_summary(f"Outcome of {r['name']} ({r['kind']})", self.summary_fields())

    def __repr__(self) -> str:
        return self.summary()

    def _repr_html_(self) -> str:
        """The summary as a two-column table, for Jupyter."""
        r = self.record
        return format_html(f"Outcome of {r['name']} ({r['kind']})", self.summary_fields())


def grid_text(intervals: int, requested: int) -> str:
    """"N = 211 (refined from 50)": the solution's grid, and the one it started from if other."""
    return f"N = {intervals}" + (f" (refined from {requested})" if requested != intervals else "")


def _number(value) -> float:
    """A record's number; null (the objective of a failed solve in a saved record) is NaN."""
    return float("nan") if value is None else value


def solve(spec: ProblemSpec, *, method: str | None = None, intervals: int | None = None,
          degree: int | None = None, starts: int | None = None, refine: bool | None = None,
          guess: Guess | None = None, max_seconds: float | None = None, max_iter: int | None = None,
          verbose: bool = False, compile: bool | None = None, budget: float | None = None,
          jobs: int | None = None, progress=None) -> Outcome:
    """Solve a validated problem; never raises for a failed solve (see ``Outcome.record``).

    A transfer with more than one start (and no `guess`) is a global search
    (:func:`ocp.search.strategy.search`): its starts (gait plans, then seeded ones,
    :mod:`problems.starts`) are screened on a grid that resolves the best plan's gait, in
    `jobs` processes (default ``solver.jobs``, else the number of cores), for at least
    `starts` starts and more while `budget` seconds last (default ``solver.budget``); the
    best few optima are then refined. Other problems use :func:`ocp.search.multistart.multistart`.

    `progress`: ``progress(done, total, best)`` after every start (see
    :func:`ocp.search.multistart.multistart`); a single start reports once, at its end.

    `compile`: kernels compiled to C and cached on disk (default ``$OCP_COMPILE``, see
    :func:`ocp.transcriptions.base.default_compile`; a transfer's search compiles unless `compile`
    is False or ``$OCP_COMPILE`` is 0/no/off, :func:`search_compile`).
    """
    sv = spec.solver
    method = method or sv["method"]
    intervals = intervals or sv["intervals"]
    degree = degree or sv["degree"]
    starts = sv["starts"] if starts is None else starts
    refine = sv["refine"] if refine is None else refine
    budget = sv["budget"] if budget is None else budget
    jobs = (sv["jobs"] or os.cpu_count() or 1) if jobs is None else jobs
    try:
        built = build(spec)
    except ProblemError:
        raise
    except (ValueError, ArithmeticError) as exc:   # e.g. the guess simulation meets NaN: before
        raise ProblemError(spec.source, "problem", f"cannot be set up: {exc}") from None  # any solve
    # the paper's scheme as starts (holds on a circle or a centred slider), unless a guess is given
    seeds, seeded = start_guesses(spec) if guess is None else ([], [])
    guess = built.guess if guess is None else guess
    checks = check_points(spec, method, degree)
    # "both": every start is solved by every transcription and the best is kept
    methods = tuple(ocp.TRANSCRIPTIONS) if method == "both" else (method,)
    # the starts are solved with the box at the nodes only (well posed on any mesh); where
    # the full model then leaves the box, _keep_in_box refines with the check points on
    discretization = ocp.Discretization(method=methods[0], degree=degree, scheme=sv["scheme"],
                                        substeps=sv["substeps"], compile=compile)
    solver = ocp.SolverOptions(nlp=sv["nlp"], ipopt={"max_iter": max_iter or sv["max_iter"]},
                               verbose=verbose, max_seconds=max_seconds)
    switches = sv["refine_switches"]          # also refine at control switches (implies refine)
    if (spec.kind == "transfer" and built.plans and starts > 1 and len(methods) == 1
            and guess is None and not seeds):
        grid = screen_grid(built, intervals)
        # a search compiles its kernels unless told not to: hundreds of solves repay the
        # compile (once per model, then from the disk cache; pure CasADi without a compiler)
        searching = replace(discretization, compile=search_compile(compile))
        # the search's own defaults (ocp.search.strategy.Search, chosen on the benchmark family)
        config = replace(DEFAULT_SEARCH, min_starts=starts,
                         max_starts=max(starts, DEFAULT_SEARCH.max_starts), seed=sv["seed"],
                         max_seconds=budget or None,
                         switches=POLISH_SWITCHES if switches is None else switches)
        sol = search(lambda: built.problem, start_sequence(built), config=config, jobs=jobs,
                     progress=progress, grid=grid, horizon=built.plans[0].horizon,
                     discretization=searching, solver=solver)
        intervals = sol.multistart["intervals"]
        sol.multistart["grid"] = sol.multistart["regrids"][-1]["why"]
    elif starts > 1 or len(methods) > 1 or seeds:
        gaits = gait_builders(built, starts - 1) if spec.kind == "transfer" else []
        builders = [lambda pr, rng, g=g: g for g in seeds] + gaits
        sol = multistart(built.problem, starts + len(seeds), sv["seed"], methods, intervals, guess,
                         builders=builders, refine=refine, switches=switches,
                         progress=progress, discretization=discretization, solver=solver)
    else:
        sol = ocp.solve(built.problem, intervals=intervals, guess=guess, refine=refine,
                        refine_switches=switches, discretization=discretization, solver=solver)
        if progress is not None:
            progress(1, 1, sol.objective if sol.success else float("nan"))
    if checks and spec.kind in HOLD_KINDS:
        sol = _keep_in_box(built, sol, discretization, solver, checks)
    if progress is not None and hasattr(progress, "phase"):
        progress.phase("check", 1)          # the full-model re-simulation (outcome)
    out = outcome(built, sol, method=sol.method, intervals=intervals, degree=degree, starts=starts)
    if progress is not None and hasattr(progress, "phase"):
        progress(1, 1)
    out.record["analytic_starts"] = seeded
    out.record["options"]["check_points"] = checks
    return out


def search_text(ms: dict) -> str:
    """The search's line of a summary: what ran, and how sure the answer is.

    E.g. "72 starts and 60 hops in 6.1 s (2 jobs, N = 50): 41 distinct optima, the best reached
    by 3 starts; estimated chance that a lower basin was missed: 9 % (unconfirmed)".
    """
    s = ms["spread"]
    if "missed" not in ms:                        # a plain multistart: no search statistics
        return (f"{ms['starts']} starts: local optima from {s['min']:.6g} to {s['max']:.6g}"
                if math.isfinite(s["min"]) else f"{ms['starts']} starts: none succeeded")
    hops = ms.get("hops") or []
    tried = sum(int(h["tries"]) for h in hops)
    hopped = f" and {tried} hops" if hops else ""
    reached = ms["reached_best"]
    by = f"by {reached} start{'s' if reached != 1 else ''}" if reached else "by a hop only"
    line = (f"{ms['starts']} starts{hopped} in {ms['seconds']['total']:.1f} s ({ms['jobs']} jobs, "
            f"N = {ms['intervals']}): {len(ms['optima'])} distinct optima, the best reached {by}; "
            f"estimated chance that a lower basin was missed: {100 * ms['missed']:.0f} %"
            f" ({'confirmed' if ms['confirmed'] else 'unconfirmed'})")
    if ms.get("cut"):
        line += "; the wall-clock budget cut the screen (the answer depends on the machine)"
    return line


def search_compile(compile: bool | None) -> bool:
    """Whether a transfer's search compiles its kernels: yes unless `compile` is False or
    ``$OCP_COMPILE`` says 0/false/no/off. Measured on transfer-circle (2 cores, the 4 s screen
    of the time, before the hops): 69-76 starts and 8.3-10.2 s wall compiled (warm disk cache),
    92 starts and 14.7 s with pure CasADi kernels in the polish."""
    return bool(compile) if compile is not None else compile_setting() is not False


def check_points(spec: ProblemSpec, method: str, degree: int) -> int:
    """Check points per interval of a hold's box (hold.check_points; 0 for other kinds).

    Default: every RK sub-step inside the interval for multiple shooting (substeps - 1), and
    `degree` points of the state polynomial for collocation.
    """
    if spec.kind not in HOLD_KINDS:
        return 0
    given = spec.hold.get("check_points")
    if given is not None:
        if method == "multiple-shooting" and spec.solver["substeps"] % (int(given) + 1):
            raise ProblemError(spec.source, "hold.check_points", "check_points + 1 must divide "
                               f"solver.substeps ({spec.solver['substeps']}) for multiple shooting")
        return int(given)
    return spec.solver["substeps"] - 1 if method == "multiple-shooting" else int(degree)


def _keep_in_box(built: Built, sol: ocp.Solution, discretization: ocp.Discretization,
                 solver: ocp.SolverOptions, checks: int) -> ocp.Solution:
    """Re-solve until the full-model re-simulation stays in the hold box (at most
    :data:`BOX_PASSES` passes), each warm-started from the previous solution, by the solution's
    own transcription with `checks` check points per interval.

    With zero-order-hold controls the body's excursion inside an interval grows with the
    square of its length: on a coarse mesh no control keeps it in the box at every sub-step
    (the NLP with check points is infeasible), which is why the starts check the nodes only.
    The first pass halves the intervals where the full model leaves the box and turns the
    check points on. Between check points the body can still bulge out by a small, nearly
    fixed amount; later passes back the box off by what the full model measured beyond it
    (the box of the NLP shrinks by that margin, the verified box stays hold.tolerance). A pass
    that fails keeps the previous solution (which ``outcome`` then reports as "unverified"
    if it is outside the box).
    """
    spec = built.spec
    tol = float(spec.hold["tolerance"])
    limit = box_limit(tol)
    goal = {"point": list(map(float, spec.hold["point"]))}
    problem, margin, passes = built.problem, 0.0, []
    for index in range(BOX_PASSES):
        if not sol.success:
            break
        full = _full_check(built, sol, built.p[:3], goal)
        by_interval = np.asarray(full.get("full_model_box_by_interval", []), float)
        if not (by_interval > limit).any():
            break
        worst = float(by_interval.max())
        if index == 0:
            mesh = sol.mesh.split(by_interval > limit)
        else:
            mesh = sol.mesh
            margin = min(margin + 1.5 * (worst - tol), 0.5 * tol)
            problem = replace(built.problem, g_lb=built.problem.g_lb + margin,
                              g_ub=built.problem.g_ub - margin)
        new = ocp.solve(problem, intervals=mesh, guess=from_solution(sol), solver=solver,
                        discretization=replace(discretization, method=sol.method, check_points=checks))
        passes.append({"intervals": sol.mesh.intervals, "box_deviation": worst,
                       "objective": sol.objective, "next_intervals": mesh.intervals,
                       "next_margin": margin, "next_status": new.status})
        if not new.success:
            break
        new.multistart, new.history = sol.multistart, sol.history
        sol = new
    sol.stats["box_refinement"] = passes
    return sol


def screen_grid(built: Built, intervals: int, resolution: float = 1.0) -> ScreenGrid:
    """The screen's grid as a function of the horizon (:class:`ocp.search.grid.ScreenGrid`):
    intervals of at most 1 / GAIT_RESOLUTION of the best plan's gait period, RK4 steps of at most
    1 / RK4_PER_STROKE of the mass's stroke (one revolution on a closed curve, a full stroke on a
    slider), at least `intervals` and at most MAX_SCREEN_INTERVALS intervals. `resolution` > 1
    makes both finer (the reference searches screen at 2)."""
    periods, stroke, circling = gait_periods(built.spec)
    full = circling if circling is not None else periods[-1]
    best = built.plans[0]
    return ScreenGrid(control_step=best.gait.period / (GAIT_RESOLUTION * resolution),
                      integration_step=full / (RK4_PER_STROKE * resolution),
                      min_intervals=intervals, max_intervals=int(MAX_SCREEN_INTERVALS * resolution))


def outcome(built: Built, sol: ocp.Solution, **settings) -> Outcome:
    spec = built.spec
    level_set = built.p[:3]
    goal = ({"target": [spec.target["x"], spec.target["y"]]} if spec.kind == "transfer"
            else {"point": list(map(float, spec.hold["point"]))})
    # the results tables keep the layout (x, y, alpha, s | s', Omega) for every curve
    Z_nodes = built.model.curve_layout(sol.x, sol.u)[0]
    full = _full_check(built, sol, level_set, goal)
    prm = spec.params
    record = {
        "name": spec.name,
        "description": spec.description,
        "kind": spec.kind,
        "parameters": prm.to_dict(),
        "parameter_set": prm.name,
        "curve": spec.curve.to_dict(),
        "shell": None if spec.shell is None else {"a": spec.shell.a, "b": spec.shell.b},
        "level_set": dict(zip(LEVEL_SET, map(float, level_set))),
        **goal,
        # a fixed mass: |s'| <= 0 (it has no s)
        "bounds": {"sdot_max": spec.bounds.get("sdot_max", 0.0), "Omega_max": spec.bounds["Omega_max"]},
        "s_limits": [_finite_or_none(spec.curve.s_min), _finite_or_none(spec.curve.s_max)],
        "start": _start(spec, Z_nodes[0]),
        "hold": spec.hold if spec.kind != "transfer" else None,
        "method": settings["method"],
        "options": {"intervals": settings["intervals"], "degree": settings["degree"],
                    "scheme": spec.solver["scheme"], "substeps": spec.solver["substeps"],
                    "starts": settings["starts"], "mesh_intervals": sol.mesh.intervals,
                    "nlp": spec.solver["nlp"]},
        "status": sol.status,
        "return_status": sol.return_status,
        "message": sol.message,
        "attempts": sol.attempts,
        "converged": bool(sol.success),
        "objective": sol.objective,
        "final_time": sol.tf,
        "iterations": sol.stats.get("iterations"),
        "timings": {k: sol.stats.get(k) for k in ("t_build", "t_solve", "t_eval", "compiled")},
        "verification": {**sol.verification, **full},
        "hamiltonian_spread": sol.hamiltonian_spread,
        "hamiltonian_arc_spread": sol.hamiltonian_arc_spread,
        "multistart": sol.multistart,
        "refinement": sol.history,
        "box_refinement": sol.stats.get("box_refinement"),
        "geometry": {"sigma": prm.sigma, "rest_centre": list(prm.rest_centre) if prm.lam else None,
                     "rest_radius": prm.rest_radius if prm.lam else None},
        "problem": spec.data,
    }
    # the honest-status rule (CONTRACTS item 1): full-model deviation, and a hold's box
    record["engine_status"] = sol.status
    record["status"], record["status_reason"] = honest_status(record)
    record["success"] = record["status"] in SUCCESS      # "converged" stays the engine's verdict
    traj, ctrl = _tables(built, sol)
    return Outcome(built, sol, record, result_tables(traj, ctrl, _costates(built, sol)))


def _start(spec: ProblemSpec, z0) -> dict:
    """The start as solved (z0 in the layout of problems.tables, continuous with the trajectory)
    and its angles wrapped to (-pi, pi]: alpha0, and s0 when s is the mass's angle on a circle
    (a slider's s is a length, a fixed mass's is 0)."""
    z0 = np.asarray(z0, float)
    alpha0, s0 = (z0[STATE.index(k)] for k in ("alpha", "s"))
    s0 = wrap_angle(s0) if isinstance(spec.curve, Circle) else float(s0)
    return {"z0": z0.tolist(), "alpha0": wrap_angle(alpha0), "s0": s0}


def _finite_or_none(v):
    return float(v) if np.isfinite(v) else None


def _full_check(built: Built, sol, level_set, goal) -> dict:
    """The full-model check of a solution, in the layout of problems.tables (s, s' = 0 for a
    fixed mass)."""
    try:
        Z, U = built.model.curve_layout(sol.x, sol.u)
        return deviations(built.spec.params, built.spec.curve, level_set, sol.t, Z, U, goal)
    except Exception as exc:  # a diverging iterate of a failed solve must still give a result
        return {"full_model_error": f"{type(exc).__name__}: {exc}"}


def _costates(built: Built, sol) -> np.ndarray:
    """costates.csv rows: t, the costates, H and dH/du at the engine's costate points
    (NaN for lambda_s and dH/ds' of a fixed mass, which has neither)."""
    lam, dH_du = np.asarray(sol.costate_points, float), np.asarray(sol.hamiltonian_u, float)
    if not built.spec.curve.moving:
        nan = np.full((len(lam), 1), np.nan)
        lam, dH_du = np.column_stack([lam, nan]), np.column_stack([nan, dH_du])
    return np.column_stack([sol.costate_points_t, lam, sol.hamiltonian, dH_du])


def _tables(built: Built, sol) -> tuple[np.ndarray, np.ndarray]:
    """trajectory.csv rows (dense samples) and controls.csv rows (zero-order hold).

    The rows at the grid nodes (every TRAJECTORY_SAMPLES-th, and the last) hold the node states
    themselves, so a saved result gives back ``sol.x`` exactly (:func:`problems.results.load`);
    the dense state at the last node is the last interval's end, which differs from the node
    by the continuity defect.
    """
    t_nodes = np.asarray(sol.t, float)
    fr = np.linspace(0.0, 1.0, TRAJECTORY_SAMPLES + 1)[:-1]
    t = np.append((t_nodes[:-1, None] + np.diff(t_nodes)[:, None] * fr).ravel(), t_nodes[-1])
    Z = np.asarray(sol.state(t), float)
    Z[::TRAJECTORY_SAMPLES] = np.asarray(sol.x, float)
    U = np.asarray(sol.control(t), float)
    W, mass = built.model.velocity.map(len(t))(Z.T, U.T, np.tile(np.array(built.p)[:, None], len(t)))
    Z, U = built.model.curve_layout(Z, U)
    traj = np.column_stack([t, Z, U, np.asarray(mass).T, np.asarray(W).T])
    ctrl = np.column_stack([t_nodes[:-1], t_nodes[1:], built.model.curve_layout(sol.x[:1], sol.u)[1]])
    return traj, ctrl
