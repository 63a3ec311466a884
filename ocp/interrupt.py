"""Signals: Ctrl-C and SIGTERM during IPOPT, and processes that die with their parent.

CasADi checks for signals between IPOPT iterations (``PyErr_CheckSignals``); a KeyboardInterrupt
raised there stops IPOPT but is swallowed: the call returns with ``return_status``
"NonIpopt_Exception_Thrown" and objective 0.0, and a multistart or sweep would go on. Around each
solver call :func:`interruptible` installs handlers that remember the signal (and still raise, so
that IPOPT stops at its next iteration) and raise it again once the call has returned.

SIGTERM's default action ends a process without any cleanup (worker processes orphaned,
temporaries left); after :func:`terminate_on_sigterm` it raises :class:`Terminated` instead, a
KeyboardInterrupt, so every ``finally`` runs as for Ctrl-C.
"""
from __future__ import annotations

import contextlib
import signal
import sys
import threading

__all__ = ["interruptible", "Terminated", "terminate_on_sigterm", "die_with_parent"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread after :func:`terminate_on_sigterm` (exit code 143)."""


def _terminate(signum, frame):
    raise Terminated


def terminate_on_sigterm() -> None:
    """Make SIGTERM raise :class:`Terminated` in the main thread (call it from there)."""
    signal.signal(signal.SIGTERM, _terminate)


#: signal -> (the handler :func:`interruptible` takes over, the exception it raises again)
_OURS = {signal.SIGINT: (signal.default_int_handler, KeyboardInterrupt),
         signal.SIGTERM: (_terminate, Terminated)}


@contextlib.contextmanager
def interruptible():
    """Re-raise a Ctrl-C (KeyboardInterrupt) or SIGTERM (:class:`Terminated`, once
    :func:`terminate_on_sigterm` was called) that arrived inside the block when it ends.

    Only those handlers are replaced (a caller's own handler or SIG_IGN is kept), and only in the
    main thread (signal handlers cannot be set elsewhere).
    """
    taken = {}
    if threading.current_thread() is threading.main_thread():
        taken = {signum: handler for signum, (handler, _) in _OURS.items()
                 if signal.getsignal(signum) is handler}
    if not taken:
        yield
        return
    received = []

    def handler(signum, frame):
        received.append(_OURS[signum][1])
        raise _OURS[signum][1]       # CasADi turns this into "stop IPOPT now"

    for signum in taken:
        signal.signal(signum, handler)
    try:
        yield
    finally:
        for signum, previous in taken.items():
            signal.signal(signum, previous)
    if received:
        raise received[0]


def _prctl():
    """libc's prctl on Linux (None elsewhere or when it cannot be loaded)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


_PRCTL = _prctl()      # looked up once: die_with_parent may run between fork and exec
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def die_with_parent() -> None:
    """Have the kernel kill this process (SIGKILL) when the thread that started it ends (Linux's
    ``PR_SET_PDEATHSIG``; a no-op elsewhere). Safe as a ``subprocess.Popen`` ``preexec_fn``: one
    foreign call, looked up before the fork."""
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGKILL))
