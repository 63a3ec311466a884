"""The NLP solver interface (ocp.solvers.base): a new solver is one class and one registry line.

The solver here is CasADi's SQP method with its own QP solver (qrqp), written against the
contract of :class:`~fluid_ocp.ocp.solvers.base.NLPSolver` in a few lines and registered with
monkeypatch; it solves Bryson-Denham (an active state bound) through ``Transcription.solve``
to IPOPT's optimum, with IPOPT's costates.
"""
import time

import casadi as ca
import numpy as np
import pytest
from ocp_cases import METHODS, bryson_denham

from fluid_ocp import ocp
from fluid_ocp.ocp.interrupt import interruptible
from fluid_ocp.ocp.solvers.base import NLPSolver, RawResult
from fluid_ocp.ocp.solvers.registry import SOLVERS

SAME = 1e-6       # relative agreement of the two solvers' optima (IPOPT's bound relaxation)
QUIET = {"print_time": False, "print_header": False, "print_iteration": False, "print_status": False,
         "qpsol": "qrqp", "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False},
         "error_on_fail": False}


class TinySQP(NLPSolver):
    """CasADi's sqpmethod on the transcription's own NLP: the whole of a new solver."""

    name = "tiny-sqp"

    def prepare(self, tr):
        return {"solver": ca.nlpsol("tiny", "sqpmethod", tr.nlp, QUIET), "solves": 0}

    def solve(self, state, tr, start, options):
        state["solves"] += 1
        args = dict(x0=start.w0, p=tr.problem.p, lbx=tr.lbw, ubx=tr.ubw, lbg=tr.lbg, ubg=tr.ubg)
        tic = time.perf_counter()
        try:
            with interruptible():
                out = state["solver"](**args)
        except RuntimeError as err:
            return RawResult.failed({"return_status": f"exception: {err}"}, time.perf_counter() - tic)
        stats = dict(state["solver"].stats())
        stats["status"] = "solved" if stats["success"] else "failed"
        x, lam_x, lam_g = (np.array(out[k]).ravel() for k in ("x", "lam_x", "lam_g"))
        return RawResult(x, float(out["f"]), lam_x, lam_g, stats, time.perf_counter() - tic)


@pytest.fixture
def tiny(monkeypatch):
    monkeypatch.setitem(SOLVERS, TinySQP.name, TinySQP())
    return ocp.SolverOptions(nlp=TinySQP.name, verify=False)


def test_an_unregistered_solver_is_refused_naming_the_field():
    with pytest.raises(ValueError, match=r"SolverOptions\.nlp must be one of \('ipopt', 'fatrop'\), got 'tiny-sqp'"):
        ocp.SolverOptions(nlp=TinySQP.name)


@pytest.mark.parametrize("method", METHODS)
def test_a_registered_solver_reaches_ipopts_optimum_and_costates(tiny, method):
    tr = ocp.make_transcription(bryson_denham(), 20, ocp.Discretization(method=method))
    ipopt = tr.solve(solver=ocp.SolverOptions(verify=False))
    sol = tr.solve(solver=tiny)
    assert sol.status == "solved" and sol.return_status == "Solve_Succeeded", sol.message
    assert sol.stats["iterations"] >= 1
    assert abs(sol.objective - ipopt.objective) <= SAME * abs(ipopt.objective)
    assert np.max(np.abs(sol.costate - ipopt.costate)) <= 1e-4 * np.max(np.abs(ipopt.costate))


def test_the_transcription_keeps_one_state_per_solver_and_nothing_else(tiny):
    tr = ocp.make_transcription(bryson_denham(), 10)
    attributes = set(vars(tr))
    tr.solve(solver=tiny)
    tr.solve(solver=tiny)
    assert set(vars(tr)) == attributes
    assert tr.prepared(TinySQP.name)["solves"] == 2          # prepared once, handed back each time


def test_the_one_call_solve_and_a_multistart_take_the_registered_solver(tiny):
    sol = ocp.solve(bryson_denham(), intervals=20, nlp=TinySQP.name, starts=2, verify=False)
    assert sol.multistart["statuses"] == ["solved", "solved"]
    assert sol.return_status == "Solve_Succeeded"


def test_a_registered_solver_is_a_choice_of_problem_files(tiny):
    from fluid_ocp.problems import ProblemError, from_dict, load_problem

    data = load_problem("transfer-circle").data
    with_nlp = lambda nlp: {**data, "solver": {**data.get("solver", {}), "nlp": nlp}}  # noqa: E731
    assert from_dict(with_nlp(TinySQP.name)).solver["nlp"] == TinySQP.name
    with pytest.raises(ProblemError, match=r"solver\.nlp: expected one of ipopt, fatrop, tiny-sqp, got 'snopt'"):
        from_dict(with_nlp("snopt"))
