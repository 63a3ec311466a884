"""The engine's options: one frozen object per concern, checked when it is made.

- :class:`Discretization` (:mod:`ocp.transcriptions.registry`): how the OCP becomes an NLP
  (method, collocation degree, scheme and controls, RK4 substeps, check points, and how the
  interval functions are evaluated);
- :class:`SolverOptions` (:mod:`ocp.solvers.registry`): how the NLP is solved (the solver and
  its options, verbosity, time limit, scaling, verification);
- :class:`~ocp.search.retry.Retry`: what a failed single solve tries next (``ocp.solve(...,
  retry=Retry(count=0))``);
- :class:`~ocp.search.strategy.Search`: how the global search screens, hops and polishes.

Each sits beside the registry its names are checked against. The layers of the engine pass
these objects, never loose keywords; :func:`from_keywords` is the one place that turns flat
keywords (the front door :func:`ocp.solve`) into them, by the dataclasses' own field names.
"""

from __future__ import annotations

from dataclasses import fields, replace
from typing import Mapping, Optional, Tuple

from .solvers.registry import SolverOptions
from .transcriptions.registry import Discretization

__all__ = ["Discretization", "SolverOptions", "from_keywords", "KEYWORDS"]

#: The flat keywords :func:`from_keywords` takes: the fields of each options object, by object.
KEYWORDS = {cls: tuple(f.name for f in fields(cls)) for cls in (Discretization, SolverOptions)}


def from_keywords(keywords: Mapping[str, object], discretization: Optional[Discretization] = None,
                  solver: Optional[SolverOptions] = None, caller: str = "solve"
                  ) -> Tuple[Discretization, SolverOptions]:
    """Flat keywords routed to the options objects by their field names.

    Parameters
    ----------
    keywords : mapping
        Fields of :class:`Discretization` and of :class:`SolverOptions`, by name.
    discretization, solver : optional
        The objects the keywords change (default: each one's defaults).
    caller : str
        The function named in the error message.

    Returns
    -------
    (Discretization, SolverOptions)

    Raises
    ------
    TypeError
        For a keyword that is no field of either, naming the valid ones.
    ValueError
        For a bad value, naming the field.
    """
    unknown = sorted(set(keywords) - set(KEYWORDS[Discretization]) - set(KEYWORDS[SolverOptions]))
    if unknown:
        raise TypeError(f"{caller}() got unknown keyword arguments {unknown}; the options are the "
                        f"fields of Discretization {KEYWORDS[Discretization]} and of SolverOptions "
                        f"{KEYWORDS[SolverOptions]}")
    out = []
    for cls, given in ((Discretization, discretization), (SolverOptions, solver)):
        changes = {k: v for k, v in keywords.items() if k in KEYWORDS[cls]}
        out.append(replace(given if given is not None else cls(), **changes))
    return out[0], out[1]
