"""A finished (or stopped) run's directory, read back: its trials' rows, specs, recordings, logs.

Everything a single trial needs to be shown, replayed, rendered or run again is in the run
directory: ``run.json`` (the suite's resolved configuration, the master seed, the algorithm
groups, the objects), ``rows/`` (each trial's row), ``recordings/`` and ``logs/``. A trial's scene
is rebuilt from its seed exactly as the trial built it (:func:`RunDirectory.scene`), so a recording
holds states, never a model.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from placebench.config import ConfigError, SuiteConfig, parse_suite
from placebench.pipeline.algorithms import Algorithms
from placebench.runner.results import ResultStore
from placebench.runner.trial_spec import LOGS, RECORDINGS, SUCCESS, TrialSpec, trial_stem
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import TrialScene
from placebench.sim.recording import Recording, RecordingError


class RunDirectoryError(ConfigError):
    """A run directory, or a trial in it, that is not there or cannot be read."""


@dataclass(frozen=True)
class TrialId:
    """A trial of a run: its algorithm group and index."""

    group: int
    trial: int

    @property
    def stem(self) -> str:
        """File stem of the trial's row, recording and log."""
        return trial_stem(self.group, self.trial)

    def __str__(self) -> str:
        return f"trial {self.trial}" + (f" of group {self.group}" if self.group else "")


class RunDirectory:
    """A run's output directory (``placebench run --out``).

    Args:
        path: The directory.

    Raises:
        RunDirectoryError: If it holds no run (no ``run.json``).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not (self.path / "run.json").is_file():
            what = "no such directory" if not self.path.exists() else "no run.json in it"
            raise RunDirectoryError(f"{self.path} is not a placebench run directory ({what})")
        self.store = ResultStore(self.path)

    @cached_property
    def identity(self) -> dict[str, Any]:
        """``run.json``: the suite's configuration, seed, trials, groups, objects."""
        path = self.path / "run.json"
        try:
            data = json.loads(path.read_text())
            data["suite"], data["config"], data["groups"], data["master_seed"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise RunDirectoryError(f"{path} is damaged ({exc!r})") from None
        return dict(data)

    @cached_property
    def settings(self) -> dict[str, Any]:
        """The run's resolved suite as the TOML table ``run.json`` keeps (``config``)."""
        try:
            return tomllib.loads(self.identity["config"])
        except (tomllib.TOMLDecodeError, TypeError) as exc:
            raise RunDirectoryError(f"{self.path / 'run.json'} (config): malformed TOML: {exc}") from None

    @cached_property
    def suite(self) -> SuiteConfig:
        """The run's resolved suite (as its trials ran)."""
        return parse_suite(self.settings, self.identity["suite"], f"{self.path / 'run.json'} (config)")

    @cached_property
    def groups(self) -> list[Algorithms]:
        """The run's algorithm groups, by index."""
        return [Algorithms(**g).validate() for g in self.identity["groups"]]

    @cached_property
    def rows(self) -> dict[TrialId, dict[str, Any]]:
        """Every stored row, by trial."""
        return {TrialId(int(r["group"]), int(r["trial"])): r for r in self.store.rows()}

    def trial_id(self, trial: int, group: int | None = None) -> TrialId:
        """The trial asked for (group 0 unless given, or unless the run has one group).

        Raises:
            RunDirectoryError: If the run has no such trial or group, naming the valid range.
        """
        groups = len(self.identity["groups"])
        trials = int(self.identity.get("trials", 0))
        g = 0 if group is None else group
        if not 0 <= g < groups:
            raise RunDirectoryError(f"--group {g}: {self.path} has groups 0 to {groups - 1}")
        if not 0 <= trial < trials:
            raise RunDirectoryError(f"--trial {trial}: {self.path} has trials 0 to {trials - 1}")
        return TrialId(g, trial)

    def row(self, tid: TrialId) -> dict[str, Any]:
        """A finished trial's stored row.

        Raises:
            RunDirectoryError: If the trial has not finished (no row).
        """
        row = self.rows.get(tid)
        if row is None:
            raise RunDirectoryError(f"{tid} of {self.path} has no row (it did not finish; --resume runs it)")
        return row

    def failures(self) -> list[TrialId]:
        """The trials that did not succeed, in order."""
        return sorted(
            (t for t, r in self.rows.items() if r.get("outcome") != SUCCESS), key=lambda t: (t.group, t.trial)
        )

    def spec(self, tid: TrialId) -> TrialSpec:
        """The trial as it ran (no images, recording or log: for running it again here).

        Its stack is its group's, as its stored row names it ("" where no row of the group does).
        """
        return TrialSpec(
            self.suite,
            tid.trial,
            int(self.identity["master_seed"]),
            self.groups[tid.group],
            self.identity.get("objects_dir"),
            tid.group,
            stack=self.group_stacks.get(tid.group, ""),
        )

    @cached_property
    def group_stacks(self) -> dict[int, str]:
        """The stack each group's stored rows name (``run --stack``), by group index."""
        return {t.group: str(r["stack"]) for t, r in self.rows.items() if isinstance(r.get("stack"), str)}

    @cached_property
    def columns(self) -> frozenset[str]:
        """Every column any stored row has: the columns of the version that made the run."""
        return frozenset(c for r in self.rows.values() for c in r)

    def scene(self, tid: TrialId) -> TrialScene:
        """The trial's scene, rebuilt from its seed."""
        spec = self.spec(tid)
        return generate_scene(spec.suite, spec.trial, spec.master_seed, spec.objects_dir)

    def recording_path(self, tid: TrialId) -> Path:
        """Where the trial's recording is (or would be)."""
        return self.path / RECORDINGS / f"{tid.stem}.npz"

    def recording(self, tid: TrialId) -> Recording:
        """The trial's recording.

        Raises:
            RunDirectoryError: If it was not kept (naming ``--record``) or cannot be read.
        """
        path = self.recording_path(tid)
        if not path.is_file():
            raise RunDirectoryError(
                f"{tid} of {self.path} has no recording ({path} is missing): runs keep failed trials' "
                "recordings by default; run with --record all to keep every trial's"
            )
        try:
            return Recording.load(path)
        except RecordingError as exc:
            raise RunDirectoryError(str(exc)) from None

    def log_path(self, tid: TrialId) -> Path:
        """Where the trial's log is (or would be)."""
        return self.path / LOGS / f"{tid.stem}.log"
