"""Running a suite: every trial x every combination of algorithms, isolated, resumable.

Everything a run can get wrong before it starts (suite, overrides, algorithm names, object
directory, an output directory holding another run) is checked first, so a bad command fails in
a second with a message, not after an hour. Trials are submitted trial-major (trial 0 of every
algorithm group, then trial 1, ...), so a run stopped early still compares the groups on the same
trials. Each finished trial's row is stored at once (atomically); ``--resume`` runs exactly the
(group, trial) pairs that have no row yet.
"""

from __future__ import annotations

import itertools
import json
import logging
import platform
import subprocess
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import mujoco
import pandas as pd

from placebench import __version__
from placebench.config import ConfigError, SuiteConfig, load_suite, suite_to_toml
from placebench.constants import BENCHMARK_VERSION
from placebench.evaluation.acceptance import summarize
from placebench.outcomes import FailureReason, Outcome, Stage
from placebench.pipeline.algorithms import Algorithms, parse_choice
from placebench.runner.executor import ExecutorKind, check_available, default_workers, make_executor
from placebench.runner.isolation import TrialLimits, run_isolated
from placebench.runner.results import ResultStore
from placebench.runner.trial_spec import SUCCESS, ImagePolicy, TrialSpec, error_row

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class RunOptions:
    """A ``placebench run`` command.

    Attributes:
        suite: Suite name.
        out: Output directory.
        trials: Number of trials (the suite's default if None).
        master_seed: Master seed (the suite's default if None).
        workers: Trials in parallel (the machine's cores if None).
        algorithms: ``stage=name`` choices; several for one stage (or ``stage=a,b``) run each on
            the same trials.
        overrides: ``key=value`` suite overrides.
        objects_dir: A user mesh directory replacing the suite's held objects.
        resume: Finish the run already in ``out``.
        limits: Per-trial time and memory limits.
        images: Which trials get start/end PNGs.
        executor: Where trials run.
        address: The Ray cluster's address (``--executor ray``; None starts a local instance).
    """

    suite: str
    out: Path
    trials: int | None = None
    master_seed: int | None = None
    workers: int | None = None
    algorithms: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()
    objects_dir: str | None = None
    resume: bool = False
    limits: TrialLimits = field(default_factory=TrialLimits)
    images: ImagePolicy = ImagePolicy.NONE
    executor: ExecutorKind = ExecutorKind.LOCAL
    address: str | None = None


@dataclass(frozen=True)
class Progress:
    """Where a run stands.

    Attributes:
        done: Trials finished (this session and before).
        total: Trials of the run.
        successes: Placing successes so far.
        errors: Crashed, hung or erroring trials so far.
        elapsed: Wall seconds of this session.
        eta: Estimated wall seconds left (None until a trial of this session finished).
        last: The row that just finished (None at the start).
    """

    done: int
    total: int
    successes: int
    errors: int
    elapsed: float
    eta: float | None
    last: dict[str, Any] | None = None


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


def algorithm_groups(choices: Iterable[str]) -> list[Algorithms]:
    """Every combination of the alternatives given per stage (defaults elsewhere).

    Raises:
        AlgorithmSpecError, InvalidChoiceError, PluginError: For a bad choice (before any trial).
    """
    per_stage: dict[str, list[str]] = {}
    for choice in choices:
        stage, names = parse_choice(choice)
        for name in (n.strip() for n in names.split(",")):
            if name and name not in per_stage.setdefault(stage, []):
                per_stage[stage].append(name)
    stages = list(per_stage)
    groups = []
    for combo in itertools.product(*(per_stage[s] for s in stages)):
        groups.append(Algorithms().with_choices([f"{s}={n}" for s, n in zip(stages, combo, strict=True)]))
    return groups or [Algorithms().validate()]


def git_revision() -> str:
    """The checkout's git revision (with ``-dirty`` for local changes), or "" outside git."""
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        if rev.returncode != 0:
            return ""
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return ""


def versions() -> dict[str, str]:
    """Versions stored with every row."""
    return {
        "placebench_version": __version__,
        "mujoco_version": mujoco.__version__,
        "python_version": platform.python_version(),
        "git_revision": git_revision(),
    }


