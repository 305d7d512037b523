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
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.choices import parse_choice
from placebench.robot import depth_kernels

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
#: The probe's model: a 4 x 4 offscreen buffer of one sample and no shadow map, so that making
#: its render context costs what making any context costs (0.03-0.05 s on this machine, against
#: 0.15 s for a default :class:`mujoco.Renderer`, whose 640 x 480 buffer, 4 samples and 4096
#: shadow map each trial's process paid for once).
_PROBE_XML = (
    '<mujoco><visual><quality shadowsize="0" offsamples="0"/><global offwidth="4" offheight="4"/>'
    "</visual><worldbody/></mujoco>"
)


def gl_available() -> bool:
    """Whether this process can make an OpenGL context and a MuJoCo render context in it.

    Tried once, then remembered.
    """
    global _GL_AVAILABLE
    if _GL_AVAILABLE is None:
        try:
            model = mujoco.MjModel.from_xml_string(_PROBE_XML)
            gl = mujoco.GLContext(4, 4)
            try:
                gl.make_current()
                mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value).free()
            finally:
                gl.free()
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


class RenderSession:
    """One OpenGL context and MuJoCo render context for a model, shared by its cameras' renderers.

    Making a context costs 0.1-0.25 s on this machine; a trial's two depth modes (two image
    sizes) share one, each rendering into its own viewport of the offscreen buffer.

    Args:
        model: The scene model.
        samples: Multisamples per pixel of the offscreen buffer. The default, 0, is one sample
            per pixel, like one ray per pixel: the depth is the same as with the model's own
            setting (multisampled depth resolves to one sample; tested), the segment labels are
            not blended at edges, and Mesa's software renderer draws a 640 x 480 view in 3.6 ms
            instead of 6.4 ms at the model's 4.
        shadow_size: Edge of the context's shadow map, pixels. The sensor draws unlit segment
            passes, which never read it, so the default is 0 (none; the same depth and labels,
            tested), where the model's 4096 allocates a 64 MB map per trial.
        full_textures: Whether the context holds the model's textures at their own size. The
            segment passes never sample a texture, so by default each is one texel: uploading
            the scene's skybox (6 x 512 x 512) and floor grid with their mipmaps took 0.2-0.25 s
            of the 0.22-0.27 s a context cost in Mesa's software renderer, and the depth and
            labels are the same bit for bit (tested).
    """

    def __init__(
        self, model: mujoco.MjModel, samples: int = 0, shadow_size: int = 0, full_textures: bool = False
    ) -> None:
        self.model = model
        width, height = int(model.vis.global_.offwidth), int(model.vis.global_.offheight)
        self._gl: Any = mujoco.GLContext(width, height)
        self._gl.make_current()
        # MjrContext reads the sample count and shadow size from the model: set them for this
        # context only.
        quality = model.vis.quality
        own = (int(quality.offsamples), int(quality.shadowsize))
        texture_size = (model.tex_width.copy(), model.tex_height.copy())
        quality.offsamples, quality.shadowsize = samples, shadow_size
        if not full_textures:
            model.tex_width[:], model.tex_height[:] = 1, 1
        try:
            self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        finally:
            quality.offsamples, quality.shadowsize = own
            model.tex_width[:], model.tex_height[:] = texture_size
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self.context)
        self.context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        extent = float(model.stat.extent)
        self.near = float(np.float32(model.vis.map.znear * extent))
        self.far = float(np.float32(model.vis.map.zfar * extent))

    def make_current(self) -> None:
        """Makes this session's context the thread's current one."""
        if self._gl is None:
            raise RuntimeError("the render session is closed")
        self._gl.make_current()

    def close(self) -> None:
        """Frees the render context, then the OpenGL context (in that order; idempotent)."""
        if self._gl is None:
            return
        try:
            self._gl.make_current()
            self.context.free()
        finally:
            self._gl.free()
            self._gl = None

    def __del__(self) -> None:
        # At interpreter shutdown the GL library, and module globals such as contextlib, may be
        # gone already: nothing here may need them.
        try:  # noqa: SIM105
            self.close()
        except Exception:
            pass


