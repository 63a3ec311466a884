"""The tasks of a search and what they return: one :class:`Run` per start, hop chain or polish.

Tasks run in worker processes (or in this one). Each process builds its problem once and keeps
the transcriptions it built, by mesh (:func:`setup`); everything else a task needs travels
with it as a :class:`Work` (the options objects), so no options live in module state. A task
never raises: a start that cannot even be simulated is a failed run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from ..guess import Guess, perturb
from ..mesh import Mesh
from ..solution import Solution
from ..solvers.registry import SolverOptions
from ..transcriptions.registry import Discretization, make_transcription
from .refine import refine

__all__ = ["Run", "Work", "setup", "screen", "hop", "polish", "HOP_SCALES"]

#: Relative sizes of a hop's perturbation, taken in turn (see :func:`hop`).
HOP_SCALES = (0.1, 0.3, 0.5)

# per process: the problem, the start builder and the transcriptions built so far, by mesh
_PROCESS: dict = {}


@dataclass(frozen=True)
class Work:
    """What every task of one search needs: the discretization and the solver options of the
    polish and the result, and the discretization of the screen and the hops (`screening`;
    None: the same). The screen and the hops solve with `solver` unverified."""

    discretization: Discretization
    solver: SolverOptions
    screening: Optional[Discretization] = None

    @property
    def screen(self) -> Discretization:
        return self.discretization if self.screening is None else self.screening

    @property
    def screen_solver(self) -> SolverOptions:
        return replace(self.solver, verify=False)


@dataclass
class Run:
    """What a task returns: the outcome and the point to warm-start from.

    `solution` is the polished solution itself, without its dense-state functions (which hold
    CasADi objects and stay in the worker): :meth:`Transcription.revive` reattaches them on the
    same grid, so the search returns exactly what its best run found.
    """

    index: int
    objective: float
    status: str
    success: bool
    seconds: float
    iterations: int = 0
    intervals: int = 0
    w: Optional[np.ndarray] = None
    lam_x: Optional[np.ndarray] = None
    lam_g: Optional[np.ndarray] = None
    signature: Optional[tuple] = None
    t: Optional[np.ndarray] = None
    x: Optional[np.ndarray] = None
    u: Optional[np.ndarray] = None
    grid: Optional[Mesh] = None
    message: str = ""
    history: Optional[list] = None
    hops_accepted: int = 0
    hops_tried: int = 0
    hop_work: int = 0
    solution: Optional[Solution] = None

    def guess(self) -> Guess:
        """A warm start (primal point and multipliers) on the run's grid; ZOH/linear elsewhere."""
        t, x, u = self.t, self.x, self.u

        def state(tq):
            tq = np.atleast_1d(np.asarray(tq, float))
            return np.column_stack([np.interp(tq, t, x[:, i]) for i in range(x.shape[1])])

        def control(tq):
            tq = np.atleast_1d(np.asarray(tq, float))
            k = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(u) - 1)
            return u[k]
        return Guess(state, control, float(t[-1]), self.w, self.lam_x, self.lam_g, self.signature)

    @property
    def mesh(self) -> Optional[Mesh]:
        """The run's own mesh (the object, not rebuilt: its grid signature is the run's)."""
        return self.grid


def setup(make_problem, make_start) -> None:
    """Process initializer: build the problem once and remember the start builder."""
    _PROCESS.clear()
    _PROCESS.update(problem=make_problem(), make_start=make_start, transcriptions={})


def _transcription(work: Work, mesh):
    """This process's screen transcription of `mesh` (built once; the polish builds its own)."""
    mesh = Mesh.coerce(mesh)
    cache = _PROCESS["transcriptions"]
    key = (work.screen, mesh.fractions)
    if key not in cache:
        cache[key] = make_transcription(_PROCESS["problem"], mesh, work.screen)
    return cache[key]


