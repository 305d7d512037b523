"""Modules 3 and 4: finding placement surfaces and approaching them (scenario tests)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.config import load_suite
from placebench.evaluation.surface_metrics import centroid_reach, judge_surface
from placebench.geometry.footprint import Footprint
from placebench.geometry.pose import PlanarPose
from placebench.geometry.ransac import Plane
from placebench.motion.approach import STANDOFF, approach_goal
from placebench.perception.context import StageContext
from placebench.perception.free_space import FreeSpaceMap
from placebench.perception.ransac_surface import RansacSurfaceFinder, merge_fragments
from placebench.perception.surface import SurfaceNotFoundError
from placebench.pipeline.catalog import APPROACH, FIND_SURFACE
from placebench.robot.driver import RobotDriver
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME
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
        result = finder.run(robot, StageContext(Side.RIGHT, FOOTPRINT), np.random.default_rng(trial))
    except SurfaceNotFoundError:
        return scene, robot, np.zeros((0, 3)), None
    return scene, robot, result.seen, result.surface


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


@pytest.mark.parametrize("trial", [0, pytest.param(2, marks=pytest.mark.slow)])
def test_a_far_low_table_is_found_at_its_height(trial: int) -> None:
    """A 55 cm table 3.1 m away: its top's points spread over more than the 1 cm RANSAC band.

    Before the band was centred on the top's points
    (:func:`~placebench.geometry.ransac.centred_offset`), these two searches put the table 1.3 cm
    below its top, beyond the judge's 1 cm (and ``surfaces`` trials 30, 32 and 185 of 200 the
    same way).
    """
    far = ["surfaces.distance=[3.1, 3.1]", "surfaces.bearing=[-0.5, 0.5]"]
    far.append("surfaces.table_height=[0.55, 0.55]")
    scene, _, _, found = search(far, trial)
    verdict = judge_surface(found, scene.truth)
    assert verdict.success
    assert verdict.height_error is not None
    assert abs(verdict.height_error) < 0.003


@pytest.mark.parametrize("trial", [0, 1])
@pytest.mark.parametrize("kind", ["shelf", "cabinet", "drum"])
def test_other_surfaces_are_found(kind: str, trial: int) -> None:
    scene, _, _, found = search([f"surfaces.kinds=['{kind}']", "surfaces.distance=[1.5, 2.2]"], trial)
    assert judge_surface(found, scene.truth).success


@pytest.mark.parametrize(
    ("kind", "trial", "count", "distance"),
    [
        *((kind, trial, 1, "[1.5, 1.8]") for kind in ("ramp", "cone", "signage_drum") for trial in (0, 1)),
        # Two drums 2.5-3.2 m away: a ring of one's dome, flat within the 1 cm band, was taken
        # for a surface until the flatness test fitted the top's 2 cm band (surfaces 26 and 163).
        ("signage_drum", 0, 2, "[2.5, 3.2]"),
    ],
)
def test_non_surfaces_are_rejected(kind: str, trial: int, count: int, distance: str) -> None:
    scene, _, _, found = search(
        [
            "surfaces.count=[0, 0]",
            f"surfaces.non_surfaces=['{kind}']",
            f"surfaces.non_surface_count=[{count}, {count}]",
            f"surfaces.distance={distance}",
        ],
        trial,
    )
    assert scene.truth.non_surfaces
    verdict = judge_surface(found, scene.truth)
    assert found is None
    assert verdict.success
    assert verdict.false_detection is None


def test_two_tables_at_one_height_are_two_candidates() -> None:
    scene, _, seen, found = search(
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
    candidates = RansacSurfaceFinder().candidates(seen, FOOTPRINT.area, np.random.default_rng(0))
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
    _, robot, seen, found = search(
        ["surfaces.distance=[2.0, 2.6]", "surfaces.table_size=[0.6, 0.75]", "surfaces.bearing=[-0.4, 0.4]"],
        trial,
        start,
    )
    assert found is not None
    context = StageContext(Side.RIGHT, FOOTPRINT, seen)
    result = APPROACH.create("closest-point").run(robot, found, context, rng)
    assert result.reached, result
    assert result.position_error < 0.02
    assert result.yaw_error < math.radians(2.0)
    pose = robot.base.pose()
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    shoulders = [np.array([pose.x + c * -0.05 - s * y, pose.y + s * -0.05 + c * y]) for y in (-0.188, 0.188)]
    # The standoff is to the closest outline point, so (triangle inequality) a shoulder is no
    # further from the centroid than its offset from the base centre, the standoff, the 2 cm the
    # base may miss its goal by and the outline's farthest point from the centroid.
    farthest = float(np.linalg.norm(found.polygon - found.centroid[:2], axis=1).max())
    offset = max(float(np.linalg.norm(sh - [pose.x, pose.y])) for sh in shoulders)
    bound = offset + STANDOFF + 0.02 + farthest
    assert min(centroid_reach(sh, found) for sh in shoulders) < bound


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


def _plane_points(lo: tuple[float, float], hi: tuple[float, float], height: float = 0.7) -> np.ndarray:
    xs, ys = np.meshgrid(np.arange(lo[0], hi[0], 0.02), np.arange(lo[1], hi[1], 0.02))
    return np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, height)])


def test_fragments_of_one_top_are_joined_unless_the_floor_shows_between_them() -> None:
    plane = Plane(np.array([0.0, 0.0, 1.0]), -0.7)
    a, b = _plane_points((0.0, 0.0), (0.4, 0.5)), _plane_points((0.6, 0.0), (1.0, 0.5))
    inliers = np.vstack([a, b])
    clusters = [np.arange(len(a)), np.arange(len(a), len(inliers))]
    # A 20 cm shadow across one table: nothing seen in the gap, or only what stands on the top.
    standing = _plane_points((0.42, 0.1), (0.58, 0.2), 0.8)
    assert len(merge_fragments(inliers, clusters, plane, np.vstack([inliers, standing]), 0.4)) == 1
    # Two tables: the floor shows between them.
    floor = _plane_points((0.42, -0.2), (0.58, 0.7), 0.0)
    assert len(merge_fragments(inliers, clusters, plane, np.vstack([inliers, floor]), 0.4)) == 2
    # Too far apart to be one top.
    assert len(merge_fragments(inliers, clusters, plane, inliers, 0.1)) == 2


def test_a_second_view_frees_what_it_sees_bare_and_keeps_what_stands() -> None:
    plane = Plane(np.array([0.0, 0.0, 1.0]), -0.7)
    free = np.zeros((10, 10), dtype=bool)
    free[:, :5] = True  # the search saw the left half bare ...
    occupied = np.zeros((10, 10), dtype=bool)
    occupied[2, 2] = True  # ... and something standing at (2, 2)
    fs = FreeSpaceMap(np.zeros(2), 0.02, free & ~occupied, np.ones((10, 10), dtype=bool), occupied)
    view = np.vstack([_plane_points((0.0, 0.0), (0.2, 0.2)), [[0.13, 0.13, 0.8]]])  # bare but (6, 6)
    again = fs.seen_again(plane, view)
    assert again.free[7, 8]
    assert not fs.free[7, 8]
    assert not again.free[6, 6]
    assert again.occupied is not None
    assert again.occupied[6, 6]
    assert not again.free[2, 2], "a view that sees the top there does not make clutter go away"


def test_each_region_of_one_plane_gets_its_own_height() -> None:
    """One slightly tilted fit through two tops: each top is found at its own height.

    A RANSAC plane within its 5 deg tilt limit can run through a table and, 1.2 m away, a drum 4 cm
    lower; the mean height of all its inliers is neither top's (the first version reported it
    for both, 2 cm off, so the judge matched neither and the placer aimed at the wrong height).
    """
    tops = [_plane_points((0.0, 0.0), (0.3, 0.5)), _plane_points((1.2, 0.0), (1.5, 0.5))]
    for top in tops:
        top[:, 2] = 0.7 + 0.03 * top[:, 0]  # 1.7 deg
    found = RansacSurfaceFinder().candidates(np.vstack(tops), FOOTPRINT.area, np.random.default_rng(0))
    want = sorted(float(top[:, 2].mean()) for top in tops)
    assert want[1] - want[0] > 0.03
    assert sorted(s.height for s in found) == pytest.approx(want, abs=1e-9)
