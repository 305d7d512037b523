"""Depth and per-pixel labels of the head Kinect's view by MuJoCo's OpenGL renderer.

Rendering the view costs about 0.012 s at 640 x 480 on this machine (Mesa EGL, no GPU) against
0.24 s for casting a ray per pixel, and the depths agree to 1e-7 m away from depth edges. The
renderer needs an OpenGL context (``MUJOCO_GL=egl`` or ``osmesa`` headless); where none can be
made, :func:`resolve_backend` falls back to ray casting. Which backend ran is recorded in every
trial's row (``depth_backend``): the two agree closely but not bit for bit.
"""

from __future__ import annotations

import logging
from enum import Enum

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.choices import parse_choice

logger = logging.getLogger(__name__)


class DepthBackend(Enum):
    """How the head Kinect's depth is computed."""

    AUTO = "auto"
    RENDER = "render"
    RAYCAST = "raycast"

    @staticmethod
    def parse(value: str | DepthBackend) -> DepthBackend:
        """Parses a user-given name (listing the valid ones if unknown)."""
        return parse_choice(DepthBackend, value, "depth backend")


class DepthBackendUnavailableError(RuntimeError):
    """The render backend was forced where no OpenGL context can be made."""


_GL_AVAILABLE: bool | None = None


def gl_available() -> bool:
    """Whether this process can make an OpenGL context (tried once, then remembered)."""
    global _GL_AVAILABLE
    if _GL_AVAILABLE is None:
        try:
            model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
            mujoco.Renderer(model, 4, 4).close()
            _GL_AVAILABLE = True
        except Exception as exc:  # GL back ends raise many types
            logger.info("no OpenGL context (%s: %s); depth is ray cast", type(exc).__name__, exc)
            _GL_AVAILABLE = False
    return _GL_AVAILABLE


def resolve_backend(requested: DepthBackend) -> DepthBackend:
    """The backend that runs: ``auto`` is ``render`` where OpenGL exists, else ``raycast``.

    Raises:
        DepthBackendUnavailableError: If ``render`` is forced and no OpenGL context can be made.
    """
    if requested is DepthBackend.RAYCAST:
        return requested
    if gl_available():
        return DepthBackend.RENDER
    if requested is DepthBackend.RENDER:
        raise DepthBackendUnavailableError(
            "sensors.depth = 'render' needs an OpenGL context (MUJOCO_GL=egl or osmesa headless); "
            "use 'auto' or 'raycast'"
        )
    return DepthBackend.RAYCAST


class DepthRenderer:
    """Renders one camera's depth (and, on request, geom labels) from the current state.

    Args:
        model: The scene model.
        width: Image width, pixels.
        height: Image height, pixels.
        camera_id: The MuJoCo camera.
        groups: Geom groups seen, shape (6,) of 0/1 (the ray cast's ``geomgroup``).
        far: Depths beyond this are no return, metres (the ray cast's cut-off).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int,
        height: int,
        camera_id: int,
        groups: NDArray[np.uint8],
        far: float,
    ) -> None:
        self._renderer = mujoco.Renderer(model, height, width)
        self._option = mujoco.MjvOption()
        self._option.geomgroup[:] = groups
        self._camera = camera_id
        self._far = far

    def depth(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """Depth along the optical axis, shape (H, W), metres; 0 where nothing is within ``far``."""
        r = self._renderer
        r.disable_segmentation_rendering()
        r.enable_depth_rendering()
        r.update_scene(data, camera=self._camera, scene_option=self._option)
        depth = np.asarray(r.render(), dtype=np.float64)
        return np.where(depth <= self._far, depth, 0.0)

    def labels(self, data: mujoco.MjData) -> NDArray[np.int32]:
        """The geom seen at each pixel (-1: none), shape (H, W): ground truth, for the judge."""
        r = self._renderer
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(data, camera=self._camera, scene_option=self._option)
        seg = np.asarray(r.render())
        geoms = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
        return geoms.astype(np.int32)

    def close(self) -> None:
        """Frees the OpenGL context."""
        self._renderer.close()


def _smooth_difference(
    x: NDArray[np.float32], y: NDArray[np.float32], z: NDArray[np.float32], axis: int
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """Per pixel, the difference (x, y, z components) to the neighbour along ``axis`` on its surface.

    Of the forward and backward differences the shorter is taken, so a pixel on the near side of
    a depth edge takes its normal from its own surface, not across the edge. Border pixels take
    the one difference they have.
    """
    comps = []
    for c in (x, y, z):
        d = np.diff(c, axis=axis)
        pad_f = [(0, 0), (0, 0)]
        pad_b = [(0, 0), (0, 0)]
        pad_f[axis] = (0, 1)
        pad_b[axis] = (1, 0)
        comps.append((np.pad(d, pad_f, constant_values=np.inf), np.pad(d, pad_b, constant_values=np.inf)))
    with np.errstate(invalid="ignore", over="ignore"):
        nf = sum(f * f for f, _ in comps)
        nb = sum(b * b for _, b in comps)
    take_fwd = nf <= nb
    out = tuple(np.where(take_fwd, f, b) for f, b in comps)
    return out[0], out[1], out[2]


def cos_incidence_from_depth(
    depth: NDArray[np.float64], ray_x: NDArray[np.float64], ray_y: NDArray[np.float64]
) -> NDArray[np.float64]:
    """|cos| of the angle between each ray and the surface normal estimated from the depth image.

    The normal at a pixel is the cross product of its differences to a horizontal and a vertical
    neighbour on the same surface (:func:`_smooth_difference`); where none can be estimated (no
    return, or an isolated one) the ray counts as head-on (1.0).

    Args:
        depth: Depth along the optical axis, shape (H, W), metres; 0 where no return.
        ray_x: x / z of each pixel's ray in the optical frame, shape (W,).
        ray_y: y / z of each pixel's ray, shape (H,).

    Returns:
        Shape (H, W).
    """
    z = np.where(depth > 0, depth, np.nan).astype(np.float32)
    x = z * ray_x.astype(np.float32)[None, :]
    y = z * ray_y.astype(np.float32)[:, None]
    ux, uy, uz = _smooth_difference(x, y, z, 1)
    vx, vy, vz = _smooth_difference(x, y, z, 0)
    rx, ry = ray_x.astype(np.float32)[None, :], ray_y.astype(np.float32)[:, None]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        cos = np.abs(nx * rx + ny * ry + nz) / np.sqrt(
            (nx * nx + ny * ny + nz * nz) * (rx * rx + ry * ry + 1.0)
        )
    return np.where(np.isfinite(cos), np.clip(cos, 0.0, 1.0), 1.0).astype(np.float64)
