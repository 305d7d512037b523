"""Offscreen images of a trial scene (for inspection and reports; never for the pipeline)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.exceptions import PlacebenchError

#: What to do when no OpenGL context can be made.
GL_HINT = (
    "headless machines need MUJOCO_GL=egl (a GPU driver or Mesa's EGL) or MUJOCO_GL=osmesa "
    "(with libosmesa6 installed)"
)


class RenderUnavailableError(PlacebenchError):
    """No OpenGL context could be made, so nothing can be rendered."""


def offscreen_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """A MuJoCo offscreen renderer.

    Raises:
        RenderUnavailableError: If no OpenGL context can be made, saying how to get one.
    """
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # GL back ends raise many types (RuntimeError, NullFunctionError, ...)
        raise RenderUnavailableError(
            f"rendering needs an OpenGL context, which could not be made ({type(exc).__name__}: "
            f"{str(exc)[:160]}); {GL_HINT}"
        ) from None


def has_display() -> bool:
    """Whether a window can be opened (always on macOS and Windows; on Linux, DISPLAY or Wayland)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def check_rendering() -> None:
    """Makes (and frees) a tiny offscreen renderer: a run asking for images fails before its trials.

    Raises:
        RenderUnavailableError: If no OpenGL context can be made, saying how to get one.
    """
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    offscreen_renderer(model, 4, 4).close()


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

    Raises:
        RenderUnavailableError: If there is none.
    """
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (1.0, 0.0, 0.6)
    camera.distance = distance
    camera.azimuth = azimuth
    camera.elevation = elevation
    with offscreen_renderer(model, height, width) as renderer:
        renderer.update_scene(data, camera)
        return np.asarray(renderer.render())


def save_png(image: NDArray[np.uint8], path: str | Path) -> None:
    """Writes an RGB image as PNG (via matplotlib, a core dependency)."""
    import matplotlib.image

    matplotlib.image.imsave(str(path), image)
