"""A condensed active-set SQP for warm starts: the NLP solver for a neighbour's optimum.

An interior-point method started from a neighbouring optimum (a sweep point, a refinement
on the same grid) pays for every bound whose status changes: IPOPT takes 23.6 iterations per
warm point on the 21-point Gamma sweep of transfer-circle, 12 where the active set changes in
at most 5 places and 30 where it changes more (``python benchmarks/fatrop_split.py --sweep 21``).
An active-set method changes any number of bounds within one iteration, in its QP.

Each iteration, at the primal-dual point (w, lam_g, lam_x), in the spirit of SQP with an
equality-constrained phase (Morales, Nocedal & Wu, "A sequential quadratic programming
algorithm with an additional equality constrained phase", IMA J. Numer. Anal. 32, 2012):

1. evaluate f, its gradient, g, its Jacobian J and the exact Hessian H of the Lagrangian
   (the transcription's own derivatives, :mod:`ocp.derivatives.structured`);
2. condense: the dynamic variables D (the states after the first node and the internal
   collocation states) are eliminated with the linearized gap-closing and collocation rows,
   ``d_D = M d_I + m`` (their Jacobian block is square), leaving the independent variables I
   (the initial state, the controls, the final time) and the quadratic model ``1/2 d_I' Hr d_I
   + gr' d_I`` with the reduced Hessian ``Hr = Z' H Z``; bounds on D and the other rows (path,
   boundary) become general rows ``A d_I`` of it;
3. find the active set: the QP with Hr's negative eigenvalues clipped (convex, qpOASES).
   The clipping bends the steps (the reduced Hessian is far from convex: 34-45 of its 105
   eigenvalues are negative at the optima of the 21-point Gamma sweep of transfer-circle,
   ``python benchmarks/warm_sweep_scan.py --eigen``), so the QP only chooses the active set;
4. step with the equality-constrained QP on that active set with the EXACT reduced Hessian,
   projected on the free variables' null space of the active rows (clipped only where that is
   negative); a bound that the step would cross is added to the active set and the EQP solved
   again (a ratio test, at most ``inner`` times);
5. take the full step; the bound and row multipliers come from the EQP's stationarity, the
   dynamic rows' from the eliminated variables' ``grad_D + (H d)_D + J_D' lam + z_D = 0``.

It stops when the KKT residual (stationarity, constraint and bound violation, complementarity
with multipliers of the right sign) is at most ``tol``. It is a local method without
globalization: a diverging iterate, a failed QP or the iteration limit end it with a status,
and ``Transcription.solve`` then hands over to IPOPT from the same start (option
``fallback``). The condensing is dense (``O(N^2)`` memory and ``O(N^3)`` work per iteration),
for the grids of sweeps (N <= 100).
"""
from __future__ import annotations

import contextlib
import io
import os
import sys
import time
from typing import Optional

import casadi as ca
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from ..interrupt import interruptible

__all__ = ["solve", "options", "reduced_hessian", "DEFAULTS", "OPTION_NAMES", "COUNTS",
           "kkt_residual"]

#: the solver's options: iteration limit, KKT tolerance, eigenvalue floor of the clipped
#: Hessians (relative to their largest eigenvalue), bound additions per EQP, divergence factor
#: (of the KKT residual over the start's), whether a failure hands over to IPOPT
#: (``Transcription.solve``), and whether to take the EQP's step (False: the convexified QP's,
#: for comparison)
DEFAULTS = {"max_iter": 30, "tol": 1e-8, "clip": 1e-8, "inner": 8, "diverge": 1e3,
            "fallback": True, "eqp": True}
#: options of the engine's ``ipopt`` dictionary that mean the same here
OPTION_NAMES = {"max_iter": "max_iter", "tol": "tol"}
#: the SQP's own counts, kept in ``Solution.stats``
COUNTS = ("qp_solves", "qp_iterations", "eqp_steps", "kkt_residual", "t_setup")
#: rows eliminated with the dynamic variables
DYNAMIC_ROWS = ("defect", "collocation")


