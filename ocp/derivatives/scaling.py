"""Optional automatic scaling of the NLP's variables and defect rows (``scaling=True``).

IPOPT scales the objective and the constraint rows by their gradients at the initial point
(``nlp_scaling_method = gradient-based``) but never the variables. Here every variable is
divided by a scale taken from its bounds and the initial point, as GPOPS-II and PSOPT do:

    scale = max(|finite bounds of the variable's block row|, |initial values of that row|)

(1 when that is 0), one scale per state, per control, and for the final time; the defect and
collocation rows of state i are divided by the scale of state i (their residuals are in its
units). IPOPT then solves in ``w~ = w / d``; the derivatives of the structured (or CasADi)
NLP are wrapped as ``grad~ = d grad``, ``J~ = E^-1 J D``, ``H~ = D H(lam / e) D``.
"""

from __future__ import annotations

from typing import Tuple

import casadi as ca
import numpy as np

__all__ = ["auto_scaling", "scaled_problem"]


def _row_scale(values, lower, upper):
    """Scale of each row of 2-D blocks: max of |finite bounds| and |values|, else 1."""
    stack = [np.abs(values)] + [np.where(np.isfinite(b), np.abs(b), 0.0) for b in (lower, upper)]
    scale = np.max(np.concatenate(stack, axis=1), axis=1) if values.size else np.ones(values.shape[0])
    return np.where(scale > 0, scale, 1.0)


def auto_scaling(transcription, w0) -> Tuple[np.ndarray, np.ndarray]:
    """Variable scales ``d`` (size of w) and constraint scales ``e`` (size of g).

    Parameters
    ----------
    transcription : Transcription
    w0 : ndarray
        The initial point.
    """
    tr, pr, n = transcription, transcription.problem, transcription.intervals
    wl, gl = tr.w_layout, tr.g_layout
    v, lo, hi = wl.unpack_num(w0), wl.unpack_num(tr.lbw), wl.unpack_num(tr.ubw)
    # one scale per state from its nodes and inner points together
    inner = tr.n_inner
    xs = np.concatenate([v["X"]] + [v["Z"][i * pr.nx:(i + 1) * pr.nx] for i in range(inner)], axis=1)
    xl = np.concatenate([lo["X"]] + [lo["Z"][i * pr.nx:(i + 1) * pr.nx] for i in range(inner)], axis=1)
    xh = np.concatenate([hi["X"]] + [hi["Z"][i * pr.nx:(i + 1) * pr.nx] for i in range(inner)], axis=1)
    sx = _row_scale(xs, xl, xh)
    nc = tr.n_controls
    us = v["U"].reshape(pr.nu, nc * n, order="F") if pr.nu else v["U"]
    ul = lo["U"].reshape(pr.nu, nc * n, order="F") if pr.nu else lo["U"]
    uh = hi["U"].reshape(pr.nu, nc * n, order="F") if pr.nu else hi["U"]
    su = _row_scale(us, ul, uh)
    st = _row_scale(v["tf"], lo["tf"], hi["tf"]) if pr.free_time else np.ones(0)
    d = wl.pack_num(X=sx[:, None], Z=np.tile(sx, inner)[:, None], U=np.tile(su, nc)[:, None],
                    tf=st.reshape(wl.shapes["tf"]))
    e = gl.pack_num(defect=sx[:, None] if gl.shapes["defect"][0] == pr.nx else 1.0,
                    collocation=np.tile(sx, inner)[:, None] if inner else 1.0,
                    path=1.0, path_final=1.0, boundary=1.0, link=1.0)
    return d, e


def scaled_problem(nlp: dict, options: dict, d: np.ndarray, e: np.ndarray):
    """The NLP in ``w~ = w / d`` with rows ``g / e``, and the derivative options wrapped."""
    D, Einv = ca.DM(d), ca.DM(1.0 / e)
    xs, p = ca.MX.sym("x", d.size), nlp["p"]
    w = D * xs
    original = ca.Function("nlp", [nlp["x"], p], [nlp["f"], nlp["g"]])
    f, g = original(w, p)
    scaled = {"x": xs, "p": p, "f": f, "g": Einv * g}
    opts = dict(options)
    if "grad_f" in options:
        f0, grad = options["grad_f"](w, p)
        opts["grad_f"] = ca.Function("nlp_grad_f", [xs, p], [f0, D * grad], ["x", "p"], ["f", "grad_f_x"])
    if "jac_g" in options:
        g0, J = options["jac_g"](w, p)
        opts["jac_g"] = ca.Function("nlp_jac_g", [xs, p], [Einv * g0, ca.mtimes(ca.diag(Einv), ca.mtimes(J, ca.diag(D)))],
                                    ["x", "p"], ["g", "jac_g_x"])
    if "hess_lag" in options:
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", e.size)
        H = options["hess_lag"](w, p, lam_f, Einv * lam_g)
        opts["hess_lag"] = ca.Function("nlp_hess_l", [xs, p, lam_f, lam_g],
                                       [ca.mtimes(ca.diag(D), ca.mtimes(H, ca.diag(D)))],
                                       ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    return scaled, opts
