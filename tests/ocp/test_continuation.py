"""Branch tracking on a synthetic landscape whose branches are known in closed form.

Two branches over a grid of n points: branch "A" (objective 2 + g) exists everywhere, branch
"B" (objective 1 + g, lower) too. A warm solve stays on the branch of its seed; a multistart
lands on A at every point except the last. Plain continuation from point 0 therefore stays on A;
tracking must end on B at every point.
"""
import random

import pytest

from fluid_ocp.ocp.search.continuation import MULTISTART, Try, track_branches

N = 7
VALUE = {"A": lambda i: 2.0 + 0.1 * i, "B": lambda i: 1.0 + 0.1 * i,
         "C": lambda i: 3.0 if i < N - 1 else 0.5}   # C: worst everywhere but at the far end


def line_sources(j):
    """1-D grid: j is reached from j - 1 going up and from j + 1 going down."""
    return [(i, label) for i, label in ((j - 1, "up"), (j + 1, "down")) if 0 <= i < N]


def make_run(log, shuffle=None, multistart_b=(N - 1,), found=None):
    def run(tasks):
        log.append([(t.point, t.source) for t in tasks])
        order = list(range(len(tasks)))
        if shuffle is not None:       # the order the solves are done in must not matter
            shuffle.shuffle(order)
        out = [None] * len(tasks)
        for k in order:
            t = tasks[k]
            if t.seed is not None:
                branch = t.seed
            elif found is not None:
                branch = found(t.point)
            else:
                branch = "B" if t.point in multistart_b else "A"
            out[k] = Try(t, True, VALUE[branch](t.point), branch)
        return out
    return run


def test_a_sweep_started_on_the_worse_branch_ends_on_the_better_one_everywhere():
    state = track_branches(range(N), line_sources, make_run([]))
    assert [state.best[i].handle for i in range(N)] == ["B"] * N
    assert [state.best[i].objective for i in range(N)] == pytest.approx([VALUE["B"](i) for i in range(N)],
                                                                          rel=1e-15)
    # B came down from the last point: every other point was reached "down" from its neighbour
    assert [state.best[i].task.source for i in range(N)] == ["down"] * (N - 1) + [MULTISTART]


def test_sources_that_differ_by_more_than_one_percent_are_flagged():
    state = track_branches(range(N), line_sources, make_run([]))
    for i in range(N - 1):
        values = state.by_source(i)
        assert values[MULTISTART] == pytest.approx(VALUE["A"](i), rel=1e-15)
        assert values["down"] == pytest.approx(VALUE["B"](i), rel=1e-15)
        assert state.spread(i) == pytest.approx((VALUE["A"](i) - VALUE["B"](i)) / VALUE["B"](i), rel=1e-12)
        assert state.disagree(i)


def test_a_point_where_every_source_agrees_is_not_flagged():
    state = track_branches(range(N), line_sources, make_run([], multistart_b=range(N)))
    assert all(state.spread(i) == 0.0 and not state.disagree(i) for i in range(N))
    assert state.rounds == 2     # the multistart round, and one round of neighbours that agree


def test_rounds_stop_when_no_point_improves_and_only_improved_points_reseed():
    log = []
    track_branches(range(N), line_sources, make_run(log))
    assert log[0] == [(i, MULTISTART) for i in range(N)]
    # B moves one point down per round; each round seeds only the neighbours of the point that
    # improved (never back to the point it came from)
    for r in range(2, N):
        assert log[r] == [(N - 1 - r, "down")], r
    assert len(log) == N      # after B reaches point 0 nothing is left to seed


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_outcome_does_not_depend_on_the_order_the_solves_finish_in(seed):
    ref = track_branches(range(N), line_sources, make_run([]))
    got = track_branches(range(N), line_sources, make_run([], shuffle=random.Random(seed)))
    assert [(got.best[i].task, got.best[i].objective) for i in range(N)] == \
        [(ref.best[i].task, ref.best[i].objective) for i in range(N)]


@pytest.mark.parametrize("follow, end", [(True, "C"), (False, "A")])
def test_a_branch_that_is_nowhere_best_is_followed_to_where_it_is(follow, end):
    """C is found only at point 0 and is the worst there and on; it is the lowest at the end."""
    run = make_run([], found=lambda i: "C" if i == 0 else "A")
    state = track_branches(range(N), line_sources, run, follow=follow)
    assert state.best[N - 1].handle == end
    assert state.best[N - 1].objective == VALUE[end](N - 1)
    assert [state.best[i].handle for i in range(N - 1)] == ["A"] * (N - 1)


@pytest.mark.parametrize("within, end", [(None, "C"), (0.5, "C"), (0.4, "A"), (0.2, "A")])
def test_a_branch_is_followed_only_while_it_lies_within_follow_within_of_the_best(within, end):
    """C lies 3 / 2.1 - 1 = 43 % above A at point 1 (where its follow is decided first) and
    3 / 2.5 - 1 = 20 % at point 5: followed at 0.5, not at 0.4, so the far end stays on A."""
    log = []
    run = make_run(log, found=lambda i: "C" if i == 0 else "A")
    state = track_branches(range(N), line_sources, run, follow_within=within)
    assert state.best[N - 1].handle == end and state.best[N - 1].objective == VALUE[end](N - 1)
    follows = sum(len(r) for r in log[1:])
    if end == "A":     # C went one point (0 -> 1) and no further; A agrees with itself
        assert all(t.handle == "A" for i in range(2, N) for t in state.tries[i])
        assert follows < sum(len(r) for r in _log_of(None))


def _log_of(within):
    log = []
    track_branches(range(N), line_sources, make_run(log, found=lambda i: "C" if i == 0 else "A"),
                   follow_within=within)
    return log[1:]
