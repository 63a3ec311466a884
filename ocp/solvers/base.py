"""The NLP solver interface: what :meth:`Transcription.solve` hands a solver, and what it gets back.

A solver is an object with a ``name``, a ``prepare`` and a ``solve`` (:class:`NLPSolver`), listed
once in :data:`ocp.solvers.registry.SOLVERS`. The transcription builds the NLP and reads the
result back into a :class:`~ocp.solution.Solution`; the solver only solves.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ["Start", "RawResult", "NLPSolver"]


@dataclass(frozen=True)
class Start:
    """Where a solve starts, in the engine's layout (:class:`~ocp.layout.Layout`).

    Attributes
    ----------
    w0 : ndarray, shape (n_w,)
        The primal point, inside the bounds.
    lam_x0, lam_g0 : ndarray or None
        Multipliers of the bounds and of the constraints of a solution on the same grid
        (a warm start), or None.
    """

    w0: np.ndarray
    lam_x0: Optional[np.ndarray] = None
    lam_g0: Optional[np.ndarray] = None

    @property
    def warm(self) -> bool:
        """True when both multipliers are given (a primal-dual warm start)."""
        return self.lam_x0 is not None and self.lam_g0 is not None


@dataclass
class RawResult:
    """What a solver returns, in the engine's layout; the transcription makes the Solution.

    Attributes
    ----------
    x : ndarray or None
        The last iterate, shape (n_w,); None when the solver raised (the Solution then keeps
        the start and has no objective).
    f : float
        Objective at `x` (NaN without `x`).
    lam_x, lam_g : ndarray or None
        Multipliers of the bounds (n_w,) and of the constraints (n_g,), with CasADi's signs.
    stats : dict
        ``return_status`` (the solver's own words, kept as ``Solution.return_status``);
        optionally ``status`` (the engine's status string; else
        :func:`ocp.solution.map_status` reads ``return_status``), ``iter_count``, timings
        ``t_wall_*`` and ``t_proc_*`` (``t_wall_total`` is the solve time, ``t_wall_nlp_*`` the
        evaluations) and ``iterations`` (per-iteration lists such as ``inf_pr`` and
        ``regularization_size``).
    seconds : float
        Wall time of the solve itself.
    build_seconds : float
        Wall time this call spent building solver objects (counted in the transcription's
        build time, not in `seconds`).
    """

    x: Optional[np.ndarray]
    f: float
    lam_x: Optional[np.ndarray]
    lam_g: Optional[np.ndarray]
    stats: dict = field(default_factory=dict)
    seconds: float = 0.0
    build_seconds: float = 0.0

    @classmethod
    def failed(cls, stats: dict, seconds: float = 0.0, build_seconds: float = 0.0) -> "RawResult":
        """A solve that produced no iterate (the solver raised, or refused the problem).

        Parameters
        ----------
        stats : dict
            With ``return_status`` (the reason) and optionally ``status``.
        seconds, build_seconds : float

        Returns
        -------
        RawResult
        """
        return cls(None, float("nan"), None, None, stats, seconds, build_seconds)


class NLPSolver:
    """The contract of an NLP solver behind :meth:`Transcription.solve`.

    A new solver is a subclass in its own module of ``ocp/solvers/`` and one line in
    :data:`ocp.solvers.registry.SOLVERS`; nothing else in the engine changes. It must:

    1. Set ``name``, its key in the registry: the value of ``SolverOptions.nlp``, of a
       problem file's ``solver.nlp`` and of the command line's choices.
    2. Reject, in :meth:`check`, options it cannot honour, with a ValueError naming the field
       (e.g. fatrop and ``scaling``). It is called when a :class:`SolverOptions` naming it is
       made, so a bad combination fails at once.
    3. Build, in :meth:`prepare`, whatever it keeps for one transcription (solver objects,
       layouts, caches) and return it as its *state*; it may raise ValueError for a
       transcription it cannot take. The transcription calls it once, at the first solve
       with this solver, keeps the state (:meth:`Transcription.prepared`) and passes it to
       every later :meth:`solve`. A solver stores nothing on the transcription, and keeps
       nothing of a transcription anywhere else.
    4. Solve, in :meth:`solve`, the transcription's NLP: ``tr.nlp`` (``{"x", "p", "f", "g"}``)
       with the bounds ``tr.lbw``, ``tr.ubw``, ``tr.lbg``, ``tr.ubg`` and the parameters
       ``tr.problem.p``, or the same NLP in a layout of its own, from ``start``; and return
       a :class:`RawResult` in the engine's layout.
    5. Warm-start from the multipliers when ``start.warm``.
    6. Never raise for a failed solve: an evaluation error or a solver exception is a
       :meth:`RawResult.failed` with the reason in ``stats["return_status"]``, and a
       solver that stops (iteration limit, infeasibility) returns its last iterate with a
       status. The engine's statuses are those of :data:`ocp.solution.STATUS`.
    7. Honour ``options.max_seconds`` (status "time_limit") where it can, and say in its
       docstring where it cannot.
    8. Run the solver inside :func:`ocp.interrupt.interruptible`, so that Ctrl-C stops it
       and raises KeyboardInterrupt instead of being swallowed.
    9. Report the time it spent building solver objects in ``RawResult.build_seconds``.
    """

    #: The solver's key in :data:`ocp.solvers.registry.SOLVERS`.
    name: str = ""

    def check(self, options) -> None:
        """Raise ValueError, naming the field, for options this solver cannot honour.

        Parameters
        ----------
        options : SolverOptions
        """

    def prepare(self, tr) -> object:
        """This solver's state on transcription `tr` (see the contract, point 3).

        Parameters
        ----------
        tr : Transcription

        Returns
        -------
        object
            Anything; the transcription keeps it and hands it back to :meth:`solve`.
        """
        raise NotImplementedError(f"{type(self).__name__}.prepare")

    def solve(self, state, tr, start: Start, options) -> RawResult:
        """Solve `tr`'s NLP from `start` (see the contract, points 4-9).

        Parameters
        ----------
        state : object
            What :meth:`prepare` returned for `tr`.
        tr : Transcription
        start : Start
        options : SolverOptions

        Returns
        -------
        RawResult
        """
        raise NotImplementedError(f"{type(self).__name__}.solve")
