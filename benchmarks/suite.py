"""The benchmark suite: the project against plain Opti and rockit (``python benchmarks/suite.py``).

Every case is solved by every side in the same process, interleaved (project, Opti,
rockit, project, ...), on the same OCP, from the same initial guess, with the same IPOPT
options; the table reports medians over the repeats. Definitions, identical for all sides:

* ``total_s``: wall time of build + solve + reading the result back (one call each);
* ``solve_s``: IPOPT's own wall time (``t_wall_total``, function evaluations included);
* ``build_s``: ``total_s - solve_s`` (the NLP, the solver object, the result);
* ``ms_per_iter``: ``solve_s`` per solver iteration;
* ``it_vs_opti``: the plain Opti loop's ``ms_per_iter`` over this side's, on the same
  discretization (the case name states the RK4 steps per interval, the same on every side).

Sides: ``project`` (the engine with IPOPT), ``fatrop`` (the engine's NLP laid out stage by
stage for fatrop, :mod:`ocp.solvers.fatrop`; ``--no-fatrop`` drops it), ``opti``, ``rockit``.

A speed-up ``baseline / project`` is quoted only when both reach the same optimum,
``|f_project - f_baseline| <= 1e-6 max(1, |f|)``; otherwise the row says "different local
optimum". The project side runs with ``compile=True`` (kernels from the disk cache; the
one-time compile cost is reported separately) unless ``--no-compile``.
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import opti_baseline  # noqa: E402
import rockit_baseline  # noqa: E402

from fluid_ocp import ocp  # noqa: E402
from fluid_ocp.problems.store import write_json_atomic  # noqa: E402
from fluid_ocp.ocp.derivatives import codegen  # noqa: E402
from fluid_ocp.ocp.guess import from_solution, linear_guess  # noqa: E402
from fluid_ocp.ocp.solvers.ipopt import nlpsol  # noqa: E402
from fluid_ocp.problems import load_problem  # noqa: E402
from fluid_ocp.problems.build import build  # noqa: E402

SCHEMA = "fluid-ocp-bench/1"
ROW_FIELDS = ("objective", "iterations", "status", "success", "wall_seconds")   # per sweep point
SAME = 1e-6          # relative objective agreement for "same optimum"
TARGETS = {"n100_speedup": 5.0, "n100_ms_per_iter": 1.5, "build_exponent": 1.0, "sweep_speedup": 3.0,
           # issue 13, transfer-circle ms N=100 with one RK4 step per interval on every side
           "rk4x1_ms_per_iter": 1.0, "rk4x1_speedup": 10.0}


# ----------------------------------------------------------------------------- cases
def full_cases():
    cases = [dict(problem="transfer-circle", method="multiple-shooting", intervals=n)
             for n in (50, 100, 200, 400)]
    cases += [dict(problem="transfer-circle", method="collocation", intervals=n) for n in (50, 100, 200)]
    cases += [dict(problem="hold-circle")]
    # the per-iteration target of issue 13: one RK4 step per interval on every side
    cases += [dict(problem="transfer-circle", method="multiple-shooting", intervals=100, substeps=1)]
    return cases


def quick_cases():
    return [dict(problem="transfer-circle", method="multiple-shooting", intervals=10),
            dict(problem="transfer-circle", method="collocation", intervals=10),
            dict(problem="hold-circle", intervals=10)]


def resolve(case: dict) -> dict:
    """Fill a case from its problem file: method, N, degree, scheme, substeps, max_iter."""
    spec = load_problem(case["problem"])
    sv = spec.solver
    out = {"problem": case["problem"], "method": case.get("method", sv["method"]),
           "intervals": int(case.get("intervals", sv["intervals"])), "degree": sv["degree"],
           "scheme": sv["scheme"], "substeps": int(case.get("substeps", sv["substeps"])),
           "max_iter": sv["max_iter"]}
    # RK4 steps per interval: the problem file's unless the case overrides them (then named)
    short = "ms" if out["method"] == "multiple-shooting" else f"col{out['degree']}"
    if out["method"] == "multiple-shooting" and out["substeps"] != sv["substeps"]:
        short += f" rk4x{out['substeps']}"
    out["name"] = f"{out['problem']} {short} N={out['intervals']}"
    return out


# ----------------------------------------------------------------------------- sides
def run_project(problem, guess, case, ipopt, engine, keep=False, nlp="ipopt") -> dict:
    """One build + solve by the engine (``keep``: also return the Solution; `nlp`: the NLP
    solver, "ipopt" or "fatrop")."""
    start = time.perf_counter()
    tr = ocp.make_transcription(problem, case["intervals"], ocp.Discretization(
        method=case["method"], degree=case["degree"], scheme=case["scheme"], substeps=case["substeps"],
        **engine))
    sol = tr.solve(guess, solver=ocp.SolverOptions(ipopt=ipopt, verify=False, nlp=nlp))
    wall = time.perf_counter() - start
    solve = float(sol.stats["t_solve"])
    return {"objective": float(sol.objective), "iterations": int(sol.stats["iterations"]),
            "status": sol.return_status, "success": bool(sol.success),
            "build_seconds": wall - solve, "solve_seconds": solve, "wall_seconds": wall,
            "eval_seconds": float(sol.stats["t_eval"]), "compiled": tr.compiled,
            **({"solution": sol} if keep else {})}


def run_baseline(side, problem, guess, case, ipopt) -> dict:
    solver = {"opti": opti_baseline.solve_opti, "rockit": rockit_baseline.solve_rockit}[side]
    return solver(problem, case["method"], case["intervals"], guess=guess, substeps=case["substeps"],
                  degree=case["degree"], scheme=case["scheme"], ipopt=ipopt)


def summarize(runs: list) -> dict:
    """Medians of a side's repeated runs (objective/status/iterations of the first run)."""
    first = runs[0]
    out = {"objective": first["objective"], "status": first["status"], "success": first["success"],
           "iterations": first["iterations"], "repeats": len(runs),
           "objectives_agree": all(_same(r["objective"], first["objective"], 1e-9) for r in runs)}
    for key in ("build_seconds", "solve_seconds", "wall_seconds", "eval_seconds"):
        values = [r[key] for r in runs if np.isfinite(r.get(key, np.nan))]
        out[key] = statistics.median(values) if values else float("nan")
    it = max(out["iterations"], 1)
    out["ms_per_iter"] = 1e3 * out["solve_seconds"] / it
    out["eval_ms_per_iter"] = 1e3 * out["eval_seconds"] / it
    out["runs"] = [{k: r[k] for k in ("wall_seconds", "solve_seconds", "iterations", "objective")} for r in runs]
    return out


