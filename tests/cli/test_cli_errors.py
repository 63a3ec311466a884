"""The `ocp` command: exit codes and one-line messages for bad input; nothing is written."""
import json
import subprocess
import sys

import pytest

from shared import GOOD_TRANSFER, SMALL_SOLVER

GOOD = GOOD_TRANSFER + SMALL_SOLVER


def ocp(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


@pytest.mark.parametrize("command", ["list", "solve", "sweep", "verify", "plot"])
def test_every_command_has_help(command):
    run = ocp(command, "--help")
    assert run.returncode == 0 and "usage: ocp" in run.stdout


def test_list_names_every_problem_with_a_description():
    run = ocp("list")
    assert run.returncode == 0
    lines = dict(line.split(None, 1) for line in run.stdout.strip().splitlines())
    assert {"transfer-circle", "hold-outside", "fig3"} <= set(lines)
    assert all(len(d) > 10 for d in lines.values())


@pytest.mark.parametrize("content, expected", [
    (None, "file: not found"),
    (GOOD.replace("x = 0.1", "x = = 0.1"), "syntax:"),
    (GOOD.replace("sdot_max = 3.0", "sdot_max = \"fast\""), "bounds.sdot_max: expected a number"),
    (GOOD.replace("[target]", "[target]\nz = 1.0"), "target.z: unknown key"),
    (GOOD.replace("Omega_max = 3.0", "Omega_max = -3.0"), "bounds.Omega_max: must be in [1e-06, 1e+06]"),
], ids=["missing-file", "syntax-error", "wrong-type", "unknown-key", "out-of-range"])
def test_bad_problem_file_exits_2_with_one_line_and_writes_nothing(tmp_path, content, expected):
    path = tmp_path / "p.toml"
    if content is not None:
        path.write_text(content)
    out = tmp_path / "out"
    run = ocp("solve", path, "--out", out)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0] and "Traceback" not in run.stderr
    assert not out.exists()


@pytest.mark.parametrize("args, expected", [
    (["--set", "bounds.sdot_max=0"], "bounds.sdot_max: must be in [1e-06, 1e+06]"),
    (["--set", "nonsense"], "expected KEY=VALUE"),
    (["--set", "solver.colour=3"], "solver.colour: unknown key"),
    (["--intervals", "1"], "--intervals: must be in [2, 5000]"),
    (["--gamma", "nan"], "parameters.Gamma: must be finite"),
])
def test_bad_overrides_exit_2(tmp_path, args, expected):
    out = tmp_path / "out"
    run = ocp("solve", "transfer-circle", *args, "--out", out)
    assert run.returncode == 2 and expected in run.stderr, run.stderr
    assert not out.exists()


@pytest.mark.parametrize("args, line", [
    (["transfer-circle", "--set", "bounds.Omega_mx=1"],
     "ocp solve: error: --set: bounds.Omega_mx: unknown key; did you mean 'Omega_max'? (allowed: sdot_max, Omega_max)"),
    (["transfer-circle", "--set", "Gama=1"], "ocp solve: error: --set: Gama: unknown key; did you mean 'parameters.Gamma'?"),
    (["transfer-circel"], "ocp solve: error: transfer-circel: name: no such problem and no such file; "
                          "did you mean 'transfer-circle'?"),
], ids=["set-key", "set-top-level-key", "problem-name"])
def test_misspelt_input_is_one_line_with_a_did_you_mean_blamed_on_its_source(tmp_path, args, line):
    """A bad --set key is --set's fault, not the shipped problems/transfer-circle.toml's."""
    out = tmp_path / "out"
    run = ocp("solve", *args, "--out", out)
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1 and lines[0].startswith(line), run.stderr
    assert ".toml" not in lines[0] and not out.exists()


def test_bad_sweep_grid_exits_2(tmp_path):
    run = ocp("sweep", "transfer-circle", "--gamma", "0:1", "--out", tmp_path / "s")
    assert run.returncode == 2 and "expected START:STOP:COUNT" in run.stderr


