"""A fault of the kernel cache is never exit 3: `ocp solve --compile` warns in one line naming
what failed and solves in pure CasADi (each case was exit 3, "internal error", or a crash)."""
import os
import subprocess
import sys

import pytest

from shared import read_only

SOLVE = [sys.executable, "-m", "fluid_ocp.cli.main", "solve", "transfer-circle", "--starts", "1",
         "--intervals", "16", "--set", "solver.substeps=8", "--compile", "--no-plots", "--quiet"]


def solve(tmp_path, env):
    return subprocess.run([*SOLVE, "--out", str(tmp_path / "r")], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path, env={**os.environ, **env})


def check(run, named: str):
    assert run.returncode == 0, run.stderr[-2000:]
    warnings = [line for line in run.stderr.splitlines() if line]
    assert len(warnings) == 1 and warnings[0].startswith("ocp solve: warning: compiled kernels "
                                                         "unavailable, using pure CasADi: ")
    assert named in warnings[0] and "solved" in run.stdout


def test_a_cache_folder_that_is_a_regular_file(tmp_path):
    (tmp_path / "cache").write_text("not a folder")
    check(solve(tmp_path, {"OCP_CACHE_DIR": str(tmp_path / "cache")}), "OCP_CACHE_DIR")


def test_an_empty_read_only_cache_folder(tmp_path):
    (tmp_path / "cache").mkdir()
    with read_only(tmp_path / "cache"):
        check(solve(tmp_path, {"OCP_CACHE_DIR": str(tmp_path / "cache")}), "OCP_CACHE_DIR")


def test_a_home_that_cannot_be_written(tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "OCP_CACHE_DIR"}
    with read_only(home):
        run = subprocess.run([*SOLVE, "--out", str(tmp_path / "r")], capture_output=True, text=True,
                             timeout=600, cwd=tmp_path, env={**env, "HOME": str(home)})
    check(run, str(home / ".cache" / "fluid-ocp"))


@pytest.mark.parametrize("flags", ['-O1 "-march=native', "-O1 'x"])
def test_compiler_flags_with_an_unbalanced_quote(tmp_path, flags):
    check(solve(tmp_path, {"OCP_CFLAGS": flags, "OCP_CACHE_DIR": str(tmp_path / "cache")}), "OCP_CFLAGS")


@pytest.mark.slow
def test_a_search_in_worker_processes_warns_once(tmp_path):
    """The screen's and the polish's kernels are two libraries: one fault, one line."""
    (tmp_path / "cache").write_text("not a folder")
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "solve", "transfer-circle", "--starts", "2",
                          "--budget", "0.5", "--jobs", "2", "--no-plots", "--quiet", "--out", str(tmp_path / "r")],
                         capture_output=True, text=True, timeout=900, cwd=tmp_path,
                         env={**os.environ, "OCP_CACHE_DIR": str(tmp_path / "cache")})
    check(run, f"the kernel cache {tmp_path / 'cache'} cannot be used (Not a directory")
