"""The dm_env view of the placing task: robot-only observations, episodes judged at release."""

from __future__ import annotations

import dm_env
import numpy as np

from placebench.env.placing_env import PlacingEnv
from placebench.outcomes import FailureReason


def test_an_episode_observes_the_robot_and_ends_with_the_verdict() -> None:
    env = PlacingEnv("basic", image_size=(40, 30))
    spec = env.observation_spec()
    assert set(spec) == {
        "depth",
        "joint_positions",
        "joint_velocities",
        "gripper_gap",
        "pad_forces",
        "base_pose",
    }
    first = env.reset()
    assert first.first()
    for key, array in spec.items():
        array.validate(np.asarray(first.observation[key], dtype=array.dtype))
    assert first.observation["pad_forces"].min() > 0  # holding the object
    action = np.zeros(env.action_spec().shape)
    action[8:10] = [0.0, 0.2]  # look further down
    step = env.step(action)
    assert step.step_type == dm_env.StepType.MID
    assert step.reward == 0.0
    action[8:10] = 0.0
    action[13] = 1.0  # let go here, far from the table: it falls to the floor
    last = env.step(action)
    action[13] = 0.0
    for _ in range(200):  # holding still: the episode ends 10 s after the release
        if last.last():
            break
        assert env.verdict is None
        last = env.step(action)
    assert last.last()
    assert last.discount == 0.0
    assert last.reward == 0.0
    assert env.verdict is not None
    assert env.verdict.failure is FailureReason.FELL_OFF
    assert env.step(np.zeros(14)).first()  # the next episode: the next trial
    assert env.trial == 1


def test_the_time_limit_truncates() -> None:
    env = PlacingEnv("basic", image_size=(20, 15), time_limit=0.25)
    env.reset()
    steps = [env.step(np.zeros(14)) for _ in range(3)]
    assert steps[-1].last()
    assert steps[-1].discount == 1.0  # a truncation, not a termination
