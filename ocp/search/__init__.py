"""Globalization: many starts, basin hopping, refinement, retries and continuation.

:mod:`.multistart` (plain multistart and the screen/hop/polish search), :mod:`.refine` (mesh
refinement), :mod:`.retry` (the policy for a failed single solve) and :mod:`.continuation`
(branch tracking over a grid of problems).
"""
