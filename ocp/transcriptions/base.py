"""Base class of the transcriptions: variables, bounds, guesses, NLP, solution.

A subclass supplies one thing, the interval kernel (plus how to read its
internal states back): a casadi.Function

    (x_k, x_{k+1}, u_k, h_k, p, z_k) -> (defect, collocation, quadrature, path)

with ``defect`` the continuity residual (nx), ``collocation`` the extra
equations of the internal states ``z_k`` (empty for shooting), ``quadrature``
the Lagrange integral over the interval and ``path`` the path constraints at
the interval's points. The base class maps it over the grid with
``Function.map(N)``; there is no Python loop over intervals.

Decision vector (see :class:`~ocp.layout.Layout`): ``X`` (nx, N+1) node states,
``Z`` (nx*n_inner, N) internal states, ``U`` (nu, N) controls, ``tf`` (0 or 1).
Constraint vector: ``defect`` (nx, N), ``collocation`` (nx*n_inner, N),
``path`` (ng*n_points, N), ``path_final`` (ng, 1) at the last node,
``boundary`` (nr, 1).
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import replace
from typing import Dict, Optional, Tuple

import casadi as ca
import numpy as np

from ..derivatives.scaling import auto_scaling, scaled_problem
from ..derivatives.structured import StructuredDerivatives, local_derivatives
from ..guess import Guess, linear_guess
from ..interrupt import interruptible
from ..layout import Layout
from ..mesh import Mesh
from ..solution import Solution, map_status, status_message
from ..solvers import fatrop as fatrop_backend
from ..verify import verify as verify_solution

__all__ = ["Transcription", "DERIVATIVES", "NLP_SOLVERS", "default_compile", "compile_setting"]

#: How IPOPT's derivatives are formed: from the interval's own derivatives ("structured",
#: see :mod:`ocp.derivatives.structured`) or by CasADi's AD of the whole NLP ("casadi").
DERIVATIVES = ("structured", "casadi")
#: NLP solvers of :meth:`Transcription.solve`: IPOPT on the engine's layout, or fatrop on the
#: same NLP laid out stage by stage (:mod:`ocp.solvers.fatrop`).
NLP_SOLVERS = ("ipopt", "fatrop")


def compile_setting() -> Optional[bool]:
    """``$OCP_COMPILE``: True for 1/true/yes/on, False for 0/false/no/off, None when unset or
    anything else (the caller's default)."""
    value = os.environ.get("OCP_COMPILE", "").strip().lower()
    return True if value in ("1", "true", "yes", "on") else False if value in ("0", "false", "no", "off") else None


def default_compile() -> bool:
    """Compile kernels unless told otherwise? ``$OCP_COMPILE`` (1/yes/on), default off."""
    return compile_setting() is True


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


class Transcription:
    """Direct transcription of an :class:`~ocp.problem.OCP` into an IPOPT NLP.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
        Mesh, or a number of uniform intervals.
    expand : bool
        Expand the interval kernel to SX before mapping (faster evaluation;
        set False for models with nodes that cannot be expanded).
    derivatives : {"structured", "casadi"}
        "structured" (default): IPOPT gets the NLP's gradient, Jacobian and Hessian
        assembled from ONE interval's symbolic derivatives (:mod:`ocp.derivatives.structured`);
        "casadi": CasADi's AD of the whole NLP. Both are exact. "structured" falls back to
        "casadi" (with a warning) when the kernel cannot be written in SX.
    compile : bool, optional
        Compile the interval kernel and its derivatives to C, cached on disk
        (:mod:`ocp.derivatives.codegen`); falls back to pure CasADi when no compiler works.
        Default: ``$OCP_COMPILE``, else off. Needs ``derivatives="structured"``.
    threads : int
        Threads evaluating the mapped interval functions (structured derivatives only).

    Attributes
    ----------
    kernel : casadi.Function
        The interval kernel (expanded if requested).
    w_layout, g_layout : Layout
        Decision and constraint vector layouts.
    nlp : dict
        ``{"x", "p", "f", "g"}`` symbolic NLP.
    build_seconds : float
        Time spent building the NLP (plus solver creation, added per solve).
    derivatives : str
        The derivatives in use ("casadi" after a fallback).
    compiled : bool
        True when the interval functions run as compiled C.

    Notes
    -----
    Subclasses set `name`, `option_names`, `n_inner` and implement
    :meth:`interval_kernel`, :meth:`inner_fractions`, :meth:`dense_state`
    and :meth:`costate_points`.
    """

    name = ""
    option_names: Tuple[str, ...] = ()
    n_inner = 0
    #: Control values per interval (1: piecewise constant; the U block has nu * n_controls rows).
    n_controls = 1

    def __init__(self, problem, mesh, expand: bool = True, derivatives: str = "structured",
                 compile: Optional[bool] = None, threads: int = 1):
        start = time.perf_counter()
        if derivatives not in DERIVATIVES:
            raise ValueError(f"derivatives must be one of {DERIVATIVES}, got {derivatives!r}")
        if int(threads) != threads or threads < 1:
            raise ValueError(f"threads must be a positive integer, got {threads}")
        self.problem = problem
        self.mesh = Mesh.coerce(mesh)
        self.expand = bool(expand)
        self.derivatives = derivatives
        self.threads = int(threads)
        kernel = self.interval_kernel()
        self.kernel = kernel.expand() if self.expand else kernel
        self.local = None
        if derivatives == "structured":
            try:
                self.local = local_derivatives(self, default_compile() if compile is None else compile)
            except RuntimeError as err:   # e.g. a kernel with nodes that have no SX form
                warnings.warn(f"structured derivatives unavailable, using CasADi AD: {err}",
                              stacklevel=2)
                self.derivatives = "casadi"
        self.compiled = bool(self.local is not None and self.local.compiled)
        self._structured: Optional[StructuredDerivatives] = None
        self._build_layouts()
        self._build_nlp()
        self._build_bounds()
        # solvers and backends' prepared pieces (IPOPT by options, fatrop, the SQP's QP), by key
        self._solvers: Dict[object, object] = {}
        self._hamiltonian_function: Optional[ca.Function] = None
        self.build_seconds = time.perf_counter() - start

    # ----------------------------------------------------------------- hooks
    def interval_kernel(self) -> ca.Function:
        """Return the interval kernel (see module docstring)."""
        raise NotImplementedError

    def inner_fractions(self) -> np.ndarray:
        """Positions in [0, 1] of the internal states within an interval, shape (n_inner,)."""
        return np.zeros(0)

    def control_fractions(self) -> np.ndarray:
        """Positions in [0, 1] of an interval's control values, shape (n_controls,)."""
        return np.array([0.5])

    def final_control_matrix(self) -> np.ndarray:
        """(nu, nu * n_controls): the control at tf from the last interval's U column
        (identity for piecewise-constant controls)."""
        return np.eye(self.problem.nu)

    def control_link(self) -> Optional[ca.Function]:
        """``link(u, u_next) -> r``, LINEAR in its inputs, between the U columns of
        neighbouring intervals (``r = 0`` at every inner node, e.g. control continuity), or
        None. Mapped over the N - 1 inner nodes; its constant Jacobian enters the structured
        derivatives and its Hessian is zero."""
        return None

    def interval_controls(self, values: Dict[str, np.ndarray], t: np.ndarray) -> np.ndarray:
        """One control per interval for ``Solution.u`` (N, nu): the constant value, or a
        subclass's value at the interval's middle."""
        return values["U"].T.copy()

    def dense_control(self, values: Dict[str, np.ndarray], t: np.ndarray):
        """``control(times) -> (len(times), nu)`` when controls are not piecewise constant."""
        return None

    def dense_state(self, values: Dict[str, np.ndarray], t: np.ndarray):
        """Return a callable ``state(times) -> (len(times), nx)`` for the solution."""
        raise NotImplementedError

    def costate_points(self, values, multipliers, t):
        """Return ``(times, x, u, lam)`` where the Hamiltonian is evaluated."""
        raise NotImplementedError

    @property
    def options(self) -> Dict[str, object]:
        """Transcription settings (for reports and the grid signature)."""
        return {key: getattr(self, key) for key in self.option_names}

    # ------------------------------------------------------------ structure
    @property
    def intervals(self) -> int:
        return self.mesh.intervals

    @property
    def signature(self) -> tuple:
        """Identifies the grid; a warm start with multipliers requires equality."""
        return (self.name, tuple(sorted(self.options.items())), self.mesh.fractions,
                self.w_layout.size, self.g_layout.size)

    def _build_layouts(self):
        pr, n = self.problem, self.intervals
        self.w_layout = Layout("w", [
            ("X", (pr.nx, n + 1)),
            ("Z", (pr.nx * self.n_inner, n)),
            ("U", (pr.nu * self.n_controls, n)),
            ("tf", (1 if pr.free_time else 0, 1)),
        ])
        self.link = self.control_link()
        n_link = 0 if self.link is None else self.link.size1_out(0)
        self.g_layout = Layout("g", [
            ("defect", (self.kernel.size1_out(0), n)),
            ("collocation", (self.kernel.size1_out(1), n)),
            ("path", (self.kernel.size1_out(3), n)),
            ("path_final", (pr.ng, 1)),
            ("boundary", (pr.nr, 1)),
            ("link", (n_link, n - 1)),
        ])

    def _build_nlp(self):
        pr, n = self.problem, self.intervals
        w = ca.MX.sym("w", self.w_layout.size)
        p = ca.MX.sym("p", pr.n_p)
        X, Z, U, T = self.w_layout.unpack(w)
        tf = T if pr.free_time else ca.MX(pr.tf)
        h = tf * ca.DM(self.mesh.array).T
        kernel = self.kernel if self.local is None else self.local.kernel
        defect, colloc, quad, path = kernel.map(n)(X[:, :n], X[:, 1:], U, h, p, Z)
        x0, xf = X[:, 0], X[:, n]
        objective = pr.mayer(x0, xf, tf, p)
        if self.local is None or self.local.has_quad:
            objective += ca.sum2(quad)
        objective = ca.densify(objective)
        u_final = ca.mtimes(ca.DM(self.final_control_matrix()), U[:, n - 1])
        g = self.g_layout.pack(defect, colloc, path, pr.path(xf, u_final, p),
                               pr.boundary(x0, xf, tf, p), self.linked(U))
        self.nlp = {"x": w, "p": p, "f": objective, "g": g}

    def linked(self, U):
        """The link residuals of the U block, (n_link, N - 1), mapped over the inner nodes."""
        rows, cols = self.g_layout.shapes["link"]
        if rows == 0 or cols == 0:
            return ca.MX(rows, cols)
        return self.link.map(cols)(U[:, :cols], U[:, 1:])

    def _build_bounds(self):
        pr, n = self.problem, self.intervals

        def pack_w(x_b, x0_b, xf_b, u_b, tf_b):
            X = np.tile(x_b[:, None], (1, n + 1))
            X[:, 0], X[:, n] = x0_b, xf_b
            return self.w_layout.pack_num(X=X, Z=np.tile(x_b[:, None], (self.n_inner, n)),
                                          U=np.tile(u_b[:, None], (self.n_controls, n)), tf=tf_b)

        (x0_lo, x0_hi), (xf_lo, xf_hi) = pr.x0_bounds(), pr.xf_bounds()
        self.lbw = pack_w(pr.x_lb, x0_lo, xf_lo, pr.u_lb, pr.tf_bounds[0])
        self.ubw = pack_w(pr.x_ub, x0_hi, xf_hi, pr.u_ub, pr.tf_bounds[1])
        n_points = self.g_layout.shapes["path"][0] // max(pr.ng, 1)

        def pack_g(g_b, r_b):
            return self.g_layout.pack_num(defect=0.0, collocation=0.0,
                                          path=np.tile(g_b[:, None], (n_points, n)),
                                          path_final=g_b[:, None], boundary=r_b[:, None])

        self.lbg, self.ubg = pack_g(pr.g_lb, pr.r_lb), pack_g(pr.g_ub, pr.r_ub)

    # ---------------------------------------------------------------- guess
    def initial_point(self, guess: Optional[Guess] = None):
        """Sample a guess on this grid.

        Parameters
        ----------
        guess : Guess, optional
            Default: :func:`~ocp.guess.linear_guess`.

        Returns
        -------
        w0 : ndarray
            Initial decision vector, clipped to the bounds.
        lam_x0, lam_g0 : ndarray or None
            Multipliers when `guess` comes from a solution on the same grid
            (then `w0` is that solution's point).
        """
        pr = self.problem
        guess = linear_guess(pr) if guess is None else guess
        if guess.w is not None and guess.signature == self.signature:
            return np.asarray(guess.w, float), guess.lam_x, guess.lam_g
        tf = float(np.clip(guess.tf, *pr.tf_bounds)) if pr.free_time else pr.tf
        nodes = tf * self.mesh.nodes
        h = tf * self.mesh.array
        inner = nodes[:-1, None] + h[:, None] * self.inner_fractions()[None, :]
        at = (nodes[:-1, None] + h[:, None] * self.control_fractions()[None, :]).ravel()
        z = (guess.state(inner.ravel()).reshape(self.intervals, self.n_inner * pr.nx)
             if self.n_inner else np.zeros((self.intervals, 0)))
        w0 = self.w_layout.pack_num(
            X=guess.state(nodes).T, Z=z.T, U=guess.control(at).reshape(self.intervals, self.n_controls * pr.nu).T,
            tf=tf)
        return np.clip(w0, self.lbw, self.ubw), None, None

    # ---------------------------------------------------------------- solve
    def structured_derivatives(self) -> Optional[StructuredDerivatives]:
        """The NLP's derivative Functions assembled from one interval's (None: CasADi's AD)."""
        if self.local is not None and self._structured is None:
            self._structured = StructuredDerivatives(self, self.local, self.threads)
        return self._structured

    def solver(self, ipopt: Optional[dict] = None, verbose: bool = False,
               scale: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> ca.Function:
        """The IPOPT solver for the given options (cached; creation counts as build time).

        `scale`: ``(d, e)`` variable and constraint scales (:mod:`ocp.derivatives.scaling`), or None.
        """
        ipopt = dict(ipopt or {})
        key = repr((sorted(ipopt.items()), bool(verbose),
                    None if scale is None else (scale[0].tobytes(), scale[1].tobytes())))
        if key not in self._solvers:
            start = time.perf_counter()
            opts = {"ipopt": ipopt, "print_time": bool(verbose), "record_time": True,
                    "error_on_fail": False, "show_eval_warnings": bool(verbose)}
            structured = self.structured_derivatives()
            if structured is not None:
                exact = ipopt.get("hessian_approximation", "exact") == "exact"
                opts.update(structured.options(exact))
            nlp = self.nlp
            if scale is not None:
                nlp, opts = scaled_problem(self.nlp, opts, *scale)
            self._solvers[key] = ca.nlpsol(self.name.replace("-", "_") + "_nlp", "ipopt", nlp, opts)
            self.build_seconds += time.perf_counter() - start
        return self._solvers[key]

    def solve(self, guess: Optional[Guess] = None, ipopt: Optional[dict] = None,
              verbose: bool = False, max_seconds: Optional[float] = None,
              verify: bool = True, nlp: str = "ipopt", fatrop: Optional[dict] = None,
              scaling: bool = False) -> Solution:
        """Solve the NLP with IPOPT (default) or fatrop.

        Parameters
        ----------
        guess : Guess, optional
            Initial guess (default linear). A guess from a solution on the
            same grid triggers an IPOPT warm start with its multipliers.
        ipopt : dict, optional
            IPOPT options, passed through (override the defaults).
        verbose : bool
            Let IPOPT print (default silent).
        max_seconds : float, optional
            Wall-time limit (IPOPT ``max_wall_time``).
        verify : bool
            Re-simulate the solution independently (:func:`ocp.verify.verify`).
        nlp : {"ipopt", "fatrop"}
            The NLP solver (:data:`NLP_SOLVERS`); "fatrop" solves the same NLP laid out
            stage by stage (:mod:`ocp.solvers.fatrop`), translating the `ipopt` options it shares
            (``max_iter``, ``tol``, ...).
        fatrop : dict, optional
            fatrop's own options, passed through (with ``nlp="fatrop"``). fatrop has no
            time limit: `max_seconds` applies to IPOPT only.
        scaling : bool
            Scale variables and defect rows from the bounds and the initial point
            (:mod:`ocp.derivatives.scaling`; IPOPT only); the solution is returned unscaled.

        Returns
        -------
        Solution
            Never raises for a failed solve; see ``Solution.status``.
        """
        if nlp not in NLP_SOLVERS:
            raise ValueError(f"nlp must be one of {NLP_SOLVERS}, got {nlp!r}")
        if nlp == "fatrop" and (self.n_controls != 1 or scaling):
            raise ValueError("nlp='fatrop' takes piecewise-constant controls and no scaling")
        w0, lam_x0, lam_g0 = self.initial_point(guess)
        if nlp == "fatrop":                 # the stage-wise layout and its maps: ocp.solvers.fatrop
            result, stats, seconds = fatrop_backend.solve(self, w0, lam_x0, lam_g0, ipopt, fatrop,
                                                          verbose, max_seconds)
            return self._finish(self._make_solution(result, stats, w0, seconds), verify)
        warm = lam_x0 is not None and lam_g0 is not None
        options = dict(LINEAR_SOLVER) if verbose else {**QUIET, **LINEAR_SOLVER}
        if warm:
            options.update(WARM_START)
        if max_seconds is not None:
            options["max_wall_time"] = float(max_seconds)
        options.update(ipopt or {})
        d, e = auto_scaling(self, w0) if scaling else (np.ones(w0.size), np.ones(self.lbg.size))
        solver = self.solver(options, verbose, (d, e) if scaling else None)
        args = dict(x0=w0 / d, p=self.problem.p, lbx=self.lbw / d, ubx=self.ubw / d,
                    lbg=self.lbg / e, ubg=self.ubg / e)
        if warm:
            args.update(lam_x0=np.asarray(lam_x0) * d, lam_g0=np.asarray(lam_g0) * e)
        start = time.perf_counter()
        try:
            with interruptible():         # Ctrl-C stops IPOPT and raises here, not swallowed
                result = solver(**args)
            stats = solver.stats()
            if scaling:     # back to the user's units: w = d w~, lam = lam~ / scale
                result = {"x": np.array(result["x"]).ravel() * d, "f": result["f"],
                          "lam_x": np.array(result["lam_x"]).ravel() / d,
                          "lam_g": np.array(result["lam_g"]).ravel() / e}
        except RuntimeError as err:  # evaluation errors etc.: a failed Solution, not an exception
            result, stats = None, {"return_status": f"exception: {err}"}
        seconds = time.perf_counter() - start
        return self._finish(self._make_solution(result, stats, w0, seconds), verify)

    def revive(self, solution: Solution) -> Solution:
        """`solution`, made on this very grid, with this transcription's dense state and control
        attached again (they hold CasADi objects and are dropped when a solution crosses a
        process boundary, see :class:`ocp.search.runs.Run`)."""
        if solution.signature != self.signature:
            raise ValueError("revive: the solution was made on another grid or transcription")
        values = self.w_layout.unpack_num(np.asarray(solution.w, float))
        return replace(solution, dense=self.dense_state(values, solution.t),
                       dense_control=self.dense_control(values, solution.t))

    def _finish(self, solution: Solution, verify: bool) -> Solution:
        if verify:
            solution.verification = verify_solution(self.problem, solution)
        return solution

    # ------------------------------------------------------------- results
    def _make_solution(self, result, stats, w0, seconds) -> Solution:
        pr = self.problem
        if result is None:
            w = w0
            lam_x, lam_g = np.zeros(self.w_layout.size), np.zeros(self.g_layout.size)
            objective = float("nan")
        else:
            w = np.array(result["x"]).ravel()
            lam_x, lam_g = np.array(result["lam_x"]).ravel(), np.array(result["lam_g"]).ravel()
            objective = float(result["f"])
        values = self.w_layout.unpack_num(w)
        multipliers = self.g_layout.unpack_num(lam_g)
        tf = float(values["tf"][0, 0]) if pr.free_time else pr.tf
        t = tf * self.mesh.nodes
        status = stats.get("status") or map_status(stats.get("return_status", ""))
        if status not in ("solved", "acceptable"):     # e.g. CasADi reports 0.0 after an exception
            objective = float("nan")
        ct, cx, cu, clam = self.costate_points(values, multipliers, t)
        hamiltonian, hamiltonian_u = self._hamiltonian(cx, cu, clam)
        t_wall = {k: float(v) for k, v in stats.items() if k.startswith("t_wall_")}
        solve_stats = {
            "iterations": int(stats.get("iter_count", 0)),
            "t_build": self.build_seconds,
            "t_solve": t_wall.get("t_wall_total", seconds),
            "t_eval": sum(v for k, v in t_wall.items() if k.startswith("t_wall_nlp_")),
            "t_wall": t_wall,
            # CPU time of this process (a loaded machine inflates wall, not these)
            "t_proc": {k: float(v) for k, v in stats.items() if k.startswith("t_proc_")},
            "compiled": self.compiled,
            # iterations where IPOPT had to regularize the Hessian (inertia correction): each
            # costs at least one extra factorization of the KKT matrix
            "inertia_corrections": int(np.count_nonzero(
                np.asarray(stats.get("iterations", {}).get("regularization_size", []), float) > 0)),
        }
        violation = np.asarray(stats.get("iterations", {}).get("inf_pr", []), float)
        return_status = str(stats.get("return_status", ""))
        return Solution(
            status=status, success=status in ("solved", "acceptable"),
            return_status=return_status, objective=objective, tf=tf,
            message=status_message(return_status, solve_stats["iterations"],
                                   violation[-1] if violation.size else float("nan")),
            t=t, x=values["X"].T.copy(), u=self.interval_controls(values, t), method=self.name,
            dense_control=self.dense_control(values, t),
            state_names=pr.state_names, control_names=pr.control_names,
            options=self.options, mesh=self.mesh, stats=solve_stats,
            costate_t=t[1:].copy(), costate=multipliers["defect"].T.copy(),
            costate_points_t=ct, costate_points=clam, hamiltonian=hamiltonian,
            hamiltonian_spread=float(np.ptp(hamiltonian)) if hamiltonian.size else float("nan"),
            hamiltonian_arc_spread=_arc_spread(hamiltonian, cu), hamiltonian_u=hamiltonian_u,
            w=w, lam_x=lam_x, lam_g=lam_g, signature=self.signature,
            dense=self.dense_state(values, t))

    def _hamiltonian(self, x, u, lam):
        """``H = L + lam^T f`` (n,) and ``dH/du = L_u + lam^T f_u`` (n, nu) at the rows of
        x (n, nx), u (n, nu), lam (n, nx).

        dH/du are the switching functions: with CasADi's multiplier signs the optimal u
        minimizes H, so a control sits at its upper bound where dH/du < 0 and at its lower
        bound where dH/du > 0.
        """
        pr, n = self.problem, x.shape[0]
        if n == 0:
            return np.zeros(0), np.zeros((0, pr.nu))
        if self._hamiltonian_function is None:        # built once per transcription
            xs, us, ps, ls = (ca.MX.sym(name, size) for name, size in
                              (("x", pr.nx), ("u", pr.nu), ("p", pr.n_p), ("lam", pr.nx)))
            H = pr.lagrange(xs, us, ps) + ca.dot(ls, pr.dynamics(xs, us, ps))
            self._hamiltonian_function = ca.Function("hamiltonian", [xs, us, ps, ls],
                                                     [H, ca.jacobian(H, us).T])
        H, H_u = self._hamiltonian_function.map(n)(x.T, u.T, pr.p, lam.T)
        return np.array(H).ravel(), np.array(H_u).T

def _arc_spread(hamiltonian: np.ndarray, u: np.ndarray) -> float:
    """Largest ``max(H) - min(H)`` over a run of consecutive points with the same control.

    NaN when no run has two points (e.g. shooting with a control that changes every interval).
    """
    if hamiltonian.size < 2:
        return float("nan")
    u = np.asarray(u, dtype=float).reshape(hamiltonian.size, -1)
    # an interior-point optimum sits ~1e-8 inside its bounds: equal to 1e-6 is the same control
    changes = np.any(np.abs(np.diff(u, axis=0)) > 1e-6 * (1.0 + np.abs(u[1:])), axis=1)
    runs = [run for run in np.split(hamiltonian, np.flatnonzero(changes) + 1) if run.size > 1]
    return float(max(np.ptp(run) for run in runs)) if runs else float("nan")
