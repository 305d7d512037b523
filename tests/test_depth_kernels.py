"""The compiled depth kernels against the NumPy array expressions they replace, bit for bit.

The array expressions below are the specification (the code the sensor ran before the kernels,
which every figure up to then was measured with); the noise model's own is in
``tests/test_depth_camera.py``.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from placebench.config import load_suite
from placebench.robot import depth_kernels
from placebench.robot.depth_render import DepthBackend, cos_incidence_from_depth, gl_available
from placebench.robot.kinect import DepthCamera, DepthMode
from placebench.robot.kinect_noise import KinectNoise
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME

needs_gl = pytest.mark.skipif(not gl_available(), reason="no OpenGL context (MUJOCO_GL=egl)")


def _same_surface_by_arrays(z: np.ndarray, axis: int) -> np.ndarray:
    d = np.diff(z, axis=axis)
    fwd = np.full_like(z, np.nan)
    bwd = np.full_like(z, np.nan)
    if axis == 1:
        fwd[:, :-1] = d
        bwd[:, 1:] = d
    else:
        fwd[:-1] = d
        bwd[1:] = d
    with np.errstate(invalid="ignore"):
        af, ab = np.abs(fwd), np.abs(bwd)
        take_bwd = np.isnan(fwd) | (ab < af)
        one_sided = np.where(take_bwd, bwd, fwd)
        smooth = np.maximum(af, ab) <= 2.0 * np.minimum(af, ab) + 1e-4 * z
        return np.where(smooth, 0.5 * (fwd + bwd), one_sided)


def _cos_by_arrays(depth: np.ndarray, ray_x: np.ndarray, ray_y: np.ndarray) -> np.ndarray:
    z = np.where(depth > 0, depth, np.nan).astype(np.float32)
    zu = _same_surface_by_arrays(z, 1)
    zv = _same_surface_by_arrays(z, 0)
    f = np.float32(1.0 / (ray_x[1] - ray_x[0]))
    a = ray_x.astype(np.float32)[None, :]
    b = ray_y.astype(np.float32)[:, None]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        zf = z / f
        nz = a * zu + b * zv + zf
        cos = zf / np.sqrt((zu * zu + zv * zv + nz * nz) * (a * a + b * b + 1.0))
    return np.where(np.isfinite(cos), np.clip(cos, 0.0, 1.0), 1.0).astype(np.float64)


def _metres_by_arrays(raw: np.ndarray, near: float, far: float, cutoff: float) -> np.ndarray:
    raw = np.flipud(raw)
    n, f = np.float32(near), np.float32(far)
    c = np.float32(-0.5) * (-(f + n) / (f - n)) - np.float32(0.5)
    d = np.float32(-0.5) * (-(np.float32(2) * f * n) / (f - n))
    depth = (d / (raw.astype(np.float64) + c)).astype(np.float32).astype(np.float64)
    return np.where(depth <= cutoff, depth, 0.0)


def _images(rng: np.random.Generator) -> list[np.ndarray]:
    """Depth images with what the kernels branch on: smooth planes, steps, holes, borders."""
    h, w = 48, 64
    plane = 1.0 + 0.004 * np.arange(w)[None, :] + 0.002 * np.arange(h)[:, None]
    steps = plane.copy()
    steps[:, 20:] += 0.3
    steps[30:, :] -= 0.2
    holes = plane.copy()
    holes[rng.random((h, w)) < 0.3] = 0.0
    noisy = rng.uniform(0.4, 4.0, (h, w))
    noisy[rng.random((h, w)) < 0.1] = 0.0
    ridge = plane + 0.01 * np.abs(np.sin(np.arange(w) / 3.0))[None, :]
    return [plane, steps, holes, noisy, ridge, np.full((2, 2), 1.5), rng.uniform(0.5, 3.0, (2, 9))]


def test_the_incidence_kernel_is_the_array_expressions_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    for depth in _images(rng):
        h, w = depth.shape
        ray_x = (np.arange(w) - (w - 1) / 2) / 57.0
        ray_y = (np.arange(h) - (h - 1) / 2) / 57.0
        got = cos_incidence_from_depth(depth, ray_x, ray_y)
        np.testing.assert_array_equal(got, _cos_by_arrays(depth, ray_x, ray_y))
    assert (got > 0).all()


def test_the_read_back_kernel_is_the_array_expressions_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    raw = rng.uniform(0.0, 1.0, (48, 64)).astype(np.float32)
    raw[0, :5] = [0.0, 1.0, np.float32(0.5), np.nextafter(np.float32(1.0), np.float32(0.0)), 0.999]
    near, far = 0.0125, 62.5
    c = np.float32(-0.5) * (-(np.float32(far) + np.float32(near)) / (np.float32(far) - np.float32(near)))
    c -= np.float32(0.5)
    d = np.float32(-0.5) * (-(np.float32(2) * np.float32(far) * np.float32(near)))
    d /= np.float32(far) - np.float32(near)
    got = depth_kernels.read_back_metres(raw, float(c), float(d), 8.0)
    want = _metres_by_arrays(raw, near, far, 8.0)
    np.testing.assert_array_equal(got, want)
    assert 0.0 < float(np.mean(got > 0)) < 1.0  # the cut-off is exercised both ways


def test_the_noise_window_is_the_range_cut_applied_after_the_noise() -> None:
    rng = np.random.default_rng(8)
    depth = rng.uniform(0.3, 4.5, (40, 50))
    depth[rng.random(depth.shape) < 0.1] = 0.0
    cos = rng.uniform(0.0, 1.0, depth.shape)
    for noise in (KinectNoise(), KinectNoise(enabled=False)):
        whole = noise.apply(depth, cos, np.random.default_rng(1))
        got = noise.apply(depth, cos, np.random.default_rng(1), window=(0.8, 4.0))
        np.testing.assert_array_equal(got, np.where((whole >= 0.8) & (whole <= 4.0), whole, 0.0))


def test_the_noise_model_names_what_it_draws_from() -> None:
    depth, cos = np.ones((4, 5)), np.ones((4, 5))
    with pytest.raises(TypeError, match=r"numpy\.random\.Generator, got RandomState"):
        KinectNoise().apply(depth, cos, np.random.RandomState(0))  # type: ignore[arg-type]


@pytest.mark.parametrize("bits", [np.random.PCG64, np.random.MT19937, np.random.Philox, np.random.SFC64])
def test_the_noise_kernel_draws_numpys_normals_and_leaves_the_generator_as_numpy_would(
    bits: type[np.random.BitGenerator],
) -> None:
    """The kernel draws inside its loop: the same numbers, in C order, as ``standard_normal``."""
    noise = KinectNoise()
    depth = np.random.default_rng(3).uniform(0.5, 4.0, (480, 640))
    depth[:10] = 0.0  # no return: drawn at 1 m, as the array expressions do
    ours, numpys = np.random.Generator(bits(7)), np.random.Generator(bits(7))
    got = depth_kernels.noisy_depth(
        depth,
        ours,
        noise.axial_a,
        noise.axial_b,
        noise.axial_c,
        noise.focal_px * noise.baseline,
        noise.subpixel,
    )
    normal = numpys.standard_normal(size=depth.shape)
    # The ziggurat's tail (|x| > 3.654, drawn with log1p) is exercised, not only its boxes.
    assert np.count_nonzero(np.abs(normal) > 3.6541528853610088) > 10
    from tests.test_depth_camera import _quantized_by_the_formulas

    np.testing.assert_array_equal(got, _quantized_by_the_formulas(noise, depth, normal))
    np.testing.assert_array_equal(ours.random(1000), numpys.random(1000))  # left where NumPy's is


@pytest.fixture(scope="module")
def room() -> tuple[mujoco.MjModel, mujoco.MjData]:
    scene = generate_scene(load_suite("full"), 3)
    data = mujoco.MjData(scene.model)
    mujoco.mj_resetDataKeyframe(scene.model, data, scene.model.key(START_KEYFRAME).id)
    mujoco.mj_forward(scene.model, data)
    return scene.model, data


@needs_gl
def test_a_rendered_views_depth_and_incidence_are_the_array_expressions(
    room: tuple[mujoco.MjModel, mujoco.MjData],
) -> None:
    model, data = room
    cam = DepthCamera(model, noise=KinectNoise(enabled=False), backend=DepthBackend.RENDER)
    cam.capture(data, np.random.default_rng(0))
    renderer = cam._renderer
    assert renderer is not None
    session = renderer._session
    depth = renderer.depth(data)
    raw = np.empty(depth.shape, dtype=np.float32)
    mujoco.mjr_readPixels(None, raw, renderer._rect, session.context)
    np.testing.assert_array_equal(depth, _metres_by_arrays(raw, session.near, session.far, cam.cutoff))
    assert (depth > 0).sum() > 100_000
    cos = cos_incidence_from_depth(depth, cam._ray_x, cam._ray_y)
    np.testing.assert_array_equal(cos, _cos_by_arrays(depth, cam._ray_x, cam._ray_y))
    assert (cos < np.cos(np.radians(70.0))).sum() > 100  # grazing pixels exist in the view


@needs_gl
@pytest.mark.parametrize("mode", [DepthMode.NEAR, DepthMode.NORMAL])
def test_a_noisy_rendered_capture_is_the_array_expressions_end_to_end(
    room: tuple[mujoco.MjModel, mujoco.MjData], mode: DepthMode
) -> None:
    """Render, read back, incidence, noise and window: the capture is the specification's."""
    from tests.test_depth_camera import _noise_by_the_formulas

    model, data = room
    cam = DepthCamera(model, mode=mode, backend=DepthBackend.RENDER)
    frame = cam.capture(data, np.random.default_rng(9))
    renderer = cam._renderer
    assert renderer is not None
    raw = np.empty(frame.depth.shape, dtype=np.float32)
    renderer._draw(data)
    mujoco.mjr_readPixels(None, raw, renderer._rect, renderer._session.context)
    true = _metres_by_arrays(raw, renderer._session.near, renderer._session.far, cam.cutoff)
    noisy = _noise_by_the_formulas(
        cam.noise, true, _cos_by_arrays(true, cam._ray_x, cam._ray_y), np.random.default_rng(9)
    )
    lo, hi = mode.range
    np.testing.assert_array_equal(frame.depth, np.where((noisy >= lo) & (noisy <= hi), noisy, 0.0))
    assert 0.2 < float(np.mean(frame.depth > 0)) < float(np.mean(true > 0))  # some dropped


def test_ray_points_are_the_rays_times_the_depth() -> None:
    rng = np.random.default_rng(4)
    rays = np.column_stack([rng.uniform(-0.6, 0.6, (200, 2)), np.ones(200)])
    rays.flags.writeable = False  # a camera's rays are shared read-only by its frames
    depth = rng.uniform(0.5, 4.0, 200)
    depth[rng.random(200) < 0.3] = 0.0
    flat = np.flatnonzero(depth > 0)
    got = depth_kernels.ray_points(depth, rays, flat)
    np.testing.assert_array_equal(got, rays[flat] * depth[flat, None])
    assert got.shape == (len(flat), 3)
