"""A compact recording of a simulation: its state at a fixed rate, with labelled events.

:class:`StateRecorder` runs as a controller (it only reads the state) and samples ``qpos`` (and the
mocap bodies' poses, where the model has any) every ``1 / rate`` simulated seconds. What replay
needs besides is the model itself, which the recording does not hold: a trial's model is rebuilt
from its seed (:mod:`placebench.replay`), and the recording checks that it fits (its sizes).

The file is one compressed ``.npz``: ``time`` (F,) s, ``qpos`` (F, nq) float32 (about 0.1 um at
a few metres: far below the 1 mm replay contract), ``mocap_pos`` (F, nmocap, 3) and
``mocap_quat`` (F, nmocap, 4) where there are mocap bodies, ``final_qpos`` (nq,) float64 (the
state the trial ended in, exactly), and ``meta`` (a JSON string: the events and the caller's facts).
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from placebench.atomic_io import atomic_write
from placebench.exceptions import PlacebenchError
from placebench.sim.controller import Controller

if TYPE_CHECKING:
    import mujoco

    from placebench.sim.simulation import Simulation

#: Default sampling rate of a recording, Hz.
DEFAULT_RATE = 30.0
#: Version of the file layout (read back only when equal).
FORMAT_VERSION = 1


class RecordingError(PlacebenchError):
    """A recording file cannot be read, or does not fit the model it is replayed on."""


@dataclass(frozen=True)
class Event:
    """Something that happened at a simulated time (a stage starting or ending, a release).

    Attributes:
        time: Simulated time, seconds.
        label: What happened (for a trial: ``<stage> start`` or ``<stage> end``).
        facts: Key facts (JSON values).
    """

    time: float
    label: str
    facts: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Recording:
    """Recorded states and events.

    Attributes:
        time: Sample times, shape (F,), seconds.
        qpos: Joint positions, shape (F, nq).
        mocap_pos: Mocap body positions, shape (F, nmocap, 3).
        mocap_quat: Mocap body orientations (w, x, y, z), shape (F, nmocap, 4).
        final_qpos: The state the recording ended in, shape (nq,), float64.
        events: The events, in time order.
        meta: The caller's facts about the whole recording (JSON values).
        rate: Sampling rate, Hz.
    """

    time: NDArray[np.float64]
    qpos: NDArray[np.float32]
    mocap_pos: NDArray[np.float32]
    mocap_quat: NDArray[np.float32]
    final_qpos: NDArray[np.float64]
    events: tuple[Event, ...] = ()
    meta: dict[str, Any] = field(default_factory=dict)
    rate: float = DEFAULT_RATE

    @property
    def frames(self) -> int:
        """Number of recorded samples."""
        return len(self.time)

    def frame_at(self, t: float) -> int:
        """The last sample at or before simulated time ``t`` (clipped to the recording)."""
        return int(np.clip(np.searchsorted(self.time, t, side="right") - 1, 0, self.frames - 1))

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, frame: int) -> None:
        """Writes sample ``frame`` into ``data`` and runs the kinematics (no physics step).

        ``frame = -1`` (or ``frames - 1``) applies the exact final state.

        Raises:
            RecordingError: If the model does not fit the recording.
        """
        import mujoco

        self.check_fits(model)
        if frame < 0:
            frame += self.frames
        if frame == self.frames - 1:
            data.qpos[:] = self.final_qpos
        else:
            data.qpos[:] = self.qpos[frame]
        if model.nmocap:
            data.mocap_pos[:] = self.mocap_pos[frame]
            data.mocap_quat[:] = self.mocap_quat[frame]
        data.time = float(self.time[frame])
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_camlight(model, data)

    def check_fits(self, model: mujoco.MjModel) -> None:
        """Raises :class:`RecordingError` unless ``model`` has the recording's state sizes."""
        nq, nmocap = self.final_qpos.shape[0], self.mocap_pos.shape[1]
        if model.nq != nq or model.nmocap != nmocap:
            raise RecordingError(
                f"the model (nq={model.nq}, nmocap={model.nmocap}) is not the recorded one "
                f"(nq={nq}, nmocap={nmocap}): was the scene rebuilt from another seed or version?"
            )

    def save(self, path: str | Path) -> int:
        """Writes the recording atomically; returns the file's size in bytes."""
        meta = {
            "format": FORMAT_VERSION,
            "rate": self.rate,
            "events": [{"time": e.time, "label": e.label, "facts": e.facts} for e in self.events],
            "meta": self.meta,
        }
        buffer = io.BytesIO()
        np.savez_compressed(
            buffer,
            time=self.time,
            qpos=self.qpos,
            mocap_pos=self.mocap_pos,
            mocap_quat=self.mocap_quat,
            final_qpos=self.final_qpos,
            meta=np.array(json.dumps(meta)),
        )
        data = buffer.getvalue()
        atomic_write(Path(path), data)
        return len(data)

    @staticmethod
    def load(path: str | Path) -> Recording:
        """Reads a recording written by :meth:`save`.

        Raises:
            RecordingError: If the file is missing, damaged or of another format version.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                arrays = {k: f[k] for k in f.files}
            meta = json.loads(str(arrays.pop("meta")))
        except FileNotFoundError:
            raise RecordingError(f"{path}: no such recording") from None
        except (OSError, ValueError, KeyError) as exc:
            raise RecordingError(f"{path}: not a readable recording ({exc})") from None
        if meta.get("format") != FORMAT_VERSION:
            raise RecordingError(
                f"{path}: recording format {meta.get('format')!r}, this placebench reads {FORMAT_VERSION}"
            )
        events = tuple(Event(float(e["time"]), str(e["label"]), dict(e["facts"])) for e in meta["events"])
        return Recording(
            arrays["time"],
            arrays["qpos"],
            arrays["mocap_pos"],
            arrays["mocap_quat"],
            arrays["final_qpos"],
            events,
            meta["meta"],
            float(meta["rate"]),
        )


class StateRecorder(Controller):
    """Samples a simulation's state every ``1 / rate`` simulated seconds (a read-only controller).

    Add it with :meth:`Simulation.add_controller`; call :meth:`mark` for events and
    :meth:`finish` for the recording (which adds the final state, whenever it is taken).

    Args:
        model: The simulated model.
        rate: Samples per simulated second (Hz).

    Raises:
        RecordingError: If ``rate`` is not positive.
    """

    def __init__(self, model: mujoco.MjModel, rate: float = DEFAULT_RATE) -> None:
        if not rate > 0:
            raise RecordingError(f"recording rate must be > 0 Hz, got {rate}")
        self.rate = float(rate)
        self._period = 1.0 / self.rate
        self._next = -np.inf
        self._nmocap = int(model.nmocap)
        self._time: list[float] = []
        self._qpos: list[NDArray[np.float32]] = []
        self._mocap_pos: list[NDArray[np.float32]] = []
        self._mocap_quat: list[NDArray[np.float32]] = []
        self._events: list[Event] = []

    def update(self, sim: Simulation) -> None:
        """Takes a sample when one is due (writes nothing)."""
        t = sim.data.time
        if t + 1e-9 >= self._next:  # on a fixed schedule: the rate holds whatever the control period
            self.sample(sim.data)
            self._next = t + self._period if self._next == -np.inf else self._next + self._period
            while self._next <= t + 1e-9:
                self._next += self._period

    def sample(self, data: mujoco.MjData) -> None:
        """Takes a sample now."""
        self._time.append(float(data.time))
        self._qpos.append(data.qpos.astype(np.float32))
        if self._nmocap:
            self._mocap_pos.append(data.mocap_pos.astype(np.float32))
            self._mocap_quat.append(data.mocap_quat.astype(np.float32))

    def mark(self, time: float, label: str, **facts: Any) -> None:
        """Records an event at simulated time ``time``."""
        self._events.append(Event(float(time), label, facts))

    def finish(self, data: mujoco.MjData, meta: dict[str, Any] | None = None) -> Recording:
        """The recording so far, ending with ``data``'s state (sampled again, exactly)."""
        self.sample(data)
        n, m = len(self._time), self._nmocap
        pos = np.stack(self._mocap_pos) if m else np.zeros((n, 0, 3), np.float32)
        quat = np.stack(self._mocap_quat) if m else np.zeros((n, 0, 4), np.float32)
        return Recording(
            np.asarray(self._time, dtype=np.float64),
            np.stack(self._qpos),
            pos,
            quat,
            data.qpos.astype(np.float64),
            tuple(sorted(self._events, key=lambda e: e.time)),
            dict(meta or {}),
            self.rate,
        )
