"""``placebench view``: MuJoCo's interactive viewer on a recorded trial.

The trial's scene is rebuilt from its seed and its recorded states are played in MuJoCo's passive
viewer (the ``simulate`` GUI: the mouse turns, pans and zooms the camera as usual), with the
stage and the verdict in the top left corner. Keys (:data:`KEYS`): space plays or pauses, the
right and left arrows step a frame (with shift, a second), 1-6 jump to the start of the trial's
first to sixth stage, End to the final state, + and - change the speed.
"""

from __future__ import annotations

import time

from placebench.exceptions import PlacebenchError
from placebench.outcomes import ending_text
from placebench.replay.run_directory import RunDirectory, TrialId
from placebench.replay.timeline import Playback
from placebench.scene.render import has_display

#: GLFW key codes the viewer answers.
SPACE, RIGHT, LEFT, END, PLUS, KP_PLUS, MINUS, KP_MINUS = 32, 262, 263, 269, 61, 334, 45, 333
#: The keys, as the viewer's help text shows them.
KEYS = "space play/pause | <- -> step | 1-6 jump to stage | End final state | + - speed"
#: Seconds between redraws.
REDRAW = 1.0 / 60.0


class ViewerUnavailableError(PlacebenchError):
    """No display to open the viewer on."""


def handle_key(playback: Playback, key: int) -> None:
    """What a key does to the playback (see :data:`KEYS`)."""
    fps = max(1, round(playback.recording.rate))
    if key == SPACE:
        playback.toggle()
    elif key == RIGHT:
        playback.step(1)
    elif key == LEFT:
        playback.step(-1)
    elif key == END:
        playback.jump_to_end()
    elif key in (PLUS, KP_PLUS):
        playback.speed = min(64.0, playback.speed * 2)
    elif key in (MINUS, KP_MINUS):
        playback.speed = max(0.125, playback.speed / 2)
    elif ord("1") <= key <= ord("9"):
        playback.jump(key - ord("0"))
    elif key in (ord("."), ord(",")):  # a second at a time
        playback.step(fps if key == ord(".") else -fps)


def overlay(playback: Playback, row: dict[str, object]) -> tuple[str, str]:
    """The viewer's text box: left column labels, right column values."""
    labels = "trial\nobject\nstage\ntime\nspeed\nverdict"
    values = (
        f"{row.get('suite')} {row.get('trial')}\n{row.get('object')}\n{playback.stage}\n"
        f"{playback.time:.2f} s{'' if playback.playing else ' (paused)'}\n{playback.speed:g}x\n"
        f"{ending_text(dict(row))}"
    )
    return labels, values


def view(run: RunDirectory, tid: TrialId, speed: float = 1.0) -> None:
    """Opens the viewer on a recorded trial; returns when its window is closed.

    Raises:
        RunDirectoryError: If the trial has no recording.
        ViewerUnavailableError: If there is no display (``placebench video`` works headless).
    """
    recording = run.recording(tid)
    if not has_display():
        raise ViewerUnavailableError(
            "placebench view needs a display (DISPLAY is not set); on a headless machine render the "
            f"trial instead: placebench video {run.path} --trial {tid.trial}"
        )
    import mujoco.viewer

    model = run.scene(tid).model
    data = mujoco.MjData(model)
    playback = Playback(recording, speed)
    row = dict(recording.meta.get("row", {}))
    try:
        handle = mujoco.viewer.launch_passive(model, data, key_callback=lambda key: handle_key(playback, key))
    except Exception as exc:  # GLFW: no display, no GL
        raise ViewerUnavailableError(f"the viewer could not open a window: {exc}") from None
    with handle:
        handle.set_texts((None, None, KEYS, ""))
        last = time.perf_counter()
        while handle.is_running():
            now = time.perf_counter()
            frame = playback.advance(now - last)
            last = now
            with handle.lock():
                recording.apply(model, data, frame)
                labels, values = overlay(playback, row)
                handle.set_texts(
                    [
                        (None, mujoco.mjtGridPos.mjGRID_TOPLEFT, labels, values),
                        (None, mujoco.mjtGridPos.mjGRID_BOTTOMLEFT, KEYS, ""),
                    ]
                )
            handle.sync()
            time.sleep(REDRAW)