class _Derivatives:
    """f, grad f, g, J (dense) and the full symmetric Hessian of the Lagrangian at (w, lam_g)."""

    def __init__(self, tr):
        structured = tr.structured_derivatives()
        if structured is not None:
            self.grad_f, self.jac_g, self.hess_lag = (structured.grad_f, structured.jac_g,
                                                      structured.hess_lag)
        else:                              # CasADi's AD of the whole NLP
            nlp = tr.nlp
            x, p = nlp["x"], nlp["p"]
            lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp["g"].shape[0])
            self.grad_f = ca.Function("grad_f", [x, p], [nlp["f"], ca.gradient(nlp["f"], x)])
            self.jac_g = ca.Function("jac_g", [x, p], [nlp["g"], ca.jacobian(nlp["g"], x)])
            hess = ca.hessian(lam_f * nlp["f"] + ca.dot(lam_g, nlp["g"]), x)[0]
            self.hess_lag = ca.Function("hess_lag", [x, p, lam_f, lam_g], [ca.triu(hess)])
        self.p = tr.problem.p
        # the nonzeros' positions, once: DM.full() of a large sparse DM is slow (2.4 ms for the
        # Jacobian at N = 50), and so are scipy's conversions (0.2-0.3 ms each)
        self.jac_rows, self.jac_cols = (np.asarray(v, int) for v in
                                        self.jac_g.sparsity_out(1).get_triplet())
        self.jac_shape = self.jac_g.sparsity_out(1).shape
        rows, cols = (np.asarray(v, int) for v in self.hess_lag.sparsity_out(0).get_triplet())
        off = rows != cols                  # the upper triangle, mirrored below the diagonal
        self.hess_pattern = (np.concatenate([rows, cols[off]]), np.concatenate([cols, rows[off]]), off)
        self.hess_shape = self.hess_lag.sparsity_out(0).shape

    def __call__(self, w, lam_g):
        f, grad = self.grad_f(w, self.p)
        g, jac = self.jac_g(w, self.p)
        upper = np.asarray(self.hess_lag(w, self.p, 1.0, lam_g).nonzeros())
        rows, cols, off = self.hess_pattern
        hess = sp.csr_matrix((np.concatenate([upper, upper[off]]), (rows, cols)), shape=self.hess_shape)
        dense_jac = np.zeros(self.jac_shape)
        dense_jac[self.jac_rows, self.jac_cols] = jac.nonzeros()
        return float(f), grad.full().ravel(), g.full().ravel(), dense_jac, hess


def _sign_error(mult, value, lo, hi):
    """Complementarity: a multiplier > 0 needs value at hi, < 0 at lo (the CasADi convention)."""
    with np.errstate(invalid="ignore"):
        up = np.where(mult > 0, np.minimum(mult, np.abs(hi - value)), 0.0)
        down = np.where(mult < 0, np.minimum(-mult, np.abs(value - lo)), 0.0)
    err = np.nan_to_num(np.maximum(up, down), nan=0.0, posinf=0.0)
    return np.where(lo == hi, 0.0, err)


def kkt_residual(grad, jac, g, w, lam_g, lam_x, lbw, ubw, lbg, ubg) -> float:
    """max |grad f + J' lam_g + lam_x|, row and bound violation, complementarity (max-norm)."""
    parts = [np.abs(grad + jac.T @ lam_g + lam_x),
             np.maximum(0.0, np.maximum(lbg - g, g - ubg)), np.maximum(0.0, np.maximum(lbw - w, w - ubw)),
             _sign_error(lam_x, w, lbw, ubw), _sign_error(lam_g, g, lbg, ubg)]
    return float(max(np.max(v, initial=0.0) for v in parts))


def _clipped(matrix, floor):
    """`matrix` (symmetric) with its eigenvalues raised to `floor` x max(1, largest |eigenvalue|)."""
    values, vectors = np.linalg.eigh(0.5 * (matrix + matrix.T))
    floor = floor * max(1.0, np.abs(values).max(initial=0.0))
    return (vectors * np.maximum(values, floor)) @ vectors.T


