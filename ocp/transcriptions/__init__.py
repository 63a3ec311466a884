"""Transcriptions: an OCP turned into an NLP on a mesh.

:mod:`.base` holds :class:`~.base.Transcription` (variables, bounds, guesses, the NLP and the
solution object); a transcription is a subclass that supplies one interval kernel
(:mod:`.shooting`, :mod:`.collocation`). To add one, write a module with a subclass and
register it in :data:`.registry.TRANSCRIPTIONS`.
"""
