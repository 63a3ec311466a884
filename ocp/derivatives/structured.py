"""Exact NLP derivatives assembled from the derivatives of ONE interval.

CasADi's automatic differentiation of the mapped NLP differentiates the interval kernel
with as many directions as the colouring of the whole NLP needs (10 forward directions
for the Jacobian of a 4-state shooting kernel, 7 forward-over-reverse directions for the
Hessian), so every interval pays several times what its own dense derivatives cost. Here
the kernel's Jacobian and the Hessian of its Lagrangian are formed once, symbolically, on
the interval's own variables ``v = (x_k, x_{k+1}, u_k, z_k[, h_k])``; the NLP's Jacobian,
gradient and upper-triangular Hessian are then the mapped local values scattered into the
global sparsity pattern by ONE constant sparse matrix (which also sums overlapping
entries and applies the chain rule ``h_k = tf * fraction_k`` of a free final time).

The three functions go to IPOPT through the ``grad_f``, ``jac_g`` and ``hess_lag``
options of ``casadi.nlpsol``; the NLP's values (``f``, ``g``) keep coming from the
transcription's own expression graph. The local functions are SX (pure CasADi) or, with
``compile=True``, the same functions compiled to C and loaded from the disk cache of
:mod:`ocp.derivatives.codegen`.
"""

from __future__ import annotations

import hashlib
from typing import Dict

import casadi as ca
import numpy as np
import scipy.sparse as sps

from . import codegen

__all__ = ["LocalDerivatives", "local_derivatives", "StructuredDerivatives", "forget"]

#: Bump when the generated local functions change (part of the compile cache key).
VERSION = "1"

_MEMO: Dict[str, "LocalDerivatives"] = {}


def _nonzeros(expr: ca.SX) -> ca.SX:
    """The structural nonzeros of `expr` as a column (column-major order)."""
    return ca.vec(expr.nz[:]) if expr.nnz() else ca.SX(0, 1)


def _triplets(expr: ca.SX):
    rows, cols = expr.sparsity().get_triplet()
    return np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)


