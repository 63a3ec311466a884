"""NLP solvers behind the transcriptions: fatrop (:mod:`.fatrop`); IPOPT is called from
:meth:`~..transcriptions.base.Transcription.solve`."""
