"""Progress of long commands: plain lines without carriage returns when stderr is a pipe."""
import io
import subprocess
import sys

import pytest

from fluid_ocp.cli.progress import Progress


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_plain_lines_in_a_pipe_carry_counts_best_and_eta():
    stream = io.StringIO()
    with Progress("job", 4, stream=stream) as bar:
        for k in range(1, 5):
            bar(k, 4, best=10.0 / k)
    text = stream.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert len(lines) == 4 and lines[0].startswith("job: 1/4") and "eta" in lines[0]
    assert "best 2.5" in lines[-1] and "elapsed" in lines[-1]


def test_a_terminal_gets_a_tqdm_bar():
    stream = _Tty()
    with Progress("job", 2, stream=stream) as bar:
        bar(1, 2, best=3.0)
        bar(2, 2, best=3.0)
    assert "\r" in stream.getvalue() and "2/2" in stream.getvalue() and "best 3" in stream.getvalue()


@pytest.mark.parametrize("stream", [io.StringIO, _Tty])
def test_quiet_writes_nothing(stream):
    s = stream()
    with Progress("job", 2, stream=s, quiet=True) as bar:
        bar(1, 2, best=1.0)
    assert s.getvalue() == ""


def _solve(tmp_path, *extra):
    return subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "solve", "transfer-circle", "--intervals", "12",
                           "--starts", "2", "--budget", "0.001", "--max-iter", "60", "--out", str(tmp_path / "r"), *extra],
                          capture_output=True, text=True, timeout=300)


def test_solve_reports_each_phase_and_start_without_carriage_returns_in_a_pipe(tmp_path):
    run = _solve(tmp_path)
    assert run.returncode in (0, 1), run.stderr
    assert "\r" not in run.stderr
    lines = run.stderr.splitlines()
    screen = [line.split()[3] for line in lines if line.startswith("transfer-circle starts screen:")]
    from fluid_ocp.ocp.search.strategy import Search

    most = Search().max_starts                      # the most the screen may run: a fixed total
    assert screen == [f"1/{most}", f"2/{most}"]
    phases = [line.split(":")[0].split(" ", 2)[2] for line in lines if line.startswith("transfer-circle starts ")]
    order = list(dict.fromkeys(phases))
    assert order[0] == "screen" and order[-2:] == ["check", "write and plot"]
    assert set(order) <= {"screen", "hops", "polish", "finish", "check", "write and plot"}


def test_solve_quiet_prints_no_progress(tmp_path):
    run = _solve(tmp_path, "--quiet")
    assert run.returncode in (0, 1) and run.stderr == ""


def test_sweep_reports_each_point_without_carriage_returns_in_a_pipe(tmp_path):
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "sweep", "transfer-circle", "--gamma", "0:0.1:2",
                          "--intervals", "12", "--starts", "1", "--max-iter", "60", "--out", str(tmp_path / "s")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode in (0, 1), run.stderr
    assert "\r" not in run.stderr
    lines = [line for line in run.stderr.splitlines() if line.startswith("transfer-circle sweep multistart:")]
    assert [line.split()[3] for line in lines] == ["1/2", "2/2"]     # round 0: each point's multistart
