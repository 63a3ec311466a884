"""ocp.search.pool: one process pool that owns its workers' lifetime (signals, death with the
parent, shutdown), never starts more workers than tasks and bounds ``jobs``."""
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time

import pytest

from fluid_ocp.ocp.search.pool import Pool, check_jobs, max_jobs


def pid_after(seconds):
    time.sleep(seconds)
    return os.getpid()


def signal_dispositions(_):
    return signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)


def test_never_more_workers_than_tasks():
    with Pool(4) as p:
        pids = p.map(pid_after, [(0.5,), (0.5,)])
        workers = mp.active_children()
    assert len(set(pids)) == 2 and len(workers) == 2 and os.getpid() not in pids


@pytest.mark.parametrize("jobs", [0, -1, 2.0, True, None])
def test_jobs_must_be_a_positive_integer(jobs):
    with pytest.raises(ValueError, match="jobs: must be an integer"):
        Pool(jobs)


def test_jobs_above_four_per_core_are_refused_with_one_line():
    with pytest.raises(ValueError) as err:
        check_jobs(max_jobs() + 1, "--jobs")
    message = str(err.value)
    assert max_jobs() == 4 * os.cpu_count() and "\n" not in message
    assert message.startswith(f"--jobs: must be an integer in [1, {max_jobs()}]")


def test_workers_ignore_sigint_and_die_on_sigterm():
    with Pool(2) as p:
        got = p.map(signal_dispositions, [(0,)])
    assert got == [(signal.SIG_IGN, signal.SIG_DFL)]


def test_results_come_in_task_order_and_one_process_runs_them_here():
    with Pool(1) as p:
        assert p.map(pid_after, [(0.0,)] * 3) == [os.getpid()] * 3


def test_an_error_in_the_parent_does_not_wait_for_running_tasks():
    """close() after an exception terminates the workers: a minute-long task is not waited for."""
    def stop(result):
        raise RuntimeError("stop")
    start = time.monotonic()
    with pytest.raises(RuntimeError, match="stop"):
        with Pool(2) as p:
            p.map(pid_after, [(0.0,), (60.0,)], on_result=stop)
    assert time.monotonic() - start < 5 and mp.active_children() == []


PARENT = """
import sys, time
from fluid_ocp.ocp.search import pool
from fluid_ocp.ocp import interrupt
if sys.argv[1] == "watchdog-only":          # as on a platform without PR_SET_PDEATHSIG
    pool.die_with_parent = lambda: None
def child(_):
    import os
    # one write per line, atomic on a pipe: two workers' print()s could interleave
    # ("worker 17369worker 17370")
    os.write(1, f"worker {os.getpid()}\\n".encode())
    time.sleep(60)
p = pool.Pool(2)
p.map(child, [(0,), (1,)])
"""


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc (Linux)")
@pytest.mark.parametrize("how", ["pdeathsig", "watchdog-only"])
def test_workers_end_within_seconds_of_their_parent_being_killed(tmp_path, how):
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    run = subprocess.Popen([sys.executable, str(script), how], stdout=subprocess.PIPE, text=True,
                           cwd=tmp_path)
    workers = [int(run.stdout.readline().split()[1]) for _ in range(2)]
    run.kill()
    run.wait()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_running(pid) for pid in workers):
        time.sleep(0.1)
    left = [pid for pid in workers if _running(pid)]
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert left == []


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] not in "ZX"
    except OSError:
        return False