class LocalDerivatives:
    """Per-interval and end-point derivative functions of a transcription, and their patterns.

    Interval functions take the kernel's inputs ``(x, x_next, u, h, p, z)``:
    ``interval_jac -> (r, jac_nz)`` with ``r = (defect, collocation, path)``;
    ``interval_grad -> (q, grad_nz)`` of the quadrature (absent when it is zero);
    ``interval_hess(.., lam_r, sigma) -> hess_nz`` of ``lam_r' r + sigma q``.
    End functions take ``(x0, xf, u_last, tf, p)``: ``end_jac -> (mayer, mayer_grad_nz,
    r_end, jac_nz)`` with ``r_end = (path_final, boundary)``; ``end_hess(.., lam_end, sigma)``.

    :meth:`lagrangian` adds, on first use (fatrop's stage derivatives; IPOPT never needs them,
    and ``interval_lag`` is as large as ``interval_hess``: compiling it with the others would
    add that much again to every cache miss),
    ``interval_lag(.., lam_r, sigma) -> (grad, hess_nz)``: the gradient (dense, in ``v``) and
    the Hessian of the same Lagrangian from one graph (the Hessian's reverse sweep forms the
    gradient anyway; one CSE over both), and ``end_lag(.., lam_end, sigma) -> (grad, hess_nz)``
    (dense gradient in ``e``).

    Attributes
    ----------
    functions : dict
        name -> casadi.Function (SX, or compiled externals).
    kernel : casadi.Function
        The interval kernel to evaluate the NLP itself (compiled when `compiled`).
    jac, grad, hess, end_jac, end_grad, end_hess : tuple of int arrays
        Local nonzero patterns ``(rows, cols)`` (``cols`` only for gradients).
    compiled : bool
    """

    def __init__(self, kernel: ca.Function, problem, free_time: bool, compile: bool,
                 fingerprint: str, final_control=None, label: str = "kernels"):
        pr = problem
        self.free_time = bool(free_time)
        names = kernel.name_in()
        sym = [ca.SX.sym(name, kernel.sparsity_in(i)) for i, name in enumerate(names)]
        x, x_next, u, h, p, z = sym
        defect, colloc, quad, path = kernel.call(sym)
        r = ca.vertcat(defect, colloc, path)
        v = ca.vertcat(x, x_next, u, z, h) if self.free_time else ca.vertcat(x, x_next, u, z)
        lam = ca.SX.sym("lam", r.shape[0])
        sigma = ca.SX.sym("sigma")
        self.has_quad = not ca.SX(quad).is_zero()
        J = ca.jacobian(r, v)
        L = ca.dot(lam, r) + (sigma * quad if self.has_quad else 0)
        H_full, G = ca.hessian(L, v)
        H, G = ca.triu(H_full), ca.densify(G)
        Gq = ca.jacobian(quad, v)
        self.n_r, self.n_v = r.shape[0], v.shape[0]
        self.jac, self.hess, self.grad = _triplets(J), _triplets(H), _triplets(Gq)[1]

        x0, xf = ca.SX.sym("x0", pr.nx), ca.SX.sym("xf", pr.nx)
        # the last interval's control column -> the control at tf (identity when constant)
        final_control = np.eye(pr.nu) if final_control is None else np.asarray(final_control)
        u_last, tf = ca.SX.sym("u_last", final_control.shape[1]), ca.SX.sym("tf")
        e = ca.vertcat(x0, xf, u_last, tf) if self.free_time else ca.vertcat(x0, xf, u_last)
        mayer = pr.mayer(x0, xf, tf, p)
        r_end = ca.vertcat(pr.path(xf, ca.mtimes(ca.DM(final_control), u_last), p),
                           pr.boundary(x0, xf, tf, p))
        lam_end = ca.SX.sym("lam_end", r_end.shape[0])
        Je, Ge = ca.jacobian(r_end, e), ca.jacobian(mayer, e)
        He_full, Ge_lag = ca.hessian(ca.dot(lam_end, r_end) + sigma * mayer, e)
        He, Ge_lag = ca.triu(He_full), ca.densify(Ge_lag)
        self.n_end = r_end.shape[0]
        self.end_jac, self.end_hess, self.end_grad = _triplets(Je), _triplets(He), _triplets(Ge)[1]

        tag = "k" + hashlib.sha256(fingerprint.encode()).hexdigest()[:10]
        args, end_args = [x, x_next, u, h, p, z], [x0, xf, u_last, tf, p]
        io = ["x", "x_next", "u", "h", "p", "z"]
        end_io = ["x0", "xf", "u_last", "tf", "p"]
        # CSE costs ~0.4 s; worth it once compiled (on a list: one CSE over those outputs)
        cse = ca.cse if compile else (lambda e: e)

        def build():
            fs = [
                ca.Function(f"{tag}_interval", args, [cse(out) for out in (defect, colloc, quad, path)],
                            io, ["defect", "collocation", "quadrature", "path"]),
                ca.Function(f"{tag}_interval_jac", args, [cse(r), cse(_nonzeros(J))], io, ["r", "jac"]),
                ca.Function(f"{tag}_interval_hess", args + [lam, sigma], [cse(_nonzeros(H))],
                            io + ["lam", "sigma"], ["hess"]),
                ca.Function(f"{tag}_end_jac", end_args,
                            [cse(mayer), cse(_nonzeros(Ge)), cse(r_end), cse(_nonzeros(Je))],
                            end_io, ["mayer", "mayer_grad", "r", "jac"]),
                ca.Function(f"{tag}_end_hess", end_args + [lam_end, sigma], [cse(_nonzeros(He))],
                            end_io + ["lam", "sigma"], ["hess"]),
            ]
            if self.has_quad:
                fs.append(ca.Function(f"{tag}_interval_grad", args, [cse(quad), cse(_nonzeros(Gq))],
                                      io, ["q", "grad"]))
            return fs

        keys = ["interval", "interval_jac", "interval_hess", "end_jac", "end_hess"]
        keys += ["interval_grad"] if self.has_quad else []
        # CasADi differentiates the NLP's own kernel only to create an auxiliary function
        # (nlp_grad) that IPOPT's path never calls: finite differences suffice there.
        functions, self.compiled = _compiled_or_built(
            compile, fingerprint, build, tag, keys, "kernels", stacklevel=4,
            options={f"{tag}_interval": {"enable_fd": True}}, label=label)
        self.functions = functions
        self.kernel = functions["interval"] if self.compiled else kernel

        def build_lagrangian():
            return [ca.Function(f"{tag}_interval_lag", args + [lam, sigma], cse([G, _nonzeros(H)]),
                                io + ["lam", "sigma"], ["grad", "hess"]),
                    ca.Function(f"{tag}_end_lag", end_args + [lam_end, sigma], cse([Ge_lag, _nonzeros(He)]),
                                end_io + ["lam", "sigma"], ["grad", "hess"])]

        self._build_lagrangian, self._fingerprint, self._tag = build_lagrangian, fingerprint, tag
        self._label = label
        self._lagrangian = None

    def lagrangian(self) -> Dict[str, ca.Function]:
        """``{"interval_lag", "end_lag"}`` (built, and compiled when this object is, on first use;
        the compiled pair is its own library in the disk cache)."""
        if self._lagrangian is None:
            self._lagrangian, _ = _compiled_or_built(
                self.compiled, self._fingerprint + "\nlagrangian", self._build_lagrangian, self._tag,
                ["interval_lag", "end_lag"], "Lagrangian kernels", stacklevel=3,
                label=f"{self._label} (fatrop's Lagrangian)")
        return self._lagrangian


