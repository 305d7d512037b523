"""Scanning one named object held in the ``basic`` table scene, with the truth to judge it.

Benchmarks and tests of Module 1 and Module 2 need the same thing: a fresh trial scene holding a
given object, a Module-1 scan of it, and (judge side) the object's true pose in the tool frame at
the end of the scan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.config import load_suite
from placebench.evaluation.trial_world import build_trial_world
from placebench.geometry.pose import Pose
from placebench.perception.multiview import MultiviewConfig, MultiviewModeller, ScanResult
from placebench.robot.capture_log import CaptureLog
from placebench.robot.depth_render import DepthBackend
from placebench.robot.driver import RobotDriver
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import HELD_BODY, TrialScene


@dataclass(frozen=True)
class HeldObjectScan:
    """A scan and its ground truth.

    Attributes:
        scene: The generated trial scene.
        driver: The robot after the scan.
        result: The scan.
        object_in_tool: True pose of the object in the tool frame after the scan.
        point_labels: Geom behind each model point, shape (N,) (from the judge's capture log).
        object_geoms: Geom ids of the held object.
    """

    scene: TrialScene
    driver: RobotDriver
    result: ScanResult
    object_in_tool: Pose
    point_labels: NDArray[np.int32]
    object_geoms: tuple[int, ...]


def scan_held_object(
    name: str,
    trial: int,
    rng: np.random.Generator,
    master_seed: int = 0,
    config: MultiviewConfig | None = None,
    depth: DepthBackend | None = None,
) -> HeldObjectScan:
    """Generates the ``basic`` trial holding ``name`` and scans it (Module 1 ``multiview``).

    ``depth`` forces the head Kinect's backend (default: the suite's, ``auto``).

    Raises:
        SceneGenerationError: If the scene cannot be generated.
        ObjectModelError: If the scan fails (e.g. the object slips out).
    """
    cfg = load_suite("basic", ["objects.set='named'", f"objects.names=['{name}']"])
    scene = generate_scene(cfg, trial, master_seed)
    log = CaptureLog()
    world = build_trial_world(scene, cfg.robot.grasp_mode, log=log, depth=depth or cfg.sensors.depth)
    result = MultiviewModeller(config).run(world.robot, world.side, rng)
    labels = log.labels_in_tool(world.side, result.model.points)
    m = scene.model
    geoms = tuple(g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body(HELD_BODY).id)
    return HeldObjectScan(scene, world.driver, result, world.object_in_tool(), labels, geoms)
