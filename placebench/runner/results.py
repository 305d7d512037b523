"""A run's output directory: one atomically written file per finished trial, and the tables.

Layout (README, "Running suites"): ``trials.parquet`` (one row per trial), ``summary.json``,
``config.toml`` (the resolved suite), ``run.json`` (what identifies the run, checked on
``--resume``), ``rows/`` (one JSON file per finished trial, the source of truth while the run
goes on) and ``images/``. Every file is written to a temporary name in the same directory and
renamed into place, so a run killed at any moment leaves no half-written file: a trial's row is
either there, whole, or not at all.
"""

from __future__ import annotations

import json
import logging
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from placebench.atomic_io import atomic_path, atomic_write
from placebench.config import ConfigError
from placebench.evaluation.trial_row import TrialRow
from placebench.exceptions import StorageError
from placebench.runner.trial_spec import trial_stem

logger = logging.getLogger(__name__)

#: A row file's name: group and trial index.
ROW_NAME = re.compile(r"g(\d{3})-t(\d{6})\.json")
#: Sub-directory of ``rows/`` where damaged row files are moved (and their trials run again).
QUARANTINE = "quarantine"
#: Columns a row must have to be a finished trial of this run.
REQUIRED = ("group", "trial", "suite", "master_seed", "outcome")


@dataclass
class RowScan:
    """What ``rows/`` holds, each file checked.

    Attributes:
        rows: The finished trials' rows by (group, trial).
        quarantined: Damaged row files (truncated, not JSON, wrong content), moved to
            ``rows/quarantine/``; their trials run again.
        ignored: Files that are not rows of this run, with why; left where they are, never counted.
    """

    rows: dict[tuple[int, int], dict[str, Any]] = field(default_factory=dict)
    quarantined: list[Path] = field(default_factory=list)
    ignored: list[tuple[Path, str]] = field(default_factory=list)

    def report(self) -> list[str]:
        """One line per file that was not taken as a row."""
        lines = [
            f"{p}: damaged, moved to {p.parent / QUARANTINE}/ and its trial runs again"
            for p in self.quarantined
        ]
        lines += [f"{p}: ignored, {why}" for p, why in self.ignored]
        return lines


def _jsonable(value: Any) -> Any:
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return None if math.isnan(float(value)) else float(value)
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _row_json(row: dict[str, Any]) -> bytes:
    return json.dumps({k: _jsonable(v) for k, v in TrialRow(row).items()}, sort_keys=True).encode()


def stored_form(row: dict[str, Any]) -> dict[str, Any]:
    """A row as :meth:`ResultStore.add` would store it (JSON values), without storing it."""
    stored: dict[str, Any] = json.loads(_row_json(row))
    return stored


