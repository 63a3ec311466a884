"""``ocp verify`` recomputes a result's objective from its saved controls and final time
(problems.recheck.saved_objective): that must be the engine's objective, for every kind of problem
and transcription, or verify would fail good results (or pass bad ones)."""
import numpy as np
import pytest

from fluid_ocp import problems
from fluid_ocp.problems.recheck import saved_objective
from fluid_ocp.problems.solve import solve

PROBLEMS = ["transfer-circle", "transfer-rotor", "hold-circle", "hold-outside"]   # the three kinds, a fixed mass


@pytest.mark.parametrize("method", ["multiple-shooting", "collocation"])
@pytest.mark.parametrize("name", PROBLEMS)
def test_the_objective_recomputed_from_the_saved_controls_is_the_engines(name, method):
    spec = problems.load_problem(name)
    outcome = solve(spec, method=method, starts=1, intervals=16, compile=False)
    record, controls = outcome.record, outcome.controls
    assert record["objective"] is not None and np.isfinite(record["objective"]), record["status"]
    ctrl = {c: np.asarray(controls.rows)[:, i] for i, c in enumerate(controls.columns)}
    assert saved_objective(record, ctrl) == pytest.approx(record["objective"], rel=1e-12, abs=1e-14)
