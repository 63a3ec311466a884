"""Theorem 1 (the mass fixed, the rotor alone): the fields of eq. rot_vect and where they lose rank.

The paper's surfaces eq. surf1, surf2 hold with A diagonal: the mass at the centre of the body
frame (fig3 has both centres of mass there). Points on the surfaces are found by root-finding in
alpha; points on their intersection come from eq. rot_sing (corrected, models/rotor.py).
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fluid_ocp.models import lie, rotor
from fluid_ocp.models.curves import Fixed
from fluid_ocp.models.parameters import fig3
from fluid_ocp.models.reduced import ReducedModel
from fluid_ocp.models.simulate import simulate_reduced

PARAMS = {"fig3": fig3(), "negative-Gamma": fig3().replace(Gamma=-0.6),
          "negative-chi": fig3().replace(nu=-0.15, Gamma=1.5), "a1>a2": fig3().replace(lambda1=2.0),
          "heavy-rotor": fig3().replace(I_r=2.0, I=0.8)}
ALL = ("V0", "V1", "V2", "V3")


def _model(prm):
    model = ReducedModel(prm, Fixed(0.0, 0.0))
    return model, model.parameters()


def _fields(model, p, q, names):
    values = lie.evaluate(model, q, p)
    return [values[n] for n in names]


def _random_points(n=6, seed=0):
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 3))


def test_fixed_mass_model_has_state_x_y_alpha_and_the_one_control_Omega():
    model, p = _model(fig3())
    assert model.state_names == ("x", "y", "alpha") and model.control_names == ("Omega",)
    assert model.f.size_in(0) == (3, 1) and model.f.size_in(1) == (1, 1) and model.V1 is None


@pytest.mark.parametrize("name", PARAMS)
def test_det_V0_V1_V3_is_surf1_times_minus_Ir3_over_a1sq_a2sq_b3(name):
    prm = PARAMS[name]
    model, p = _model(prm)
    scale = -prm.I_r**3 / (prm.a1**2 * prm.a2**2 * prm.b_bar**3)
    for q in _random_points():
        det = np.linalg.det(np.column_stack(_fields(model, p, q, ("V0", "V1", "V3"))))
        assert det == pytest.approx(scale * rotor.surf1(prm, p[:3], *q), rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("name", PARAMS)
def test_det_V1_V2_V3_is_surf2_times_minus_Ir4_over_a1sq_a2sq_b4(name):
    prm = PARAMS[name]
    model, p = _model(prm)
    scale = -prm.I_r**4 / (prm.a1**2 * prm.a2**2 * prm.b_bar**4)
    for q in _random_points():
        det = np.linalg.det(np.column_stack(_fields(model, p, q, ("V1", "V2", "V3"))))
        assert det == pytest.approx(scale * rotor.surf2(prm, p[:3], *q), rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("name", PARAMS)
def test_rank_is_3_off_the_surfaces(name):
    model, p = _model(PARAMS[name])
    for q in _random_points(seed=1):
        assert abs(rotor.surf1(PARAMS[name], p[:3], *q)) > 1e-3
        assert lie.rank(_fields(model, p, q, ("V0", "V1", "V3"))) == 3
        assert lie.rank(_fields(model, p, q, ("V1", "V2", "V3"))) == 3


def _on_surf1(prm, level_set, alpha):
    """Points of eq. surf1 = 2 D u w + B u + A w = 0: w = -B u / (2 D u + A)."""
    _, _, D, A, B = rotor._coefficients(prm)
    for u in (-0.7, -0.35, -0.2, 0.15, 0.5):
        yield rotor.from_body_components(prm, level_set, u, -B * u / (2 * D * u + A), alpha)


def _on_surf2(prm, level_set, alpha):
    """Points of eq. surf2 = 0, a circle in (u, w): centre -3 (a2 chi, a1 zeta) / (4 (a2 - a1)),
    radius sqrt(a1^2 zeta^2 + a2^2 chi^2) / (4 |a2 - a1|)."""
    a1, a2 = prm.a1, prm.a2
    d = a2 - a1
    cu, cw = -3 * a2 * prm.chi / (4 * d), -3 * a1 * prm.zeta / (4 * d)
    radius = math.hypot(a1 * prm.zeta, a2 * prm.chi) / (4 * abs(d))
    for t in (0.3, 1.9, 3.5, 5.1):
        yield rotor.from_body_components(prm, level_set, cu + radius * math.cos(t),
                                         cw + radius * math.sin(t), alpha)


@pytest.mark.parametrize("name", PARAMS)
@pytest.mark.parametrize("alpha", [0.0, 2.5])
def test_on_surf1_rank_of_V0_V1_V3_drops_to_2_and_the_whole_list_keeps_3(name, alpha):
    prm = PARAMS[name]
    model, p = _model(prm)
    points = [q for q in _on_surf1(prm, p[:3], alpha) if abs(rotor.surf2(prm, p[:3], *q)) > 1e-3]
    assert len(points) >= 4          # on surf1 only (fig3's u = -0.2 is on low_curve too)
    for q in points:
        assert abs(rotor.surf1(prm, p[:3], *q)) < 1e-12
        assert lie.rank(_fields(model, p, q, ("V0", "V1", "V3"))) == 2
        assert lie.rank(_fields(model, p, q, ("V1", "V2", "V3"))) == 3
        assert lie.rank(_fields(model, p, q, ALL)) == 3


@pytest.mark.parametrize("name", PARAMS)
@pytest.mark.parametrize("alpha", [0.0, 2.5])
def test_on_surf2_rank_of_V1_V2_V3_drops_to_2_and_the_whole_list_keeps_3(name, alpha):
    prm = PARAMS[name]
    model, p = _model(prm)
    points = [q for q in _on_surf2(prm, p[:3], alpha) if abs(rotor.surf1(prm, p[:3], *q)) > 1e-3]
    assert len(points) >= 3          # on surf2 only
    for q in points:
        assert abs(rotor.surf2(prm, p[:3], *q)) < 1e-12
        assert lie.rank(_fields(model, p, q, ("V1", "V2", "V3"))) == 2
        assert lie.rank(_fields(model, p, q, ("V0", "V1", "V3"))) == 3
        assert lie.rank(_fields(model, p, q, ALL)) == 3


@pytest.mark.parametrize("name", PARAMS)
@pytest.mark.parametrize("alpha", [0.0, 0.9, 4.0])
def test_points_from_rot_sing_lie_on_both_surfaces_and_lower_the_rank(name, alpha):
    """On eq. low_curve both surfaces vanish. The whole list loses rank (2) on the branches
    where V3 != 0; where V3 = 0, both determinants vanish with V3 and V0, V1, V2 still span
    (rank 3), so Theorem 1's exceptional set is smaller than low_curve."""
    prm = PARAMS[name]
    model, p = _model(prm)
    taus = rotor.rot_sing(prm)
    assert taus
    ranks = []
    for tau in taus:
        q = rotor.low_curve(prm, p[:3], tau, alpha)
        assert abs(rotor.surf1(prm, p[:3], *q)) < 1e-12 and abs(rotor.surf2(prm, p[:3], *q)) < 1e-12
        V0, V1, V2, V3 = _fields(model, p, q, ALL)
        assert lie.rank([V0, V1, V3]) == 2 and lie.rank([V1, V2, V3]) <= 2
        ranks.append(lie.rank([V0, V1, V2, V3]))
        assert ranks[-1] == (3 if np.linalg.norm(V3) < 1e-12 * np.linalg.norm(V1) else 2)
    assert 2 in ranks


