"""The NLP solvers by name, and the options of a solve, checked against them.

:data:`SOLVERS` is the one list of solver names: ``SolverOptions.nlp``, a problem file's
``solver.nlp`` and the command line read it. A new solver is a module with an
:class:`~ocp.solvers.base.NLPSolver` and one line here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional

from .. import fields
from .base import NLPSolver
from .fatrop import DERIVATIVES as FATROP_DERIVATIVES, Fatrop
from .ipopt import Ipopt

__all__ = ["SOLVERS", "SolverOptions"]

SOLVERS: Dict[str, NLPSolver] = {
    Ipopt.name: Ipopt(),
    Fatrop.name: Fatrop(),
}


@dataclass(frozen=True)
class SolverOptions:
    """How an NLP is solved: one frozen object, checked when it is made (a bad value is a
    ValueError naming the field), read by :meth:`Transcription.solve` and passed unchanged
    through the engine's layers.

    Attributes
    ----------
    nlp : str
        The NLP solver, a key of :data:`SOLVERS`: "ipopt" (default) or "fatrop" (the same NLP
        laid out stage by stage, :mod:`ocp.solvers.fatrop`).
    ipopt : dict
        IPOPT's options, over the engine's defaults (:mod:`ocp.solvers.ipopt`); fatrop takes
        those it shares (``max_iter``, ``tol``, ...). Kept as a read-only copy.
    fatrop : dict
        fatrop's own options (with ``nlp="fatrop"``), a read-only copy.
    verbose : bool
        Let the solver print (default silent).
    max_seconds : float, optional
        Wall-time limit of each solve (IPOPT's ``max_wall_time``; fatrop has none).
    scaling : bool
        Scale variables and defect rows from the bounds and the initial point
        (:mod:`ocp.derivatives.scaling`; IPOPT only); the solution comes back unscaled.
    verify : bool
        Re-simulate every solution independently (:func:`ocp.verify.verify`).
    fatrop_derivatives : {"structured", "casadi"}
        How fatrop's derivatives are formed (:data:`ocp.solvers.fatrop.DERIVATIVES`).
    """

    nlp: str = "ipopt"
    ipopt: Mapping[str, object] = field(default_factory=fields.Settings)
    fatrop: Mapping[str, object] = field(default_factory=fields.Settings)
    verbose: bool = False
    max_seconds: Optional[float] = None
    scaling: bool = False
    verify: bool = True
    fatrop_derivatives: str = FATROP_DERIVATIVES[0]

    def __post_init__(self):
        checked = dict(nlp=fields.choice(self, "nlp", SOLVERS),
                       ipopt=fields.settings(self, "ipopt"), fatrop=fields.settings(self, "fatrop"),
                       verbose=fields.flag(self, "verbose"),
                       max_seconds=fields.positive_or_none(self, "max_seconds"),
                       scaling=fields.flag(self, "scaling"), verify=fields.flag(self, "verify"),
                       fatrop_derivatives=fields.choice(self, "fatrop_derivatives", FATROP_DERIVATIVES))
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        SOLVERS[self.nlp].check(self)
