"""Multiple shooting: RK4 with M sub-steps per interval."""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..integrators import rk4_step
from ..numeric import numeric
from .base import Transcription

__all__ = ["MultipleShooting"]


class MultipleShooting(Transcription):
    """Multiple shooting with `substeps` RK4 steps per interval.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
    discretization : Discretization
        Its ``substeps`` (RK4 steps per interval, M >= 1) and ``check_points`` (also enforce
        the path constraints at this many RK sub-step states inside each interval, equally
        spaced: ``check_points + 1`` must divide ``substeps``; 0: at the nodes only;
        ``substeps - 1``: at every sub-step), and the evaluation settings of
        :class:`~ocp.transcriptions.base.Transcription`.

    Notes
    -----
    Path constraints are enforced at every node: at ``(x_k, u_k)`` for the
    interval starts and at ``(x_N, u_{N-1})``, and at the check points. Between them
    the trajectory may leave the constraint set; a finer mesh or more check points
    shrinks what it can do there. The continuity multiplier of interval k estimates
    the costate at ``t_{k+1}``.
    """

    name = "multiple-shooting"
    option_names = ("substeps", "check_points")
    n_inner = 0

    @classmethod
    def check(cls, discretization) -> None:
        d = discretization
        if d.substeps % (d.check_points + 1):
            raise ValueError(f"Discretization.check_points + 1 must divide substeps ({d.substeps}) "
                             f"for multiple shooting, got {d.check_points}")

    def __init__(self, problem, mesh, discretization):
        self.substeps = discretization.substeps
        self.check_points = discretization.check_points
        self.step = rk4_step(problem)
        super().__init__(problem, mesh, discretization)

    def interval_kernel(self) -> ca.Function:
        pr = self.problem
        x, x_next = ca.MX.sym("x", pr.nx), ca.MX.sym("x_next", pr.nx)
        u, h, p = ca.MX.sym("u", pr.nu), ca.MX.sym("h"), ca.MX.sym("p", pr.n_p)
        z = ca.MX.sym("z", 0)
        state, quad, checked = x, 0, [x]
        every = self.substeps // (self.check_points + 1)      # sub-steps between check points
        for j in range(1, self.substeps + 1):  # sub-steps of ONE interval, not a loop over intervals
            state, dq = self.step(state, u, p, h / self.substeps)
            quad += dq
            if j % every == 0 and j < self.substeps:
                checked.append(state)
        path = ca.vec(pr.path.map(len(checked))(ca.horzcat(*checked), u, p))
        return ca.Function("interval", [x, x_next, u, h, p, z],
                           [state - x_next, ca.MX(0, 1), quad, path],
                           ["x", "x_next", "u", "h", "p", "z"],
                           ["defect", "collocation", "quadrature", "path"])

    def dense_state(self, values, t):
        X, U, p, M = values["X"], values["U"], self.problem.p, self.substeps
        step = numeric(self.step)          # x_next only, evaluated in place

        def state(times):
            k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 2)
            out = np.empty((len(times), X.shape[0]))
            for i, (ki, ti) in enumerate(zip(k, times)):
                dt = (t[ki + 1] - t[ki]) / M
                elapsed = ti - t[ki]
                full = int(min(M, np.floor(elapsed / dt))) if dt > 0 else 0
                xi = X[:, ki]
                for _ in range(full):
                    xi = step(xi, U[:, ki], p, dt)
                rest = elapsed - full * dt
                if rest > 0:
                    xi = step(xi, U[:, ki], p, rest)
                out[i] = xi
            return out

        return state

    def costate_points(self, values, multipliers, t):
        return (t[1:].copy(), values["X"][:, 1:].T.copy(), values["U"].T.copy(),
                multipliers["defect"].T.copy())
