"""`ocp bench --quick` runs end to end and writes bench.json with the documented fields."""
import json

from cli.main import main

SIDE_FIELDS = ("build_seconds", "solve_seconds", "wall_seconds", "iterations", "ms_per_iter",
               "objective", "status", "success", "repeats")


def test_quick_bench_writes_bench_json(tmp_path, capsys):
    assert main(["bench", "--quick", "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "bench.json").read_text())
    assert result["schema"] == "fluid-ocp-bench/1" and result["quick"] is True
    assert {"nproc", "cpu", "casadi"} <= set(result["machine"])
    assert {c["name"] for c in result["cases"]} >= {"transfer-circle ms N=10", "hold-circle col3 N=10"}
    for case in result["cases"]:
        assert {"project", "opti"} <= set(case["sides"])
        for side in case["sides"].values():
            assert set(SIDE_FIELDS) <= set(side)
        same = case["ratios"]["opti"]["same_optimum"]
        assert same is True                             # small N: one optimum for both
        assert case["ratios"]["opti"]["wall"] > 0
    sweep = result["sweep"]
    assert len(sweep["gammas"]) == len(sweep["sides"]["project-continuation"]["objectives"])
    assert "opti-cold / project-continuation" in sweep["ratios"]
    assert result["build_scaling"]["exponent"] is not None
    assert "build_exponent" in result["targets"]
    assert (tmp_path / "bench.txt").is_file()
    assert "speed-up" in capsys.readouterr().out
