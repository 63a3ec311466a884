"""Concurrent writers are safe: a sweep folder has one writer at a time (a second, e.g. a
--resume while the sweep still runs, is refused with one line and touches nothing), two writers of
one result folder both finish with a complete folder, and a live run's temporaries are never
removed."""
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time
from pathlib import Path


from fluid_ocp.problems.store import MARKER, remove_dead_temporaries, staged_folder

HARNESS = Path(__file__).with_name("phase_harness.py")
SWEEP = ["sweep", "transfer-circle", "--gamma", "0:0.1:2", "--intervals", "16", "--starts", "1"]


def test_a_second_writer_of_a_sweep_folder_is_refused_and_touches_nothing(tmp_path):
    out, marker = tmp_path / "sweep", tmp_path / "marker"
    first = subprocess.Popen([sys.executable, str(HARNESS), "sweep", str(marker), *SWEEP, "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not marker.exists():
            assert first.poll() is None and time.monotonic() < deadline, first.communicate()[1]
            time.sleep(0.05)
        # what the first run is writing at that moment: the temporary of a try, named by its pid
        live = out / "tries" / "000_gamma+0.000000" / f".r00_multistart.json.{first.pid}.abcd1234.tmp"
        live.parent.mkdir(parents=True)
        live.write_text("{\n")
        before = sorted(str(p) for p in out.rglob("*"))
        second = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", *SWEEP, "--resume",
                                 "--out", str(out)], capture_output=True, text=True, timeout=120)
        assert second.returncode == 2
        assert second.stderr.strip().splitlines() == [
            f"ocp sweep: error: {out}: another process is writing this sweep folder; wait for it "
            "to end, or give another folder"]
        assert sorted(str(p) for p in out.rglob("*")) == before and live.is_file()
    finally:
        first.send_signal(signal.SIGTERM)
        first.communicate(timeout=10)
    assert first.returncode == 143


def _write_many(dest: str, n: int, tag: str):
    for k in range(n):
        with staged_folder(Path(dest)) as tmp:
            (tmp / "solution.json").write_text(f'{{"writer": "{tag}", "k": {k}}}\n')


def test_two_writers_of_one_result_folder_both_finish_with_a_complete_folder(tmp_path):
    dest = tmp_path / "r"
    ctx = mp.get_context("fork")
    writers = [ctx.Process(target=_write_many, args=(str(dest), 1000, tag)) for tag in "ab"]
    for w in writers:
        w.start()
    for w in writers:
        w.join(120)
    assert [w.exitcode for w in writers] == [0, 0]
    assert sorted(p.name for p in dest.iterdir()) == [MARKER, "solution.json"]
    assert '"k": 999' in (dest / "solution.json").read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["r"]       # every folder moved aside removed


def test_a_sweeps_file_temporaries_of_a_dead_process_are_removed_and_a_live_ones_kept(tmp_path):
    """A try being written is a file .NAME.PID.XXXX.tmp in tries/POINT/ (no marker of its own):
    the next writer of the sweep removes a dead run's, never a live one's nor other files."""
    from fluid_ocp.problems.store import held_folder

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    out = tmp_path / "sweep"
    point = out / "tries" / "000_gamma+0.000000"
    point.mkdir(parents=True)
    (out / MARKER).write_text("sweep\n")
    files = {who: point / f".r00_multistart.json.{pid}.abcd1234.tmp"
             for who, pid in (("live", os.getppid()), ("dead", dead))}
    files["other"] = point / "notes.tmp"
    for path in files.values():
        path.write_text("{\n")
    with held_folder(out, "sweep"):
        pass
    assert {who for who, path in files.items() if path.exists()} == {"live", "other"}


def test_temporaries_of_a_live_process_are_kept_and_a_dead_ones_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    folders = {}
    for who, pid in (("live", os.getppid()), ("dead", dead)):
        for name in (f".p.{pid}.x1y2z3.partial", f".p.old-{pid}-00ff00ff"):
            folders[who, name] = tmp_path / name
            folders[who, name].mkdir()
            (folders[who, name] / MARKER).write_text("result\n")
    remove_dead_temporaries(tmp_path)
    assert {key for key, path in folders.items() if path.exists()} == {k for k in folders if k[0] == "live"}
