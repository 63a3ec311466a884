"""One process pool for parallel solves (a search's screen, hops and polish; a sweep's solves) that
owns its workers' lifetime.

- Workers leave signals to their parent: they ignore SIGINT (Ctrl-C reaches the whole process
  group; the parent decides) and take SIGTERM's default action, so stopping them is immediate.
- Workers die with their parent, even when it is killed outright: ``PR_SET_PDEATHSIG`` on Linux,
  and on every platform a watchdog thread that ends the worker once its parent's pid changes.
- :meth:`Pool.close` waits for idle workers after a normal end, and terminates them at once while
  a task is still running (an interrupt, an error): nothing is left behind and nothing is waited
  for.
- Never more workers than tasks: the processes start with the first map, as many as it can run
  at once; ``jobs`` is bounded by :func:`max_jobs`.
- ``scheduler``: the same maps on a Dask distributed cluster (the extra ``[dask]``); the
  connection is made, or refused with :class:`PoolError`, when the pool is created.
"""
from __future__ import annotations

import multiprocessing as mp
import numbers
import os
import signal
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from typing import Callable, Optional, Sequence

from ..interrupt import die_with_parent

__all__ = ["Pool", "PoolError", "max_jobs", "check_jobs", "START_METHOD"]

#: Workers per core at most (``jobs`` above ``JOBS_PER_CORE`` x cores is refused).
JOBS_PER_CORE = 4
#: Start method of the worker processes; None: fork where the platform has it, else spawn.
#: With spawn the initializer, its arguments and the tasks must pickle.
START_METHOD: Optional[str] = None
#: Seconds between two looks of a worker's watchdog at its parent.
WATCH_SECONDS = 0.5
#: Seconds a terminated worker gets before it is killed.
GRACE_SECONDS = 1.0
#: Seconds to reach a Dask scheduler before the pool is refused.
CONNECT_SECONDS = 5.0


class PoolError(RuntimeError):
    """The pool cannot be had at ``address`` (e.g. no Dask scheduler there); str() is one line."""

    def __init__(self, address: str, reason: str):
        self.address, self.reason = address, reason
        super().__init__(f"{address}: {reason}")


def max_jobs() -> int:
    """The most workers a pool takes: :data:`JOBS_PER_CORE` x the cores."""
    return JOBS_PER_CORE * (os.cpu_count() or 1)


def check_jobs(jobs, what: str = "jobs") -> int:
    """``jobs`` as an int in [1, :func:`max_jobs`], else ValueError naming `what`."""
    top = max_jobs()
    if isinstance(jobs, bool) or not isinstance(jobs, numbers.Integral) or not 1 <= jobs <= top:
        raise ValueError(f"{what}: must be an integer in [1, {top}] ({JOBS_PER_CORE} x the "
                         f"{os.cpu_count() or 1} cores), got {jobs!r}")
    return int(jobs)


def _watch(parent: int) -> None:
    while True:
        time.sleep(WATCH_SECONDS)
        if os.getppid() != parent:       # re-parented: the parent is gone
            os._exit(1)


