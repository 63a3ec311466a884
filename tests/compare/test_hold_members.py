"""Holding is never worse than the paper's scheme, and the box holds between the nodes.

Inside the disc every exact hold on a circle is a member of the Appendix-A family, and psi0
picks where on its periodic orbit it starts (models.analytic.members scans it on both
branches). The optimizer is started from the best members, so its effort (exact for its
zero-order-hold controls) is at most the best member's, and the full-model re-simulation of
its controls stays within hold.tolerance + 1 % on every axis over the whole horizon. Cases:
fig3, hold-circle, hold-ellipse (the `ellipse` parameter set, r = 0.61 sigma, horizon 12) and
hold-slider (Appendix B: the scan runs over rho0 and psi0 on both halves of the line).
"""
import math

import numpy as np
import pytest

from fluid_ocp import problems
from fluid_ocp.models.analytic import phi_const, rho_const
from fluid_ocp.models.analytic.members import best_members, line_window_effort, member_effort, wrap_angle
from fluid_ocp.problems import seeds
from fluid_ocp.problems.holdbox import box_reason
from fluid_ocp.problems.solve import solve

CASES = ("fig3", "hold-circle", "hold-ellipse", "hold-slider")
CIRCLES = CASES[:3]


@pytest.fixture(scope="module")
def solved():
    cache = {}

    def get(name):
        if name not in cache:
            spec = problems.load_problem(name)
            cache[name] = (spec, solve(spec).record, seeds.members(spec))
        return cache[name]
    return get


def _scan_args(spec):
    x, y = spec.hold["point"]
    b = spec.bounds
    return (spec.params, spec.curve.radius, x, y, spec.hold["horizon"]), dict(
        weight=spec.hold["weight"], omega_max=b["Omega_max"], sdot_max=b["sdot_max"],
        level_set=spec.level_set())


@pytest.mark.parametrize("name", CASES)
def test_optimal_effort_is_at_most_the_best_scanned_member(solved, name):
    spec, rec, found = solved(name)
    assert rec["status"] == "solved" and found
    best = found[0].effort
    assert rec["objective"] <= best * (1 + 1e-6)
    assert rec["analytic_starts"][0]["effort"] == pytest.approx(best, rel=1e-12)


@pytest.mark.parametrize("name", CASES)
def test_full_model_box_deviation_over_the_horizon_is_within_the_tolerance(solved, name):
    spec, rec, _ = solved(name)
    dev = rec["verification"]["full_model_box_deviation"]
    assert len(dev) == 2 and max(dev) <= spec.hold["tolerance"] * 1.01
    assert box_reason(rec) is None


@pytest.mark.parametrize("name", CIRCLES)
def test_scan_beats_a_brute_force_grid_of_psi0_and_the_papers_member(name):
    spec = problems.load_problem(name)
    args, kw = _scan_args(spec)
    best = best_members(*args, **kw)[0]
    horizon, weight = spec.hold["horizon"], spec.hold["weight"]
    grid = []                                   # independent: 32 members built one by one
    for branch in (1, 2):
        for psi0 in np.linspace(-math.pi, math.pi, 16, endpoint=False):
            c = rho_const(*args[:4], branch=branch, psi0=float(psi0), level_set=kw["level_set"])
            effort, peak_O, peak_s = member_effort(c, horizon, weight)
            if peak_O <= kw["omega_max"] and peak_s <= kw["sdot_max"]:
                grid.append(effort)
    paper = member_effort(rho_const(*args[:4], branch=1, psi0=0.0, level_set=kw["level_set"]),
                          horizon, weight)[0]
    assert best.effort <= min(grid) * (1 + 1e-9) and best.effort < paper
    assert min(grid) - best.effort < 0.05 * (paper - best.effort)     # the grid is close, not better


