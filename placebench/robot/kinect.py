"""The head Kinect: a depth camera, by MuJoCo's OpenGL renderer or by ray casting, with noise.

The camera is ``head_mount_kinect_rgb_optical_frame``. It sees the geoms of groups 0-2 (the
robot's and the objects' visual geoms, furniture, floor). Two backends give the true depth
(:class:`~placebench.robot.depth_render.DepthBackend`): ``render`` draws it with MuJoCo's renderer
(needs OpenGL, about 20x faster), ``raycast`` casts a ray per pixel with ``mj_multiRay`` (runs
anywhere). The same noise model is then applied to both; its incidence angles come from the hit
geoms' normals (ray cast) or from the depth image's own surface normals (render).

Both backends also know which geom each pixel saw. Those ids are ground truth: a
:class:`DepthFrame` never carries them (it is what a stage gets); tests and tools that need them
call :meth:`DepthCamera.capture_labelled`, which the robot interface does not offer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from functools import cached_property

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import Pose
from placebench.robot import depth_kernels
from placebench.robot.depth_render import DepthBackend, DepthRenderer, RenderSession, cos_incidence_from_depth
from placebench.robot.kinect_noise import KinectNoise
from placebench.robot.names import HEAD_CAMERA
from placebench.sim.mjcf import element_id


class DepthMode(Enum):
    """The Kinect's depth range modes (the thesis's Table 2)."""

    NEAR = "near"
    NORMAL = "normal"

    @property
    def range(self) -> tuple[float, float]:
        """(min, max) measurable depth, metres."""
        return (0.5, 3.0) if self is DepthMode.NEAR else (0.8, 4.0)


#: Geom groups a camera sees: 0 (furniture, floor), 1, 2 (visual geoms); not 3 (collision).
VISIBLE_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)


@dataclass(frozen=True)
class DepthFrame:
    """One depth capture.

    Attributes:
        depth: Depth along the optical axis, shape (H, W), metres; 0 where there is no return.
        rays: Each pixel's ray in the optical frame scaled to z = 1 (x right, y down, z forward),
            shape (H * W, 3): a pixel's point is its ray times its depth.
        camera_pose: Pose of the optical frame in the world at capture time.
        time: Simulated time of the capture, seconds.
    """

    depth: NDArray[np.float64]
    rays: NDArray[np.float64] = field(repr=False)
    camera_pose: Pose
    time: float

    @property
    def valid(self) -> NDArray[np.bool_]:
        """Pixels with a return, shape (H, W)."""
        return self.depth > 0

    @cached_property
    def points(self) -> NDArray[np.float64]:
        """Organized point cloud in the optical frame, shape (H, W, 3), metres; NaN where no return.

        Made on first use: the pipeline's stages take :meth:`world_points`, which needs only the
        valid pixels' points.
        """
        h, w = self.depth.shape
        points = self.rays.reshape(h, w, 3) * self.depth[..., None]
        points[self.depth <= 0] = np.nan
        return points

    def world_points(self) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
        """The valid points in the world frame, shape (N, 3), and their flat pixel indices."""
        depth = np.ascontiguousarray(self.depth, dtype=np.float64).reshape(-1)
        flat = np.flatnonzero(depth > 0)
        rays = np.ascontiguousarray(self.rays, dtype=np.float64)
        pts = depth_kernels.ray_points(depth, rays, flat)  # rays[flat] * depth[flat, None]
        return self.camera_pose.transform_points(pts), flat


class DepthCamera:
    """The simulated Kinect depth camera.

    Args:
        model: The scene model.
        width: Image width, pixels (640 for the Kinect; smaller for speed).
        height: Image height, pixels.
        mode: Near (0.5-3 m) or normal (0.8-4 m) range.
        noise: The noise model (``KinectNoise(enabled=False)`` for perfect depth).
        camera: Name of the MuJoCo camera.
        backend: ``render`` or ``raycast`` (resolve ``auto`` first,
            :func:`~placebench.robot.depth_render.resolve_backend`).
        session: The model's render session, shared with its other cameras (``render``; made
            here if None).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int = 640,
        height: int = 480,
        mode: DepthMode = DepthMode.NEAR,
        noise: KinectNoise | None = None,
        camera: str = HEAD_CAMERA,
        backend: DepthBackend = DepthBackend.RAYCAST,
        session: RenderSession | None = None,
    ) -> None:
        if width < 2 or height < 2:
            raise ValueError(f"image size must be at least 2 x 2, got {width} x {height}")
        if backend is DepthBackend.AUTO:
            raise ValueError("resolve DepthBackend.AUTO with depth_render.resolve_backend first")
        self.backend = backend
        self._session = session
        self._renderer: DepthRenderer | None = None
        self.model = model
        self.width = width
        self.height = height
        self.mode = mode
        self.noise = noise if noise is not None else KinectNoise()
        self.camera_id = element_id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        self._body = int(model.cam_bodyid[self.camera_id])
        fovy = math.radians(float(model.cam_fovy[self.camera_id]))
        self.fy = (height / 2.0) / math.tan(fovy / 2.0)
        self.fx = self.fy  # square pixels
        self.cx = (width - 1) / 2.0
        self.cy = (height - 1) / 2.0
        u, v = np.meshgrid(np.arange(width), np.arange(height))
        rays = np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u, float)], -1)
        self._rays_optical = rays.reshape(-1, 3)  # z = 1: depth = distance * (1 / |ray|)
        self._rays_optical.flags.writeable = False  # shared by every frame of this camera
        self._ray_x: NDArray[np.float64] = (np.arange(width, dtype=float) - self.cx) / self.fx
        self._ray_y: NDArray[np.float64] = (np.arange(height, dtype=float) - self.cy) / self.fy
        self._ray_norm = np.linalg.norm(self._rays_optical, axis=1)
        self._dirs_optical = self._rays_optical / self._ray_norm[:, None]
        n = width * height
        self._geomid = np.zeros(n, dtype=np.int32)
        self._dist = np.zeros(n)
        self._normal = np.zeros(3 * n)

    @property
    def horizontal_fov(self) -> float:
        """Horizontal field of view, radians."""
        return 2.0 * math.atan((self.width / 2.0) / self.fx)

    def pose(self, data: mujoco.MjData) -> Pose:
        """World pose of the optical frame (x right, y down, z forward)."""
        rot = data.cam_xmat[self.camera_id].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        return Pose.from_matrix(data.cam_xpos[self.camera_id], rot)

    def capture(self, data: mujoco.MjData, rng: np.random.Generator) -> DepthFrame:
        """The depth image at the current state.

        Args:
            data: Simulation data (kinematics must be current, e.g. after a step).
            rng: The capture's generator (for the noise).
        """
        return self._capture(data, rng, labelled=False)[0]

    def capture_labelled(
        self, data: mujoco.MjData, rng: np.random.Generator
    ) -> tuple[DepthFrame, NDArray[np.int32]]:
        """The frame and the geom each pixel's ray hit (-1: none), shape (H, W): ground truth.

        For tests and tools only; the robot interface offers :meth:`capture` alone.
        """
        frame, labels = self._capture(data, rng, labelled=True)
        assert labels is not None
        return frame, labels

    def _capture(
        self, data: mujoco.MjData, rng: np.random.Generator, labelled: bool
    ) -> tuple[DepthFrame, NDArray[np.int32] | None]:
        if self.backend is DepthBackend.RENDER:
            return self._capture_rendered(data, rng, labelled)
        return self._capture_raycast(data, rng)

    def _finish(
        self,
        true_depth: NDArray[np.float64],
        cos_inc: NDArray[np.float64],
        pose: Pose,
        data: mujoco.MjData,
        rng: np.random.Generator,
    ) -> DepthFrame:
        """The noise model and the range window, the same for both backends."""
        depth = self.noise.apply(true_depth, cos_inc, rng, window=self.mode.range)
        return DepthFrame(depth, self._rays_optical, pose, float(data.time))

    def _capture_rendered(
        self, data: mujoco.MjData, rng: np.random.Generator, labelled: bool
    ) -> tuple[DepthFrame, NDArray[np.int32] | None]:
        if self._renderer is None:
            if self._session is None:
                self._session = RenderSession(self.model)
            self._renderer = DepthRenderer(
                self._session, self.width, self.height, self.camera_id, VISIBLE_GROUPS, self.cutoff
            )
        pose = self.pose(data)
        depth = self._renderer.depth(data)
        # The incidence angles feed the noise model alone.
        cos_inc = cos_incidence_from_depth(depth, self._ray_x, self._ray_y) if self.noise.enabled else depth
        frame = self._finish(depth, cos_inc, pose, data, rng)
        return frame, (self._renderer.labels(data) if labelled else None)

    @property
    def cutoff(self) -> float:
        """Farthest surface either backend reports before the range window, metres."""
        return self.mode.range[1] * 2.0

    def _capture_raycast(
        self, data: mujoco.MjData, rng: np.random.Generator
    ) -> tuple[DepthFrame, NDArray[np.int32]]:
        pose = self.pose(data)
        dirs = self._dirs_optical @ pose.rotation.T
        n = self.width * self.height
        mujoco.mj_multiRay(
            self.model,
            data,
            pose.position.copy(),
            dirs.reshape(-1).copy(),
            VISIBLE_GROUPS,
            1,
            self._body,
            self._geomid,
            self._dist,
            self._normal,
            n,
            self.cutoff,
        )
        hit = self._geomid >= 0
        depth = np.where(hit, self._dist / self._ray_norm, 0.0).reshape(self.height, self.width)
        normals = self._normal.reshape(-1, 3)
        cos_inc = np.abs(np.einsum("ij,ij->i", normals, dirs)).reshape(self.height, self.width)
        frame = self._finish(depth, cos_inc, pose, data, rng)
        return frame, self._geomid.reshape(self.height, self.width).copy()


def render_depth(model: mujoco.MjModel, data: mujoco.MjData, camera: DepthCamera) -> NDArray[np.float64]:
    """MuJoCo's OpenGL depth image of the camera's view (needs ``MUJOCO_GL``), shape (H, W)."""
    with mujoco.Renderer(model, camera.height, camera.width) as renderer:
        renderer.enable_depth_rendering()
        renderer.update_scene(data, camera=camera.camera_id)
        return np.asarray(renderer.render(), dtype=float)
