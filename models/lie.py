"""Lie brackets of the control fields of eq. kinem_1 and their rank (Theorems 1, 2 and 3).

[X, Y] = (dY/dz) X - (dX/dz) Y, by CasADi Jacobians. The paper's list (eq. full_vect):
V3 = [V1, V2], V4 = [V1, V3], V5 = [V2, V3], V6 = [V1, V4]. ``brackets`` also offers the
next level ([V2, V4], [V1, V5], [V2, V5], [V1, V6]) that the slider needs (docs/model-notes.md).
[V2, V4] and [V1, V5] are one field: by the Jacobi identity
[V1, [V2, V3]] = [V2, [V1, V3]] + [[V1, V2], V3] and the last term is [V3, V3] = 0.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .reduced import ReducedModel

# name -> (left, right) of each bracket, built in this order from V1, V2
BRACKETS = {
    "V3": ("V1", "V2"),
    "V4": ("V1", "V3"),
    "V5": ("V2", "V3"),
    "V6": ("V1", "V4"),
    "V24": ("V2", "V4"),
    "V15": ("V1", "V5"),
    "V25": ("V2", "V5"),
    "V16": ("V1", "V6"),
}


def bracket(X: ca.SX, Y: ca.SX, z: ca.SX) -> ca.SX:
    """The Lie bracket [X, Y] of two vector fields given as expressions of z."""
    return ca.jacobian(Y, z) @ X - ca.jacobian(X, z) @ Y


def brackets(model: ReducedModel) -> ca.Function:
    """``brackets(z, p) -> (V0, V1, V2, V3, ..., V16)``: the fields and their brackets."""
    fields = {"V0": model.V0, "V1": model.V1, "V2": model.V2}
    for name, (left, right) in BRACKETS.items():
        fields[name] = bracket(fields[left], fields[right], model.z)
    return ca.Function("brackets", [model.z, model.p], list(fields.values()),
                       ["z", "p"], list(fields))


def evaluate(model: ReducedModel, z, p=None) -> dict[str, np.ndarray]:
    """All fields and brackets at a point, as numpy vectors (eq. rot_vect's for a fixed mass)."""
    F = brackets(model) if model.curve.moving else rotor_brackets(model)
    p = model.parameters() if p is None else p
    out = F(z, p)
    out = dict(zip(F.name_out(), out if isinstance(out, (list, tuple)) else [out]))
    return {name: np.asarray(out[name], dtype=float).ravel() for name in F.name_out()}


# eq. rot_vect (Theorem 1, the mass fixed): the paper's names; its rotor field V1 is the
# model's V2 (see models/reduced.py)
ROTOR_BRACKETS = {"V2": ("V0", "V1"), "V3": ("V2", "V1")}


def rotor_brackets(model: ReducedModel) -> ca.Function:
    """``rotor_brackets(q, p) -> (V0, V1, V2, V3)`` of eq. rot_vect for a fixed mass.

    V0 the drift, V1 the rotor field of eq. rot_cont, V2 = [V0, V1], V3 = [V2, V1], on
    q = (x, y, alpha).
    """
    if model.curve.moving:
        raise ValueError("rotor_brackets: eq. rot_vect is for a fixed mass (curve type 'fixed')")
    fields = {"V0": model.V0, "V1": model.V2}
    for name, (left, right) in ROTOR_BRACKETS.items():
        fields[name] = bracket(fields[left], fields[right], model.z)
    return ca.Function("rot_vect", [model.z, model.p], list(fields.values()), ["q", "p"], list(fields))


def rank(vectors, rtol: float = 1e-9, zero: float = 1e-12) -> int:
    """Numerical rank of a set of vectors, each normalized to unit length first.

    Brackets of different order differ in size by orders of magnitude (at a turning point
    of the reciprocating law on the elliptic body the raw columns have singular values
    1, 5e-3, 6e-5), so a relative threshold on raw columns measures their lengths as much as
    their directions. Normalized, a dependent set has a smallest singular value at rounding
    level and an independent one of 1e-5 or more here. A vector shorter than ``zero`` times
    the longest is rounding noise of a field that vanishes (normalizing it would make noise a
    direction) and counts for nothing.

    Parameters
    ----------
    vectors : sequence of array_like, each of shape (n,)
    rtol : float
        Singular values of the normalized columns above ``rtol`` times the largest count.
    zero : float
        Vectors with norm <= ``zero`` times the largest norm are taken as zero.
    """
    S = _normalized_singular_values(vectors, zero)
    return int(np.sum(S > rtol * S[0])) if S.size else 0


def independence(vectors, zero: float = 1e-12) -> float:
    """Smallest over largest singular value of the vectors normalized as in :func:`rank`: 1 for
    orthonormal directions, rounding level for dependent ones, and small for directions that
    are independent only barely (the margin that :func:`rank`'s ``rtol`` is compared with).
    With more vectors than dimensions, the ratio of the dimension-th singular value."""
    S = _normalized_singular_values(vectors, zero)
    if not S.size:
        return 0.0
    n = min(len(S), np.asarray(vectors[0]).size)
    return float(S[n - 1] / S[0])


def _normalized_singular_values(vectors, zero: float) -> np.ndarray:
    """Singular values of the unit-length columns (those longer than ``zero`` times the longest)."""
    columns = [np.asarray(v, dtype=float).ravel() for v in vectors]
    norms = np.array([np.linalg.norm(v) for v in columns])
    if not norms.size or norms.max() == 0.0:
        return np.zeros(0)
    columns = [v / n for v, n in zip(columns, norms) if n > zero * norms.max()]
    return np.linalg.svd(np.column_stack(columns), compute_uv=False)


def span_rank(model: ReducedModel, z, names=("V1", "V2", "V3", "V5"), p=None,
              rtol: float = 1e-9) -> int:
    """Rank of the span of the named fields at z (default: Theorem 3's V1, V2, V3, V5)."""
    values = evaluate(model, z, p)
    return rank([values[n] for n in names], rtol)
