"""Motion: planning world, mink IK, RRT-Connect (ours and OMPL's), base paths."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

from placebench.geometry.pose import PlanarPose, Pose
from placebench.motion.base_planner import BasePathError, drive_along, plan_base_path
from placebench.motion.ik import ArmIK, IKFailure
from placebench.motion.planning_world import BoxObstacle, PlanningWorld
from placebench.motion.rrt import PlanFailure, PlannerConfig, RRTConnect
from placebench.pipeline.catalog import PLANNER
from placebench.placing.arm_moves import plan_with_room
from placebench.robot.driver import RobotDriver
from placebench.robot.names import Side
from placebench.sim.simulation import Simulation

DOWN = np.array([math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0])  # tool x pointing down
TABLE = BoxObstacle(np.array([0.8, 0.0, 0.72]), np.array([0.3, 0.6, 0.02]))
SHELF = BoxObstacle(np.array([0.62, -0.25, 1.0]), np.array([0.12, 0.02, 0.3]))


@pytest.fixture
def world(driver: RobotDriver) -> PlanningWorld:
    return PlanningWorld(driver.sensors.joint_states(), Side.RIGHT, [TABLE, SHELF])


def test_planning_world_matches_the_robot(driver: RobotDriver, world: PlanningWorld) -> None:
    q = driver.arm("right").joint_positions()
    np.testing.assert_allclose(
        world.tool_pose(q).position, driver.arm("right").tool_pose().position, atol=1e-3
    )
    assert not world.in_collision(q)
    low = q.copy()
    low[1] = 1.3  # shoulder lift down into the table
    assert world.in_collision(low) or world.in_collision(q + np.array([0, 1.2, 0, 0.5, 0, 0, 0]))


def _first_touch(driver: RobotDriver, clearance: float, mesh: bool) -> float:
    """How far below the tool a wall's top may come up before ``in_collision`` says yes, metres."""
    import trimesh

    states = driver.sensors.joint_states()
    q = driver.arm("right").joint_positions()
    tool = PlanningWorld(states, Side.RIGHT).tool_pose(q).position
    lo, hi = 0.0, 0.4  # the wall's top this far below the tool: touching at 0, free at 0.4
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        top = tool[2] - mid
        box = BoxObstacle(np.array([tool[0], tool[1], top - 0.1]), np.array([0.3, 0.3, 0.1]))
        if mesh:
            solid = trimesh.creation.box(extents=2 * box.half_extents)
            solid.apply_translation(box.center)
            w = PlanningWorld(states, Side.RIGHT, meshes=[solid], clearance=clearance)
        else:
            w = PlanningWorld(states, Side.RIGHT, [box], clearance=clearance)
        lo, hi = (mid, hi) if w.in_collision(q) else (lo, mid)
    return hi


@pytest.mark.parametrize("mesh", [False, True], ids=["box", "mesh"])
def test_a_clearance_keeps_the_arm_that_far_from_obstacles(driver: RobotDriver, mesh: bool) -> None:
    """With ``clearance`` c, a configuration is in collision once an obstacle comes within c of the
    arm: the wall under the hand is refused c higher up (boxes and convex meshes alike)."""
    touch = _first_touch(driver, 0.0, mesh)
    clear = _first_touch(driver, 0.015, mesh)
    assert 0.0 < touch < 0.35
    assert clear - touch == pytest.approx(0.015, abs=1e-3)
    with pytest.raises(ValueError, match="clearance"):
        PlanningWorld(driver.sensors.joint_states(), Side.RIGHT, clearance=-0.01)


def _model_bytes(model) -> bytes:  # type: ignore[no-untyped-def]
    import mujoco

    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


def test_planning_worlds_share_a_template_they_never_change(driver: RobotDriver) -> None:
    """Worlds are made from one frozen robot per arm: a world for other joint values in between
    leaves the next world for the first values the same, byte for byte."""
    states = driver.sensors.joint_states()
    moved = dataclasses.replace(states, positions=states.positions + 0.3)
    first = PlanningWorld(states, Side.RIGHT, [TABLE, SHELF])
    other = PlanningWorld(moved, Side.RIGHT, [TABLE])
    again = PlanningWorld(states, Side.RIGHT, [TABLE, SHELF])
    assert _model_bytes(first.model) == _model_bytes(again.model)
    assert _model_bytes(first.model) != _model_bytes(other.model)
    torso = first.model.body("torso_lift_link").id  # its slide joint is baked into its height
    assert other.model.body_pos[torso][2] == pytest.approx(first.model.body_pos[torso][2] + 0.3, abs=1e-9)


