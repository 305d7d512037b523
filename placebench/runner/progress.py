"""Where a run stands, and the one-line progress bar the terminal shows."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class RunPlan:
    """What a run is about to do (the terminal's header line).

    Attributes:
        suite: The suite's name.
        trials: Trials per algorithm group.
        groups: Each group's algorithms that differ from the thesis defaults ("" for none).
        workers: Trials in parallel.
        executor: Where trials run.
        out: The output directory.
        pending: Trials still to run (fewer than all on ``--resume``).
        depth: The head Kinect's depth backend.
        record: Which trials keep their recording.
    """

    suite: str
    trials: int
    groups: tuple[str, ...]
    workers: int
    executor: str
    out: str
    pending: int
    depth: str
    record: str

    def header(self) -> str:
        """One line: suite, trials, workers, algorithms, output directory."""
        total = self.trials * len(self.groups)
        algorithms = " | ".join(g or "thesis defaults" for g in self.groups)
        left = f" ({self.pending} to run)" if self.pending != total else ""
        return (
            f"placebench: suite {self.suite}, {self.trials} trials x {len(self.groups)} groups = "
            f"{total}{left}, "
            f"{self.workers} workers ({self.executor}), depth {self.depth}, recordings: {self.record}; "
            f"algorithms: {algorithms}; out: {self.out}"
        )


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