def test_printed_rot_sing_misses_the_intersection():
    """docs/errata.md: the printed second equation of eq. rot_sing (shifts (A +- B)/(8 D),
    right-hand side 4 A B / (16 D)) meets the first at points that are on neither surface."""
    prm = fig3()
    model, p = _model(prm)
    a1, a2, D, A, B = rotor._coefficients(prm)
    d = a2 - a1
    c1, c2 = -3 * (a1 * prm.zeta + a2 * prm.chi) / (8 * d), -3 * (a1 * prm.zeta - a2 * prm.chi) / (8 * d)
    R = math.hypot(a1 * prm.zeta, a2 * prm.chi) * math.sqrt(2) / (8 * abs(d))

    def printed(t):
        t1, t2 = c1 + R * math.cos(t), c2 + R * math.sin(t)
        return (t1 + (A + B) / (8 * D)) ** 2 - (t2 - (A - B) / (8 * D)) ** 2 - 4 * A * B / (16 * D)

    grid = np.linspace(0, 2 * math.pi, 721)
    roots = [brentq(printed, grid[i], grid[i + 1]) for i in range(720) if printed(grid[i]) * printed(grid[i + 1]) < 0]
    assert roots
    for t in roots:
        q = rotor.low_curve(prm, p[:3], (c1 + R * math.cos(t), c2 + R * math.sin(t)), 0.9)
        assert abs(rotor.surf2(prm, p[:3], *q)) < 1e-12          # the first equation is right
        assert abs(rotor.surf1(prm, p[:3], *q)) > 1e-3           # the second is not
        assert lie.rank(_fields(model, p, q, ALL)) == 3


