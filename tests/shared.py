"""Pieces several test folders share (tests/conftest.py puts this folder on sys.path)."""
import contextlib
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

#: A small valid transfer problem file; tests edit it with str.replace to make bad ones.
GOOD_TRANSFER = """name = "t"
description = "a test problem"
kind = "transfer"
[parameters]
set = "fig3"
[curve]
type = "circle"
radius = 0.3
[bounds]
sdot_max = 3.0
Omega_max = 3.0
[target]
x = 0.1
y = 0.05
"""

#: A coarse grid and a short horizon, for tests that solve GOOD_TRANSFER quickly.
SMALL_SOLVER = """[solver]
intervals = 12
tf_max = 20.0
"""


def load_benchmark(name: str):
    """Import benchmarks/NAME.py (scripts, not an installed package) by path, once."""
    key = f"bench_{name}"
    if key not in sys.modules:
        spec = importlib.util.spec_from_file_location(key, BENCHMARKS / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[key] = module
        spec.loader.exec_module(module)
    return sys.modules[key]


@contextlib.contextmanager
def read_only(folder):
    """``folder`` made read-only for this process, even as root (``chattr +i``: root ignores the
    mode); skips the test where that cannot be done."""
    folder = Path(folder)
    if os.geteuid() == 0:
        chattr = shutil.which("chattr")
        if chattr is None or subprocess.run([chattr, "+i", str(folder)], capture_output=True).returncode:
            pytest.skip("root, and the folder cannot be made immutable (chattr +i)")
        try:
            yield folder
        finally:
            subprocess.run([chattr, "-i", str(folder)], check=True)
        return
    mode = folder.stat().st_mode
    folder.chmod(0o555)
    try:
        yield folder
    finally:
        folder.chmod(mode)
