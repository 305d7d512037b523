"""``placebench/PlaceDecision-v0``: the pipeline's placing decisions as a one-step environment.

``reset(seed=k)`` runs trial ``k``'s Modules 0-4 with the thesis's plug-ins (scan, stable poses,
surface search, approach). The observation is what the robot then knows: its candidate stable
poses (up to :data:`POSES`; :func:`~placebench.env.steering.pose_features`: the support normal in
the tool frame, the algorithm's score, support area, support vertices, the centre of mass's height
above the support and its margin inside the support polygon), the
surface's free-space map around the surface's centre (:data:`MAP` cells, 1 free, 0 not), and
candidate sites (up to :data:`SITES`, from the site selection ``sites``; position relative to the
surface's centre, distance from the shoulder, the selection's score) with masks of which entries
are real. The action ``(pose, site, roll)`` (``MultiDiscrete``) says what the thesis's placer tries
first: the pose of that rank, the site of that index (site 0: the selection's own first site
once the placer has looked at the surface again, which the observation shows as seen before that
look), and roll 0 (the placer's own order) or one of its 10 roll angles; the placer falls back to
its own order after it, so ``(0, 0, 0)`` is the thesis's program exactly (with
``sites="clearance"``, the clearance-aware one). The robot executes it; the reward is the judge's
placing verdict (1 placed, 0 not); the episode ends there.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from placebench.config import SuiteConfig, load_suite
from placebench.env.steering import (
    POSE_FEATURES,
    SteeredSites,
    free_space_image,
    pose_features,
    site_features,
)
from placebench.env.trial_judge import JudgeNotes, trial_world
from placebench.evaluation.trial_world import TrialWorld
from placebench.geometry.footprint import roll_angles
from placebench.motion.planning_world import PlanningWorld
from placebench.outcomes import Stage
from placebench.pipeline.catalog import SITE
from placebench.pipeline.pipeline import Pipeline, PipelineResult
from placebench.placing.thesis_placer import ThesisPlacer
from placebench.seeding import Stream, child_rng, stream_seed

#: Candidate stable poses observed, sites offered, free-space map cells per side.
POSES, SITES, MAP = 4, 8, 48
#: Side of the free-space map's square, metres.
MAP_SIZE = 1.6


class PlaceDecisionEnv(gym.Env[dict[str, Any], NDArray[np.int64]]):
    """See the module docstring.

    Args:
        suite: Suite name or a resolved suite.
        master_seed: Master seed of the trials (default: the suite's).
        sites: The site selection whose candidates are offered (``any-reachable``: the thesis's).
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(
        self, suite: str | SuiteConfig = "basic", master_seed: int | None = None, sites: str = "any-reachable"
    ) -> None:
        self.suite = load_suite(suite) if isinstance(suite, str) else suite
        self.master_seed = self.suite.seed if master_seed is None else master_seed
        self.sites = SITE.create(sites)
        self.action_space = spaces.MultiDiscrete([POSES, SITES, len(roll_angles()) + 1])
        inf = np.inf
        self._spaces = spaces.Dict(
            {
                "poses": spaces.Box(-inf, inf, (POSES, POSE_FEATURES), np.float64),
                "pose_mask": spaces.MultiBinary(POSES),
                "sites": spaces.Box(-inf, inf, (SITES, 4), np.float64),
                "site_mask": spaces.MultiBinary(SITES),
                "free_space": spaces.Box(0.0, 1.0, (MAP, MAP), np.float32),
            }
        )
        self.observation_space = self._spaces
        self._next_trial = 0
        self._state: dict[str, Any] | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
        """Runs trial ``seed``'s (or ``options["trial"]``'s, or the next one's) Modules 0-4."""
        super().reset(seed=seed)
        trial = int((options or {}).get("trial", seed if seed is not None else self._next_trial))
        self._next_trial = trial + 1
        world = trial_world(self.suite, self.master_seed, trial)
        notes = JudgeNotes(world)
        pipeline_seed = stream_seed(self.master_seed, self.suite.name, trial, Stream.PIPELINE)
        result = Pipeline().run(world.robot, world.side, pipeline_seed, notes, stop_before=Stage.PLACE)
        self._state = {
            "trial": trial,
            "world": world,
            "result": result,
            "notes": notes,
            "seed": pipeline_seed,
        }
        obs, self._offered = self._observe(world, result)
        info: dict[str, Any] = {"trial": trial, "ready": result.failed is None and result.context is not None}
        if result.failed is not None:
            info["failed_stage"] = result.failed.stage.value
        return obs, info

    def _observe(
        self, world: TrialWorld, result: PipelineResult
    ) -> tuple[dict[str, NDArray[Any]], list[NDArray[np.float64]]]:
        poses = np.zeros((POSES, POSE_FEATURES))
        pose_mask = np.zeros(POSES, np.int8)
        for i, p in enumerate(result.poses[:POSES]):
            poses[i] = pose_features(p)
            pose_mask[i] = 1
        sites = np.zeros((SITES, 4))
        site_mask = np.zeros(SITES, np.int8)
        offered: list[NDArray[np.float64]] = []
        image = np.zeros((MAP, MAP), np.float32)
        surface = result.place_surface
        if surface is not None and result.pose is not None and result.scan is not None:
            shoulder = PlanningWorld(world.robot.joint_states(), world.side).shoulder_position(
                world.robot.arm(world.side).joint_positions()
            )
            candidates = self.sites.select(surface, result.pose, result.scan.model, shoulder)[:SITES]
            for i, site in enumerate(candidates):
                sites[i] = site_features(site, surface, shoulder)
                site_mask[i] = 1
                offered.append(site.position.copy())
            image = free_space_image(surface, MAP, MAP_SIZE)
        return {
            "poses": poses,
            "pose_mask": pose_mask,
            "sites": sites,
            "site_mask": site_mask,
            "free_space": image,
        }, offered

    def step(
        self, action: NDArray[np.int64]
    ) -> tuple[dict[str, NDArray[Any]], float, bool, bool, dict[str, Any]]:
        """Places with the thesis's placer, trying ``(pose, site, roll)`` first; judges it."""
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        state, self._state = self._state, None
        world: TrialWorld = state["world"]
        result: PipelineResult = state["result"]
        empty = {k: np.zeros(s.shape or (), s.dtype) for k, s in self._spaces.spaces.items()}
        info: dict[str, Any] = {"trial": state["trial"], "success": False}
        notes: JudgeNotes = state["notes"]
        surface = result.place_surface
        if (
            result.failed is not None
            or surface is None
            or result.context is None
            or result.scan is None
            or notes.object_in_tool is None
        ):
            info["failure"] = (
                result.failed.failure.value if result.failed and result.failed.failure else "not_ready"
            )
            return empty, 0.0, True, False, info
        pose_i, site_i, roll_i = (int(v) for v in np.asarray(action).reshape(3))
        pose_i = min(pose_i, len(result.poses) - 1)
        order = [result.poses[pose_i], *(p for k, p in enumerate(result.poses) if k != pose_i)]
        # Site 0 is the selection's own first site after the placer has looked at the surface
        # again (the observation shows it as seen before that look, which can move it); naming
        # the observed position instead would make (0, 0, 0) differ from the runner's trial.
        first = self._offered[site_i] if 0 < site_i < len(self._offered) else None
        roll = None if roll_i == 0 else roll_angles()[roll_i - 1]
        placer = ThesisPlacer(site=SteeredSites(self.sites, first, roll))
        place_rng = child_rng(state["seed"], Stage.PLACE.value)
        placed = placer.run(
            world.robot, result.context, surface, order[0], result.scan.model, place_rng, tuple(order[1:])
        )
        verdict = notes.verdict(placed)
        if verdict is None:
            info["failure"] = placed.failure.value if placed.failure else "not_released"
            return empty, 0.0, True, False, info
        info.update(
            success=verdict.success,
            failure=verdict.failure.value if verdict.failure else "",
            rotation_deg=float(np.degrees(verdict.rotation)),
        )
        return empty, float(verdict.success), True, False, info
