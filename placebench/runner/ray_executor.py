"""``--executor ray``: the same trials on a Ray cluster (or a local Ray instance).

Each submitted call becomes a Ray task (one CPU) whose object reference is handed back as a
``concurrent.futures.Future``, so the runner is unchanged. Inside the task the trial still runs in
its own child process with its time and memory limits (:func:`run_isolated`). A Ray worker or node
lost mid-trial makes Ray retry the task (``max_retries``, default 2) on another worker; if it keeps
failing, the future raises and the runner records the trial as an ``error`` with the reason.
Results are written by the runner on the driver only, so nothing is lost or duplicated, and
``--resume`` works across executors (the rows are the same files).

Decompositions and ground-truth caches are content-addressed files written atomically (a temporary
file renamed into place), so nodes that rebuild the same entry at once never see a partial file.
On a cluster every node needs placebench installed (the same version) and its object data.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from concurrent.futures import Executor, Future
from typing import Any

from placebench.exceptions import PlacebenchError

logger = logging.getLogger(__name__)

#: How to get Ray.
INSTALL = "pip install 'placebench[ray]'  (or: pip install ray)"


class ExecutorUnavailableError(PlacebenchError):
    """The chosen executor cannot run here (e.g. Ray is not installed)."""


def import_ray() -> Any:
    """The ``ray`` module.

    Raises:
        ExecutorUnavailableError: If Ray is not installed, with the install command.
    """
    try:
        import ray
    except ImportError:
        raise ExecutorUnavailableError(
            f"--executor ray needs Ray, which is not installed: {INSTALL}"
        ) from None
    return ray


def _call(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    return fn(*args, **kwargs)


class RayExecutor(Executor):
    """Trials as Ray tasks.

    Args:
        workers: Tasks in flight; by default the cluster's CPUs.
        address: ``auto``, ``HOST:PORT`` or ``ray://HOST:PORT`` of an existing cluster; None starts
            a local instance with ``workers`` CPUs.
        max_retries: Times Ray reruns a task whose worker died.

    Raises:
        ExecutorUnavailableError: If Ray is not installed or the cluster cannot be reached.
    """

    def __init__(self, workers: int | None = None, address: str | None = None, max_retries: int = 2) -> None:
        try:
            import ray
        except ImportError:
            raise ExecutorUnavailableError(
                f"--executor ray needs Ray, which is not installed: {INSTALL}"
            ) from None
        self._ray = ray
        self._owns = False
        if not ray.is_initialized():
            try:
                if address:
                    ray.init(address=address, log_to_driver=False, include_dashboard=False)
                else:
                    ray.init(num_cpus=workers, log_to_driver=False, include_dashboard=False)
                    self._owns = True
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise ExecutorUnavailableError(
                    f"cannot start or reach Ray at {address or 'local'}: {exc}"
                ) from None
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.workers = workers or cpus
        self._remote = ray.remote(num_cpus=1, max_retries=max_retries)(_call)

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Runs ``fn(*args, **kwargs)`` as a Ray task."""
        return self._remote.remote(fn, *args, **kwargs).future()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stops the local Ray instance this executor started (a cluster it joined stays up)."""
        if self._owns and self._ray.is_initialized():
            self._ray.shutdown()
