"""A griffe extension for the API reference: the docstrings' Sphinx roles as code.

The docstrings cross-reference in Sphinx's style (``:func:`search```, ``:mod:`.stopping```);
mkdocstrings would show the role verbatim. This writes each as a code span of its target (a
leading ``~`` or ``.`` dropped), so the text reads as the docstring means it.
"""
from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|mod|class|meth|attr|data|obj|exc|const):`~?\.?([^`]+)`")


class SphinxRoles(griffe.Extension):
    def on_instance(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None and ":`" in obj.docstring.value:
            obj.docstring.value = ROLE.sub(r"`\1`", obj.docstring.value)