def _solve_clipped(matrix, rhs, floor):
    """``_clipped(matrix, floor)^-1 rhs``; a Cholesky factorization when the matrix is safely
    positive definite (above `floor` x its infinity norm, a bound on its largest eigenvalue:
    then clipping would not change it), the eigendecomposition otherwise."""
    if matrix.size:
        margin = floor * max(1.0, np.abs(matrix).sum(axis=1).max())
        try:
            sla.cholesky(matrix - margin * np.eye(matrix.shape[0]), lower=True, check_finite=False)
            return sla.cho_solve(sla.cho_factor(matrix, check_finite=False), rhs, check_finite=False)
        except np.linalg.LinAlgError:
            pass
    return np.linalg.solve(_clipped(matrix, floor), rhs)


def _near(value, bound):
    """At a (finite) bound, to 1e-9 relative."""
    return np.isfinite(bound) & (np.abs(value - bound) <= 1e-9 * (1.0 + np.abs(bound)))


def _wrong_sign(mult, value, bounds, rtol=1e-8):
    """A multiplier pulling a bound the wrong way (:func:`_sign_error` above `rtol` x its size)."""
    tol = rtol * (1.0 + np.abs(mult).max(initial=0.0))
    return bool(np.max(_sign_error(mult, value, *bounds), initial=0.0) > tol)


def _wrong_signs(d, lam_x, lam_a, A, box, rows):
    """:func:`_wrong_sign` on the bounds of d or on the rows A d."""
    return _wrong_sign(lam_x, d, box) or _wrong_sign(lam_a, A @ d, rows)


def _fraction_to_bounds(value, delta, bounds, mask):
    """Per entry, the fraction of `delta` that takes `value` to its bound (inf where `mask` is
    off or the entry does not move)."""
    lo, hi = bounds
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(mask & (delta > 1e-15), (hi - value) / delta,
                        np.where(mask & (delta < -1e-15), (lo - value) / delta, np.inf))


def _active(d, A, box, rows):
    """The active set at `d`: bounds of d held, rows of A d held, and which rows at their upper."""
    ad = A @ d
    return (_near(d, box[0]) | _near(d, box[1]), _near(ad, rows[0]) | _near(ad, rows[1]),
            np.abs(ad - rows[1]) < np.abs(ad - rows[0]))


def _eqp(Hr, gr, A, box, rows, d, active, clip, inner):
    """The EQP step on an active set from a point `d` that holds it, adding blocking bounds.

    `box` = (lo, hi) of d, `rows` = (lo, hi) of A d, `active` as :func:`_active`. Returns
    (d, bound multipliers, row multipliers, the active set) or None (no step: the QP's own
    point and multipliers stand).
    """
    lo_x, hi_x = box
    lo_a, hi_a = rows
    act_x, act_a, at_hi_a = active
    cur = d.copy()
    for _ in range(inner):
        free = ~act_x
        a_free = A[act_a][:, free]
        target = np.where(at_hi_a, hi_a, lo_a)[act_a] - A[act_a][:, ~free] @ cur[~free]
        h_ff = Hr[np.ix_(free, free)]
        g_f = gr[free] + Hr[np.ix_(free, ~free)] @ cur[~free]
        if a_free.shape[0]:
            null = sla.null_space(a_free)
            particular = np.linalg.lstsq(a_free, target, rcond=None)[0]
        else:
            null, particular = np.eye(int(free.sum())), np.zeros(int(free.sum()))
        d_free = particular - null @ _solve_clipped(null.T @ h_ff @ null, null.T @ (g_f + h_ff @ particular),
                                                    clip)
        step = cur.copy()
        step[free] = d_free
        delta, a_delta = step - cur, A @ (step - cur)
        t_x = _fraction_to_bounds(cur, delta, box, free)
        t_a = _fraction_to_bounds(A @ cur, a_delta, rows, ~act_a)
        t = min(np.min(t_x, initial=np.inf), np.min(t_a, initial=np.inf))
        if t >= 1.0:                   # the EQP step keeps every other bound: take it
            lam_a = np.zeros(A.shape[0])
            if a_free.shape[0]:
                lam_a[act_a] = np.linalg.lstsq(a_free.T, -(g_f + h_ff @ d_free), rcond=None)[0]
            lam_x = np.where(act_x, -(Hr @ step + gr + A.T @ lam_a), 0.0)
            # with more active rows than free variables (degenerate: the multipliers are not
            # unique) the least-squares ones may hold a bound from the wrong side, where the
            # QP's are right: then the QP's step stands. (Otherwise a wrong sign is the EQP's
            # news that a bound should go, which the next QP acts on.)
            degenerate = a_free.shape[0] > 0 and np.linalg.matrix_rank(a_free) < a_free.shape[0]
            if degenerate and _wrong_signs(step, lam_x, lam_a, A, box, rows):
                return None
            return step, lam_x, lam_a, (act_x, act_a, at_hi_a)
        t = max(t, 0.0)                # go to the first blocking bound, hold it, solve again
        cur = cur + t * delta
        hit_x, hit_a = t_x <= t + 1e-12, t_a <= t + 1e-12
        cur[hit_x] = np.where(delta[hit_x] > 0, hi_x[hit_x], lo_x[hit_x])
        at_hi_a = np.where(hit_a, a_delta > 0, at_hi_a)
        act_x, act_a = act_x | hit_x, act_a | hit_a
    return None