def _compiled_or_built(compile, fingerprint, build, tag, keys, what, stacklevel, options=None,
                       label="kernels"):
    """``({key: function}, compiled)``: the functions ``build()`` makes (named ``{tag}_{key}``),
    compiled and loaded from the disk cache when `compile` (a compile logged as `label`), else
    (or when compiling fails, with a warning `stacklevel` frames up) as built, in pure CasADi."""
    if compile:
        try:
            loaded = codegen.compile_functions(fingerprint, build, [f"{tag}_{k}" for k in keys],
                                               options, label=label)
            return {k: loaded[f"{tag}_{k}"] for k in keys}, True
        except codegen.CompileError as err:
            import warnings

            warnings.warn(f"compiled {what} unavailable, using pure CasADi: {err}", stacklevel=stacklevel)
    return dict(zip(keys, build())), False


def local_derivatives(transcription, compile: bool = False) -> LocalDerivatives:
    """The (memoized) local derivative functions of a transcription's kernel.

    They are keyed by the serialized functions, so every problem whose functions differ only
    in the parameter values ``p`` (a Gamma sweep; with the reduced model, every body on a kind
    of curve) shares them, in this process and through the disk cache.
    """
    pr = transcription.problem
    fingerprint = "\n".join([
        VERSION, transcription.kernel.serialize(), repr(transcription.final_control_matrix().tolist()), pr.mayer.serialize(), pr.path.serialize(),
        pr.boundary.serialize(), f"free_time={pr.free_time}"])
    key = hashlib.sha256(fingerprint.encode()).hexdigest() + f"|compile={bool(compile)}"
    if key not in _MEMO:
        options = " ".join(f"{k}={v}" for k, v in transcription.options.items())
        label = f"kernels for {pr.dynamics.name()}, {transcription.name} {options}".rstrip()
        _MEMO[key] = LocalDerivatives(transcription.kernel, pr, pr.free_time, compile, fingerprint,
                                      transcription.final_control_matrix(), label)
    return _MEMO[key]


def forget() -> None:
    """Drop the in-process memo of local derivatives and loaded libraries (disk cache stays)."""
    _MEMO.clear()
    codegen.forget_loaded()


def _block_index(layout, name: str) -> np.ndarray:
    """Global indices of a layout block, shape = block shape (column-major storage)."""
    return layout.indices()[name]


