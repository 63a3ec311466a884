"""IPOPT (CasADi's ``nlpsol``) on the transcription's own NLP, with its structured derivatives."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Tuple

import casadi as ca
import numpy as np

from ..derivatives.scaling import auto_scaling, scaled_problem
from ..interrupt import interruptible
from .base import NLPSolver, RawResult, Start

__all__ = ["Ipopt", "IpoptState", "nlpsol", "QUIET", "LINEAR_SOLVER", "WARM_START"]

#: Defaults that keep IPOPT silent (overridden by ``verbose`` or user options).
QUIET = {"print_level": 0, "sb": "yes"}
#: Linear-solver defaults (overridden by user options). MUMPS's default column permutation
#: (ICNTL(6) = 7, automatic: here the weighted matching 5) and its scaling are computed from the
#: VALUES of the first KKT matrix, in the symbolic analysis that IPOPT does once and reuses for
#: every later factorization. At a guess where structurally nonzero derivatives vanish (a control
#: at 0 entering through sin u, a state at 0 entering through x * tf) that matching is degenerate;
#: MUMPS then reports every later KKT matrix "singular" (INFO(1) = -10, after growing its
#: workspace: INFO(1) = -9) whatever regularization IPOPT adds, and IPOPT ends in
#: "Restoration_Failed" after one iteration. Without the value-based permutation the
#: factorization only depends on the sparsity, and scaling is recomputed per factorization.
LINEAR_SOLVER = {"mumps_permuting_scaling": 0}
#: IPOPT options for a warm start from a solution on the same grid (primal point and
#: multipliers). The barrier starts at 1e-5 with the point and multipliers pushed 1e-6 inside
#: their bounds, and mu is then chosen adaptively (Mehrotra's probing): a neighbour's active
#: set is not this problem's, and a fixed tiny barrier (mu_init 1e-9, pushes 1e-9, the former
#: setting) makes the interior point crawl along the bounds where it changes. On the 21-point
#: Gamma sweep of transfer-circle (N = 50, one RK4 step, each point from the previous solution,
#: ``python benchmarks/fatrop_split.py --intervals --sweep 21``): 23.6 iterations per warm point
#: (median 18) today; an earlier session recorded 14.8 against 19.4 with the former setting and
#: 30.6 from the primal point alone, which no longer reproduces (23.4 at f072cde).
WARM_START = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-6,
    "warm_start_bound_frac": 1e-6,
    "warm_start_slack_bound_push": 1e-6,
    "warm_start_slack_bound_frac": 1e-6,
    "warm_start_mult_bound_push": 1e-6,
    "mu_init": 1e-5,
    "mu_strategy": "adaptive",
}


@dataclass
class IpoptState:
    """IPOPT's state on one transcription: its ``nlpsol`` Functions, one per set of options
    (IPOPT's options, verbosity and scaling are fixed when the Function is made)."""

    functions: Dict[str, ca.Function] = field(default_factory=dict)

    def function(self, tr, ipopt: Mapping[str, object], verbose: bool = False,
                 scale: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> ca.Function:
        """The IPOPT Function of `tr` for these options (made once, then kept).

        Parameters
        ----------
        tr : Transcription
        ipopt : mapping
            IPOPT's own options, as passed to IPOPT.
        verbose : bool
            CasADi's timing print and evaluation warnings.
        scale : (ndarray, ndarray), optional
            Variable and constraint scales ``(d, e)`` (:mod:`ocp.derivatives.scaling`).

        Returns
        -------
        casadi.Function
            CasADi's ``nlpsol`` with IPOPT, on the transcription's structured derivatives
            when it has them.
        """
        ipopt = dict(ipopt)
        key = repr((sorted(ipopt.items()), bool(verbose),
                    None if scale is None else (scale[0].tobytes(), scale[1].tobytes())))
        if key not in self.functions:
            opts = {"ipopt": ipopt, "print_time": bool(verbose), "record_time": True,
                    "error_on_fail": False, "show_eval_warnings": bool(verbose)}
            structured = tr.structured_derivatives()
            if structured is not None:
                exact = ipopt.get("hessian_approximation", "exact") == "exact"
                opts.update(structured.options(exact))
            nlp = tr.nlp
            if scale is not None:
                nlp, opts = scaled_problem(tr.nlp, opts, *scale)
            self.functions[key] = ca.nlpsol(tr.name.replace("-", "_") + "_nlp", "ipopt", nlp, opts)
        return self.functions[key]


def nlpsol(tr, ipopt: Optional[Mapping[str, object]] = None, verbose: bool = False) -> ca.Function:
    """The IPOPT Function of a transcription for IPOPT options `ipopt` (kept in the
    transcription's IPOPT state): e.g. to time building it, or to evaluate its derivative
    Functions (``get_function("nlp_hess_l")``).

    Parameters
    ----------
    tr : Transcription
    ipopt : mapping, optional
        IPOPT's options, as given (none of the engine's defaults are added).
    verbose : bool

    Returns
    -------
    casadi.Function
    """
    return tr.prepared(Ipopt.name).function(tr, ipopt or {}, verbose)


class Ipopt(NLPSolver):
    """IPOPT on the transcription's NLP (the default solver).

    Options: the engine's defaults (:data:`QUIET` unless verbose, :data:`LINEAR_SOLVER`,
    :data:`WARM_START` for a primal-dual start, ``max_wall_time`` from ``max_seconds``) under
    ``SolverOptions.ipopt``. Derivatives: the transcription's structured ones when it has
    them, else CasADi's AD. ``scaling`` scales variables and rows
    (:func:`ocp.derivatives.scaling.auto_scaling`); the result comes back unscaled.
    """

    name = "ipopt"

    def prepare(self, tr) -> IpoptState:
        return IpoptState()

    def solve(self, state: IpoptState, tr, start: Start, options) -> RawResult:
        w0 = start.w0
        ipopt = dict(LINEAR_SOLVER) if options.verbose else {**QUIET, **LINEAR_SOLVER}
        if start.warm:
            ipopt.update(WARM_START)
        if options.max_seconds is not None:
            ipopt["max_wall_time"] = float(options.max_seconds)
        ipopt.update(options.ipopt)
        scaling = options.scaling
        d, e = auto_scaling(tr, w0) if scaling else (np.ones(w0.size), np.ones(tr.lbg.size))
        tic = time.perf_counter()
        solver = state.function(tr, ipopt, options.verbose, (d, e) if scaling else None)
        built = time.perf_counter() - tic
        args = dict(x0=w0 / d, p=tr.problem.p, lbx=tr.lbw / d, ubx=tr.ubw / d,
                    lbg=tr.lbg / e, ubg=tr.ubg / e)
        if start.warm:
            args.update(lam_x0=np.asarray(start.lam_x0) * d, lam_g0=np.asarray(start.lam_g0) * e)
        tic = time.perf_counter()
        try:
            with interruptible():         # Ctrl-C stops IPOPT and raises here, not swallowed
                out = solver(**args)
            stats = solver.stats()
        except RuntimeError as err:  # evaluation errors etc.: a failed result, not an exception
            return RawResult.failed({"return_status": f"exception: {err}"},
                                    time.perf_counter() - tic, built)
        seconds = time.perf_counter() - tic
        # back to the user's units: w = d w~, lam = lam~ / scale (d = e = 1 unscaled)
        x, lam_x, lam_g = (np.array(out[k]).ravel() for k in ("x", "lam_x", "lam_g"))
        if scaling:
            x, lam_x, lam_g = x * d, lam_x / d, lam_g / e
        return RawResult(x, float(out["f"]), lam_x, lam_g, stats, seconds, built)
