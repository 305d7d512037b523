"""MP4 videos and stills of recorded trials (``placebench video``, and the report's clips).

Frames come from :class:`~placebench.replay.frames.FrameRenderer`; the encoder is imageio's
ffmpeg plug-in (the ``imageio-ffmpeg`` wheel ships an ffmpeg binary, so nothing else is needed),
H.264 in an MP4 with the ``yuv420p`` pixel format that browsers play.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.exceptions import PlacebenchError
from placebench.replay.frames import FrameRenderer, FrameStyle
from placebench.replay.run_directory import RunDirectory, TrialId
from placebench.replay.timeline import release_time, stage_spans
from placebench.sim.recording import Recording

logger = logging.getLogger(__name__)


class VideoError(PlacebenchError):
    """A video cannot be written (bad options, or the encoder failed)."""


@dataclass(frozen=True)
class VideoOptions:
    """What a video shows and how.

    Attributes:
        fps: Frames per second of the file.
        speed: Simulated seconds per second of video (1: real time).
        start: Simulated time to start at, seconds (None: the recording's start).
        end: Simulated time to end at, seconds (None: the recording's end).
        style: Frame size, inset and camera.
        quality: The encoder's quality, 0-10 (imageio's scale; 10 is best and largest).
    """

    fps: int = 30
    speed: float = 4.0
    start: float | None = None
    end: float | None = None
    style: FrameStyle = field(default_factory=FrameStyle)
    quality: float = 5.0

    def check(self) -> VideoOptions:
        """Returns itself if its values are valid.

        Raises:
            VideoError: Naming the bad value and its valid range.
        """
        if not 1 <= self.fps <= 120:
            raise VideoError(f"--fps must be 1 to 120, got {self.fps}")
        if not 0.05 <= self.speed <= 100:
            raise VideoError(f"--speed must be 0.05 to 100 (simulated s per video s), got {self.speed}")
        if not 0 <= self.quality <= 10:
            raise VideoError(f"quality must be 0 to 10, got {self.quality}")
        return self


def frame_indices(recording: Recording, options: VideoOptions) -> list[int]:
    """The recording's samples a video shows: one per video frame, ending on the final state."""
    t0 = float(recording.time[0]) if options.start is None else options.start
    t1 = float(recording.time[-1]) if options.end is None else options.end
    if t1 < t0:
        raise VideoError(f"the video would end (t={t1:.2f} s) before it starts (t={t0:.2f} s)")
    step = options.speed / options.fps
    times = np.arange(t0, t1 + 1e-9, step)
    indices = [recording.frame_at(float(t)) for t in times]
    last = recording.frame_at(t1)
    if not indices or indices[-1] != last:
        indices.append(last)
    return indices


def write_video(
    model_source: RunDirectory,
    tid: TrialId,
    path: str | Path,
    options: VideoOptions | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> int:
    """Renders a recorded trial into an MP4; returns its number of frames.

    Args:
        model_source: The run (the trial's scene is rebuilt from its seed).
        tid: The trial.
        path: The MP4 file to write.
        options: What to show and how.
        progress: Called with (frames written, frames in all) as it goes.

    Raises:
        RunDirectoryError: If the trial has no recording.
        RenderUnavailableError: If no OpenGL context can be made.
        VideoError: For bad options or an encoder failure.
    """
    options = (options or VideoOptions()).check()
    recording = model_source.recording(tid)
    model = model_source.scene(tid).model
    indices = frame_indices(recording, options)
    return encode(model, recording, indices, Path(path), options, progress)


def encode(
    model: mujoco.MjModel,
    recording: Recording,
    indices: list[int],
    path: Path,
    options: VideoOptions,
    progress: Callable[[int, int], None] | None = None,
) -> int:
    """Encodes the frames at ``indices`` into ``path`` (see :func:`write_video`)."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    written = 0
    with FrameRenderer(model, recording, options.style) as renderer:
        try:
            writer = imageio.get_writer(
                str(path),
                format="FFMPEG",
                mode="I",
                fps=options.fps,
                codec="libx264",
                quality=options.quality,
                pixelformat="yuv420p",
                macro_block_size=2,
                ffmpeg_log_level="error",
            )
        except Exception as exc:  # no ffmpeg, bad path
            raise VideoError(f"cannot write {path}: {exc}") from None
        with writer:
            for frame in renderer.frames(indices):
                writer.append_data(frame)
                written += 1
                if progress is not None:
                    progress(written, len(indices))
    logger.info("wrote %s: %d frames", path, written)
    return written


def clip_window(recording: Recording, seconds: float) -> tuple[float, float]:
    """The part of a trial worth a short clip: ``seconds`` of sim time around its end.

    A released object: from a little before the release to the end (the set-down and what the
    object did). Otherwise: the last ``seconds`` of the failing stage.
    """
    end = float(recording.time[-1])
    released = release_time(recording)
    if released is not None:
        return max(float(recording.time[0]), min(released - 0.35 * seconds, end - seconds)), end
    spans = stage_spans(recording)
    start = spans[-1].start if spans else float(recording.time[0])
    return max(start, end - seconds), end


def read_frame_count(path: str | Path) -> int:
    """The number of frames of a video file, read back by decoding it."""
    import imageio.v3 as iio

    return sum(1 for _ in iio.imiter(str(path), plugin="FFMPEG"))


def stills(
    model: mujoco.MjModel, recording: Recording, frames: list[int], style: FrameStyle | None = None
) -> list[NDArray[np.uint8]]:
    """Captioned frames framed closely on the held object (no inset), one renderer for them all."""
    style = style or FrameStyle(width=480, height=360, inset=0.0, elevation=-35.0)
    with FrameRenderer(model, recording, style) as renderer:
        return [renderer.render(frame, follow=False) for frame in frames]
