"""fatrop's derivatives from the interval's own derivatives, in the stage layout.

CasADi's fatrop plugin takes no ``grad_f``, ``jac_g`` or ``hess_lag`` functions: it builds
them by AD of the NLP's expression graph, and the Hessian of the mapped kernel then costs 7
forward-over-reverse directions per interval, each through an MX wrapper of the kernel's
Jacobian (2.5 ms per call at N = 100, one RK4 step). Here the stage NLP's ``f`` and ``g`` are
the outputs of two functions whose derivatives are given:

* each one's Jacobian (``jac:g:x``, ``grad:f:x``) is the mapped local Jacobian of
  :mod:`ocp.derivatives.structured` scattered into the stage layout by one constant sparse matrix;
* each one's reverse derivative (its part of the Lagrangian's gradient, ``sigma f`` or
  ``lam' g``) and that derivative's Jacobian (the part's Hessian) come from ONE mapped
  evaluation of the interval's ``interval_lag`` (gradient and Hessian from one graph) and the
  end's ``end_lag``, scattered the same way.

What fatrop's plugin builds from these by AD, and what it costs: ``nlp_hess_l`` (both its
outputs, the Lagrangian's gradient and Hessian, are used) calls, per part, the values (as the
nominal output the reverse node takes), the reverse derivative twice (the gradient output, and
again as the nominal output its Jacobian node takes) and that Jacobian, whose ``adj_y`` block
J' multiplies d(lam)/dx = 0; ``nlp_jac_g`` calls the values and the Jacobian. So

* the values are memoized by input (:class:`_Valued`): at an accepted point the line search
  has just evaluated them, and the Jacobian and Hessian graphs get them back for a comparison
  of the input bytes;
* the reverse derivative of g is a callback (:class:`_Reverse`) memoized by input that
  evaluates the gradient and the Hessian together and keeps the Hessian for its Jacobian
  (:class:`_ReverseJac`); that Jacobian computes its exact J' block only when a caller asks for
  it (fatrop's Hessian graph leaves it unallocated). One Hessian call at N = 100 thus evaluates
  ``interval_lag`` once (0.27 ms) where it used to evaluate the values once, the interval
  Jacobian three times and the interval Hessian once (twice with a quadrature): 0.77 ms;
* f's part, when there is no quadrature (the end term alone, no mapped work), stays a plain
  CasADi function with a ``custom_jacobian``: cheaper than a Python call.

The stage layout differs from the engine's only in the indices (the final time is one copy per
stage, ``tf_k``, the gap-closing rows are the negated defects, the copies' rows
``tf_{k+1} - tf_k`` are linear), so the local functions are the engine's own. Derivatives with
respect to the parameters ``p`` are not provided (declared zero): the NLP solver never asks for
them, and ``calc_lam_p`` is off.

The values, the memoized reverse derivative and its Jacobian are :class:`casadi.Callback`
objects (CasADi offers no other way to override a function's reverse derivative): each call
pays Python's overhead (~5-10 us through CasADi's buffers, no DM conversions).
"""

from __future__ import annotations

from typing import Optional

import casadi as ca
import numpy as np

from .structured import _assembly, _gradient_assembly, _hessian_triplets

__all__ = ["StageDerivatives", "stage_derivatives"]


def stage_derivatives(stage) -> Optional["StageDerivatives"]:
    """The stage derivatives of a :class:`~ocp.solvers.fatrop.StageNLP`, or None when they do not
    apply (``stage.structured`` is False: CasADi AD derivatives asked for or the only ones there
    are, or the Mayer term and the boundary conditions on different copies of a free final time)."""
    return StageDerivatives(stage) if stage.structured else None


def _key(arg, which):
    """The inputs `which` as bytes (None: absent), to compare with the memoized ones: equal
    bits give equal values, anything else is evaluated again."""
    return tuple(None if arg[i] is None else bytes(arg[i]) for i in which)


def _put(res, values) -> None:
    if res is not None:
        res[:] = values


class _Buffered:
    """A CasADi function called on numpy arrays through its buffers (no DM conversions)."""

    def __init__(self, fun):
        self.fun = fun
        self.buffer, self.trigger = fun.buffer()
        self.out = [np.zeros(fun.nnz_out(i)) for i in range(fun.n_out())]
        for i, o in enumerate(self.out):
            self.buffer.set_res(i, o)
        self.mem = [memoryview(o).cast("B") for o in self.out]   # CasADi's buffers are bytes

    def __call__(self, arg, zeros):
        """Evaluate at CasADi's input buffers `arg` (an absent input: the `zeros` of its size)."""
        for i, a in enumerate(arg):
            self.buffer.set_arg(i, zeros[i] if a is None else a)
        self.trigger()
        return self.mem