class _Condensed:
    """The partition of a transcription's variables and rows for condensing."""

    def __init__(self, tr):
        wi, gi = tr.w_layout.indices(), tr.g_layout.indices()
        self.D = np.concatenate([wi["X"][:, 1:].ravel(order="F"), wi["Z"].ravel(order="F")])
        self.I = np.setdiff1d(np.arange(tr.w_layout.size), self.D)
        self.R = np.concatenate([gi[name].ravel(order="F") for name in DYNAMIC_ROWS if name in gi])
        self.O = np.setdiff1d(np.arange(tr.g_layout.size), self.R)
        self.bounded_D = np.isfinite(tr.lbw[self.D]) | np.isfinite(tr.ubw[self.D])
        if self.D.size != self.R.size:
            raise ValueError(f"{self.R.size} dynamic rows for {self.D.size} dynamic variables")


@contextlib.contextmanager
def _silent_stdout():
    """Swallow stdout, Python's and the process's: qpOASES prints its licence banner each time
    a solver is constructed, whatever its ``printLevel`` (through CasADi's stream, which writes
    to Python's ``sys.stdout``, or to file descriptor 1)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(io.StringIO()):
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _condense(part, w, grad, g, jac, hess, tr):
    """The condensed QP at w: (LU of the dynamic rows' Jacobian block, Z and z_m with
    ``d = Z d_I + z_m``, the reduced Hessian Hr and gradient gr, the general rows A with their
    bounds `rows`, the bounds `box` of d_I, the other rows' Jacobian j_o), or None when that
    block is singular."""
    D, I, R, O, bD = part.D, part.I, part.R, part.O, part.bounded_D
    jac_rd = jac[np.ix_(R, D)]
    lu = sla.lu_factor(jac_rd, check_finite=False)
    if not np.all(np.isfinite(lu[0])) or np.min(np.abs(np.diag(lu[0]))) <= 1e-14 * np.abs(jac_rd).max():
        return None
    M, m = -sla.lu_solve(lu, jac[np.ix_(R, I)]), -sla.lu_solve(lu, g[R] - tr.lbg[R])
    Z = np.zeros((w.size, I.size))
    Z[D], Z[I, np.arange(I.size)] = M, 1.0
    z_m = np.zeros(w.size)
    z_m[D] = m
    Hr, gr = Z.T @ (hess @ Z), Z.T @ (grad + hess @ z_m)
    j_o = jac[O]
    A = np.vstack([M[bD], j_o @ Z])
    shift = np.concatenate([(w[D] + m)[bD], g[O] + j_o @ z_m])
    rows = (np.concatenate([tr.lbw[D][bD], tr.lbg[O]]) - shift,
            np.concatenate([tr.ubw[D][bD], tr.ubg[O]]) - shift)
    box = (tr.lbw[I] - w[I], tr.ubw[I] - w[I])
    return lu, Z, z_m, Hr, gr, A, rows, box, j_o


def reduced_hessian(tr, w, lam_g) -> np.ndarray:
    """The Hessian of the Lagrangian on the dynamics' null space at (w, lam_g): ``Z' H Z``,
    the QP's before clipping (a diagnostic: its inertia says how far from convex the QP is)."""
    part, derivatives, _ = _prepared(tr)
    _, grad, g, jac, hess = derivatives(np.asarray(w, float), np.asarray(lam_g, float))
    condensed = _condense(part, np.asarray(w, float), grad, g, jac, hess, tr)
    if condensed is None:
        raise ValueError("the dynamic rows' Jacobian block is singular")
    return condensed[3]


def _prepared(tr):
    """The partition, the derivative Functions and the QP solver of `tr`, built once per
    transcription."""
    key = ("sqp-prepared",)
    if key not in tr._solvers:
        part = _Condensed(tr)
        tr._solvers[key] = (part, _Derivatives(tr), _qp(part.I.size, int(part.bounded_D.sum()) + part.O.size))
    return tr._solvers[key]


def _qp(n, m):
    """qpOASES for the condensed QP: n variables, m rows."""
    with _silent_stdout():
        return ca.conic("sqp_qp", "qpoases", {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity.dense(m, n)},
                        {"printLevel": "none", "error_on_fail": False})


def options(ipopt: Optional[dict], sqp: Optional[dict]) -> dict:
    """The SQP's options: :data:`DEFAULTS`, the shared ones of `ipopt`, then `sqp`."""
    opts = dict(DEFAULTS)
    for key, value in (ipopt or {}).items():
        if key in OPTION_NAMES:
            opts[OPTION_NAMES[key]] = value
    unknown = set(sqp or {}) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"unknown sqp option(s) {sorted(unknown)}; known: {sorted(DEFAULTS)}")
    opts.update(sqp or {})
    return opts


