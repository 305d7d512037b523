"""The placer's world model: fine voxels where the object goes down, the opened fingers' world,
the board seen over a shelf's surface."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from placebench.geometry.hull import distance_to_outline
from placebench.placing.world_model import (
    NEAR_SURFACE_HEIGHT,
    REMEMBERED_BAND,
    REMEMBERED_EDGE,
    ROOF_POINTS,
    ROOF_THICKNESS,
    near_surface,
    planning_world,
    remembered,
    roof,
)
from placebench.robot.names import ArmNames, Side
from tests.test_motion import _home_states
from tests.test_placing import HEIGHT, table


def test_near_surface_is_the_top_and_what_stands_on_it() -> None:
    surface = table()  # 0.8 m square from (0.6, -0.4), at HEIGHT
    points = np.array(
        [
            [0.9, 0.0, HEIGHT + 0.05],  # clutter on the top
            [0.9, 0.0, HEIGHT + NEAR_SURFACE_HEIGHT + 0.05],  # a shelf board far above
            [0.55, 0.0, HEIGHT + 0.05],  # just off the edge
            [0.2, 0.0, HEIGHT + 0.05],  # another table 0.4 m away
            [0.9, 0.0, 0.05],  # near the floor below
        ]
    )
    np.testing.assert_array_equal(near_surface(points, surface), [True, False, True, False, False])


def _robot() -> SimpleNamespace:
    states = _home_states()
    return SimpleNamespace(joint_states=lambda: states)


def test_fine_voxels_on_the_surface_coarse_elsewhere() -> None:
    surface = table()
    near = np.array([[0.9, 0.0, HEIGHT + 0.05]])
    far = np.array([[0.9, 0.0, HEIGHT + 0.6]])
    world = planning_world(
        _robot(), Side.RIGHT, surface, np.vstack([near, far]), None, 0.03, fine_voxel=0.015
    )  # type: ignore[arg-type]
    m = world.model
    halves = sorted(
        float(m.geom_size[g][0])
        for g in range(m.ngeom)
        if m.geom(g).name.startswith("obstacle") and m.geom_type[g] == 6
    )
    assert halves == [0.0075, 0.015]
    coarse = planning_world(_robot(), Side.RIGHT, surface, np.vstack([near, far]), None, 0.03)  # type: ignore[arg-type]
    mc = coarse.model
    assert sorted(
        float(mc.geom_size[g][0])
        for g in range(mc.ngeom)
        if mc.geom(g).name.startswith("obstacle") and mc.geom_type[g] == 6
    ) == [0.015, 0.015]


def _finger_separation(world: object) -> float:
    names = ArmNames.of(Side.RIGHT)
    w = world  # a PlanningWorld
    w.tool_pose(np.zeros(7))  # type: ignore[attr-defined]
    d, m = w.data, w.model  # type: ignore[attr-defined]
    axis = d.site_xmat[w.tool_site].reshape(3, 3)[:, 1]  # type: ignore[attr-defined]
    a, b = (float(d.xpos[m.body(body).id] @ axis) for body in names.finger_bodies)
    return abs(a - b)


def test_the_opened_fingers_world_has_the_gap_it_is_given() -> None:
    surface = table()
    robot = _robot()
    worlds = {
        gap: planning_world(robot, Side.RIGHT, surface, np.zeros((0, 3)), None, 0.03, gap=gap)  # type: ignore[arg-type]
        for gap in (0.03, 0.08)
    }
    assert [w.finger_gap for w in worlds.values()] == [0.03, 0.08]
    # The finger links stand 5 cm further apart.
    assert abs(_finger_separation(worlds[0.08]) - _finger_separation(worlds[0.03]) - 0.05) < 1e-6


def _board(height: float, x: tuple[float, float], n: int = 400) -> np.ndarray:
    """Points on a board's top face ``height`` above the table, over ``x`` (y across the table)."""
    rng = np.random.default_rng(0)
    return np.column_stack([rng.uniform(*x, n), rng.uniform(-0.35, 0.35, n), np.full(n, HEIGHT + height)])


def test_a_board_seen_in_part_over_the_surface_spans_its_whole_outline() -> None:
    surface = table()  # x from 0.61 to 1.39
    board = roof(_board(0.42, (1.1, 1.39)), surface)  # only its far part was seen
    assert board is not None
    lo, hi = board.bounds
    np.testing.assert_allclose(lo[:2], surface.polygon.min(axis=0))
    np.testing.assert_allclose(hi[:2], surface.polygon.max(axis=0))
    np.testing.assert_allclose([lo[2], hi[2]], [HEIGHT + 0.42 - ROOF_THICKNESS, HEIGHT + 0.42])