def test_ik_round_trips_on_reachable_targets(world: PlanningWorld, rng: np.random.Generator) -> None:
    ik = ArmIK(world)
    seed = 0.5 * (world.lower + world.upper)
    solved = tried = 0
    while tried < 40:
        q = rng.uniform(world.lower, world.upper)
        if world.in_collision(q):
            continue
        tried += 1
        target = world.tool_pose(q)
        result = ik.solve(target, seed, rng)
        if result.success:
            solved += 1
            reached = world.tool_pose(result.q)
            assert np.linalg.norm(reached.position - target.position) < 1e-3
            assert np.all(result.q >= world.lower - 1e-9)
            assert np.all(result.q <= world.upper + 1e-9)
            assert not world.in_collision(result.q)
    assert solved >= 39


def test_ik_fails_clearly(world: PlanningWorld, rng: np.random.Generator) -> None:
    ik = ArmIK(world, restarts=3)
    seed = 0.5 * (world.lower + world.upper)
    far = ik.solve(Pose.from_arrays([3.0, 0.0, 1.0]), seed, rng)
    assert not far.success
    assert far.failure is IKFailure.UNREACHABLE
    inside = ik.solve(Pose.from_arrays([0.8, 0.0, 0.72], DOWN), seed, rng)  # inside the table
    assert not inside.success
    assert inside.failure in (IKFailure.IN_COLLISION, IKFailure.NO_CONVERGENCE)


def test_ik_avoids_the_table_edge(world: PlanningWorld, rng: np.random.Generator) -> None:
    ik = ArmIK(world)
    target = Pose.from_arrays([0.55, -0.1, 0.92], DOWN)  # just above the table, near its edge
    result = ik.solve(target, 0.5 * (world.lower + world.upper), rng)
    assert result.success
    assert not world.in_collision(result.q)


