"""Exception hierarchy of placebench.

Every error placebench raises on purpose derives from :class:`PlacebenchError`. Messages name what
was wrong and, where there is a closed set of valid values, list them, so a user can fix the call
without reading the source.
"""

from __future__ import annotations

import errno
from collections.abc import Iterable


class PlacebenchError(Exception):
    """Base class for all placebench errors."""


class InvalidChoiceError(PlacebenchError, ValueError):
    """A name (side, suite, algorithm, mode, ...) is not one of the valid choices."""

    def __init__(self, kind: str, value: object, valid: Iterable[object]) -> None:
        self.kind = kind
        self.value = value
        self.valid = tuple(str(v) for v in valid)
        super().__init__(f"Unknown {kind} {value!r}. Valid choices: {', '.join(self.valid) or '(none)'}.")


class ModelError(PlacebenchError):
    """The robot or scene model is missing, malformed or does not compile cleanly."""


class MissingElementError(ModelError, KeyError):
    """A named joint, body, site, actuator or camera is not in the model."""

    def __init__(self, kind: str, name: str, valid: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        names = sorted(set(valid))
        shown = ", ".join(names[:100]) + (f", ... ({len(names)} in all)" if len(names) > 100 else "")
        super().__init__(f"The model has no {kind} named {name!r}. Valid {kind} names: {shown}.")

    def __str__(self) -> str:  # KeyError would otherwise quote the message.
        return str(self.args[0])


class SimulationError(PlacebenchError):
    """Base class for failures of the physics simulation itself."""


class SimulationUnstableError(SimulationError):
    """The simulation diverged: NaN/Inf state, a MuJoCo warning, or an energy blow-up."""

    def __init__(self, reason: str, time: float) -> None:
        self.reason = reason
        self.time = time
        super().__init__(f"Simulation became unstable at t={time:.4f} s: {reason}.")


class InvalidTrajectoryError(PlacebenchError, ValueError):
    """A joint trajectory is malformed (shapes, non-increasing times, NaN, outside limits)."""


class DriverError(PlacebenchError):
    """A robot driver command could not be carried out (bad target, unknown frame, ...)."""


class GraspError(DriverError):
    """Grasp handling failed (e.g. assisted mode without a weld for the touched body)."""


class VersionMismatchError(PlacebenchError):
    """Results of different benchmark versions were to be compared (their verdicts differ)."""


class RunInterruptedError(PlacebenchError):
    """A run was stopped (Ctrl-C, SIGTERM) after what had finished was stored and summarized.

    Attributes:
        finished: Trials of the run with a stored row.
        total: Trials of the run.
        resume: The command that finishes the run.
    """

    def __init__(self, finished: int, total: int, resume: str) -> None:
        self.finished = finished
        self.total = total
        self.resume = resume
        super().__init__(
            f"interrupted: {finished} of {total} trials are stored (rows, trials.parquet and "
            f"summary.json written); finish the run with:\n  {resume}"
        )


class StorageError(PlacebenchError):
    """A result file could not be written or read (read-only directory, full disk, damaged file)."""


def os_error_reason(exc: OSError) -> str:
    """One line for a file-system error: what went wrong, with the path."""
    where = f" {exc.filename}" if exc.filename else ""
    if exc.errno == errno.ENOSPC:
        return f"the disk is full (writing{where}); free space, then run the command again"
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return f"cannot write{where}: {exc.strerror} (choose a directory you may write, e.g. --out)"
    return f"cannot access{where}: {exc.strerror or exc}"
