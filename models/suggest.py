"""The "did you mean" of the one-line errors: the closest allowed name to a misspelt one."""
from __future__ import annotations

import difflib


def closest(word, options, cutoff: float = 0.75) -> str | None:
    """The option closest to ``word`` (case aside) with a similarity of at least ``cutoff``
    (``difflib.SequenceMatcher.ratio``), or None; anything but a string matches nothing."""
    if not isinstance(word, str):
        return None
    lowered = {str(o).lower(): str(o) for o in options}
    close = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=cutoff)
    return lowered[close[0]] if close else None


def did_you_mean(word, options, cutoff: float = 0.75) -> str:
    """"; did you mean 'Gamma'?" for the option :func:`closest` to ``word``, or "".

    Examples
    --------
    >>> did_you_mean("Gama", ["set", "Gamma", "mu"])
    "; did you mean 'Gamma'?"
    >>> did_you_mean("zzz", ["set", "Gamma"])
    ''
    """
    match = closest(word, options, cutoff)
    return f"; did you mean {match!r}?" if match else ""
