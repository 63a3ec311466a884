"""A Gamma sweep of the rotor-only problem (Theorem 1): warm starts in the fixed-mass layout.

The warm start of a sweep is rebuilt from a neighbour's saved tables by column name
(problems.recheck.saved_guess), in the layout of the model on the saved curve: three states and
one control for a fixed mass (the tables themselves always carry s = s' = 0 for it). Gamma near 1:
at Gamma = 0 the rotor alone cannot move the body (no drift), so 0:0.2 gives no solved neighbour
to continue from.
"""
import csv

import numpy as np
import pytest

from fluid_ocp.cli.main import main
from fluid_ocp.problems.recheck import saved_guess, verdict
from fluid_ocp.problems.recheck import recheck
from fluid_ocp.problems.store import load_result, load_try, verify_folder
from fluid_ocp.problems.status import VERIFY_TOLERANCE

ARGS = ["--gamma", "0.9:1:2", "--intervals", "20", "--starts", "2", "--budget", "0.001", "--quiet"]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("rotor_sweep")
    assert main(["sweep", "transfer-rotor", *ARGS, "--out", str(out)]) == 0
    with open(out / "sweep.csv") as fh:
        return out, list(csv.DictReader(fh))


def test_continuation_from_each_neighbour_reaches_the_multistart_optimum(sweep):
    _, rows = sweep
    assert [r["status"] for r in rows] == ["solved", "solved"]
    # a guess in the wrong layout (4 states, 2 controls) fails these continuation tries
    warm = [float(rows[0]["objective_gamma_down"]), float(rows[1]["objective_gamma_up"])]
    cold = [float(r["objective_multistart"]) for r in rows]
    np.testing.assert_allclose(warm, cold, rtol=1e-6)


def test_every_try_of_the_sweep_passes_the_full_model_check(sweep):
    out, _ = sweep
    tries = sorted(out.glob("tries/*/*.json"))
    assert len(tries) == 4            # each point: its multistart and one continuation
    for path in tries:
        report = recheck(*load_try(path))                # what `ocp verify` checks
        assert verdict(report, VERIFY_TOLERANCE) == [], path
        assert report["deviation"] < 1e-5 and report["goal"] < 1e-5, (path, report)
    for folder in sorted(out.glob("0*/")):              # and each point, published from its best
        assert verdict(verify_folder(folder), VERIFY_TOLERANCE) == [], folder


def test_the_saved_guess_of_a_fixed_mass_has_its_three_states_and_one_control(sweep):
    out, _ = sweep
    solution, traj, ctrl = load_result(next(out.glob("000_*")))
    guess = saved_guess(solution, traj, ctrl)
    t = np.append(ctrl["t_start"], ctrl["t_end"][-1])
    idx = [int(np.argmin(np.abs(traj["t"] - ti))) for ti in t]
    np.testing.assert_allclose(guess.state(t), np.column_stack([traj[k][idx] for k in ("x", "y", "alpha")]),
                               atol=1e-12)
    np.testing.assert_allclose(guess.control(ctrl["t_start"]), ctrl["Omega"][:, None], atol=0)
    assert guess.tf == solution["final_time"]