def prepare(options: RunOptions) -> tuple[SuiteConfig, list[Algorithms], int, ResultStore]:
    """Resolves and checks everything before the first trial.

    Returns:
        The resolved suite, the algorithm groups, the master seed, and the result store.

    Raises:
        PlacebenchError: For any bad input, naming it and what is valid.
    """
    cfg = load_suite(options.suite, list(options.overrides))
    if options.trials is not None:
        if options.trials < 1:
            raise ConfigError(f"--trials must be >= 1, got {options.trials}")
        cfg = replace(cfg, trials=options.trials)
    seed = cfg.seed if options.master_seed is None else options.master_seed
    if seed < 0:
        raise ConfigError(f"--seed must be >= 0, got {seed}")
    cfg = replace(cfg, seed=seed)
    if options.objects_dir is not None and not Path(options.objects_dir).is_dir():
        raise ConfigError(f"--objects {options.objects_dir!r} is not a directory of meshes")
    if options.address is not None and options.executor is not ExecutorKind.RAY:
        raise ConfigError("--address is for --executor ray")
    if options.workers is not None and options.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {options.workers}")
    if options.limits.time_limit <= 0:
        raise ConfigError(f"--time-limit must be > 0 s, got {options.limits.time_limit}")
    groups = algorithm_groups(options.algorithms)
    check_available(options.executor)
    store = ResultStore(options.out)
    identity = {
        "suite": cfg.name,
        "config": suite_to_toml(cfg),
        "master_seed": seed,
        "trials": cfg.trials,
        "groups": [g.as_dict() for g in groups],
        "objects_dir": options.objects_dir,
        "benchmark_version": BENCHMARK_VERSION,
    }
    store.check_identity(identity, options.resume)
    store.write_text("config.toml", suite_to_toml(cfg))
    return cfg, groups, seed, store


def run_suite(options: RunOptions, progress: Callable[[Progress], None] | None = None) -> RunResult:
    """Runs (or resumes) a suite; see the module docstring.

    Args:
        options: The command.
        progress: Called at the start and after each finished trial.

    Raises:
        PlacebenchError: For bad input, before any trial runs.
    """
    cfg, groups, seed, store = prepare(options)
    done = store.completed()
    pending = [
        TrialSpec(cfg, t, seed, g, options.objects_dir, gi, options.images, str(store.images_dir))
        for t in range(cfg.trials)
        for gi, g in enumerate(groups)
        if (gi, t) not in done
    ]
    total = cfg.trials * len(groups)
    stamp = versions()
    rows = store.rows() if done else []  # read once; new rows join in memory
    successes = sum(r.get("outcome") == SUCCESS for r in rows)
    errors = sum(r.get("outcome") == Outcome.ERROR.value for r in rows)
    finished = len(done)
    t0 = time.perf_counter()
    if progress:
        progress(Progress(finished, total, successes, errors, 0.0, None))
    ran = 0
    last_write = 0.0
    with make_executor(options.executor, options.workers, options.address) as executor:
        workers = int(getattr(executor, "workers", options.workers or default_workers()))
        queue = list(reversed(pending))
        running: dict[Future[dict[str, Any]], TrialSpec] = {}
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
                            spec,
                            Stage.TRIAL,
                            FailureReason.ERROR,
                            f"the executor lost the trial: {exc!r}"[:1000],
                        )
                    row = store.add({**result, **stamp})
                    rows.append(row)
                    ran += 1
                    finished += 1
                    successes += row.get("outcome") == SUCCESS
                    errors += row.get("outcome") == Outcome.ERROR.value
                    elapsed = time.perf_counter() - t0
                    eta = elapsed / ran * (total - finished) if ran else None
                    if progress:
                        progress(Progress(finished, total, successes, errors, elapsed, eta, row))
                if time.perf_counter() - last_write > 5.0:  # keep trials.parquet current on long runs
                    store.write_table(store.frame(rows))
                    last_write = time.perf_counter()
        except BaseException:
            for future in running:
                future.cancel()
            raise
    table = store.frame(rows)
    store.write_table(table)
    summary = summarize(table, cfg.name)
    store.write_text("summary.json", json.dumps(summary, indent=1))
    return RunResult(store.out, table, summary, ran)


def format_progress(p: Progress, width: int = 30) -> str:
    """A one-line progress bar: trials done, successes so far, errors and the ETA."""
    frac = p.done / p.total if p.total else 1.0
    filled = round(frac * width)
    bar = "#" * filled + "-" * (width - filled)
    eta = "ETA --" if p.eta is None else f"ETA {_duration(p.eta)}"
    rate = f"{p.successes / p.done:.0%}" if p.done else "-"
    return (
        f"[{bar}] {p.done}/{p.total} trials, {p.successes} successes ({rate}), {p.errors} errors, "
        f"{_duration(p.elapsed)} elapsed, {eta}"
    )


def _duration(seconds: float) -> str:
    s = int(seconds)
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"
