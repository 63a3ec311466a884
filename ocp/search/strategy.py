"""The global search: screen many starts, hop from the best, polish the few lowest.

1. **Screen.** Starts 0, 1, 2, ... (``make_start(problem, i)``, each depending on i only) are
   solved on a cheap grid in `jobs` processes. After the first ``min_starts`` and after every
   ``batch`` more, the screen asks how sure it is (:func:`how_sure`, Boender and Rinnooy Kan's
   posterior on the lower tail, :mod:`.stopping`) and stops once the estimated chance that a
   lower basin was missed is at most ``stop_at``, or at ``max_starts`` or ``max_work`` (solver
   iterations times intervals, a cost that does not depend on the machine). The decision only
   looks at the starts before the decision point, in their order, so the starts screened and
   the answer are the same for any `jobs` and any machine load; the processes are kept busy
   by solving the next starts while a decision waits, and those are discarded if it stops.
   A wall-clock cap (``max_seconds``) exists as an option: the record says when it cut.
2. **Hop** (:func:`.runs.hop`) from the ``hop_heads`` lowest distinct screened optima.
3. **Polish** the ``polish`` lowest distinct optima of the screen and the hops by mesh
   refinement with the problem's own options (:func:`.refine.refine`), in two stages.
4. The answer is the lowest polished run's own solution (never solved again, so never worse
   than the search's best run), with its grid's dense functions reattached here.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from typing import Callable, Optional

import numpy as np

from ..mesh import Mesh
from ..solution import Solution
from ..solvers.registry import SolverOptions
from ..transcriptions.registry import Discretization, make_transcription
from . import runs
from .cluster import SAME_OPTIMUM, cluster, objectives
from .grid import ScreenGrid
from .pool import Pool
from .stopping import missed_chance, tail_counts

__all__ = ["Search", "search", "how_sure"]

#: Times the screen may start again on a finer grid (see `grid` of :func:`search`).
MAX_REGRIDS = 2


def _check(condition: bool, message: str) -> None:
    if not condition:
        raise ValueError(message)


@dataclass(frozen=True)
class Search:
    """How :func:`search` runs (validated when made; every default chosen on the benchmark
    family of ``benchmarks/family_bench.py``, not on one problem).

    Attributes
    ----------
    min_starts, max_starts : int
        Starts always screened, and the most ever screened.
    batch : int
        Starts between two decisions to stop.
    pilot : int
        Starts after which the horizon they found may ask for a finer grid (see `grid` of
        :func:`search`).
    stop_at : float
        Stop screening when the estimated chance that a lower basin was missed is at most this.
    tail : float
        Relative width of the lower tail of screened optima the chance is estimated on.
    confirm_at : float
        The answer is called confirmed when its chance of a missed lower basin is at most this.
    hops, hop_heads : int
        Basin hops from each of the `hop_heads` lowest distinct screened optima (0: none).
    patience, max_hop_work : int, optional
        A hop chain ends after `patience` hops in a row found nothing lower; all chains together
        do at most `max_hop_work` work (an equal share each). None: no such end.
    polish, finish, first_passes, max_passes : int
        The `polish` lowest distinct optima get `first_passes` refinement passes, then the
        `finish` lowest of them the rest up to `max_passes` (`finish` None: all of them).
    polish_within : float
        Only optima within this relative distance of the lowest are polished (an optimum far
        above it does not refine below it).
    tol, switches : float
        Refinement tolerance and switch refinement (:func:`ocp.search.refine.refine`).
    rel : float
        Relative difference of two objectives counted as one optimum: the record's ``optima``,
        the tail's distinct optima and the optima picked to polish. Screened optima closer than
        `distinct` still refine to different optima (transfer-slider's 6.61877 came from its
        5th lowest screened optimum), and merging them made the stopping rule call an answer
        1.0-1.4 % high confirmed.
    distinct : float
        Relative difference below which two screened optima count as one basin when the
        search picks the optima to hop from: the screen's own discretization error (optima of
        a coarse grid this close often refine to the same optimum).
    seed : int
        Seeds the hops' perturbations.
    max_work : int, optional
        The most work the screen may do, in solver iterations times intervals
        (:func:`work_done`): a cap on its cost that, unlike a clock, gives the same answer on
        every machine. None: none.
    max_seconds : float, optional
        A wall-clock cap on the screen (no decision after it); the answer then depends on the
        machine, and the record's ``cut`` says so. None (default): no clock.
    """

    min_starts: int = 16
    max_starts: int = 96
    batch: int = 8
    pilot: int = 8
    stop_at: float = 0.05
    tail: float = 0.01
    confirm_at: float = 0.05
    hops: int = 12
    hop_heads: int = 6
    patience: Optional[int] = 5
    max_hop_work: Optional[int] = 800_000
    polish: int = 4
    polish_within: float = 0.02
    finish: Optional[int] = 2
    first_passes: int = 3
    max_passes: int = 6
    tol: float = 1e-6
    switches: Optional[float] = 0.25
    rel: float = SAME_OPTIMUM
    distinct: float = 2e-3
    seed: int = 0
    max_work: Optional[int] = 800_000
    max_seconds: Optional[float] = None

    def __post_init__(self):
        for name in ("min_starts", "max_starts", "batch", "pilot", "polish", "first_passes", "max_passes"):
            value = getattr(self, name)
            _check(isinstance(value, (int, np.integer)) and value >= 1,
                   f"Search.{name} must be a positive integer, got {value!r}")
        for name in ("hops", "hop_heads", "seed"):
            value = getattr(self, name)
            _check(isinstance(value, (int, np.integer)) and value >= 0,
                   f"Search.{name} must be a non-negative integer, got {value!r}")
        _check(self.max_starts >= self.min_starts,
               f"Search.max_starts ({self.max_starts}) must be >= min_starts ({self.min_starts})")
        for name in ("stop_at", "confirm_at"):
            _check(0.0 <= getattr(self, name) <= 1.0, f"Search.{name} must be in [0, 1]")
        _check(min(self.tail, self.rel, self.distinct, self.polish_within) >= 0.0,
               "Search.tail, rel, distinct and polish_within must be >= 0")
        _check(self.finish is None or self.finish >= 1, "Search.finish must be None or >= 1")
        _check(self.switches is None or 0.0 < self.switches <= 1.0, "Search.switches must be in (0, 1]")
        _check(self.max_seconds is None or self.max_seconds > 0, "Search.max_seconds must be > 0")
        _check(self.max_work is None or self.max_work > 0, "Search.max_work must be > 0")
        _check(self.max_hop_work is None or self.max_hop_work > 0, "Search.max_hop_work must be > 0")
        _check(self.patience is None or self.patience >= 1, "Search.patience must be >= 1")


def how_sure(values, config: Search, best: Optional[float] = None) -> dict:
    """The screen's evidence: lower-tail starts ``n`` and their distinct optima ``w``
    (:func:`.stopping.tail_counts` at ``rel``, relative to `best` when an optimum below the
    screen's is known) and ``missed``, the estimated chance that a lower basin was missed."""
    n, w = tail_counts(values, config.tail, config.rel, best)
    return {"tail_starts": n, "tail_optima": w, "missed": missed_chance(n, w)}


def work_done(done) -> int:
    """The work of some runs in a machine-independent unit: solver iterations times intervals
    (an iteration's cost grows with the grid); deterministic, unlike seconds."""
    return int(sum(r.iterations * max(r.intervals, 1) for r in done))


def _decision_points(config: Search):
    """The screened counts after which the screen may stop."""
    n = config.min_starts
    while n < config.max_starts:
        yield n
        n += config.batch
    yield config.max_starts


def _screen(pool: Pool, work: runs.Work, mesh, config: Search, jobs: int, t0: float,
            report: Callable[[runs.Run], None], regrid: Callable[[list], object] = lambda done: None
            ) -> tuple[list, dict, bool, object]:
    """Screened runs in index order, the last decision's evidence, whether the clock cut, and
    what `regrid(done)` returned at the first decision when it asked for the screen to start
    again on another grid (None: it did not)."""
    done: list = []
    points = _decision_points(config)
    stop_at = next(points)
    evidence, cut, again = {}, False, None
    if pool.local:
        submit = None
    else:
        pending: dict = {}
        submit = 0
    while True:
        if submit is None:                      # this process: one start after another
            done.append(runs.screen(work, len(done), mesh))
        else:                                   # keep every worker busy, take results in order
            while len(pending) < 2 * jobs and submit < config.max_starts and not cut:
                pending[submit] = pool.submit(runs.screen, work, submit, mesh)
                submit += 1
            done.append(pending.pop(len(done)).result())
        report(done[-1])
        if len(done) == min(config.pilot, config.max_starts):
            again = regrid(done)
            if again is not None:
                break
        if len(done) < stop_at:
            continue
        evidence = how_sure(objectives(done), config)
        cut = config.max_seconds is not None and time.monotonic() - t0 >= config.max_seconds
        spent = work_done(done)
        evidence["work"] = spent
        if (evidence["missed"] <= config.stop_at or len(done) >= config.max_starts or cut
                or (config.max_work is not None and spent >= config.max_work)):
            break
        stop_at = next(points)
    if submit is not None:
        for fut in pending.values():
            fut.cancel()
    return done, evidence, cut, again


def search(make_problem: Callable[[], object], make_start, *, mesh=50, config: Search = Search(),
           jobs: int = 1, discretization: Discretization = Discretization(),
           solver: SolverOptions = SolverOptions(), screen: Optional[Discretization] = None,
           grid: Optional[ScreenGrid] = None, horizon: Optional[float] = None,
           progress: Optional[Callable[[int, int, float], None]] = None) -> Solution:
    """Screen, hop, polish (see the module docstring); return the best polished solution.

    Parameters
    ----------
    make_problem : callable
        ``make_problem() -> OCP``; each worker process calls it once (picklable when the
        platform cannot fork).
    make_start : callable
        ``make_start(problem, i) -> Guess``, the i-th start; it must depend on i only.
    mesh : Mesh or int
        Grid of the screen and the hops.
    config : Search
        The search's settings.
    jobs : int
        Worker processes (the answer does not depend on it).
    discretization, solver : Discretization, SolverOptions
        The options of the polish and the result.
    screen : Discretization, optional
        The discretization of the screen and the hops (e.g. one RK4 step per interval and
        compiled kernels; default `discretization`); they solve with `solver`, unverified.
        Compiled kernels are built here once before the workers start.
    grid, horizon : ScreenGrid, float, optional
        The screen's grid from the estimated `horizon` (`mesh` and the screen's substeps are
        then ignored); after the first ``pilot`` starts, when the horizon they found asks
        for a finer grid (:meth:`ScreenGrid.finer`), the screen starts again on it (twice at
        most; the record's ``regrids`` lists the grids).
    progress : callable, optional
        ``progress(done, total, best)`` after every screened start (`total` is ``max_starts``,
        the most the screen may run). A display with a ``phase(name, total)`` method is told
        each phase ("screen", "hops", "polish", "finish") and then counts that phase's tasks.

    Returns
    -------
    Solution
        With ``multistart``: ``starts`` screened, their ``objectives`` and ``statuses``,
        ``optima`` (distinct optima of the screen and the hops, lowest first: ``objective``
        and ``count``), ``reached_best`` (screened starts in the answer's optimum), ``missed``
        (estimated chance that a lower basin was missed) with ``tail_starts`` and
        ``tail_optima``, ``confirmed`` (``missed`` at most ``confirm_at``), ``best`` (the lowest
        member of the answer's optimum: a start, or hop head j as ``starts + j``), ``hops``,
        ``polished``, ``intervals``, ``seconds`` {build, screen, hop, polish, finish, total},
        ``jobs``, ``cut`` (the clock stopped the screen), ``search`` (the settings) and
        ``spread``.
    """
    t0 = time.monotonic()
    regrids = []
    if grid is not None:
        (mesh, substeps) = layout = grid.at(horizon)
        screen = replace(screen or discretization, substeps=substeps)
        regrids.append({"horizon": float(horizon), "intervals": layout[0], "substeps": layout[1],
                        "why": grid.describe(layout, horizon)})
    work = runs.Work(discretization, solver, screen)
    t_build = 0.0
    best_so_far = [math.inf]

    def prepare(work, mesh):
        """Compile once here (to the disk cache), not once per worker."""
        tic = time.monotonic()
        if jobs > 1:
            for phase in (work.screen, work.discretization):
                if phase.compile:
                    make_transcription(make_problem(), mesh, phase)
        return time.monotonic() - tic

    def finer(done):
        """A finer grid for the horizon the first starts found (see `grid`), or None."""
        good = [r for r in done if r.success and r.t is not None]
        if grid is None or not good or len(regrids) > MAX_REGRIDS:
            return None
        found = float(min(good, key=lambda r: r.objective).t[-1])
        layout = grid.finer((regrids[-1]["intervals"], regrids[-1]["substeps"]), found)
        if layout is not None:
            regrids.append({"horizon": found, "intervals": layout[0], "substeps": layout[1],
                            "why": grid.describe(layout, found)})
        return layout

    shows_phases = progress is not None and hasattr(progress, "phase")

    def tell(run: runs.Run, done: int, total: int, show: bool):
        """Keep the best so far and, if `show`, show it with the count of the phase."""
        if run.success:
            best_so_far[0] = min(best_so_far[0], run.objective)
        if show:
            progress(done, total, best_so_far[0] if math.isfinite(best_so_far[0]) else None)

    def report(run: runs.Run):
        tell(run, run.index + 1, config.max_starts, progress is not None)

    def phase(name: str, total: int):
        """A new phase on a progress display that shows phases (a ``phase`` method); a counter
        ``on_result`` for its tasks."""
        if shows_phases:
            progress.phase(name, total)
        count = [0]

        def on_result(run):
            count[0] += 1
            tell(run, count[0], total, shows_phases)
        return on_result

    t_build += prepare(work, mesh)
    pool = Pool(jobs, runs.setup, (make_problem, make_start))
    try:
        phase("screen", config.max_starts)
        while True:
            screened, evidence, cut, layout = _screen(pool, work, mesh, config, jobs, t0, report, finer)
            if layout is None:
                break
            mesh = layout[0]
            work = runs.Work(work.discretization, work.solver, replace(work.screen, substeps=layout[1]))
            best_so_far[0] = math.inf
            phase(f"screen on N = {layout[0]}", config.max_starts)
            t_build += prepare(work, mesh)
        t_screen = time.monotonic()
        groups = cluster(objectives(screened), config.distinct)
        hop_from = [g[0] for g in groups[:config.hop_heads]] if config.hops > 0 else []
        chain_work = None if config.max_hop_work is None else config.max_hop_work // max(len(hop_from), 1)
        hopped = pool.map_within(runs.hop, [(work, i, screened[i], mesh, config.hops, config.seed,
                                             config.patience, chain_work)
                                            for i in hop_from], None, len(hop_from), jobs,
                                 phase("hops", len(hop_from)) if hop_from else None)
        t_hop = time.monotonic()
        candidates = screened + hopped        # hop j is candidate len(screened) + j
        values = objectives(candidates)
        groups = cluster(values, config.distinct)
        optima = cluster(values, config.rel)      # the record's optima and the polish's heads
        heads = _polish_heads(values, optima, config)
        polished = _polish(pool, work, candidates, heads, mesh, config, jobs, phase)
    finally:
        pool.close()
    t_polish = time.monotonic()
    pv = objectives(polished)
    k = int(np.nanargmin(pv)) if np.isfinite(pv).any() else 0
    winner = polished[k]
    sol = _answer(make_problem(), work, winner, mesh)
    t_finish = time.monotonic()
    best_group = next((g for g in groups if heads[k] in g), [heads[k]])
    n_screen = len(screened)
    sure = how_sure(values[:n_screen], config, best=float(values[heads[k]]) if winner.success else None)
    good = values[:n_screen][np.isfinite(values[:n_screen])]
    low, high = (float(good.min()), float(good.max())) if good.size else (np.nan, np.nan)
    sol.history = winner.history or []
    sol.multistart = {
        "starts": n_screen,
        "objectives": [float(r.objective) for r in screened],
        "statuses": [r.status for r in screened],
        "methods": [work.screen.method] * n_screen,
        "optima": [{"objective": float(values[g[0]]), "count": len(g)} for g in optima],
        "reached_best": sum(1 for i in best_group if i < n_screen),
        **sure,
        "confirmed": bool(winner.success and sure["missed"] <= config.confirm_at),
        "stopped_at": evidence,
        "best": int(heads[k]),
        "hops": [{"from": int(i), "screened": float(values[i]), "objective": float(r.objective),
                  "tries": r.hops_tried, "accepted": r.hops_accepted, "work": r.hop_work}
                 for i, r in zip(hop_from, hopped)],
        "polished": [{"start": int(i), "objective": float(r.objective), "status": r.status,
                      "intervals": r.intervals} for i, r in zip(heads, polished)],
        "intervals": Mesh.coerce(mesh).intervals,
        "substeps": work.screen.substeps,
        "regrids": regrids,
        "jobs": int(jobs),
        "cut": bool(cut),
        "search": asdict(config),
        "seconds": {"build": t_build, "screen": t_screen - t0 - t_build, "hop": t_hop - t_screen,
                    "polish": t_polish - t_hop, "finish": t_finish - t_polish, "total": t_finish - t0},
        "spread": {"min": low, "max": high,
                   "relative": (high - low) / max(1.0, abs(low)) if good.size else np.nan},
    }
    return sol


def _polish_heads(values, groups, config: Search) -> list[int]:
    """The lowest member of each of the `polish` lowest distinct optima within `polish_within`
    of the lowest ([0] when none succeeded)."""
    if not groups:
        return [0]
    low = values[groups[0][0]]
    return [g[0] for g in groups[:config.polish]
            if values[g[0]] <= low + config.polish_within * max(1.0, abs(low))]


def _polish(pool, work, candidates, heads, mesh, config: Search, jobs: int, phase) -> list:
    """Refine the candidates `heads`: `first_passes` passes each, then the `finish` lowest to
    `max_passes` (the later passes, on the finest meshes, cost the most and rarely reorder)."""
    staged = config.finish is not None and config.max_passes > config.first_passes and len(heads) > config.finish
    first = dict(tol=config.tol, max_passes=config.first_passes if staged else config.max_passes,
                 switches=config.switches)
    polished = pool.map_within(runs.polish, [(work, i, candidates[i], candidates[i].mesh or mesh, first)
                                             for i in heads], None, len(heads), jobs,
                               phase("polish", len(heads)))
    if not staged:
        return polished
    pv = objectives(polished)
    best = [j for j in np.argsort(pv, kind="stable") if np.isfinite(pv[j])][:config.finish]
    # the first pass of the rest re-solves the candidate's own mesh (warm, a few iterations)
    # before splitting it: the passes of stage 1's mesh are not repeated
    rest = dict(first, max_passes=config.max_passes - config.first_passes + 1)
    more = pool.map_within(runs.polish, [(work, heads[j], polished[j], polished[j].mesh, rest)
                                         for j in best], None, len(best), jobs,
                           phase("finish", len(best)))
    for j, run in zip(best, more):
        if run.success:          # a failed continuation keeps the candidate's stage 1
            run.history = (polished[j].history or []) + (run.history or [])[1:]
            run.seconds += polished[j].seconds
            polished[j] = run
    return polished


def _answer(problem, work: runs.Work, winner: runs.Run, mesh) -> Solution:
    """The winner's own solution on its grid, in this process; a failed search's first start
    solved here (so that a failure is still a complete Solution)."""
    tr = make_transcription(problem, winner.mesh or mesh, work.discretization)
    if winner.solution is not None:
        return tr.revive(winner.solution)
    return tr.solve(winner.guess() if winner.t is not None else None, solver=work.solver)
