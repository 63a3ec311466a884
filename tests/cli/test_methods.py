"""Transcription choices from the command line: `--method both` and `--compile`."""
import os

import pytest

from fluid_ocp import problems
from fluid_ocp.problems.solve import solve


def test_both_transcriptions_run_and_the_best_is_reported():
    spec = problems.load_problem("transfer-circle")
    result = solve(spec, method="both", starts=1, intervals=16)
    ms = result.record["multistart"]
    assert ms["methods"] == ["multiple-shooting", "collocation"] and ms["starts"] == 2
    good = [o for o, s in zip(ms["objectives"], ms["statuses"]) if s in ("solved", "acceptable")]
    assert result.record["objective"] == min(good)
    assert result.record["method"] == ms["methods"][ms["best"]]


@pytest.mark.slow
def test_compile_flag_compiles_and_gives_the_same_optimum(tmp_path, monkeypatch, capsys):
    """``--compile`` runs the kernels as C (recorded in solution.json) at the same optimum."""
    import json

    from fluid_ocp.cli.main import main

    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("OCP_COMPILE", raising=False)
    records = {}
    for flag in ("--no-compile", "--compile"):
        out = tmp_path / flag.strip("-")
        assert main(["solve", "hold-circle", "--intervals", "10", flag, "--out", str(out)]) == 0
        records[flag] = json.loads((out / "solution.json").read_text())
    assert records["--no-compile"]["timings"]["compiled"] is False
    assert records["--compile"]["timings"]["compiled"] is True
    assert any((tmp_path / "cache").rglob("*.so"))
    a, b = (records[f]["objective"] for f in ("--no-compile", "--compile"))
    assert abs(a - b) <= 1e-8 * max(1.0, abs(a))


@pytest.mark.parametrize("flag, expected", [([], os.cpu_count() or 1), (["--jobs", "1"], 1)])
def test_a_sweep_runs_on_every_core_unless_told(tmp_path, monkeypatch, flag, expected):
    import fluid_ocp.problems.sweep as sweep
    from fluid_ocp.cli.main import main

    seen = {}

    def fake_run_sweep(spec, axes, out, jobs=1, **kw):      # the table does not depend on jobs
        seen["jobs"] = jobs
        return []
    monkeypatch.setattr(sweep, "run_sweep", fake_run_sweep)
    main(["sweep", "transfer-circle", "--gamma", "0:1:2", "--out", str(tmp_path / "s"), *flag])
    assert seen["jobs"] == expected
