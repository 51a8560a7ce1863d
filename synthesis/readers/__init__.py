"""Corpus readers: each converts one source into :class:`synthesis.room.Room` objects."""