def test_verify_of_a_folder_without_results_exits_2(tmp_path):
    run = ocp("verify", tmp_path)
    assert run.returncode == 2 and "not a result folder" in run.stderr


@pytest.mark.slow
def test_failed_solve_exits_1_and_still_writes_the_result(tmp_path, good_problem_file):
    out = tmp_path / "out"
    run = ocp("solve", good_problem_file, "--max-iter", "2", "--starts", "1", "--out", out)
    assert run.returncode == 1, run.stderr
    record = json.loads((out / "solution.json").read_text())
    assert record["status"] == "iteration_limit" and record["success"] is False
    assert (out / "trajectory.csv").is_file() and (out / "controls.csv").is_file()


@pytest.mark.slow
def test_solve_verify_plot_round_trip(tmp_path):
    out = tmp_path / "r"
    assert ocp("solve", "hold-circle", "--intervals", "12", "--out", out).returncode == 0
    for name in ("path.png", "path.pdf", "time.png", "time.pdf"):
        (out / name).unlink()
    run = ocp("plot", out)
    assert run.returncode == 0 and all((out / n).is_file() for n in ("path.png", "time.pdf"))
    run = ocp("verify", out)
    assert run.returncode == 0 and "full-model deviation from the saved trajectory" in run.stdout
    # a tampered control makes verification fail
    lines = (out / "controls.csv").read_text().splitlines()
    t0, t1, sdot, omega = lines[3].split(",")
    lines[3] = ",".join([t0, t1, str(float(sdot) + 0.5), omega])
    (out / "controls.csv").write_text("\n".join(lines) + "\n")
    assert ocp("verify", out).returncode == 1


@pytest.mark.parametrize("command, flag, value", [
    ("solve", "--intervals", 5001), ("solve", "--degree", 10), ("solve", "--starts", 0),
    ("solve", "--max-iter", 200000), ("sweep", "--intervals", 1), ("compare", "--max-iter", 0),
])
def test_solver_flags_are_checked_by_the_problem_schema(tmp_path, capsys, command, flag, value):
    """A flag is refused with the reason the same value gets as a problem-file key."""
    from fluid_ocp.cli.main import main
    from fluid_ocp.problems import ProblemError, load_problem

    name = "fig3" if command == "compare" else "transfer-circle"
    extra = ["--gamma", "0:1:2"] if command == "sweep" else []
    out = tmp_path / "out"
    assert main([command, name, flag, str(value), *extra, "--out", str(out)]) == 2
    key = "solver." + flag[2:].replace("-", "_")
    with pytest.raises(ProblemError) as err:
        load_problem(name).with_overrides({key: value})
    assert capsys.readouterr().err.strip().endswith(f"{flag}: {err.value.reason}")
    assert not out.exists()


def test_an_internal_error_is_one_line_and_exit_3_with_the_traceback_under_debug(monkeypatch, capsys):
    import fluid_ocp.cli.main as cli_main
    def broken(args):
        raise AttributeError("'list' object has no attribute 'T'")

    monkeypatch.setitem(cli_main.COMMANDS, "list", broken)
    assert cli_main.main(["list"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["ocp list: internal error: AttributeError: 'list' object has no attribute 'T' "
                   "(run with --debug for the traceback)"]
    with pytest.raises(AttributeError):
        cli_main.main(["--debug", "list"])


def test_a_name_the_terminal_cannot_encode_is_printed_escaped_not_an_error(tmp_path):
    """PYTHONIOENCODING=ascii and a non-ASCII --out: the result was written, then exit 3."""
    import os

    out = tmp_path / "résultat"
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "solve", "transfer-circle", "--starts", "1",
                          "--intervals", "8", "--set", "solver.substeps=16", "--no-plots", "--out", str(out)],
                         capture_output=True, env={**os.environ, "PYTHONIOENCODING": "ascii"}, timeout=600)
    assert run.returncode == 0, run.stderr.decode("ascii", "replace")
    assert (out / "solution.json").is_file()
    assert f"wrote {tmp_path}/r\\xe9sultat/".encode() in run.stdout