def solve(tr, w0, lam_x0=None, lam_g0=None, ipopt=None, sqp=None, verbose=False, max_seconds=None):
    """Run the SQP on a transcription from an engine-layout start (multipliers zero if None).

    Returns
    -------
    result : dict or None
        ``{"x", "f", "lam_x", "lam_g"}`` in the engine's layout (None when no iterate exists).
    stats : dict
        ``iter_count``, ``return_status`` ("sqp: ..."), ``status`` (the engine's string),
        ``t_wall_total``, ``t_proc_total``, ``qp_solves``, ``qp_iterations`` (qpOASES's),
        ``eqp_steps`` (iterations whose step was the EQP's), ``kkt_residual`` and ``t_setup``
        (CPU seconds building the transcription's partition, derivatives and QP solver: 0 after
        its first SQP solve).
    seconds : float
    """
    opts = options(ipopt, sqp)
    start, cpu = time.perf_counter(), time.process_time()

    def stopped(reason, status, result=None, iterations=0, **extra):
        seconds = time.perf_counter() - start
        stats = {"return_status": f"sqp: {reason}", "status": status, "iter_count": iterations,
                 "t_wall_total": seconds, "t_proc_total": time.process_time() - cpu, **extra}
        return result, stats, seconds

    try:
        part, derivatives, qp = _prepared(tr)
    except ValueError as err:
        return stopped(f"unsupported structure: {err}", "failed")
    t_setup = time.process_time() - cpu
    lbw, ubw, lbg, ubg = tr.lbw, tr.ubw, tr.lbg, tr.ubg
    w = np.clip(np.asarray(w0, float), lbw, ubw)
    lam_x = np.zeros(w.size) if lam_x0 is None else np.asarray(lam_x0, float).copy()
    lam_g = np.zeros(lbg.size) if lam_g0 is None else np.asarray(lam_g0, float).copy()
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(lam_x)) and np.all(np.isfinite(lam_g))):
        return stopped("non-finite start", "failed")
    D, I, R, O, bD = part.D, part.I, part.R, part.O, part.bounded_D
    qp_solves, qp_iterations, eqp_steps, held = 0, 0, 0, None
    # one BLAS thread: the dense matrices are small (a hundred or so rows), and threaded BLAS
    # on them took 25 ms per iteration instead of 10 (N = 50, 2 cores)
    with interruptible(), threadpool_limits(limits=1, user_api="blas"):
        f, grad, g, jac, hess = derivatives(w, lam_g)
        residual0 = residual = kkt_residual(grad, jac, g, w, lam_g, lam_x, lbw, ubw, lbg, ubg)
        for iteration in range(int(opts["max_iter"]) + 1):
            result = {"x": w, "f": f, "lam_x": lam_x, "lam_g": lam_g}
            counts = {"qp_solves": qp_solves, "qp_iterations": qp_iterations, "eqp_steps": eqp_steps,
                      "kkt_residual": residual, "t_setup": t_setup}
            if verbose:
                print(f"sqp {iteration:3d}: f {f:.10g}, KKT residual {residual:.2e}")
            if residual <= opts["tol"]:
                return stopped("converged", "solved", result, iteration, **counts)
            if not np.isfinite(residual) or residual > opts["diverge"] * max(residual0, 1e-2):
                return stopped("diverged", "failed", result, iteration, **counts)
            if iteration == opts["max_iter"]:
                return stopped("iteration limit", "iteration_limit", result, iteration, **counts)
            if max_seconds is not None and time.perf_counter() - start > max_seconds:
                return stopped("time limit", "time_limit", result, iteration, **counts)
            # 2. condense: d_D = M d_I + m from the dynamic rows
            qp_data = _condense(part, w, grad, g, jac, hess, tr)
            if qp_data is None:
                return stopped("singular dynamic Jacobian", "failed", result, iteration, **counts)
            lu, Z, z_m, Hr, gr, A, rows, box, j_o = qp_data
            # 3./4. while the last EQP's active set held with multipliers of the right signs,
            # the EQP on it again, unless it crosses a bound or a sign turns: then the QP
            eqp = None
            if held is not None:
                eqp = _eqp(Hr, gr, A, box, rows, np.zeros(I.size), held, opts["clip"], 1)
                if eqp is not None and _wrong_signs(*eqp[:3], A, box, rows):
                    eqp = None
            if eqp is None:
                # 3. the active set from the convexified QP
                convex = _clipped(Hr, opts["clip"])
                out = qp(h=convex, g=gr, a=A, lba=rows[0], uba=rows[1], lbx=box[0], ubx=box[1])
                qp_stats = qp.stats()
                qp_solves += 1
                qp_iterations += int(qp_stats.get("iter_count", 0) or 0)
                if not qp_stats["success"]:
                    return stopped(f"QP failed ({qp_stats['return_status']})", "failed", result,
                                   iteration, **counts)
                d, mult_x, mult_a = (np.asarray(out[k].full()).ravel() for k in ("x", "lam_x", "lam_a"))
                # 4. the EQP step on it with the exact reduced Hessian
                if opts["eqp"]:
                    eqp = _eqp(Hr, gr, A, box, rows, d, _active(d, A, box, rows), opts["clip"],
                               int(opts["inner"]))
            held = None
            if eqp is not None:
                d, mult_x, mult_a, active = eqp
                eqp_steps += 1
                held = None if _wrong_signs(d, mult_x, mult_a, A, box, rows) else active
            # 5. full step and multipliers
            dw = Z @ d + z_m
            z_D = np.zeros(D.size)
            z_D[bD] = mult_a[:int(bD.sum())]
            lam_o = mult_a[int(bD.sum()):]
            new_x = np.zeros(w.size)
            new_x[I], new_x[D] = mult_x, z_D
            new_g = np.zeros(lbg.size)
            new_g[O] = lam_o
            new_g[R] = -sla.lu_solve(lu, (grad + hess @ dw)[D] + z_D + j_o[:, D].T @ lam_o, trans=1)
            w, lam_x, lam_g = np.clip(w + dw, lbw, ubw), new_x, new_g
            f, grad, g, jac, hess = derivatives(w, lam_g)
            residual = kkt_residual(grad, jac, g, w, lam_g, lam_x, lbw, ubw, lbg, ubg)
    raise AssertionError("unreachable")
