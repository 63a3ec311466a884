"""Direct collocation with Legendre (Gauss) or Radau points, degree 1 to 9."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .base import Transcription

__all__ = ["CollocationScheme", "collocation_scheme", "DirectCollocation", "SCHEMES", "CONTROLS"]

SCHEMES = ("legendre", "radau")
#: Control parametrizations: one value per interval, or a value at every collocation point
#: (the polynomial of degree d-1 through them), discontinuous ("polynomial") or continuous
#: ("continuous") between intervals.
CONTROLS = ("constant", "polynomial", "continuous")


@dataclass(frozen=True, eq=False)
class CollocationScheme:
    """Table of a collocation scheme on the unit interval.

    With ``tau_0 = 0`` and the d collocation points ``tau_1..tau_d``, the state
    polynomial is ``x(tau) = sum_r x_r l_r(tau)`` (Lagrange basis ``l_r``).

    Attributes
    ----------
    name : str
        "legendre" or "radau".
    degree : int
    tau : ndarray, shape (d,)
        Collocation points (from ``casadi.collocation_points``).
    C : ndarray, shape (d+1, d)
        ``C[r, j] = l_r'(tau_j)``: derivative of the polynomial at point j.
    D : ndarray, shape (d+1,)
        ``D[r] = l_r(1)``: end value of the polynomial.
    B : ndarray, shape (d,)
        Quadrature weights of the collocation points: integrals over [0, 1] of
        the Lagrange basis built on ``tau_1..tau_d`` alone.
    """

    name: str
    degree: int
    tau: np.ndarray
    C: np.ndarray
    D: np.ndarray
    B: np.ndarray

    @property
    def nodes(self) -> np.ndarray:
        """``[0, tau_1, ..., tau_d]``."""
        return np.concatenate([[0.0], self.tau])

    def control_basis(self, s) -> np.ndarray:
        """Lagrange basis on the collocation points alone, ``l_j(s)``, shape (len(s), d):
        the control polynomial of degree d-1 through the values at ``tau_1..tau_d``."""
        s = np.atleast_1d(np.asarray(s, dtype=float))[:, None]
        out = np.ones((s.shape[0], self.degree))
        for j, node in enumerate(self.tau):
            for m, other in enumerate(self.tau):
                if m != j:
                    out[:, j] *= (s[:, 0] - other) / (node - other)
        return out

    def basis(self, s) -> np.ndarray:
        """Lagrange basis ``l_r(s)`` at points `s`, shape (len(s), d+1)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))[:, None]
        nodes = self.nodes
        out = np.ones((s.shape[0], nodes.size))
        for r, node in enumerate(nodes):
            for m, other in enumerate(nodes):
                if m != r:
                    out[:, r] *= (s[:, 0] - other) / (node - other)
        return out


def collocation_scheme(degree: int, scheme: str = "legendre") -> CollocationScheme:
    """Build the table of a collocation scheme.

    Parameters
    ----------
    degree : int
        Number of collocation points, 1 to 9.
    scheme : {"legendre", "radau"}

    Returns
    -------
    CollocationScheme
    """
    if int(degree) != degree or not 1 <= degree <= 9:
        raise ValueError(f"collocation degree must be an integer in 1..9, got {degree}")
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    degree = int(degree)
    tau = np.asarray(ca.collocation_points(degree, scheme), dtype=float)
    nodes = np.concatenate([[0.0], tau])
    C = np.zeros((degree + 1, degree))
    D = np.zeros(degree + 1)
    for r in range(degree + 1):
        poly = _lagrange_polynomial(nodes, r)
        D[r] = poly(1.0)
        C[r] = np.polyder(poly)(tau)
    # quadrature on the collocation points alone (the integrand is only evaluated there)
    B = np.array([np.polyint(_lagrange_polynomial(tau, j))(1.0) for j in range(degree)])
    return CollocationScheme(scheme, degree, tau, C, D, B)


def _lagrange_polynomial(nodes, r) -> np.poly1d:
    """Lagrange basis polynomial of node `r` over `nodes`."""
    poly = np.poly1d([1.0])
    for m, node in enumerate(nodes):
        if m != r:
            poly *= np.poly1d([1.0, -node]) / (nodes[r] - node)
    return poly


