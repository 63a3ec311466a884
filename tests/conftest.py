"""Shared fixtures. pytest imports this file first and, in its default import mode, puts this
folder on sys.path, so test modules import ``shared`` and ``ocp_cases`` from here."""
import signal

import pytest

from shared import GOOD_TRANSFER, SMALL_SOLVER

# A shell without job control starts a background job (`pytest ... &` in a script, some CI
# runners) with SIGINT ignored, and an ignored signal stays ignored across exec: every CLI the
# signal tests start would then ignore Ctrl-C, as POSIX says a program started so must. The
# suite tests a command run from a terminal, so its children start with the usual handler.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def good_problem_file(tmp_path):
    """GOOD_TRANSFER with SMALL_SOLVER written to tmp_path/p.toml."""
    path = tmp_path / "p.toml"
    path.write_text(GOOD_TRANSFER + SMALL_SOLVER)
    return path
