"""Cost of the compiled interval kernels: SX operations and instructions per call.

Run: python benchmarks/kernel_cost.py [PROBLEM ...] [--substeps 1 4] [--callgrind] [--time]
     [--method collocation --degree 3]

For each problem (a name or a problem file; default transfer-circle and the two bodies of
benchmarks/problems/) and each number of RK4 steps per interval, the local functions of a
multiple-shooting transcription (:mod:`ocp.derivatives.structured`: the interval kernel, its
Jacobian, its Lagrangian Hessian, and ``interval_lag``, fatrop's gradient and Hessian) are
compiled as the engine compiles them (into ``$OCP_CACHE_DIR``) and measured (``--method
collocation``: the collocation kernels of ``--degree``, one row set per degree instead of per
number of RK4 steps):

* ``SX ops``: CasADi's operation count of the function as it is generated (after the CSE the
  engine applies before compiling), ``Function.n_instructions()``;
* ``--callgrind``: machine instructions per call of the compiled C function (``valgrind
  --tool=callgrind``, collected inside that function only, libm's sin/cos included), over
  ``--calls`` calls of a small C driver that loads the library itself: no Python, no CasADi
  in the count, so the figure does not move with the machine's load;
* ``--time``: wall nanoseconds per call of the same driver (best of 5 batches; a quiet
  machine only).

The inputs are the problem's default start at the middle interval (p the problem's own), so
the figures are those of real evaluations (sin/cos cost a little more for large arguments).
The rows ``ipopt`` and ``fatrop`` sum what one iteration evaluates per interval: the kernel,
its Jacobian and ``interval_hess`` for IPOPT, ``interval_lag`` in place of the Hessian for fatrop.
"""
from __future__ import annotations

import argparse
import os
import re
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from fluid_ocp import ocp
from fluid_ocp.ocp.derivatives import codegen
from fluid_ocp.ocp.derivatives.structured import LocalDerivatives
from fluid_ocp.problems import load_problem
from fluid_ocp.problems.build import build

HERE = Path(__file__).resolve().parent
DEFAULT = ["transfer-circle", str(HERE / "problems" / "transfer-slender.toml"),
           str(HERE / "problems" / "transfer-round.toml")]
FUNCTIONS = ("interval", "interval_jac", "interval_hess", "interval_lag")

DRIVER = r"""
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
typedef long long int casadi_int;
typedef int (*eval_t)(const double**, double**, casadi_int*, double*, int);
typedef int (*work_t)(casadi_int*, casadi_int*, casadi_int*, casadi_int*);
/* driver LIB NAME INPUTS CALLS TIMED: INPUTS holds n_in, nnz of each input and output, values */
int main(int argc, char** argv) {
  void* lib = dlopen(argv[1], RTLD_NOW);
  if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
  char name[512];
  eval_t f = (eval_t) dlsym(lib, argv[2]);
  snprintf(name, sizeof name, "%s_work", argv[2]);
  work_t work = (work_t) dlsym(lib, name);
  if (!f || !work) { fprintf(stderr, "no %s in %s\n", argv[2], argv[1]); return 2; }
  FILE* in = fopen(argv[3], "rb");
  long long n_in, n_out, calls = atoll(argv[4]);
  fread(&n_in, 8, 1, in); fread(&n_out, 8, 1, in);
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  const double** arg = calloc(sz_arg + 1, sizeof(double*));
  double** res = calloc(sz_res + 1, sizeof(double*));
  casadi_int* iw = calloc(sz_iw + 1, sizeof(casadi_int));
  double* w = calloc(sz_w + 1, sizeof(double));
  long long nnz;
  for (long long i = 0; i < n_in; ++i) {
    fread(&nnz, 8, 1, in);
    double* v = calloc(nnz + 1, sizeof(double));
    fread(v, 8, nnz, in);
    arg[i] = v;
  }
  for (long long i = 0; i < n_out; ++i) {
    fread(&nnz, 8, 1, in);
    res[i] = calloc(nnz + 1, sizeof(double));
  }
  fclose(in);
  double best = 1e300;
  for (int batch = 0; batch < (atoi(argv[5]) ? 5 : 1); ++batch) {
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long long k = 0; k < calls; ++k) f(arg, res, iw, w, 0);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / calls;
    if (ns < best) best = ns;
  }
  printf("%.1f %.17g\n", best, res[0][0]);
  return 0;
}
"""


def sx_functions(loc: LocalDerivatives, tr) -> dict:
    """The functions as the engine generates them (CSE per output; one CSE over interval_lag's
    two), rebuilt in SX from an uncompiled twin of `loc`."""
    twin = LocalDerivatives(tr.kernel, tr.problem, tr.problem.free_time, False, "twin",
                            tr.final_control_matrix())
    out = {}
    for key, f in {**twin.functions, **twin.lagrangian()}.items():
        if key not in FUNCTIONS:
            continue
        args = f.sx_in()
        res = f.call(args)
        res = ca.cse(res) if key == "interval_lag" else [ca.cse(r) for r in res]
        out[key] = ca.Function(key, args, res)
    return out


def libraries(loc: LocalDerivatives) -> dict:
    """key -> (library path, symbol) of the compiled functions in the disk cache."""
    folder = codegen.cache_dir() / codegen.library_key(loc._fingerprint)
    lag = codegen.cache_dir() / codegen.library_key(loc._fingerprint + "\nlagrangian")
    return {key: ((lag if key == "interval_lag" else folder) / f"{loc._tag}_{key}.so", f"{loc._tag}_{key}")
            for key in FUNCTIONS}


