"""The simulated Kinect: geometry, noise, range, and agreement with MuJoCo's depth renderer."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from placebench.robot.kinect import DepthCamera, DepthMode, render_depth
from placebench.robot.kinect_noise import KinectNoise
from placebench.robot.model import load_scene_spec
from placebench.robot.names import HEAD_CAMERA
from placebench.sim.mjcf import compile_spec


def _wall_scene(distance: float) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The PR2 at home with the head level and a large wall ``distance`` m ahead of the camera."""
    spec = load_scene_spec()
    model0 = compile_spec(load_scene_spec())
    data0 = mujoco.MjData(model0)
    mujoco.mj_resetDataKeyframe(model0, data0, model0.key("home").id)
    data0.qpos[model0.jnt_qposadr[model0.joint("head_tilt_joint").id]] = 0.0
    mujoco.mj_kinematics(model0, data0)
    mujoco.mj_camlight(model0, data0)
    cam_x = float(data0.cam_xpos[model0.camera(HEAD_CAMERA).id][0])
    spec.worldbody.add_geom(
        name="wall",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.01, 5.0, 5.0],
        pos=[cam_x + distance + 0.01, 0.0, 1.0],
    )
    model = compile_spec(spec)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    data.qpos[model.jnt_qposadr[model.joint("head_tilt_joint").id]] = 0.0
    mujoco.mj_forward(model, data)
    return model, data


def test_depth_of_a_plane_is_exact_without_noise() -> None:
    model, data = _wall_scene(1.5)
    cam = DepthCamera(model, 160, 120, noise=KinectNoise(enabled=False))
    frame = cam.capture(data, np.random.default_rng(0))
    assert frame.valid.all()
    np.testing.assert_allclose(frame.depth, 1.5, atol=1e-6)
    # The organized cloud is in the optical frame: z forward, x right, y down.
    np.testing.assert_allclose(frame.points[..., 2], 1.5, atol=1e-6)
    assert frame.points[60, 0, 0] < 0 < frame.points[60, -1, 0]
    assert frame.points[0, 80, 1] < 0 < frame.points[-1, 80, 1]
    assert math.degrees(cam.horizontal_fov) == pytest.approx(57.0, abs=0.3)
    world, _ = frame.world_points()
    wall_x = float(model.geom("wall").pos[0]) - 0.01
    np.testing.assert_allclose(world[:, 0], wall_x, atol=1e-6)


@pytest.mark.parametrize("distance", [1.0, 2.5])
def test_depth_of_a_plane_is_within_the_noise_bound(distance: float) -> None:
    model, data = _wall_scene(distance)
    noise = KinectNoise()
    cam = DepthCamera(model, 160, 120, noise=noise)
    frame = cam.capture(data, np.random.default_rng(1))
    z = frame.depth[frame.valid]
    assert frame.valid.mean() > 0.95
    bound = 5.0 * float(noise.std(distance)) + float(noise.quantization_step(distance))
    assert np.all(np.abs(z - distance) < bound)
    assert abs(z.mean() - distance) < 3.0 * float(noise.std(distance)) / math.sqrt(len(z)) + 0.002


@pytest.mark.parametrize("z", [1.0, 3.0])
def test_noise_standard_deviation_matches_its_formula(z: float) -> None:
    noise = KinectNoise(grazing_start=math.radians(89.0), grazing_end=math.radians(89.5))
    depth = np.full((400, 400), z)
    noisy = noise.apply(depth, np.ones_like(depth), np.random.default_rng(2))
    measured = noisy[noisy > 0].std()
    assert measured == pytest.approx(float(noise.std(z)), rel=0.05)
    expected_axial = 0.0012 + 0.0019 * (z - 0.4) ** 2
    assert float(noise.axial_sigma(z)) == pytest.approx(expected_axial)
    # Disparity quantization: readings take few distinct values.
    assert len(np.unique(np.round(noisy[noisy > 0], 9))) < 60


def test_grazing_angles_and_depth_edges_lose_returns() -> None:
    noise = KinectNoise()
    rng = np.random.default_rng(3)
    depth = np.full((100, 100), 1.0)
    cos = np.full_like(depth, math.cos(math.radians(88.0)))
    assert (noise.apply(depth, cos, rng) > 0).mean() == 0.0
    depth[:, 50:] = 2.0  # a depth edge: the far side's first column goes missing
    out = noise.apply(depth, np.ones_like(depth), rng)
    assert (out[:, 50] == 0).all()
    assert (out[:, 48] > 0).all()
    assert (noise.apply(depth, np.ones_like(depth), rng) > 0).mean() > 0.97
    assert KinectNoise(enabled=False).apply(depth, cos, rng).min() == 1.0


