"""Globalization: solve from several seeded initial guesses, keep the best."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from ..guess import Guess, linear_guess, perturb
from ..solution import Solution
from ..transcriptions.registry import solve_single
from .pool import Pool
from .refine import refine as refine_solve

__all__ = ["multistart", "search", "cluster", "Run"]


def multistart(problem, starts: int = 4, seed: int = 0,
               methods: Sequence[str] = ("multiple-shooting",), mesh=50,
               guess: Optional[Guess] = None,
               builders: Sequence[Callable[[object, np.random.Generator], Guess]] = (),
               scale: float = 0.2, refine: bool = False, tol: float = 1e-6, max_passes: int = 5,
               switches: Optional[float] = None,
               progress: Optional[Callable[[int, int, float], None]] = None, **options) -> Solution:
    """Solve from `starts` initial guesses for every method; return the best success.

    Guesses, in order: the base guess (`guess` or the linear guess), one per
    builder ``builder(problem, rng) -> Guess``, then random perturbations of
    the base guess (:func:`ocp.guess.perturb`), truncated to `starts`. All
    randomness comes from ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    problem : OCP
    starts : int
        Number of initial guesses (each solved with every method).
    seed : int
    methods : sequence of str
        Transcriptions to run, e.g. both registered ones.
    mesh : Mesh or int
    guess : Guess, optional
    builders : sequence of callables
    scale : float
        Relative size of the random perturbations.
    refine, tol, max_passes, switches
        Refine each start (see :func:`ocp.search.refine.refine`); `switches` implies `refine`.
    progress : callable, optional
        ``progress(done, total, best)`` after every run: runs finished, runs planned and the
        best successful objective so far (NaN before the first success). The caller draws it.
    **options
        Transcription and solve options.

    Returns
    -------
    Solution
        The successful solution with the lowest objective (the first run if
        none succeeded), with ``multistart``: ``starts`` (runs made),
        ``objectives``, ``statuses``, ``methods``, ``best`` (index) and
        ``spread`` ``{"min", "max", "relative"}`` over successful runs.
    """
    if starts < 1:
        raise ValueError(f"starts must be >= 1, got {starts}")
    rng = np.random.default_rng(seed)
    base = linear_guess(problem) if guess is None else guess
    # builders beyond the number of starts are never called (a builder may simulate)
    guesses = [base] + [build(problem, rng) for build in builders[:max(starts - 1, 0)]]
    while len(guesses) < starts:
        guesses.append(perturb(base, rng, scale, problem.tf_bounds))
    guesses = guesses[:starts]
    runs, used = [], []
    total, best_so_far = len(guesses) * len(methods), float("nan")
    for start in guesses:
        for method in methods:
            if refine or switches is not None:       # switch refinement implies refinement
                runs.append(refine_solve(problem, method, mesh, start, tol, max_passes,
                                         switches=switches, **options))
            else:
                runs.append(solve_single(problem, method, mesh, start, **options))
            used.append(method)
            if runs[-1].success and np.isfinite(runs[-1].objective):
                best_so_far = float(np.fmin(best_so_far, runs[-1].objective))
            if progress is not None:
                progress(len(runs), total, best_so_far)
    good = [i for i, s in enumerate(runs) if s.success and np.isfinite(s.objective)]
    best = min(good, key=lambda i: runs[i].objective) if good else 0
    values = np.array([runs[i].objective for i in good])
    low, high = (float(values.min()), float(values.max())) if good else (np.nan, np.nan)
    runs[best].multistart = {
        "starts": len(runs),
        "objectives": [float(s.objective) for s in runs],
        "statuses": [s.status for s in runs],
        "methods": used,
        "best": best,
        "spread": {"min": low, "max": high,
                   "relative": (high - low) / max(1.0, abs(low)) if good else np.nan},
    }
    return runs[best]


# ---------------------------------------------------------------------------------------------
# Screen, then polish: many starts in parallel processes within a time budget
# ---------------------------------------------------------------------------------------------
#: Relative objective difference within which two local optima count as the same one.
SAME_OPTIMUM = 1e-4

_WORK: dict = {}          # per process: the problem, the start sequence and cached transcriptions


@dataclass
class Run:
    """What a worker returns for one start: the outcome and the point to warm-start from."""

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
    fractions: Optional[tuple] = None
    message: str = ""
    history: Optional[list] = None
    hops_accepted: int = 0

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


def _init_worker(make_problem, make_start, method, options, screen_options=None):
    _WORK.clear()
    _WORK.update(problem=make_problem(), make_start=make_start, method=method, options=options,
                 screen_options={**options, **(screen_options or {})}, transcriptions={})


def _transcription(mesh):
    """The cached screen transcription of `mesh` (the screen's options; the polish builds its
    own through :func:`ocp.search.refine.refine`)."""
    from ..mesh import Mesh
    from ..transcriptions.registry import make_transcription, split_options

    mesh = Mesh.coerce(mesh)
    cache = _WORK["transcriptions"]
    if mesh.fractions not in cache:
        build, _ = split_options(_WORK["screen_options"])
        cache[mesh.fractions] = make_transcription(_WORK["problem"], _WORK["method"], mesh, **build)
    return cache[mesh.fractions]


def _as_run(index: int, sol: Solution, seconds: float) -> Run:
    return Run(index, float(sol.objective), sol.status, bool(sol.success and np.isfinite(sol.objective)),
               seconds, int(sol.stats.get("iterations", 0)), int(sol.u.shape[0]), sol.w, sol.lam_x,
               sol.lam_g, sol.signature, np.asarray(sol.t, float), np.asarray(sol.x, float),
               np.asarray(sol.u, float), sol.mesh.fractions, history=getattr(sol, "history", None))


def _screen_task(index: int, mesh) -> Run:
    """Solve start `index` on `mesh` in this process (never raises)."""
    import time

    from ..transcriptions.registry import split_options

    start = time.perf_counter()
    try:
        guess = _WORK["make_start"](_WORK["problem"], index)
        _, run = split_options(_WORK["screen_options"])
        sol = _transcription(mesh).solve(guess, **{**run, "verify": False})
        return _as_run(index, sol, time.perf_counter() - start)
    except Exception as exc:         # a start that cannot even be simulated is a failed run
        return Run(index, float("nan"), "failed", False, time.perf_counter() - start,
                   message=f"{type(exc).__name__}: {exc}")


#: Relative sizes of a hop's perturbation, taken in turn (see :func:`_hop_task`).
HOP_SCALES = (0.1, 0.3, 0.5)


def _hop_task(index: int, screened: Run, mesh, hops: int, seed: int) -> Run:
    """Basin hopping from a screened optimum, in this process (never raises).

    `hops` times: perturb the incumbent (:func:`ocp.guess.perturb`, relative size cycling
    through :data:`HOP_SCALES`, 4-24 random knots), solve on the screen's transcription, and
    keep the result when it is lower. The local optima of a transfer come in families (the
    same strokes, shifted or stretched), so a lower one is often a perturbation away where no
    fresh start reaches it. Deterministic: the perturbations depend on (`seed`, `index`) only.
    The returned run is the incumbent, with ``hops_accepted`` set.
    """
    import time

    from ..transcriptions.registry import split_options

    start = time.perf_counter()
    rng = np.random.default_rng([seed, index])
    _, run = split_options(_WORK["screen_options"])
    tr = _transcription(mesh)
    incumbent, accepted = screened, 0
    for k in range(hops):
        try:
            guess = perturb(incumbent.guess(), rng, HOP_SCALES[k % len(HOP_SCALES)],
                            _WORK["problem"].tf_bounds, knots=int(rng.integers(4, 25)))
            sol = tr.solve(guess, **{**run, "verify": False})
        except Exception:                 # a perturbation that cannot be solved is a failed hop
            continue
        if sol.success and np.isfinite(sol.objective) and sol.objective < incumbent.objective - 1e-9 * max(
                1.0, abs(incumbent.objective)):
            incumbent, accepted = _as_run(index, sol, 0.0), accepted + 1
    incumbent.seconds = time.perf_counter() - start
    incumbent.hops_accepted = accepted
    return incumbent


def _polish_task(index: int, screened: Run, mesh, refine_options: dict) -> Run:
    """Mesh refinement (:func:`ocp.search.refine.refine`) from a screened run, in this process."""
    import time

    start = time.perf_counter()
    try:
        sol = refine_solve(_WORK["problem"], _WORK["method"], mesh, screened.guess(), **refine_options,
                           **_WORK["options"])
        return _as_run(index, sol, time.perf_counter() - start)
    except Exception as exc:
        return Run(index, float("nan"), "failed", False, time.perf_counter() - start,
                   message=f"{type(exc).__name__}: {exc}")


class _Pool(Pool):
    """`jobs` processes (fork where available: CasADi objects do not pickle, the problem is
    inherited or rebuilt by `make_problem`), or this process when jobs == 1; the workers'
    lifetime and ``map_within`` are :class:`.pool.Pool`'s."""

    def __init__(self, jobs, make_problem, make_start, method, options, screen_options=None):
        super().__init__(jobs, _init_worker, (make_problem, make_start, method, options, screen_options))


