"""The warm-sweep measurements: active-set changes counted right, the Newton predictor exact on a QP."""
from types import SimpleNamespace

import casadi as ca
import numpy as np

from fluid_ocp.ocp.guess import Guess
from shared import load_benchmark

split = load_benchmark("fatrop_split")
scan = load_benchmark("warm_sweep_scan")


def test_active_changes_counts_moves_between_lower_inside_and_upper():
    lb = np.array([0.0, 0.0, 0.0, -np.inf, 1.0, -1.0])
    ub = np.array([1.0, 1.0, 1.0, np.inf, 1.0, 1.0])   # entry 4 is fixed, 3 unbounded
    tr = SimpleNamespace(lbw=lb, ubw=ub)
    a = np.array([0.0, 1.0, 0.5, 7.0, 1.0, 1e-9 - 1.0])
    b = np.array([1.0, 1.0, 1.0 - 1e-9, -3.0, 1.0, 0.3])
    # 0: lower -> upper, 1: upper stays, 2: inside -> upper (within 1e-6 of the span),
    # 3: unbounded, not counted, 4: fixed, not counted, 5: lower -> inside
    assert split.active_changes(tr, a, b) == 3
    assert split.active_changes(tr, a, a) == 0
    assert list(split.bound_status(a, lb, ub)) == [-1, 1, 0, 0, -1, -1]


def _qp_transcription(c):
    """min 1/2 |x - (3, 1, 0)|^2  s.t. x0 + x1 = c, x2 >= 0.5 (active), x1 <= 10 (inactive)."""
    x = ca.MX.sym("x", 3)      # the engine's NLP is MX
    p = ca.MX.sym("p", 0)
    nlp = {"x": x, "p": p, "f": 0.5 * ca.sumsqr(x - ca.DM([3.0, 1.0, 0.0])), "g": x[0] + x[1]}
    return SimpleNamespace(nlp=nlp, problem=SimpleNamespace(p=np.zeros(0)),
                           lbw=np.array([-np.inf, -np.inf, 0.5]), ubw=np.array([np.inf, 10.0, np.inf]),
                           lbg=np.array([c]), ubg=np.array([c]))


def _qp_solution(c):
    """Closed form: x0 - 3 = x1 - 1 = -lam, x0 + x1 = c; x2 = 0.5 with bound multiplier 0.5."""
    lam = (4.0 - c) / 2.0
    return np.array([3.0 - lam, 1.0 - lam, 0.5]), np.array([lam]), np.array([0.0, 0.0, -0.5])


def test_newton_predictor_is_exact_on_a_qp_with_its_active_set_held():
    w, lam_g, lam_x = _qp_solution(1.0)
    guess = Guess(lambda t: t, lambda t: t, 1.0, w, lam_x, lam_g)
    predicted = scan.newton_predictor(_qp_transcription(2.5), guess)
    w2, lam_g2, lam_x2 = _qp_solution(2.5)
    np.testing.assert_allclose(predicted.w, w2, atol=1e-12)
    np.testing.assert_allclose(predicted.lam_g, lam_g2, atol=1e-12)
    np.testing.assert_allclose(predicted.lam_x, lam_x2, atol=1e-12)


def test_start_residual_is_zero_at_the_optimum_and_the_closed_form_off_it():
    w, lam_g, lam_x = _qp_solution(1.0)
    at_optimum = Guess(lambda t: t, lambda t: t, 1.0, w, lam_x, lam_g)
    assert scan.start_residual(_qp_transcription(1.0), at_optimum) < 1e-14
    # the same point on the problem with c = 2.5: the row misses by 1.5, stationarity still holds
    assert abs(scan.start_residual(_qp_transcription(2.5), at_optimum) - 1.5) < 1e-14
    # x2 0.2 below its bound, its multiplier moved with it (stationarity holds): the violation
    below = Guess(lambda t: t, lambda t: t, 1.0, w - np.array([0.0, 0.0, 0.2]),
                  lam_x + np.array([0.0, 0.0, 0.2]), lam_g)
    assert abs(scan.start_residual(_qp_transcription(1.0), below) - 0.2) < 1e-14
    # and with the multiplier off by 0.7 at the optimum: the stationarity
    off = Guess(lambda t: t, lambda t: t, 1.0, w, lam_x + np.array([0.0, 0.0, 0.7]), lam_g)
    assert abs(scan.start_residual(_qp_transcription(1.0), off) - 0.7) < 1e-14


def test_oracle_grid_has_every_combination_once():
    keys = [key for key, _ in scan.oracle_settings()]
    assert len(keys) == len(set(keys)) == 6 * 4 * 2
    key, options = next(scan.oracle_settings())
    assert options["mu_init"] == key[0] and options["mu_strategy"] == key[2]
    assert all(options[name] == key[1] for name in scan.PUSHES)
