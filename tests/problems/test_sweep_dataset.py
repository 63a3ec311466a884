"""A sweep as data: one file per solve, its table and trajectories as one dataset (sweep.nc),
loaded in one call, and a short table in notebooks."""
import csv
import json
import shutil
import sys

import numpy as np
import pytest

import fluid_ocp
from fluid_ocp import problems
from fluid_ocp.problems.results import SWEEP_SAMPLES, SWEEP_TRAJECTORIES
from fluid_ocp.problems.store import MARKER, LOCK, SavedFileError, load_result, load_try
from fluid_ocp.problems.sweep import SweepTable, read_sweep, run_sweep

GAMMAS = [0.0, 0.1, 0.2]
SETTINGS = dict(intervals=16, starts=1)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s"
    # 8 RK4 steps per interval: at N = 16 every point passes the full-model check
    spec = problems.load_problem("transfer-circle").with_overrides({"solver.substeps": 8})
    return spec, out, run_sweep(spec, GAMMAS, out, solve_kwargs=SETTINGS)


def test_each_solve_of_a_sweep_is_one_file_and_each_point_one_result_folder(sweep):
    _, out, rows = sweep
    tries = sorted(out.glob("tries/*/*"))
    assert tries and all(p.is_file() and p.suffix == ".json" for p in tries)
    assert sum(r["tries"] for r in rows) == len(tries)
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    points = [p.name for p in sorted(out.glob("0*"))]
    expected = [MARKER, LOCK, "sweep.csv", "sweep.nc",
                *(f"{p}/{f}" for p in points for f in (MARKER, "controls.csv", "costates.csv",
                                                       "solution.json", "trajectory.csv")),
                *(str(p.relative_to(out)) for p in tries)]
    assert files == sorted(expected)
    # 5 files per point folder and one per solve (here 8.7 per point; 25 before, when every solve
    # was a result folder of 5 files and the point folder a copy of one)
    assert (len(files) - 4) / len(GAMMAS) < 10


def test_a_point_folder_is_its_best_try_written_as_a_result_folder(sweep):
    _, out, rows = sweep
    for row, folder in zip(rows, sorted(out.glob("0*"))):
        best = out / "tries" / folder.name / f"r{row['round']:02d}_{row['source']}.json"
        record, traj, ctrl = load_try(best)
        saved, saved_traj, saved_ctrl = load_result(folder)
        assert saved == record and saved["objective"] == row["objective"]
        for key in traj:
            np.testing.assert_array_equal(saved_traj[key], traj[key])
        for key in ctrl:
            np.testing.assert_array_equal(saved_ctrl[key], ctrl[key])


def test_the_dataset_holds_the_table_of_the_sweep(sweep):
    _, out, rows = sweep
    ds = fluid_ocp.load_sweep(out)
    assert dict(ds.sizes) == {"gamma": len(GAMMAS), "tau": SWEEP_SAMPLES}
    assert ds.gamma.values.tolist() == GAMMAS and ds.gamma.attrs["key"] == "parameters.Gamma"
    with open(out / "sweep.csv") as fh:
        table = list(csv.DictReader(fh))
    assert ds.objective.values.tolist() == [float(r["objective"]) for r in table]
    assert ds.final_time.values.tolist() == [float(r["final_time"]) for r in table]
    assert ds.status.values.tolist() == [r["status"] for r in table] == ["solved"] * 3
    assert ds.source.values.tolist() == [r["source"] for r in table]
    assert ds.success.values.tolist() == [True] * 3
    assert ds.iterations.values.tolist() == [int(r["iterations"]) for r in table]
    assert ds["round"].values.tolist() == [int(r["round"]) for r in table]
    assert ds.objective_multistart.values.tolist() == [float(r["objective_multistart"]) for r in table]
    # the ends have one neighbour only: NaN where a source reached nothing
    assert np.isnan(ds.objective_gamma_up.values[0]) and np.isnan(ds.objective_gamma_down.values[-1])
    assert ds.folder.values.tolist() == [p.name for p in sorted(out.glob("0*"))]
    assert ds.attrs["problem"] == "transfer-circle" and ds.attrs["kind"] == "transfer"


def test_the_dataset_holds_every_points_trajectories_on_one_normalised_time_grid(sweep):
    _, out, rows = sweep
    ds = fluid_ocp.load_sweep(out)
    tau = ds.tau.values
    assert tau[0] == 0.0 and tau[-1] == 1.0 and np.allclose(np.diff(tau), 1 / (SWEEP_SAMPLES - 1))
    for i, folder in enumerate(sorted(out.glob("0*"))):
        _, traj, ctrl = load_result(folder)
        T = ds.final_time.values[i]
        np.testing.assert_allclose(ds.t.values[i], tau * T, rtol=1e-15, atol=0)
        for key in SWEEP_TRAJECTORIES[:4]:
            np.testing.assert_allclose(ds[key].values[i], np.interp(tau * T, traj["t"], traj[key]),
                                       rtol=0, atol=1e-15, err_msg=key)
        # the controls held per interval: at the middle of interval k, interval k's value
        mids = 0.5 * (ctrl["t_start"] + ctrl["t_end"])
        np.testing.assert_array_equal(ds.Omega.sel(gamma=GAMMAS[i]).interp(tau=mids / T, method="nearest"),
                                      ctrl["Omega"])
        # from rest at the origin to the target (0.4, 0.2)
        assert (ds.x.values[i, 0], ds.y.values[i, 0]) == (0.0, 0.0)
        assert abs(ds.x.values[i, -1] - 0.4) < 1e-9 and abs(ds.y.values[i, -1] - 0.2) < 1e-9
    assert np.all(np.abs(ds.sdot.values) <= 3.0 + 1e-6) and np.all(np.abs(ds.Omega.values) <= 3.0 + 1e-6)


