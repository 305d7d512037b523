"""The placing task as a ``dm_env`` environment, scored by the benchmark's judge.

The same core as the Gymnasium environment (:class:`~placebench.env.episode.Episode`: one world
builder, one judge, the action modes of :mod:`placebench.env.actions`). Each episode is one trial
of a suite; the observation is what the robot senses, never the scene's ground truth; the episode
ends when the gripper opens (the judge lets the object settle and gives reward 1 for a placing
success, 0 otherwise), or when the time limit passes (reward 0, a truncation with discount 1).
The default action mode is ``joint_deltas`` (14 values: arm, torso, head, base in its own frame,
gripper; see :mod:`placebench.env.actions`).
"""

from __future__ import annotations

from typing import Any

import dm_env
import numpy as np
from dm_env import specs

from placebench.config import SuiteConfig, load_suite
from placebench.env.actions import ActionMode
from placebench.env.episode import Episode, EpisodeConfig
from placebench.evaluation.placing_judge import PlacingVerdict


class PlacingEnv(dm_env.Environment):
    """Placing trials of a suite as episodes.

    Args:
        suite: Suite name or a resolved suite.
        master_seed: The run's master seed (episodes use its trials).
        first_trial: Trial index of the first episode; each reset moves to the next.
        control_period: Simulated seconds per step.
        time_limit: Simulated seconds per episode before truncation.
        image_size: Depth image ``(width, height)``, pixels.
        action_mode: The action space (default ``joint_deltas``).
    """

    def __init__(
        self,
        suite: str | SuiteConfig = "basic",
        master_seed: int = 0,
        first_trial: int = 0,
        control_period: float = 0.1,
        time_limit: float = 120.0,
        image_size: tuple[int, int] = (160, 120),
        action_mode: str | ActionMode = ActionMode.JOINT_DELTAS,
    ) -> None:
        self.suite = load_suite(suite) if isinstance(suite, str) else suite
        self.master_seed = master_seed
        self.config = EpisodeConfig(control_period, time_limit, image_size, ActionMode.parse(action_mode))
        self._next_trial = first_trial
        self.trial = first_trial
        self._episode = Episode(self.suite, master_seed, first_trial, self.config)
        self._fresh = True
        self._done = True

    @property
    def verdict(self) -> PlacingVerdict | None:
        """The judge's verdict of the last episode (None before its release)."""
        return self._episode.verdict

    def observation_spec(self) -> dict[str, specs.Array]:
        """Depth image, joint positions/velocities, gripper gap, pad forces and odometry."""
        spec = {k: specs.Array(v.shape, v.dtype, k) for k, v in self._episode.observe().items()}
        return spec

    def action_spec(self) -> specs.BoundedArray:
        """See :mod:`placebench.env.actions`."""
        b = self._episode.bounds
        return specs.BoundedArray(b.low.shape, np.float64, b.low, b.high, "action")

    def reward_spec(self) -> specs.Array:
        """1 for a placing success at the end of the episode, else 0."""
        return specs.Array((), np.float64, "reward")

    def reset(self) -> dm_env.TimeStep:
        """Starts the next trial."""
        if not (self._fresh and self._episode.trial == self._next_trial):
            self._episode = Episode(self.suite, self.master_seed, self._next_trial, self.config)
        self._fresh = False
        self.trial = self._next_trial
        self._next_trial += 1
        self._done = False
        return dm_env.restart(self._episode.observe())

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        """Applies one action for a control period."""
        if self._done:
            return self.reset()
        verdict = self._episode.step(np.asarray(action, dtype=float))
        obs: dict[str, Any] = self._episode.observe()
        if verdict is not None:
            self._done = True
            return dm_env.termination(1.0 if verdict.success else 0.0, obs)
        if self._episode.truncated:
            self._done = True
            return dm_env.truncation(0.0, obs)
        return dm_env.transition(0.0, obs)
