"""SIGINT and SIGTERM end every command within 5 s in any phase (compile, screen, hops, polish,
check, plot): exit 130 or 143, no result folder, no process of the run left; and when the main
process is killed outright its workers notice and end too.

Each run is its own session (``start_new_session``), so every process it started (workers,
compilers) is found by its session id in /proc, even once re-parented. A phase is held open by
tests/cli/phase_harness.py; the compile phase by a compiler that takes a minute.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="reads /proc (Linux)")

HARNESS = Path(__file__).with_name("phase_harness.py")
# the default path of a transfer: a search in 2 worker processes with compiled kernels
SEARCH = ["solve", "transfer-circle", "--starts", "2", "--budget", "0.5", "--jobs", "2"]
SINGLE = ["solve", "transfer-circle", "--starts", "1", "--intervals", "16"]
SWEEP = ["sweep", "transfer-circle", "--gamma", "0:0.3:4", "--intervals", "16", "--starts", "1",
         "--jobs", "2"]
PHASES = {"compile": SEARCH, "screen": SEARCH, "hops": SEARCH, "polish": SEARCH,
          "check": SINGLE, "plot": SINGLE}
EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}


def alive_in_session(sid: int) -> list[int]:
    """Processes of session `sid` that still run (zombies are dead: only not yet reaped)."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        state, _, _, session = stat[stat.rindex(")") + 2:].split()[:4]
        if int(session) == sid and state not in "ZX":
            found.append(int(entry))
    return found


def start(tmp_path, phase, args, env=None):
    """The run, started in its own session, once it has entered `phase` (its marker exists)."""
    marker = tmp_path / "marker"
    run = subprocess.Popen([sys.executable, str(HARNESS), phase, str(marker), *args],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           start_new_session=True, env={**os.environ, **(env or {})})
    deadline = time.monotonic() + 300
    while not marker.exists():
        if run.poll() is not None or time.monotonic() > deadline:
            run.kill()
            pytest.fail(f"never reached {phase}: {run.communicate()[1][-2000:]}")
        time.sleep(0.05)
    time.sleep(0.3)
    return run


def stop(run, signum) -> tuple[int, float, list[int]]:
    """Send `signum`; (exit code, seconds to exit, processes of the run left 5 s after it)."""
    sent = time.monotonic()
    os.kill(run.pid, signum)
    try:
        code = run.wait(timeout=10)
    except subprocess.TimeoutExpired:
        code = None
    seconds = time.monotonic() - sent
    left = alive_in_session(run.pid)
    while left and time.monotonic() < sent + 5:
        time.sleep(0.1)
        left = alive_in_session(run.pid)
    for pid in left:                   # never leave them to the next test
        os.kill(pid, signal.SIGKILL)
    if code is None:
        run.kill()
    run.communicate()
    return code, seconds, left


def compile_env(tmp_path) -> dict:
    """A cold kernel cache and a compiler that marks the phase and takes a minute (its sleep is
    its child: the whole compiler's process tree must go)."""
    cc = tmp_path / "slowcc"
    cc.write_text(f"#!/bin/sh\necho compile > {tmp_path / 'marker'}\nsleep 60\n")
    cc.chmod(0o755)
    return {"OCP_CACHE_DIR": str(tmp_path / "cache"), "OCP_CC": str(cc)}


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("phase", PHASES)
def test_a_signal_in_any_phase_ends_the_run_cleanly_within_5_s(tmp_path, phase, signum):
    out = tmp_path / "out"
    env = compile_env(tmp_path) if phase == "compile" else None
    run = start(tmp_path, phase if phase != "compile" else "none", [*PHASES[phase], "--out", str(out)], env)
    code, seconds, left = stop(run, signum)
    assert (code, left) == (EXIT[signum], []) and seconds < 5
    assert not out.exists() and not list(tmp_path.glob(".out*"))


def test_workers_end_when_the_main_process_is_killed_outright(tmp_path):
    run = start(tmp_path, "screen", [*SEARCH, "--out", str(tmp_path / "out")])
    assert len(alive_in_session(run.pid)) >= 3, "the main process and its two workers"
    code, _, left = stop(run, signal.SIGKILL)
    assert code == -signal.SIGKILL and left == []


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_a_sweep_stopped_leaves_no_worker_to_write_its_folder(tmp_path, signum):
    out = tmp_path / "sweep"
    run = start(tmp_path, "sweep", [*SWEEP, "--out", str(out)])
    code, seconds, left = stop(run, signum)
    assert left == [] and code == EXIT.get(signum, -signum) and seconds < 5
    time.sleep(1)
    assert not list(out.glob("tries/*/*.json")) and not list(out.glob("**/.*partial"))
    assert not list(out.glob("**/.*.tmp"))
