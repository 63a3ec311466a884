"""Compile small CasADi functions to C once and load them from an on-disk cache.

Only per-interval kernels go through here (a few thousand to a few tens of thousands
of SX instructions, independent of the number of intervals); the NLP around them stays
a CasADi MX graph. Every function becomes its own shared library
``<cache>/<key>/<name>.so``; ``key`` hashes what determines the generated code (the
caller's fingerprint of the model and options, the CasADi version, the compiler and its
flags), so a library is built once per model and options and reused by every later
build, in this process or another one.

Settings (environment):

``OCP_CACHE_DIR``
    Cache folder (default ``~/.cache/fluid-ocp``).
``OCP_CC``, ``OCP_CFLAGS``
    C compiler (default ``cc``/``gcc``) and optimisation flags (default ``-O1``: as fast as
    ``-O2`` here for straight-line kernels and compiles faster).

:data:`STATS` counts compilations and cache hits (for tests and reports).
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import os
import shlex
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Dict, Optional, Sequence

import casadi as ca

from ..interrupt import die_with_parent

__all__ = ["cache_dir", "compiler", "compile_functions", "forget_loaded", "STATS", "CompileError"]

#: Counters since import: libraries compiled, libraries found on disk, seconds compiling.
STATS = {"compiled": 0, "disk_hits": 0, "memory_hits": 0, "compile_seconds": 0.0}

_LOADED: Dict[str, Dict[str, ca.Function]] = {}


class CompileError(RuntimeError):
    """The C compiler is missing or failed."""


def cache_dir() -> Path:
    """The cache folder (``$OCP_CACHE_DIR`` or ``~/.cache/fluid-ocp``)."""
    return Path(os.environ.get("OCP_CACHE_DIR") or Path.home() / ".cache" / "fluid-ocp")


def compiler() -> Optional[str]:
    """Path of the C compiler, or None if there is none."""
    cc = os.environ.get("OCP_CC")
    if cc:
        return shutil.which(cc)
    return shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def _flags() -> list:
    return shlex.split(os.environ.get("OCP_CFLAGS", "-O1"))


def library_key(fingerprint: str) -> str:
    """Cache key of a set of functions described by the caller's `fingerprint`."""
    parts = [fingerprint, ca.__version__, str(compiler()), " ".join(_flags()), os.uname().machine]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:24]


def compile_functions(fingerprint: str, build, names: Sequence[str],
                      options: Optional[Dict[str, dict]] = None,
                      companions: Optional[Dict[str, Sequence[str]]] = None) -> Dict[str, ca.Function]:
    """Load compiled versions of functions, compiling them on a cache miss.

    Parameters
    ----------
    fingerprint : str
        Everything the generated code depends on (e.g. serialized kernel plus options).
    build : callable
        ``build() -> list of casadi.Function`` (SX), called only on a cache miss.
    names : sequence of str
        Names of the functions `build` returns (the libraries looked up on a hit).
    options : dict, optional
        name -> options of ``casadi.external`` for that function.
    companions : dict, optional
        name -> names of further functions `build` returns that go into the SAME library
        (e.g. ``jac_<name>``, ``adj1_<name>``: CasADi's external then uses them as the
        function's derivatives instead of differentiating it).

    Returns
    -------
    dict
        name -> ``casadi.external`` Function.

    Raises
    ------
    CompileError
        No compiler, or compilation failed (the caller falls back to pure CasADi).
    """
    key = library_key(fingerprint)
    if key in _LOADED:
        STATS["memory_hits"] += 1
        return _LOADED[key]
    folder = cache_dir() / key
    libs = {name: folder / f"{name}.so" for name in names}
    if not all(path.is_file() for path in libs.values()):
        if compiler() is None:
            raise CompileError("no C compiler found (set OCP_CC)")
        folder.mkdir(parents=True, exist_ok=True)
        with open(folder / ".lock", "w") as lock:   # one process compiles, the others wait
            fcntl.flock(lock, fcntl.LOCK_EX)
            missing = [name for name, path in libs.items() if not path.is_file()]
            if missing:
                functions = {f.name(): f for f in build()}
                _compile(folder, [functions[name] for name in missing],
                         {name: [functions[c] for c in (companions or {}).get(name, ())]
                          for name in missing})
            else:
                STATS["disk_hits"] += 1
    else:
        STATS["disk_hits"] += 1
    options = options or {}
    loaded = {name: ca.external(name, str(path), options.get(name, {})) for name, path in libs.items()}
    _LOADED[key] = loaded
    return loaded


def _compile(folder: Path, functions: Sequence[ca.Function],
             companions: Optional[Dict[str, Sequence[ca.Function]]] = None) -> None:
    """Generate one C file per function (plus its companions) and compile them in parallel."""
    cc, flags = compiler(), _flags()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        jobs = []
        # largest first: the Hessian kernel dominates, the rest compile alongside it
        for f in sorted(functions, key=lambda f: -f.n_instructions()):
            source = Path(tmp) / f"{f.name()}.c"
            gen = ca.CodeGenerator(source.name, {"avoid_stack": True})
            gen.add(f)
            for other in (companions or {}).get(f.name(), ()):
                gen.add(other)
            gen.generate(tmp + os.sep)
            target = Path(tmp) / f"{f.name()}.so"
            jobs.append((f.name(), target, [cc, *flags, "-shared", "-fPIC", str(source), "-o",
                                            str(target), "-lm"]))
        width = max(1, os.cpu_count() or 1)
        running = []
        try:
            for job in jobs:
                while len(running) >= width:
                    _wait(running[0])
                    running.pop(0)
                try:
                    running.append((job, subprocess.Popen(job[2], stdout=subprocess.PIPE,
                                                          stderr=subprocess.PIPE, text=True, **_ALONE)))
                except OSError as exc:
                    raise CompileError(f"running the compiler {cc} failed: {exc}") from None
            while running:
                _wait(running[0])
                running.pop(0)
        finally:                       # an interrupt or a failed job: stop the others now
            for _, proc in running:
                _kill(proc)
        for name, target, _ in jobs:
            os.replace(target, folder / f"{name}.so")   # atomic: readers see whole files
    STATS["compiled"] += len(functions)
    STATS["compile_seconds"] += time.perf_counter() - start


#: Each compiler in its own process group, so that its cc1, as and ld stop with it, and dying
#: with this process even when that is killed outright (POSIX; nothing of the kind elsewhere).
_ALONE = {"process_group": 0, "preexec_fn": die_with_parent} if os.name == "posix" else {}


def _kill(proc: subprocess.Popen) -> None:
    """Stop a compiler and everything it started."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if os.name == "posix":
            os.killpg(proc.pid, signal.SIGKILL)
        else:
            proc.kill()
    proc.wait()


def _wait(item) -> None:
    (name, _, cmd), proc = item
    _, err = proc.communicate()
    if proc.returncode != 0:
        raise CompileError(f"compiling {name} failed ({' '.join(cmd[:2])}): {err.strip()[:500]}")


def forget_loaded() -> None:
    """Drop the in-process table of loaded libraries (the next build reads the disk cache)."""
    _LOADED.clear()
