"""Checks of the fields of the engine's options objects (:mod:`ocp.options`), and
:class:`Settings`, the read-only dict a frozen options object holds.

Every check's parameters are ``owner``, the object being made (in its ``__post_init__``), and
``field``, the name of one of its fields (then any bounds); it returns the field's value
normalized (an ``int`` for an integral number, a ``bool`` for NumPy's) or raises ValueError
naming ``Class.field``.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Collection, Optional

import numpy as np

__all__ = ["Settings", "integer", "choice", "flag", "optional_flag", "positive_or_none", "settings"]


class Settings(dict):
    """A read-only dict: a solver's own options inside a frozen options object (a copy of what
    was given, so changing that afterwards changes nothing). Pickles and compares as a dict."""

    def _read_only(self, *args, **kwargs):
        raise TypeError("options are read-only: make new ones with dataclasses.replace")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = __ior__ = _read_only

    def __hash__(self) -> int:                                    # type: ignore[override]
        return hash(tuple(sorted((k, repr(v)) for k, v in self.items())))

    def __reduce__(self):
        return (Settings, (dict(self),))


def _name(owner, field: str) -> str:
    return f"{type(owner).__name__}.{field}"


def integer(owner, field: str, lo: int, hi: Optional[int] = None) -> int:
    """The field as an int in ``[lo, hi]`` (an integral number: ``2`` and ``2.0``, not True).

    Parameters
    ----------
    lo : int
    hi : int, optional
        No upper bound when None.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        Naming the field.
    """
    value = getattr(owner, field)
    ok = (not isinstance(value, (bool, np.bool_)) and isinstance(value, (Integral, Real))
          and math.isfinite(value) and int(value) == value)
    if not ok or value < lo or (hi is not None and value > hi):
        span = f"an integer >= {lo}" if hi is None else f"an integer in {lo}..{hi}"
        raise ValueError(f"{_name(owner, field)} must be {span}, got {value!r}")
    return int(value)


def choice(owner, field: str, choices: Collection[str]) -> str:
    """The field, one of `choices` (a registry is read as it is now).

    Parameters
    ----------
    choices : collection of str
        E.g. a registry (its keys).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        Naming the field and the choices.
    """
    value = getattr(owner, field)
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{_name(owner, field)} must be one of {tuple(choices)}, got {value!r}")
    return value


def flag(owner, field: str) -> bool:
    """The field, True or False (Python's or NumPy's), as a bool.

    Returns
    -------
    bool
    """
    value = getattr(owner, field)
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{_name(owner, field)} must be True or False, got {value!r}")
    return bool(value)


def optional_flag(owner, field: str) -> Optional[bool]:
    """The field, True, False or None.

    Returns
    -------
    bool or None
    """
    return None if getattr(owner, field) is None else flag(owner, field)


def positive_or_none(owner, field: str) -> Optional[float]:
    """The field, None or a finite number > 0, as a float.

    Returns
    -------
    float or None
    """
    value = getattr(owner, field)
    if value is None:
        return None
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, Real) or not math.isfinite(value)
            or value <= 0):
        raise ValueError(f"{_name(owner, field)} must be None or a finite number > 0, got {value!r}")
    return float(value)


def settings(owner, field: str) -> Settings:
    """The field, a mapping with string keys (None: empty), as a read-only copy.

    Returns
    -------
    Settings
    """
    value = getattr(owner, field)
    if value is None:
        return Settings()
    if not hasattr(value, "items") or not all(isinstance(k, str) for k in value):
        raise ValueError(f"{_name(owner, field)} must be a dict of options by name, got {value!r}")
    return Settings(value)
