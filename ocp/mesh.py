"""The time mesh: interval lengths as fractions of the final time."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

__all__ = ["Mesh"]


@dataclass(frozen=True)
class Mesh:
    """Non-uniform mesh of ``N`` intervals on the normalized horizon ``[0, 1]``.

    The interval durations are ``h_k = tf * fractions[k]``, so the same mesh
    serves fixed and free final times.

    Parameters
    ----------
    fractions : sequence of float
        Positive relative interval lengths; normalized to sum to one (fractions that already
        sum to one within rounding are kept as they are, so ``Mesh(m.fractions) == m``: a mesh
        rebuilt from its fractions, e.g. in another process, has the same grid signature).
    """

    fractions: Tuple[float, ...]

    def __post_init__(self):
        f = np.asarray(self.fractions, dtype=float).ravel()
        if f.size == 0:
            raise ValueError("a mesh needs at least one interval")
        if not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise ValueError("mesh fractions must be finite and positive")
        total = f.sum()
        if abs(total - 1.0) > 4 * np.finfo(float).eps * f.size:
            f = f / total
        object.__setattr__(self, "fractions", tuple(f.tolist()))

    @classmethod
    def uniform(cls, intervals: int) -> "Mesh":
        """Uniform mesh with `intervals` intervals."""
        if int(intervals) != intervals or intervals < 1:
            raise ValueError(f"intervals must be a positive integer, got {intervals}")
        return cls((1.0,) * int(intervals))

    @classmethod
    def coerce(cls, mesh) -> "Mesh":
        """Return `mesh` itself, or a uniform mesh if it is an interval count."""
        return mesh if isinstance(mesh, Mesh) else cls.uniform(mesh)

    @property
    def intervals(self) -> int:
        """Number of intervals ``N``."""
        return len(self.fractions)

    @property
    def array(self) -> np.ndarray:
        """Fractions as an array of shape (N,)."""
        return np.asarray(self.fractions)

    @property
    def nodes(self) -> np.ndarray:
        """Normalized node times, shape (N+1,), from exactly 0 to exactly 1."""
        nodes = np.concatenate([[0.0], np.cumsum(self.fractions)])
        nodes[-1] = 1.0
        return nodes

    def split(self, mask) -> "Mesh":
        """Halve every interval where `mask` is true.

        Parameters
        ----------
        mask : array_like of bool, shape (N,)
            Intervals to split.

        Returns
        -------
        Mesh
            The refined mesh (intervals where `mask` is false are kept).
        """
        mask = np.asarray(mask, dtype=bool).ravel()
        if mask.size != self.intervals:
            raise ValueError(f"mask must have {self.intervals} entries, got {mask.size}")
        out = []
        for frac, cut in zip(self.fractions, mask):
            out.extend([0.5 * frac, 0.5 * frac] if cut else [frac])
        return Mesh(tuple(out))