def test_no_board_from_clutter_a_few_points_or_what_lies_beyond_the_outline() -> None:
    surface = table()
    assert roof(np.zeros((0, 3)), surface) is None
    assert roof(_board(NEAR_SURFACE_HEIGHT - 0.05, (0.7, 1.3)), surface) is None  # tall clutter
    assert roof(_board(0.42, (0.7, 1.3), n=ROOF_POINTS - 1), surface) is None
    assert roof(_board(0.42, (1.5, 2.0)), surface) is None  # another shelf beyond the edge


def _obstacle_meshes(world: object) -> int:
    m = world.model  # type: ignore[attr-defined]
    return sum(1 for g in range(m.ngeom) if m.geom_type[g] == 7)


def test_the_board_is_in_the_planning_world_when_given() -> None:
    surface = table()
    seen = _board(0.42, (1.1, 1.39))
    robot = _robot()
    plain = planning_world(robot, Side.RIGHT, surface, seen, None, 0.03)  # type: ignore[arg-type]
    roofed = planning_world(robot, Side.RIGHT, surface, seen, None, 0.03, board=roof(seen, surface))  # type: ignore[arg-type]
    assert _obstacle_meshes(roofed) == _obstacle_meshes(plain) + 1


def test_the_distance_to_an_outline_inside_and_out() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    points = np.array([[0.5, 0.5], [0.1, 0.5], [1.2, 0.5], [1.3, 1.4], [0.0, 0.3]])
    np.testing.assert_allclose(distance_to_outline(points, square), [0.5, 0.1, 0.2, 0.5, 0.0], atol=1e-12)
    assert distance_to_outline(np.zeros((0, 2)), square).shape == (0,)


def test_what_the_search_saw_around_the_surface_but_not_on_its_top_is_remembered() -> None:
    """`surfaces` 168: the upper part of a shelf's side panel, beside the outline and 0.28 m above
    the top, was in the search's cloud and in none of the views from beside the shelf."""
    surface = table()  # 0.8 m square from (0.6, -0.4), at HEIGHT
    edge = REMEMBERED_EDGE
    seen = np.array(
        [
            [0.58, 0.0, HEIGHT + 0.28],  # a side panel just outside the outline: kept
            [0.6 + edge / 2, 0.0, HEIGHT + 0.28],  # the same panel, the outline reaching into it: kept
            [0.9, 0.0, HEIGHT + 0.05 + REMEMBERED_BAND],  # clutter on the top: the fresh views'
            [0.6 + 2 * edge, 0.0, HEIGHT + 0.1],  # by the edge, but well inside: the fresh views'
            [0.9, 0.0, HEIGHT + NEAR_SURFACE_HEIGHT + 0.05],  # the board over it: kept
            [0.55, 0.0, HEIGHT + REMEMBERED_BAND / 2],  # the top's noisy edge seen from afar: not
            [0.2, 0.0, HEIGHT + 0.2],  # another table 0.4 m away: not
            [0.9, 0.0, 0.05],  # the floor below: not
        ]
    )
    np.testing.assert_array_equal(remembered(seen, surface), seen[[0, 1, 4]])
    assert remembered(np.zeros((0, 3)), surface).shape == (0, 3)


