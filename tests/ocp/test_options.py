"""The options objects (ocp.options, and the retry policy): frozen, checked when made, routed
from flat keywords by their own field names."""
import dataclasses
import pickle

import pytest
from ocp_cases import bryson_denham

from fluid_ocp import ocp
from fluid_ocp.ocp.options import KEYWORDS, from_keywords

BAD = [
    (ocp.Discretization, "method", "shooting"),
    (ocp.Discretization, "degree", 0),
    (ocp.Discretization, "degree", 10),
    (ocp.Discretization, "degree", 2.5),
    (ocp.Discretization, "scheme", "lobatto"),
    (ocp.Discretization, "controls", "spline"),
    (ocp.Discretization, "substeps", 0),
    (ocp.Discretization, "check_points", -1),
    (ocp.Discretization, "expand", "yes"),
    (ocp.Discretization, "derivatives", "finite-differences"),
    (ocp.Discretization, "compile", 1),
    (ocp.Discretization, "threads", 0),
    (ocp.SolverOptions, "nlp", "snopt"),
    (ocp.SolverOptions, "ipopt", {1: 2}),
    (ocp.SolverOptions, "fatrop", "max_iter=3"),
    (ocp.SolverOptions, "verbose", None),
    (ocp.SolverOptions, "max_seconds", 0.0),
    (ocp.SolverOptions, "max_seconds", float("inf")),
    (ocp.SolverOptions, "scaling", 1),
    (ocp.SolverOptions, "verify", "no"),
    (ocp.SolverOptions, "fatrop_derivatives", "exact"),
    (ocp.Retry, "count", -1),
    (ocp.Retry, "seconds", 0.0),
    (ocp.Retry, "steps", ("perturbed", "restart")),
    (ocp.Retry, "steps", ("horizon", "horizon")),
]


@pytest.mark.parametrize("cls, field, value", BAD, ids=[f"{c.__name__}.{f}={v!r}" for c, f, v in BAD])
def test_a_bad_value_is_a_value_error_naming_the_field(cls, field, value):
    with pytest.raises(ValueError, match=rf"^{cls.__name__}\.{field}\b"):
        cls(**{field: value})


@pytest.mark.parametrize("changes, message", [
    (dict(method="multiple-shooting", substeps=4, check_points=2), r"check_points \+ 1 must divide substeps"),
    (dict(method="collocation", degree=1, controls="continuous"), r"controls='continuous' needs degree >= 2"),
], ids=["shooting", "collocation"])
def test_a_transcription_refuses_what_it_cannot_take_when_the_discretization_is_made(changes, message):
    with pytest.raises(ValueError, match=rf"^Discretization\.{message}"):
        ocp.Discretization(**changes)


def test_fatrop_refuses_scaling_when_the_options_are_made():
    with pytest.raises(ValueError, match=r"^SolverOptions\.scaling"):
        ocp.SolverOptions(nlp="fatrop", scaling=True)


def test_the_defaults_are_the_engines():
    assert dataclasses.asdict(ocp.Discretization()) == dict(
        method="multiple-shooting", degree=3, scheme="legendre", controls="constant", substeps=1,
        check_points=0, expand=True, derivatives="structured", compile=None, threads=1)
    assert dataclasses.asdict(ocp.SolverOptions()) == dict(
        nlp="ipopt", ipopt={}, fatrop={}, verbose=False, max_seconds=None, scaling=False,
        verify=True, fatrop_derivatives="structured")


def test_options_are_frozen_and_own_a_copy_of_the_solvers_dicts():
    given = {"max_iter": 5}
    options = ocp.SolverOptions(ipopt=given)
    given["max_iter"] = 7
    assert options.ipopt == {"max_iter": 5}
    with pytest.raises(TypeError, match="read-only"):
        options.ipopt["tol"] = 1e-3
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.verify = False
    with pytest.raises(dataclasses.FrozenInstanceError):
        ocp.Discretization().degree = 2


def test_options_pickle_to_equal_objects_for_the_worker_processes():
    discretization = ocp.Discretization(method="collocation", degree=2, compile=True)
    solver = ocp.SolverOptions(nlp="fatrop", ipopt={"max_iter": 5}, max_seconds=3.0)
    assert pickle.loads(pickle.dumps(discretization)) == discretization
    back = pickle.loads(pickle.dumps(solver))
    assert back == solver and hash(back) == hash(solver)
    with pytest.raises(TypeError, match="read-only"):
        back.ipopt["max_iter"] = 6
    assert {discretization: 1}[ocp.Discretization(method="collocation", degree=2, compile=True)] == 1


def test_keywords_are_routed_by_the_fields_of_each_object():
    assert not set(KEYWORDS[ocp.Discretization]) & set(KEYWORDS[ocp.SolverOptions])
    base = ocp.SolverOptions(verbose=True)
    d, s = from_keywords({"degree": 2, "method": "collocation", "verify": False}, solver=base)
    assert d == ocp.Discretization(method="collocation", degree=2)
    assert s == ocp.SolverOptions(verbose=True, verify=False)


def test_an_unknown_keyword_is_a_type_error_at_once_naming_the_valid_ones():
    with pytest.raises(TypeError, match=r"solve\(\) got unknown keyword arguments \['retry_secs'\].*"
                                        r"'substeps'.*'max_seconds'"):
        ocp.solve(None, retry_secs=3)           # before anything reads the (missing) problem


def test_flat_keywords_and_objects_give_the_same_solve():
    flat = ocp.solve(bryson_denham(), intervals=12, method="collocation", degree=2, verify=False)
    objects = ocp.solve(bryson_denham(), intervals=12,
                        discretization=ocp.Discretization(method="collocation", degree=2),
                        solver=ocp.SolverOptions(verify=False))
    assert flat.method == objects.method == "collocation" and flat.options["degree"] == 2
    assert flat.objective == objects.objective and flat.stats["iterations"] == objects.stats["iterations"]
    assert flat.verification == {} == objects.verification


@pytest.mark.parametrize("cls", [ocp.Discretization, ocp.SolverOptions])
def test_every_field_is_documented_in_its_class_and_in_the_front_door(cls):
    for field in KEYWORDS[cls]:
        assert f"\n    {field} :" in cls.__doc__, field
        assert f"``{field}``" in ocp.solve.__doc__, field
