"""The 'how sure' line of ocp solve for a search record."""
from fluid_ocp.cli.main import how_sure


def _record(**extra):
    return {"starts": 10, "spread": {"min": 1.0, "max": 2.0}, "optima": [{}, {}, {}], "jobs": 2,
            "intervals": 50, "seconds": {"total": 3.24}, "reached_best": 1, "confirmed": False,
            "missed": 0.25, **extra}


def test_the_line_counts_starts_hops_optima_and_says_how_sure():
    line = how_sure(_record(hops=[{"tries": 30, "accepted": 2}, {"tries": 30, "accepted": 0}]))
    assert line == ("10 starts and 60 hops in 3.2 s (2 jobs, N = 50): 3 distinct optima, the best "
                    "reached by 1 start; estimated chance that a lower basin was missed: 25 % "
                    "(unconfirmed)")


def test_without_hops_the_line_is_the_screen_alone():
    line = how_sure(_record(hops=[], reached_best=2, confirmed=True, missed=0.04))
    assert line == ("10 starts in 3.2 s (2 jobs, N = 50): 3 distinct optima, the best reached by 2 "
                    "starts; estimated chance that a lower basin was missed: 4 % (confirmed)")


def test_a_best_found_by_a_hop_and_a_cut_screen_say_so():
    line = how_sure(_record(hops=[{"tries": 5, "accepted": 1}], reached_best=0, missed=1.0, cut=True))
    assert "the best reached by a hop only" in line and "100 %" in line
    assert line.endswith("the wall-clock budget cut the screen (the answer depends on the machine)")
