"""The compiled-kernel path: same optimum as pure CasADi, compiled once, then read from disk."""
import warnings

import pytest

from fluid_ocp import ocp
from fluid_ocp.ocp.derivatives import codegen
from fluid_ocp.ocp.derivatives import structured as derivatives
from shared import load_benchmark

benchmark_problem = load_benchmark("build_time").benchmark_problem

pytestmark = pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")

METHODS = ("multiple-shooting", "collocation")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh, empty kernel cache, and no libraries loaded in this process."""
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path / "cache"))
    derivatives.forget()
    yield tmp_path / "cache"
    derivatives.forget()


def _solve(method, compile):
    tr = ocp.make_transcription(benchmark_problem(), method, 20, substeps=2, compile=compile)
    return tr, tr.solve(verify=False)


@pytest.mark.parametrize("method", METHODS)
def test_compiled_kernels_give_the_pure_casadi_optimum(cache, method):
    tr, compiled = _solve(method, True)
    _, pure = _solve(method, False)
    assert tr.compiled and compiled.success and pure.success
    assert abs(compiled.objective - pure.objective) <= 1e-8 * max(1.0, abs(pure.objective))


def test_compiled_kernels_are_reused_from_the_disk_cache(cache):
    before = codegen.STATS["compiled"]
    tr, _ = _solve("multiple-shooting", True)
    assert tr.compiled and codegen.STATS["compiled"] > before
    libraries = sorted(cache.rglob("*.so"))
    stamps = [p.stat().st_mtime_ns for p in libraries]
    derivatives.forget()                      # a new process would start like this
    compiled, hits = codegen.STATS["compiled"], codegen.STATS["disk_hits"]
    tr2, _ = _solve("multiple-shooting", True)
    assert tr2.compiled
    assert codegen.STATS["compiled"] == compiled      # nothing recompiled
    assert codegen.STATS["disk_hits"] == hits + 1
    assert [p.stat().st_mtime_ns for p in sorted(cache.rglob("*.so"))] == stamps


def test_missing_compiler_falls_back_to_pure_casadi(cache, monkeypatch):
    monkeypatch.setenv("OCP_CC", "no-such-compiler-here")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        tr, sol = _solve("multiple-shooting", True)
    assert not tr.compiled and sol.success
    assert any("pure CasADi" in str(w.message) for w in caught)
