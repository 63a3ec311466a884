"""Every named problem solves at modest resolution; the full model confirms the result.

The stated tolerances: a transfer's saved trajectory and the full momentum-form model
re-simulated from the saved controls agree to 1e-5 at every node (RK4 with 4 sub-steps on
30 intervals is ~1e-6 accurate), and the re-simulated body ends within 1e-5 of the target.
A holding solution keeps x, y in a box of half-width `tol` (1e-4 in the files) at the nodes
and collocation points; between them, re-simulated densely in the full model, the body
stays within 2 tol of the point (the box corner alone is sqrt(2) tol away).
"""
import json

import numpy as np
import pytest

from fluid_ocp import problems
from fluid_ocp.problems.store import verify_folder, write_outcome
from fluid_ocp.problems.solve import solve

NAMED = sorted(problems.names())


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    root = tmp_path_factory.mktemp("named")
    cache = {}

    def get(name):
        if name not in cache:
            spec = problems.load_problem(name)
            # transfers: the linear guess plus one gait (the Gamma = 0 problem needs the gait)
            outcome = solve(spec, intervals=30, starts=2 if spec.kind == "transfer" else 1,
                            budget=1e-3, jobs=1)      # exactly two starts, in this process
            write_outcome(root / name, outcome)
            cache[name] = (spec, outcome, root / name)
        return cache[name]
    return get


@pytest.mark.parametrize("name", NAMED)
def test_named_problem_solves(solved, name):
    _, outcome, folder = solved(name)
    record = json.loads((folder / "solution.json").read_text())
    assert record["status"] in ("solved", "acceptable") and record["success"]
    assert record["verification"]["max_defect"] < 1e-5


@pytest.mark.parametrize("name", NAMED)
def test_full_model_confirms_the_saved_solution(solved, name):
    spec, _, folder = solved(name)
    report = verify_folder(folder)
    assert report["deviation"] < 1e-5
    if spec.kind == "transfer":
        assert report["full_model_distance_to_target"] < 1e-5
    else:
        assert report["full_model_max_drift_from_point"] < 2 * spec.hold["tolerance"]
    assert report["integrals_drift"] < 1e-9


def test_results_contract_fields(solved):
    _, _, folder = solved("transfer-circle")
    record = json.loads((folder / "solution.json").read_text())
    assert list(record["parameters"]) == ["M", "I", "m", "m_r", "I_r", "lambda1", "lambda2", "lambda6",
                                          "xi_b", "eta_b", "xi_r", "eta_r", "rho", "Gamma", "mu", "nu"]
    assert record["curve"] == {"type": "circle", "radius": 0.3}
    assert set(record["level_set"]) == {"px", "py", "K"} and record["target"] == [0.4, 0.2]
    for key in ("bounds", "method", "status", "success", "objective", "final_time", "iterations",
                "timings", "verification", "multistart", "versions"):
        assert key in record, key
    assert record["multistart"]["starts"] == 2
    assert {"casadi", "numpy", "ipopt", "fluid-ocp"} <= set(record["versions"])
    header = (folder / "trajectory.csv").read_text().splitlines()[0]
    assert header == "t,x,y,alpha,s,sdot,Omega,xi,eta,v1,v2,omega"
    assert (folder / "controls.csv").read_text().splitlines()[0] == "t_start,t_end,sdot,Omega"
    costates = (folder / "costates.csv").read_text().splitlines()
    assert costates[0] == "t,lambda_x,lambda_y,lambda_alpha,lambda_s,H,dH_dsdot,dH_dOmega"
    H = np.array([float(line.split(",")[5]) for line in costates[1:]])
    intervals = len((folder / "controls.csv").read_text().splitlines()) - 1   # the polished mesh
    assert record["method"] == "multiple-shooting" and len(H) == intervals >= 30   # one per interval end
    assert np.ptp(H) == pytest.approx(record["hamiltonian_spread"], rel=1e-9)


def test_switch_refinement_from_the_problem_file_refines_at_the_switches():
    """solver.refine_switches turns refinement on and splits where the controls switch."""
    from fluid_ocp.problems.solve import solve

    spec = problems.load_problem("transfer-circle").with_overrides(
        {"solver.refine_switches": 0.25, "solver.intervals": 16, "solver.starts": 1})
    record = solve(spec).record
    passes = record["refinement"]
    assert record["success"] and len(passes) >= 2
    assert all(p["switches"] > 0 for p in passes)
    sizes = [p["intervals"] for p in passes]
    assert sizes == sorted(set(sizes))                      # the mesh grows every pass
    assert record["verification"]["full_model_max_deviation"] < 1e-5
