"""How sure a multistart is: Boender and Rinnooy Kan's posterior on the basins not yet seen.

Boender & Rinnooy Kan (Math. Programming 37, 1987) model a multistart as n independent draws
from K basins of attraction whose relative sizes are uniform on the simplex (Dirichlet(1, ..., 1)),
with a uniform prior on K. From the number of draws n and of distinct optima w they found, the
posterior of K is

    P(K = k | n, w)  proportional to  k! (k - 1)! / ((k - w)! (n + k - 1)!),   k >= w,

with mean w (n - 1) / (n - w - 2). The lowest optimum is one of the K basins, and nothing
ties its rank to its size, so the chance that it is among the K - w basins never reached is
E[(K - w) / K | n, w] = w / (n - 1): :func:`missed_chance`.

Applied to every start of a transfer that count is close to 1 for any affordable n: the
landscape has hundreds of local optima, most of them far above the best and each reached once.
The question a user asks is narrower: was a lower optimum missed near the top? So the model is
applied to the starts that ended in the lower tail, within a relative `tail` of the lowest
optimum found (:func:`tail_counts`): those starts are draws from the basins of the tail, and
the estimate says how completely the tail has been explored. The `tail` width and the level
below which a search stops are chosen on the generated benchmark family
(``benchmarks/family_bench.py``), never on one problem.
"""

from __future__ import annotations

import math

import numpy as np

from .cluster import SAME_OPTIMUM, cluster

__all__ = ["missed_chance", "expected_basins", "tail_counts"]


def expected_basins(n: int, w: int) -> float:
    """Posterior mean of the number of basins K: w (n - 1) / (n - w - 2) (inf for n <= w + 2)."""
    return w * (n - 1) / (n - w - 2) if n > w + 2 else math.inf


def missed_chance(n: int, w: int) -> float:
    """Posterior chance that the lowest basin is one of those never reached: E[(K - w) / K].

    Summed over the posterior of the module docstring this is w / (n - 1) exactly
    (``tests/ocp/test_search_stopping.py`` checks the closed form against the sum).

    Parameters
    ----------
    n : int
        Independent starts that ended in a local optimum.
    w : int
        Distinct optima among them.

    Returns
    -------
    float
        In [0, 1]; 1 when n < w + 2 (the posterior is improper: no evidence yet).
    """
    n, w = int(n), int(w)
    if w < 1 or n < w + 2:
        return 1.0
    return w / (n - 1)


def tail_counts(values, tail: float, rel: float = SAME_OPTIMUM, best: float | None = None) -> tuple[int, int]:
    """(n, w) of the lower tail: the finite `values` within a relative `tail` of the lowest
    (or of `best` when given, e.g. an optimum that a basin hop found), and the distinct optima
    among them (:func:`~.cluster.cluster` at `rel`). A `best` below every value counts as one
    more distinct optimum, reached by none of the starts."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return 0, 0
    low = float(values.min()) if best is None else min(float(best), float(values.min()))
    inside = values[values <= low + tail * max(1.0, abs(low))]
    w = len(cluster(inside, rel))
    if best is not None and float(best) < float(values.min()) - rel * max(1.0, abs(float(best))):
        w += 1
    return int(inside.size), w
