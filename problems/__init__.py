"""Named problems (TOML files in this folder) joined to the model and the OCP engine."""
from __future__ import annotations

from pathlib import Path

import copy

from fluid_ocp.models.suggest import did_you_mean

from .spec import ProblemError, ProblemSpec, load, parse_value, validate

FOLDER = Path(__file__).parent


def names() -> list[str]:
    """Names of the problems shipped in this folder."""
    return sorted(p.stem for p in FOLDER.glob("*.toml"))


def load_problem(name_or_path: str) -> ProblemSpec:
    """A named problem (``transfer-circle``) or a problem file (``my.toml``), validated."""
    path = Path(name_or_path)
    named = FOLDER / f"{name_or_path}.toml"
    # a folder of the problem's name in the current one (e.g. an --out of that name) is not a
    # problem file: the name still means the named problem
    if path.suffix == ".toml" or (path.exists() and not (path.is_dir() and named.exists())):
        return load(path)
    if named.exists():
        return load(named)
    raise ProblemError(str(name_or_path), "name", f"no such problem and no such file"
                       f"{did_you_mean(name_or_path, names())} (known: {', '.join(names())})")


def from_dict(data: dict, source: str = "<dict>") -> ProblemSpec:
    """A problem from a Python dict laid out as a problem file, validated like one.

    Parameters
    ----------
    data : dict
        The tables of a problem file as nested dicts (``{"name": ..., "kind": "transfer",
        "parameters": {"set": "fig3"}, "curve": {...}, ...}``; the schema is ``problems.spec.SCHEMA``, listed key by key in the docs' problem-file reference).
        It is copied: changing it afterwards does not change the problem. NumPy numbers and
        arrays are taken as the Python numbers and lists a problem file would give.
    source : str, optional
        The name errors are reported under (a file name for a problem file).

    Returns
    -------
    ProblemSpec

    Raises
    ------
    ProblemError
        For an unknown key, a wrong type, a value out of range, a missing key or an
        inconsistent pair, naming the key and the reason.

    Examples
    --------
    >>> spec = from_dict(load_problem("transfer-circle").data)   # a named problem's own dict
    >>> spec.name
    'transfer-circle'
    """
    return validate(copy.deepcopy(data), source)


__all__ = ["ProblemError", "ProblemSpec", "from_dict", "load", "load_problem", "names", "parse_value"]


def __getattr__(name):
    """``__version__`` and a few engine names the command line needs (``cli`` imports only this
    package), on first access: the signals of :mod:`ocp.interrupt` and the bound on worker
    processes of :mod:`ocp.search.pool`."""
    if name == "__version__":
        from fluid_ocp.ocp._version import package_version

        return package_version()
    if name in ("Terminated", "terminate_on_sigterm"):
        from fluid_ocp.ocp import interrupt

        return getattr(interrupt, name)
    if name in ("max_jobs", "check_jobs"):
        from fluid_ocp.ocp.search import pool

        return getattr(pool, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
