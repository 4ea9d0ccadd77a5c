"""Seeing a run: the trajectory file format, the self-contained replay page, the timeline."""