def _problem(world: PlanningWorld, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    ik = ArmIK(world)
    seed = 0.5 * (world.lower + world.upper)
    start = ik.solve(Pose.from_arrays([0.55, -0.45, 0.95], DOWN), seed, rng)
    goal = ik.solve(Pose.from_arrays([0.6, 0.0, 0.85], DOWN), seed, rng)
    assert start.success
    assert goal.success
    return start.q, goal.q


@pytest.mark.parametrize("name", ["rrt-connect", "ompl-rrtconnect"])
def test_planner_finds_collision_free_paths_around_a_shelf(world: PlanningWorld, name: str) -> None:
    if name.startswith("ompl"):
        pytest.importorskip("ompl")
    start, goal = _problem(world, np.random.default_rng(1))
    planner = PLANNER.create(name)
    result = planner.plan(world, start, goal, np.random.default_rng(2))
    assert result.success, result.failure
    np.testing.assert_allclose(result.path[0], start)
    np.testing.assert_allclose(result.path[-1], goal)
    # Collision-free at a resolution finer than 5 mm of arm motion.
    for a, b in zip(result.path[:-1], result.path[1:], strict=True):
        assert world.segment_free(a, b, resolution=0.002)


def test_a_transfer_keeps_the_room_its_ends_have(driver: RobotDriver, world: PlanningWorld) -> None:
    """``plan_with_room`` plans in the world keeping as much of the clearance as both ends have
    (less 1 mm): every configuration along its path has that much room; the same query with a
    wall 1 mm from the goal's hand is planned at contact and still found."""
    start, goal = _problem(world, np.random.default_rng(1))
    states = driver.sensors.joint_states()
    clear = PlanningWorld(states, Side.RIGHT, [TABLE, SHELF], clearance=0.01)
    keep = min(0.01, clear.room(start), clear.room(goal)) - 0.001
    assert keep >= 0.005  # the query has room to keep
    result = plan_with_room(RRTConnect(), world, clear, start, goal, np.random.default_rng(2))
    assert result.success, result.failure
    np.testing.assert_allclose(result.path[[0, -1]], [start, goal])
    for a, b in zip(result.path[:-1], result.path[1:], strict=True):
        for t in np.linspace(0.0, 1.0, 25):
            assert clear.room(a + t * (b - a)) >= keep - 1e-4
    # A wall just under the goal's hand: its ends have no room to keep, and the plan keeps none.
    tool = world.tool_pose(goal).position
    heights = np.arange(-0.1, 0.3, 0.0005)
    depth = next(h for h in heights if not _wall(states, tool, h, 0.0).in_collision(goal))
    walled = _wall(states, tool, depth + 0.001, 0.01)
    assert 0.0 < walled.room(goal) < 0.002
    contact = _wall(states, tool, depth + 0.001, 0.0)
    again = plan_with_room(RRTConnect(), contact, walled, start, goal, np.random.default_rng(2))
    assert again.success, again.failure
    with pytest.raises(ValueError, match="clearance"):
        clear.with_clearance(0.02)


def _wall(states, tool: np.ndarray, below: float, clearance: float) -> PlanningWorld:  # type: ignore[no-untyped-def]
    """A world of a thin wall whose top is ``below`` metres under ``tool`` (and the shelf)."""
    wall = BoxObstacle(np.array([tool[0], tool[1], tool[2] - below - 0.01]), np.array([0.08, 0.08, 0.01]))
    return PlanningWorld(states, Side.RIGHT, [wall, SHELF], clearance=clearance)


def test_planner_is_deterministic_for_a_seed(world: PlanningWorld) -> None:
    start, goal = _problem(world, np.random.default_rng(1))
    a = RRTConnect().plan(world, start, goal, np.random.default_rng(7))
    b = RRTConnect().plan(world, start, goal, np.random.default_rng(7))
    np.testing.assert_array_equal(a.path, b.path)


def test_planner_fails_cleanly(world: PlanningWorld) -> None:
    start, goal = _problem(world, np.random.default_rng(1))
    bad = goal.copy()
    bad[1] = 1.39  # shoulder lift at its lower limit: the arm in the table
    if not world.in_collision(bad):
        bad = np.array([0.0, 1.39, 0.0, -0.1, 0.0, -0.1, 0.0])
    r = RRTConnect().plan(world, start, bad, np.random.default_rng(0))
    assert not r.success
    assert r.failure in (PlanFailure.GOAL_IN_COLLISION, PlanFailure.CHECK_LIMIT)
    # A goal walled off from the start: a wall between the two tool positions that the arm
    # cannot pass in the budget ends with a named failure within its check budget, never a hang.
    a, b = world.tool_pose(start).position, world.tool_pose(goal).position
    mid = 0.5 * (a + b)
    wall = BoxObstacle(np.array([mid[0] + 0.1, mid[1], mid[2]]), np.array([0.25, 0.01, 0.45]))
    walled = PlanningWorld(_home_states(), Side.RIGHT, [TABLE, wall])
    if not walled.in_collision(start) and not walled.in_collision(goal):
        r2 = RRTConnect(PlannerConfig(max_checks=3000)).plan(walled, start, goal, np.random.default_rng(0))
        assert r2.success or r2.failure is PlanFailure.CHECK_LIMIT
        assert r2.collision_checks < 3000 + 2000  # the budget, plus the last extension's checks
    tiny = RRTConnect(PlannerConfig(max_checks=10, max_iterations=3))
    r3 = tiny.plan(world, start, goal, np.random.default_rng(0))
    if not r3.success:
        assert r3.failure in (PlanFailure.CHECK_LIMIT, PlanFailure.ITERATION_LIMIT)
    late = RRTConnect(PlannerConfig(wall_limit=0.0)).plan(world, start, goal, np.random.default_rng(0))
    if not late.success:  # the safety net: its own reason, never a silent planning failure
        assert late.failure is PlanFailure.WALL_TIMEOUT


@pytest.mark.parametrize("name", ["rrt-connect", "ompl-rrtconnect"])
def test_a_plan_does_not_depend_on_the_clock(
    world: PlanningWorld, name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The budget is collision checks: the same query gives the same path however slow the machine."""
    if name.startswith("ompl"):
        pytest.importorskip("ompl")
    start, goal = _problem(world, np.random.default_rng(3))
    cls = PLANNER.get(name)
    tight = PlannerConfig(max_checks=400)
    first = cls(tight).plan(world, start, goal, np.random.default_rng(5))
    fast = world.in_collision

    def slow(q: np.ndarray, margin: float = 0.0) -> bool:  # a loaded machine: 0.2 ms more per check
        time.sleep(0.0002)
        return fast(q, margin)

    monkeypatch.setattr(world, "in_collision", slow)
    second = cls(tight).plan(world, start, goal, np.random.default_rng(5))
    assert second.planning_time > first.planning_time
    assert first.success == second.success
    assert first.failure == second.failure
    np.testing.assert_array_equal(first.path, second.path)


def _home_states():
    from placebench.robot.model import load_scene_model

    sim = Simulation(load_scene_model())
    sim.reset("home")
    return RobotDriver(sim).sensors.joint_states()


def test_base_path_goes_around_a_wall(driver: RobotDriver) -> None:
    wall = np.array([[1.5, y] for y in np.linspace(-1.0, 1.0, 60)])
    path = plan_base_path(PlanarPose(0.0, 0.0, 0.0), PlanarPose(3.0, 0.0, 0.0), wall)
    assert len(path) >= 2
    pts = np.array([[p.x, p.y] for p in path])
    assert np.max(np.abs(pts[:, 1])) > 1.0  # it went around an end of the wall
    for a, b in zip([np.zeros(2), *pts[:-1]], pts, strict=True):
        for t in np.linspace(0, 1, 50):
            p = a + t * (b - a)
            assert np.min(np.linalg.norm(wall - p, axis=1)) > 0.4
    assert drive_along(driver.base, path)
    assert driver.base.pose().distance_to(PlanarPose(3.0, 0.0, 0.0)) < 0.02
    with pytest.raises(BasePathError, match="within"):
        plan_base_path(PlanarPose(0.0, 0.0, 0.0), PlanarPose(1.5, 0.0, 0.0), wall)
    straight = plan_base_path(PlanarPose(0.0, 0.0, 0.0), PlanarPose(2.0, 0.0, 1.0), np.zeros((0, 2)))
    assert straight == [PlanarPose(2.0, 0.0, 1.0)]
