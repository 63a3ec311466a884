"""Fast repeated numeric calls of a small CasADi Function from Python.

An ODE right-hand side called by SciPy costs about 110-140 µs per call the ordinary way
(``f(x, u, p)`` converts every NumPy argument to a DM and back) and about 8 µs through
``Function.buffer``, which evaluates in place on NumPy arrays held by the caller (the
evaluation itself is under 1 µs; the rest is copying the arguments in Python).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["numeric", "NumericCall"]


class NumericCall:
    """``call(*args) -> ndarray``: the first output of `f`, flattened, for dense float arguments.

    Uses the ordinary call when an input or the first output is not dense (the buffer holds
    nonzeros only) or the CasADi build has no ``Function.buffer``. Not re-entrant: one
    instance per thread.
    """

    def __init__(self, f: ca.Function):
        self.f = f
        dense = all(f.sparsity_in(i).is_dense() for i in range(f.n_in())) and f.sparsity_out(0).is_dense()
        self.buffered = bool(dense and hasattr(f, "buffer"))
        if self.buffered:
            self._buffer, self._evaluate = f.buffer()
            self._inputs = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
            self._output = np.zeros(f.nnz_out(0))
            for i, array in enumerate(self._inputs):     # the buffer refers to these arrays
                self._buffer.set_arg(i, memoryview(array))
            self._buffer.set_res(0, memoryview(self._output))

    def __call__(self, *args) -> np.ndarray:
        if not self.buffered:
            return np.asarray(self.f(*args), dtype=float).ravel()
        if len(args) != len(self._inputs):
            raise TypeError(f"{self.f.name()} takes {len(self._inputs)} arguments, got {len(args)}")
        for array, value in zip(self._inputs, args):
            array[:] = np.ravel(value, order="F")      # CasADi stores column-major
        self._evaluate()
        return self._output.copy()


def numeric(f: ca.Function) -> NumericCall:
    """The fast numeric call of `f` (see :class:`NumericCall`)."""
    return NumericCall(f)
