"""The reduced model (eq. kinem_1) against the full momentum-form model, and at Gamma = 0."""
import numpy as np
import pytest

from fluid_ocp.models import full
from fluid_ocp.models.curves import Circle, Fixed, Reciprocating, Slider
from fluid_ocp.models.parameters import ellipse, fig3
from fluid_ocp.models.reduced import ReducedModel
from fluid_ocp.models.simulate import simulate_full_on_curve, simulate_reduced

from smooth_signals import SmoothSignal

CURVES = {"circle": Circle(0.3), "slider": Slider(0.6, (0.05, -0.02), 0.3),
          "reciprocating": Reciprocating(0.25, -0.1)}


@pytest.mark.parametrize("curve", CURVES.values(), ids=CURVES.keys())
@pytest.mark.parametrize("Gamma", [0.0, 0.3, 2.0])
def test_reduced_and_full_models_agree_under_the_same_controls(curve, Gamma):
    rng = np.random.default_rng(7)
    model = ReducedModel(ellipse(Gamma=Gamma), curve)
    sdot, Omega = SmoothSignal(rng, 0.0, 1.0), SmoothSignal(rng, 0.2, 3.0)
    controls = lambda t: [sdot(t), Omega(t)]
    level_set = (0.1, -0.3, 0.2)        # not the rest level set: V0 is active even at Gamma = 0
    z0 = [0.2, -0.1, 0.4, 0.1]
    t = np.linspace(0.0, 20.0, 81)
    _, z = simulate_reduced(model, z0, t, controls, p=model.parameters(level_set, Gamma))
    _, q = simulate_full_on_curve(model, z0, t, controls, level_set)
    assert np.abs(z[:, :3] - q[:, 3:6]).max() <= 1e-8
    assert np.abs(z[:, 3] - q[:, 6]).max() <= 1e-8
    assert np.abs(z[-1, :2] - z[0, :2]).max() > 0.05   # it moved


def test_reduced_field_is_the_sum_of_V0_V1_V2():
    # kinem_1 is formed as ONE inertia solve of P - u; the fields are three separate solves
    model = ReducedModel(fig3(), Circle(0.3))
    z, u, p = [0.1, 0.2, 0.3, 0.4], [0.7, -1.1], model.parameters()
    V0, V1, V2 = (np.asarray(v).ravel() for v in model.fields(z, p))
    assert np.asarray(model.f(z, u, p)).ravel() == pytest.approx(V0 + 0.7 * V1 - 1.1 * V2, abs=1e-15)


def test_fixed_mass_field_is_V0_plus_V2_Omega():
    model = ReducedModel(ellipse(Gamma=0.7), Fixed(0.1, -0.2))
    z, p = [0.1, 0.2, 0.3], model.parameters((0.1, -0.3, 0.2), 0.7)
    V0, V2 = (np.asarray(v).ravel() for v in model.fields(z, p))
    assert np.abs(V2).max() > 1e-3      # the rotor turns the body
    assert np.asarray(model.f(z, [1.3], p)).ravel() == pytest.approx(V0 + 1.3 * V2, abs=1e-15)


@pytest.mark.parametrize("curve", CURVES.values(), ids=CURVES.keys())
def test_drift_vanishes_on_the_rest_level_set_at_gamma_zero(curve):
    model = ReducedModel(fig3().replace(Gamma=0.0), curve)
    rng = np.random.default_rng(3)
    for z in rng.uniform(-2, 2, (20, 4)):
        V0 = np.asarray(model.fields(z, model.parameters())[0]).ravel()
        assert np.abs(V0).max() == 0.0


