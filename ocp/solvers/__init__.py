"""NLP solvers behind the transcriptions: fatrop (:mod:`.fatrop`) and the active-set SQP
(:mod:`.sqp`); IPOPT is called from :meth:`~..transcriptions.base.Transcription.solve`."""
