"""Per-trial scenes of every suite: compile cleanly, start settled, hold the object, reproduce."""

from __future__ import annotations

import hashlib
from concurrent.futures import ProcessPoolExecutor

import mujoco
import numpy as np
import pytest

from placebench.config import SceneMode, load_suite, suite_names
from placebench.geometry.pose import Pose
from placebench.robot.names import ArmNames
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import HELD_BODY, START_KEYFRAME, TrialScene
from placebench.sim.settle import wait_until_settled
from placebench.sim.simulation import Simulation

SUITES = suite_names()


def _start(scene: TrialScene) -> Simulation:
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    return sim


def _free_bodies(model: mujoco.MjModel) -> list[str]:
    return [
        model.body(int(model.jnt_bodyid[j])).name
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
    ]


def check_scene(scene: TrialScene) -> None:
    """The acceptance checks of a generated scene."""
    model = scene.model
    sim = _start(scene)
    # Nothing penetrates at the start (soft contacts allow a fraction of a millimetre).
    depths = [c.dist for c in sim.data.contact[: sim.data.ncon]]
    assert min(depths, default=0.0) > -0.003, f"penetration {min(depths):.4f} m"
    bodies = _free_bodies(model)
    start_z = {b: float(sim.data.xpos[model.body(b).id][2]) for b in bodies}
    settle = wait_until_settled(sim, bodies, timeout=1.0)
    assert settle.settled, f"not settled in 1 s: moved {settle.max_translation:.4f} m"
    for b in bodies:  # nothing falls
        assert sim.data.xpos[model.body(b).id][2] > start_z[b] - 0.01, b
    truth = scene.truth
    if truth.side is None:
        return
    site = model.site(ArmNames.of(truth.side).tool_frame).id
    bid = model.body(HELD_BODY).id

    def in_tool() -> Pose:
        tool = Pose.from_matrix(sim.data.site_xpos[site], sim.data.site_xmat[site])
        return tool.inverse() @ Pose.from_arrays(sim.data.xpos[bid], sim.data.xquat[bid])

    ref = in_tool()
    sim.run_for(5.0)
    slip = float(np.linalg.norm(in_tool().position - ref.position))
    assert slip < 0.005, f"held object slipped {slip * 1000:.1f} mm"


@pytest.mark.parametrize("suite", SUITES)
def test_scenes_of_every_suite(suite: str) -> None:
    cfg = load_suite(suite)
    for trial in range(8):  # 200 each in the slow test below
        scene = generate_scene(cfg, trial)
        check_scene(scene)
        if cfg.mode is SceneMode.ROBOT:
            assert scene.truth.side is not None


@pytest.mark.slow
@pytest.mark.parametrize("suite", SUITES)
def test_scenes_of_every_suite_200(suite: str) -> None:
    cfg = load_suite(suite)
    for trial in range(200):
        check_scene(generate_scene(cfg, trial))


def test_same_seed_same_xml_different_trials_differ() -> None:
    cfg = load_suite("clutter")
    a = generate_scene(cfg, 3).xml
    assert generate_scene(cfg, 3).xml == a
    assert generate_scene(cfg, 4).xml != a
    assert generate_scene(cfg, 3, master_seed=1).xml != a


def test_the_mjcf_text_is_written_only_when_asked() -> None:
    scene = generate_scene(load_suite("basic"), 0)
    assert "xml" not in vars(scene)  # a trial never needs the text (about 60 ms a scene)
    assert scene.xml.startswith("<mujoco")
    assert "xml" in vars(scene)
    assert scene.xml is scene.xml  # written once


def _model_bytes(model: mujoco.MjModel) -> bytes:
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


@pytest.mark.parametrize(
    ("suite", "trial"), [("clutter", 3), ("basic", 0), ("stable-pose", 0), ("stable-pose", 5)]
)
def test_the_model_is_its_spec_compiled_with_the_start_keyframe(suite: str, trial: int) -> None:
    # The model is compiled once, before the grasp (robot-free: before settling), and the start
    # keyframe written into it after: it must be what compiling the final spec gives, byte for byte.
    scene = generate_scene(load_suite(suite), trial)
    key = scene.spec.key(START_KEYFRAME)
    assert np.asarray(key.qpos).shape == (scene.model.nq,)
    assert _model_bytes(scene.model) == _model_bytes(scene.spec.compile())
    sim = _start(scene)
    np.testing.assert_array_equal(sim.data.qpos, np.asarray(key.qpos))
    np.testing.assert_array_equal(sim.data.ctrl, np.asarray(key.ctrl))


def _digest(args: tuple[str, int]) -> str:
    suite, trial = args
    return hashlib.sha256(generate_scene(load_suite(suite), trial).xml.encode()).hexdigest()


def test_worker_count_changes_nothing() -> None:
    jobs = [("surfaces", i) for i in range(4)]
    serial = [_digest(j) for j in jobs]
    with ProcessPoolExecutor(max_workers=2) as pool:
        parallel = list(pool.map(_digest, reversed(jobs)))
    assert serial == list(reversed(parallel))


def test_clutter_levels_and_ground_truth() -> None:
    cfg = load_suite("clutter", ["clutter.levels=[6]"])
    scene = generate_scene(cfg, 0)
    truth = scene.truth
    assert truth.clutter_level == 6
    assert 1 <= len(truth.clutter) <= 6
    surface = truth.surfaces[0]
    sim = _start(scene)
    for item in truth.clutter:
        assert item.surface == surface.body
        # Resting on the surface: centre of mass above it, lowest point on it.
        assert sim.data.xipos[scene.model.body(item.body).id][2] > surface.height


def test_surfaces_suite_has_non_surfaces_and_empty_rooms() -> None:
    cfg = load_suite("surfaces")
    truths = [generate_scene(cfg, i).truth for i in range(20)]
    assert any(t.non_surfaces for t in truths)
    assert any(not t.surfaces for t in truths)
    assert any(len(t.surfaces) >= 2 for t in truths)
    kinds = {s.kind.value for t in truths for s in t.surfaces}
    assert len(kinds) >= 3