def sample_inputs(tr, guess, f: ca.Function) -> list:
    """Realistic inputs of an interval function: the start at the middle interval."""
    w0, _, _ = tr.initial_point(guess)
    v = tr.w_layout.unpack_num(w0)
    k = tr.intervals // 2
    tf = float(v["tf"][0, 0]) if tr.problem.free_time else tr.problem.tf
    rng = np.random.default_rng(0)
    values = {"x": v["X"][:, k], "x_next": v["X"][:, k + 1], "u": v["U"][:, k],
              "h": [tf * tr.mesh.array[k]], "p": tr.problem.p, "z": v["Z"][:, k], "sigma": [1.0]}
    out = []
    for i in range(f.n_in()):
        name = f.name_in(i)
        out.append(np.asarray(values[name], float) if name in values
                   else rng.uniform(-1, 1, f.nnz_in(i)))        # multipliers
    return out


def write_inputs(path: Path, f: ca.Function, inputs) -> None:
    with open(path, "wb") as fh:
        fh.write(struct.pack("<qq", f.n_in(), f.n_out()))
        for value in inputs:
            value = np.asarray(value, float).ravel()
            fh.write(struct.pack("<q", value.size))
            fh.write(value.astype("<f8").tobytes())
        for j in range(f.n_out()):
            fh.write(struct.pack("<q", f.nnz_out(j)))


def callgrind_ir(driver, lib, symbol, inputs, calls, tmp) -> float:
    out = Path(tmp) / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--toggle-collect={symbol}",
                    f"--callgrind-out-file={out}", str(driver), str(lib), symbol, str(inputs),
                    str(calls), "0"], check=True, capture_output=True, text=True)
    total = re.search(r"^(?:summary|totals):\s+(\d+)", out.read_text(), re.M)
    return int(total.group(1)) / calls


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problems", nargs="*", default=DEFAULT)
    ap.add_argument("--substeps", type=int, nargs="+", default=[1, 4])
    ap.add_argument("--callgrind", action="store_true", help="instructions per call (valgrind)")
    ap.add_argument("--time", action="store_true", help="wall ns per call (quiet machine)")
    ap.add_argument("--calls", type=int, default=200, help="calls per callgrind run")
    ap.add_argument("--method", default="multiple-shooting", choices=("multiple-shooting", "collocation"))
    ap.add_argument("--degree", type=int, nargs="+", default=[3], help="collocation degrees")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        driver = Path(tmp) / "driver"
        if args.callgrind or args.time:
            (Path(tmp) / "driver.c").write_text(DRIVER)
            subprocess.run([codegen.compiler() or "cc", "-O1", str(Path(tmp) / "driver.c"), "-o",
                            str(driver), "-ldl"], check=True)
        print(f"{'problem':<18}{'RK4' if args.method == 'multiple-shooting' else 'deg':>4} {'function':<14}{'SX ops':>8}"
              + (f"{'Ir/call':>10}" if args.callgrind else "") + (f"{'ns/call':>10}" if args.time else ""))
        for name in args.problems:
            built = build(load_problem(name))
            label = Path(name).stem
            shooting = args.method == "multiple-shooting"
            for m in (args.substeps if shooting else args.degree):
                tr = ocp.make_transcription(built.problem, built.spec.solver["intervals"], ocp.Discretization(
                    method=args.method, **({"substeps": m} if shooting else {"degree": m}), compile=True))
                loc = tr.local
                loc.lagrangian()                     # compiled on first use
                sx, libs = sx_functions(loc, tr), libraries(loc)
                totals = {"ipopt": [0, 0.0, 0.0], "fatrop": [0, 0.0, 0.0]}
                for key in FUNCTIONS:
                    f = sx[key]
                    row = [f.n_instructions(), np.nan, np.nan]
                    spec = Path(tmp) / f"{key}.bin"
                    write_inputs(spec, f, sample_inputs(tr, built.guess, f))
                    lib, symbol = libs[key]
                    if args.callgrind:
                        row[1] = callgrind_ir(driver, lib, symbol, spec, args.calls, tmp)
                    if args.time:
                        run = subprocess.run([str(driver), str(lib), symbol, str(spec), "200000", "1"],
                                             check=True, capture_output=True, text=True)
                        row[2] = float(run.stdout.split()[0])
                    for side, keys in (("ipopt", ("interval", "interval_jac", "interval_hess")),
                                       ("fatrop", ("interval", "interval_jac", "interval_lag"))):
                        if key in keys:
                            totals[side] = [a + b for a, b in zip(totals[side], row)]
                    print(_row(label, m, key, row, args), flush=True)
                for side, row in totals.items():
                    print(_row(label, m, side, row, args), flush=True)
    return 0


def _row(label, m, key, row, args) -> str:
    text = f"{label:<18}{m:>4} {key:<14}{row[0]:>8d}"
    if args.callgrind:
        text += f"{row[1]:>10.0f}"
    if args.time:
        text += f"{row[2]:>10.1f}"
    return text


if __name__ == "__main__":
    os.environ.setdefault("OCP_COMPILE", "1")
    sys.exit(main())
