"""The 'how sure' line of ocp solve for a search record."""
from fluid_ocp.cli.main import how_sure


def _record(**extra):
    return {"starts": 10, "spread": {"min": 1.0, "max": 2.0}, "optima": [{}, {}, {}], "jobs": 2,
            "intervals": 50, "seconds": {"total": 3.24}, "reached_best": 1, "confirmed": False, **extra}


def test_the_line_counts_starts_hops_optima_and_says_unconfirmed():
    line = how_sure(_record(hops=[{"tries": 30, "accepted": 2}, {"tries": 30, "accepted": 0}]))
    assert line == ("10 starts and 60 hops from 2 of their optima in 3.2s (2 jobs, N = 50): "
                    "3 distinct optima, 1 reached the best within 1e-4 (unconfirmed)")


def test_without_hops_the_line_is_the_screen_alone():
    line = how_sure(_record(hops=[], reached_best=2, confirmed=True))
    assert line == "10 starts in 3.2s (2 jobs, N = 50): 3 distinct optima, 2 reached the best within 1e-4"