def _assembly(rows, cols, src, scale, shape, n_src):
    """Sparsity of the global matrix and the sparse matrix A with ``nz_global = A @ local``.

    Triplets ``(rows[i], cols[i])`` receive ``scale[i] * local[src[i]]``; repeated
    positions are summed.
    """
    rows, cols = np.asarray(rows, int).ravel(), np.asarray(cols, int).ravel()
    key = cols.astype(np.int64) * shape[0] + rows          # column-major = CasADi's nonzero order
    unique, position = np.unique(key, return_inverse=True)
    sparsity = ca.Sparsity.triplet(shape[0], shape[1], (unique % shape[0]).tolist(),
                                   (unique // shape[0]).tolist())
    A = sps.csc_matrix((np.asarray(scale, float).ravel(), (position, np.asarray(src, int).ravel())),
                       shape=(unique.size, n_src))
    A.sum_duplicates()
    A_dm = ca.DM(ca.Sparsity(A.shape[0], A.shape[1], A.indptr.tolist(), A.indices.tolist()),
                 A.data)
    return sparsity, A_dm


def _gradient_assembly(local, v_index, e_index, v_scale, n: int, nw: int):
    """Sparsity and assembly matrix of grad f from the interval and end gradients.

    `v_index`, `v_scale`: global index and scale of each interval-local variable (rows) in
    each interval (columns); `e_index`: global index of each end-local variable.
    """
    gc, egc = local.grad, local.end_grad
    ngr = gc.size
    k = np.arange(n)
    return _assembly(
        np.concatenate([v_index[gc, :].ravel(order="F"), e_index[egc]]),
        np.zeros(ngr * n + egc.size, int),
        np.concatenate([(np.arange(ngr)[:, None] + ngr * k).ravel(order="F"), ngr * n + np.arange(egc.size)]),
        np.concatenate([v_scale[gc, :].ravel(order="F"), np.ones(egc.size)]),
        (nw, 1), ngr * n + egc.size)


def _hessian_triplets(local, v_index, e_index, v_scale, n: int):
    """Global (I, J), local source and scale of every interval and end Hessian nonzero.

    A local off-diagonal pair that lands on the global diagonal counts twice. Returns
    ``I, J, src, scale, n_src``; callers keep one triangle or mirror it.
    """
    hr, hc = local.hess
    nh = hr.size
    ehr, ehc = local.end_hess
    k = np.arange(n)
    I = np.concatenate([v_index[hr, :].ravel(order="F"), e_index[ehr]])
    J = np.concatenate([v_index[hc, :].ravel(order="F"), e_index[ehc]])
    src = np.concatenate([(np.arange(nh)[:, None] + nh * k).ravel(order="F"), nh * n + np.arange(ehr.size)])
    scale = np.concatenate([(v_scale[hr, :] * v_scale[hc, :]).ravel(order="F"), np.ones(ehr.size)])
    off_diagonal_local = np.concatenate([np.broadcast_to((hr != hc)[:, None], (nh, n)).ravel(order="F"),
                                         ehr != ehc])
    scale = np.where((I == J) & off_diagonal_local, 2.0 * scale, scale)
    return I, J, src, scale, nh * n + ehr.size


class StructuredDerivatives:
    """``grad_f``, ``jac_g`` and ``hess_lag`` Functions of a transcription's NLP.

    Parameters
    ----------
    transcription : Transcription
    local : LocalDerivatives
    threads : int
        Evaluate the mapped local functions with this many threads (1: serial).
    """

    def __init__(self, transcription, local: LocalDerivatives, threads: int = 1):
        tr, n = transcription, transcription.intervals
        self.local = local
        wl, gl = tr.w_layout, tr.g_layout
        nw, ng = wl.size, gl.size
        frac = tr.mesh.array
        X, Z, U = _block_index(wl, "X"), _block_index(wl, "Z"), _block_index(wl, "U")
        tf_index = _block_index(wl, "tf").ravel()
        # interval variables v = (x, x_next, u, z[, h]) -> global index and chain-rule scale
        v_index = [X[:, :n], X[:, 1:], U, Z]
        v_scale = [np.ones((b.shape[0], n)) for b in v_index]
        if local.free_time:
            v_index.append(np.full((1, n), tf_index[0]))
            v_scale.append(frac[None, :])
        v_index, v_scale = np.vstack(v_index), np.vstack(v_scale)
        r_index = np.vstack([_block_index(gl, "defect"), _block_index(gl, "collocation"),
                             _block_index(gl, "path")])
        e_index = np.concatenate([X[:, 0], X[:, n], U[:, n - 1]] + ([tf_index] if local.free_time else []))
        r_end_index = np.concatenate([_block_index(gl, "path_final").ravel(),
                                      _block_index(gl, "boundary").ravel()])
        self.r_index, self.r_end_index = r_index, r_end_index

        # Jacobian of g: interval blocks, then the end block
        jr, jc = local.jac
        nj = jr.size
        k = np.arange(n)[None, :]
        er, ec = local.end_jac
        # linear links between neighbouring control columns: constant Jacobian entries,
        # appended after the interval and end values of the local vector
        self.link_values = np.zeros(0)
        link_rows, link_cols, link_src, n_local = [], [], [], nj * n + er.size
        if gl.shapes["link"][0] and n > 1:
            us = [ca.SX.sym(name, tr.link.size1_in(i)) for i, name in enumerate(("u", "u_next"))]
            jac = ca.jacobian(tr.link(*us), ca.vertcat(*us))
            if ca.depends_on(jac, ca.vertcat(*us)):
                raise ValueError("control_link must be linear in its inputs")
            lr, lc = _triplets(jac)
            values = np.array(ca.evalf(_nonzeros(jac))).ravel()
            link_index, u_pair = _block_index(gl, "link"), np.vstack([U[:, :n - 1], U[:, 1:]])
            link_rows, link_cols = link_index[lr, :].ravel(order="F"), u_pair[lc, :].ravel(order="F")
            link_src = n_local + np.arange(lr.size * (n - 1))
            self.link_values = np.tile(values, n - 1)
            n_local += lr.size * (n - 1)
        self.jac_sparsity, self.jac_A = _assembly(
            np.concatenate([r_index[jr, :].ravel(order="F"), r_end_index[er], link_rows]),
            np.concatenate([v_index[jc, :].ravel(order="F"), e_index[ec], link_cols]),
            np.concatenate([(np.arange(nj)[:, None] + nj * k).ravel(order="F"), nj * n + np.arange(er.size),
                            link_src]),
            np.concatenate([v_scale[jc, :].ravel(order="F"), np.ones(er.size), np.ones(len(link_src))]),
            (ng, nw), n_local)

        # gradient of f (a dense column in the end)
        self.grad_sparsity, self.grad_A = _gradient_assembly(local, v_index, e_index, v_scale, n, nw)

        # upper-triangular Hessian of the Lagrangian
        I, J, src, scale, n_src = _hessian_triplets(local, v_index, e_index, v_scale, n)
        self.hess_sparsity, self.hess_A = _assembly(np.minimum(I, J), np.maximum(I, J), src, scale,
                                                    (nw, nw), n_src)

        self._build_functions(tr, threads)

    def _map(self, f: ca.Function, n: int, threads: int) -> ca.Function:
        return f.map(n, "thread", threads) if threads > 1 else f.map(n)

    def _build_functions(self, tr, threads):
        pr, n, loc = tr.problem, tr.intervals, self.local
        F = loc.functions
        w = ca.MX.sym("x", tr.w_layout.size)
        p = ca.MX.sym("p", pr.n_p)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", tr.g_layout.size)
        X, Z, U, T = tr.w_layout.unpack(w)
        tf = T if pr.free_time else ca.MX(pr.tf)
        h = tf * ca.DM(tr.mesh.array).T
        args = [X[:, :n], X[:, 1:], U, h, p, Z]
        end_args = [X[:, 0], X[:, n], U[:, n - 1], tf, p]
        mayer, mayer_grad, r_end, jac_end = F["end_jac"](*end_args)

        # f and its gradient
        if loc.has_quad:
            q, grad = self._map(F["interval_grad"], n, threads)(*args)
            f = mayer + ca.sum2(q)
            local = ca.vertcat(ca.vec(grad), mayer_grad)
        else:
            f, local = mayer, mayer_grad
        grad_f = ca.densify(ca.MX(self.grad_sparsity, ca.mtimes(self.grad_A, local)))
        self.grad_f = ca.Function("nlp_grad_f", [w, p], [ca.densify(f), grad_f], ["x", "p"],
                                  ["f", "grad_f_x"])

        # g and its Jacobian
        r, jac = self._map(F["interval_jac"], n, threads)(*args)
        nd = tr.g_layout.shapes["defect"][0]
        nc = tr.g_layout.shapes["collocation"][0]
        ngf = pr.ng
        g = tr.g_layout.pack(r[:nd, :], r[nd:nd + nc, :], r[nd + nc:, :], r_end[:ngf], r_end[ngf:],
                             tr.linked(U))
        J = ca.MX(self.jac_sparsity, ca.mtimes(self.jac_A, ca.vertcat(ca.vec(jac), jac_end,
                                                                      ca.DM(self.link_values))))
        self.jac_g = ca.Function("nlp_jac_g", [w, p], [g, J], ["x", "p"], ["g", "jac_g_x"])

        # Hessian of the Lagrangian
        lam_r = ca.reshape(lam_g[self.r_index.ravel(order="F").tolist()], self.r_index.shape[0], n) \
            if self.r_index.size else ca.MX(0, n)
        lam_end = lam_g[self.r_end_index.tolist()] if self.r_end_index.size else ca.MX(0, 1)
        hess = self._map(F["interval_hess"], n, threads)(*args, lam_r, lam_f)
        hess_end = F["end_hess"](*end_args, lam_end, lam_f)
        H = ca.MX(self.hess_sparsity, ca.mtimes(self.hess_A, ca.vertcat(ca.vec(hess), hess_end)))
        self.hess_lag = ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [H],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])

    def options(self, exact_hessian: bool = True) -> dict:
        """``nlpsol`` options that hand these functions to IPOPT."""
        opts = {"grad_f": self.grad_f, "jac_g": self.jac_g, "calc_lam_p": False}
        if exact_hessian:
            opts["hess_lag"] = self.hess_lag
        return opts
