"""Never delete or hide a file the project did not write; names never leave results/."""
import os
import stat
import subprocess
import sys

import pytest

from fluid_ocp.cli.main import main
from fluid_ocp.problems.store import MARKER, staged_folder

# a grid whose answer passes the full-model check (4 RK4 steps per interval at N = 8 miss it:
# 2.2e-5 > 1e-5, an honest "unverified" with exit 1, which is not what these tests are about)
SMALL = ["--starts", "1", "--intervals", "8", "--set", "solver.substeps=16"]


def _tree(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_folder_with_a_foreign_file_is_refused_and_the_file_kept(tmp_path, capsys):
    out = tmp_path / "D"
    out.mkdir()
    (out / "thesis.tex").write_bytes(b"\x00precious\n")
    assert main(["solve", "transfer-circle", *SMALL, "--out", str(out)]) == 2
    assert (out / "thesis.tex").read_bytes() == b"\x00precious\n"
    assert _tree(tmp_path) == ["D", "D/thesis.tex"]
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and str(out) in err


def test_a_regular_file_as_out_is_refused_and_kept(tmp_path, capsys):
    out = tmp_path / "F"
    out.write_text("mine")
    assert main(["solve", "transfer-circle", *SMALL, "--out", str(out)]) == 2
    assert out.read_text() == "mine" and _tree(tmp_path) == ["F"]


def test_a_sweep_into_a_foreign_folder_is_refused_before_anything_is_created(tmp_path):
    out = tmp_path / "S"
    out.mkdir()
    (out / "notes.txt").write_text("x")
    assert main(["sweep", "transfer-circle", "--gamma", "0:1:2", *SMALL, "--out", str(out)]) == 2
    assert _tree(tmp_path) == ["S", "S/notes.txt"]


def test_a_marked_result_is_replaced_and_an_empty_folder_used(tmp_path):
    out = tmp_path / "R"
    out.mkdir()                                   # empty: used
    assert main(["solve", "transfer-circle", *SMALL, "--out", str(out)]) == 0
    assert (out / MARKER).read_text().strip() == "result"
    (out / "solution.json").write_text("old")
    assert main(["solve", "transfer-circle", *SMALL, "--out", str(out)]) == 0   # ours: replaced
    assert (out / "solution.json").read_text() != "old"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("name", ["", ".", "..", "../x", "/abs", "a/b", "x y", "a\\b", "é"])
def test_an_unsafe_problem_name_is_refused_and_nothing_created(tmp_path, monkeypatch, capsys, name):
    from fluid_ocp import problems
    problem = tmp_path / "p.toml"
    text = (problems.FOLDER / "transfer-circle.toml").read_text()
    problem.write_text(text.replace('name = "transfer-circle"', f'name = "{name}"'))
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["solve", str(problem), *SMALL]) == 2
    assert "name:" in capsys.readouterr().err
    assert _tree(tmp_path) == ["cwd", "p.toml"]


def test_result_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        with staged_folder(tmp_path / "R") as tmp:
            from fluid_ocp.problems.store import write_text_atomic
            write_text_atomic(tmp / "a.csv", "x\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "R").stat().st_mode) == 0o755
    assert stat.S_IMODE((tmp_path / "R" / "a.csv").stat().st_mode) == 0o644


def test_a_stale_partial_of_a_dead_process_is_removed_on_the_next_run(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = tmp_path / f".R.{dead}.abc123.partial"
    stale.mkdir()
    (stale / MARKER).write_text("result\n")
    foreign = tmp_path / f".R.{dead}.zzz.partial"      # not ours (no marker): left alone
    foreign.mkdir()
    with staged_folder(tmp_path / "R"):
        pass
    assert not stale.exists() and foreign.exists()