def _same(a, b, tol=SAME) -> bool:
    return bool(np.isfinite(a) and np.isfinite(b) and abs(a - b) <= tol * max(1.0, abs(a)))


def ratio(project: dict, other: dict) -> dict:
    """Speed-up of the project over a baseline, quoted only at the same optimum."""
    same = _same(project["objective"], other["objective"])
    out = {"same_optimum": same, "objective_difference": other["objective"] - project["objective"]}
    if not (project["success"] and other["success"]):
        out["note"] = "a side did not converge"
    elif not same:
        out["note"] = "different local optimum"
    if same and project["success"] and other["success"]:
        for key in ("wall_seconds", "solve_seconds", "build_seconds"):
            out[key.split("_")[0]] = other[key] / project[key] if project[key] > 0 else float("nan")
        out["ms_per_iter"] = other["ms_per_iter"] / project["ms_per_iter"]
    return out


def bench_case(case: dict, sides: list, repeats: int, engine: dict, log) -> dict:
    case = resolve(case)
    built = build(load_problem(case["problem"]))
    problem = built.problem
    guess = built.guess if built.guess is not None else linear_guess(problem)
    ipopt = {"max_iter": case["max_iter"]}
    runs = {side: [] for side in sides}
    for rep in range(repeats):
        for side in sides:                      # interleaved: one run of each side per repeat
            if side in ("project", "fatrop"):
                r = run_project(problem, guess, case, ipopt, engine,
                                nlp="ipopt" if side == "project" else "fatrop")
            else:
                r = run_baseline(side, problem, guess, case, ipopt)
            runs[side].append(r)
            log(f"  {case['name']:<28} {side:<8} run {rep + 1}/{repeats}: {r['wall_seconds']:8.3f} s, "
                f"{r['iterations']} it, f = {r['objective']:.10g} ({r['status']})")
    result = {**case, "sides": {s: summarize(v) for s, v in runs.items()}}
    result["ratios"] = {s: ratio(result["sides"]["project"], result["sides"][s])
                        for s in sides if s not in ("project", "fatrop")}
    opti = result["sides"].get("opti")
    for name, side in result["sides"].items():
        side["it_vs_opti"] = (opti["ms_per_iter"] / side["ms_per_iter"]
                              if opti is not None and side["ms_per_iter"] > 0 else float("nan"))
    if "fatrop" in result["sides"] and opti is not None:
        result["ratios"]["fatrop-vs-opti"] = ratio(result["sides"]["fatrop"], opti)
    return result


