"""Model-agnostic direct-transcription optimal control on CasADi + IPOPT (or fatrop).

Describe a problem with :class:`OCP`, then call :func:`solve`; or make a transcription from a
:class:`Discretization` (:func:`make_transcription`, the methods in :data:`TRANSCRIPTIONS`) and
call its ``solve`` with :class:`SolverOptions` (the solvers in :data:`SOLVERS`). The options
objects are described in :mod:`ocp.options`.
"""

from ._version import package_version
from .driver import solve
from .guess import (Guess, default_control, estimate_tf, from_solution, linear_guess, perturb,
                    simulate_guess, target_miss)
from .mesh import Mesh
from .options import Discretization, from_keywords
from .problem import OCP
from .search.multistart import multistart
from .search.refine import refine
from .search.retry import Retry
from .solution import STATUS, Solution, map_status
from .solvers.registry import SOLVERS, SolverOptions
from .transcriptions.base import Transcription
from .transcriptions.collocation import CollocationScheme, DirectCollocation, collocation_scheme
from .transcriptions.registry import TRANSCRIPTIONS, make_transcription, solve_single
from .transcriptions.shooting import MultipleShooting
from .verify import verify

__version__ = package_version()

__all__ = [
    "OCP", "Mesh", "Guess", "Solution", "Transcription", "MultipleShooting", "Discretization",
    "from_keywords",
    "DirectCollocation", "CollocationScheme", "TRANSCRIPTIONS", "SOLVERS", "SolverOptions", "STATUS",
    "solve", "solve_single", "make_transcription", "refine", "multistart", "verify",
    "linear_guess", "simulate_guess", "from_solution", "perturb", "collocation_scheme",
    "map_status", "Retry", "default_control", "estimate_tf",
    "target_miss", "package_version", "__version__",
]