class DirectCollocation(Transcription):
    """Direct collocation, one polynomial of degree d per interval.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
    discretization : Discretization
        Its ``degree`` (collocation points per interval, 1..9), ``scheme`` ("legendre" or
        "radau"), ``check_points`` and ``controls``, and the evaluation settings of
        :class:`~ocp.transcriptions.base.Transcription`. ``controls``: "constant" (default)
        one control value per interval; "polynomial" a value at every collocation point, i.e.
        a polynomial of degree d-1 per interval, discontinuous at the nodes (as Dymos and
        GPOPS-II do); bounds hold at the collocation points, and a path constraint at a node
        (and at tf) uses the polynomial extrapolated there; "continuous" the same polynomials,
        with one linear constraint per inner node and control, interval k's polynomial
        extrapolated to its end equal to interval k+1's extrapolated to its start
        (:meth:`control_link`); degree >= 2.

    Notes
    -----
    Collocation equations are written as ``h f(z_j) - sum_r C[r, j] x_r = 0``
    (units of x). The continuity residual ``sum_r D[r] x_r - x_{k+1}`` is not
    scaled, so its multiplier estimates the costate at ``t_{k+1}`` directly;
    the multiplier ``nu_j`` of a collocation equation approximates
    ``B_j * lambda(t_kj)`` (it would be ``h B_j lambda`` had the equation been
    divided by h), so ``lambda(t_kj) = nu_j / B_j``. Path constraints are
    enforced at the nodes and at every collocation point (a Radau end point
    coincides with the next node, where they are enforced already), and with
    ``check_points = K`` also at K equally spaced points ``j / (K + 1)`` of the state
    polynomial inside each interval, where the trajectory could leave the constraint
    set between collocation points.
    """

    name = "collocation"
    option_names = ("degree", "scheme", "check_points", "controls")

    @classmethod
    def check(cls, discretization) -> None:
        if discretization.controls == "continuous" and discretization.degree == 1:
            raise ValueError("Discretization.controls='continuous' needs degree >= 2 (a degree-0 "
                             "polynomial continuous at every node is one constant)")

    def __init__(self, problem, mesh, discretization):
        d = discretization
        self.check_points = d.check_points
        self.table = collocation_scheme(d.degree, d.scheme)
        self.degree, self.scheme, self.n_inner = self.table.degree, d.scheme, self.table.degree
        self.controls = d.controls
        self.n_controls = 1 if d.controls == "constant" else self.degree
        super().__init__(problem, mesh, discretization)

    def control_fractions(self) -> np.ndarray:
        return np.array([0.5]) if self.controls == "constant" else self.table.tau.copy()

    def _control_values(self, U, s):
        """Controls (n, nu) of every interval at fraction `s` from the U block (nu*nc, N)."""
        n, nu = self.intervals, self.problem.nu
        if self.controls == "constant":
            return U.T.copy()
        weights = self.table.control_basis([s])[0]                      # (d,)
        return np.einsum("j,kju->ku", weights, U.T.reshape(n, self.degree, nu))

    def final_control_matrix(self):
        if self.controls == "constant":
            return np.eye(self.problem.nu)
        return self._extrapolation(1.0)

    def _extrapolation(self, s) -> np.ndarray:
        """(nu, nu*d): the control polynomial at fraction `s` from an interval's U column."""
        return np.kron(self.table.control_basis([s])[0][None, :], np.eye(self.problem.nu))

    def control_link(self):
        if self.controls != "continuous":
            return None
        nu, d = self.problem.nu, self.degree
        u, u_next = ca.SX.sym("u", nu * d), ca.SX.sym("u_next", nu * d)
        jump = ca.mtimes(ca.DM(self._extrapolation(1.0)), u) - ca.mtimes(ca.DM(self._extrapolation(0.0)), u_next)
        return ca.Function("control_continuity", [u, u_next], [jump], ["u", "u_next"], ["jump"])

    def interval_controls(self, values, t):
        return self._control_values(values["U"], 0.5)

    def dense_control(self, values, t):
        if self.controls == "constant":
            return None
        n, nu, d = self.intervals, self.problem.nu, self.degree
        coeffs = values["U"].T.reshape(n, d, nu)
        table = self.table

        def control(times):
            k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, n - 1)
            s = (times - t[k]) / (t[k + 1] - t[k])
            return np.einsum("ij,iju->iu", table.control_basis(s), coeffs[k])

        return control

    def inner_fractions(self) -> np.ndarray:
        return self.table.tau

    def interval_kernel(self) -> ca.Function:
        pr, tab, d = self.problem, self.table, self.table.degree
        x, x_next = ca.MX.sym("x", pr.nx), ca.MX.sym("x_next", pr.nx)
        u, h, p = ca.MX.sym("u", pr.nu * self.n_controls), ca.MX.sym("h"), ca.MX.sym("p", pr.n_p)
        z = ca.MX.sym("z", pr.nx * d)
        Zm = ca.reshape(z, pr.nx, d)
        points = ca.horzcat(x, Zm)
        slopes = ca.mtimes(points, ca.DM(tab.C))
        interior = [0] + [j + 1 for j in range(d) if tab.tau[j] < 1.0]
        if self.controls != "constant":
            Um = ca.reshape(u, pr.nu, d)                                # u at tau_1..tau_d
            u_node = ca.mtimes(Um, ca.DM(tab.control_basis([0.0])[0]))  # extrapolated to tau = 0
            path_u = ca.horzcat(u_node, *[Um[:, j - 1] for j in interior[1:]])
        else:
            Um, path_u = u, u
        collocation = ca.vec(h * pr.dynamics.map(d)(Zm, Um, p) - slopes)
        quadrature = h * ca.mtimes(pr.lagrange.map(d)(Zm, Um, p), ca.DM(tab.B))
        defect = ca.mtimes(points, ca.DM(tab.D)) - x_next
        path_points = ca.horzcat(*[points[:, j] for j in interior])
        if self.check_points:       # the polynomial at the check points (Lagrange basis rows)
            fractions = np.arange(1, self.check_points + 1) / (self.check_points + 1)
            at = self.table.basis(fractions)
            path_points = ca.horzcat(path_points, ca.mtimes(points, ca.DM(at.T)))
            if self.controls != "constant":   # and the control polynomial there
                path_u = ca.horzcat(path_u, ca.mtimes(Um, ca.DM(tab.control_basis(fractions).T)))
        path = ca.vec(pr.path.map(path_points.shape[1])(path_points, path_u, p))
        return ca.Function("interval", [x, x_next, u, h, p, z],
                           [defect, collocation, quadrature, path],
                           ["x", "x_next", "u", "h", "p", "z"],
                           ["defect", "collocation", "quadrature", "path"])

    def _inner_rows(self, block):
        """(nx*d, N) block -> (N*d, nx), ordered by interval then point."""
        n, d = self.intervals, self.degree
        return block.T.reshape(n * d, self.problem.nx)

    def dense_state(self, values, t):
        X, Z, table = values["X"], values["Z"], self.table
        n, nx, d = self.intervals, self.problem.nx, self.degree
        coeffs = np.concatenate([X[:, :-1].T[:, None, :], Z.T.reshape(n, d, nx)], axis=1)

        def state(times):
            k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, n - 1)
            s = (times - t[k]) / (t[k + 1] - t[k])
            basis = table.basis(s)  # (len, d+1)
            return np.einsum("ir,irx->ix", basis, coeffs[k])

        return state

    def costate_points(self, values, multipliers, t):
        h = np.diff(t)
        times = (t[:-1, None] + h[:, None] * self.table.tau[None, :]).ravel()
        lam = self._inner_rows(multipliers["collocation"]) / np.tile(self.table.B, self.intervals)[:, None]
        if self.controls != "constant":
            u = values["U"].T.reshape(self.intervals * self.degree, self.problem.nu)
        else:
            u = np.repeat(values["U"].T, self.degree, axis=0)
        return times, self._inner_rows(values["Z"]), u, lam
