"""The rendered depth backend against the ray cast: same depth, same labels, same noise model."""

from __future__ import annotations

from collections.abc import Iterator

import mujoco
import numpy as np
import pytest
from scipy import ndimage

from placebench.config import load_suite
from placebench.robot import depth_render
from placebench.robot.depth_render import (
    DepthBackend,
    DepthBackendUnavailableError,
    cos_incidence_from_depth,
    gl_available,
    resolve_backend,
)
from placebench.robot.kinect import VISIBLE_GROUPS, DepthCamera
from placebench.robot.kinect_noise import KinectNoise
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME

needs_gl = pytest.mark.skipif(not gl_available(), reason="no OpenGL context (MUJOCO_GL=egl)")


@pytest.fixture(scope="module")
def cluttered() -> tuple[mujoco.MjModel, mujoco.MjData]:
    scene = generate_scene(load_suite("clutter"), 4)  # a table with 6 clutter objects in view
    data = mujoco.MjData(scene.model)
    mujoco.mj_resetDataKeyframe(scene.model, data, scene.model.key(START_KEYFRAME).id)
    mujoco.mj_forward(scene.model, data)
    return scene.model, data


def _away_from_edges(depth: np.ndarray, pixels: int = 2) -> np.ndarray:
    grad = np.zeros_like(depth, dtype=bool)
    for axis in (0, 1):
        jump = np.abs(np.diff(depth, axis=axis)) > 0.02 * np.maximum(
            np.minimum(depth[:-1] if axis == 0 else depth[:, :-1], depth[1:] if axis == 0 else depth[:, 1:]),
            1e-6,
        )
        pad = [(0, 0), (0, 0)]
        pad[axis] = (0, 1)
        grad |= np.pad(jump, pad)
        pad[axis] = (1, 0)
        grad |= np.pad(jump, pad)
    return ~ndimage.binary_dilation(grad, iterations=pixels)


@needs_gl
@pytest.mark.parametrize("noisy", [False, True])
def test_the_backends_agree_away_from_depth_edges(
    cluttered: tuple[mujoco.MjModel, mujoco.MjData], noisy: bool
) -> None:
    model, data = cluttered
    frames = {
        b: DepthCamera(model, noise=KinectNoise(enabled=noisy), backend=b).capture_labelled(
            data, np.random.default_rng(3)
        )
        for b in (DepthBackend.RAYCAST, DepthBackend.RENDER)
    }
    (cast, cast_labels), (drawn, drawn_labels) = frames[DepthBackend.RAYCAST], frames[DepthBackend.RENDER]
    inside = _away_from_edges(frames[DepthBackend.RAYCAST][0].depth)
    both = cast.valid & drawn.valid & inside
    assert both.sum() > 50_000
    assert float(np.median(np.abs(cast.depth - drawn.depth)[both])) < 0.0005
    assert float(np.mean((cast.valid == drawn.valid)[inside])) > 0.99
    assert float(np.mean((cast_labels == drawn_labels)[inside])) > 0.999


@needs_gl
def test_one_sample_per_pixel_renders_the_multisampled_depth_bit_for_bit(
    cluttered: tuple[mujoco.MjModel, mujoco.MjData],
) -> None:
    """The sensor's single-sample context (the default) against the model's own 4 samples."""
    model, data = cluttered
    assert model.vis.quality.offsamples == 4
    sessions = [depth_render.RenderSession(model), depth_render.RenderSession(model, samples=4)]
    assert model.vis.quality.offsamples == 4  # the model's setting is left as it was
    for (one, _), (four, _) in _turning_the_head(model, data, sessions):
        assert (one > 0).sum() > 100_000
        np.testing.assert_array_equal(one, four)


def _turning_the_head(
    model: mujoco.MjModel, data: mujoco.MjData, sessions: list[depth_render.RenderSession]
) -> Iterator[list[tuple[np.ndarray, np.ndarray]]]:
    """For three head pans, each session's (depth, labels) of the head Kinect's view; then the
    sessions are closed and the state restored."""
    cam = DepthCamera(model, noise=KinectNoise(enabled=False), backend=DepthBackend.RENDER)
    renderers = [
        depth_render.DepthRenderer(s, cam.width, cam.height, cam.camera_id, VISIBLE_GROUPS, cam.cutoff)
        for s in sessions
    ]
    pan = model.joint("head_pan_joint").qposadr[0]
    start = data.qpos.copy()
    try:
        for angle in (-0.6, 0.0, 0.5):
            data.qpos[pan] = angle
            mujoco.mj_forward(model, data)
            yield [(r.depth(data), r.labels(data)) for r in renderers]
    finally:
        for s in sessions:
            s.close()
        data.qpos[:] = start
        mujoco.mj_forward(model, data)


