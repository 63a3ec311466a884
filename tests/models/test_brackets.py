"""Lie-bracket ranks: Theorem 3 (circle) everywhere; the reciprocating law with its erratum."""
import casadi as ca
import numpy as np
import pytest

from models import lie
from models.curves import Circle, Reciprocating
from models.parameters import ellipse, fig3
from models.reduced import ReducedModel

GRID = [(x, y, a, s) for x in (-0.5, 0.7) for y in (-0.3, 0.4) for a in np.linspace(0, 2 * np.pi, 4, endpoint=False)
        for s in np.linspace(0, 2 * np.pi, 6, endpoint=False)]


@pytest.mark.parametrize("Gamma", [0.0, 1.0])
def test_circle_fields_V1_V2_V3_V5_have_full_rank_on_a_grid(Gamma):
    model = ReducedModel(fig3().replace(Gamma=Gamma), Circle(0.3))
    ranks = {lie.span_rank(model, z) for z in GRID}
    assert ranks == {4}


def test_bracket_of_a_field_with_itself_vanishes_and_is_antisymmetric():
    model = ReducedModel(fig3(), Circle(0.3))
    z = model.z
    XY = lie.bracket(model.V1, model.V2, z)
    YX = lie.bracket(model.V2, model.V1, z)
    F = ca.Function("F", [z, model.p], [XY + YX, lie.bracket(model.V1, model.V1, z)])
    a, b = F([0.1, 0.2, 0.3, 0.4], model.parameters())
    assert np.abs(np.asarray(a)).max() < 1e-15 and np.abs(np.asarray(b)).max() < 1e-15


RECIPROCATING = ReducedModel(ellipse(), Reciprocating(0.3, 0.1))


@pytest.mark.parametrize("s", [0.3, 1.0, 2.5, 4.0])
def test_reciprocating_fields_have_full_rank_away_from_the_turning_points(s):
    assert lie.span_rank(RECIPROCATING, [0.2, -0.1, 0.5, s]) == 4


@pytest.mark.parametrize("s", [np.pi / 2, 3 * np.pi / 2])
@pytest.mark.parametrize("alpha", np.linspace(0, 2 * np.pi, 5, endpoint=False))
def test_reciprocating_turning_point_rank_is_independent_of_alpha(s, alpha):
    """model-notes erratum: at s = pi/2 the paper's list V1..V6 has rank 3 for EVERY alpha
    (no condition A sin(alpha) + B cos(alpha) = 0 can arise) and rank 4 returns with [V2, V4],
    [V1, V5] or [V1, V6]."""
    z = [0.2, -0.1, alpha, s]
    assert lie.span_rank(RECIPROCATING, z, ("V1", "V2", "V3", "V4", "V5", "V6")) == 3
    for extra in ("V24", "V15", "V16"):
        assert lie.span_rank(RECIPROCATING, z, ("V1", "V2", "V4", extra)) == 4
