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
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from placebench.atomic_io import atomic_path, atomic_write
from placebench.config import ConfigError
from placebench.evaluation.trial_row import TrialRow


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
        return f"g{group:03d}-t{trial:06d}.json"

    def exists(self) -> bool:
        """Whether the directory already holds (part of) a run."""
        return (self.out / "run.json").is_file() or self.rows_dir.is_dir()

    def check_identity(self, identity: dict[str, Any], resume: bool) -> None:
        """Records the run's identity, or checks it against the one there.

        Raises:
            ConfigError: If the directory holds a run and ``resume`` is off, or holds another run.
        """
        path = self.out / "run.json"
        if path.is_file():
            if not resume:
                raise ConfigError(
                    f"{self.out} already holds a run: pass --resume to finish it, or choose another --out"
                )
            there = json.loads(path.read_text())
            if there != identity:
                diff = sorted(k for k in set(there) | set(identity) if there.get(k) != identity.get(k))
                raise ConfigError(
                    f"{self.out} holds a different run (differs in {', '.join(diff)}): "
                    "--resume needs the same suite, seed, trials, algorithms, objects and overrides"
                )
            return
        atomic_write(path, json.dumps(identity, indent=1, sort_keys=True).encode())

    def completed(self) -> set[tuple[int, int]]:
        """(group, trial) of every finished trial."""
        if not self.rows_dir.is_dir():
            return set()
        done = set()
        for p in self.rows_dir.glob("g*-t*.json"):
            g, t = p.stem.split("-")
            done.add((int(g[1:]), int(t[1:])))
        return done

    def add(self, row: dict[str, Any]) -> dict[str, Any]:
        """Stores a finished trial's row (atomically); returns it as stored (JSON values)."""
        data = json.dumps({k: _jsonable(v) for k, v in TrialRow(row).items()}, sort_keys=True).encode()
        atomic_write(self.rows_dir / self.row_name(int(row["group"]), int(row["trial"])), data)
        stored: dict[str, Any] = json.loads(data)
        return stored

    def rows(self) -> list[dict[str, Any]]:
        """Every finished trial's row, as stored."""
        return [json.loads(p.read_text()) for p in sorted(self.rows_dir.glob("g*-t*.json"))]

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
