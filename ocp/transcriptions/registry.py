"""The transcriptions by name, the options of a discretization checked against them, and the
single-solve helpers.

:data:`TRANSCRIPTIONS` is the one list of method names: ``Discretization.method``, a problem
file's ``solver.method`` and the command line read it. A new transcription is a module with a
:class:`~.base.Transcription` subclass and one line here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Type

from .. import fields
from ..guess import Guess
from ..solution import Solution
from ..solvers.registry import SolverOptions
from .base import DERIVATIVES, Transcription
from .collocation import CONTROLS, SCHEMES, DirectCollocation
from .shooting import MultipleShooting

__all__ = ["TRANSCRIPTIONS", "Discretization", "make_transcription", "solve_single"]

TRANSCRIPTIONS: Dict[str, Type[Transcription]] = {
    MultipleShooting.name: MultipleShooting,
    DirectCollocation.name: DirectCollocation,
}


@dataclass(frozen=True)
class Discretization:
    """How an OCP becomes an NLP on a mesh: one frozen object, checked when it is made (a bad
    value is a ValueError naming the field), read by the transcription it names.

    A transcription reads the fields it uses (its ``option_names``) and the evaluation
    settings; the others are carried along (e.g. ``degree`` under multiple shooting), so that
    one Discretization serves every method of a multistart.

    Attributes
    ----------
    method : str
        The transcription, a key of :data:`TRANSCRIPTIONS`: "multiple-shooting" (default,
        :mod:`.shooting`) or "collocation" (:mod:`.collocation`).
    degree : int
        Collocation points per interval, 1..9 (collocation).
    scheme : {"legendre", "radau"}
        Collocation points (collocation).
    controls : {"constant", "polynomial", "continuous"}
        One control value per interval, or a polynomial of degree d-1 through values at the
        collocation points, discontinuous or continuous at the nodes (collocation; see
        :class:`~.collocation.DirectCollocation`).
    substeps : int
        RK4 steps per interval (multiple shooting).
    check_points : int
        Path constraints also at this many points inside each interval (RK sub-step states for
        shooting, where ``check_points + 1`` must divide ``substeps``; points of the state
        polynomial for collocation).
    expand : bool
        Expand the interval kernel to SX before mapping.
    derivatives : {"structured", "casadi"}
        How the NLP's derivatives are formed (:data:`~.base.DERIVATIVES`).
    compile : bool, optional
        Compile the interval functions to C (None: ``$OCP_COMPILE``, else off).
    threads : int
        Threads evaluating the mapped interval functions.
    """

    method: str = MultipleShooting.name
    degree: int = 3
    scheme: str = SCHEMES[0]
    controls: str = CONTROLS[0]
    substeps: int = 1
    check_points: int = 0
    expand: bool = True
    derivatives: str = DERIVATIVES[0]
    compile: Optional[bool] = None
    threads: int = 1

    def __post_init__(self):
        checked = dict(method=fields.choice(self, "method", TRANSCRIPTIONS),
                       degree=fields.integer(self, "degree", 1, 9),
                       scheme=fields.choice(self, "scheme", SCHEMES),
                       controls=fields.choice(self, "controls", CONTROLS),
                       substeps=fields.integer(self, "substeps", 1),
                       check_points=fields.integer(self, "check_points", 0),
                       expand=fields.flag(self, "expand"),
                       derivatives=fields.choice(self, "derivatives", DERIVATIVES),
                       compile=fields.optional_flag(self, "compile"),
                       threads=fields.integer(self, "threads", 1))
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        TRANSCRIPTIONS[self.method].check(self)


def make_transcription(problem, mesh=50,
                       discretization: Discretization = Discretization()) -> Transcription:
    """The transcription ``discretization.method`` of `problem` on `mesh`.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
        A mesh, or a number of uniform intervals.
    discretization : Discretization

    Returns
    -------
    Transcription
    """
    return TRANSCRIPTIONS[discretization.method](problem, mesh, discretization)


def solve_single(problem, mesh=50, guess: Optional[Guess] = None,
                 discretization: Discretization = Discretization(),
                 solver: SolverOptions = SolverOptions()) -> Solution:
    """Build one transcription (:func:`make_transcription`) and solve it once.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
    guess : Guess, optional
    discretization : Discretization
    solver : SolverOptions

    Returns
    -------
    Solution
    """
    return make_transcription(problem, mesh, discretization).solve(guess, solver=solver)
