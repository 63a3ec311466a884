"""The order of the gait-plan starts: different basins first (problems.starts.diverse_order)."""
from __future__ import annotations

import itertools

import pytest

from fluid_ocp.models.gaits import Gait
from fluid_ocp.problems.starts import NEAR, Plan, _family, _signs, diverse_order


def _plans() -> list[Plan]:
    """Reciprocating gaits of 3 periods x 4 phases x both rotor signs and circling gaits of both
    directions, with horizons that put look-alike plans next to each other; sorted by horizon."""
    def plan(gait, rotor, horizon):          # turn 0.5, then swim to reach `horizon`
        return Plan(gait, None, 0.5, rotor, (horizon - 0.5) / gait.period)
    out = []
    for k, (T, om, ph) in enumerate(itertools.product((1.0, 2.0, 3.0), (3.0, -3.0), (0.0, 0.125, 0.25, 0.375))):
        out.append(plan(Gait(T, (0.0, 3.0), (0.0, om), (0.0, ph)), -om, 4.0 + 0.01 * k))
    for k, d in enumerate((3.0, -3.0)):
        out.append(plan(Gait(2.0, (d, 0.0), (0.0, 0.0)), 3.0, 4.5 + 0.01 * k))
    out.append(plan(Gait(0.5, (0.0, 3.0), (0.0, 3.0), (0.0, 0.25)), -3.0, 4.0 * (NEAR + 1)))
    return sorted(out, key=lambda pl: pl.horizon)


def test_the_order_is_a_permutation_with_the_shortest_plan_first():
    plans = _plans()
    order = diverse_order(plans)
    assert sorted(map(id, order)) == sorted(map(id, plans)) and order[0] is plans[0]


def test_the_first_plans_are_one_of_each_family():
    plans = _plans()
    near = [pl for pl in plans if pl.horizon <= NEAR * plans[0].horizon]
    families = len({_family(pl) for pl in near})
    assert families == 4
    assert len({_family(pl) for pl in diverse_order(plans)[:families]}) == families


@pytest.mark.parametrize("rank", [0, 1])
def test_a_family_alternates_its_sign_variants(rank):
    """Within a family, the mirror image comes before a second plan of the same signs."""
    order = diverse_order(_plans())
    for family in {_family(pl) for pl in order}:
        members = [pl for pl in order if _family(pl) == family]
        if len(members) >= rank + 2:
            assert _signs(members[rank]) != _signs(members[rank + 1]) or len({_signs(m) for m in members}) == 1


def test_a_plan_far_slower_than_the_shortest_comes_after_the_near_ones():
    order = diverse_order(_plans())
    assert order[-1].gait.period == 0.5


def test_spins_follow_the_first_plans_on_a_closed_curve_and_keep_the_seeded_starts():
    import numpy as np

    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build, start_sequence
    from fluid_ocp.problems.starts import SPIN_AFTER, SWITCH_AT, StartSequence

    built = build(load_problem("transfer-gamma0"))
    seq = start_sequence(built)
    b, n_plans, n_spins = built.spec.bounds, len(seq.plans), len(seq.spins)
    assert n_spins == 8 + 8 and n_plans > SPIN_AFTER         # 8 spins, then 8 switched spins
    assert seq.describe(SPIN_AFTER).startswith("plan") and seq.describe(SPIN_AFTER + 1).startswith("spin 0")
    assert seq.describe(SPIN_AFTER + n_spins + 1).startswith(f"plan {SPIN_AFTER}:")
    spin = seq(built.problem, SPIN_AFTER + 1)              # s' = 0.25 sdot_max, rotor at +Omega_max
    assert spin.tf == pytest.approx(0.7 * seq.horizon)
    assert np.allclose(spin.control(np.array([0.0, spin.tf / 2])), [[0.25 * b["sdot_max"], b["Omega_max"]]] * 2)
    # the first switched spin: s' = 0.25 sdot_max, the rotor at +Omega_max, then at -Omega_max
    # from SWITCH_AT of its horizon (0.7 x the estimate)
    switched = seq(built.problem, SPIN_AFTER + 1 + 8)
    assert seq.describe(SPIN_AFTER + 1 + 8).endswith(f"then -1 Omega_max from {SWITCH_AT:g} of it")
    assert switched.tf == pytest.approx(0.7 * seq.horizon)
    before, after = 0.99 * SWITCH_AT * switched.tf, 1.01 * SWITCH_AT * switched.tf
    assert np.allclose(switched.control(np.array([before, after])),
                       [[0.25 * b["sdot_max"], b["Omega_max"]], [0.25 * b["sdot_max"], -b["Omega_max"]]])
    # the seeded starts are the same as without spins (their random stream depends on their number)
    plain = StartSequence(list(built.plans), built.spec, built.spec.solver["seed"], built.problem.tf_initial)
    plain.spins = []
    first_seeded = 1 + n_plans + n_spins
    assert seq.describe(first_seeded) == "seeded 0" == plain.describe(1 + n_plans)
    a, c = seq(built.problem, first_seeded), plain(built.problem, 1 + n_plans)
    assert a.tf == c.tf and np.array_equal(a.control(np.linspace(0, a.tf, 7)), c.control(np.linspace(0, c.tf, 7)))


def test_a_bounded_curve_has_no_spins():
    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build, start_sequence

    seq = start_sequence(build(load_problem("transfer-slider")))
    assert seq.spins == [] and seq.describe(len(seq.plans) + 1) == "seeded 0"


def test_the_plans_of_a_problem_built_again_are_remembered_and_those_of_another_are_not():
    import numpy as np

    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import _plan_memo, build
    from fluid_ocp.problems.starts import plans

    spec = load_problem("transfer-circle").with_overrides({"parameters.Gamma": 0.35})
    first = build(spec)
    again = build(load_problem("transfer-circle").with_overrides({"parameters.Gamma": 0.35}))
    assert again.plans is first.plans                      # the memo's tuple, not planned again
    other = build(spec.with_overrides({"parameters.Gamma": 0.45}))
    assert other.plans is not first.plans
    # the remembered plans are the plans: planned afresh they give the same horizons
    fresh = plans(spec, first.model, first.p, np.zeros(first.model.nz))
    assert [p.horizon for p in fresh] == [p.horizon for p in first.plans]
    assert first.problem.tf_guess == again.problem.tf_guess
    assert len(_plan_memo) <= 32