class ResultStore:
    """The files of one run.

    Args:
        out: The output directory.
    """

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.rows_dir = self.out / "rows"
        self.images_dir = self.out / "images"

    @staticmethod
    def row_name(group: int, trial: int) -> str:
        """File name of a trial's row."""
        return f"{trial_stem(group, trial)}.json"

    def exists(self) -> bool:
        """Whether the directory already holds (part of) a run."""
        return (self.out / "run.json").is_file() or self.rows_dir.is_dir()

    def check_identity(self, identity: dict[str, Any], resume: bool) -> None:
        """Records the run's identity, or checks it against the one there.

        Raises:
            ConfigError: If the directory holds a run and ``resume`` is off, or holds another run.
        """
        path = self.out / "run.json"
        if self.out.exists() and not self.out.is_dir():
            raise ConfigError(f"--out {self.out} is a file, not a directory")
        if not path.is_file() and self.rows_dir.is_dir() and any(self.rows_dir.glob("*.json")):
            raise ConfigError(
                f"{self.out} holds trial rows but no run.json, the file saying which run they belong to; "
                "they cannot be resumed safely: move them away or choose another --out"
            )
        if path.is_file():
            if not resume:
                raise ConfigError(
                    f"{self.out} already holds a run: pass --resume to finish it, or choose another --out"
                )
            try:
                there = json.loads(path.read_text())
            except (OSError, ValueError) as exc:
                raise StorageError(f"{path} is damaged ({exc}); the run cannot be resumed") from None
            if there != identity:
                diff = sorted(k for k in set(there) | set(identity) if there.get(k) != identity.get(k))
                raise ConfigError(
                    f"{self.out} holds a different run (differs in {', '.join(diff)}): "
                    "--resume needs the same suite, seed, trials, algorithms, objects and overrides"
                )
            return
        try:
            atomic_write(path, json.dumps(identity, indent=1, sort_keys=True).encode())
        except OSError as exc:
            raise StorageError(f"cannot write to --out {self.out}: {exc.strerror or exc}") from None

    def scan(self, suite: str, master_seed: int, trials: int, groups: int) -> RowScan:
        """Reads and checks every file of ``rows/`` (see :class:`RowScan`).

        A file whose name is a row's but whose content is not a whole row of this run's suite and
        seed, for the group and trial its name says, is damaged; a row outside the run's trials or
        groups, or any other file, is ignored. Both are reported, never counted.
        """
        found = RowScan()
        if not self.rows_dir.is_dir():
            return found
        for path in sorted(p for p in self.rows_dir.iterdir() if p.is_file()):
            if path.name.startswith(".") and path.name.endswith(".tmp"):
                path.unlink(missing_ok=True)  # a write the runner did not finish
                continue
            match = ROW_NAME.fullmatch(path.name)
            if match is None:
                found.ignored.append((path, "not a row file (rows are named gGGG-tTTTTTT.json)"))
                continue
            g, t = int(match[1]), int(match[2])
            if g >= groups or t >= trials:
                found.ignored.append((path, f"outside this run ({trials} trials x {groups} groups)"))
                continue
            why = _damage(path, suite, master_seed, g, t)
            if why:
                target = self.rows_dir / QUARANTINE / path.name
                target.parent.mkdir(exist_ok=True)
                path.replace(target)
                found.quarantined.append(path)
                logger.warning("%s is damaged (%s): moved to %s, its trial runs again", path, why, target)
                continue
            found.rows[(g, t)] = json.loads(path.read_text())
        return found

    def add(self, row: dict[str, Any]) -> dict[str, Any]:
        """Stores a finished trial's row (atomically); returns it as stored (JSON values).

        Raises:
            OSError: If it cannot be written (the runner stops the run, keeping what is stored).
        """
        data = _row_json(row)
        atomic_write(self.rows_dir / self.row_name(int(row["group"]), int(row["trial"])), data)
        stored: dict[str, Any] = json.loads(data)
        return stored

    def rows(self) -> list[dict[str, Any]]:
        """Every row file's row, as stored (unchecked: :meth:`scan` checks them against a run)."""
        return [
            json.loads(p.read_text())
            for p in sorted(self.rows_dir.glob("g*-t*.json"))
            if ROW_NAME.fullmatch(p.name)
        ]

    @staticmethod
    def frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
        """The trials table of stored rows, ordered by group and trial (whatever order they came in).

        Ordering the rows before building the frame also fixes the column order (first seen), so
        the same rows give the same table.
        """
        return pd.DataFrame(sorted(rows, key=lambda r: (int(r["group"]), int(r["trial"]))))

    def table(self) -> pd.DataFrame:
        """Every finished trial's row, ordered by group and trial."""
        return self.frame(self.rows())

    def write_table(self, frame: pd.DataFrame) -> Path:
        """Writes ``trials.parquet`` atomically."""
        path = self.out / "trials.parquet"
        with atomic_path(path) as tmp:
            frame.to_parquet(tmp, index=False)
        return path

    def write_text(self, name: str, text: str) -> Path:
        """Writes a text file of the run atomically."""
        path = self.out / name
        atomic_write(path, text.encode())
        return path


def _damage(path: Path, suite: str, master_seed: int, group: int, trial: int) -> str:
    """Why a row file is not a whole row of this run's (group, trial), or "" if it is."""
    try:
        row = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return f"not readable JSON: {exc}"
    if not isinstance(row, dict):
        return "not a JSON object"
    missing = [k for k in REQUIRED if k not in row]
    if missing:
        return f"missing {', '.join(missing)}"
    if (row["group"], row["trial"]) != (group, trial):
        return f"holds group {row['group']} trial {row['trial']}, not the one its name says"
    if row["suite"] != suite or row["master_seed"] != master_seed:
        return f"a row of suite {row['suite']!r} seed {row['master_seed']}, not of this run"
    return ""
