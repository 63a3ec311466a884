"""Fast repeated numeric calls of a small CasADi Function from Python.

An ODE right-hand side called by SciPy costs about 110 µs per call the ordinary way
(``f(x, u, p)`` converts every NumPy argument to a DM and back) and under 1 µs through
``Function.buffer``, which evaluates in place on NumPy arrays held by the caller.
"""

from __future__ import annotations

from typing import Callable

import casadi as ca
import numpy as np

__all__ = ["numeric"]


def numeric(f: ca.Function) -> Callable[..., np.ndarray]:
    """``g(*args) -> ndarray``: the first output of `f`, flattened, for dense float arguments.

    Falls back to the ordinary call when an input or the first output is not dense (the
    buffer holds nonzeros only) or the CasADi build has no ``Function.buffer``.
    """
    dense = all(f.sparsity_in(i).is_dense() for i in range(f.n_in())) and f.sparsity_out(0).is_dense()
    if not (dense and hasattr(f, "buffer")):
        return lambda *args: np.asarray(f(*args), dtype=float).ravel()
    buffer, evaluate = f.buffer()
    inputs = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
    output = np.zeros(f.nnz_out(0))
    for i, array in enumerate(inputs):
        buffer.set_arg(i, memoryview(array))
    buffer.set_res(0, memoryview(output))

    def call(*args) -> np.ndarray:
        if len(args) != len(inputs):
            raise TypeError(f"{f.name()} takes {len(inputs)} arguments, got {len(args)}")
        for array, value in zip(inputs, args):
            array[:] = np.ravel(value, order="F")   # CasADi stores column-major
        evaluate()
        return output.copy()

    call.buffer = buffer                    # the buffer refers to these arrays: keep both alive
    call.arrays = (inputs, output)
    return call
