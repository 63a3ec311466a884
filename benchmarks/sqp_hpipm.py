"""An SQP (CasADi ``sqpmethod``) with the hpipm QP solver on the stage-wise NLP of ocp.fatrop.

Used by ``benchmarks/fatrop_split.py --sqp`` for warm-started sweep points: hpipm solves
each QP with a Riccati recursion given the same stage structure (nx, nu, ng) as fatrop; the
Hessian is the exact one of CasADi's AD (convexified by sqpmethod's regularization).
"""
from __future__ import annotations

import time
import weakref

import casadi as ca
import numpy as np

from fluid_ocp.ocp.solvers.base import RawResult
from fluid_ocp.ocp.solvers.fatrop import StageNLP

#: per transcription: its stage NLP (differentiated by AD) and the solvers by settings, kept
#: here (the engine's solvers keep theirs in Transcription.prepared)
_STATE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def solve_sqp(tr, guess, max_iter=100, convexify="regularize"):
    """Solve transcription `tr` from `guess` with sqpmethod + hpipm; a Solution (never raises).

    `convexify`: sqpmethod's ``convexify_strategy`` ("regularize", "eigen-clip", ...; on the
    stage layout the Hessian is block diagonal by stage, so eigen-clip works stage by stage).
    """
    state = _STATE.setdefault(tr, {})
    stage = state.get("stage") or StageNLP(tr, "casadi")   # differentiated by AD
    state["stage"] = stage
    key = (convexify, max_iter)
    solver = state.get(key)
    if solver is None:
        qp = {"N": tr.intervals, "nx": stage.nx, "nu": stage.nu, "ng": stage.ng,
              "hpipm": {"iter_max": 100, "warm_start": 0}, "error_on_fail": False}
        solver = state[key] = ca.nlpsol("sqp_hpipm", "sqpmethod", stage.nlp, {
            "qpsol": "hpipm", "qpsol_options": qp, "max_iter": max_iter, "print_header": False,
            "print_iteration": False, "print_status": False, "print_time": False,
            "record_time": True, "error_on_fail": False, "convexify_strategy": convexify})
    w0, lam_x0, lam_g0 = tr.initial_point(guess)
    x0, lbx, ubx, lbg, ubg = stage.to_stage(np.asarray(w0, float), tr.lbw, tr.ubw, tr.lbg, tr.ubg)
    args = dict(x0=x0, p=tr.problem.p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    if lam_x0 is not None and lam_g0 is not None:
        args["lam_x0"], args["lam_g0"] = stage.lam_to_stage(np.asarray(lam_x0), np.asarray(lam_g0))
    start = time.perf_counter()
    try:
        out = solver(**args)
        stats = dict(solver.stats())
        w, lx, lg = stage.to_engine(np.array(out["x"]).ravel(), np.array(out["lam_x"]).ravel(),
                                    np.array(out["lam_g"]).ravel(), tr.w_layout.size, tr.g_layout.size)
        raw = RawResult(w, float(out["f"]), lx, lg, stats, time.perf_counter() - start)
    except RuntimeError as err:
        raw = RawResult.failed({"return_status": f"exception: {str(err).splitlines()[-1]}"},
                               time.perf_counter() - start)
    return tr._make_solution(raw, w0)