def _start_worker(parent: int, initializer, initargs) -> None:
    """A worker's first call: signals to the parent, death with the parent, then `initializer`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent()
    if os.getppid() != parent:           # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), name="fluid-ocp-parent-watch", daemon=True).start()
    if initializer is not None:
        initializer(*initargs)


class Pool:
    """`jobs` worker processes, this process (``jobs == 1``), or a Dask cluster (`scheduler`).

    Parameters
    ----------
    jobs : int
        Worker processes at most (1: run every task here); in [1, :func:`max_jobs`].
    initializer, initargs
        ``initializer(*initargs)`` once in each worker (here when ``jobs == 1``).
    scheduler : str, optional
        Address of a Dask distributed scheduler; the tasks run on its workers (the initializer
        is not used there).

    Raises
    ------
    ValueError
        `jobs` out of range.
    PoolError
        No scheduler answers at `scheduler` within :data:`CONNECT_SECONDS`, or Dask is missing.
    """

    def __init__(self, jobs: int = 1, initializer: Optional[Callable] = None, initargs: Sequence = (),
                 scheduler: Optional[str] = None):
        self.jobs = check_jobs(jobs)
        self.initializer, self.initargs = initializer, tuple(initargs)
        self.executor: Optional[ProcessPoolExecutor] = None
        self.client = None
        self.futures: list = []
        if scheduler:
            self.client = _connect(scheduler)
        elif self.jobs == 1 and initializer is not None:
            initializer(*self.initargs)

    def __enter__(self) -> "Pool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def local(self) -> bool:
        """True when the tasks run in this process."""
        return self.client is None and self.jobs == 1

    def map(self, fn, items: Sequence[tuple], on_result: Optional[Callable] = None) -> list:
        """``fn(*item)`` for every item; the results in the order of `items` (``on_result(result)``
        as each one arrives)."""
        items = list(items)
        return self.map_within(fn, items, None, len(items), len(items) if self.client else self.jobs,
                               on_result)

    def map_within(self, fn, items, deadline: Optional[float], minimum: int, jobs: int,
                   on_result: Optional[Callable] = None) -> list:
        """fn(*item) for a prefix of `items`: the first `minimum` always, the rest while time
        is left before `deadline` (time.monotonic(); None: none of the rest), at most `jobs` at
        once; results in the order of `items`. `on_result(result)` is called as each arrives."""
        report = on_result or (lambda result: None)
        items = list(items)

        def open_(k):
            return k < minimum or (deadline is not None and time.monotonic() < deadline)
        if self.local:
            out = []
            for k, item in enumerate(items):
                if not open_(k):
                    break
                out.append(fn(*item))
                report(out[-1])
            return out
        planned = len(items) if deadline is not None else min(minimum, len(items))
        if planned <= 0:
            return []                  # nothing to run: no worker is started for it
        submit, first = self._backend(min(jobs, planned))
        results, pending, k = {}, {}, 0
        while True:
            while len(pending) < jobs and k < len(items) and open_(k):
                future = submit(fn, *items[k])
                self.futures.append(future)
                pending[future] = k
                k += 1
            if not pending:
                break
            for future in first(pending):
                index = pending.pop(future)
                results[index] = future.result()
                report(results[index])
        return [results[i] for i in sorted(results)]

    def _backend(self, wanted: int):
        """(submit, wait for the first done) of the Dask client or of the local processes, which
        start here on the first call: as many as `wanted` (tasks that can run at once), at most
        `jobs`."""
        if self.client is not None:
            from distributed import wait as wait_dask

            def submit_dask(fn, *args):
                return self.client.submit(fn, *args, pure=False)
            return submit_dask, lambda pending: wait_dask(list(pending), return_when="FIRST_COMPLETED").done
        if self.executor is None:
            method = START_METHOD or ("fork" if "fork" in mp.get_all_start_methods() else "spawn")
            self.executor = ProcessPoolExecutor(
                max(1, min(self.jobs, wanted)), mp.get_context(method), initializer=_start_worker,
                initargs=(os.getpid(), self.initializer, self.initargs))
        return self.executor.submit, lambda pending: wait_futures(pending, return_when=FIRST_COMPLETED)[0]

    def close(self) -> None:
        """Stop the workers: at once when a task has not finished (an interrupt or an error),
        after they are idle otherwise."""
        running = [f for f in self.futures if not f.done()]
        self.futures = []
        if self.client is not None:
            for future in running:
                future.cancel()
            self.client.close()
            self.client = None
        if self.executor is not None:
            if running:
                self._terminate()
            else:
                self.executor.shutdown(wait=True)
            self.executor = None

    def _terminate(self) -> None:
        """SIGTERM to every worker, SIGKILL after :data:`GRACE_SECONDS`, then a shutdown that
        waits for nothing."""
        processes = list((getattr(self.executor, "_processes", None) or {}).values())
        for stop, seconds in ((lambda p: p.terminate(), GRACE_SECONDS), (lambda p: p.kill(), 5.0)):
            for process in processes:
                if process.exitcode is None:
                    stop(process)
            end = time.monotonic() + seconds
            # exitcode, not join(): the executor's own thread may reap a worker first
            while any(p.exitcode is None for p in processes) and time.monotonic() < end:
                time.sleep(0.02)
        self.executor.shutdown(wait=False, cancel_futures=True)


def _connect(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise PoolError(address, "a Dask scheduler needs the extra [dask]: "
                        "python -m pip install -e \".[dask]\"") from None
    try:
        return Client(address, timeout=CONNECT_SECONDS)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        reason = " ".join(str(exc).split())[:200]
        raise PoolError(address, f"no Dask scheduler answered within {CONNECT_SECONDS:g} s "
                        f"({type(exc).__name__}: {reason})") from None

