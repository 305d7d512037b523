"""The Gymnasium environments, their shared core with dm_env, and demonstrations (issue: learning).

Success paths: demonstrations recorded from the pipeline's successful trials, replayed in
``placebench/Place-v0`` and in the ``dm_env`` environment, end with reward 1 and the recorded final
object pose (within 1 cm; the replay is exact to a fraction of a millimetre); the decision
environment's thesis action reproduces the runner's verdict of the same trial.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import h5py
import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env

import placebench.env  # noqa: F401  (registers the environments)
from placebench.config import load_suite
from placebench.env.actions import ActionMode
from placebench.env.baselines import PoseBandit, thesis_action
from placebench.env.demonstrations import write_demos
from placebench.env.placing_env import PlacingEnv
from placebench.env.steering import pose_features
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import ArtifactPolicy, TrialSpec

#: Trials of ``basic`` (seed 0) recorded as demonstrations: 0 and 1 are placed, 5 is not (the
#: first failure of seed 0 since the arm's moves are ramped: a tuna can that rolls after release).
DEMO_TRIALS = (0, 1, 5)


@pytest.fixture(scope="module")
def demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("demos") / "basic.hdf5"
    assert write_demos(load_suite("basic"), DEMO_TRIALS, path) == 2
    return path


def _replay(env: gym.Env, group: h5py.Group) -> tuple[float, dict]:
    obs, info = env.reset(seed=int(group.attrs["trial"]))
    assert np.array_equal(obs["joint_positions"], group["obs/joint_positions"][0])
    for action in group["actions"][:]:
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert terminated
    return float(reward), info


def test_the_demonstrations_file_is_robomimics_layout_and_replays_to_the_final_pose(demos: Path) -> None:
    env = gym.make("placebench/Place-v0", suite="basic", control_period=0.01, image_size=(0, 0))
    with h5py.File(demos, "r") as f:
        data = f["data"]
        assert data.attrs["suite"] == "basic"
        assert data.attrs["master_seed"] == 0
        assert "git_revision" in data.attrs
        assert "mujoco_version" in data.attrs
        assert '"env_name": "placebench/Place-v0"' in data.attrs["env_args"]
        assert sorted(data) == ["demo_0", "demo_1"]
        assert [int(data[d].attrs["trial"]) for d in ("demo_0", "demo_1")] == [0, 1]
        assert data.attrs["total"] == sum(data[d].attrs["num_samples"] for d in data)
        for name in data:
            g = data[name]
            k = int(g.attrs["num_samples"])
            assert g["actions"].shape == (k, 14)
            assert set(g["obs"]) == {
                "joint_positions",
                "joint_velocities",
                "gripper_gap",
                "pad_forces",
                "base_pose",
            }
            assert all(g[f"obs/{key}"].shape[0] == k for key in g["obs"])
            assert g["rewards"][-1] == 1.0
            assert g["rewards"][:-1].sum() == 0.0
            assert g["dones"][-1] == 1
            reward, info = _replay(env, g)
            assert reward == 1.0
            error = np.linalg.norm(info["final_object_pose"][:3] - g.attrs["final_object_pose"][:3])
            assert error < 0.01, (name, error)


def test_the_dm_env_environment_replays_a_demonstration_to_success(demos: Path) -> None:
    env = PlacingEnv("basic", control_period=0.01, image_size=(0, 0), action_mode=ActionMode.JOINT_TARGETS)
    with h5py.File(demos, "r") as f:
        g = f["data/demo_0"]
        assert int(g.attrs["trial"]) == 0
        step = env.reset()
        for action in g["actions"][:]:
            step = env.step(action)
            if step.last():
                break
    assert step.last()
    assert step.reward == 1.0
    assert env.verdict is not None
    assert env.verdict.success


def test_the_intended_pose_is_the_judges(demos: Path, tmp_path: Path) -> None:
    """The episode's intended pose (tool at release x object in tool) against the runner's row."""
    options = RunOptions("basic", tmp_path / "run", trials=1, workers=1, record=ArtifactPolicy.NONE)
    row = run_suite(options).table.iloc[0]
    env = gym.make("placebench/Place-v0", suite="basic", control_period=0.01, image_size=(0, 0))
    with h5py.File(demos, "r") as f:
        _replay(env, f["data/demo_0"])
    episode = env.unwrapped.episode
    intended = episode._intended
    assert intended is not None
    verdict = episode.verdict
    assert verdict is not None
    # The judge's rotation is the angle between the intended and the final pose, as composed here.
    relative = intended.rotation.T @ verdict.final.rotation
    angle = np.degrees(np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0)))
    assert angle == pytest.approx(np.degrees(verdict.rotation), abs=1e-6)
    # The runner composes the planned release pose with the object's pose in the tool after the
    # scan; the episode, the reached pose with the one at the start: the same frames, a few
    # degrees apart (the object settles in the grip during the scan: 3.5 deg in this trial since
    # the arm servos are damped, 2-3 before), and the same verdict.
    q = np.array([row[f"intended_quat_{a}"] for a in "wxyz"])
    assert abs(float(np.dot(q, intended.quaternion))) > np.cos(np.radians(4.0) / 2)
    assert abs(np.degrees(verdict.rotation) - row["rotation_deg"]) < 2.0
    assert verdict.success == bool(row["placing"])


def test_place_env_passes_gymnasiums_checker_and_renders() -> None:
    env = gym.make("placebench/Place-v0", suite="basic", image_size=(40, 30), render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=2)
    assert info["trial"] == 2
    assert obs["depth"].shape == (30, 40)
    assert obs["pad_forces"].min() > 0  # holding the object
    frame = env.render()
    assert frame.shape == (360, 480, 3)
    assert frame.std() > 5


def test_reset_seed_is_the_trial_and_is_deterministic() -> None:
    env = gym.make("placebench/Place-v0", suite="basic", image_size=(20, 15))
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    c, info = env.reset()
    assert info["trial"] == 4  # the next trial
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert not np.array_equal(a["joint_positions"], c["joint_positions"])
    hold = env.unwrapped.episode.hold_action()
    for _ in range(3):
        obs, reward, terminated, _truncated, _ = env.step(hold)
    assert not terminated
    assert reward == 0.0
    assert obs["pad_forces"].min() > 0


def test_ee_pose_actions_are_solved_by_ik() -> None:
    env = gym.make("placebench/Place-v0", suite="basic", image_size=(0, 0), action_mode="ee_pose")
    env.reset(seed=0)
    episode = env.unwrapped.episode
    arm = episode.driver.arm(episode.side)
    tool = arm.tool_pose()
    from scipy.spatial.transform import Rotation

    target = tool.position + np.array([0.0, 0.0, 0.05])  # 5 cm up, same orientation
    rotvec = Rotation.from_matrix(tool.rotation).as_rotvec()
    t = episode.targets
    action = np.array([*target, *rotvec, t.torso, *t.head, t.base.x, t.base.y, t.base.yaw, -1.0])
    for _ in range(15):
        env.step(action)
    reached = arm.tool_pose().position
    assert np.linalg.norm(reached - target) < 0.01


def test_place_env_runs_vectorized() -> None:
    # "forkserver" (or "spawn"): this process has made OpenGL contexts, which a forked child must
    # not inherit (it would hang in its first render).
    envs = gym.vector.AsyncVectorEnv(
        [
            lambda: gym.make(
                "placebench.env:placebench/Place-v0",
                suite="basic",
                image_size=(20, 15),
                action_mode="joint_deltas",
            )
            for _ in range(2)
        ],
        context="forkserver",
    )
    try:
        obs, infos = envs.reset(seed=[0, 1])
        assert obs["depth"].shape == (2, 15, 20)
        assert list(infos["trial"]) == [0, 1]
        obs, _rewards, terminated, _truncated, _ = envs.step(np.zeros((2, 14)))
        assert obs["joint_positions"].shape[0] == 2
        assert not terminated.any()
    finally:
        envs.close()


def test_the_decision_environments_thesis_action_is_the_runners_verdict() -> None:
    suite = load_suite("basic")
    # Trial 0 is placed; trial 5 is released and rolls (unstable_after_release: a tuna can; trial 7,
    # a chips can, rolled too until the gripper stopped overshooting as it opened).
    rows = {t: run_trial(TrialSpec(suite, t, suite.seed)).row for t in (0, 5)}  # what a worker runs
    table = pd.DataFrame.from_dict(rows, orient="index")
    assert table["placing"].tolist() == [True, False]
    env = gym.make("placebench/PlaceDecision-v0", suite="basic")
    for trial in (0, 5):
        obs, info = env.reset(seed=trial)
        assert info["ready"]
        assert env.observation_space.contains(obs)
        assert env.action_space.contains(thesis_action())
        assert obs["pose_mask"].sum() >= 1
        assert obs["site_mask"].sum() >= 1
        assert 0 < obs["free_space"].mean() < 1
        _, reward, terminated, _, info = env.step(thesis_action())
        assert terminated
        assert reward == float(table.loc[trial, "placing"])
        assert info["failure"] == table.loc[trial, "failure_reason"]
        assert info["rotation_deg"] == pytest.approx(table.loc[trial, "rotation_deg"], abs=1e-6)


@pytest.mark.slow  # several resets, each Modules 0-4 (1-3 min); the test above checks reset and step
def test_the_decision_environment_passes_gymnasiums_checker() -> None:
    check_env(gym.make("placebench/PlaceDecision-v0", suite="basic").unwrapped, skip_render_check=True)


def test_the_pose_bandit_learns_which_features_succeed() -> None:
    rng = np.random.default_rng(0)
    features = rng.normal(size=(200, 8))
    rewards = (features[:, 7] > 0).astype(float)  # success iff the margin is positive
    bandit = PoseBandit().fit(features, rewards)
    poses = np.zeros((4, 8))
    poses[:, 7] = [-1.0, 2.0, 0.5, 0.0]
    assert bandit.act({"poses": poses, "pose_mask": np.array([1, 1, 1, 0])})[0] == 1
    assert bandit.act({"poses": poses, "pose_mask": np.array([1, 0, 0, 0])})[0] == 0


def test_pose_features_of_a_unit_square_support() -> None:
    from placebench.geometry.pose import Pose
    from placebench.stable_pose.stable_pose import StablePose

    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    pose = StablePose(
        np.array([0.0, 0.0, 1.0]), 0.0, square, np.array([0.5, 0.25, 0.3]), 2.0, Pose.from_arrays(np.zeros(3))
    )
    f = pose_features(pose)
    assert f[3] == 2.0  # score
    assert f[4] == pytest.approx(1.0)  # area
    assert f[5] == 4
    assert f[6] == pytest.approx(0.3)  # centre of mass height
    assert f[7] == pytest.approx(0.25)  # nearest edge: y = 0


def test_the_modelled_objects_cloud_is_observed_in_the_tool_frame() -> None:
    env = gym.make("placebench/Place-v0", suite="basic", image_size=(0, 0), cloud_points=64)
    obs, _ = env.reset(seed=0)
    cloud = obs["object_cloud"]
    assert cloud.shape == (64, 3)
    assert env.observation_space["object_cloud"].contains(cloud)
    assert 0.02 < float(np.linalg.norm(cloud.mean(axis=0))) < 0.3  # around the fingers, in the tool frame


def test_the_episodes_judge_follows_a_hand_over() -> None:
    from types import SimpleNamespace

    from placebench.env.trial_judge import JudgeNotes
    from placebench.outcomes import Stage
    from placebench.placing.regrasp import Regrasp
    from placebench.robot.names import Side

    asked: list[Side] = []
    world = SimpleNamespace(side=Side.RIGHT, object_in_tool=lambda side: asked.append(side))
    notes = JudgeNotes(world)  # type: ignore[arg-type]
    notes(Stage.MODEL_OBJECT, None)
    notes(Stage.REGRASP, Regrasp(Side.LEFT, np.zeros(7), True))
    notes(Stage.MODEL_OBJECT, None)  # the scan in the new gripper
    assert asked == [Side.RIGHT, Side.LEFT]
