"""Everything a run checks before its first trial, and the run's output directory.

A bad command fails in a second with a message naming what is wrong and what is valid, not after
an hour: the suite (a name from ``tasks/``, or ``--suite-file``) and its overrides with their
ranges, the floor plan's capacity, every held object (each user mesh loaded and checked, all
problems listed at once), the algorithm names and their optional dependencies, the numbers of the
command, the executor, and the output directory (writable; holding no other run; its rows
checked on ``--resume``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from placebench.config import (
    ConfigError,
    ObjectSetKind,
    SuiteConfig,
    load_suite,
    load_suite_file,
    suite_to_toml,
)
from placebench.constants import BENCHMARK_VERSION
from placebench.pipeline.algorithms import Algorithms, parse_choice
from placebench.pipeline.stacks import load_stack
from placebench.robot.depth_render import DepthBackendUnavailableError, resolve_backend
from placebench.runner.executor import ExecutorKind, check_available
from placebench.runner.isolation import TrialLimits
from placebench.runner.results import ResultStore
from placebench.runner.trial_spec import ArtifactPolicy
from placebench.scene.layout_capacity import check_layout_capacity
from placebench.scene.object_definition import ObjectDefinition
from placebench.scene.object_sets import held_pool, object_pool
from placebench.scene.render import check_rendering
from placebench.scene.user_objects import load_directory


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
        record: Which trials keep their recording (``placebench view``, ``video``).
        executor: Where trials run.
        address: The Ray cluster's address (``--executor ray``; None starts a local instance).
        suite_file: A suite TOML file outside ``tasks/`` (instead of ``suite``).
        resume_command: The command that resumes this run, printed when it is interrupted.
        stacks: Named stacks (``stacks/*.toml``) run on the same trials; ``algorithms`` change a
            stage in each.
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
    images: ArtifactPolicy = ArtifactPolicy.NONE
    record: ArtifactPolicy = ArtifactPolicy.FAILURES
    executor: ExecutorKind = ExecutorKind.LOCAL
    address: str | None = None
    suite_file: str | None = None
    resume_command: str = ""
    stacks: tuple[str, ...] = ()


def _combinations(choices: Iterable[str]) -> list[list[str]]:
    """Every combination of the alternatives given per stage, as ``stage=name`` lists."""
    per_stage: dict[str, list[str]] = {}
    for choice in choices:
        stage, names = parse_choice(choice)
        for name in (n.strip() for n in names.split(",")):
            if name and name not in per_stage.setdefault(stage, []):
                per_stage[stage].append(name)
    stages = list(per_stage)
    combos = [
        [f"{s}={n}" for s, n in zip(stages, combo, strict=True)]
        for combo in itertools.product(*(per_stage[s] for s in stages))
    ]
    return combos or [[]]


def algorithm_groups(choices: Iterable[str], stacks: Sequence[str] = ()) -> list[Algorithms]:
    """Every combination of the alternatives given per stage (defaults elsewhere), in each stack.

    Args:
        choices: ``stage=name[,name...]`` choices (``--algo``); in a stack they replace its choice
            for that stage.
        stacks: Named stacks (``stacks/*.toml``); none: the thesis's defaults.

    Raises:
        AlgorithmSpecError, InvalidChoiceError, PluginError, StackError: For a bad choice or stack
            (before any trial).
    """
    combos = _combinations(list(choices))
    bases = [load_stack(s).choices for s in stacks] or [()]
    return [Algorithms().with_choices([*base, *combo]) for base in bases for combo in combos]


def group_stacks(choices: Iterable[str], stacks: Sequence[str]) -> list[str]:
    """The stack of each of :func:`algorithm_groups`'s groups ("" without stacks)."""
    n = len(_combinations(list(choices)))
    return [s for s in stacks for _ in range(n)] or [""] * n


def prepare(options: RunOptions) -> tuple[SuiteConfig, list[Algorithms], int, ResultStore]:
    """Resolves and checks everything before the first trial.

    Returns:
        The resolved suite, the algorithm groups, the master seed, and the result store.

    Raises:
        PlacebenchError: For any bad input, naming it and what is valid.
    """
    cfg = load_options_suite(options)
    seed = cfg.seed
    _check_numbers(options)
    check_objects(cfg, options.objects_dir)
    if options.address is not None and options.executor is not ExecutorKind.RAY:
        raise ConfigError("--address is for --executor ray")
    groups = algorithm_groups(options.algorithms, options.stacks)
    check_available(options.executor)
    if options.images is not ArtifactPolicy.NONE:
        check_rendering()  # --images without OpenGL: say so now, not in every row
    try:  # ``auto`` is resolved once, here: every trial of the run, and its identity, use one backend
        cfg = replace(cfg, sensors=replace(cfg.sensors, depth=resolve_backend(cfg.sensors.depth)))
    except DepthBackendUnavailableError as exc:
        raise ConfigError(str(exc)) from None
    store = ResultStore(options.out)
    identity = {
        "suite": cfg.name,
        "config": suite_to_toml(cfg),
        "master_seed": seed,
        "trials": cfg.trials,
        "groups": [g.as_dict() for g in groups],
        **({"stacks": list(options.stacks)} if options.stacks else {}),
        "objects_dir": options.objects_dir,
        "benchmark_version": BENCHMARK_VERSION,
    }
    store.check_identity(identity, options.resume)
    store.write_text("config.toml", suite_to_toml(cfg))
    return cfg, groups, seed, store


def load_options_suite(options: RunOptions) -> SuiteConfig:
    """The command's suite: from ``tasks/`` or ``--suite-file``, with overrides, trials and seed.

    Raises:
        ConfigError, InvalidChoiceError: For a bad name, file, value or override.
    """
    overrides = list(options.overrides)
    if options.suite_file is not None:
        cfg = load_suite_file(Path(options.suite_file), overrides)
    else:
        cfg = load_suite(options.suite, overrides)
    if options.trials is not None:
        if options.trials < 1:
            raise ConfigError(f"--trials must be >= 1, got {options.trials}")
        cfg = replace(cfg, trials=options.trials)
    if options.master_seed is not None:
        if options.master_seed < 0:
            raise ConfigError(f"--seed must be >= 0, got {options.master_seed}")
        cfg = replace(cfg, seed=options.master_seed)
    where = f"suite {cfg.name}" + (f" with --set {' '.join(overrides)}" if overrides else "")
    check_layout_capacity(cfg, where)
    return cfg


def _check_numbers(options: RunOptions) -> None:
    """The command's numbers, for callers that bypass the command line's checks."""
    if options.workers is not None and options.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {options.workers}")
    limit = options.limits.time_limit
    if not (math.isfinite(limit) and limit > 0):
        raise ConfigError(f"--time-limit must be a finite number of seconds > 0, got {limit}")
    memory = options.limits.memory_limit
    if memory is not None and memory <= 0:
        raise ConfigError(f"--memory-limit must be > 0 GiB (or 0 for none), got {memory / 1024**3:g} GiB")


def run_objects(cfg: SuiteConfig, objects_dir: str | None) -> list[ObjectDefinition]:
    """Every object a run's trials may build: the held objects, then the clutter objects."""
    held = held_pool(cfg, objects_dir)
    clutter = object_pool(cfg.clutter.set) if any(cfg.clutter.levels) else []
    names = {d.name for d in held}
    return held + [d for d in clutter if d.name not in names]


def check_objects(cfg: SuiteConfig, objects_dir: str | None) -> None:
    """Checks the held and clutter objects exist and every user mesh is usable (all at once).

    Raises:
        UserObjectError: Listing every problem of every user mesh, with its file.
        InvalidChoiceError: For an unknown object name.
    """
    directory = objects_dir or (cfg.objects.directory if cfg.objects.set is ObjectSetKind.DIRECTORY else None)
    if directory is not None:
        load_directory(directory)
    else:
        object_pool(cfg.objects.set, cfg.objects.names, cfg.objects.directory)
    if any(cfg.clutter.levels):
        object_pool(cfg.clutter.set)
