"""Parameter validation (one test per rule) and the derived coefficients in closed form."""
import math

import pytest

from fluid_ocp.models.parameters import NAMES, ParameterError, Parameters, ellipse, fig3, named

BASE = dict(M=1.0, I=0.5, m=1.0, m_r=0.5, I_r=1.0, lambda1=0.5, lambda2=1.5, lambda6=0.5,
            rho=1.0, Gamma=1.0, mu=0.2, nu=0.1)


@pytest.mark.parametrize("key", ["M", "I", "m", "m_r", "I_r", "rho"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_non_positive_mass_or_inertia_is_rejected_by_name(key, value):
    with pytest.raises(ParameterError, match=rf"parameter {key}: must be > 0"):
        Parameters(**{**BASE, key: value})


@pytest.mark.parametrize("key", ["lambda1", "lambda2", "lambda6"])
def test_negative_added_mass_is_rejected_by_name(key):
    with pytest.raises(ParameterError, match=rf"parameter {key}: must be >= 0"):
        Parameters(**{**BASE, key: -0.1})


@pytest.mark.parametrize("key", ["M", "lambda2", "Gamma", "mu"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_value_is_rejected_by_name(key, value):
    with pytest.raises(ParameterError, match=rf"parameter {key}: must be finite"):
        Parameters(**{**BASE, key: value})


@pytest.mark.parametrize("value", ["1.0", None, True])
def test_non_numeric_value_is_rejected(value):
    with pytest.raises(ParameterError, match=r"parameter Gamma: expected a number"):
        Parameters(**{**BASE, "Gamma": value})


def test_unknown_name_is_rejected():
    with pytest.raises(ParameterError, match=r"parameter Gama: unknown name"):
        Parameters.from_dict({**BASE, "Gama": 1.0})


def test_missing_name_is_rejected():
    values = dict(BASE)
    del values["lambda6"]
    with pytest.raises(ParameterError, match=r"parameter lambda6: missing"):
        Parameters.from_dict(values)


@pytest.mark.parametrize("axis", ["xi", "eta"])
def test_centre_of_mass_constraint_is_enforced(axis):
    with pytest.raises(ParameterError, match=rf"parameter {axis}_b: .*M\*{axis}_b \+ m_r\*{axis}_r"):
        Parameters(**{**BASE, f"{axis}_r": 0.2, f"{axis}_b": 0.0})


def test_centred_places_the_body_centre_of_mass():
    p = Parameters.centred(**BASE, xi_r=0.2, eta_r=-0.1)
    assert p.M * p.xi_b + p.m_r * p.xi_r == pytest.approx(0.0, abs=1e-15)
    assert p.M * p.eta_b + p.m_r * p.eta_r == pytest.approx(0.0, abs=1e-15)


def test_parameters_are_immutable():
    with pytest.raises(AttributeError):
        fig3().Gamma = 2.0


def test_fig3_has_the_papers_dimensionless_values():
    p = fig3()
    assert (p.chi, p.zeta, p.lam, p.I_r, p.m, p.b_bar) == pytest.approx((0.1, 0.2, 1.0, 1.0, 1.0, 2.0))
    assert p.a1 != p.a2


def test_derived_coefficients_in_closed_form():
    p = Parameters.centred(**{**BASE, "rho": 2.0, "Gamma": -0.5}, xi_r=0.3)
    assert p.a1 == 1.0 + 1.0 + 0.5 + 0.5 and p.a2 == 1.0 + 1.0 + 0.5 + 1.5
    assert p.b_bar == pytest.approx(1.0 * 0.15**2 + 0.5 + 0.5 * 0.3**2 + 1.0 + 0.5)
    assert p.b(0.1, 0.2) == pytest.approx(p.b_bar + 1.0 * 0.05)
    assert (p.lam, p.zeta, p.chi) == pytest.approx((-1.0, -0.2, -0.1))
    assert p.sigma == pytest.approx(math.sqrt(0.05))
    # Prop. 4.1: centre (zeta/lambda, -chi/lambda), radius sigma/|lambda|, both free of Gamma
    assert p.rest_centre == pytest.approx((p.zeta / p.lam, -p.chi / p.lam))
    assert p.rest_radius == pytest.approx(p.sigma / abs(p.lam))


def test_round_trip_through_the_results_names():
    p = ellipse()
    assert tuple(p.to_dict()) == NAMES
    assert Parameters.from_dict(p.to_dict()) == p


def test_ellipse_added_masses_are_the_standard_ones():
    p = ellipse(a=1.0, b=0.5, rho=1.0)
    assert (p.lambda1, p.lambda2, p.lambda6) == pytest.approx(
        (math.pi * 0.25, math.pi, math.pi * 0.75**2 / 8))
    assert p.xi_r != 0 and p.xi_b != 0   # off-centre rotor: the body frame is not at O_b


@pytest.mark.parametrize("a, b, rho", [(1.0, 0.5, 1.0), (1.0, 0.25, 1.3)])
def test_ellipse_body_weighs_0_8_of_the_fluid_it_displaces(a, b, rho):
    """models.parameters.ellipse: shell, internal mass and rotor are 0.5, 0.1 and 0.2 of
    rho pi a b, 0.8 in all (the docstring once called the body neutrally buoyant)."""
    p = ellipse(a=a, b=b, rho=rho)
    displaced = rho * math.pi * a * b
    assert (p.M, p.m, p.m_r) == pytest.approx((0.5 * displaced, 0.1 * displaced, 0.2 * displaced), rel=1e-15)
    assert p.M + p.m + p.m_r == pytest.approx(0.8 * displaced, rel=1e-15)


def test_unknown_named_set_is_rejected():
    with pytest.raises(ParameterError, match=r"parameter set: unknown set 'fig4'"):
        named("fig4")
