"""Rendering a recorded trial's frames headless: a camera that follows, a depth inset, a caption.

Each frame is an RGB image from a free camera looking at the point between the robot's base and
the held object (smoothed, so the camera glides rather than jitters, and pulled back as they part),
with the head Kinect's depth view in the top right corner (near is bright) and a caption bar along
the bottom (trial, object, stage, sim time, verdict). Needs an OpenGL context (``MUJOCO_GL=egl``).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from placebench.replay.timeline import caption, stage_spans
from placebench.robot.names import BASE_BODY, HEAD_CAMERA
from placebench.scene.render import offscreen_renderer
from placebench.scene.trial_scene import HELD_BODY
from placebench.sim.recording import Recording

#: Height of the caption bar, pixels.
CAPTION_HEIGHT = 22
#: Depth range of the inset's colour scale, metres (the Kinect's working range).
DEPTH_RANGE = (0.4, 4.0)


@dataclass(frozen=True)
class FrameStyle:
    """How frames look.

    Attributes:
        width: Image width, pixels (a multiple of 16 suits video encoders).
        height: Image height, pixels.
        inset: Width of the depth inset as a share of the image's (0: none).
        azimuth: The camera's azimuth, degrees.
        elevation: The camera's elevation, degrees.
        smoothing: Share of the way the camera's target moves toward the scene's each frame.
        shadows: Whether to render shadows and reflections (about 4x slower with Mesa's software
            renderer: 0.077 s against 0.020 s a 640 x 480 frame on the reference machine).
    """

    width: int = 640
    height: int = 480
    inset: float = 0.3
    azimuth: float = 140.0
    elevation: float = -28.0
    smoothing: float = 0.15
    shadows: bool = False


class FrameRenderer:
    """Renders a recording's frames (see the module docstring); a context manager.

    Args:
        model: The trial's model (rebuilt from its seed).
        recording: The trial's recording.
        style: How frames look.

    Raises:
        RenderUnavailableError: If no OpenGL context can be made.
        RecordingError: If the model is not the recorded one.
    """

    def __init__(self, model: mujoco.MjModel, recording: Recording, style: FrameStyle | None = None) -> None:
        recording.check_fits(model)
        self.model = model
        self.recording = recording
        self.style = style or FrameStyle()
        self.spans = stage_spans(recording)
        self.data = mujoco.MjData(model)
        s = self.style
        width = min(s.width, int(model.vis.global_.offwidth))
        height = min(s.height, int(model.vis.global_.offheight))
        self.size = (width - width % 2, height - height % 2)
        self._rgb = offscreen_renderer(model, self.size[1], self.size[0])
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
            self._rgb.scene.flags[flag] = s.shadows
        self._depth: mujoco.Renderer | None = None
        if s.inset > 0:
            iw = max(16, int(self.size[0] * s.inset))
            self._inset_size = (iw, iw * 3 // 4)
            self._depth = offscreen_renderer(model, self._inset_size[1], self._inset_size[0])
            self._depth.enable_depth_rendering()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._camera.azimuth = s.azimuth
        self._camera.elevation = s.elevation
        self._target: NDArray[np.float64] | None = None
        self._base = model.body(BASE_BODY).id
        self._held = model.body(HELD_BODY).id
        self._head = model.camera(HEAD_CAMERA).id

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Frees the renderers' OpenGL resources."""
        self._rgb.close()
        if self._depth is not None:
            self._depth.close()

    def frames(self, indices: list[int] | range) -> Iterator[NDArray[np.uint8]]:
        """The frames at ``indices``, in order, shape (H, W, 3) each."""
        self._target = None
        for i in indices:
            yield self.render(i)

    def render(self, index: int, follow: bool = True) -> NDArray[np.uint8]:
        """One frame, shape (H, W, 3); ``follow=False`` frames the object closely (a still)."""
        self.recording.apply(self.model, self.data, index)
        self._aim(follow)
        self._rgb.update_scene(self.data, self._camera)
        image = np.array(self._rgb.render())
        if self._depth is not None:
            self._paste_inset(image)
        return self._caption(image, caption(self.recording, self.spans, index))

    def _aim(self, follow: bool) -> None:
        base, held = self.data.xpos[self._base], self.data.xpos[self._held]
        if follow:
            target = 0.5 * (base + held) + np.array([0.0, 0.0, 0.35])
            spread = float(np.linalg.norm((held - base)[:2]))
            distance = 2.6 + 0.8 * spread
        else:  # a still cropped on the object: close, looking at it
            target, distance = held.copy(), 0.9
        if self._target is None or not follow:
            self._target = target
        else:
            self._target = self._target + self.style.smoothing * (target - self._target)
        self._camera.lookat[:] = self._target
        self._camera.distance = distance

    def _paste_inset(self, image: NDArray[np.uint8]) -> None:
        assert self._depth is not None
        self._depth.update_scene(self.data, self._head)
        depth = np.asarray(self._depth.render())
        near, far = DEPTH_RANGE
        shade = 1.0 - np.clip((depth - near) / (far - near), 0.0, 1.0)
        gray = (shade * 255).astype(np.uint8)
        h, w = gray.shape
        image[2 : 2 + h, -w - 2 : -2] = gray[..., None]
        image[1, -w - 3 : -1] = 255  # a white frame around it
        image[2 + h, -w - 3 : -1] = 255
        image[1 : 3 + h, -w - 3] = 255
        image[1 : 3 + h, -2] = 255

    @staticmethod
    def _caption(image: NDArray[np.uint8], text: str) -> NDArray[np.uint8]:
        picture = Image.fromarray(image)
        draw = ImageDraw.Draw(picture)
        h = image.shape[0]
        draw.rectangle((0, h - CAPTION_HEIGHT, image.shape[1], h), fill=(0, 0, 0))
        draw.text((6, h - CAPTION_HEIGHT + 5), text, fill=(255, 255, 255))
        return np.asarray(picture)
