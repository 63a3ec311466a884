"""Gamma sweeps: continuation through Gamma = 0, fewer iterations than cold starts."""
import csv

import pytest

from fluid_ocp import problems
from fluid_ocp.problems.sweep import SWEEP_COLUMNS, parse_range, run_sweep
from fluid_ocp.problems.solve import solve

GAMMAS = [-0.2, -0.1, 0.0, 0.1, 0.2]
SETTINGS = dict(intervals=20, starts=1)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    # 8 RK4 steps per interval: at N = 20 the points pass the full-model check (honest status)
    spec = problems.load_problem("transfer-circle").with_overrides({"solver.substeps": 8})
    return spec, out, run_sweep(spec, GAMMAS, out, solve_kwargs=SETTINGS)


def test_grid_passes_through_zero_exactly():
    grid = parse_range("-1:1:21")
    assert len(grid) == 21 and grid[10] == 0.0 and grid[0] == -1.0 and grid[-1] == 1.0


def test_sweep_through_gamma_zero_solves_every_point(sweep):
    _, out, rows = sweep
    assert [r["gamma"] for r in rows] == GAMMAS
    assert all(r["success"] for r in rows), [(r["gamma"], r["status"]) for r in rows]
    with open(out / "sweep.csv") as fh:
        table = list(csv.DictReader(fh))
    assert tuple(table[0]) == SWEEP_COLUMNS and len(table) == len(GAMMAS)
    assert not list(out.glob("*.png"))          # drawing is the command line's (cli.sweep)
    assert len(list(out.glob("*/solution.json"))) == len(GAMMAS)


def test_continuation_needs_fewer_iterations_than_cold_starts(sweep):
    spec, _, rows = sweep
    cold = [solve(spec.with_overrides({"parameters.Gamma": g}), **SETTINGS).record for g in GAMMAS[1:]]
    warm = rows[1:]            # the first point of the chain is a cold start in both
    assert sum(r["iterations"] for r in warm) < sum(r["iterations"] for r in cold)
    # and a cold start from the straight-line guess does not even converge at Gamma = 0
    assert all(r["success"] for r in warm)


def test_a_range_from_a_negative_gamma_is_taken_on_the_command_line(tmp_path):
    """``--gamma -0.2:0:2`` is a value, not an option (argparse would refuse it as given)."""
    from fluid_ocp.cli.main import _attach_negative_values, main

    assert _attach_negative_values(["sweep", "x", "--gamma", "-1:1:21", "--grid", "K=-.5:0:2"]) == \
        ["sweep", "x", "--gamma=-1:1:21", "--grid", "K=-.5:0:2"]
    assert _attach_negative_values(["--gamma", "-.5:0:2"]) == ["--gamma=-.5:0:2"]
    assert _attach_negative_values(["--gamma=-1:1:3", "--out", "-"]) == ["--gamma=-1:1:3", "--out", "-"]
    out = tmp_path / "neg"
    assert main(["sweep", "transfer-circle", "--gamma", "-0.2:0:2", "--intervals", "16",
                 "--set", "solver.substeps=8", "--starts", "1", "--out", str(out)]) == 0
    with open(out / "sweep.csv") as fh:
        assert [float(r["gamma"]) for r in csv.DictReader(fh)] == [-0.2, 0.0]
    assert (out / "sweep.png").is_file() and (out / "sweep.pdf").is_file()


def test_each_point_keeps_the_best_of_its_sources_and_names_it(sweep):
    _, out, rows = sweep
    for r in rows:
        values = {s: r[f"objective_{s}"] for s in ("multistart", "gamma_up", "gamma_down")
                  if r.get(f"objective_{s}") is not None}
        assert r["objective"] == min(values.values()), r
        assert values[r["source"]] == r["objective"], r
        spread = (max(values.values()) - min(values.values())) / min(values.values())
        assert r["spread"] == pytest.approx(spread, rel=1e-12) and r["disagree"] == (spread > 0.01)
    # the ends have one neighbour only
    assert rows[0].get("objective_gamma_up") is None and rows[-1].get("objective_gamma_down") is None


@pytest.mark.parametrize("gammas", [[0.0, 1.0, 2.0], [2.0, 1.0, 0.0]], ids=["ascending", "descending"])
def test_grid_neighbours_are_the_adjacent_points_along_every_axis(gammas):
    """``up`` is the neighbour at the lower value whichever way an axis runs (``--gamma 1:0:3``)."""
    from fluid_ocp.problems.sweep import grid_points, neighbours

    axes = [("parameters.Gamma", gammas), ("target.x", [0.1, 0.2])]
    points, sources = grid_points(axes), neighbours(axes)
    for j, p in enumerate(points):
        for i, label in sources(j):
            q = points[i]
            key, direction = label.rsplit("_", 1)
            moved = [k for k in p if p[k] != q[k]]
            assert len(moved) == 1 and moved[0].split(".")[-1] == ("Gamma" if key == "gamma" else key)
            assert (q[moved[0]] < p[moved[0]]) == (direction == "up")
    assert sorted(len(sources(j)) for j in range(len(points))) == [2, 2, 2, 2, 3, 3]


def test_the_highest_gamma_of_a_descending_grid_is_reached_only_going_up():
    from fluid_ocp.problems.sweep import neighbours, parse_range

    axes = [("parameters.Gamma", parse_range("1:0:3"))]
    sources = neighbours(axes)
    assert axes[0][1] == [1.0, 0.5, 0.0]
    assert sources(0) == [(1, "gamma_up")] and sources(2) == [(1, "gamma_down")]


@pytest.mark.parametrize("text", ["1:1:3", "0:1e-14:2"])
def test_a_grid_with_repeated_values_is_refused(text):
    with pytest.raises(problems.ProblemError, match="distinct"):
        parse_range(text)