def test_the_pick_up_plans_around_what_the_search_saw_beside_the_surface(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """`full` 143 and 172: a tipped object's pick-up touched a shelf it had not seen from beside it."""
    import placebench.placing.pick_up_tipped as tipped
    from placebench.geometry.pose import Pose

    view = np.array([[0.9, 0.1, HEIGHT + 0.05]])  # what the head sees where the object was set down
    monkeypatch.setattr(tipped, "robot_free_points", lambda robot, model: view)
    look = SimpleNamespace(found=True, as_planned=False, points=np.zeros((3, 3)))
    monkeypatch.setattr(tipped, "look_at_placed", lambda *args: look)
    handed: dict[str, np.ndarray] = {}

    def pick_up(robot, side, surface, cluster, around, *rest):  # type: ignore[no-untyped-def]
        handed["around"] = around
        return SimpleNamespace(held=False, message="no grasp from above fits the seen object")

    monkeypatch.setattr(tipped, "pick_up", pick_up)
    arm = SimpleNamespace(joint_positions=lambda: np.zeros(7))
    states = _home_states()
    robot = SimpleNamespace(
        arm=lambda side: arm, head=SimpleNamespace(look_at=lambda target: None), joint_states=lambda: states
    )
    panel, clutter = [0.58, 0.0, HEIGHT + 0.28], [0.9, 0.0, HEIGHT + 0.1]
    context = SimpleNamespace(side=Side.RIGHT, seen=np.array([panel, clutter]))
    place = SimpleNamespace(tool_pose=Pose.from_matrix(np.array([0.9, 0.0, HEIGHT + 0.1]), np.eye(3)))
    tipped.PickUpTipped().run(robot, context, table(), place, None, None)  # type: ignore[arg-type]
    np.testing.assert_array_equal(handed["around"], np.vstack([view, [panel]]))
    tipped.PickUpTipped(remembered=False).run(robot, context, table(), place, None, None)  # type: ignore[arg-type]
    np.testing.assert_array_equal(handed["around"], view)


def test_a_convex_polygon_clipped_by_a_half_plane() -> None:
    from placebench.geometry.hull import clip_polygon, polygon_area

    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    kept = clip_polygon(square, np.array([1.0, 0.0]), 0.25)  # x <= 0.25
    np.testing.assert_allclose(kept.min(axis=0), [0.0, 0.0])
    np.testing.assert_allclose(kept.max(axis=0), [0.25, 1.0])
    assert polygon_area(kept) == pytest.approx(0.25)
    np.testing.assert_allclose(clip_polygon(square, np.array([1.0, 0.0]), 2.0), square)
    assert clip_polygon(square, np.array([1.0, 0.0]), -0.5).shape == (0, 2)


def test_a_board_is_cut_back_short_of_what_the_robot_holds_in_its_slab() -> None:
    """`full` 66: a bottle carried just before a shelf's upper board, at its height, was 4 cm deep
    in a slab over the whole found outline (which reached past the board), and no plan could
    start. A board cannot stand where the robot holds its object now."""
    from placebench.placing.world_model import ROOF_ROBOT_ROOM

    surface = table()  # x from 0.61 to 1.39; the robot at the origin
    seen = _board(0.42, (1.1, 1.39))
    face = HEIGHT + 0.42
    held = np.array([[x, y, face + dz] for x in (0.55, 0.66) for y in (-0.03, 0.03) for dz in (-0.05, 0.05)])
    board = roof(seen, surface, held)
    assert board is not None
    lo, hi = board.bounds
    assert lo[0] == pytest.approx(0.66 + ROOF_ROBOT_ROOM)  # the near edge, short of the object
    np.testing.assert_allclose(hi[:2], surface.polygon.max(axis=0))
    # Held below the board, or nowhere near it: the slab spans the whole outline as before.
    for elsewhere in (held - [0.0, 0.0, 0.2], held - [2.0, 0.0, 0.0]):
        whole = roof(seen, surface, elsewhere)
        assert whole is not None
        np.testing.assert_allclose(whole.bounds[0][:2], surface.polygon.min(axis=0))


def test_what_the_robot_and_its_object_occupy_now_is_not_remembered_as_an_obstacle() -> None:
    """Points the search saw from afar lie up to a depth step off (2.6 cm at 3 m): those within
    `REMEMBERED_ROBOT_ROOM` of the robot's body or the held object where they are now are dropped."""
    from placebench.geometry.pose import Pose
    from placebench.perception.self_filter import RobotSelfModel
    from placebench.placing.world_model import REMEMBERED_ROBOT_ROOM, unoccupied
    from tests.test_placing import box_model

    robot = _robot()
    self_model = RobotSelfModel()
    self_model.update(robot.joint_states())
    on_robot = self_model.data.geom_xpos[self_model.geoms[0]].copy()  # a collision geom's centre
    tool = Pose.from_matrix(np.array([3.0, 0.0, 1.0]), np.eye(3))
    model = box_model()
    in_object = tool.transform_points(model.points.mean(axis=0, keepdims=True))[0]
    far = np.array([3.0, 2.0, 1.0])
    beside = in_object + np.array([0.0, 0.0, 0.08 + 0.04 + REMEMBERED_ROBOT_ROOM + 0.05])  # above the box
    points = np.array([on_robot, in_object, far, beside])
    np.testing.assert_array_equal(unoccupied(points, robot, self_model, (tool, model)), points[[2, 3]])  # type: ignore[arg-type]
    np.testing.assert_array_equal(unoccupied(points, robot, self_model), points[[1, 2, 3]])  # type: ignore[arg-type]
    assert unoccupied(np.zeros((0, 3)), robot, self_model).shape == (0, 3)  # type: ignore[arg-type]