# ----------------------------------------------------------------------------- sweep
def _sweep_problem(name, gamma):
    return build(load_problem(name).with_overrides({"parameters.Gamma": gamma})).problem


def sweep_chain(name, gammas, case, ipopt, engine, continuation=True) -> list:
    """Solve the points in order; with `continuation` each starts from the previous success."""
    rows, guess = [], None
    for gamma in gammas:
        r = run_project(_sweep_problem(name, gamma), guess, case, ipopt, engine, keep=continuation)
        if continuation and r["success"]:
            guess = from_solution(r.pop("solution"))
        r.pop("solution", None)
        rows.append({"gamma": gamma, **{k: r[k] for k in ROW_FIELDS}})
    return rows


def _parallel_chains(name, gammas, case, ipopt, engine, jobs):
    parts = [list(c) for c in np.array_split(np.array(gammas), jobs) if len(c)]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(sweep_chain, name, [float(g) for g in p], case, ipopt, engine) for p in parts]
        return [row for fut in futures for row in fut.result()]


def bench_sweep(name, gammas, intervals, sides, repeats, engine, log, parallel_jobs=0) -> dict:
    case = resolve(dict(problem=name, method="multiple-shooting", intervals=intervals))
    ipopt = {"max_iter": case["max_iter"]}
    kinds = ["project-continuation", "project-cold"] + [f"{s}-cold" for s in sides
                                                        if s not in ("project", "fatrop")]
    if parallel_jobs > 1:
        kinds.append(f"project-continuation-{parallel_jobs}-processes")
    totals = {k: [] for k in kinds}
    rows = {}
    # every side builds each point's problem the same way (problems.build); its gait planning
    # for the physics-based starts, which these solves do not use, is done once here, before
    # any clock (build() remembers a problem's plans; forked chain processes inherit them), so
    # that no side pays for it or profits from another side having paid
    for g in gammas:
        _sweep_problem(name, g)
    for rep in range(repeats):
        for kind in kinds:
            start = time.perf_counter()
            if kind == "project-continuation":
                out = sweep_chain(name, gammas, case, ipopt, engine)
            elif kind == "project-cold":
                out = sweep_chain(name, gammas, case, ipopt, engine, continuation=False)
            elif kind.startswith("project-continuation-"):
                out = _parallel_chains(name, gammas, case, ipopt, engine, parallel_jobs)
            else:
                side = kind.split("-")[0]
                out = []
                for g in gammas:
                    problem = _sweep_problem(name, g)
                    r = run_baseline(side, problem, linear_guess(problem), case, ipopt)
                    out.append({"gamma": g, **{k: r[k] for k in ROW_FIELDS}})
            total = time.perf_counter() - start
            totals[kind].append(total)
            rows.setdefault(kind, out)
            solved = sum(r["success"] for r in out)
            log(f"  sweep {len(gammas)} points {kind:<34} run {rep + 1}/{repeats}: {total:8.2f} s, "
                f"{solved} solved")
    sides_out = {}
    for kind in kinds:
        r = rows[kind]
        sides_out[kind] = {"total_seconds": statistics.median(totals[kind]), "runs": totals[kind],
                           "objectives": [x["objective"] for x in r], "iterations": [x["iterations"] for x in r],
                           "statuses": [x["status"] for x in r], "solved": sum(x["success"] for x in r)}
    ratios = {}
    for kind in kinds:
        if kind.startswith("project"):
            continue
        base = sides_out[kind]
        for mine in [k for k in kinds if k.startswith("project")]:
            pr = sides_out[mine]
            same = [_same(a, b) for a, b in zip(pr["objectives"], base["objectives"])]
            ratios[f"{kind} / {mine}"] = {"speedup": base["total_seconds"] / pr["total_seconds"],
                                         "same_optimum_points": int(sum(same)), "points": len(same)}
    return {"problem": name, "method": case["method"], "intervals": intervals, "substeps": case["substeps"],
            "gammas": list(gammas), "sides": sides_out, "ratios": ratios}