def test_line_scan_beats_a_brute_force_grid_of_rho0_and_psi0():
    spec = problems.load_problem("hold-slider")
    best = seeds.members(spec)[0]
    x, y = spec.hold["point"]
    b, s_max, horizon = spec.bounds, spec.curve.s_max, spec.hold["horizon"]
    phi0 = spec.curve.angle + best.control.geometry.phi_bar
    grid = []
    for rho0 in (0.3, 0.6, 0.9, 1.1):
        for psi0 in np.linspace(-math.pi, math.pi, 8, endpoint=False):
            c = phi_const(spec.params, phi0, x, y, rho0, psi0=float(psi0), t_max=horizon,
                          level_set=spec.level_set())
            if c.horizon < horizon:
                continue
            effort, peak_O, peak_r, peak_rho = line_window_effort(c, horizon, spec.hold["weight"])
            if peak_O <= b["Omega_max"] and peak_r <= b["sdot_max"] and peak_rho <= s_max:
                grid.append(effort)
    assert grid and best.effort <= min(grid)
    assert best.peak_abs_Omega <= b["Omega_max"] and best.peak_abs_sdot <= b["sdot_max"]


def test_a_members_effort_agrees_with_the_ode_form_of_eq_rho123():
    spec = problems.load_problem("hold-ellipse")
    args, kw = _scan_args(spec)
    best = best_members(*args, **kw)[0]
    ode = rho_const(*args[:4], branch=best.branch, psi0=best.psi0, method="ode", periods=1.2,
                    level_set=kw["level_set"])
    assert member_effort(ode, spec.hold["horizon"], spec.hold["weight"])[0] == pytest.approx(best.effort, rel=1e-7)


def test_a_hold_that_leaves_the_box_between_nodes_is_not_solved():
    # coarse grid, check points off: IPOPT converges with the box at the nodes, the full model
    # leaves it between them (4.5e-4 against the tolerance 1e-4 at N = 40, more at N = 20)
    spec = problems.load_problem("hold-ellipse").with_overrides({"hold.check_points": 0})
    rec = solve(spec, intervals=20).record
    assert rec["converged"] and not rec["success"] and rec["status"] == "unverified"
    assert max(rec["verification"]["full_model_box_deviation"]) > 1.01 * spec.hold["tolerance"]
    assert "hold box" in rec["status_reason"]


@pytest.mark.parametrize("value, expected", [(1.02e-4, True), (1.005e-4, False)])
def test_box_clause_allows_one_percent_of_the_tolerance(value, expected):
    record = {"kind": "hold", "hold": {"tolerance": 1e-4},
              "verification": {"full_model_box_deviation": [0.5e-4, value]}}
    assert (box_reason(record) is not None) is expected


@pytest.mark.parametrize("a, wrapped", [(-123.42, -123.42 + 40 * math.pi), (math.pi, math.pi),
                                        (-math.pi, math.pi), (3 * math.pi / 2, -math.pi / 2)])
def test_angles_wrap_to_minus_pi_pi(a, wrapped):
    assert wrap_angle(a) == pytest.approx(wrapped, abs=1e-12)
    assert -math.pi < wrap_angle(a) <= math.pi


def test_reported_start_angles_are_wrapped(solved):
    _, rec, _ = solved("hold-ellipse")
    z0 = rec["start"]["z0"]
    assert rec["start"]["s0"] == pytest.approx(wrap_angle(z0[3]))
    assert rec["start"]["alpha0"] == pytest.approx(wrap_angle(z0[2]))
    assert -math.pi < rec["start"]["s0"] <= math.pi


@pytest.mark.parametrize("entry, text", [
    ({"full_model_box_deviation": [1.0005208804163279e-4, 1.0006251994714219e-4], "full_model_drift": 1.41e-4},
     "per-axis deviation 1.0006e-04 against the tolerance 1e-04 (+1 % allowed)"),
    ({"full_model_drift": 5.92e-12}, "distance from the point 5.92e-12"),
], ids=["optimal", "analytic"])
def test_compare_reports_the_per_axis_deviation_against_the_tolerance(entry, text):
    """`ocp compare fig3` printed "optimal drift 1.41e-04", the Euclidean distance, which reads as
    a breach of the 1e-4 box; the box is per axis, and there the optimizer is at 1.0006e-4."""
    from fluid_ocp.cli.analysis_plots import deviation_text

    assert deviation_text(entry, 1e-4) == text
