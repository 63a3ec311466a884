"""The fatrop backend: a transcription's NLP laid out stage by stage for a Riccati solver.

fatrop (an interior-point method for optimal control shipped in CasADi's wheels) factorizes
the KKT system stage by stage, which needs the NLP in its own layout, given explicitly
(``structure_detection = "manual"`` with ``nx``, ``nu``, ``ng`` per stage):

* variables stage by stage, ``s_0, c_0, s_1, c_1, ..., s_{N-1}, c_{N-1}, s_N`` with the
  stage states ``s_k = (x_k, tf_k)`` and the stage controls ``c_k = (u_k, z_k)``: the
  internal (collocation) states ``z_k`` of interval k belong to its stage, and the final
  time is carried as a constant state (``tf_{k+1} = tf_k``), since fatrop rejects a
  variable that couples every stage;
* constraints stage by stage, each stage's gap-closing first and written
  ``s_{k+1} - F_k(s_k, c_k) = 0`` (fatrop requires the identity on the next state: the
  engine's defect ``F_k - x_{k+1}`` negated), then the stage's own constraints
  (collocation equations, path constraints; boundary conditions on ``x_0`` at stage 0);
  stage N holds the path constraints at the last node and the boundary conditions on
  ``x_N``.

fatrop's derivatives are the transcription's interval derivatives (:mod:`ocp.derivatives.structured`)
scattered into the stage layout (:mod:`ocp.derivatives.stage`, :data:`DERIVATIVES`).
The interval kernel is the transcription's own (mapped with ``Function.map``); results are
mapped back to the engine's layout (:class:`~ocp.layout.Layout`), so the
:class:`~ocp.solution.Solution` (costates from the continuity multipliers, verification,
refinement, warm start) is the same as IPOPT's.
"""

from __future__ import annotations

import hashlib
import time
import warnings
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional

import casadi as ca
import numpy as np

from ..derivatives import codegen
from ..derivatives.stage import stage_derivatives
from ..interrupt import interruptible
from .base import NLPSolver, RawResult, Start

__all__ = ["Fatrop", "FatropState", "StageNLP", "FATROP_STATUS", "fatrop_status",
           "UnsupportedStructure", "OPTION_NAMES", "DERIVATIVES"]

#: fatrop ``return_flag`` -> engine status (1 means "stopped"; see :func:`fatrop_status`).
FATROP_STATUS = {0: "solved"}

#: Options of the engine's ``ipopt`` dictionary that have a fatrop equivalent (others are
#: IPOPT's own and ignored here).
OPTION_NAMES = {"max_iter": "max_iter", "tol": "tol", "mu_init": "mu_init",
                "acceptable_tol": "tol_acceptable", "acceptable_iter": "acceptable_iter",
                "bound_push": "bound_push", "print_level": "print_level"}
#: fatrop's default iteration limit (IPOPT's 3000).
DEFAULT_MAX_ITER = 3000
#: fatrop options of a warm start (primal point of a solution on the same grid): start the
#: barrier small and keep the bounds' push small so the point is not moved off its arcs.
#: On the 21-point Gamma sweep (benchmarks/fatrop_split.py --sweep 21) mu_init 1e-4 took
#: 24.4 iterations per point, 1e-2 25.5, 1e-6 28.9, 1e-8 (bound_push 1e-10) 31.7.
WARM_START = {"mu_init": 1e-4, "bound_push": 1e-8}


#: How fatrop's derivatives may be formed (``SolverOptions.fatrop_derivatives``, the first the
#: default): "structured" (the interval's own Jacobian and Hessian scattered into the stage
#: layout, :mod:`ocp.derivatives.stage`) or "casadi" (CasADi's AD of the stage NLP's graph, over
#: the compiled kernel with its derivatives when compiled).
DERIVATIVES = ("structured", "casadi")


class UnsupportedStructure(ValueError):
    """The problem couples stages in a way fatrop's stage-wise layout cannot hold."""


def fatrop_status(return_flag: int, iterations: int, max_iter: int) -> str:
    """Map fatrop's result to an engine status string.

    fatrop returns 0 for a converged solve and a non-zero flag otherwise; a non-zero flag
    after ``max_iter`` iterations is the iteration limit, anything else "failed". (fatrop
    has no time limit: ``max_seconds`` is not enforced inside a fatrop run.)
    """
    if return_flag in FATROP_STATUS:
        return FATROP_STATUS[return_flag]
    return "iteration_limit" if iterations >= max_iter else "failed"


