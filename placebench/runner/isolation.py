"""Running one trial in its own process, with a wall-time and a memory limit.

A trial that segfaults, hangs or exhausts its memory must not take the suite with it. Each trial
runs in a fresh child process forked from a clean, single-threaded fork server that has the
package imported already (cheap to start, no locks inherited from the runner's threads). The child
sets its address-space limit, runs :func:`~placebench.runner.trial.run_trial` and sends the row
back through a pipe. The parent waits at most the wall-time limit; a child that is still running
is killed, one that dies without a row is recorded with the signal that killed it.

Stopping: :func:`abort_all` (the runner calls it on Ctrl-C) kills every running trial process at
once and makes every :func:`run_isolated` call return within a fraction of a second, with no row
(:class:`TrialAbortedError`): an interrupted trial is not a result and runs again on ``--resume``.
Trial processes ignore SIGINT (the runner decides) and die with the runner
(:mod:`placebench.runner.orphan_guard`).
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing as mp
import os
import resource
import signal
import site
import threading
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import placebench
from placebench.outcomes import FailureReason, Stage
from placebench.runner.orphan_guard import die_with_parent
from placebench.runner.threads import single_thread_environment
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import TrialSpec, error_row

logger = logging.getLogger(__name__)

#: Modules the fork server imports once, so each trial's process starts warm.
PRELOAD = [
    "placebench.runner.orphan_guard",
    "placebench.runner.trial",
    "placebench.pipeline.pipeline",
    "placebench.runner.prewarm",
]
#: Seconds between checks for an abort while a trial runs.
POLL = 0.1


@dataclass(frozen=True)
class TrialLimits:
    """Per-trial resource limits.

    Attributes:
        time_limit: Wall seconds before the trial is killed (``timeout``).
        memory_limit: Address-space limit of the trial's process, bytes (None: unlimited).
    """

    time_limit: float = 600.0
    memory_limit: int | None = 8 * 1024**3


_CONTEXT: Any = None
_ABORT = threading.Event()
_LIVE: set[Any] = set()
_LIVE_LOCK = threading.Lock()


class TrialAbortedError(Exception):
    """The trial was killed by :func:`abort_all`; it has no row and runs again on resume."""


def abort_all() -> int:
    """Kills every running trial process and makes new ones refuse to start; returns how many."""
    _ABORT.set()
    with _LIVE_LOCK:
        live = list(_LIVE)
    for proc in live:
        with contextlib.suppress(OSError, ValueError):  # already gone
            proc.kill()
    return len(live)


def allow_trials() -> None:
    """Lets trials run again after :func:`abort_all` (a new run in the same process)."""
    _ABORT.clear()


def _ready() -> None:
    """A trial process that does nothing: forked once the fork server has imported PRELOAD."""


def _package() -> str:
    """The file this process imported ``placebench`` from."""
    return str(Path(placebench.__file__).resolve())


@contextlib.contextmanager
def _server_environment() -> Iterator[None]:
    """The environment the fork server starts in: it imports this process's ``placebench``.

    Python 3.11's fork server imports PRELOAD before it takes its parent's ``sys.path``, with the
    working directory first: run from a directory holding another ``placebench`` (another
    checkout), every trial ran that code while the rows named this one. The server starts with
    no working directory on its path (``PYTHONSAFEPATH``) and, for a checkout rather than an
    installed package, that checkout first. The parent's own environment is restored after.
    """
    root = str(Path(_package()).parents[1])
    saved = {name: os.environ.get(name) for name in ("PYTHONPATH", "PYTHONSAFEPATH")}
    os.environ["PYTHONSAFEPATH"] = "1"
    installed = {str(Path(p).resolve()) for p in site.getsitepackages()}
    if root not in installed:
        os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (root, saved["PYTHONPATH"]) if p)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def start_fork_server() -> None:
    """Starts the fork server from the calling thread (the runner's main thread).

    Its parent-death signal is tied to the thread that started it, so it must not be a worker
    thread that ends with the run's executor.
    """
    ctx = _context()
    if ctx.get_start_method() == "forkserver":
        # The server imports PRELOAD before it forks anything: wait for that here, so the first
        # trial's wall clock (its time limit) does not pay the imports the others are spared.
        warm = ctx.Process(target=_ready, daemon=True)
        warm.start()
        warm.join()


def process_context() -> Any:
    """The multiprocessing context trials' processes start from.

    A fork server where there is one (it preloads a trial's modules), else spawn; the numeric
    libraries of its processes run one thread each.
    """
    return _context()


def _context() -> Any:
    global _CONTEXT
    if _CONTEXT is None:
        methods = mp.get_all_start_methods()
        single_thread_environment()  # inherited by the fork server, read at its import
        if "forkserver" in methods:
            from multiprocessing import forkserver

            server = mp.get_context("forkserver")
            server.set_forkserver_preload(PRELOAD)
            with _server_environment():
                forkserver.ensure_running()  # started here, so always in that environment
            _CONTEXT = server
        else:  # pragma: no cover - platforms without fork
            _CONTEXT = mp.get_context("spawn")
    return _CONTEXT


def _child(spec: TrialSpec, conn: Connection, memory_limit: int | None, parent: int, package: str) -> None:
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the runner, which kills us
    if memory_limit is not None:
        resource.setrlimit(resource.RLIMIT_AS, (memory_limit, memory_limit))

    running: list[Any] = [Stage.TRIAL, {}]  # the stage running and the row as it stood then

    def progress(stage: Stage, partial: dict[str, Any]) -> None:  # the parent keeps the last
        running[:] = [stage, partial]
        conn.send(("progress", stage.value, partial))

    here = _package()
    try:
        if here != package:  # a fork server started with another path: not this code's trial
            message = f"the trial's process runs placebench from {here}, the runner from {package}"
            row = error_row(spec, Stage.TRIAL, FailureReason.ERROR, message, {})
        else:
            row = run_trial(spec, progress).row
    except MemoryError:
        limit = f"{memory_limit / 1024**3:.1f} GiB" if memory_limit else "the machine's memory"
        row = error_row(spec, running[0], FailureReason.ERROR, f"out of memory (limit {limit})", running[1])
    except BaseException as exc:  # anything else the trial let through is its error, with the trace
        text = "".join(traceback.format_exception(exc, limit=-4)).replace("\n", " | ")
        row = error_row(
            spec, running[0], FailureReason.ERROR, f"{type(exc).__name__}: {exc} | {text}", running[1]
        )
    usage = resource.getrusage(resource.RUSAGE_SELF)  # this process is the trial's alone
    row["memory_peak_mb"] = round(usage.ru_maxrss / 1024.0, 1)
    row["cpu_total"] = round(usage.ru_utime + usage.ru_stime, 3)
    conn.send(("row", row))
    conn.close()


def _signal_name(code: int) -> str:
    try:
        return signal.Signals(-code).name
    except ValueError:
        return f"signal {-code}"


def run_isolated(spec: TrialSpec, limits: TrialLimits) -> dict[str, Any]:
    """Runs one trial in a child process; always returns a row (an error row if it died).

    Args:
        spec: The trial.
        limits: Its wall-time and memory limits.

    Raises:
        TrialAbortedError: If :func:`abort_all` was called before or while it ran.
    """
    if _ABORT.is_set():
        raise TrialAbortedError
    ctx = _context()
    wall0 = time.perf_counter()
    parent, child = ctx.Pipe(duplex=False)
    args = (spec, child, limits.memory_limit, os.getpid(), _package())
    proc = ctx.Process(target=_child, args=args, daemon=True)
    with _LIVE_LOCK:
        proc.start()
        _LIVE.add(proc)
    child.close()
    try:
        return _collect(spec, limits, proc, parent, wall0)
    finally:
        with _LIVE_LOCK:
            _LIVE.discard(proc)


def _collect(
    spec: TrialSpec, limits: TrialLimits, proc: Any, parent: Connection, wall0: float
) -> dict[str, Any]:
    """Waits for a trial's row (at most its time limit), then reaps its process."""
    row: dict[str, Any] | None = None
    running: Stage = Stage.TRIAL  # the stage running, and the row as it stood when it started
    partial: dict[str, Any] = {}
    deadline = wall0 + limits.time_limit
    try:
        while row is None:
            if _ABORT.is_set():
                proc.kill()
                proc.join(5.0)
                raise TrialAbortedError
            left = deadline - time.perf_counter()
            if left > 0 and not parent.poll(min(left, POLL)):
                continue
            if left <= 0:
                proc.kill()
                proc.join(5.0)
                row = error_row(
                    spec,
                    running,
                    FailureReason.TIMEOUT,
                    f"killed after the {limits.time_limit:.0f} s time limit",
                    partial,
                )
                break
            try:
                message = parent.recv()
            except EOFError:  # died before sending its row (segfault, kill)
                if _ABORT.is_set():
                    proc.join(5.0)
                    raise TrialAbortedError from None
                break
            if message[0] == "progress":
                running, partial = Stage(message[1]), message[2]
            else:
                row = message[1]
    finally:
        parent.close()
    proc.join(10.0)
    if proc.is_alive():  # sent its row but does not exit: make sure it goes
        proc.kill()
        proc.join(5.0)
    if row is None:
        code = proc.exitcode if proc.exitcode is not None else 0
        what = f"crashed ({_signal_name(code)})" if code < 0 else f"exited with status {code}"
        if code == -signal.SIGKILL:
            what += "; killed from outside, possibly for memory"
        row = error_row(
            spec, running, FailureReason.ERROR, f"the trial's process {what} without a result", partial
        )
    row.setdefault("time_total", time.perf_counter() - wall0)
    return row
