"""Branch tracking over a grid of problems: the best of continuation and per-point multistart.

A sweep solves one problem at many grid points. Plain continuation (each point warm-started
from the previous one) follows the branch of local optima it starts on, even where another
branch is lower. :func:`track_branches` keeps, at every point, the best of

- a per-point multistart (round 0, every point, independent of the others), and
- continuation from each neighbour, in every direction: a point whose best improved in a
  round seeds one warm solve at each of its neighbours in the next round, and (``follow``)
  every new local optimum reached by continuation goes on in its direction to the end of the
  grid (or while it lies within ``follow_within`` of its point's best), even where it is not
  the best, since a branch can dip below the others further on,

repeating rounds until no point improves. The rounds are Jacobi steps: every solve of a round
starts from the bests of the previous round, so the solves of a round are independent, can run
in any order or place, and the outcome is the same for any number of workers. Knows nothing of
the problem: the caller says who neighbours whom and runs the solves.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

MULTISTART = "multistart"
IMPROVEMENT_RTOL = 1e-6   # a new objective must beat the best by this (relative) to count
DISAGREE_RTOL = 0.01      # sources whose best values differ by more than 1 % disagree


@dataclass(frozen=True)
class Task:
    """One solve: point ``point`` from ``source`` (a multistart, or the best of ``origin``)."""

    point: int
    source: str              # MULTISTART, or the caller's label of the direction from origin
    round: int
    origin: int | None = None
    seed: Any = None          # the origin's try's handle (None for a multistart)
    branch: int = 0           # tells apart tasks of one round with the same point and source


@dataclass(frozen=True)
class Try:
    """The outcome of a task: success, objective and an opaque handle to the solution."""

    task: Task
    success: bool
    objective: float
    handle: Any = None


@dataclass
class Tracked:
    """The result of :func:`track_branches`: per point the best try and every try made."""

    best: dict[int, Try]
    tries: dict[int, list[Try]] = field(default_factory=dict)
    rounds: int = 0

    def by_source(self, point: int) -> dict[str, float]:
        """The best successful objective reached from each source at ``point``."""
        out: dict[str, float] = {}
        for t in self.tries.get(point, []):
            if t.success and np.isfinite(t.objective):
                out[t.task.source] = min(out.get(t.task.source, np.inf), t.objective)
        return out

    def spread(self, point: int) -> float | None:
        """(largest - smallest) / |smallest| of the sources' bests; None with fewer than two."""
        values = list(self.by_source(point).values())
        if len(values) < 2:
            return None
        lo, hi = min(values), max(values)
        return float((hi - lo) / max(abs(lo), 1e-300))

    def disagree(self, point: int) -> bool:
        s = self.spread(point)
        return s is not None and s > DISAGREE_RTOL


def better(new: Try, old: Try | None, rtol: float = IMPROVEMENT_RTOL) -> bool:
    """A success beats a failure; between successes, lower by more than ``rtol`` relative."""
    if old is None:
        return True
    if not new.success:
        return False
    if not old.success:
        return True
    return bool(new.objective < old.objective - rtol * abs(old.objective))


def track_branches(points: Sequence[int], sources: Callable[[int], list[tuple[int, str]]],
                   run: Callable[[list[Task]], list[Try]], max_rounds: int | None = None,
                   rtol: float = IMPROVEMENT_RTOL, on_round: Callable[[int, Tracked], None] | None = None,
                   follow: bool = True, follow_within: float | None = None) -> Tracked:
    """Best of per-point multistart and continuation from every neighbour, until no point improves.

    Parameters
    ----------
    points
        The point indices.
    sources
        ``sources(j)`` lists ``(i, label)``: point ``i`` may warm-start point ``j``, and
        ``label`` names that direction (e.g. ``"gamma_up"``: continued from the lower Γ).
    run
        Runs a list of tasks (in any order, anywhere) and returns their tries in task order.
        A try's ``handle`` is what a later task receives as ``seed`` to build its guess.
    max_rounds
        Stop after this many continuation rounds (default: twice the number of points, enough
        for a branch to cross the grid one way and back; a round moves it one point).
    rtol
        Relative improvement for a point to count as improved (and to re-seed its neighbours).
    on_round
        Called after every round with its index and the state so far (e.g. to save it).
    follow
        Also continue, in the direction it came from, every try of a round that reached a new
        local optimum at its point (not within ``rtol`` of an earlier try there), best or not;
        each point's multistart optimum is so followed across the whole grid both ways.
    follow_within
        Follow a new local optimum only while it lies within this relative distance above its
        point's best (``(f - best) <= follow_within * |best|``); None: however far above.

    Returns
    -------
    Tracked
        ``best[i]`` the best try at point ``i``, ``tries[i]`` all of them, ``rounds`` the
        number of rounds run (the multistart round included).
    """
    points = list(points)
    max_rounds = 2 * len(points) if max_rounds is None else max_rounds
    targets: dict[int, list[tuple[int, str]]] = {i: [] for i in points}   # whom i seeds
    for j in points:
        for i, label in sources(j):
            targets[i].append((j, label))
    state = Tracked(best={}, tries={i: [] for i in points})
    tasks = [Task(i, MULTISTART, 0) for i in points]
    r = 0
    while tasks:
        improved, new = set(), []
        for t in run(tasks):
            i = t.task.point
            if t.success and t.task.source != MULTISTART and not any(
                    o.success and abs(o.objective - t.objective) <= rtol * abs(o.objective)
                    for o in state.tries[i]):
                new.append(t)
            state.tries[i].append(t)
            if better(t, state.best.get(i), rtol):
                # the first try always fills the point; only a success re-seeds neighbours
                state.best[i] = t
                if t.success:
                    improved.add(i)
        state.rounds = r + 1
        if on_round:
            on_round(r, state)
        r += 1
        if r > max_rounds:
            break
        seeds = [(j, label, i, state.best[i].handle)
                 for j in points for i, label in sources(j)
                 if i in improved and not _echo(state, i, j)]
        if follow:
            seeds += [(j, label, t.task.point, t.handle) for t in new if _near(t, state, follow_within)
                      for j, label in targets[t.task.point] if label == t.task.source]
        tasks = _tasks(seeds, r)
    return state


def _near(t: Try, state: Tracked, within: float | None) -> bool:
    """Whether try t is close enough to its point's best to be followed on."""
    if within is None:
        return True
    best = state.best[t.task.point]
    return bool(t.objective - best.objective <= within * abs(best.objective))


def _tasks(seeds, r: int) -> list[Task]:
    """The tasks of round r from (point, source, origin, seed), each once, in a fixed order."""
    tasks, seen, count = [], set(), {}
    for j, label, i, seed in sorted(seeds, key=lambda s: (s[0], s[1], s[2])):   # stable
        key = (j, label, i, _key(seed))
        if key in seen:
            continue
        seen.add(key)
        n = count.get((j, label), 0)
        count[(j, label)] = n + 1
        tasks.append(Task(j, label, r, i, seed, n))
    return tasks


def _echo(state: Tracked, i: int, j: int) -> bool:
    """Point i's best came from j's current best: seeding j back from it repeats j's solve."""
    b, own = state.best[i], state.best.get(j)
    return b.task.origin == j and own is not None and b.task.seed == own.handle


def _key(seed):
    try:
        hash(seed)
        return seed
    except TypeError:            # an unhashable handle (e.g. a guess object): its identity
        return id(seed)