# ----------------------------------------------------------------------------- scaling, levers
def build_scaling(intervals, repeats, engine, log, method="multiple-shooting") -> dict:
    """Project build time (transcription + IPOPT solver object) against N, and its exponent."""
    case = resolve(dict(problem="transfer-circle", method=method, intervals=intervals[0]))
    problem = build(load_problem("transfer-circle")).problem
    seconds = []
    for n in intervals:
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            tr = ocp.make_transcription(problem, n, ocp.Discretization(
                method=method, substeps=case["substeps"], degree=case["degree"], scheme=case["scheme"],
                **engine))
            nlpsol(tr, {"print_level": 0, "sb": "yes", "max_iter": case["max_iter"]})
            times.append(time.perf_counter() - start)
        seconds.append(statistics.median(times))
        log(f"  build {method} N={n}: {seconds[-1] * 1e3:.1f} ms")
    exponent = float(np.polyfit(np.log(intervals), np.log(seconds), 1)[0])
    return {"method": method, "intervals": list(intervals), "seconds": seconds, "exponent": exponent}


LEVERS = [
    ("casadi-ad", "CasADi AD of the mapped NLP (the engine before this work), SX kernel",
     dict(derivatives="casadi", compile=False), {}),
    ("casadi-ad-mx-kernel", "as casadi-ad, kernel left as MX (expand=False)",
     dict(derivatives="casadi", compile=False, expand=False), {}),
    ("structured-sx", "structured derivatives, pure CasADi (SX virtual machine)",
     dict(derivatives="structured", compile=False), {}),
    ("structured-compiled", "structured derivatives, kernels compiled to C (the bench default)",
     dict(derivatives="structured", compile=True), {}),
    ("compiled-threads-2", "compiled, mapped kernels on 2 threads",
     dict(derivatives="structured", compile=True, threads=2), {}),
    ("compiled-limited-memory", "compiled, IPOPT limited-memory (L-BFGS) Hessian",
     dict(derivatives="structured", compile=True), {"hessian_approximation": "limited-memory"}),
    ("compiled-mu-adaptive", "compiled, IPOPT mu_strategy adaptive",
     dict(derivatives="structured", compile=True), {"mu_strategy": "adaptive"}),
    ("compiled-no-scaling", "compiled, IPOPT nlp_scaling_method none",
     dict(derivatives="structured", compile=True), {"nlp_scaling_method": "none"}),
]


MESH_CONTINUATION = ("compiled-mesh-continuation",
                     "compiled, guess from a solve on N/4 intervals (both solves timed)",
                     dict(derivatives="structured", compile=True), {})