@needs_gl
def test_no_shadow_map_renders_the_same_depth_and_labels(
    cluttered: tuple[mujoco.MjModel, mujoco.MjData],
) -> None:
    """The sensor's context without a shadow map (the default) against the model's own map."""
    model, data = cluttered
    own = int(model.vis.quality.shadowsize)
    assert own > 0
    cam = DepthCamera(model, noise=KinectNoise(enabled=False), backend=DepthBackend.RENDER)
    sessions = [depth_render.RenderSession(model), depth_render.RenderSession(model, shadow_size=own)]
    assert model.vis.quality.shadowsize == own  # the model's setting is left as it was
    assert sessions[0].context.shadowSize == 0
    assert sessions[1].context.shadowSize == own
    renderers = [
        depth_render.DepthRenderer(s, cam.width, cam.height, cam.camera_id, VISIBLE_GROUPS, cam.cutoff)
        for s in sessions
    ]
    try:
        depths = [r.depth(data) for r in renderers]
        labels = [r.labels(data) for r in renderers]
        assert (depths[0] > 0).sum() > 100_000
        np.testing.assert_array_equal(depths[0], depths[1])
        assert (labels[0] >= 0).sum() > 100_000
        np.testing.assert_array_equal(labels[0], labels[1])
    finally:
        for s in sessions:
            s.close()


@needs_gl
def test_one_texel_textures_render_the_same_depth_and_labels(
    cluttered: tuple[mujoco.MjModel, mujoco.MjData],
) -> None:
    """The sensor's context with one texel per texture (the default) against the full textures."""
    model, data = cluttered
    sizes = (model.tex_width.copy(), model.tex_height.copy())
    assert model.ntex >= 2  # the skybox and the floor's grid
    assert int(sizes[0].max()) >= 300
    sessions = [depth_render.RenderSession(model), depth_render.RenderSession(model, full_textures=True)]
    np.testing.assert_array_equal(model.tex_width, sizes[0])  # the model's sizes are left as they were
    np.testing.assert_array_equal(model.tex_height, sizes[1])
    for (depth, labels), (full_depth, full_labels) in _turning_the_head(model, data, sessions):
        assert (depth > 0).sum() > 100_000
        np.testing.assert_array_equal(depth, full_depth)
        assert (labels >= 0).sum() > 100_000
        np.testing.assert_array_equal(labels, full_labels)


def test_incidence_from_depth_matches_a_tilted_plane() -> None:
    """A plane tilted 45 deg from the optical axis: |cos| = 0.707 at the centre ray."""
    h, w = 41, 61
    ray_x = (np.arange(w) - (w - 1) / 2) / 50.0
    ray_y = (np.arange(h) - (h - 1) / 2) / 50.0
    normal = np.array([np.sin(np.radians(45)), 0.0, -np.cos(np.radians(45))])
    rays = np.stack(np.broadcast_arrays(ray_x[None, :], ray_y[:, None], np.ones((h, w))), -1)
    depth = 2.0 * normal[2] / (rays @ normal)  # plane n.p = 2 n_z (through (0, 0, 2))
    cos = cos_incidence_from_depth(depth, ray_x, ray_y)
    unit = rays / np.linalg.norm(rays, axis=-1, keepdims=True)
    truth = np.abs(unit @ normal)
    np.testing.assert_allclose(cos[1:-1, 1:-1], truth[1:-1, 1:-1], atol=5e-4)  # central differences
    np.testing.assert_allclose(cos, truth, atol=1e-2)  # one-sided on the border (f = 50 px here)
    assert (depth > 0).all()
    assert cos[h // 2, w // 2] == pytest.approx(np.sqrt(0.5), abs=5e-4)
    depth[:, :30] = 0.0  # no return on the left half: its pixels count as head-on, the rest unchanged
    cos = cos_incidence_from_depth(depth, ray_x, ray_y)
    assert (cos[:, :30] == 1.0).all()
    np.testing.assert_allclose(cos[1:-1, 32:-1], truth[1:-1, 32:-1], atol=5e-4)


def test_auto_falls_back_to_the_ray_cast_and_a_forced_render_says_why(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    assert resolve_backend(DepthBackend.RAYCAST) is DepthBackend.RAYCAST
    monkeypatch.setattr(depth_render, "_GL_AVAILABLE", False)
    assert resolve_backend(DepthBackend.AUTO) is DepthBackend.RAYCAST
    with pytest.raises(DepthBackendUnavailableError, match="needs an OpenGL context"):
        resolve_backend(DepthBackend.RENDER)
    monkeypatch.setattr(depth_render, "_GL_AVAILABLE", True)
    assert resolve_backend(DepthBackend.AUTO) is DepthBackend.RENDER


def test_the_suite_chooses_the_backend() -> None:
    assert load_suite("basic").sensors.depth is DepthBackend.AUTO
    assert load_suite("basic", ["sensors.depth=raycast"]).sensors.depth is DepthBackend.RAYCAST