def as_run(index: int, sol: Solution, seconds: float, keep: bool = False) -> Run:
    """A task's result; with `keep`, the solution itself without its CasADi-bound functions."""
    kept = replace(sol, dense=None, dense_control=None) if keep else None
    return Run(index, float(sol.objective), sol.status, bool(sol.success and np.isfinite(sol.objective)),
               seconds, int(sol.stats.get("iterations", 0)), int(sol.u.shape[0]), sol.w, sol.lam_x,
               sol.lam_g, sol.signature, np.asarray(sol.t, float), np.asarray(sol.x, float),
               np.asarray(sol.u, float), sol.mesh, history=getattr(sol, "history", None),
               solution=kept)


def _failed(index: int, start: float, exc: Exception) -> Run:
    return Run(index, float("nan"), "failed", False, time.perf_counter() - start,
               message=f"{type(exc).__name__}: {exc}")


def screen(work: Work, index: int, mesh) -> Run:
    """Solve start `index` on `mesh` with the screen's options."""
    start = time.perf_counter()
    try:
        guess = _PROCESS["make_start"](_PROCESS["problem"], index)
        sol = _transcription(work, mesh).solve(guess, solver=work.screen_solver)
        return as_run(index, sol, time.perf_counter() - start)
    except Exception as exc:         # a start that cannot even be simulated is a failed run
        return _failed(index, start, exc)


def hop(work: Work, index: int, screened: Run, mesh, hops: int, seed: int,
        patience: Optional[int] = None, max_work: Optional[int] = None) -> Run:
    """Basin hopping (a monotonic chain) from a screened optimum on the screen's grid.

    Up to `hops` times: perturb the incumbent (:func:`ocp.guess.perturb`, relative size cycling
    through :data:`HOP_SCALES`, 4-24 random knots), solve, and keep the result when it is
    lower. The local optima of a transfer come in families (the same strokes, shifted or
    stretched), so a lower one is often a perturbation away where no fresh start reaches it.
    The chain ends early after `patience` hops in a row that found nothing lower, or once its
    work (iterations x intervals) reaches `max_work`. Deterministic: the perturbations depend
    on (`seed`, `index`) only. Returns the incumbent, with ``hops_accepted`` and ``hops_tried``.
    """
    start = time.perf_counter()
    rng = np.random.default_rng([seed, index])
    tr = _transcription(work, mesh)
    incumbent, accepted, tried, spent, idle = screened, 0, 0, 0, 0
    for k in range(hops):
        if (patience is not None and idle >= patience) or (max_work is not None and spent >= max_work):
            break
        tried, idle = tried + 1, idle + 1
        try:
            guess = perturb(incumbent.guess(), rng, HOP_SCALES[k % len(HOP_SCALES)],
                            _PROCESS["problem"].tf_bounds, knots=int(rng.integers(4, 25)))
            sol = tr.solve(guess, solver=work.screen_solver)
        except Exception:                 # a perturbation that cannot be solved is a failed hop
            continue
        spent += int(sol.stats.get("iterations", 0)) * tr.intervals
        if sol.success and np.isfinite(sol.objective) and sol.objective < incumbent.objective - 1e-9 * max(
                1.0, abs(incumbent.objective)):
            incumbent, accepted, idle = as_run(index, sol, 0.0), accepted + 1, 0
    incumbent.seconds = time.perf_counter() - start
    incumbent.hops_accepted, incumbent.hops_tried, incumbent.hop_work = accepted, tried, spent
    return incumbent


def polish(work: Work, index: int, run: Run, mesh, refine_options: dict) -> Run:
    """Mesh refinement (:func:`ocp.search.refine.refine`) from a run, with the result's options;
    the run returned keeps its solution."""
    start = time.perf_counter()
    try:
        sol = refine(_PROCESS["problem"], mesh, run.guess(), work.discretization, work.solver,
                     **refine_options)
        return as_run(index, sol, time.perf_counter() - start, keep=True)
    except Exception as exc:
        return _failed(index, start, exc)
