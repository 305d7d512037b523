"""A trial's world as the runner builds it, and the judge's notes while the pipeline runs.

Shared by the episode (:mod:`placebench.env.episode`), the decision environment and the
demonstrations, so each builds the same world from the same streams and judges a release the way
the runner does (:mod:`placebench.runner.stage_metrics`): the intended pose is the planned release
pose composed with the object's true pose in the tool after the scan, and the surface is the true
one the found surface matched.
"""

from __future__ import annotations

from typing import Any

from placebench.config import SuiteConfig
from placebench.evaluation.placing_judge import PlacingVerdict, judge_placing
from placebench.evaluation.surface_metrics import judge_surface
from placebench.evaluation.trial_world import TrialWorld, build_trial_world
from placebench.geometry.pose import Pose
from placebench.outcomes import Stage
from placebench.placing.placer import PlaceResult
from placebench.scene.scene_builder import generate_scene
from placebench.seeding import Stream, stream_seed


def trial_world(suite: SuiteConfig, master_seed: int, trial: int) -> TrialWorld:
    """Trial ``trial``'s world: its scene from its seed, its sensor stream, the suite's depth backend."""
    scene = generate_scene(suite, trial, master_seed)
    sensors = stream_seed(master_seed, suite.name, trial, Stream.SENSORS)
    return build_trial_world(scene, suite.robot.grasp_mode, sensors, depth=suite.sensors.depth)


class JudgeNotes:
    """The pipeline's observer on the judge's side (it reads the truth; no stage sees it).

    Args:
        world: The trial's world.
    """

    def __init__(self, world: TrialWorld) -> None:
        self._world = world
        #: The object's true pose in the tool frame when it was modelled (None before).
        self.object_in_tool: Pose | None = None
        #: The true surface the found one matched (None: none, or not searched yet).
        self.surface_body: str | None = None
        #: The gripper holding the object (it changes where a regrasper hands it over).
        self.side = world.side

    def __call__(self, stage: Stage, product: Any) -> None:
        """Notes what the judge needs as a stage succeeds (``Pipeline.run``'s observer)."""
        if stage is Stage.MODEL_OBJECT:
            self.object_in_tool = self._world.object_in_tool(self.side)
        elif stage is Stage.REGRASP:
            self.side = product.side
        elif stage is Stage.FIND_SURFACE:
            self.surface_body = judge_surface(product.surface, self._world.scene.truth).matched

    def verdict(self, place: PlaceResult | None) -> PlacingVerdict | None:
        """The placing verdict of a release (None when nothing was released or modelled)."""
        if (
            place is None
            or not place.released
            or place.tool_pose is None
            or place.release_time is None
            or self.object_in_tool is None
        ):
            return None
        w = self._world
        w.monitor.watch_collisions = False  # the motions are over; the object settles
        intended = place.tool_pose @ self.object_in_tool
        return judge_placing(w.sim, w.scene.truth, w.monitor, place.release_time, intended, self.surface_body)