def _reporter(progress, planned: int):
    """An ``on_result`` for :meth:`_Pool.map_within` that calls ``progress(done, total, best)``."""
    if progress is None:
        return None
    state = {"done": 0, "best": math.inf}

    def on_result(sol):
        state["done"] += 1
        if sol.success and math.isfinite(sol.objective):
            state["best"] = min(state["best"], sol.objective)
        best = state["best"] if math.isfinite(state["best"]) else None
        progress(state["done"], max(planned, state["done"]), best)
    return on_result


def _objectives(runs) -> np.ndarray:
    """The runs' objectives, NaN where a run failed."""
    return np.array([r.objective if r.success else np.nan for r in runs])


def cluster(objectives, rel: float = SAME_OPTIMUM) -> list[list[int]]:
    """Group indices of finite objectives into optima: sorted, a new group when the next value
    is more than `rel` (relative, to max(1, |f|)) above the group's lowest. Lowest group first."""
    order = [i for i in np.argsort(objectives, kind="stable") if np.isfinite(objectives[i])]
    groups: list[list[int]] = []
    for i in order:
        if groups and objectives[i] - objectives[groups[-1][0]] <= rel * max(1.0, abs(objectives[groups[-1][0]])):
            groups[-1].append(int(i))
        else:
            groups.append([int(i)])
    return groups


