"""Lie-bracket ranks: Theorem 3 (circle) everywhere; the reciprocating law with its erratum."""
import casadi as ca
import numpy as np
import pytest

from fluid_ocp.models import lie
from fluid_ocp.models.curves import Circle, Reciprocating
from fluid_ocp.models.parameters import ellipse, fig3
from fluid_ocp.models.reduced import ReducedModel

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
    """docs/errata.md (Theorem 2): at s = pi/2 the paper's list V1..V6 has rank 3 for EVERY
    alpha (no condition A sin(alpha) + B cos(alpha) = 0 can arise)."""
    z = [0.2, -0.1, alpha, s]
    assert lie.span_rank(RECIPROCATING, z, ("V1", "V2", "V3", "V4", "V5", "V6")) == 3


# which next-level bracket restores rank 4 at the turning point s = pi/2, by line direction:
# [V2, V4] (= [V1, V5], test_V24_and_V15_are_one_field) always; [V1, V6] only off the body axes
# (k1 k2 != 0), and then only weakly (test_V16_restores_rank_4_only_weakly)
RESTORES = [((0.3, 0.1), "V24", 4), ((0.3, 0.1), "V16", 4),
            ((0.3, 0.0), "V24", 4), ((0.3, 0.0), "V16", 3),
            ((0.0, 0.3), "V24", 4), ((0.0, 0.3), "V16", 3)]


@pytest.mark.parametrize("k, extra, expected", RESTORES,
                         ids=[f"k={k[0]},{k[1]}-{e}" for k, e, _ in RESTORES])
@pytest.mark.parametrize("alpha", [0.0, 2.0])
def test_bracket_restoring_rank_4_at_the_turning_point(k, extra, expected, alpha):
    model = ReducedModel(ellipse(), Reciprocating(*k))
    assert lie.span_rank(model, [0.2, -0.1, alpha, np.pi / 2], ("V1", "V2", "V4", extra)) == expected


@pytest.mark.parametrize("k", [(0.3, 0.1), (0.2, 0.1), (0.3, 0.0)])
@pytest.mark.parametrize("z", [[0.2, -0.1, 0.0, np.pi / 2], [0.1, 0.3, 1.0, 0.7]])
def test_V24_and_V15_are_one_field(k, z):
    """[V2, [V1, V3]] = [V1, [V2, V3]] by the Jacobi identity ([V3, V3] = 0), so "[V2, V4] or
    [V1, V5]" offers no second alternative. Equal to rounding (1e-16 of the field here)."""
    v = lie.evaluate(ReducedModel(ellipse(), Reciprocating(*k)), z)
    assert np.linalg.norm(v["V24"]) > 1e-8
    assert np.abs(v["V24"] - v["V15"]).max() <= 1e-12 * np.abs(v["V24"]).max()


@pytest.mark.parametrize("params, ratio_V16, ratio_V24", [(fig3(), 1.512e-4, 0.2393), (ellipse(), 2.809e-5, 0.1481)],
                         ids=["fig3", "ellipse"])
@pytest.mark.parametrize("alpha", [0.0, 2.0])
def test_V16_restores_rank_4_only_weakly(params, ratio_V16, ratio_V24, alpha):
    """At the turning point s = pi/2 of the line k = (0.2, 0.1), {V1, V2, V4, [V1, V6]} has
    rank 4 with a smallest-to-largest singular value (normalized fields) of 1.5e-4 on fig3's
    body and 2.8e-5 on the ellipse, against 0.24 and 0.15 with [V2, V4] instead: independent,
    but barely. The same for every alpha (the brackets of V1, V2 do not depend on it)."""
    model = ReducedModel(params, Reciprocating(0.2, 0.1))
    v = lie.evaluate(model, [0.2, -0.1, alpha, np.pi / 2])
    assert lie.independence([v[n] for n in ("V1", "V2", "V4", "V16")]) == pytest.approx(ratio_V16, rel=1e-3)
    assert lie.independence([v[n] for n in ("V1", "V2", "V4", "V24")]) == pytest.approx(ratio_V24, rel=1e-3)


@pytest.mark.parametrize("scale", [1e-11, 1.0, 1e11])
def test_rank_does_not_depend_on_the_length_of_each_vector(scale):
    """Normalized columns: a short or long but independent field still counts, a dependent
    one never does (unnormalized, 1e-11 * e3 would fall below rtol * the largest)."""
    e1, e2, e3 = np.eye(3)
    assert lie.rank([e1, e2, scale * e3]) == 3
    assert lie.rank([e1, e2, scale * (e1 + 2 * e2)]) == 2


def test_rank_ignores_rounding_noise_of_a_vanishing_field():
    """A field that vanishes to rounding (1e-20 beside 1) is not a direction."""
    e1, e2 = np.eye(3)[:2]
    assert lie.rank([e1, e2, np.array([3e-21, -1e-20, 2e-21])]) == 2
    assert lie.rank([np.zeros(3), np.zeros(3)]) == 0