def _mesh_continuation(problem, guess, case, ipopt, engine) -> dict:
    """Solve on a coarse mesh first, then on the full mesh from that solution."""
    coarse = dict(case, intervals=max(2, case["intervals"] // 4))
    first = run_project(problem, guess, coarse, ipopt, engine, keep=True)
    second = run_project(problem, from_solution(first.pop("solution")), case, ipopt, engine)
    out = dict(second)
    for key in ("build_seconds", "solve_seconds", "wall_seconds", "eval_seconds", "iterations"):
        out[key] = first[key] + second[key]
    return out


def bench_levers(intervals, repeats, log) -> list:
    case = resolve(dict(problem="transfer-circle", method="multiple-shooting", intervals=intervals))
    problem = build(load_problem("transfer-circle")).problem
    guess = linear_guess(problem)
    levers = LEVERS + [MESH_CONTINUATION]
    runs = {name: [] for name, *_ in levers}
    for rep in range(repeats):
        for name, _, engine, extra in levers:
            solve = _mesh_continuation if name == MESH_CONTINUATION[0] else run_project
            r = solve(problem, guess, case, {"max_iter": case["max_iter"], **extra}, engine)
            runs[name].append(r)
            log(f"  lever {name:<26} run {rep + 1}/{repeats}: {r['wall_seconds']:8.3f} s, "
                f"{r['iterations']} it, f = {r['objective']:.10g}")
    out = []
    for name, description, engine, extra in levers:
        s = summarize(runs[name])
        it = max(s["iterations"], 1)
        s.update(name=name, description=description, engine={k: v for k, v in engine.items()}, ipopt=extra,
                 ipopt_ms_per_iter=1e3 * (s["solve_seconds"] - s["eval_seconds"]) / it)
        out.append(s)
    return out


# ----------------------------------------------------------------------------- machine, targets
def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import casadi

    return {"nproc": os.cpu_count(), "cpu": cpu, "casadi": casadi.__version__,
            "python": platform.python_version(), "platform": platform.platform(),
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}


def targets(result: dict) -> dict:
    out = {}
    n100 = [c for c in result["cases"] if c["method"] == "multiple-shooting" and c["intervals"] == 100
            and c["problem"] == "transfer-circle"]
    if n100:
        c = n100[0]
        r = c["ratios"].get("opti", {})
        value = r.get("wall")
        out["n100_speedup"] = {"value": value, "target": TARGETS["n100_speedup"],
                               "met": bool(value is not None and value >= TARGETS["n100_speedup"]),
                               "same_optimum": r.get("same_optimum")}
        ms = c["sides"]["project"]["ms_per_iter"]
        out["n100_ms_per_iter"] = {"value": ms, "target": TARGETS["n100_ms_per_iter"],
                                   "met": bool(ms <= TARGETS["n100_ms_per_iter"]),
                                   "eval_ms_per_iter": c["sides"]["project"]["eval_ms_per_iter"],
                                   # IPOPT's own share (MUMPS etc.): the floor whatever evaluations cost
                                   "ipopt_ms_per_iter": ms - c["sides"]["project"]["eval_ms_per_iter"]}
    one_step = [c for c in result["cases"] if c["method"] == "multiple-shooting" and c["intervals"] == 100
                and c["problem"] == "transfer-circle" and c["substeps"] == 1]
    for c in one_step[:1]:
        for side in ("project", "fatrop"):
            if side not in c["sides"]:
                continue
            s = c["sides"][side]
            out[f"rk4x1_{side}_ms_per_iter"] = {"value": s["ms_per_iter"], "target": TARGETS["rk4x1_ms_per_iter"],
                                                "met": bool(s["ms_per_iter"] <= TARGETS["rk4x1_ms_per_iter"])}
            r = c["ratios"].get("opti" if side == "project" else "fatrop-vs-opti", {})
            out[f"rk4x1_{side}_speedup"] = {"value": r.get("wall"), "target": TARGETS["rk4x1_speedup"],
                                            "met": bool(r.get("wall") is not None
                                                        and r["wall"] >= TARGETS["rk4x1_speedup"]),
                                            "same_optimum": r.get("same_optimum")}
    if result.get("build_scaling"):
        e = result["build_scaling"]["exponent"]
        out["build_exponent"] = {"value": e, "target": TARGETS["build_exponent"],
                                 "met": bool(e <= TARGETS["build_exponent"] + 0.1),
                                 "up_to": max(result["build_scaling"]["intervals"])}
    sw = result.get("sweep")
    if sw and "opti-cold / project-continuation" in sw["ratios"]:
        v = sw["ratios"]["opti-cold / project-continuation"]["speedup"]
        out["sweep_speedup"] = {"value": v, "target": TARGETS["sweep_speedup"],
                                "met": bool(v >= TARGETS["sweep_speedup"])}
    return out


# ----------------------------------------------------------------------------- driver
def run(quick=False, out=None, repeats=None, rockit=True, compile=True, threads=1, levers=None,
        log=print, command="python benchmarks/suite.py", fatrop=True) -> dict:
    """Run the suite, write ``bench.json`` into `out` (if given) and return the result."""
    repeats = repeats or (1 if quick else 3)
    reason = rockit_baseline.available() if rockit else "disabled (--no-rockit)"
    sides = ["project"] + (["fatrop"] if fatrop else []) + ["opti"] + (["rockit"] if reason is None else [])
    engine = {"derivatives": "structured", "compile": bool(compile), "threads": int(threads)}
    started = time.time()
    result = {"schema": SCHEMA, "command": command, "quick": bool(quick), "repeats": repeats,
              "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
              "machine": machine(), "project": dict(engine), "definitions": __doc__.split("\n\n")[1],
              "rockit": {"available": reason is None, "reason": reason,
                         "version": _rockit_version() if reason is None else None}}
    compile_before = dict(codegen.STATS)
    cases = quick_cases() if quick else full_cases()
    log(f"benchmark suite: {len(cases)} cases, {repeats} repeat(s), sides {', '.join(sides)}"
        + ("" if reason is None else f" (rockit skipped: {reason})"))
    # one-time costs first (compiling kernels on a cache miss), outside every timing
    warm = {}
    for case in cases + [dict(problem="transfer-circle", method="multiple-shooting",
                              intervals=10 if quick else 50)]:
        c = resolve(case)
        start = time.perf_counter()
        b = build(load_problem(c["problem"]))
        tr = ocp.make_transcription(b.problem, 4, ocp.Discretization(
            method=c["method"], degree=c["degree"], scheme=c["scheme"], substeps=c["substeps"], **engine))
        warm[f"{c['problem']} {c['method']}"] = {"seconds": time.perf_counter() - start,
                                                   "compiled": tr.compiled}
    result["project"]["one_time"] = {
        "kernels": warm, "cache_dir": str(codegen.cache_dir()),
        "compiled_libraries": codegen.STATS["compiled"] - compile_before["compiled"],
        "compile_seconds": codegen.STATS["compile_seconds"] - compile_before["compile_seconds"]}
    result["project"]["compiled"] = all(w["compiled"] for w in warm.values())
    result["cases"] = []
    for case in cases:
        rowsides = [s for s in sides if not (s == "rockit" and resolve(case)["method"] == "collocation"
                                             and not _rockit_collocation_ok())]
        row = bench_case(case, rowsides, repeats, engine, log)
        if "rockit" in sides and "rockit" not in rowsides:
            row["ratios"]["rockit"] = {"same_optimum": False, "note": f"not run: {_ROCKIT_COLLOCATION}"}
        result["cases"].append(row)
    gammas = [float(np.round(g, 12)) + 0.0 for g in np.linspace(-1.0, 1.0, 3 if quick else 21)]
    result["sweep"] = bench_sweep("transfer-circle", gammas, 10 if quick else 50, sides, repeats, engine, log,
                                  parallel_jobs=0 if quick else min(2, os.cpu_count() or 1))
    result["build_scaling"] = build_scaling([10, 20, 40] if quick else [50, 100, 200, 500, 1000],
                                            repeats, engine, log)
    if levers if levers is not None else not quick:
        result["levers"] = bench_levers(100, repeats, log)
    result["targets"] = targets(result)
    result["seconds"] = time.time() - started
    result["machine"]["load_average_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / "bench.json", result)
        (out / "bench.txt").write_text(table(result) + "\n", encoding="utf-8")
        (out / "bench.md").write_text(markdown(result) + "\n", encoding="utf-8")
    return result


_ROCKIT_COLLOCATION = None


def _rockit_collocation_ok() -> bool:
    """rockit 0.6.7's DirectCollocation fails on this problem (probed once per process)."""
    global _ROCKIT_COLLOCATION
    if _ROCKIT_COLLOCATION is None:
        built = build(load_problem("hold-circle"))
        try:
            r = rockit_baseline.solve_rockit(built.problem, "collocation", 2, guess=built.guess,
                                             ipopt={"max_iter": 1})
            status = r["status"]
        except Exception as exc:
            status = f"exception: {type(exc).__name__}: {exc}"
        _ROCKIT_COLLOCATION = "" if not status.startswith("exception") else \
            f"rockit's DirectCollocation raises {status[len('exception: '):][:70]}"
    return _ROCKIT_COLLOCATION == ""


def _rockit_version():
    try:
        from importlib import metadata
        return metadata.version("rockit-meco")
    except Exception:
        return None


# ----------------------------------------------------------------------------- table
def _fmt(v, spec):
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else format(v, spec)


def table(result: dict) -> str:
    m = result["machine"]
    lines = [f"benchmark suite ({'quick' if result['quick'] else 'full'}; median of {result['repeats']}) on "
             f"{m['nproc']} x {m['cpu']}, casadi {m['casadi']}; project: derivatives "
             f"{result['project']['derivatives']}, compiled {result['project']['compiled']}, "
             f"threads {result['project']['threads']}"]
    if not result["rockit"]["available"]:
        lines.append(f"rockit skipped: {result['rockit']['reason']}")
    steps = sorted({c["substeps"] for c in result["cases"] if c["method"] == "multiple-shooting"
                    and "rk4x" not in c["name"]})
    lines.append(f"multiple shooting: {'/'.join(map(str, steps))} RK4 steps per interval (rk4xK: K), the same "
                 "on every side; it/Opti = Opti's ms per iteration over the row's")
    head = f"{'case':<30} {'side':<7} {'build s':>8} {'solve s':>8} {'total s':>8} {'iter':>5} " \
           f"{'ms/it':>8} {'it/Opti':>7} {'objective':>14}  {'speed-up (total)':<30}"
    lines += ["", head, "-" * len(head)]
    for c in result["cases"]:
        for side, s in c["sides"].items():
            r = c["ratios"].get(side if side != "fatrop" else "fatrop-vs-opti", {})
            if side == "fatrop" and s["success"] and r.get("wall") is not None:
                note = f"{r['wall']:.1f}x Opti (solve {r['solve']:.1f}x)"
            elif side == "fatrop":
                note = s["status"] if not s["success"] else r.get("note", "")
            elif side == "project":
                note = s["status"] if not s["success"] else ""
            elif r.get("wall") is not None:
                note = f"{r['wall']:.1f}x (solve {r['solve']:.1f}x)"
            else:
                note = r.get("note", "")
            lines.append(f"{c['name']:<30} {side:<7} {_fmt(s['build_seconds'], '8.3f')} "
                         f"{_fmt(s['solve_seconds'], '8.3f')} {_fmt(s['wall_seconds'], '8.3f')} "
                         f"{s['iterations']:>5d} {_fmt(s['ms_per_iter'], '8.2f')} "
                         f"{_fmt(s.get('it_vs_opti', float('nan')), '6.1f')}x "
                         f"{_fmt(s['objective'], '14.8f')}  {note}")
        for side, r in c["ratios"].items():
            if side not in c["sides"] and side != "fatrop-vs-opti":
                lines.append(f"{c['name']:<30} {side:<7} {r.get('note', '')}")
    sw = result.get("sweep")
    if sw:
        lines += ["", f"Gamma sweep, {len(sw['gammas'])} points in [{sw['gammas'][0]:g}, {sw['gammas'][-1]:g}], "
                      f"{sw['problem']} ms N={sw['intervals']}:"]
        for kind, s in sw["sides"].items():
            lines.append(f"  {kind:<38} {s['total_seconds']:8.2f} s  ({s['solved']}/{len(sw['gammas'])} solved, "
                         f"{sum(s['iterations'])} iterations)")
        for key, r in sw["ratios"].items():
            lines.append(f"  speed-up {key:<48} {r['speedup']:6.1f}x  (same optimum at "
                         f"{r['same_optimum_points']}/{r['points']} points)")
    bs = result.get("build_scaling")
    if bs:
        pts = ", ".join(f"{n}: {s * 1e3:.0f} ms" for n, s in zip(bs["intervals"], bs["seconds"]))
        lines += ["", f"build time ({bs['method']}) {pts}; fitted exponent {bs['exponent']:.2f}"]
    if result.get("levers"):
        lines += ["", "levers (transfer-circle ms N=100; ms per iteration: total = evaluations + IPOPT):"]
        for lv in result["levers"]:
            lines.append(f"  {lv['name']:<26} {lv['wall_seconds']:8.3f} s {lv['iterations']:5d} it "
                         f"{lv['ms_per_iter']:8.2f} = {lv['eval_ms_per_iter']:7.2f} + {lv['ipopt_ms_per_iter']:5.2f} "
                         f"ms/it  f = {lv['objective']:.8f}")
    t = result.get("targets", {})
    if t:
        lines += ["", "targets (quick run: small N, indicative only):" if result["quick"] else "targets:"]
        for key, v in t.items():
            lines.append(f"  {key:<18} {_fmt(v['value'], '.2f'):>8} (target {v['target']:g}): "
                         f"{'met' if v['met'] else 'NOT met'}"
                         + (f" ({v['eval_ms_per_iter']:.2f} evaluations + {v['ipopt_ms_per_iter']:.2f} IPOPT)"
                            if "ipopt_ms_per_iter" in v else ""))
    one = result["project"].get("one_time", {})
    if one:
        lines.append(f"\none-time: {one['compiled_libraries']} kernel libraries compiled in "
                     f"{one['compile_seconds']:.1f} s (cache {one['cache_dir']})")
    return "\n".join(lines)


def markdown(result: dict) -> str:
    """The case and sweep rows as a Markdown table (for benchmarks/README.md)."""
    out = ["| case | project total s (build + solve) | iterations | project ms/iter | "
           "Opti total s | Opti ms/iter | speed-up vs Opti | per-iteration vs Opti (project; fatrop) "
           "| fatrop total s, iterations | rockit total s | speed-up vs rockit |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]

    def speed(c, side):
        r = c["ratios"].get(side)
        if r is None:
            return "-"
        if r.get("wall") is not None:
            return f"**{r['wall']:.1f}x**"
        return r.get("note", "-").replace("|", "/")

    for c in result["cases"]:
        p, o = c["sides"]["project"], c["sides"]["opti"]
        k = c["sides"].get("rockit")
        fa = c["sides"].get("fatrop", {})
        fa_cell = (f"{fa['wall_seconds']:.2f}, {fa['iterations']} ({fa['status']})" if fa else "-")
        out.append(f"| {c['name']} | {p['wall_seconds']:.3f} ({p['build_seconds']:.3f} + {p['solve_seconds']:.3f}) "
                   f"| {p['iterations']} | {p['ms_per_iter']:.2f} | {o['wall_seconds']:.2f} | {o['ms_per_iter']:.1f} "
                   f"| {speed(c, 'opti')} | {p['it_vs_opti']:.1f}x; {_fmt(fa.get('it_vs_opti', float('nan')), '.1f')}x "
                   f"| {fa_cell} "
                   f"| {'-' if k is None else format(k['wall_seconds'], '.2f')} "
                   f"| {speed(c, 'rockit') if k is not None else ('not run (a)' if 'rockit' in c['ratios'] else '-')} |")
    sw = result.get("sweep")
    if sw:
        s = sw["sides"]
        cont, opti = s["project-continuation"], s.get("opti-cold")
        rk = s.get("rockit-cold")
        r_o = sw["ratios"].get("opti-cold / project-continuation")
        r_k = sw["ratios"].get("rockit-cold / project-continuation")
        out.append(f"| Gamma sweep, {len(sw['gammas'])} points, ms N={sw['intervals']} (project: continuation; "
                   f"baselines: cold) | {cont['total_seconds']:.2f} | {sum(cont['iterations'])} | - "
                   f"| {opti['total_seconds']:.1f} | - | **{r_o['speedup']:.0f}x** | - | - | "
                   f"{'-' if rk is None else format(rk['total_seconds'], '.1f')} | "
                   f"{'-' if r_k is None else format(r_k['speedup'], '.0f') + 'x'} |")
    notes = {r["note"] for c in result["cases"] for side, r in c["ratios"].items()
             if side not in c["sides"] and side != "fatrop-vs-opti" and r.get("note")}
    if notes:
        out += ["", "(a) " + "; ".join(sorted(notes))]
    if not result["rockit"]["available"]:
        out += ["", f"rockit: {result['rockit']['reason']}"]
    return "\n".join(out)


# ----------------------------------------------------------------------------- command line
def main(argv=None) -> int:
    """``python benchmarks/suite.py [--quick] [--out DIR] ...``: print the table, write bench.json.

    (Formerly ``ocp bench``: the suite needs the baselines beside it, so it runs from a
    checkout and is not part of the installed command.)
    """
    parser = argparse.ArgumentParser(
        prog="python benchmarks/suite.py",
        description="Run the benchmark suite, print a table and write bench.json. Cases: "
        "transfer-circle (multiple shooting N=50..400, collocation N=50..200), hold-circle, a "
        "21-point Gamma sweep, build time against N and the performance levers; each against "
        "CasADi Opti and rockit (if installed).")
    parser.add_argument("--quick", action="store_true", help="fewer cases and repeats")
    parser.add_argument("--out", help="folder for bench.json (default results/bench)")
    parser.add_argument("--repeats", type=int, help="runs per case and side, medians reported "
                        "(default 3, 1 with --quick)")
    parser.add_argument("--no-rockit", action="store_true", help="skip rockit even if installed")
    parser.add_argument("--no-fatrop", action="store_true", help="skip the fatrop rows (ocp.solvers.fatrop)")
    parser.add_argument("--compile", action=argparse.BooleanOptionalAction, default=None,
                        help="project with kernels compiled to C and cached on disk (default: on, "
                        "off with --quick so that a first run needs no compiler time)")
    parser.add_argument("--threads", type=int, default=1, help="threads for the project's mapped kernels")
    args = parser.parse_args(argv)
    if args.repeats is not None and args.repeats < 1:
        parser.exit(2, f"error: --repeats: must be >= 1, got {args.repeats}\n")
    if args.threads < 1:
        parser.exit(2, f"error: --threads: must be >= 1, got {args.threads}\n")
    out = Path(args.out) if args.out else Path("results") / "bench"
    command = " ".join(["python benchmarks/suite.py", *(sys.argv[1:] if argv is None else argv)])

    def log(text):
        print(text, file=sys.stderr, flush=True)

    result = run(quick=args.quick, out=out, repeats=args.repeats, rockit=not args.no_rockit,
                 compile=(not args.quick) if args.compile is None else args.compile,
                 threads=args.threads, log=log, command=command, fatrop=not args.no_fatrop)
    print(table(result))
    print(f"wrote {out / 'bench.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
