"""--jobs is bounded like every other number, and a Dask scheduler that does not answer is bad
input found within seconds, with nothing created."""
import os
import subprocess
import sys
import time

import pytest

from fluid_ocp.cli.main import main

TOP = 4 * os.cpu_count()


@pytest.mark.parametrize("command", [["solve", "transfer-circle"], ["sweep", "transfer-circle", "--gamma", "0:1:2"]],
                         ids=["solve", "sweep"])
@pytest.mark.parametrize("jobs", [0, TOP + 1, 100000])
def test_jobs_out_of_range_is_refused_with_one_line(tmp_path, capsys, command, jobs):
    assert main([*command, "--jobs", str(jobs), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ocp {command[0]}: error: --jobs: must be an integer in [1, {TOP}] (4 x the "
                   f"{os.cpu_count()} cores), got {jobs}"]
    assert list(tmp_path.iterdir()) == []


def test_solver_jobs_of_a_problem_file_is_bounded_too(tmp_path, capsys, good_problem_file):
    good_problem_file.write_text(good_problem_file.read_text() + f"jobs = {TOP + 1}\n")
    assert main(["solve", str(good_problem_file), "--out", str(tmp_path / "out")]) == 2
    assert f"{good_problem_file}: solver.jobs: must be an integer in [1, {TOP}]" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_scheduler_that_does_not_answer_is_exit_2_naming_it_within_seconds(tmp_path):
    pytest.importorskip("distributed")
    start = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "sweep", "transfer-circle",
                          "--gamma", "0:1:2", "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "s")],
                         capture_output=True, text=True, timeout=60, cwd=tmp_path)
    seconds = time.monotonic() - start
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and seconds < 15
    assert len(lines) == 1 and lines[0].startswith(
        "ocp sweep: error: --scheduler: tcp://127.0.0.1:1: no Dask scheduler answered within 5 s")
    assert list(tmp_path.iterdir()) == []
