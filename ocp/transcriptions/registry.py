"""Name -> transcription class registry and single-solve helpers."""

from __future__ import annotations

from typing import Dict, Optional, Tuple, Type

from ..guess import Guess
from ..solution import Solution
from ..solvers.registry import SolverOptions
from .base import Transcription
from .collocation import DirectCollocation
from .shooting import MultipleShooting

__all__ = ["TRANSCRIPTIONS", "make_transcription", "split_options", "solve_single"]

TRANSCRIPTIONS: Dict[str, Type[Transcription]] = {
    MultipleShooting.name: MultipleShooting,
    DirectCollocation.name: DirectCollocation,
}

#: Options of :meth:`Transcription.solve`.
SOLVE_OPTIONS = ("ipopt", "verbose", "max_seconds", "verify", "nlp", "fatrop", "scaling")
#: Options accepted by at least one transcription constructor.
TRANSCRIPTION_OPTIONS = ("degree", "scheme", "controls", "substeps", "check_points", "expand",
                         "derivatives", "compile", "threads")
#: Options every transcription accepts (see :class:`~ocp.transcriptions.base.Transcription`).
ENGINE_OPTIONS = ("expand", "derivatives", "compile", "threads")


def split_options(options: dict) -> Tuple[dict, dict]:
    """Split keyword options into (transcription options, solve options)."""
    unknown = set(options) - set(SOLVE_OPTIONS) - set(TRANSCRIPTION_OPTIONS)
    if unknown:
        raise TypeError(f"unknown options: {sorted(unknown)}")
    return ({k: v for k, v in options.items() if k in TRANSCRIPTION_OPTIONS},
            {k: v for k, v in options.items() if k in SOLVE_OPTIONS})


def make_transcription(problem, method: str = "multiple-shooting", mesh=50, **options) -> Transcription:
    """Instantiate a registered transcription.

    Parameters
    ----------
    problem : OCP
    method : str
        A key of :data:`TRANSCRIPTIONS`.
    mesh : Mesh or int
    **options
        Transcription options (``degree``, ``scheme``, ``substeps``, ``check_points``, ``expand``,
        ``derivatives``, ``compile``, ``threads``); those the chosen class does not use
        are ignored.
    """
    if method not in TRANSCRIPTIONS:
        raise ValueError(f"unknown method {method!r}; choose from {sorted(TRANSCRIPTIONS)}")
    cls = TRANSCRIPTIONS[method]
    split_options(options)
    kept = {k: v for k, v in options.items() if k in cls.option_names or k in ENGINE_OPTIONS}
    return cls(problem, mesh, **kept)


def solve_single(problem, method: str = "multiple-shooting", mesh=50,
                 guess: Optional[Guess] = None, **options) -> Solution:
    """Build one transcription and solve it once (options as :func:`split_options`)."""
    build, run = split_options(options)
    return make_transcription(problem, method, mesh, **build).solve(guess, solver=SolverOptions(**run))
