"""The generated benchmark family (benchmarks/family.py), its stored references and the summary
the search is judged by (benchmarks/family_bench.py)."""
import json
import math

import numpy as np
import pytest

from fluid_ocp.problems import load_problem
from shared import BENCHMARKS, load_benchmark


def test_the_stored_cases_load_as_problem_files_and_span_what_the_family_promises():
    # (regenerating them, python benchmarks/family.py --write, takes minutes: it plans every
    # case's gaits to place its target)
    stored = load_benchmark("family").files()
    assert len(stored) == 24
    specs = [load_problem(str(p)) for p in stored]
    gammas = np.array([float(s.params.Gamma) for s in specs])
    assert np.sum(gammas == 0.0) == 6 and np.all(np.abs(gammas) <= 2.0)
    ratios = [s.shell.b / s.shell.a for s in specs]
    assert min(ratios) >= 0.2 and max(ratios) <= 1.0
    assert len({type(s.curve).__name__ for s in specs}) == 2          # circles and sliders


def test_every_reference_names_its_command_and_is_a_solved_optimum_of_its_case():
    refs = json.loads((BENCHMARKS / "family_reference.json").read_text())["cases"]
    names = {p.stem for p in load_benchmark("family").files()}
    assert set(refs) == names
    for label, row in refs.items():
        assert row["command"] == f"python benchmarks/family_reference.py --starts 1000 --only {label}"
        assert row["status"] == "solved" and row["starts"] == 1000 and math.isfinite(row["objective"])
        # the answer is the lowest of its polished candidates, and every start is on record
        assert row["objective"] == min(p["objective"] for p in row["polished"])
        assert len(row["screened"]) == 1000


def test_a_lower_optimum_found_since_is_the_reference_and_names_its_command_and_engine():
    bench = load_benchmark("family_bench")
    refs = json.loads((BENCHMARKS / "family_reference.json").read_text())["cases"]
    lowered = {label: row for label, row in refs.items() if row.get("lower")}
    assert lowered                                    # family-17 and family-23 so far
    for label, row in lowered.items():
        for lower in row["lower"]:
            assert lower["objective"] < row["objective"]
            assert lower["command"].startswith(f"ocp solve benchmarks/family/{label}.toml")
            assert len(lower["engine"]) == 40 and lower["status"] in ("solved", "unverified")
            assert lower["full_model_max_deviation"] < 1e-4
        assert bench.best_known(row) == min(lo["objective"] for lo in row["lower"])
    plain = next(row for row in refs.values() if not row.get("lower"))
    assert bench.best_known(plain) == plain["objective"]
    assert bench.best_known({"objective": 2.0, "lower": [{"objective": 1.5}, {"objective": 1.8}]}) == 1.5
    assert bench.best_known({}) is None


def test_the_summary_counts_gaps_over_the_cases_with_a_reference():
    bench = load_benchmark("family_bench")
    rows = [dict(case=f"c{i}", gamma=g, objective=o, reference=r, wall=w, starts=10, confirmed=c,
                 gap=bench.gap(o, r))
            for i, (g, o, r, w, c) in enumerate([(0.0, 1.0, 1.0, 2.0, True), (1.0, 1.002, 1.0, 4.0, True),
                                                 (0.0, 1.0005, 1.0, 6.0, False), (0.5, 3.0, None, 100.0, False)])]
    lines = bench.summary(rows)
    assert lines[0].startswith("within 0.1 %: 2/3 (67 %") and "worst gap 0.200 %" in lines[0]
    assert "median 4.0 s, max 6.0 s" in lines[1]                 # the unreferenced case left out
    assert "confirmed: 2/3, of them more than 0.1 % above the reference: 1" in lines[2]
    assert lines[3] == "no reference yet (left out of the figures above): c3"
    assert lines[4].startswith("Gamma = 0: 2/2 within 0.1 %")
    assert bench.gap(None, 1.0) == math.inf and bench.gap(2.0, 1.0) == pytest.approx(1.0)


def test_with_several_seeds_the_report_gives_each_seed_and_all_together(capsys):
    bench = load_benchmark("family_bench")
    rows = [dict(case="c0", gamma=0.0, objective=o, reference=1.0, wall=2.0, starts=10, confirmed=False,
                 gap=bench.gap(o, 1.0), seed=s) for s, o in [(0, 1.0), (1, 1.05)]]
    bench._report(rows)
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "seed 0:" and out[1].startswith("  within 0.1 %: 1/1 (100 %")
    second = out[out.index("seed 1:") + 1]
    assert second.startswith("  within 0.1 %: 0/1 (0 %") and "worst gap 5.000 %" in second
    assert "all 2 seeds together (2 solves):" in out
    assert any(line.startswith("within 0.1 %: 1/2 (50 %") for line in out)
