"""Offscreen images of a trial scene (for inspection and reports; never for the pipeline)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray


def render_overview(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    width: int = 640,
    height: int = 480,
    distance: float = 4.0,
    azimuth: float = 150.0,
    elevation: float = -30.0,
) -> NDArray[np.uint8]:
    """An RGB image of the whole scene from a free camera looking at the robot, shape (H, W, 3).

    Needs an OpenGL context (``MUJOCO_GL=egl`` headless).
    """
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (1.0, 0.0, 0.6)
    camera.distance = distance
    camera.azimuth = azimuth
    camera.elevation = elevation
    with mujoco.Renderer(model, height, width) as renderer:
        renderer.update_scene(data, camera)
        return np.asarray(renderer.render())


def save_png(image: NDArray[np.uint8], path: str | Path) -> None:
    """Writes an RGB image as PNG (via matplotlib, a core dependency)."""
    import matplotlib.image

    matplotlib.image.imsave(str(path), image)
