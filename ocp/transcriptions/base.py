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

from ..derivatives.structured import StructuredDerivatives, local_derivatives
from ..guess import Guess, linear_guess
from ..layout import Layout
from ..mesh import Mesh
from ..solution import Solution, map_status, status_message
from ..solvers.base import RawResult, Start
from ..solvers.registry import SOLVERS, SolverOptions
from ..verify import verify as verify_solution

__all__ = ["Transcription", "DERIVATIVES", "default_compile", "compile_setting"]

#: How IPOPT's derivatives are formed: from the interval's own derivatives ("structured",
#: see :mod:`ocp.derivatives.structured`) or by CasADi's AD of the whole NLP ("casadi").
DERIVATIVES = ("structured", "casadi")


def compile_setting() -> Optional[bool]:
    """``$OCP_COMPILE``: True for 1/true/yes/on, False for 0/false/no/off, None when unset or
    anything else (the caller's default)."""
    value = os.environ.get("OCP_COMPILE", "").strip().lower()
    return True if value in ("1", "true", "yes", "on") else False if value in ("0", "false", "no", "off") else None


def default_compile() -> bool:
    """Compile kernels unless told otherwise? ``$OCP_COMPILE`` (1/yes/on), default off."""
    return compile_setting() is True


class Transcription:
    """Direct transcription of an :class:`~ocp.problem.OCP` into an NLP, and its solution.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
        Mesh, or a number of uniform intervals.
    discretization : Discretization
        The subclass reads its own fields; the base its evaluation settings:
        ``expand`` (expand the interval kernel to SX before mapping: faster evaluation; False
        for models with nodes that cannot be expanded), ``derivatives`` ("structured": IPOPT
        gets the NLP's gradient, Jacobian and Hessian assembled from ONE interval's symbolic
        derivatives, :mod:`ocp.derivatives.structured`; "casadi": CasADi's AD of the whole NLP;
        both exact, and "structured" falls back to "casadi" with a warning when the kernel
        cannot be written in SX), ``compile`` (compile the interval kernel and its derivatives
        to C, cached on disk, :mod:`ocp.derivatives.codegen`, falling back to pure CasADi when
        no compiler works; None: ``$OCP_COMPILE``, else off; needs "structured") and
        ``threads`` (evaluating the mapped interval functions; structured derivatives only).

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
    Subclasses set `name`, `option_names` (the fields of the Discretization they read),
    `n_inner` and implement :meth:`interval_kernel`, :meth:`inner_fractions`,
    :meth:`dense_state` and :meth:`costate_points`; :meth:`check` rejects field combinations
    a subclass cannot take.
    """

    name = ""
    option_names: Tuple[str, ...] = ()
    n_inner = 0
    #: Control values per interval (1: piecewise constant; the U block has nu * n_controls rows).
    n_controls = 1

    def __init__(self, problem, mesh, discretization):
        start = time.perf_counter()
        self.problem = problem
        self.mesh = Mesh.coerce(mesh)
        self.expand = discretization.expand
        self.derivatives = discretization.derivatives
        self.threads = discretization.threads
        compile = discretization.compile
        kernel = self.interval_kernel()
        self.kernel = kernel.expand() if self.expand else kernel
        self.local = None
        if self.derivatives == "structured":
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
        # each NLP solver's own state on this transcription, by solver name (see prepared)
        self._prepared: Dict[str, object] = {}
        self._hamiltonian_function: Optional[ca.Function] = None
        self.build_seconds = time.perf_counter() - start

    # ----------------------------------------------------------------- hooks
    @classmethod
    def check(cls, discretization) -> None:
        """Raise ValueError, naming the field, for a Discretization this transcription cannot
        take (called when a Discretization naming it is made; the base takes any).

        Parameters
        ----------
        discretization : Discretization
        """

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

    def prepared(self, nlp: str) -> object:
        """NLP solver `nlp`'s state on this transcription (see :class:`ocp.solvers.base.NLPSolver`).

        Made by the solver's ``prepare`` at the first call and kept: the only thing a
        transcription keeps of a solver. The time counts as build time.

        Parameters
        ----------
        nlp : str
            A key of :data:`ocp.solvers.registry.SOLVERS`.

        Returns
        -------
        object
            Whatever the solver's ``prepare`` returned.
        """
        if nlp not in self._prepared:
            start = time.perf_counter()
            self._prepared[nlp] = SOLVERS[nlp].prepare(self)
            self.build_seconds += time.perf_counter() - start
        return self._prepared[nlp]

    def solve(self, guess: Optional[Guess] = None, solver: SolverOptions = SolverOptions()) -> Solution:
        """Solve the NLP with the solver ``solver.nlp`` (:data:`ocp.solvers.registry.SOLVERS`).

        Parameters
        ----------
        guess : Guess, optional
            Initial guess (default linear). A guess from a solution on the
            same grid gives the solver a warm start with its multipliers.
        solver : SolverOptions
            The NLP solver and its options (default: IPOPT, silent, verified).

        Returns
        -------
        Solution
            Never raises for a failed solve; see ``Solution.status``.

        Raises
        ------
        ValueError
            When the solver cannot take this transcription (fatrop: controls that are not
            piecewise constant).
        """
        state = self.prepared(solver.nlp)
        start = Start(*self.initial_point(guess))
        raw = SOLVERS[solver.nlp].solve(state, self, start, solver)
        self.build_seconds += raw.build_seconds
        solution = self._make_solution(raw, start.w0)
        if solver.verify:
            solution.verification = verify_solution(self.problem, solution)
        return solution

    def revive(self, solution: Solution) -> Solution:
        """`solution`, made on this very grid, with this transcription's dense state and control
        attached again (they hold CasADi objects and are dropped when a solution crosses a
        process boundary, see :class:`ocp.search.runs.Run`)."""
        if solution.signature != self.signature:
            raise ValueError("revive: the solution was made on another grid or transcription")
        values = self.w_layout.unpack_num(np.asarray(solution.w, float))
        return replace(solution, dense=self.dense_state(values, solution.t),
                       dense_control=self.dense_control(values, solution.t))

    # ------------------------------------------------------------- results
    def _make_solution(self, raw: RawResult, w0: np.ndarray) -> Solution:
        """The Solution of a solver's result (the start `w0` when it has no iterate)."""
        pr, stats, seconds = self.problem, raw.stats, raw.seconds
        if raw.x is None:
            w = w0
            lam_x, lam_g = np.zeros(self.w_layout.size), np.zeros(self.g_layout.size)
            objective = float("nan")
        else:
            w, lam_x, lam_g, objective = raw.x, raw.lam_x, raw.lam_g, float(raw.f)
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