class _Callback(ca.Callback):
    """A callback with fixed input and output sparsities (CasADi offers no other way to override
    a function's reverse derivative or the Jacobian of that derivative)."""

    def __init__(self, name, names_in, names_out, sp_in, sp_out):
        ca.Callback.__init__(self)
        self._names_in, self._names_out = names_in, names_out
        self._sp_in, self._sp_out = sp_in, sp_out
        self._zeros = [np.zeros(sp.nnz()) for sp in sp_in]

    def _construct(self, name):
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return len(self._sp_in)

    def get_n_out(self):
        return len(self._sp_out)

    def get_name_in(self, i):
        return self._names_in[i]

    def get_name_out(self, i):
        return self._names_out[i]

    def get_sparsity_in(self, i):
        return self._sp_in[i]

    def get_sparsity_out(self, i):
        return self._sp_out[i]

    def has_eval_buffer(self):
        return True

    def eval(self, arg):              # DM path (direct calls from Python): through the buffers
        res = [np.zeros(sp.nnz()) for sp in self._sp_out]
        self.eval_buffer([None if a is None else memoryview(np.array(ca.DM(a).nonzeros(), float)).cast("B")
                          for a in arg], [memoryview(r).cast("B") for r in res])
        return [ca.DM(sp, r) for sp, r in zip(self._sp_out, res)]


class _Valued(_Callback):
    """``(x, p) -> y`` (the stage NLP's f or g) with the given Jacobian and reverse derivative.

    The values are memoized by input: fatrop's Jacobian and Hessian graphs both evaluate ``y`` at
    the point where the line search has just evaluated it (as the nominal output their
    derivative nodes take), and the Hessian's values are not even used. Equal inputs (compared
    value for value) give the stored values back; any other input is evaluated.
    """

    def __init__(self, name, values, jac, rev):
        sp_in = [values.sparsity_in(i) for i in range(2)]
        super().__init__(name, ["x", "p"], ["y"], sp_in, [values.sparsity_out(0)])
        self._values, self._jac, self._rev = _Buffered(values), jac, rev
        self._key, self._flag = None, 0
        self._construct(name)

    def eval_buffer(self, arg, res):
        key = _key(arg, (0, 1))
        if key != self._key:
            self._values(arg, self._zeros)
            # a failed evaluation (non-zero) rather than NaNs handed on: fatrop takes the
            # Jacobian's structural identity blocks as given and would iterate on NaN values
            self._flag = 0 if np.isfinite(self._values.out[0]).all() else 1
            self._key = key
        _put(res[0], self._values.mem[0])
        return self._flag

    def has_jac_sparsity(self, oind, iind):
        return True

    def get_jac_sparsity(self, oind, iind, symmetric):
        return self._jac.sparsity_out(iind)

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        return self._jac

    def has_reverse(self, nadj):
        return nadj == 1

    def get_reverse(self, nadj, name, inames, onames, opts):
        return self._rev


#: Inputs of a reverse derivative ``(x, p) -> y`` (CasADi's naming), the extra inputs of its
#: Jacobian (the derivative's own outputs) and the Jacobian's outputs (each output by each input).
REVERSE_IN = ["x", "p", "out_y", "adj_y"]
REVERSE_OUT_IN = ["out_adj_x", "out_adj_p"]
REVERSE_JAC_OUT = [f"jac_{o}_{i}" for o in ("adj_x", "adj_p") for i in REVERSE_IN]


def _reverse_jacobian(hess, jac_t, nw, np_, ny, zero):
    """The blocks of a reverse derivative's Jacobian in :data:`REVERSE_JAC_OUT` order: the
    Hessian (adj_x by x) and J' (adj_x by adj_y), every other block ``zero(rows, cols)`` (a
    Sparsity or an MX, as the caller builds sparsities or expressions)."""
    return [hess, zero(nw, np_), zero(nw, ny), jac_t] + [zero(np_, k) for k in (nw, np_, ny, ny)]


