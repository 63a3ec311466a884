"""Distinct local optima: objectives grouped by a relative tolerance."""

from __future__ import annotations

import numpy as np

__all__ = ["SAME_OPTIMUM", "cluster", "objectives"]

#: Relative objective difference within which two local optima count as the same one.
SAME_OPTIMUM = 1e-4


def objectives(runs) -> np.ndarray:
    """The runs' objectives, NaN where a run failed."""
    return np.array([r.objective if r.success else np.nan for r in runs], dtype=float)


def cluster(values, rel: float = SAME_OPTIMUM) -> list[list[int]]:
    """Group indices of finite objectives into optima: sorted, a new group when the next value
    is more than `rel` (relative, to max(1, |f|)) above the group's lowest. Lowest group first."""
    values = np.asarray(values, dtype=float)
    order = [i for i in np.argsort(values, kind="stable") if np.isfinite(values[i])]
    groups: list[list[int]] = []
    for i in order:
        if groups and values[i] - values[groups[-1][0]] <= rel * max(1.0, abs(values[groups[-1][0]])):
            groups[-1].append(int(i))
        else:
            groups.append([int(i)])
    return groups
