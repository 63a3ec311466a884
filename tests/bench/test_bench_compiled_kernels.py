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
UNVERIFIED = ocp.SolverOptions(verify=False)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh, empty kernel cache, and no libraries loaded in this process."""
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path / "cache"))
    derivatives.forget()
    yield tmp_path / "cache"
    derivatives.forget()


def _solve(method, compile):
    tr = ocp.make_transcription(benchmark_problem(), 20,
                                ocp.Discretization(method=method, substeps=2, compile=compile))
    return tr, tr.solve(solver=UNVERIFIED)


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


def _transfer(body=None, radius=None):
    """transfer-circle's OCP, or the same transfer of another body on a circle of another radius."""
    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build

    spec = load_problem("transfer-circle")
    if body is not None:
        spec = spec.with_overrides({**{f"parameters.{k}": v for k, v in body.to_dict().items()},
                                    "curve.radius": radius})
    return build(spec).problem


def test_a_new_body_on_a_known_curve_compiles_nothing(cache):
    """The body's and the curve's numbers are parameters of the kernels: a second body on a
    circle loads the first one's libraries, and they give the second body's own optimum."""
    from fluid_ocp.models.parameters import fig3

    first = ocp.make_transcription(_transfer(), 20, ocp.Discretization(substeps=1, compile=True))
    assert first.compiled
    derivatives.forget()                      # a new process would start like this
    compiled, hits = codegen.STATS["compiled"], codegen.STATS["disk_hits"]
    other = _transfer(fig3().replace(M=1.2, I=0.6, m=0.9, I_r=0.8, lambda1=0.4, lambda2=1.7,
                                     lambda6=0.6, Gamma=0.8, mu=0.18, nu=0.12), 0.35)
    tr = ocp.make_transcription(other, 20, ocp.Discretization(substeps=1, compile=True))
    assert tr.compiled
    assert codegen.STATS["compiled"] == compiled and codegen.STATS["disk_hits"] == hits + 1
    sol = tr.solve(solver=UNVERIFIED)
    pure = ocp.make_transcription(other, 20, ocp.Discretization(substeps=1, compile=False)).solve(
        solver=UNVERIFIED)
    assert sol.success and pure.success
    assert abs(sol.objective - pure.objective) <= 1e-8 * abs(pure.objective)
    assert sol.stats["iterations"] == pure.stats["iterations"]


def test_a_compile_is_logged_once_and_a_cache_hit_not_at_all(cache, caplog):
    import logging

    with caplog.at_level(logging.INFO, logger=codegen.__name__):
        ocp.make_transcription(_transfer(), 10, ocp.Discretization(substeps=1, compile=True))
        derivatives.forget()
        ocp.make_transcription(_transfer(), 10, ocp.Discretization(substeps=1, compile=True))
    lines = [r.getMessage() for r in caplog.records if r.name == codegen.__name__]
    assert lines == ["compiling kernels for kinem_1_circle, multiple-shooting substeps=1 "
                     "check_points=0 (once)"]


def test_an_open_progress_display_writes_the_compile_line(cache):
    """The command line's progress display (cli.progress) shows the engine's compile record on
    its stream; a quiet one does not."""
    import io

    from fluid_ocp.cli.progress import Progress

    shown, quiet = io.StringIO(), io.StringIO()
    with Progress("t", 1, stream=quiet, quiet=True):
        ocp.make_transcription(benchmark_problem(), 10, ocp.Discretization(substeps=3, compile=True))
    derivatives.forget()
    with Progress("t", 1, stream=shown):
        ocp.make_transcription(benchmark_problem(), 10, ocp.Discretization(substeps=5, compile=True))
    assert quiet.getvalue() == ""
    assert shown.getvalue().splitlines() == [
        "compiling kernels for f, multiple-shooting substeps=5 check_points=0 (once)"]