def search(make_problem: Callable[[], object], make_start: Callable[[object, int], Guess], *,
           method: str = "multiple-shooting", mesh=50, min_starts: int = 4,
           max_starts: int = 1000, budget: Optional[float] = None, jobs: int = 1, polish: int = 2,
           tol: float = 1e-6, max_passes: int = 4, switches: Optional[float] = None,
           rel: float = SAME_OPTIMUM, screen_options: Optional[dict] = None,
           hops: int = 0, hop_heads: int = 4, seed: int = 0, finish: Optional[int] = None,
           first_passes: int = 3,
           progress: Optional[Callable[[int, int, float], None]] = None, **options) -> Solution:
    """Screen many starts on `mesh`, then polish the best few distinct optima by refinement.

    Parameters
    ----------
    make_problem : callable
        ``make_problem() -> OCP``; each worker process calls it once (picklable when the
        platform cannot fork).
    make_start : callable
        ``make_start(problem, i) -> Guess``, the i-th start; it must depend on i only, so the
        result is the same for any `jobs`.
    method, mesh : str, Mesh or int
        Transcription and grid of the screening (choose a grid that resolves the controls).
    min_starts, max_starts : int
        Starts 0 .. min_starts - 1 always run; further ones run while `budget` lasts.
    budget : float, optional
        Seconds of wall time for the screening (None: exactly `min_starts` starts).
    jobs : int
        Worker processes.
    polish : int
        Distinct optima (lowest first) refined with :func:`ocp.search.refine.refine`.
    tol, max_passes, switches
        Refinement settings.
    rel : float
        Relative objective difference of two optima counted as one.
    screen_options : dict, optional
        Transcription and solve options of the screen only, over `options` (e.g. a cheaper
        integrator and compiled kernels: the screen only ranks basins; the polish and the
        result use `options`). Compiled kernels (``compile`` in either) are built once here,
        before the workers start, so that they load the library instead of compiling it each.
    finish, first_passes : int
        A polish in two stages: the `polish` candidates get `first_passes` refinement passes,
        then only the `finish` lowest of them the remaining ``max_passes - first_passes``
        (the later passes, on the finest meshes, cost the most and rarely reorder the
        candidates). None: every candidate gets `max_passes`.
    hops, hop_heads, seed : int
        Basin hopping between the screen and the polish: from each of the `hop_heads` lowest
        distinct screened optima, `hops` perturbations on the screen's grid, each kept when
        lower (:func:`_hop_task`; a fixed count, not a time, so the result does not depend on
        the machine; `seed` seeds the perturbations). 0 hops: none.
    progress : callable, optional
        ``progress(done, total, best)`` after every screened start (as in :func:`multistart`;
        with a `budget` the total grows with the starts run).

    Returns
    -------
    Solution
        The best polished solution (solved again here from its warm start, so it is complete),
        with ``multistart``: ``starts`` run, ``objectives`` and ``statuses`` of the screen,
        ``optima`` (distinct optima of the screen and the hops, lowest first: ``objective``
        and ``count``), ``reached_best`` (screened starts and hops in the optimum that
        polished best), ``confirmed`` (more than one reached it), ``best`` (its lowest
        member: a start, or hop j as ``starts + j``), ``hops`` (per hopping head: the screened
        start it left, its end, the perturbations tried and accepted), ``polished``,
        ``intervals``, ``seconds`` {screen, polish, total}, ``jobs``, ``budget`` and ``spread``.
    """
    import time

    from ..mesh import Mesh
    from ..transcriptions.registry import solve_single

    if min_starts < 1:
        raise ValueError(f"min_starts must be >= 1, got {min_starts}")
    t0 = time.monotonic()
    if jobs > 1:          # compile once here (to the disk cache), not once per worker
        from ..transcriptions.registry import make_transcription, split_options
        for phase in ({**options, **(screen_options or {})}, options):
            if phase.get("compile"):
                make_transcription(make_problem(), method, mesh, **split_options(phase)[0])
    t_build = time.monotonic() - t0
    deadline = None if budget is None else time.monotonic() + budget
    pool = _Pool(jobs, make_problem, make_start, method, options, screen_options)
    try:
        screened = pool.map_within(_screen_task, [(i, mesh) for i in range(max(min_starts, max_starts))],
                                   deadline, min_starts, jobs, _reporter(progress, min_starts))
        t_screen = time.monotonic() - t0
        values = _objectives(screened)
        groups = cluster(values, rel)
        hop_from = [g[0] for g in groups[:hop_heads]] if hops > 0 else []
        hopped = pool.map_within(_hop_task, [(i, screened[i], mesh, hops, seed) for i in hop_from],
                                 None, len(hop_from), jobs)
        t_hop = time.monotonic() - t0 - t_screen
        # the candidates: every screened start, then every hop's end (index len(screened) + j)
        runs = screened + hopped
        values = _objectives(runs)
        groups = cluster(values, rel)
        heads = [g[0] for g in groups[:polish]] or [0]
        staged = finish is not None and max_passes > first_passes and len(heads) > finish
        refine_options = dict(tol=tol, max_passes=first_passes if staged else max_passes, switches=switches)
        polished = pool.map_within(_polish_task, [(i, runs[i], Mesh(runs[i].fractions) if runs[i].fractions else mesh,
                                                   refine_options) for i in heads], None, len(heads), jobs)
        if staged:
            pv = _objectives(polished)
            best = [j for j in np.argsort(pv, kind="stable") if np.isfinite(pv[j])][:finish]
            # the first pass of the rest re-solves the candidate's own mesh (warm, a few
            # iterations) before splitting it: the passes of stage 1's mesh are not repeated
            rest = dict(refine_options, max_passes=max_passes - first_passes + 1)
            more = pool.map_within(_polish_task, [(heads[j], polished[j], Mesh(polished[j].fractions), rest)
                                                  for j in best], None, len(best), jobs)
            for j, run in zip(best, more):
                if run.success:          # a failed continuation keeps the candidate's stage 1
                    run.history = (polished[j].history or []) + (run.history or [])[1:]
                    run.seconds += polished[j].seconds
                    polished[j] = run
    finally:
        pool.close()
    t_polish = time.monotonic() - t0 - t_screen - t_hop
    pv = _objectives(polished)
    k = int(np.nanargmin(pv)) if np.isfinite(pv).any() else 0
    winner = polished[k]
    # the complete Solution in this process: a warm start on the winner's own mesh
    problem = make_problem()
    final_mesh = Mesh(winner.fractions) if winner.fractions else mesh
    sol = solve_single(problem, method, final_mesh, winner.guess() if winner.t is not None else None, **options)
    if not sol.success and winner.success:   # the warm start failed where the worker succeeded
        sol = solve_single(problem, method, final_mesh, Run(**{**winner.__dict__, "w": None}).guess(),
                           **options)
    best_group = next((g for g in groups if heads[k] in g), [heads[k]])
    n_screen = len(screened)
    good = values[:n_screen][np.isfinite(values[:n_screen])]
    low, high = (float(good.min()), float(good.max())) if good.size else (np.nan, np.nan)
    sol.history = winner.history or []
    sol.multistart = {
        "starts": len(screened),
        "objectives": [float(r.objective) for r in screened],
        "statuses": [r.status for r in screened],
        "methods": [method] * len(screened),
        "optima": [{"objective": float(values[g[0]]), "count": len(g)} for g in groups],
        "reached_best": len(best_group),
        "confirmed": len(best_group) > 1,
        "best": int(heads[k]),
        "hops": [{"from": int(i), "screened": float(values[i]), "objective": float(r.objective),
                  "tries": int(hops), "accepted": r.hops_accepted} for i, r in zip(hop_from, hopped)],
        "polished": [{"start": int(i), "objective": float(r.objective), "status": r.status,
                      "intervals": r.intervals} for i, r in zip(heads, polished)],
        "intervals": Mesh.coerce(mesh).intervals,
        "jobs": int(jobs),
        "budget": budget,
        "seconds": {"build": t_build, "screen": t_screen - t_build, "hop": t_hop, "polish": t_polish,
                    "total": time.monotonic() - t0},
        "spread": {"min": low, "max": high,
                   "relative": (high - low) / max(1.0, abs(low)) if good.size else np.nan},
    }
    return sol