def _depends(fun: ca.Function, index: int, out) -> bool:
    sym = [ca.SX.sym(f"a{i}", fun.sparsity_in(i)) for i in range(fun.n_in())]
    expr = fun.call(sym)[0] if out is None else out(sym)
    return bool(expr.numel()) and ca.depends_on(expr, sym[index])


#: Bump when the generated kernel functions change (part of the compile cache key).
KERNEL_VERSION = "1"


def compiled_kernel(tr) -> Optional[ca.Function]:
    """The interval kernel compiled to C together with its derivatives, or None.

    CasADi's fatrop plugin differentiates the NLP itself (it takes no ``grad_f``, ``jac_g``
    or ``hess_lag``), so the derivatives are given to the kernel instead: one library holds
    the kernel, its Jacobian (``jac_<name>``), its reverse derivative (``adj1_<name>``) and
    that one's Jacobian (``jac_adj1_<name>``, the interval's Lagrangian Hessian). CasADi's
    external uses them for the mapped kernel's forward, reverse and second derivatives,
    one call per interval each, in place of AD with one direction per colour. Used when the
    transcription compiles (``compile=True``) and the kernel is SX; None otherwise or when
    no compiler works.
    """
    kernel = tr.kernel
    if not tr.compiled or not kernel.is_a("SXFunction"):
        return None
    fingerprint = "\n".join(["fatrop-kernel", KERNEL_VERSION, kernel.serialize()])
    name = "f" + hashlib.sha256(fingerprint.encode()).hexdigest()[:10] + "_kernel"
    derived = [f"adj1_{name}", f"jac_{name}", f"jac_adj1_{name}"]

    def sx(fun: ca.Function, new: str) -> ca.Function:
        args = fun.sx_in()
        return ca.Function(new, args, [ca.cse(out) for out in fun.call(args)],
                           fun.name_in(), fun.name_out())

    def build():
        base = sx(kernel, name)
        adj = base.reverse(1)
        return [base, sx(adj, derived[0]), sx(base.jacobian(), derived[1]),
                sx(adj.jacobian(), derived[2])]

    try:
        return codegen.compile_functions(fingerprint, build, [name], companions={name: derived},
                                         label=f"kernels for {tr.problem.dynamics.name()} with their "
                                               "derivatives (fatrop, CasADi AD)")[name]
    except codegen.CompileError as err:
        warnings.warn(f"fatrop: compiled kernel unavailable, using CasADi AD: {err}", stacklevel=3)
        return None


