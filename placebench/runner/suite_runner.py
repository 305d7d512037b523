"""Running a suite: every trial x every combination of algorithms, isolated, resumable.

Everything a run can get wrong before it starts is checked first
(:mod:`placebench.runner.run_preparation`), so a bad command fails in a second with a message,
not after an hour. Trials are submitted trial-major (trial 0 of every
algorithm group, then trial 1, ...), so a run stopped early still compares the groups on the same
trials. Each finished trial's row is stored at once (atomically); ``--resume`` runs exactly the
(group, trial) pairs that have no sound row yet (a damaged row file is quarantined and its trial
run again; files that are not rows of the run are reported and ignored). Ctrl-C or SIGTERM stops
the run within about a second, the summary of what finished written and the resume command given.
"""

from __future__ import annotations

import contextlib
import json
import logging
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from placebench.config import SuiteConfig
from placebench.evaluation.acceptance import summarize
from placebench.exceptions import RunInterruptedError, StorageError, os_error_reason
from placebench.outcomes import FailureReason, Outcome, Stage
from placebench.pipeline.algorithms import Algorithms
from placebench.runner.executor import ExecutorKind, default_workers, make_executor
from placebench.runner.isolation import abort_all, allow_trials, run_isolated, start_fork_server
from placebench.runner.progress import Progress, RunPlan
from placebench.runner.results import ResultStore
from placebench.runner.run_preparation import RunOptions, algorithm_groups, group_stacks, prepare, run_objects
from placebench.runner.trial_spec import SUCCESS, TrialSpec, error_row
from placebench.scene.object_preparation import prepare_objects
from placebench.versions import versions