@pytest.mark.parametrize("curve", CURVES.values(), ids=CURVES.keys())
def test_reduced_model_is_finite_and_continuous_as_gamma_goes_to_zero(curve):
    model = ReducedModel(fig3(), curve)
    z, u = [0.4, -0.3, 1.1, 0.2], [0.5, 0.8]

    def f(Gamma):  # on the rest level set of each Gamma: p_x = -chi, p_y = -zeta, K = 0
        return np.asarray(model.f(z, u, model.parameters(Gamma=Gamma))).ravel()

    at0 = f(0.0)
    assert np.all(np.isfinite(at0))
    for Gamma in (1e-4, -1e-4, 1e-8, -1e-8):
        # the field is smooth in Gamma: the difference shrinks linearly with Gamma
        assert np.abs(f(Gamma) - at0).max() <= 10 * abs(Gamma)
    assert np.abs(f(1e-4) - at0).max() > 0   # Gamma really enters


# one kind of curve with two sets of numbers: (the model's own curve, another body's curve)
SAME_KIND = {
    "circle": (Circle(0.3), Circle(0.45)),
    "slider": (Slider(0.6, (0.05, -0.02), 0.3), Slider(1.1, (-0.03, 0.04), 0.2)),
    "slider-through-centre": (Slider(0.0, (0.0, 0.0), 0.3), Slider(0.0, (0.0, 0.0), 0.6)),
    "reciprocating": (Reciprocating(0.25, -0.1), Reciprocating(-0.15, 0.3)),
    "fixed": (Fixed(0.1, -0.2), Fixed(-0.05, 0.15)),
}


def _dense_field(prm, curve, z, u, level_set):
    """eq. kinem_1 written out: Q A^-1 (P - u) with A the 3x3 matrix of Section 2 solved densely."""
    x, y, alpha = z[:3]
    s = z[3] if curve.moving else 0.0
    sdot, Omega = (u[0], u[1]) if curve.moving else (0.0, u[0])
    xi, eta, dxi, deta = (float(v) for v in curve.function()(s))
    A = np.array([[prm.a1, 0.0, -prm.m * eta], [0.0, prm.a2, prm.m * xi],
                  [-prm.m * eta, prm.m * xi, prm.b(xi, eta)]])
    P = full.momenta_on_level_set(prm, x, y, alpha, level_set)
    gyro = np.array([prm.m * dxi * sdot, prm.m * deta * sdot,
                     prm.m * (xi * deta - eta * dxi) * sdot + prm.I_r * Omega])
    v1, v2, omega = np.linalg.solve(A, P - gyro)
    c, sn = np.cos(alpha), np.sin(alpha)
    return np.array([v1 * c - v2 * sn, v1 * sn + v2 * c, omega, *([sdot] if curve.moving else [])])


@pytest.mark.parametrize("kind", SAME_KIND)
def test_one_function_serves_every_body_on_a_kind_of_curve(kind):
    """The model of one body, given another body's p (its numbers and its curve's), is that
    body's eq. kinem_1: the functions of the two models are the same, number for number."""
    own, other = SAME_KIND[kind]
    model = ReducedModel(fig3(), own)
    body = ellipse(1.0, 0.6, Gamma=0.7, mu=0.1, nu=-0.05)
    twin = ReducedModel(body, other)
    assert model.f.serialize() == twin.f.serialize()
    assert model.fields.serialize() == twin.fields.serialize()
    rng = np.random.default_rng(11)
    level_set = (0.1, -0.3, 0.2)
    p = twin.parameters(level_set, body.Gamma)
    for _ in range(5):
        z, u = rng.uniform(-1, 1, model.nz), rng.uniform(-2, 2, model.nu)
        got = np.asarray(model.f(z, u, p)).ravel()
        assert got == pytest.approx(_dense_field(body, other, z, u, level_set), rel=1e-13, abs=1e-14)


def test_a_curve_coefficient_that_vanishes_is_structure():
    """A slider through the centre folds its zero offset and angle away (a kernel of its own);
    any other slider keeps them as parameters."""
    through = ReducedModel(fig3(), Slider(0.0, (0.0, 0.0), 0.3))
    offset = ReducedModel(fig3(), Slider(0.0, (0.05, 0.0), 0.3))
    assert through.f.serialize() != offset.f.serialize()
    assert through.f.n_instructions() < offset.f.n_instructions()
    assert through.structure == offset.structure == "kinem_1_slider"