def test_a_sweep_returns_its_rows_as_a_table_a_notebook_shows(sweep):
    _, out, rows = sweep
    assert isinstance(rows, SweepTable) and rows.keys == ["gamma"]
    table = read_sweep(out / "sweep.csv")
    assert isinstance(table, SweepTable) and table.keys == ["gamma"]
    assert [r["objective"] for r in table] == [r["objective"] for r in rows]
    html = rows._repr_html_()
    assert "<b>Sweep: 3 points, 3 solved</b>" in html and html.count("<tr>") == 1 + len(GAMMAS)
    assert f"<td>{rows[1]['objective']:.8g}</td>" in html and f"<td>{rows[1]['source']}</td>" in html


def test_a_long_sweeps_notebook_table_shows_its_ends(sweep):
    rows = sweep[2]
    long = SweepTable([{**rows[0], "gamma": g} for g in np.linspace(0, 1, 45)], ["gamma"])
    html = long._repr_html_()
    assert html.count("<tr>") == 1 + SweepTable.HTML_ROWS + 1 and "... 25 more ..." in html
    assert "<th>0</th>" in html and "<th>44</th>" in html and "<th>10</th>" not in html


def test_a_resumed_sweep_rewrites_its_dataset_from_the_saved_tries(sweep, tmp_path):
    spec, out, rows = sweep
    again = tmp_path / "again"
    shutil.copytree(out, again)
    (again / "sweep.nc").unlink()
    stamps = {p: p.stat().st_mtime_ns for p in again.glob("tries/*/*.json")}
    resumed = run_sweep(spec, GAMMAS, again, solve_kwargs=SETTINGS, resume=True)
    assert {p: p.stat().st_mtime_ns for p in again.glob("tries/*/*.json")} == stamps   # none re-solved
    assert [r["objective"] for r in resumed] == [r["objective"] for r in rows]
    assert fluid_ocp.load_sweep(again).objective.values.tolist() == [r["objective"] for r in rows]


def test_without_xarray_the_sweep_runs_warns_once_and_leaves_no_stale_dataset(sweep, tmp_path, monkeypatch):
    spec, out, rows = sweep
    again = tmp_path / "bare"
    shutil.copytree(out, again)
    monkeypatch.setitem(sys.modules, "xarray", None)              # import xarray fails
    with pytest.warns(UserWarning) as caught:
        resumed = run_sweep(spec, GAMMAS, again, solve_kwargs=SETTINGS, resume=True)
    assert [r["objective"] for r in resumed] == [r["objective"] for r in rows]
    assert not (again / "sweep.nc").exists()
    messages = [str(w.message) for w in caught if "sweep.nc" in str(w.message)]
    assert len(messages) == 1 and "\n" not in messages[0] and "[data]" in messages[0]
    with pytest.raises(ImportError, match=r"the extra \[data\]") as info:
        fluid_ocp.load_sweep(again)
    assert "\n" not in str(info.value)


def test_the_command_line_without_xarray_says_so_in_one_line_and_exits_0(sweep, tmp_path, monkeypatch, capsys):
    from fluid_ocp.cli.main import main

    again = tmp_path / "cli"
    shutil.copytree(sweep[1], again)
    monkeypatch.setitem(sys.modules, "xarray", None)
    assert main(["sweep", "transfer-circle", "--gamma", "0:0.2:3", "--intervals", "16", "--starts", "1",
                 "--set", "solver.substeps=8", "--resume", "--quiet", "--out", str(again)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"ocp sweep: warning: {again / 'sweep.nc'} not written")
    assert (again / "sweep.png").is_file()


@pytest.mark.parametrize("what", ["missing", "not-netcdf"])
def test_a_sweep_folder_without_a_readable_dataset_is_named_in_one_line(tmp_path, what):
    if what == "not-netcdf":
        (tmp_path / "sweep.nc").write_text("not a dataset\n")
    with pytest.raises(SavedFileError) as info:
        fluid_ocp.load_sweep(tmp_path)
    assert str(info.value).startswith(str(tmp_path / "sweep.nc")) and "\n" not in str(info.value)


def test_a_try_file_that_is_not_one_is_named(tmp_path):
    path = tmp_path / "r00_multistart.json"
    for text, reason in (("[]", "expected a JSON object"), ("{}", "no record and tables"),
                         (json.dumps({"record": {}, "tables": {"trajectory": {"columns": ["t"], "rows": [[0.0]]}}}),
                          "missing column")):
        path.write_text(text)
        with pytest.raises(SavedFileError, match=reason) as info:
            load_try(path)
        assert str(info.value).startswith(str(path))
