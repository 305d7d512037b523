"""``placebench/Place-v0``: the placing task as a Gymnasium environment.

``gymnasium.make("placebench/Place-v0", suite="basic")`` (registered through the
``gymnasium.envs`` entry point, so importing placebench is not needed). Each episode is one trial
of the suite (:class:`~placebench.env.episode.Episode`): ``reset(seed=k)`` plays trial ``k`` of the
suite under ``master_seed`` (the same scene, sensor noise and judge as trial ``k`` of
``placebench run --suite SUITE --seed MASTER_SEED``); ``reset()`` without a seed plays the next
trial; ``options={"trial": k}`` names one directly. The observation is a ``Dict`` of what the robot
senses; the action space is chosen with ``action_mode`` (:mod:`placebench.env.actions`). The
reward is 1 when the episode ends with the object placed (the benchmark's placing verdict), else
0; the episode terminates when the gripper opens and is truncated at ``time_limit`` simulated
seconds. ``info`` holds the trial and, at the end, the verdict's facts.

Vectorized: ``gymnasium.vector.AsyncVectorEnv([lambda: gymnasium.make("placebench.env:placebench/
Place-v0"), ...], context="forkserver")``: the depth image is rendered with OpenGL where it exists,
and a forked worker must not inherit its parent's OpenGL contexts.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from placebench.config import SuiteConfig, load_suite
from placebench.env.actions import ActionMode
from placebench.env.episode import Episode, EpisodeConfig
from placebench.env.rendering import EpisodeRenderer
from placebench.evaluation.placing_judge import PlacingVerdict

#: Upper bound of the depth image, m (beyond the Kinect's range; no return is 0).
MAX_DEPTH = 20.0


class PlaceEnv(gym.Env[dict[str, Any], NDArray[np.float64]]):
    """See the module docstring.

    Args:
        suite: Suite name (``tasks/``) or a resolved suite.
        master_seed: Master seed of the episodes' trials (default: the suite's).
        action_mode: ``joint_targets`` (default), ``joint_deltas`` or ``ee_pose``.
        control_period: Simulated seconds per step.
        time_limit: Simulated seconds per episode.
        image_size: Depth image ``(width, height)`` ((0, 0): none).
        cloud_points: Points of the modelled object's cloud (0: none; the scan runs at reset).
        render_mode: ``"rgb_array"``, ``"human"`` or None.
        render_size: ``(width, height)`` of rendered frames.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}  # noqa: RUF012 (Gymnasium's)

    def __init__(
        self,
        suite: str | SuiteConfig = "basic",
        master_seed: int | None = None,
        action_mode: str | ActionMode = ActionMode.JOINT_TARGETS,
        control_period: float = 0.1,
        time_limit: float = 120.0,
        image_size: tuple[int, int] = (160, 120),
        cloud_points: int = 0,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 360),
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r}: valid are {self.metadata['render_modes']} or None"
            )
        self.suite = load_suite(suite) if isinstance(suite, str) else suite
        self.master_seed = self.suite.seed if master_seed is None else master_seed
        self.config = EpisodeConfig(
            control_period,
            time_limit,
            (int(image_size[0]), int(image_size[1])),
            ActionMode.parse(action_mode),
            cloud_points,
        )
        self.render_mode = render_mode
        self._render_size = render_size
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / control_period))}
        self._next_trial = 0
        self.episode: Episode | None = None
        self._renderer: EpisodeRenderer | None = None
        # The spaces come from the first trial's robot (the same PR2 in every trial).
        probe = Episode(self.suite, self.master_seed, 0, self.config)
        self.action_space = spaces.Box(probe.bounds.low, probe.bounds.high, dtype=np.float64)
        self.observation_space = _observation_space(probe)
        self._probe: Episode | None = probe

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
        """Starts an episode: trial ``seed`` (or ``options["trial"]``, or the next one)."""
        super().reset(seed=seed)
        trial = (options or {}).get("trial", seed if seed is not None else self._next_trial)
        if not isinstance(trial, int | np.integer) or trial < 0:
            raise ValueError(f"the trial must be an integer >= 0, got {trial!r}")
        self._next_trial = int(trial) + 1
        probe, self._probe = self._probe, None
        if probe is not None and probe.trial == trial:  # the spaces' episode, never observed: reused
            self.episode = probe
        else:
            self.episode = Episode(self.suite, self.master_seed, int(trial), self.config)
        assert self.episode is not None
        if self._renderer is not None:
            self._renderer.bind(self.episode)
        return self.episode.observe(), self._info(None)

    def step(
        self, action: NDArray[np.float64]
    ) -> tuple[dict[str, NDArray[Any]], float, bool, bool, dict[str, Any]]:
        """One control period: the action's targets, then the judge if the gripper opened."""
        if self.episode is None:
            raise RuntimeError("call reset() before step()")
        verdict = self.episode.step(np.asarray(action, dtype=np.float64))
        terminated = verdict is not None
        reward = 1.0 if verdict is not None and verdict.success else 0.0
        obs = self.episode.observe()
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, self.episode.truncated, self._info(verdict)

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame (``rgb_array``), or the viewer's window brought up to date (``human``)."""
        if self.render_mode is None or self.episode is None:
            return None
        if self._renderer is None:
            self._renderer = EpisodeRenderer(
                self.episode, self._render_size, human=self.render_mode == "human"
            )
        return self._renderer.render()

    def close(self) -> None:
        """Frees the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _info(self, verdict: PlacingVerdict | None) -> dict[str, Any]:
        assert self.episode is not None
        info: dict[str, Any] = {"trial": self.episode.trial, "sim_time": self.episode.sim.time}
        if verdict is not None:
            info.update(
                success=verdict.success,
                failure=verdict.failure.value if verdict.failure else "",
                rotation_deg=float(np.degrees(verdict.rotation)),
                final_object_pose=np.concatenate([verdict.final.position, verdict.final.quaternion]),
            )
        return info


def _observation_space(episode: Episode) -> spaces.Dict:
    j = episode.joint_count
    inf = np.inf
    parts: dict[str, spaces.Space[Any]] = {
        "joint_positions": spaces.Box(-inf, inf, (j,), np.float64),
        "joint_velocities": spaces.Box(-inf, inf, (j,), np.float64),
        "gripper_gap": spaces.Box(-inf, inf, (1,), np.float64),
        "pad_forces": spaces.Box(-inf, inf, (2,), np.float64),
        "base_pose": spaces.Box(-inf, inf, (3,), np.float64),
    }
    w, h = episode.config.image_size
    if w and h:
        parts["depth"] = spaces.Box(0.0, MAX_DEPTH, (h, w), np.float32)
    if episode.config.cloud_points:
        parts["object_cloud"] = spaces.Box(-inf, inf, (episode.config.cloud_points, 3), np.float32)
    return spaces.Dict(parts)
