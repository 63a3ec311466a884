"""Compile small CasADi functions to C once and load them from an on-disk cache.

Only per-interval kernels go through here (a few thousand to a few tens of thousands
of SX instructions, independent of the number of intervals); the NLP around them stays
a CasADi MX graph. Every function becomes its own shared library
``<cache>/<key>/<name>.so`` (``.dylib`` on macOS, ``.dll`` on Windows); ``key`` hashes what
determines the generated code (the caller's fingerprint of the model and options, the CasADi
version, the compiler and its flags), so a library is built once per model and options and
reused by every later build, in this process or another one.

A library is loaded only if it matches, in size and SHA-256, the folder's ``manifest.json``
written after it was compiled: a truncated or altered one (an interrupted copy, a full disk)
would crash the process when loaded (SIGBUS); it is compiled again instead. One process
compiles a folder at a time (a file lock, :mod:`filelock`); the others wait and load.

Settings (environment):

``OCP_CACHE_DIR``
    Cache folder (default ``~/.cache/fluid-ocp``; ``~`` is expanded).
``OCP_CC``, ``OCP_CFLAGS``
    C compiler (default ``cc``/``gcc``) and optimisation flags (default ``-O1``: as fast as
    ``-O2`` here for straight-line kernels and compiles faster).

Whatever goes wrong with the compiler, the flags or the cache folder (missing, a file, read-only)
is a :class:`CompileError` naming it; the callers then warn once and use pure CasADi.

:data:`STATS` counts compilations and cache hits (for tests and reports). A compile is
reported, before it starts, as one INFO record of the logger ``fluid_ocp.ocp.derivatives.codegen``
("compiling <label> (once)"); the command line shows it on stderr.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import platform
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, Optional, Sequence

import casadi as ca
from filelock import FileLock

from ..interrupt import die_with_parent

__all__ = ["cache_dir", "compiler", "compile_functions", "forget_loaded", "STATS", "CompileError"]

#: Counters since import: libraries compiled, libraries found on disk, seconds compiling.
STATS = {"compiled": 0, "disk_hits": 0, "memory_hits": 0, "compile_seconds": 0.0}

_LOADED: Dict[str, Dict[str, ca.Function]] = {}
_log = logging.getLogger(__name__)


class CompileError(RuntimeError):
    """The C compiler is missing or failed, its flags cannot be read, or the cache folder cannot
    be used; str() is one line naming which."""


#: File name suffix of a shared library on this platform.
SUFFIX = {"win32": ".dll", "darwin": ".dylib"}.get(sys.platform, ".so")
MANIFEST = "manifest.json"


def cache_dir() -> Path:
    """The cache folder (``$OCP_CACHE_DIR`` or ``~/.cache/fluid-ocp``, ``~`` expanded)."""
    return Path(os.path.expanduser(os.environ.get("OCP_CACHE_DIR") or "~/.cache/fluid-ocp"))


def compiler() -> Optional[str]:
    """Path of the C compiler, or None if there is none."""
    cc = os.environ.get("OCP_CC")
    if cc:
        return shutil.which(cc)
    return shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def _flags() -> list:
    value = os.environ.get("OCP_CFLAGS", "-O1")
    try:
        return shlex.split(value)
    except ValueError as exc:          # e.g. an unbalanced quote
        raise CompileError(f"OCP_CFLAGS={value!r} cannot be read: {exc}") from None


def library_key(fingerprint: str) -> str:
    """Cache key of a set of functions described by the caller's `fingerprint`."""
    parts = [fingerprint, ca.__version__, str(compiler()), " ".join(_flags()), platform.machine()]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:24]


def compile_functions(fingerprint: str, build, names: Sequence[str],
                      options: Optional[Dict[str, dict]] = None,
                      companions: Optional[Dict[str, Sequence[str]]] = None,
                      label: str = "kernels") -> Dict[str, ca.Function]:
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
    label : str
        What is compiled, for the log record of a compile ("compiling <label> (once)").

    Returns
    -------
    dict
        name -> ``casadi.external`` Function.

    Raises
    ------
    CompileError
        No compiler, compilation failed, unreadable flags or an unusable cache folder (the
        caller falls back to pure CasADi).
    """
    key = library_key(fingerprint)
    if key in _LOADED:
        STATS["memory_hits"] += 1
        return _LOADED[key]
    folder = cache_dir() / key
    libs = {name: folder / f"{name}{SUFFIX}" for name in names}
    if all(_intact(folder, path) for path in libs.values()):
        STATS["disk_hits"] += 1
    else:
        if compiler() is None:
            raise CompileError("no C compiler found (set OCP_CC)")
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with FileLock(folder / ".lock"):      # one process compiles, the others wait
                missing = [name for name, path in libs.items() if not _intact(folder, path)]
                if missing:
                    _log.info("compiling %s (once)", label)
                    functions = {f.name(): f for f in build()}
                    _compile(folder, [functions[name] for name in missing],
                             {name: [functions[c] for c in (companions or {}).get(name, ())]
                              for name in missing})
                else:
                    STATS["disk_hits"] += 1
        except OSError as exc:
            # the cache's root, not this library's folder: one message (and warning) per fault
            raise CompileError(f"the kernel cache {cache_dir()} cannot be used ({exc.strerror or exc}; "
                               "set OCP_CACHE_DIR to a writable folder)") from None
    options = options or {}
    try:
        loaded = {name: ca.external(name, str(path), options.get(name, {})) for name, path in libs.items()}
    except RuntimeError as exc:
        raise CompileError(f"loading a compiled kernel from {folder} failed: "
                           f"{' '.join(str(exc).split())[:300]}") from None
    _LOADED[key] = loaded
    return loaded


def _digest(path: Path) -> dict:
    return {"size": path.stat().st_size, "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}


def _intact(folder: Path, path: Path) -> bool:
    """Whether the library at `path` is the one the folder's manifest recorded (size, SHA-256)."""
    try:
        entry = json.loads((folder / MANIFEST).read_text(encoding="utf-8")).get(path.name)
        return isinstance(entry, dict) and path.is_file() and _digest(path) == entry
    except (OSError, ValueError, AttributeError):
        return False


def _record(folder: Path, paths: Sequence[Path]) -> None:
    """Add `paths` to the folder's manifest (written atomically, after the libraries)."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        manifest = manifest if isinstance(manifest, dict) else {}
    except (OSError, ValueError):
        manifest = {}
    manifest.update({path.name: _digest(path) for path in paths})
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{MANIFEST}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(manifest, fh, indent=1)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, folder / MANIFEST)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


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
            target = Path(tmp) / f"{f.name()}{SUFFIX}"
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
            os.replace(target, folder / f"{name}{SUFFIX}")   # atomic: readers see whole files
        _record(folder, [folder / f"{name}{SUFFIX}" for name, _, _ in jobs])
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