class DepthRenderer:
    """Renders one camera's depth (and, on request, geom labels) from the current state.

    Args:
        session: The model's render session (shared between image sizes).
        width: Image width, pixels (at most the model's offscreen width).
        height: Image height, pixels.
        camera_id: The MuJoCo camera.
        groups: Geom groups seen, shape (6,) of 0/1 (the ray cast's ``geomgroup``).
        far: Depths beyond this are no return, metres (the ray cast's cut-off).
    """

    def __init__(
        self,
        session: RenderSession,
        width: int,
        height: int,
        camera_id: int,
        groups: NDArray[np.uint8],
        far: float,
    ) -> None:
        model = session.model
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(f"a {width} x {height} image exceeds the model's offscreen buffer")
        self._session = session
        # Room for every model geom twice over: the segment pass draws no decor. (10,000 geoms
        # took 15 ms to allocate; :meth:`_draw` refuses a scene that ran out of room.)
        self._scene = mujoco.MjvScene(model, maxgeom=max(1000, 2 * int(model.ngeom)))
        self._option = mujoco.MjvOption()
        self._option.geomgroup[:] = groups
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._shape = (height, width)
        self._far = far
        self._perturb = mujoco.MjvPerturb()
        # The segment pass is also what depth rendering uses (no lighting, flat colours).
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True

    def _draw(self, data: mujoco.MjData) -> None:
        s = self._session
        s.make_current()
        mujoco.mjv_updateScene(
            s.model,
            data,
            self._option,
            self._perturb,
            self._camera,
            mujoco.mjtCatBit.mjCAT_ALL.value,
            self._scene,
        )
        if self._scene.ngeom >= self._scene.maxgeom:
            raise RuntimeError(f"the depth render's scene holds only {self._scene.maxgeom} geoms")
        mujoco.mjr_render(self._rect, self._scene, s.context)

    def depth(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """Depth along the optical axis, shape (H, W), metres; 0 where nothing is within ``far``."""
        self._draw(data)
        raw = np.empty(self._shape, dtype=np.float32)
        mujoco.mjr_readPixels(None, raw, self._rect, self._session.context)
        # OpenGL's depth buffer to metres (perspective), as mujoco.Renderer does it: the
        # projection's two constants in float32, the depth in float64, rounded to float32.
        near, far = np.float32(self._session.near), np.float32(self._session.far)
        c = np.float32(-0.5) * (-(far + near) / (far - near)) - np.float32(0.5)
        d = np.float32(-0.5) * (-(np.float32(2) * far * near) / (far - near))
        return depth_kernels.read_back_metres(raw, float(c), float(d), float(self._far))

    def labels(self, data: mujoco.MjData) -> NDArray[np.int32]:
        """The geom seen at each pixel (-1: none), shape (H, W): ground truth, for the judge."""
        self._draw(data)
        rgb = np.empty((*self._shape, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._rect, self._session.context)
        rgb = np.flipud(rgb).astype(np.int64)
        segid = rgb[..., 0] + rgb[..., 1] * 256 + rgb[..., 2] * 65536  # a geom's segid + 1; 0: none
        table = np.full(self._scene.ngeom + 2, -1, dtype=np.int32)
        for i in range(self._scene.ngeom):
            geom = self._scene.geoms[i]
            if geom.segid != -1 and geom.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                table[geom.segid + 1] = geom.objid
        return table[np.clip(segid, 0, len(table) - 1)]


def cos_incidence_from_depth(
    depth: NDArray[np.float64], ray_x: NDArray[np.float64], ray_y: NDArray[np.float64]
) -> NDArray[np.float64]:
    """|cos| of the angle between each ray and the surface normal estimated from the depth image.

    For a pinhole camera with ray ``r = (a, b, 1)`` (``a = ray_x``, ``b = ray_y``) and depth ``Z``,
    the tangents ``dP/du`` and ``dP/dv`` give the normal ``n ~ (-Z_u, -Z_v, a Z_u + b Z_v + Z/f)``
    with ``n . r = Z/f``, so ``|cos| = (Z/f) / (|n| |r|)`` from depth differences alone (``f`` in
    pixels, square pixels). The slopes ``Z_u``, ``Z_v`` are taken toward a neighbour on the same
    surface: where the forward and backward slopes are alike (one smooth surface) their mean, the
    central difference, otherwise the smaller, so a pixel on the near side of a depth edge takes
    its slope from its own surface, not across the edge. Where there is none (no return, an
    isolated one) the ray counts as head-on (1.0). Computed in float32, in one compiled pass
    (:mod:`~placebench.robot.depth_kernels`).

    Args:
        depth: Depth along the optical axis, shape (H, W), metres; 0 where no return.
        ray_x: x / z of each column's ray in the optical frame, shape (W,).
        ray_y: y / z of each row's ray, shape (H,).

    Returns:
        Shape (H, W).
    """
    return depth_kernels.cos_incidence(
        np.ascontiguousarray(depth, dtype=np.float64),
        np.ascontiguousarray(ray_x, dtype=np.float64),
        np.ascontiguousarray(ray_y, dtype=np.float64),
    )