class _Reverse(_Callback):
    """``(x, p, out_y, adj_y) -> (J' adj_y, 0)`` of a :class:`_Valued`, J its Jacobian in x.

    ``lag(x, p, adj) -> (J' adj, Hessian of adj' y)`` gives both from one evaluation of the
    interval's ``interval_lag``; the Hessian is kept for the Jacobian of this derivative
    (:class:`_ReverseJac`), which fatrop's Hessian graph calls right after it, at the same
    inputs, together with a second (nominal) call of this one. ``out_y`` is not used.
    """

    def __init__(self, name, sp_y, sp_xp, jac, lag):
        sp_x, sp_p = sp_xp
        sp_in = [sp_x, sp_p, sp_y, sp_y]
        sp_out = [ca.Sparsity.dense(sp_x.numel(), 1), ca.Sparsity(sp_p.numel(), 1)]
        super().__init__(name, REVERSE_IN, ["adj_x", "adj_p"], sp_in, sp_out)
        self._lag = _Buffered(lag)
        self._key = None
        jac_x = jac.sparsity_out(0)
        self._revjac = _ReverseJac(f"jac_{name}", self, _Buffered(jac), jac_x,
                                   lag.sparsity_out(1), sp_in, sp_out)
        self._construct(name)

    def evaluate(self, arg):
        """The gradient and Hessian nonzeros at the inputs (memoized by x, p and adj_y)."""
        key = _key(arg, (0, 1, 3))
        if key != self._key:
            self._lag([arg[0], arg[1], arg[3]], [self._zeros[i] for i in (0, 1, 3)])
            self._key = key
        return self._lag.mem

    def eval_buffer(self, arg, res):
        _put(res[0], self.evaluate(arg)[0])
        return 0

    def has_jac_sparsity(self, oind, iind):
        return True

    def get_jac_sparsity(self, oind, iind, symmetric):
        return self._revjac.sparsity_out(oind * 4 + iind)

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        return self._revjac


class _ReverseJac(_Callback):
    """The Jacobian of a :class:`_Reverse`: the Hessian (in x) and J' (in adj_y), exact; the
    blocks in p, out_y and of adj_p are structurally zero.

    J' is computed only when the caller asks for it: in fatrop's Hessian it multiplies
    d(lam)/dx = 0, so CasADi's graph leaves that output unallocated.
    """

    def __init__(self, name, rev, jac, jac_x, hess_sp, sp_in, sp_out):
        nw, np_, ny = sp_in[0].numel(), sp_in[1].numel(), sp_in[2].numel()
        super().__init__(name, REVERSE_IN + REVERSE_OUT_IN, REVERSE_JAC_OUT, sp_in + sp_out,
                         _reverse_jacobian(hess_sp, jac_x.T, nw, np_, ny, ca.Sparsity))
        self._rev, self._jac = rev, jac
        # J' nonzeros from J's: the transpose's nonzero order
        self._transpose = np.array(ca.DM(jac_x, np.arange(jac_x.nnz(), dtype=float)).T.nonzeros(), int)
        self._construct(name)

    def eval_buffer(self, arg, res):
        _put(res[0], self._rev.evaluate(arg)[1])
        if res[3] is not None:
            self._jac([arg[0], arg[1], None], self._zeros)
            np.frombuffer(res[3], dtype=float)[:] = self._jac.out[0][self._transpose]
        return 0


def _valued(name, w, p, y, jac_x, lag_grad, lag_hess, adj, callback=True):
    """The callback ``name(x, p) -> y`` whose Jacobian is ``jac_x`` (zero in p) and whose
    reverse derivative ``jac_x' adj`` (``lag_grad``, with `adj` a symbol in it) has the
    Jacobian ``lag_hess`` (in x; the Hessian of ``adj' y``) and ``jac_x'`` (in adj).

    `callback`: the reverse derivative as a memoizing :class:`_Reverse` (for a part that maps
    the interval's functions: each of its evaluations costs more than a Python call) or as a
    plain CasADi function with a ``custom_jacobian`` (for a part made of the end term alone).
    """
    nw, np_, ny = w.numel(), p.numel(), y.numel()
    values = ca.Function(f"{name}_values", [w, p], [y], ["x", "p"], ["y"])
    out = ca.MX.sym("out_y", values.sparsity_out(0))
    jac = ca.Function(f"jac_{name}", [w, p, out], [jac_x, ca.MX(ny, np_)],
                      ["x", "p", "out_y"], ["jac_y_x", "jac_y_p"])
    if callback:
        lag = ca.Function(f"lag_{name}", [w, p, adj], [ca.densify(lag_grad), lag_hess],
                          ["x", "p", "adj"], ["grad", "hess"])
        rev = _Reverse(f"adj1_{name}", values.sparsity_out(0), [values.sparsity_in(i) for i in range(2)],
                       jac, lag)
        return _Valued(name, values, jac, rev)
    rev_in = [w, p, out, adj]
    oax, oap = ca.MX.sym("out_adj_x", nw), ca.MX.sym("out_adj_p", np_, 1)
    jac_rev = ca.Function(f"jac_adj1_{name}", rev_in + [oax, oap],
                          _reverse_jacobian(lag_hess, jac_x.T, nw, np_, ny, ca.MX),
                          REVERSE_IN + REVERSE_OUT_IN, REVERSE_JAC_OUT)
    rev = ca.Function(f"adj1_{name}", rev_in, [ca.densify(lag_grad), ca.MX(np_, 1)], REVERSE_IN,
                      ["adj_x", "adj_p"], {"custom_jacobian": jac_rev, "jac_penalty": 0})
    return _Valued(name, values, jac, rev)


