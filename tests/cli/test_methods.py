"""`--method both`: every start is solved by both transcriptions and the best one is kept."""
import problems
from problems.solve import solve


def test_both_transcriptions_run_and_the_best_is_reported():
    spec = problems.load_problem("transfer-circle")
    result = solve(spec, method="both", starts=1, intervals=16)
    ms = result.record["multistart"]
    assert ms["methods"] == ["multiple-shooting", "collocation"] and ms["starts"] == 2
    good = [o for o, s in zip(ms["objectives"], ms["statuses"]) if s in ("solved", "acceptable")]
    assert result.record["objective"] == min(good)
    assert result.record["method"] == ms["methods"][ms["best"]]
