"""The default search gives the same answer for any --jobs and any load (issue 23): it stops
by a rule on the starts it has screened, in their order, never by a clock."""
import multiprocessing as mp
import os
import time

import pytest

from fluid_ocp import problems
from fluid_ocp.problems.solve import solve

from shared import GOOD_TRANSFER, SMALL_SOLVER


def _busy(stop):
    while not stop.is_set():          # keeps one core busy
        sum(i * i for i in range(10000))


@pytest.fixture
def busy_core():
    stop = mp.Event()
    proc = mp.Process(target=_busy, args=(stop,), daemon=True)
    proc.start()
    yield
    stop.set()
    proc.join(5)


@pytest.mark.slow
def test_jobs_1_and_jobs_2_under_load_give_the_same_answer(tmp_path, busy_core):
    path = tmp_path / "t.toml"
    path.write_text(GOOD_TRANSFER + SMALL_SOLVER + "starts = 8\n", encoding="utf-8")
    spec = problems.load_problem(str(path))
    one = solve(spec, jobs=1, compile=False)
    two = solve(spec, jobs=2, compile=False)
    a, b = one.record["multistart"], two.record["multistart"]
    assert a["starts"] == b["starts"] and a["cut"] is False and b["cut"] is False
    assert a["objectives"] == pytest.approx(b["objectives"], rel=1e-9, nan_ok=True)
    assert one.record["objective"] == pytest.approx(two.record["objective"], rel=1e-9)
    assert a["missed"] == b["missed"]
