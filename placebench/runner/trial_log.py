"""Each trial's log file: stage starts and ends, their products, warnings, and full tracebacks.

While a trial runs, the ``placebench`` logger writes INFO and above to ``RUN/logs/gGGG-tTTTTTT.log``
(the row keeps only a message cut to 1,000 characters; the log keeps everything). Each line carries
the wall seconds since the trial started. ``placebench show RUN --trial N`` prints it.
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections.abc import Iterator
from pathlib import Path

#: The library's root logger (every module logs under it).
ROOT = "placebench"
#: Format of a line: wall seconds since the trial started, level, module, message.
FORMAT = "%(trial_wall)8.3f s %(levelname)-7s %(name)s: %(message)s"


class _TrialClock(logging.Filter):
    """Adds ``trial_wall``, the wall seconds since the trial started, to each record."""

    def __init__(self) -> None:
        super().__init__()
        self._t0 = time.perf_counter()

    def filter(self, record: logging.LogRecord) -> bool:
        record.trial_wall = time.perf_counter() - self._t0
        return True


@contextlib.contextmanager
def trial_log(path: Path | None, level: int = logging.INFO) -> Iterator[None]:
    """Writes the library's log records to ``path`` while the block runs (nothing if None).

    An exception leaving the block is written with its full traceback, then raised again.

    Args:
        path: The log file (created with its directory; replaced if it exists).
        level: The lowest level written.
    """
    if path is None:
        yield
        return
    logger = logging.getLogger(ROOT)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handler = logging.FileHandler(path, mode="w", encoding="utf-8")
    except OSError as exc:  # the trial runs without its log; its row says nothing is missing
        logger.warning("no trial log at %s: %s", path, exc)
        yield
        return
    handler.setLevel(level)
    handler.setFormatter(logging.Formatter(FORMAT))
    handler.addFilter(_TrialClock())
    previous = logger.level
    if logger.getEffectiveLevel() > level:
        logger.setLevel(level)
    logger.addHandler(handler)
    try:
        yield
    except BaseException:
        logger.exception("the trial raised")
        raise
    finally:
        logger.removeHandler(handler)
        logger.setLevel(previous)
        handler.close()