__all__ = ["Progress", "RunOptions", "RunPlan", "RunResult", "algorithm_groups", "run_suite"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class RunResult:
    """A finished run.

    Attributes:
        out: The output directory.
        table: The trials table.
        summary: The summary (summary.json's content).
        ran: Trials run in this session.
    """

    out: Path
    table: pd.DataFrame
    summary: dict[str, Any]
    ran: int


def run_suite(
    options: RunOptions,
    progress: Callable[[Progress], None] | None = None,
    on_plan: Callable[[RunPlan], None] | None = None,
    on_prepare: Callable[[str], None] | None = None,
) -> RunResult:
    """Runs (or resumes) a suite; see the module docstring.

    Args:
        options: The command.
        progress: Called at the start and after each finished trial.
        on_plan: Called once everything is checked, before the first trial, with what will run.
        on_prepare: Called with a line per object being prepared (decomposed, its ground truth
            computed) before the first trial; only objects no cache holds take time.

    Raises:
        PlacebenchError: For bad input, before any trial runs.
        RunInterruptedError: On Ctrl-C or SIGTERM, within about a second: the running trials killed
            (they run again on resume), the table and summary of what finished written.
        StorageError: If a row cannot be stored (full disk, directory gone); what is stored stays.
    """
    cfg, groups, seed, store = prepare(options)
    # Decompositions and ground truth once per mesh, now: never inside a trial's time limit.
    prepare_objects(run_objects(cfg, options.objects_dir), report=on_prepare)
    stacks = group_stacks(options.algorithms, options.stacks)
    scan = store.scan(cfg.name, seed, cfg.trials, len(groups))
    for line in scan.report():
        logger.warning("%s", line)
    pending = [
        TrialSpec(
            cfg,
            t,
            seed,
            g,
            options.objects_dir,
            gi,
            options.images,
            str(store.images_dir),
            options.record,
            str(store.out),
            stacks[gi],
        )
        for t in range(cfg.trials)
        for gi, g in enumerate(groups)
        if (gi, t) not in scan.rows
    ]
    state = _RunState(cfg.trials * len(groups), list(scan.rows.values()))
    if options.executor is ExecutorKind.LOCAL:
        start_fork_server()  # from this thread: its parent-death signal follows the runner
    allow_trials()
    stopped: BaseException | None = None
    with _stop_on_sigterm(), make_executor(options.executor, options.workers, options.address) as executor:
        if on_plan is not None:
            on_plan(_plan(options, cfg, groups, executor, store, len(pending)))
        if progress:
            progress(state.progress(None))
        try:
            _run_pending(executor, pending, options, store, state, progress)
        except (KeyboardInterrupt, OSError) as exc:
            abort_all()  # every running trial's process now; their threads return at once
            stopped = exc
    try:
        table = store.frame(state.rows)
        store.write_table(table)
        summary = summarize(table, cfg.name)
        store.write_text("summary.json", json.dumps(summary, indent=1))
    except OSError as exc:
        stopped = stopped or exc
        table, summary = store.frame(state.rows), {}
    if stopped is not None:
        resume = options.resume_command or f"placebench run --suite {cfg.name} --out {store.out} --resume"
        if isinstance(stopped, KeyboardInterrupt):
            raise RunInterruptedError(len(state.rows), state.total, resume) from None
        assert isinstance(stopped, OSError)
        raise StorageError(
            f"{os_error_reason(stopped)}; {len(state.rows)} of {state.total} trials are stored in "
            f"{store.out}; fix it, then finish the run with: {resume}"
        ) from None
    return RunResult(store.out, table, summary, state.ran)


def _plan(
    options: RunOptions,
    cfg: SuiteConfig,
    groups: list[Algorithms],
    executor: Executor,
    store: ResultStore,
    pending: int,
) -> RunPlan:
    defaults = Algorithms().as_dict()
    chosen = tuple(
        ", ".join(f"{k}={v}" for k, v in g.as_dict().items() if defaults.get(k) != v) for g in groups
    )
    return RunPlan(
        cfg.name,
        cfg.trials,
        chosen,
        _workers(executor, options),
        options.executor.value,
        str(store.out),
        pending,
        cfg.sensors.depth.value,
        options.record.value,
    )


def _workers(executor: Executor, options: RunOptions) -> int:
    return int(getattr(executor, "workers", options.workers or default_workers()))


class _RunState:
    """The rows of a run so far and its counters."""

    def __init__(self, total: int, rows: list[dict[str, Any]]) -> None:
        self.total = total
        self.rows = rows
        self.ran = 0
        self.successes = sum(r.get("outcome") == SUCCESS for r in rows)
        self.errors = sum(r.get("outcome") == Outcome.ERROR.value for r in rows)
        self.t0 = time.perf_counter()

    def add(self, row: dict[str, Any]) -> None:
        self.rows.append(row)
        self.ran += 1
        self.successes += row.get("outcome") == SUCCESS
        self.errors += row.get("outcome") == Outcome.ERROR.value

    def progress(self, row: dict[str, Any] | None) -> Progress:
        done = len(self.rows)
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / self.ran * (self.total - done) if self.ran else None
        return Progress(done, self.total, self.successes, self.errors, elapsed, eta, row)


def _run_pending(
    executor: Executor,
    pending: list[TrialSpec],
    options: RunOptions,
    store: ResultStore,
    state: _RunState,
    progress: Callable[[Progress], None] | None,
) -> None:
    """Runs the pending trials, ``workers`` at a time, storing each row as it comes."""
    workers = _workers(executor, options)
    stamp = versions()
    queue = list(reversed(pending))
    running: dict[Future[dict[str, Any]], TrialSpec] = {}
    last_write = time.perf_counter()
    try:
        while queue or running:
            while queue and len(running) < workers:
                spec = queue.pop()
                running[executor.submit(run_isolated, spec, options.limits)] = spec
            complete, _ = wait(set(running), return_when=FIRST_COMPLETED)
            for future in complete:
                spec = running.pop(future)
                try:
                    result = future.result()
                except Exception as exc:  # the executor lost it (e.g. a node died, retries spent)
                    result = error_row(
                        spec, Stage.TRIAL, FailureReason.ERROR, f"the executor lost the trial: {exc!r}"[:1000]
                    )
                row = store.add({**result, **stamp})
                state.add(row)
                if progress:
                    progress(state.progress(row))
            if time.perf_counter() - last_write > 5.0:  # keep trials.parquet current on long runs
                store.write_table(store.frame(state.rows))
                last_write = time.perf_counter()
    finally:
        for future in running:
            future.cancel()


@contextlib.contextmanager
def _stop_on_sigterm() -> Iterator[None]:
    """SIGTERM stops the run like Ctrl-C (main thread only; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
