"""placebench: a MuJoCo benchmark suite for robotic placing of unknown objects."""

import logging

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = ["__version__"]
