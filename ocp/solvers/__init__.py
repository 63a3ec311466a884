"""NLP solvers behind the transcriptions, one interface (:mod:`.base`): IPOPT (:mod:`.ipopt`)
and fatrop (:mod:`.fatrop`), listed once in :data:`.registry.SOLVERS`. To add one, write a
module with an :class:`~.base.NLPSolver` and register it there."""
