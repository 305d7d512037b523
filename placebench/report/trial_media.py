"""The report's trial tables: failed trials with a short clip and stills cropped on the object.

For a failed trial with a recording, the report embeds a clip (an H.264 MP4 as a data URI in a
``<video>`` element, so the page stays one self-contained file) of the part that matters (the
set-down and what followed, :func:`~placebench.replay.video.clip_window`), and two stills framed
on the object (at release and at the end), each captioned with the trial, object, stage and
verdict. Clips are rendered while the report is written; :class:`MediaBudget` caps their number
and total size, and the page says when a cap left some out. Trials without a recording show
their start/end PNGs (``--images``) as before.
"""

from __future__ import annotations

import base64
import html
import io
import logging
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from placebench.exceptions import PlacebenchError
from placebench.replay.frames import FrameStyle
from placebench.replay.run_directory import RunDirectory, TrialId
from placebench.replay.timeline import release_time
from placebench.replay.video import VideoOptions, clip_window, encode, frame_indices, stills
from placebench.runner.trial_spec import RECORDINGS

logger = logging.getLogger(__name__)

#: The columns of a trial table.
COLUMNS = (
    "group",
    "trial",
    "object",
    "clutter_level",
    "outcome",
    "failure_stage",
    "failure_reason",
    "time_total",
    "message",
)


@dataclass
class MediaBudget:
    """How many clips a report embeds, and how many bytes of them.

    Attributes:
        clips: Clips at most (0: none).
        max_bytes: Total bytes of clips at most.
        seconds: Simulated seconds a clip shows.
        used_clips: Clips embedded so far.
        used_bytes: Bytes embedded so far.
        skipped: Failed trials with a recording left without a clip by the caps.
    """

    clips: int = 12
    max_bytes: int = 12 * 1024**2
    seconds: float = 8.0
    used_clips: int = 0
    used_bytes: int = 0
    skipped: list[str] = field(default_factory=list)

    def note(self) -> str:
        """The page's note when a cap applied ("" if none did)."""
        if not self.skipped:
            return ""
        return (
            f"<p class='note'>Clips are capped at {self.clips} per report and "
            f"{self.max_bytes / 1024**2:.0f} MB in all: {len(self.skipped)} failed trials with a recording "
            f"have stills only ({html.escape(', '.join(self.skipped[:10]))}"
            f"{', ...' if len(self.skipped) > 10 else ''}); render any of them with placebench video.</p>"
        )


def run_file(run_dir: Path, recorded: object, subdir: str) -> Path | None:
    """The file a row names, if it is a file inside the run directory (else None).

    A trials table is data anyone may have edited: a path in it that leads outside the run
    directory (``/etc/passwd``, ``../../secret``) is never read into a report.
    """
    if not isinstance(recorded, str) or not recorded:
        return None
    root = Path(run_dir).resolve()
    given = Path(recorded)
    # Where it was written, or (for a run directory moved since) its name under ``subdir``.
    for candidate in ([given] if given.is_absolute() else []) + [root / subdir / given.name]:
        try:
            resolved = candidate.resolve()
        except OSError:
            continue
        if resolved.is_relative_to(root) and resolved.is_file():
            return resolved
    return None


def _png(image: object) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG")  # type: ignore[arg-type]
    return buffer.getvalue()


def img_tag(png: bytes, alt: str, width: int | None = None) -> str:
    """An ``<img>`` with the PNG embedded."""
    size = f" width='{width}'" if width else ""
    return (
        f'<img alt="{html.escape(alt)}"{size} src="data:image/png;base64,{base64.b64encode(png).decode()}">'
    )


def _clip(run: RunDirectory, tid: TrialId, budget: MediaBudget) -> str:
    recording = run.recording(tid)
    model = run.scene(tid).model
    released = release_time(recording)
    wanted = [("at the end", recording.frames - 1)]
    if released is not None:
        wanted.insert(0, ("at release", recording.frame_at(released)))
    images = stills(model, recording, [frame for _, frame in wanted])
    parts = [
        img_tag(_png(image), f"{tid} {label}", 360) for (label, _), image in zip(wanted, images, strict=True)
    ]
    if budget.used_clips >= budget.clips or budget.used_bytes >= budget.max_bytes:
        budget.skipped.append(str(tid.trial))
        return "".join(parts)
    start, end = clip_window(recording, budget.seconds)
    options = VideoOptions(
        fps=15, speed=1.0, start=start, end=end, style=FrameStyle(320, 240, inset=0.3), quality=4
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "clip.mp4"
        encode(model, recording, frame_indices(recording, options), path, options)
        data = path.read_bytes()
    if budget.used_bytes + len(data) > budget.max_bytes:
        budget.skipped.append(str(tid.trial))
        return "".join(parts)
    budget.used_clips += 1
    budget.used_bytes += len(data)
    video = (
        f"<video controls loop muted playsinline width='320' data-trial='{tid.trial}' "
        f"src='data:video/mp4;base64,{base64.b64encode(data).decode()}'></video>"
    )
    return video + "".join(parts)


def trial_media(run_path: Path, row: pd.Series, budget: MediaBudget | None) -> str:
    """A trial's pictures: clip and stills from its recording, or its start/end PNGs."""
    if budget is not None and run_file(run_path, row.get("recording"), RECORDINGS) is not None:
        tid = TrialId(int(row["group"]), int(row["trial"]))
        try:
            return _clip(RunDirectory(run_path), tid, budget)
        except PlacebenchError as exc:  # no GL, a damaged recording: the table stands without it
            logger.warning("%s: no clip (%s)", tid, exc)
            return f"<p>(no clip: {html.escape(str(exc)[:200])})</p>"
    images = ""
    for key in ("image_start", "image_end"):
        path = run_file(run_path, row.get(key), "images")
        if path is not None:
            images += img_tag(path.read_bytes(), key, 240)
        elif isinstance(row.get(key), str) and row.get(key):
            images += f"<p>({html.escape(key)} not embedded: not a file inside the run directory)</p>"
    return images or "-"


def trial_rows(frame: pd.DataFrame, run_path: Path, budget: MediaBudget | None = None) -> str:
    """A table of trials with their pictures (clips within ``budget``; None: no clips)."""
    cols = [c for c in COLUMNS if c in frame]
    head = "".join(f"<th class='l'>{c}</th>" for c in cols) + "<th class='l'>pictures</th>"
    body = []
    for _, r in frame.iterrows():
        cells = "".join(
            f"<td class='l'>{html.escape(f'{r[c]:.1f}' if c == 'time_total' else str(r[c]))}</td>"
            for c in cols
        )
        body.append(f"<tr>{cells}<td class='l'>{trial_media(run_path, r, budget)}</td></tr>")
    note = budget.note() if budget is not None else ""
    return f"<table><tr>{head}</tr>{''.join(body)}</table>{note}"
