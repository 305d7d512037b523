"""Modules 3 and 4: finding placement surfaces and approaching them (scenario tests)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.config import load_suite
from placebench.evaluation.surface_metrics import centroid_reach, judge_surface
from placebench.geometry.footprint import Footprint
from placebench.geometry.pose import PlanarPose
from placebench.motion.approach import APPROACH, approach_goal
from placebench.perception.surface import FIND_SURFACE, RansacSurfaceFinder, SurfaceNotFoundError
from placebench.pipeline.robot_interface import RobotInterface
from placebench.robot.driver import RobotDriver
from placebench.scene.scene_builder import START_KEYFRAME, generate_scene
from placebench.sim.simulation import Simulation

FOOTPRINT = Footprint.disk(0.01)  # 100 cm^2


def search(overrides: list[str], trial: int, start: PlanarPose | None = None):
    cfg = load_suite("basic", ["objects.set='named'", "objects.names=['wood_cube']", *overrides])
    scene = generate_scene(cfg, trial)
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    driver = RobotDriver(sim)
    if start is not None:
        driver.base.go_to(start)
    finder = RansacSurfaceFinder()
    robot = RobotInterface(sim, driver)
    try:
        found = finder.run(robot, FOOTPRINT, np.random.default_rng(trial))
    except SurfaceNotFoundError:
        found = None
    return scene, robot, finder, found


@pytest.mark.parametrize(
    ("distance", "bearing", "trial"),
    [(1.3, 0.0, 0), (2.4, 0.9, 1), (3.3, -0.5, 2), (2.0, 2.8, 3)],  # the last one is behind
)
def test_a_table_is_found_at_any_position(distance: float, bearing: float, trial: int) -> None:
    scene, _, _, found = search(
        [f"surfaces.distance=[{distance}, {distance}]", f"surfaces.bearing=[{bearing}, {bearing}]"], trial
    )
    verdict = judge_surface(found, scene.truth)
    assert verdict.success, (found and found.height, [s.height for s in scene.truth.surfaces])
    assert verdict.matched == scene.truth.surfaces[0].body


@pytest.mark.parametrize("trial", [0, 1])
@pytest.mark.parametrize("kind", ["shelf", "cabinet", "drum"])
def test_other_surfaces_are_found(kind: str, trial: int) -> None:
    scene, _, _, found = search([f"surfaces.kinds=['{kind}']", "surfaces.distance=[1.5, 2.2]"], trial)
    assert judge_surface(found, scene.truth).success


@pytest.mark.parametrize("trial", [0, 1])
@pytest.mark.parametrize("kind", ["ramp", "cone", "signage_drum"])
def test_non_surfaces_are_rejected(kind: str, trial: int) -> None:
    scene, _, _, found = search(
        [
            "surfaces.count=[0, 0]",
            f"surfaces.non_surfaces=['{kind}']",
            "surfaces.non_surface_count=[1, 1]",
            "surfaces.distance=[1.5, 1.8]",
        ],
        trial,
    )
    assert scene.truth.non_surfaces
    verdict = judge_surface(found, scene.truth)
    assert found is None
    assert verdict.success
    assert verdict.false_detection is None


def test_two_tables_at_one_height_are_two_candidates() -> None:
    scene, _, finder, found = search(
        [
            "surfaces.count=[2, 2]",
            "surfaces.table_height=[0.75, 0.75]",
            "surfaces.distance=[1.6, 2.2]",
            "surfaces.bearing=[-0.6, 0.6]",
        ],
        0,
    )
    assert len(scene.truth.surfaces) == 2
    assert judge_surface(found, scene.truth).success
    candidates = finder.candidates(finder.last_cloud, FOOTPRINT.area, np.random.default_rng(0))
    matched = {judge_surface(c, scene.truth).matched for c in candidates} - {None}
    assert len(matched) == 2  # two regions, not one merged plane


@pytest.mark.parametrize("level", [0, 4, 9])
def test_a_cluttered_table_is_still_found(level: int) -> None:
    scene, _, _, found = search([f"clutter.levels=[{level}]", "surfaces.table_size=[0.9, 1.2]"], 5)
    assert judge_surface(found, scene.truth).success
    if level:
        assert found is not None
        assert found.free_space.free_area < found.area  # clutter occupies part of the top


def test_no_surface_in_reach_is_reported() -> None:
    scene, _, _, found = search(["surfaces.count=[0, 0]"], 0)
    assert found is None
    assert judge_surface(found, scene.truth).success


@pytest.mark.parametrize("trial", [0, 1, 2])
def test_approach_from_random_starts(trial: int) -> None:
    rng = np.random.default_rng(100 + trial)
    start = PlanarPose(
        float(rng.uniform(-0.5, 0.3)), float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-1.0, 1.0))
    )
    _, robot, finder, found = search(
        ["surfaces.distance=[2.0, 2.6]", "surfaces.table_size=[0.6, 0.75]", "surfaces.bearing=[-0.4, 0.4]"],
        trial,
        start,
    )
    assert found is not None
    result = APPROACH.create("closest-point").run(robot, found, finder.last_cloud)
    assert result.reached, result
    assert result.position_error < 0.02
    assert result.yaw_error < math.radians(2.0)
    pose = robot.base.pose()
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    shoulders = [np.array([pose.x + c * -0.05 - s * y, pose.y + s * -0.05 + c * y]) for y in (-0.188, 0.188)]
    assert min(centroid_reach(sh, found) for sh in shoulders) < 1.0


def test_approach_goal_faces_the_centroid_at_the_standoff() -> None:
    _, _, _, found = search([], 0)
    assert found is not None
    goal = approach_goal(found, PlanarPose(0.0, 0.0, 0.0))
    to_c = found.centroid[:2] - np.array([goal.x, goal.y])
    assert abs(math.atan2(to_c[1], to_c[0]) - goal.yaw) < 1e-9
    d = np.min(np.linalg.norm(found.points[:, :2] - [goal.x, goal.y], axis=1))
    assert d == pytest.approx(0.45, abs=0.02)


def test_registries() -> None:
    assert "ransac" in FIND_SURFACE.names()
    assert "closest-point" in APPROACH.names()
