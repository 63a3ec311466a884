"""The compiled-kernel cache under faults: every fault of the cache folder, the flags or a cached
library is a CompileError naming it (the callers then warn and use pure CasADi), a truncated
library is compiled again instead of crashing the process, and the engine imports and compiles
where fcntl does not exist."""
import os
import subprocess
import sys
import uuid

import casadi as ca
import pytest

from fluid_ocp.ocp.derivatives import codegen
from shared import read_only

pytestmark = pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")


def square():
    x = ca.SX.sym("x")
    return [ca.Function("cache_test_square", [x], [x ** 2])]


def compile_square():
    codegen.forget_loaded()
    return codegen.compile_functions(f"cache-test {uuid.uuid4()}", square, ["cache_test_square"])


def test_a_cache_folder_that_is_a_file_is_a_compile_error_naming_the_variable(tmp_path, monkeypatch):
    (tmp_path / "file").write_text("x")
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path / "file"))
    with pytest.raises(codegen.CompileError, match=rf"{tmp_path / 'file'}.*Not a directory.*OCP_CACHE_DIR"):
        compile_square()


def test_a_read_only_cache_folder_is_a_compile_error(tmp_path, monkeypatch):
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path / "ro"))
    (tmp_path / "ro").mkdir()
    with read_only(tmp_path / "ro"), pytest.raises(codegen.CompileError, match="OCP_CACHE_DIR"):
        compile_square()


def test_a_home_that_cannot_be_written_is_a_compile_error(tmp_path, monkeypatch):
    monkeypatch.delenv("OCP_CACHE_DIR", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    (tmp_path / "home").mkdir()
    with read_only(tmp_path / "home"), pytest.raises(codegen.CompileError, match=str(tmp_path / "home")):
        compile_square()


def test_flags_with_an_unbalanced_quote_are_a_compile_error_naming_them(monkeypatch):
    monkeypatch.setenv("OCP_CFLAGS", '-O1 "-march')
    with pytest.raises(codegen.CompileError, match="OCP_CFLAGS.*No closing quotation"):
        compile_square()


def test_a_literal_tilde_is_the_home_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("OCP_CACHE_DIR", "~/kernels")
    monkeypatch.chdir(tmp_path)
    assert float(compile_square()["cache_test_square"](3.0)) == 9.0
    assert codegen.cache_dir() == tmp_path / "home" / "kernels"
    assert (tmp_path / "home" / "kernels").is_dir() and not (tmp_path / "~").exists()


SQUARE = """
import casadi as ca
from fluid_ocp.ocp.derivatives import codegen
def square():
    x = ca.SX.sym("x")
    return [ca.Function("cache_test_square", [x], [x ** 2])]
lib = codegen.compile_functions("cache-test truncated", square, ["cache_test_square"])
print(float(lib["cache_test_square"](3.0)), codegen.STATS["compiled"])
"""


def test_a_truncated_cached_library_is_compiled_again_not_loaded(tmp_path):
    """Loading it killed the process with SIGBUS (exit 135), and every later compiled run."""
    def run():
        return subprocess.run([sys.executable, "-c", SQUARE], capture_output=True, text=True, timeout=300,
                              env={**os.environ, "OCP_CACHE_DIR": str(tmp_path / "cache")})
    first = run()
    assert first.returncode == 0 and first.stdout.split() == ["9.0", "1"], first.stderr[-1000:]
    path = next((tmp_path / "cache").glob("*/cache_test_square*"))
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])     # an interrupted copy
    again = run()
    assert again.returncode == 0, (again.returncode, again.stderr[-1000:])
    assert again.stdout.split() == ["9.0", "1"]                         # compiled once more
    assert run().stdout.split() == ["9.0", "0"]                         # and then loaded


NO_FCNTL = """
import sys
sys.modules["fcntl"] = None              # as on a platform without it
import fluid_ocp.ocp
from fluid_ocp.ocp.derivatives import codegen
import casadi as ca
x = ca.SX.sym("x")
lib = codegen.compile_functions("cache-test no fcntl", lambda: [ca.Function("cache_test_cube", [x], [x ** 3])],
                                ["cache_test_cube"])
print(float(lib["cache_test_cube"](2.0)))
"""


def test_the_engine_imports_and_compiles_without_fcntl(tmp_path):
    run = subprocess.run([sys.executable, "-c", NO_FCNTL], capture_output=True, text=True,
                         env={**os.environ, "OCP_CACHE_DIR": str(tmp_path / "cache")}, timeout=300)
    assert run.returncode == 0, run.stderr[-1000:]
    assert run.stdout.split() == ["8.0"]
