"""No orphans: trial processes and the fork server die with the runner, even on ``kill -9``.

Linux's parent-death signal (``prctl(PR_SET_PDEATHSIG)``) kills a process when the thread that
forked it exits. The runner starts the fork server from its main thread
(:func:`placebench.runner.isolation.start_fork_server`), the fork server arms the signal when it
imports this module (it is preloaded there), and each trial process arms it again right after the
fork: the runner's death takes the fork server, whose death takes every trial process with it.
Elsewhere (macOS, or a libc without ``prctl``) :func:`die_with_parent` does nothing and says so.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import signal
import sys

logger = logging.getLogger(__name__)

#: ``PR_SET_PDEATHSIG`` of ``<linux/prctl.h>``.
PR_SET_PDEATHSIG = 1


def die_with_parent(runner: int | None = None) -> bool:
    """Arms SIGKILL on the parent's death for this process; returns whether it could.

    Args:
        runner: The runner's pid; if the runner is already gone when the signal is armed (it died
            between the fork and now), the process exits at once.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        logger.debug("prctl is not available; orphaned trial processes are not killed")
        return False
    if runner is not None:
        try:
            os.kill(runner, 0)
        except ProcessLookupError:
            os._exit(1)  # the runner died before the signal was armed
        except PermissionError:  # alive, under another user (cannot happen for our own runner)
            pass
    return True


def _in_fork_server() -> bool:
    return any("forkserver" in arg for arg in getattr(sys, "orig_argv", ()))


if _in_fork_server():  # preloaded by the fork server: die with the runner
    die_with_parent()
