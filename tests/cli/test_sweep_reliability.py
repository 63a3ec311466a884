"""Sweeps survive kill -9, resume without duplicates, and do not depend on --jobs, --chains or Dask."""
import csv
import os
import signal
import subprocess
import sys
import time

import pytest

from fluid_ocp import problems
from fluid_ocp.problems.sweep import run_sweep

GAMMAS = [0.0, 0.1, 0.2, 0.3]
SETTINGS = dict(intervals=16, starts=1)
# 8 RK4 steps per interval: at N = 16 every point passes the full-model check (4 do not, 2.6e-5)
ARGS = ["--gamma", "0:0.3:4", "--intervals", "16", "--starts", "1", "--chains", "2",
        "--set", "solver.substeps=8"]


def table(folder):
    """sweep.csv without the wall-clock column (the only one that may differ between runs)."""
    with open(folder / "sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    for row in rows:
        row.pop("solve_seconds")
    return rows


def finished(out):
    """The solves of a sweep that completed, one file each (a hidden .tmp file is one being
    written)."""
    return [p for p in out.glob("tries/*/*.json") if not p.name.startswith(".")]


def sweep_cli(out, *extra):
    return subprocess.Popen([sys.executable, "-m", "fluid_ocp.cli.main", "sweep", "transfer-circle", *ARGS,
                             "--out", str(out), *extra], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference")
    run = sweep_cli(out)
    _, err = run.communicate(timeout=600)
    assert run.returncode == 0, err
    return out


def test_sweep_table_does_not_depend_on_jobs(reference, tmp_path):
    run = sweep_cli(tmp_path / "jobs2", "--jobs", "2", "--chains", "1")
    _, err = run.communicate(timeout=600)
    assert run.returncode == 0, err
    assert table(tmp_path / "jobs2") == table(reference)


@pytest.mark.slow
def test_resume_after_kill_9_recomputes_only_what_is_missing(reference, tmp_path):
    out = tmp_path / "killed"
    run = sweep_cli(out)
    deadline = time.time() + 300
    while not finished(out) and time.time() < deadline:
        time.sleep(0.05)
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    kept = {str(p): p.stat().st_mtime_ns for p in finished(out)}
    total = len(finished(reference))
    assert 1 <= len(kept) < total, "the kill must land mid-sweep"
    resumed = sweep_cli(out, "--resume")
    _, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err
    # finished solves were kept, not recomputed; no solve is duplicated; no temporary left
    assert {str(p): p.stat().st_mtime_ns for p in finished(out) if str(p) in kept} == kept
    names = lambda root: sorted(str(p.relative_to(root)) for p in [*root.glob("**/solution.json"),
                                                                   *finished(root)])
    assert names(out) == names(reference)
    assert not list(out.glob("**/.*partial")) and not list(out.glob("**/.*.tmp"))
    assert table(out) == table(reference)


@pytest.mark.slow
def test_sweep_on_a_dask_local_cluster_gives_the_same_table(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = problems.load_problem("transfer-circle").with_overrides({"solver.substeps": 8})   # as ARGS
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        run_sweep(spec, GAMMAS, tmp_path / "dask", chains=2, solve_kwargs=SETTINGS,
                  scheduler=cluster.scheduler_address, progress=False)
    assert table(tmp_path / "dask") == table(reference)


def test_a_failed_point_is_recorded_and_the_sweep_goes_on(tmp_path):
    spec = problems.load_problem("transfer-circle")
    rows = run_sweep(spec, [0.0, 0.1], tmp_path, solve_kwargs=dict(intervals=16, starts=1, max_iter=3),
                     progress=False)
    assert [r["status"] for r in rows] == ["iteration_limit", "iteration_limit"]
    assert len(list(tmp_path.glob("0*/solution.json"))) == 2


def test_resume_after_ctrl_c_gives_the_uninterrupted_table(reference, tmp_path):
    out = tmp_path / "interrupted"
    run = sweep_cli(out)
    deadline = time.time() + 300
    while not finished(out) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.2)
    os.kill(run.pid, signal.SIGINT)
    _, err = run.communicate(timeout=5)
    assert run.returncode == 130, err
    assert 1 <= len(finished(out)) < len(finished(reference)), "Ctrl-C must land mid-sweep"
    assert not list(out.glob("**/.*partial")) and not list(out.glob("**/.*.tmp"))
    resumed = sweep_cli(out, "--resume")
    _, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err
    assert table(out) == table(reference)


def test_resume_recomputes_a_point_whose_saved_files_are_bad(reference, tmp_path):
    """A NaN in a saved point's controls (its folder's controls.csv and its tries' controls
    table): that point is solved again and published again, the table unchanged."""
    import json
    import shutil

    out = tmp_path / "tampered"
    shutil.copytree(reference, out)
    point = sorted(p.parent for p in out.glob("0*/controls.csv"))[1]
    controls = point / "controls.csv"
    lines = controls.read_text().splitlines()
    lines[2] = ",".join(lines[2].split(",")[:3] + ["nan"])
    controls.write_text("\n".join(lines) + "\n")
    tries = sorted(out.glob(f"tries/{point.name}/*.json"))
    for path in tries:                     # a try's null is a non-finite number (NaN)
        data = json.loads(path.read_text())
        data["tables"]["controls"]["rows"][1][3] = None
        path.write_text(json.dumps(data))
    resumed = sweep_cli(out, "--resume")
    _, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err
    assert len(tries) >= 2 and "nan" not in controls.read_text()
    assert all(None not in row for path in tries
               for row in json.loads(path.read_text())["tables"]["controls"]["rows"])
    assert table(out) == table(reference)


@pytest.mark.parametrize("content", ["", "gamma,objective\n", "gamma,status,success,objective\n0.0,solved\n"],
                         ids=["empty", "no-status-column", "short-row"])
def test_plot_of_a_bad_sweep_table_exits_2_naming_it(tmp_path, capsys, content):
    from fluid_ocp.cli.main import main

    (tmp_path / "sweep.csv").write_text(content)
    assert main(["plot", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "sweep.csv") in err and len(err.strip().splitlines()) == 1


def test_plot_of_a_sweep_table_without_points_is_refused_and_its_stale_plot_removed(reference, tmp_path, capsys):
    """Only the header left: "plotted" with the old sweep.png showing the deleted points, before."""
    import shutil

    from fluid_ocp.cli.main import main

    out = tmp_path / "emptied"
    shutil.copytree(reference, out)
    assert (out / "sweep.png").is_file()
    header = (out / "sweep.csv").read_text().splitlines()[0]
    (out / "sweep.csv").write_text(header + "\n")
    assert main(["plot", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{out / 'sweep.csv'}: no points" in err[0]
    assert not (out / "sweep.png").exists() and not (out / "sweep.pdf").exists()