class StageDerivatives:
    """The stage NLP as ``f, g = FG(w, p)`` with structured derivatives.

    Parameters
    ----------
    stage : StageNLP

    Attributes
    ----------
    nlp : dict
        ``{"x", "p", "f", "g"}`` for ``casadi.nlpsol(..., "fatrop", ...)``.
    jac_g, grad_lag, hess_lag : casadi.Function
        ``(w, p) -> J``, ``(w, p, sigma, lam) -> grad_w(sigma f + lam' g)`` and
        ``(w, p, sigma, lam) -> full Hessian`` (for tests and benchmarks).
    """

    def __init__(self, stage):
        tr = stage.transcription
        pr, n, loc = tr.problem, tr.intervals, tr.local
        nx, nu, ntf = pr.nx, pr.nu, int(pr.free_time)
        nz = tr.w_layout.shapes["Z"][0]
        ns, m = nx + ntf, nx + ntf + nu + nz
        nw, ng = stage.nlp["x"].numel(), stage.nlp["g"].numel()
        k = np.arange(n)

        # stage indices of the variables (column k: stage k; stage N has x_N and tf_N)
        X = np.hstack([k[None, :] * m + np.arange(nx)[:, None], (n * m + np.arange(nx))[:, None]])
        TF = np.r_[k * m + nx, n * m + nx] if ntf else np.zeros(n + 1, int)
        U = k[None, :] * m + ns + np.arange(nu)[:, None]
        Z = k[None, :] * m + ns + nu + np.arange(nz)[:, None]
        v_index = [X[:, :n], X[:, 1:], U, Z]
        v_scale = [np.ones((b.shape[0], n)) for b in v_index]
        if loc.free_time:                        # h_k = tf_k * fraction_k
            v_index.append(TF[None, :n])
            v_scale.append(tr.mesh.array[None, :])
        v_index, v_scale = np.vstack(v_index), np.vstack(v_scale)
        tf_end = TF[0] if stage.end_at_start else TF[n]
        e_index = np.concatenate([X[:, 0], X[:, n], U[:, n - 1]] + ([[tf_end]] if loc.free_time else []))

        # stage rows of the engine's rows (and the sign: gap-closing rows are -defect)
        row_of = np.full(tr.g_layout.size, -1, int)
        row_of[stage.g_index[stage.g_mapped]] = np.flatnonzero(stage.g_mapped)
        sign_of = np.ones(tr.g_layout.size)
        sign_of[stage.g_index[stage.g_mapped]] = stage.g_sign[stage.g_mapped]
        gl = tr.g_layout.indices()
        r_engine = np.vstack([gl["defect"], gl["collocation"], gl["path"]])
        r_index, r_sign = row_of[r_engine], sign_of[r_engine]
        r_end_index = row_of[np.concatenate([gl["path_final"].ravel(), gl["boundary"].ravel()])]
        copy_rows = np.flatnonzero(~stage.g_mapped)      # tf_{k+1} - tf_k, stage k
        self.r_index, self.r_sign, self.r_end_index = r_index, r_sign, r_end_index

        # Jacobian: interval blocks, end block, then the copies' constant +-1 (one source "1")
        jr, jc = loc.jac
        nj = jr.size
        er, ec = loc.end_jac
        n_src = nj * n + er.size + 1
        one = n_src - 1
        self.jac_sparsity, self.jac_A = _assembly(
            np.concatenate([r_index[jr, :].ravel(order="F"), r_end_index[er], copy_rows, copy_rows]),
            np.concatenate([v_index[jc, :].ravel(order="F"), e_index[ec], TF[1:][:copy_rows.size],
                            TF[:-1][:copy_rows.size]]),
            np.concatenate([(np.arange(nj)[:, None] + nj * k).ravel(order="F"), nj * n + np.arange(er.size),
                            np.full(2 * copy_rows.size, one)]),
            np.concatenate([(v_scale[jc, :] * r_sign[jr, :]).ravel(order="F"), np.ones(er.size),
                            np.ones(copy_rows.size), -np.ones(copy_rows.size)]),
            (ng, nw), n_src)

        # gradient of f
        self.grad_sparsity, self.grad_A = _gradient_assembly(loc, v_index, e_index, v_scale, n, nw)

        # FULL (symmetric) Hessian of the Lagrangian: fatrop's plugin asks for hess:gamma:x:x
        I, J, src, scale, n_src = _hessian_triplets(loc, v_index, e_index, v_scale, n)
        mirror = I != J
        self.hess_sparsity, self.hess_A = _assembly(
            np.concatenate([I, J[mirror]]), np.concatenate([J, I[mirror]]),
            np.concatenate([src, src[mirror]]), np.concatenate([scale, scale[mirror]]),
            (nw, nw), n_src)
        self.n_hess_interval = loc.hess[0].size * n

        # gradient of the Lagrangian (J' lam + sigma grad f) from the interval's and the end's own
        # (dense) gradients and the copies' multipliers (the rows tf_{k+1} - tf_k: +-lam)
        nv, ne, nc = loc.n_v, e_index.size, copy_rows.size
        self.n_lag_interval, self.n_lag_end = nv * n, ne
        _, self.lag_A = _assembly(
            np.concatenate([v_index.ravel(order="F"), e_index, TF[1:][:nc], TF[:-1][:nc]]),
            np.zeros(nv * n + ne + 2 * nc, int),
            np.concatenate([np.arange(nv * n), nv * n + np.arange(ne), nv * n + ne + np.arange(nc),
                            nv * n + ne + np.arange(nc)]),
            np.concatenate([v_scale.ravel(order="F"), np.ones(ne), np.ones(nc), -np.ones(nc)]),
            (nw, 1), nv * n + ne + nc)
        self.copy_rows = copy_rows

        self._build(stage, tr, n, nw, ng, X, TF, U, Z, tf_end)

    def _end_hessian(self, nw, hess_e) -> ca.MX:
        """The end term's Hessian (nw, nw) on the nonzeros the end block reaches, not on the whole
        pattern: CasADi's Hessian of f's part then multiplies and scatters those alone (the
        whole pattern's zeros cost as much as the g part's Hessian)."""
        A = self.hess_A[:, self.n_hess_interval:]
        rows = np.unique(np.asarray(A.sparsity().get_triplet()[0], int))
        if rows.size == 0:
            return ca.MX(nw, nw)
        r, c = (np.asarray(v, int)[rows] for v in self.hess_sparsity.get_triplet())
        return ca.MX(ca.Sparsity.triplet(nw, nw, r.tolist(), c.tolist()),
                     ca.mtimes(A[rows.tolist(), :], hess_e))

    def _build(self, stage, tr, n, nw, ng, X, TF, U, Z, tf_end):
        pr, loc = tr.problem, tr.local
        F = {**loc.functions, **loc.lagrangian()}
        w, p = ca.MX.sym("x", nw), ca.MX.sym("p", pr.n_p)
        sigma, lam = ca.MX.sym("sigma"), ca.MX.sym("lam", ng)
        pick = lambda idx: ca.reshape(w[np.asarray(idx).ravel(order="F").tolist()], *idx.shape) \
            if idx.size else ca.MX(*idx.shape)
        Xs, Us, Zs = pick(X), pick(U), pick(Z)
        tfs = w[TF.tolist()].T if pr.free_time else ca.repmat(ca.MX(pr.tf), 1, n + 1)
        tf_e = w[int(tf_end)] if pr.free_time else ca.MX(pr.tf)
        h = tfs[:, :n] * ca.DM(tr.mesh.array).T
        args = [Xs[:, :n], Xs[:, 1:], Us, h, p, Zs]
        end_args = [Xs[:, 0], Xs[:, n], Us[:, n - 1], tf_e, p]
        mayer, mayer_grad, r_end, jac_end = F["end_jac"](*end_args)
        if loc.has_quad:
            q, grad = F["interval_grad"].map(n)(*args)
            local_grad = ca.vertcat(ca.vec(grad), mayer_grad)
        else:
            local_grad = mayer_grad
        grad_f = ca.densify(ca.MX(self.grad_sparsity, ca.mtimes(self.grad_A, local_grad)))
        r, jac = F["interval_jac"].map(n)(*args)
        Jg = ca.MX(self.jac_sparsity, ca.mtimes(self.jac_A, ca.vertcat(ca.vec(jac), jac_end, 1)))
        lam_r = ca.reshape(lam[np.maximum(self.r_index, 0).ravel(order="F").tolist()], *self.r_index.shape) \
            * ca.DM(self.r_sign) if self.r_index.size else ca.MX(0, n)
        lam_end = lam[self.r_end_index.tolist()] if self.r_end_index.size else ca.MX(0, 1)
        # the Lagrangian's gradient and Hessian, f's part (sigma f) and g's part (lam' g), each
        # from one evaluation of the interval's (and the end's) interval_lag
        nli, nle = self.n_lag_interval, self.n_lag_end
        af, ag = ca.MX.sym("adj_f"), ca.MX.sym("adj_g", ng)
        zr = ca.MX.zeros(*self.r_index.shape)
        grad_e, hess_e = F["end_lag"](*end_args, ca.MX.zeros(lam_end.shape), af)
        if loc.has_quad:
            grad_i, hess_i = F["interval_lag"].map(n)(*args, zr, af)
            grad_f_lag = ca.mtimes(self.lag_A[:, :nli + nle], ca.vertcat(ca.vec(grad_i), grad_e))
            H_f = ca.MX(self.hess_sparsity, ca.mtimes(self.hess_A, ca.vertcat(ca.vec(hess_i), hess_e)))
        else:   # the end term alone: its Hessian on its own nonzeros (none for a minimum time)
            grad_f_lag = ca.mtimes(self.lag_A[:, nli:nli + nle], grad_e)
            H_f = self._end_hessian(nw, hess_e)
        lam_r_g = ca.substitute(lam_r, lam, ag)
        grad_i, hess_i = F["interval_lag"].map(n)(*args, lam_r_g, 0)
        grad_e, hess_e = F["end_lag"](*end_args, ca.substitute(lam_end, lam, ag), 0)
        copies = ag[self.copy_rows.tolist()] if self.copy_rows.size else ca.MX(0, 1)
        grad_g_lag = ca.mtimes(self.lag_A, ca.vertcat(ca.vec(grad_i), grad_e, copies))
        H_g = ca.MX(self.hess_sparsity, ca.mtimes(self.hess_A, ca.vertcat(ca.vec(hess_i), hess_e)))

        self.jac_g = ca.Function("stage_jac_g", [w, p], [Jg])
        lag_f = ca.Function("lag_f", [w, p, af], [grad_f_lag, H_f])
        lag_g = ca.Function("lag_g", [w, p, ag], [grad_g_lag, H_g])
        (gf, hf), (gg, hg) = lag_f(w, p, sigma), lag_g(w, p, lam)
        self.grad_lag = ca.Function("stage_grad_lag", [w, p, sigma, lam], [gf + gg])
        self.hess_lag = ca.Function("stage_hess_lag", [w, p, sigma, lam], [hf + hg])

        # f and g as two functions, so that grad f and the Jacobian of g each pay for their own
        # part only; the values of g are the stage NLP's own graph, f the end term (+ quadrature)
        f_val = mayer + (ca.sum2(q) if loc.has_quad else 0)
        g_values = ca.Function("stage_g", [stage.nlp["x"], stage.nlp["p"]], [stage.nlp["g"]])(w, p)
        self._f = _valued("stage_f", w, p, ca.densify(f_val), grad_f.T, grad_f_lag, H_f, af,
                          callback=loc.has_quad)
        self._g = _valued("stage_g", w, p, g_values, Jg, grad_g_lag, H_g, ag)
        wx, px = ca.MX.sym("w", nw), ca.MX.sym("p", pr.n_p)
        self.nlp = {"x": wx, "p": px, "f": self._f.call([wx, px])[0], "g": self._g.call([wx, px])[0]}
