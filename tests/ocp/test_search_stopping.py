"""The search's evidence: Boender and Rinnooy Kan's posterior, and the screen's grid."""
import math

import numpy as np
import pytest
from scipy.special import gammaln

from fluid_ocp.ocp.search.grid import ScreenGrid
from fluid_ocp.ocp.search.stopping import expected_basins, missed_chance, tail_counts


def _posterior_sum(n: int, w: int, top: int = 2_000_000):
    """E[K] and E[(K - w) / K] summed term by term over P(K = k | n, w) of the module docstring
    (an independent computation of the closed forms)."""
    k = np.arange(w, top, dtype=float)
    log_p = gammaln(k + 1) + gammaln(k) - gammaln(k - w + 1) - gammaln(n + k)
    p = np.exp(log_p - log_p.max())
    p /= p.sum()
    return float(np.dot(p, k)), float(np.dot(p, (k - w) / k))


@pytest.mark.parametrize("n, w", [(12, 1), (20, 3), (50, 7), (40, 2)])
def test_missed_chance_is_the_posterior_mean_of_the_unseen_share(n, w):
    mean_k, unseen = _posterior_sum(n, w)
    assert missed_chance(n, w) == pytest.approx(unseen, rel=1e-6)
    assert missed_chance(n, w) == pytest.approx(w / (n - 1), rel=1e-12)
    assert expected_basins(n, w) == pytest.approx(mean_k, rel=1e-4)       # BRK's w (n-1)/(n-w-2)


def test_too_few_starts_for_so_many_optima_is_no_evidence():
    assert missed_chance(5, 4) == 1.0 and missed_chance(0, 0) == 1.0
    assert math.isinf(expected_basins(5, 3))


def test_the_tail_counts_the_starts_near_the_lowest_optimum():
    values = [10.0, 10.0005, 10.05, 10.3, 12.0, np.nan, 10.0002]
    assert tail_counts(values, tail=0.01, rel=1e-4) == (4, 2)       # 10, 10.0002 | 10.0005, 10.05 out
    assert tail_counts(values, tail=0.01, rel=1e-4) == (4, 2)
    assert tail_counts(values, tail=0.05, rel=1e-4) == (5, 3)


def test_an_optimum_below_every_start_is_one_more_unreached_optimum():
    values = [10.0, 10.0, 10.0]
    assert tail_counts(values, tail=0.01, rel=1e-4, best=9.95) == (3, 2)
    assert tail_counts(values, tail=0.01, rel=1e-4, best=10.0) == (3, 1)


def test_the_grid_resolves_the_horizon_and_asks_again_only_for_more():
    grid = ScreenGrid(control_step=0.5, integration_step=0.25, min_intervals=40, max_intervals=200)
    assert grid.at(10.0) == (40, 1)                 # 0.25 per interval, one step
    assert grid.at(40.0) == (80, 2)                 # 0.5 per interval, steps of 0.25
    assert grid.at(400.0) == (200, 8)               # capped intervals, steps of 0.25
    assert grid.finer((40, 1), 10.0) is None
    assert grid.finer((40, 1), 12.0) == (40, 2)     # intervals of 0.3: two steps each
    assert grid.finer((40, 1), 40.0) == (80, 2)
    assert grid.finer((80, 2), 10.0) is None        # a shorter horizon never re-screens
    with pytest.raises(ValueError):
        ScreenGrid(control_step=0.0)