class StageNLP:
    """A transcription's NLP in fatrop's stage-wise layout, and the maps back.

    Parameters
    ----------
    transcription : Transcription
    derivatives : {"structured", "casadi"}, optional
        How fatrop's derivatives will be formed (:data:`DERIVATIVES`, default the first). With
        "structured" (when the stage
        derivatives apply, :attr:`structured`) the graph only gives values: its kernel is the
        transcription's own, compiled when it compiles, and nobody differentiates it; with
        "casadi" CasADi's AD differentiates this graph, over the kernel compiled with its own
        derivatives (:func:`compiled_kernel`) or the symbolic one.

    Attributes
    ----------
    nlp : dict
        ``{"x", "p", "f", "g"}`` in stage order.
    derivatives : str
    structured : bool
        True when :mod:`ocp.derivatives.stage` gives fatrop's derivatives (structured
        derivatives requested, the transcription has them, and the end-point terms use one copy
        of a free final time).
    nx, nu, ng : list of int
        Stage sizes, length N+1 (the structure handed to fatrop).
    w_index : ndarray of int
        Engine index of every stage variable (the final time once per stage).
    w_primary : ndarray of bool
        Stage variables read back into the engine's vector (the final time of stage 0).
    g_index, g_sign : ndarray
        Engine constraint row of every stage row (-1 for the final time's copies) and the
        sign relating them (-1 on the gap-closing rows).

    Raises
    ------
    UnsupportedStructure
        A boundary condition or Mayer term coupling ``x_0`` and ``x_N``, or a path
        constraint depending on the control (evaluated at the last node, which has none).
    """

    def __init__(self, transcription, derivatives: Optional[str] = None):
        tr = transcription
        pr, n = tr.problem, tr.intervals
        self.transcription = tr
        bnd_at_start = self._check(pr)
        self.derivatives = derivatives or DERIVATIVES[0]
        self.structured = (self.derivatives == "structured" and tr.local is not None
                           and not self.end_tf_mismatch)
        nx, nu, ntf = pr.nx, pr.nu, int(pr.free_time)
        nz = tr.w_layout.shapes["Z"][0]
        ns, nc = nx + ntf, nu + nz              # stage state and control sizes
        m = ns + nc
        nd = tr.g_layout.shapes["defect"][0]
        ngf, nr = pr.ng, pr.nr

        # ---- variables: W (m, N) stage columns [x; tf; u; z], then s_N
        w = ca.MX.sym("w", n * m + ns)
        W = ca.reshape(w[:n * m], m, n)
        S = ca.horzcat(W[:ns, :], w[n * m:])
        X, U, Z = S[:nx, :], W[ns:ns + nu, :], W[ns + nu:, :]
        TF = S[nx:, :] if ntf else ca.repmat(ca.MX(pr.tf), 1, n + 1)
        p = ca.MX.sym("p", pr.n_p)
        h = TF[:, :n] * ca.DM(tr.mesh.array).T
        # values only with the stage derivatives: the transcription's (compiled) interval kernel;
        # for CasADi's AD the symbolic kernel, or the compiled one that carries its own Jacobian
        # and Hessian (a compile of its own, as large as the interval Hessian's)
        kernel = tr.local.kernel if self.structured else (compiled_kernel(tr) or tr.kernel)
        defect, colloc, quad, path = kernel.map(n)(X[:, :n], X[:, 1:], U, h, p, Z)
        gap = ca.vertcat(-defect, S[nx:, 1:] - S[nx:, :n]) if ntf else -defect
        stages = ca.vertcat(gap, colloc, path)                       # (ns + ng_k, N)
        tf0, tfN = TF[0, 0], TF[0, n]
        # path at the last node: the control does not enter it (checked), give it zeros
        path_final = pr.path(X[:, n], ca.DM.zeros(nu), p)
        x0_terms = pr.boundary(X[:, 0], X[:, n], tf0, p) if (nr and bnd_at_start) else ca.MX(0, 1)
        xN_terms = pr.boundary(X[:, 0], X[:, n], tfN, p) if (nr and not bnd_at_start) else ca.MX(0, 1)
        g = ca.vertcat(stages[:, 0], x0_terms, ca.vec(stages[:, 1:]), path_final, xN_terms)
        mayer_tf = tf0 if self._mayer_at_start else tfN
        f = pr.mayer(X[:, 0], X[:, n], mayer_tf, p)
        f += ca.sum2(quad)
        self.nlp = {"x": w, "p": p, "f": ca.densify(f), "g": g}
        n_stage_g = stages.shape[0] - ns
        self.nx = [ns] * (n + 1)
        self.nu = [nc] * n + [0]
        self.ng = ([n_stage_g + (nr if bnd_at_start else 0)] + [n_stage_g] * (n - 1)
                   + [ngf + (0 if bnd_at_start else nr)])

        # ---- index maps (the same assembly applied to engine indices)
        wi = tr.w_layout.indices()
        tf_col = np.full((ntf, n + 1), wi["tf"][0, 0] if ntf else 0, int)
        Wi = np.vstack([wi["X"][:, :n], tf_col[:, :n], wi["U"], wi["Z"]])
        Si_N = np.concatenate([wi["X"][:, n], tf_col[:, n]])
        self.w_index = np.concatenate([Wi.ravel(order="F"), Si_N])
        primary = np.ones((m, n), bool)
        primary[nx:ns, 1:] = False
        self.w_primary = np.concatenate([primary.ravel(order="F"), np.r_[np.ones(nx, bool),
                                                                           np.zeros(ntf, bool)]])
        gi = tr.g_layout.indices()
        sign = np.ones((stages.shape[0], n))
        sign[:nd, :] = -1.0
        Gi = np.vstack([gi["defect"], np.full((ntf, n), -1, int), gi["collocation"], gi["path"]])
        bnd = gi["boundary"].ravel()
        self.g_index = np.concatenate([Gi[:, 0], bnd if bnd_at_start else [], Gi[:, 1:].ravel(order="F"),
                                       gi["path_final"].ravel(), [] if bnd_at_start else bnd]).astype(int)
        self.g_sign = np.concatenate([sign[:, 0], np.ones(nr if bnd_at_start else 0),
                                      sign[:, 1:].ravel(order="F"),
                                      np.ones(ngf + (0 if bnd_at_start else nr))])
        assert self.g_index.size == g.shape[0] == sum(self.nx[1:]) + sum(self.ng)
        self.g_mapped = self.g_index >= 0


    def _check(self, pr) -> bool:
        """Where the boundary conditions go (True: stage 0); raise if they cannot."""
        if pr.ng and _depends(pr.path, 1, None):
            raise UnsupportedStructure(
                "fatrop: a path constraint depends on the control; the last node has none")
        b0 = pr.nr and _depends(pr.boundary, 0, None)
        bN = pr.nr and (_depends(pr.boundary, 1, None))
        if b0 and bN:
            raise UnsupportedStructure("fatrop: a boundary condition couples x(0) and x(tf)")
        m0, mN = _depends(pr.mayer, 0, None), _depends(pr.mayer, 1, None)
        if m0 and mN:
            raise UnsupportedStructure("fatrop: the Mayer term couples x(0) and x(tf)")
        self._mayer_at_start = bool(m0)
        # the end-point terms' copy of the final time (the boundary's, else the Mayer term's)
        self.end_at_start = bool(b0) if pr.nr else bool(m0)
        self.end_tf_mismatch = bool(pr.free_time and pr.nr and bool(b0) != bool(m0))
        return bool(b0)

    # ------------------------------------------------------------ numbers
    def to_stage(self, w, lbw, ubw, lbg, ubg):
        """Engine-layout point and bounds -> stage layout (the final time bounded at stage 0)."""
        idx = self.w_index
        x0, lbx, ubx = w[idx], lbw[idx].copy(), ubw[idx].copy()
        copies = ~self.w_primary
        lbx[copies], ubx[copies] = -np.inf, np.inf
        rows = np.where(self.g_mapped, self.g_index, 0)
        lo, hi = lbg[rows], ubg[rows]
        neg = self.g_sign < 0
        lo, hi = np.where(neg, -hi, lo), np.where(neg, -lo, hi)
        lo[~self.g_mapped], hi[~self.g_mapped] = 0.0, 0.0
        return x0, lbx, ubx, lo, hi

    def to_engine(self, x, lam_x, lam_g, size_w, size_g):
        """Stage-layout solution and multipliers -> engine layout."""
        prim = self.w_primary
        w = np.zeros(size_w)
        lx = np.zeros(size_w)
        w[self.w_index[prim]] = x[prim]
        lx[self.w_index[prim]] = lam_x[prim]
        lg = np.zeros(size_g)
        mapped = self.g_mapped
        lg[self.g_index[mapped]] = self.g_sign[mapped] * lam_g[mapped]
        return w, lx, lg

    def lam_to_stage(self, lam_x, lam_g):
        """Engine multipliers -> stage layout (those of the final time's copies are zero)."""
        lx = np.where(self.w_primary, lam_x[self.w_index], 0.0)
        rows = np.where(self.g_mapped, self.g_index, 0)
        lg = np.where(self.g_mapped, self.g_sign * lam_g[rows], 0.0)
        return lx, lg


