"""Executors: where trials run. A ``concurrent.futures`` executor is all the runner needs.

The runner submits :func:`~placebench.runner.isolation.run_isolated` calls and collects their
rows as they complete; any :class:`concurrent.futures.Executor` whose futures return those rows
plugs in. ``local`` is a pool of threads, each of which runs one trial at a time in its own child
process (so ``--workers K`` trials run in parallel, each isolated). A distributed backend
implements the same interface.
"""

from __future__ import annotations

import os
from concurrent.futures import Executor, ThreadPoolExecutor
from enum import Enum

from placebench.choices import parse_choice


class ExecutorKind(Enum):
    """Where trials run."""

    LOCAL = "local"
    RAY = "ray"

    @staticmethod
    def parse(value: str | ExecutorKind) -> ExecutorKind:
        """Parses a user-given name (listing the valid ones if unknown)."""
        return parse_choice(ExecutorKind, value, "executor")


def default_workers() -> int:
    """The machine's cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class LocalExecutor(ThreadPoolExecutor):
    """``workers`` trials at a time on this machine, each in its own process.

    Args:
        workers: Trials run in parallel.
    """

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"--workers must be >= 1, got {workers}")
        super().__init__(max_workers=workers, thread_name_prefix="placebench-trial")
        self.workers = workers


def check_available(kind: ExecutorKind) -> None:
    """Fails fast (before any file is written) when ``kind`` cannot run here.

    Raises:
        ExecutorUnavailableError: With the install command.
    """
    if kind is ExecutorKind.RAY:
        from placebench.runner.ray_executor import INSTALL, ExecutorUnavailableError

        try:
            import ray  # noqa: F401
        except ImportError:
            raise ExecutorUnavailableError(
                f"--executor ray needs Ray, which is not installed: {INSTALL}"
            ) from None


def make_executor(kind: ExecutorKind, workers: int | None, address: str | None = None) -> Executor:
    """The executor of ``kind`` with ``workers`` parallel trials (its ``workers`` attribute).

    Raises:
        ExecutorUnavailableError: If the kind cannot run here (Ray missing, cluster unreachable).
    """
    if kind is ExecutorKind.RAY:
        from placebench.runner.ray_executor import RayExecutor

        return RayExecutor(workers, address)
    if address is not None:
        raise ValueError("--address is for --executor ray")
    return LocalExecutor(workers or default_workers())
