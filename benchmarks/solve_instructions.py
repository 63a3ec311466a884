"""Machine instructions per iteration of one solve, split into evaluations and the solver.

Run: python benchmarks/solve_instructions.py [--problem FILE|NAME] [--body A B]
     [--intervals 100] [--substeps 1] [--nlp fatrop ipopt] [--method collocation]

One solve per NLP solver (multiple shooting, or ``--method collocation`` with the problem's
degree; compiled kernels, the problem's default start;
``--body A B``: the problem's parameters and shell replaced by the elliptic body of
``benchmarks/new_body.py`` with semi-axes A, B) runs under ``valgrind --tool=callgrind``,
collected inside CasADi's ``Nlpsol::eval`` only (the solve, not the build), after one run
without valgrind that fills the kernel cache. Printed per iteration (machine instructions,
``Ir``, which do not move with the machine's load; times come from ``benchmarks/fatrop_split.py``):

* ``evaluations``: everything under CasADi's ``OracleFunction::calc_function`` (the NLP's
  functions: f, g, their derivatives), of which ``kernels`` (the compiled interval and end
  functions and the sin/cos they call), ``Python`` (the interpreter, NumPy and CasADi's SWIG
  layer: fatrop's derivative callbacks, :mod:`ocp.derivatives.stage`) and ``CasADi`` (the rest:
  the MX graph around the kernels, copies, the assembly products);
* ``solver``: the rest of the solve (fatrop's Riccati recursion and line search and the
  plugin's copies, or IPOPT with MUMPS).

About 2 minutes per solver (Python and CasADi run some 50 times slower under valgrind).
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PYTHON_OBJECTS = ("libpython", "_multiarray", "_casadi.", "numpy", "Python-3.")   # objects, sources
KERNEL_MATH = ("sin", "cos", "sincos")          # libm functions the kernels call


def child(args) -> None:
    """Build and solve once; print the iterations (JSON) for the parent."""
    sys.path.insert(0, str(HERE))
    from new_body import with_body

    from fluid_ocp import ocp
    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build

    spec = load_problem(args.problem).with_overrides({"solver.substeps": args.substeps})
    built = build(with_body(spec, *args.body) if args.body else spec)
    tr = ocp.make_transcription(built.problem, args.intervals, ocp.Discretization(
        method=args.method, substeps=args.substeps, degree=spec.solver["degree"], compile=True))
    sol = tr.solve(built.guess, solver=ocp.SolverOptions(nlp=args.nlp[0], verify=False,
                                                         ipopt={"max_iter": spec.solver["max_iter"]}))
    print(json.dumps({"iterations": sol.stats["iterations"], "objective": sol.objective,
                      "status": sol.status}))


def classify(out_file: Path, cache: str) -> dict:
    """Ir in all, under calc_function, in the kernels and in Python (exclusive costs by object)."""
    inclusive = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out_file)],
                               capture_output=True, text=True, check=True).stdout
    exclusive = subprocess.run(["callgrind_annotate", "--inclusive=no", "--threshold=100", str(out_file)],
                               capture_output=True, text=True, check=True).stdout
    total = int(re.search(r"^\s*([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", exclusive, re.M).group(1).replace(",", ""))
    evaluations = max((int(m.group(1).replace(",", "")) for m in
                       re.finditer(r"^\s*([\d,]+) \([^)]*\)\s+.*OracleFunction::calc_function", inclusive, re.M)),
                      default=0)
    kernels = python = 0
    for m in re.finditer(r"^\s*([\d,]+) \([^)]*\)\s+(\S+?):(.*?)(?: \[(.*)\])?$", exclusive, re.M):
        ir, source, function, obj = int(m.group(1).replace(",", "")), m.group(2), m.group(3), m.group(4)
        where = Path(obj).name if obj else source          # the object file, else the source file
        if obj and obj.startswith(cache) or re.match(r"__(?:%s)(?:_\w+)?$" % "|".join(KERNEL_MATH), function):
            kernels += ir
        elif any(k in where for k in PYTHON_OBJECTS):
            python += ir
    return {"total": total, "evaluations": evaluations, "kernels": kernels, "python": python}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default=str(HERE / "problems" / "transfer-round.toml"))
    ap.add_argument("--body", type=float, nargs=2, metavar=("A", "B"))
    ap.add_argument("--intervals", type=int, default=100)
    ap.add_argument("--substeps", type=int, default=1)
    ap.add_argument("--nlp", nargs="+", default=["fatrop", "ipopt"])
    ap.add_argument("--method", default="multiple-shooting", choices=("multiple-shooting", "collocation"))
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(args)
        return 0
    from fluid_ocp.ocp.derivatives import codegen

    cache = str(codegen.cache_dir())
    label = Path(args.problem).stem + (f" body a={args.body[0]:g} b={args.body[1]:g}" if args.body else "")
    grid = f"{args.substeps} RK4 step(s)" if args.method == "multiple-shooting" else "the problem's degree"
    print(f"{label}, {args.method} N={args.intervals}, {grid}, compiled; machine instructions (Ir) "
          "per iteration")
    for nlp in args.nlp:
        cmd = [sys.executable, __file__, "--child", "--problem", args.problem, "--intervals",
               str(args.intervals), "--substeps", str(args.substeps), "--nlp", nlp, "--method", args.method]
        cmd += ["--body", *map(str, args.body)] if args.body else []
        subprocess.run(cmd, check=True, capture_output=True)          # fills the kernel cache
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "callgrind.out"
            run = subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=casadi::Nlpsol::eval(*",
                                  f"--callgrind-out-file={out}", *cmd], check=True, capture_output=True, text=True)
            result = json.loads(run.stdout.strip().splitlines()[-1])
            ir = classify(out, cache)
        it = max(result["iterations"], 1)
        per = {k: v / it / 1e6 for k, v in ir.items()}
        casadi = per["evaluations"] - per["kernels"] - per["python"]
        print(f"  {nlp:<7} {result['iterations']:4d} it  f={result['objective']:.8f} ({result['status']})  "
              f"{per['total']:6.2f} M = evaluations {per['evaluations']:5.2f} M (kernels {per['kernels']:4.2f}, "
              f"CasADi {casadi:4.2f}, Python {per['python']:4.2f}) + solver {per['total'] - per['evaluations']:5.2f} M",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
