"""Named blocks of a flat vector, packed and unpacked by casadi Functions."""

from __future__ import annotations

from typing import Dict, Sequence, Tuple

import casadi as ca
import numpy as np

__all__ = ["Layout"]


class Layout:
    """A flat vector made of named matrix blocks, stored column-major one after another.

    ``unpack`` is ONE casadi.Function mapping the vector to its blocks (vertsplit
    plus reshape, no strided slicing) and ``pack`` is its inverse. They work on
    symbols (to build the NLP) and on numbers (to read results).

    Parameters
    ----------
    name : str
        Name of the flat vector.
    blocks : sequence of (str, (int, int))
        Block names and shapes, in storage order.
    """

    def __init__(self, name: str, blocks: Sequence[Tuple[str, Tuple[int, int]]]):
        self.name = name
        self.names = [b[0] for b in blocks]
        self.shapes = {key: (int(r), int(c)) for key, (r, c) in blocks}
        sizes = [r * c for r, c in self.shapes.values()]
        self.size = int(sum(sizes))
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int).tolist()
        flat = ca.MX.sym(name, self.size)
        parts = ca.vertsplit(flat, offsets) if self.size else [ca.MX(0, 1)] * len(sizes)
        mats = [ca.reshape(part, *self.shapes[key]) for key, part in zip(self.names, parts)]
        self.unpack = ca.Function(f"unpack_{name}", [flat], mats, [name], self.names)
        syms = [ca.MX.sym(key, *self.shapes[key]) for key in self.names]
        self.pack = ca.Function(f"pack_{name}", syms, [ca.vertcat(*[ca.vec(s) for s in syms])],
                                self.names, [name])

    def unpack_num(self, vector) -> Dict[str, np.ndarray]:
        """Split a numeric vector into a dict of 2-D numpy blocks."""
        out = self.unpack(ca.DM(np.asarray(vector, dtype=float).reshape(-1, 1)))
        out = out if isinstance(out, (list, tuple)) else [out]
        return {key: np.array(val).reshape(self.shapes[key]) for key, val in zip(self.names, out)}

    def indices(self) -> Dict[str, np.ndarray]:
        """Each block's positions in the flat vector (read-only integer arrays of the block's
        shape; computed once)."""
        if getattr(self, "_indices", None) is None:
            self._indices = {key: np.rint(val).astype(int)
                             for key, val in self.unpack_num(np.arange(self.size)).items()}
            for block in self._indices.values():
                block.setflags(write=False)
        return self._indices

    def pack_num(self, **blocks) -> np.ndarray:
        """Pack numeric blocks (broadcast to their shapes) into a flat vector."""
        args = []
        for key in self.names:
            shape = self.shapes[key]
            value = np.broadcast_to(np.asarray(blocks.get(key, 0.0), dtype=float), shape)
            args.append(ca.DM(value.copy()) if value.size else ca.DM(*shape))
        return np.array(self.pack(*args)).ravel()