def test_at_Gamma_0_on_the_rest_level_set_the_rotor_alone_spans_one_direction():
    """The paper: for Gamma = 0 the rotor-only system is not controllable. On the level set of a
    body started at rest (p_x = p_y = K = 0 at Gamma = 0) the drift V0 vanishes, so do its
    brackets, and the rotor field V1 alone is left: rank 1 (not merely below 3)."""
    model, p = _model(fig3().replace(Gamma=0.0))
    assert p[:4] == [0.0, 0.0, 0.0, 0.0]                 # (p_x, p_y, K) = (-chi, -zeta, 0) at lambda = 0
    for q in _random_points(seed=3):
        V0, V1, V2, V3 = _fields(model, p, q, ALL)
        assert np.abs(np.concatenate([V0, V2, V3])).max() == 0.0 and np.linalg.norm(V1) > 0.1
        assert lie.rank([V0, V1, V2, V3]) == 1


def test_at_Gamma_0_off_the_rest_level_set_the_rotor_brackets_have_rank_3_but_the_drift_leaves():
    """On the level set (0.3, -0.1, 0.2) the same fields span R^3 at Gamma = 0: the rank
    condition holds there. What fails is the drift's recurrence, which the Rashevskii-Chow
    argument with drift needs: with the rotor still, the body carries its momentum away
    (1.76 from the start at t = 20, 18.5 at t = 200) and never comes back (docs/model-notes.md)."""
    model, _ = _model(fig3().replace(Gamma=0.0))
    p = model.parameters(level_set=(0.3, -0.1, 0.2))
    for q in _random_points(seed=3):
        fields = _fields(model, p, q, ALL)
        assert lie.rank(fields) == 3
        assert lie.rank(fields[:2]) == 2                 # V0 no longer vanishes
    t = np.linspace(0.0, 200.0, 201)
    _, z = simulate_reduced(model, [0.0, 0.0, 0.0], t, lambda _t: [0.0], p=p)
    distance = np.hypot(z[:, 0], z[:, 1])
    assert distance[20] == pytest.approx(1.76, abs=0.01) and distance[-1] == pytest.approx(18.5, abs=0.1)
    assert np.all(distance[40:] > distance[20])          # no return near the start


def test_mass_off_centre_still_gives_rank_3_at_generic_points():
    prm = fig3()
    model = ReducedModel(prm, Fixed(0.2, -0.1))
    p = model.parameters()
    for q in _random_points(seed=4):
        assert lie.rank(_fields(model, p, q, ALL)) == 3