def fatrop_options(ipopt: Optional[Mapping[str, object]], fatrop: Optional[Mapping[str, object]],
                   verbose: bool, warm: bool) -> Dict[str, object]:
    """fatrop options from the engine's IPOPT options (translated) and fatrop's own."""
    opts: Dict[str, object] = {"print_level": 5 if verbose else 0, "max_iter": DEFAULT_MAX_ITER}
    if warm:
        opts.update(WARM_START)
    for key, value in (ipopt or {}).items():
        if key in OPTION_NAMES:
            opts[OPTION_NAMES[key]] = value
    opts.update(fatrop or {})
    return opts


@dataclass
class FatropState:
    """fatrop's state on one transcription: its stage NLP (for one derivatives mode at a
    time), that NLP's stage derivatives, and fatrop's Functions, one per set of options.

    Attributes
    ----------
    stage : StageNLP or None
        The stage NLP of the last mode asked for (None before the first solve).
    stage_derivatives : StageDerivatives or None
        Its derivatives from the interval's (:func:`ocp.derivatives.stage.stage_derivatives`;
        None with "casadi", or where they do not apply).
    functions : dict
        fatrop Functions by options and mode.
    """

    stage: Optional[StageNLP] = None
    stage_derivatives: Optional[object] = None
    functions: Dict[str, ca.Function] = field(default_factory=dict)

    def function(self, tr, options: Dict[str, object], verbose: bool, mode: str) -> ca.Function:
        """The fatrop Function of `tr` for fatrop options `options` and derivatives `mode`
        (made once, then kept; the stage NLP is rebuilt when the mode changes).

        Parameters
        ----------
        tr : Transcription
        options : dict
            fatrop's options (:func:`fatrop_options`).
        verbose : bool
        mode : {"structured", "casadi"}

        Returns
        -------
        casadi.Function

        Raises
        ------
        UnsupportedStructure
            When the problem has no stage-wise layout.
        """
        key = repr(("fatrop", sorted(options.items()), bool(verbose), mode))
        if key not in self.functions:
            if self.stage is None or self.stage.derivatives != mode:
                self.stage = StageNLP(tr, mode)
                self.stage_derivatives = stage_derivatives(self.stage) if mode == "structured" else None
            stage, nlp, extra = self.stage, self.stage.nlp, {}
            if self.stage_derivatives is not None:
                nlp, extra = self.stage_derivatives.nlp, {"calc_lam_p": False}
            opts = {**extra, "structure_detection": "manual", "N": tr.intervals,
                    "nx": stage.nx, "nu": stage.nu, "ng": stage.ng,
                    "fatrop": dict(options), "print_time": bool(verbose), "record_time": True,
                    "error_on_fail": False, "show_eval_warnings": bool(verbose)}
            # CasADi's fatrop plugin takes no grad_f / jac_g / hess_lag options: its derivatives
            # are CasADi's AD of the NLP it is given; "structured" gives it f and g through one
            # function whose derivatives are the interval's own (ocp.derivatives.stage), "casadi"
            # the stage graph itself (MX over the mapped kernel; expanding the whole NLP to SX
            # evaluates no faster and takes 12 s to build at N = 100)
            self.functions[key] = ca.nlpsol(tr.name.replace("-", "_") + "_fatrop", "fatrop", nlp, opts)
        return self.functions[key]


