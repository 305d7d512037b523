"""What a trial's recording says at each moment: the stage running, the caption, the playback.

Shared by the viewer (:mod:`placebench.replay.viewer`), the video (:mod:`placebench.replay.video`)
and ``placebench show``: the stages' spans from the recording's start and end events, a caption
line (trial, object, stage, verdict), and :class:`Playback`, the viewer's play, pause, step and
jump-to-stage state, kept free of any window so that it can be tested headless.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from placebench.outcomes import Stage, ending_text
from placebench.runner.trial_recording import END, RELEASE, START
from placebench.sim.recording import Recording

#: The stage shown after the last stage ended (the judge lets the object settle).
SETTLING = "settling"


@dataclass(frozen=True)
class StageSpan:
    """One stage's time in the recording.

    Attributes:
        stage: The stage's name (a :class:`~placebench.outcomes.Stage` value).
        start: Simulated start, seconds.
        end: Simulated end, seconds.
        facts: The end event's facts (its product's key facts, or its failure).
    """

    stage: str
    start: float
    end: float
    facts: dict[str, Any]

    @property
    def ok(self) -> bool:
        """Whether the stage succeeded."""
        return bool(self.facts.get("ok", False))


def stage_spans(recording: Recording) -> list[StageSpan]:
    """The stages' spans, in order (a stage that started and never ended runs to the last frame)."""
    starts: dict[str, float] = {}
    ends: dict[str, tuple[float, dict[str, Any]]] = {}
    for event in recording.events:
        stage, _, what = event.label.rpartition(" ")
        if what == START:
            starts[stage] = event.time
        elif what == END:
            ends[stage] = (event.time, event.facts)
    last = float(recording.time[-1]) if recording.frames else 0.0
    spans = [StageSpan(s, t, *ends.get(s, (last, {"ok": False}))) for s, t in starts.items()]
    return sorted(spans, key=lambda s: s.start)


def release_time(recording: Recording) -> float | None:
    """When the fingers opened (None if the object was never released)."""
    return next((e.time for e in recording.events if e.label == RELEASE), None)


def stage_at(spans: list[StageSpan], t: float) -> str:
    """The stage running at simulated time ``t`` (:data:`SETTLING` after the last one)."""
    current = spans[0].stage if spans else SETTLING
    for span in spans:
        if span.start <= t + 1e-9:
            current = span.stage if t <= span.end + 1e-9 else SETTLING
    return current


def caption(recording: Recording, spans: list[StageSpan], frame: int) -> str:
    """The caption line of a frame: trial, object, stage running, sim time, verdict."""
    row = recording.meta.get("row", {})
    t = float(recording.time[frame])
    return (
        f"{row.get('suite', '?')} trial {row.get('trial', '?')} | {row.get('object', '?')} | "
        f"{stage_at(spans, t)} | t={t:5.1f} s | {ending_text(row)}"
    )


class Playback:
    """The viewer's clock over a recording: play or pause, step, jump to a stage, speed.

    Args:
        recording: The recording.
        speed: Simulated seconds per wall second.
    """

    def __init__(self, recording: Recording, speed: float = 1.0) -> None:
        self.recording = recording
        self.spans = stage_spans(recording)
        self.frame = 0
        self.playing = True
        self.speed = speed
        self._clock = float(recording.time[0]) if recording.frames else 0.0

    @property
    def time(self) -> float:
        """The simulated time shown, seconds."""
        return float(self.recording.time[self.frame])

    @property
    def stage(self) -> str:
        """The stage shown."""
        return stage_at(self.spans, self.time)

    def toggle(self) -> None:
        """Plays if paused, pauses if playing."""
        self.playing = not self.playing

    def step(self, frames: int = 1) -> None:
        """Pauses and moves by ``frames`` (negative: back), clipped to the recording."""
        self.playing = False
        self._goto(self.frame + frames)

    def jump(self, stage: int | str) -> str | None:
        """Jumps to a stage's start; returns the stage's name (None if the trial has no such stage).

        Args:
            stage: Its index in the trial (1-based, as the viewer's keys), or its name.
        """
        if isinstance(stage, int):
            span = self.spans[stage - 1] if 1 <= stage <= len(self.spans) else None
        else:
            span = next((s for s in self.spans if s.stage == Stage(stage).value), None)
        if span is None:
            return None
        self._goto(self.recording.frame_at(span.start))
        return span.stage

    def jump_to_end(self) -> None:
        """Jumps to the last frame (the state the trial ended in)."""
        self._goto(self.recording.frames - 1)

    def advance(self, wall_seconds: float) -> int:
        """Moves the clock on by ``wall_seconds`` when playing (stops at the end); returns the frame."""
        if self.playing and self.recording.frames:
            self._clock += wall_seconds * self.speed
            self.frame = self.recording.frame_at(self._clock)
            if self.frame == self.recording.frames - 1:
                self.playing = False
        return self.frame

    def _goto(self, frame: int) -> None:
        self.frame = max(0, min(self.recording.frames - 1, frame))
        self._clock = self.time