def test_range_modes_cut_depth() -> None:
    model, data = _wall_scene(3.5)
    near = DepthCamera(model, 40, 30, mode=DepthMode.NEAR, noise=KinectNoise(enabled=False))
    normal = DepthCamera(model, 40, 30, mode=DepthMode.NORMAL, noise=KinectNoise(enabled=False))
    assert not near.capture(data, np.random.default_rng(0)).valid.any()
    assert normal.capture(data, np.random.default_rng(0)).valid.all()


def test_ray_cast_agrees_with_rendered_depth() -> None:
    from placebench.config import load_suite
    from placebench.scene.scene_builder import generate_scene
    from placebench.scene.trial_scene import START_KEYFRAME

    scene = generate_scene(load_suite("clutter"), 4)
    model = scene.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(START_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    cam = DepthCamera(model, 320, 240, noise=KinectNoise(enabled=False))
    frame = cam.capture(data, np.random.default_rng(0))
    try:
        rendered = render_depth(model, data, cam)
    except Exception as exc:  # no OpenGL here
        pytest.skip(f"no offscreen OpenGL context: {exc}")
    both = frame.valid & (rendered > 0) & (rendered < cam.mode.range[1])
    assert both.mean() > 0.2
    diff = np.abs(frame.depth - rendered)[both]
    assert np.median(diff) < 1e-4
    assert np.mean(diff < 0.002) > 0.995


def test_bad_image_size_is_refused(scene_model: mujoco.MjModel) -> None:
    with pytest.raises(ValueError, match="at least 2 x 2"):
        DepthCamera(scene_model, 1, 100)


def _quantized_by_the_formulas(noise: KinectNoise, depth: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Axial noise from the standard normals ``normal``, then disparity quantization (the reference)."""
    z = np.where(depth > 0, depth, 1.0)
    noisy = z + normal * noise.axial_sigma(z)
    fb = noise.focal_px * noise.baseline
    disparity = np.round(fb / np.maximum(noisy, 1e-3) / noise.subpixel) * noise.subpixel
    return fb / np.maximum(disparity, noise.subpixel)


def _noise_by_the_formulas(
    noise: KinectNoise, depth: np.ndarray, cos_incidence: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """The noise model written as its docstrings say, one array per step (the reference)."""
    valid = depth > 0
    z = np.where(valid, depth, 1.0)
    noisy = _quantized_by_the_formulas(noise, depth, rng.normal(size=z.shape))
    keep_p = np.ones(z.shape)
    grazing = cos_incidence < math.cos(noise.grazing_start)
    angle = np.arccos(np.clip(cos_incidence[grazing], 0.0, 1.0))
    keep_p[grazing] = np.clip(
        (noise.grazing_end - angle) / (noise.grazing_end - noise.grazing_start), 0.0, 1.0
    )
    valid &= rng.random(size=z.shape) < keep_p
    far = np.zeros_like(valid)
    a, b = depth[1:, :], depth[:-1, :]
    jump = np.abs(a - b) > noise.edge_jump * np.minimum(a, b)
    far[1:] |= jump & (a > b)
    far[:-1] |= jump & (b > a)
    a, b = depth[:, 1:], depth[:, :-1]
    jump = np.abs(a - b) > noise.edge_jump * np.minimum(a, b)
    far[:, 1:] |= jump & (a > b)
    far[:, :-1] |= jump & (b > a)
    return np.where(valid & ~far, noisy, 0.0)


@pytest.mark.parametrize("order", ["C", "F"])
def test_the_in_place_noise_model_is_its_formulas_bit_for_bit(order: str) -> None:
    rng = np.random.default_rng(11)
    depth = rng.uniform(0.3, 4.0, (120, 160))
    depth[:60] = 1.0 + 0.001 * np.arange(160)[None, :]  # one smooth surface
    depth[rng.random(depth.shape) < 0.2] = 0.0  # missing returns and their edges
    cos_incidence = rng.uniform(0.0, 1.0, depth.shape)
    depth, cos_incidence = np.asarray(depth, order=order), np.asarray(cos_incidence, order=order)
    noise = KinectNoise()
    got = noise.apply(depth, cos_incidence, np.random.default_rng(4))
    want = _noise_by_the_formulas(noise, depth, cos_incidence, np.random.default_rng(4))
    assert 0.1 < float(np.mean(got > 0)) < 0.8  # enough kept, enough dropped
    np.testing.assert_array_equal(got, want)


def test_a_frames_points_are_its_rays_times_its_depth() -> None:
    model, data = _wall_scene(1.5)
    frame = DepthCamera(model, 160, 120).capture(data, np.random.default_rng(0))
    world, flat = frame.world_points()
    organized = frame.points.reshape(-1, 3)
    np.testing.assert_array_equal(frame.camera_pose.transform_points(organized[flat]), world)
    assert np.isnan(organized[frame.depth.reshape(-1) <= 0]).all()
    with pytest.raises(ValueError, match="read-only"):
        frame.rays[0, 0] = 1.0
