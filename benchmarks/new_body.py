"""A new body on a kind of curve the kernel cache already knows: does its first solve compile?

Run: python benchmarks/new_body.py [--warm transfer-circle]
     [--problem benchmarks/problems/transfer-round.toml] [--a 1.0 --b 0.7] [--cache DIR] [--fatrop]

1. ``ocp solve WARM`` with an empty kernel cache (a fresh folder unless ``--cache``): it
   compiles the kernels of its model structure (the reduced model on its kind of curve,
   multiple shooting with the problem file's RK4 steps and the screen's one step);
2. ``ocp solve PROBLEM`` with a body nobody has solved before, twice: the problem file with
   its parameters and shell replaced by an elliptic body of semi-axes ``--a``, ``--b``
   (:func:`body`: the added masses of the ellipse, a shell of half the displaced fluid's mass,
   the internal mass and the rotor of ``benchmarks/problems/``), on the problem's own curve.

Each is the default ``ocp solve`` (the search, the plots) in a fresh process with
``$OCP_CACHE_DIR`` set to that folder. Printed per run: wall seconds, the build seconds of the
returned solution (``timings.t_build`` of solution.json: its transcription and NLP solver,
compiles included), the libraries it compiled (new ``.so`` files in the cache) and the
"compiling kernels" lines it wrote on stderr; then the first run's wall over the second's
(target: at most 1.25 when the structure is cached). ``--fatrop``: every run is instead the
single fatrop solve ``ocp solve P --intervals 100 --starts 1 --set solver.substeps=1 --set
solver.nlp=fatrop --compile`` (target: the new body's build below 2 s). Wall time: run it on a
quiet machine.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fluid_ocp.models.parameters import Parameters, ellipse

HERE = Path(__file__).resolve().parent


def body(a: float, b: float) -> Parameters:
    """The elliptic body of benchmarks/problems/ (``models.parameters.ellipse(a, b)`` with an
    internal mass 0.3 rho pi a b and a rotor of radius b/2), semi-axes a, b."""
    base = ellipse(a, b)
    m = 0.3 * base.rho * math.pi * a * b
    values = {k: v for k, v in base.to_dict().items() if k not in ("xi_b", "eta_b", "xi_r", "eta_r")}
    values.update(m=m, I_r=0.5 * base.m_r * (b / 2) ** 2)
    return Parameters.centred(xi_r=base.xi_r, eta_r=base.eta_r, **values)


def with_body(spec, a: float, b: float):
    """`spec` (a ProblemSpec) with its parameters and shell those of :func:`body` (a, b)."""
    return spec.with_overrides({**{f"parameters.{k}": v for k, v in body(a, b).to_dict().items()},
                                "shell.a": a, "shell.b": b})


def libraries(cache: Path) -> set:
    return set(cache.rglob("*.so")) if cache.exists() else set()


#: ``--fatrop``: one fatrop solve at N = 100 with one RK4 step (the runs of issue 25, item 2)
FATROP = ["--intervals", "100", "--starts", "1", "--set", "solver.substeps=1", "--set",
          "solver.nlp=fatrop", "--compile"]


def run(args, cache: Path, out: Path) -> tuple[float, float, int, int, str]:
    """(wall seconds, build seconds, libraries compiled, compile lines on stderr, the summary line)."""
    before = libraries(cache)
    env = {**os.environ, "OCP_CACHE_DIR": str(cache)}
    env.pop("OCP_COMPILE", None)                 # the default: a transfer's search compiles
    start = time.perf_counter()
    proc = subprocess.run(["ocp", "solve", *args, "--out", str(out)], env=env,
                          capture_output=True, text=True)
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 1):
        sys.exit(f"ocp solve {' '.join(args)} failed:\n{proc.stderr[-2000:]}")
    lines = sum("compiling kernels" in line for line in proc.stderr.splitlines())
    summary = proc.stdout.splitlines()[0] if proc.stdout else ""
    build = json.loads((out / "solution.json").read_text())["timings"]["t_build"]
    return wall, build, len(libraries(cache) - before), lines, summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm", default="transfer-circle", help="the problem that fills the cache")
    ap.add_argument("--problem", default=str(HERE / "problems" / "transfer-round.toml"))
    ap.add_argument("--a", type=float, default=1.0)
    ap.add_argument("--b", type=float, default=0.7)
    ap.add_argument("--cache", type=Path, help="kernel cache (default: a fresh empty folder)")
    ap.add_argument("--fatrop", action="store_true", help="one fatrop solve per run (N = 100)")
    args = ap.parse_args(argv)
    prm = body(args.a, args.b)
    extra = FATROP if args.fatrop else []
    new = [args.problem, *(f"--set=parameters.{k}={v!r}" for k, v in prm.to_dict().items()),
           f"--set=shell.a={args.a!r}", f"--set=shell.b={args.b!r}", *extra]
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache or Path(tmp) / "cache"
        rows = [("warm: " + args.warm, run([args.warm, *extra], cache, Path(tmp) / "warm"))]
        for label in ("first", "second"):
            rows.append((f"{label}: new body a={args.a:g} b={args.b:g}",
                         run(new, cache, Path(tmp) / label)))
    for label, (wall, build, compiled, lines, summary) in rows:
        print(f"{label:<34} wall {wall:6.1f} s  build {build:6.2f} s  libraries compiled {compiled:2d}  "
              f"compile lines {lines}  | {summary}")
    first, second = rows[1][1][0], rows[2][1][0]
    print(f"first / second = {first / second:.2f} (target <= 1.25); the new body compiled "
          f"{rows[1][1][2]} libraries, its first build took {rows[1][1][1]:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
