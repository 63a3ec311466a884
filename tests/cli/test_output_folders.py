"""An output folder that cannot be written is bad input found before anything is solved (exit 2,
one line naming it); a write that fails after the solve (a full disk) is exit 1 with one line,
the earlier result intact and no temporary left."""
import os
import resource
import signal
import subprocess
import sys

import pytest

from fluid_ocp.cli.main import main
from shared import read_only

SMALL = ["--starts", "1", "--intervals", "8", "--set", "solver.substeps=16", "--quiet"]


def test_a_read_only_current_folder_is_refused_before_the_solve(tmp_path, monkeypatch, capsys):
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    with read_only(work):
        assert main(["solve", "transfer-circle", *SMALL, "--no-plots"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.strip().splitlines() == [
        "ocp solve: error: results/transfer-circle: cannot write into . (Permission denied)"
        if os.geteuid() else
        "ocp solve: error: results/transfer-circle: cannot write into . (Operation not permitted)"]
    assert list(work.iterdir()) == []


@pytest.mark.parametrize("command", [["solve", "transfer-circle"], ["sweep", "transfer-circle", "--gamma", "0:0.1:2"]],
                         ids=["solve", "sweep"])
def test_an_out_under_a_read_only_folder_is_refused_before_the_solve(tmp_path, capsys, command):
    locked = tmp_path / "locked"
    locked.mkdir()
    with read_only(locked):
        assert main([*command, *SMALL, "--out", str(locked / "sub" / "r")]) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == "" and len(lines) == 1 and f"cannot write into {locked}" in lines[0]
    assert list(locked.iterdir()) == []


def _small_files():
    """In the child: files above 2 kB cannot be written (EFBIG, as a full disk would refuse)."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))


def test_a_full_disk_after_the_solve_is_exit_1_and_keeps_the_earlier_result(tmp_path):
    out = tmp_path / "r"
    assert main(["solve", "transfer-circle", *SMALL, "--no-plots", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "solve", "transfer-circle", *SMALL,
                          "--no-plots", "--out", str(out)], capture_output=True, text=True,
                         preexec_fn=_small_files)
    assert run.returncode == 1, run.stderr
    lines = run.stderr.strip().splitlines()
    assert lines == [f"ocp solve: error: {out}: could not be written (File too large); nothing there "
                     "was replaced"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
