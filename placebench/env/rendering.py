"""What the environments' ``render()`` shows: an outside camera on the robot, or MuJoCo's viewer.

These frames are for people (videos, debugging), from a camera the robot does not have; a policy
that learns from them learns from something a real PR2 does not see. The robot's own view is the
``depth`` observation.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.robot.names import BASE_BODY
from placebench.scene.render import has_display, offscreen_renderer

if TYPE_CHECKING:
    from placebench.env.episode import Episode

logger = logging.getLogger(__name__)


class EpisodeRenderer:
    """Renders an episode's frames (``rgb_array``) or keeps a viewer window on it (``human``).

    Args:
        episode: The episode shown (:meth:`bind` moves to another).
        size: ``(width, height)`` of ``rgb_array`` frames, pixels.
        human: Open MuJoCo's passive viewer instead (needs a display).
    """

    def __init__(self, episode: Episode, size: tuple[int, int], human: bool = False) -> None:
        self._size = size
        self._human = human
        self._renderer: mujoco.Renderer | None = None
        self._viewer: Any = None
        self._warned = False
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._camera.azimuth, self._camera.elevation, self._camera.distance = 150.0, -28.0, 3.2
        self.bind(episode)

    def bind(self, episode: Episode) -> None:
        """Shows ``episode`` from now on (a new trial's model needs new render resources)."""
        self.close()
        self.episode = episode
        self._base = episode.scene.model.body(BASE_BODY).id

    def render(self) -> NDArray[np.uint8] | None:
        """The current frame (``rgb_array``), or None after syncing the viewer (``human``)."""
        model, data = self.episode.scene.model, self.episode.sim.data
        if self._human:
            if self._viewer is None and not self._warned:
                if not has_display():
                    logger.warning(
                        "render_mode='human' needs a display (DISPLAY is not set): nothing is shown"
                    )
                    self._warned = True
                    return None
                import mujoco.viewer

                self._viewer = mujoco.viewer.launch_passive(model, data)
            if self._viewer is not None:
                self._viewer.sync()
            return None
        if self._renderer is None:
            width = min(self._size[0], int(model.vis.global_.offwidth))
            height = min(self._size[1], int(model.vis.global_.offheight))
            self._renderer = offscreen_renderer(model, height, width)
        self._camera.lookat[:] = data.xpos[self._base] + np.array([0.6, 0.0, 0.7])
        self._renderer.update_scene(data, self._camera)
        return np.asarray(self._renderer.render())

    def close(self) -> None:
        """Frees the renderer and closes the viewer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