class Fatrop(NLPSolver):
    """fatrop on the transcription's NLP laid out stage by stage (see the module docstring).

    Options: ``SolverOptions.ipopt`` entries with a fatrop equivalent (:data:`OPTION_NAMES`)
    and ``SolverOptions.fatrop`` (fatrop's own, passed through); ``fatrop_derivatives`` picks
    how its derivatives are formed (:data:`DERIVATIVES`). Piecewise-constant controls only, and
    no scaling. fatrop has no time limit: ``max_seconds`` is not enforced inside a fatrop run.
    A result's ``stats["return_status"]`` is "fatrop: <flag> (...)" and ``stats["status"]``
    the engine's (:func:`fatrop_status`); a problem without a stage-wise layout
    (:class:`UnsupportedStructure`) is a failed result.
    """

    name = "fatrop"

    def check(self, options) -> None:
        if options.scaling:
            raise ValueError("SolverOptions.scaling: fatrop (nlp='fatrop') takes no scaling")

    def prepare(self, tr) -> FatropState:
        if tr.n_controls != 1:
            raise ValueError("nlp='fatrop' takes piecewise-constant controls (Discretization.controls "
                             "'constant')")
        return FatropState()

    def solve(self, state: FatropState, tr, start: Start, options) -> RawResult:
        fatrop = fatrop_options(options.ipopt, options.fatrop, options.verbose, start.warm)
        tic = time.perf_counter()
        try:
            solver = state.function(tr, fatrop, options.verbose, options.fatrop_derivatives)
        except UnsupportedStructure as err:
            return RawResult.failed({"return_status": str(err), "status": "failed"})
        built = time.perf_counter() - tic
        stage = state.stage
        if not np.all(np.isfinite(start.w0)):     # fatrop iterates on NaN values instead of stopping
            return RawResult.failed({"return_status": "fatrop: exception: non-finite start",
                                     "status": "failed"}, 0.0, built)
        x0, lbx, ubx, lbg, ubg = stage.to_stage(np.asarray(start.w0, float), tr.lbw, tr.ubw, tr.lbg, tr.ubg)
        args = dict(x0=x0, p=tr.problem.p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        if start.warm:
            args["lam_x0"], args["lam_g0"] = stage.lam_to_stage(np.asarray(start.lam_x0),
                                                                np.asarray(start.lam_g0))
        tic = time.perf_counter()
        try:
            with interruptible():             # Ctrl-C stops the solver and raises here
                out = solver(**args)
            stats = dict(solver.stats())
        except RuntimeError as err:        # fatrop raised (e.g. a singular start): a failed result
            seconds = time.perf_counter() - tic
            return RawResult.failed({"return_status": f"fatrop: exception: {str(err).splitlines()[-1]}",
                                     "status": "failed", "t_wall_total": seconds}, seconds, built)
        seconds = time.perf_counter() - tic
        flag = int(stats.get("return_status", -1))
        iterations = int(stats.get("iter_count", 0))
        stats["status"] = fatrop_status(flag, iterations, int(fatrop["max_iter"]))
        stats["return_status"] = f"fatrop: {flag} ({stats.get('unified_return_status', '')})"
        x = np.array(out["x"]).ravel()
        w, lam_x, lam_g = stage.to_engine(x, np.array(out["lam_x"]).ravel(), np.array(out["lam_g"]).ravel(),
                                          tr.w_layout.size, tr.g_layout.size)
        return RawResult(w, float(out["f"]), lam_x, lam_g, stats, seconds, built)
