"""Watching and debugging finished trials: their run directory, recordings, videos, the viewer.

Layer: above the runner (it reads run directories and runs single trials again), below the report
(which embeds clips) and the command line (``show``, ``rerun``, ``video``, ``view``).
"""
