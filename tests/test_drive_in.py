"""The base drives in to a stand-off goal: it turns short of it, where its corners are clear."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import placebench.motion.approach as approach
from placebench.geometry.pose import PlanarPose
from placebench.motion.approach import (
    CORNER_CLEARANCE,
    TURN_DISTANCE,
    ClosestPointApproach,
    drive_in,
    drive_to_stand_off,
    turning_point,
)
from placebench.motion.base_planner import BasePathError
from placebench.motion.room_approach import RoomApproach, edge_goals
from tests.test_placing import table
from tests.test_room_approach import FOOTPRINT


def test_the_turning_point_is_straight_back_from_the_goal() -> None:
    goal = PlanarPose(1.0, 2.0, math.pi / 2)  # facing +y
    back = turning_point(goal)
    assert (back.x, back.y, back.yaw) == pytest.approx((1.0, 2.0 - TURN_DISTANCE, math.pi / 2))


class _Base:
    def __init__(self) -> None:
        self.at = PlanarPose(0.0, 0.0, 0.0)
        self.moves: list[tuple[str, PlanarPose, float | None]] = []

    def pose(self) -> PlanarPose:
        return self.at

    def go_to(self, goal: PlanarPose) -> SimpleNamespace:
        self.moves.append(("straight", goal, None))
        self.at = goal
        return SimpleNamespace(reached=True)


class _Planner:
    """Stands in for :func:`approach.drive_to`; refuses the radii (None: the default) in ``blocked``."""

    def __init__(self, base: _Base, blocked: list[float | None]) -> None:
        self.base, self.blocked = base, blocked

    def __call__(
        self,
        robot: object,
        goal: PlanarPose,
        obstacles: object,
        radius: float | None = None,
        carried: object = None,
        refuse_sweeping: bool = False,  # its ways sweep nothing
    ) -> None:
        if radius in self.blocked:
            self.blocked.remove(radius)
            raise BasePathError("no path")
        self.base.moves.append(("planned", goal, radius))
        self.base.at = goal


def moves(base: _Base) -> list[tuple[str, float | None]]:
    return [(kind, radius) for kind, _, radius in base.moves]


@pytest.fixture
def base() -> _Base:
    return _Base()


def test_a_goal_is_driven_to_its_turning_point_with_the_corners_clear_then_straight_in(
    base: _Base, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(approach, "drive_to", _Planner(base, []))
    goal = PlanarPose(3.0, 1.0, 0.5)
    drive_in(SimpleNamespace(base=base), goal, np.zeros((0, 2)))  # type: ignore[arg-type]
    assert moves(base) == [("planned", CORNER_CLEARANCE), ("straight", None)]
    assert base.moves[0][1] == turning_point(goal)
    assert base.moves[1][1] == goal


def test_without_room_for_the_corners_the_stand_off_clearance_is_kept(
    base: _Base, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(approach, "drive_to", _Planner(base, [CORNER_CLEARANCE]))
    goal = PlanarPose(2.0, 0.0, 0.0)
    assert RoomApproach._drive(SimpleNamespace(base=base), [goal], np.zeros((0, 2))) == goal  # type: ignore[arg-type]
    assert moves(base) == [("planned", None), ("straight", None)]
    assert base.moves[0][1] == turning_point(goal)


def test_a_room_goal_without_a_way_to_its_turning_point_is_passed_over(
    base: _Base, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(approach, "drive_to", _Planner(base, [CORNER_CLEARANCE, None]))
    first, second = PlanarPose(2.0, 0.0, 0.0), PlanarPose(0.0, 2.0, 1.0)
    assert RoomApproach._drive(SimpleNamespace(base=base), [first, second], np.zeros((0, 2))) == second  # type: ignore[arg-type]
    assert base.moves[-1][1] == second


def test_the_stand_off_goal_is_planned_straight_to_as_a_last_resort(
    base: _Base, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The closest-point goal is still reached when its turning point is not (as before drive_in)."""
    monkeypatch.setattr(approach, "drive_to", _Planner(base, [CORNER_CLEARANCE, None]))
    goal = PlanarPose(2.0, 0.0, 0.0)
    assert not drive_to_stand_off(SimpleNamespace(base=base), goal, np.zeros((0, 2)))  # type: ignore[arg-type]
    assert moves(base) == [("planned", None)]
    assert base.moves[0][1] == goal
    stuck = _Base()
    monkeypatch.setattr(approach, "drive_to", _Planner(stuck, [CORNER_CLEARANCE, None, None]))
    with pytest.raises(BasePathError):
        drive_to_stand_off(SimpleNamespace(base=stuck), goal, np.zeros((0, 2)))  # type: ignore[arg-type]
    assert stuck.moves == []


def test_the_closest_point_approach_drives_in_and_is_skipped_when_there(
    base: _Base, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The thesis's goal (Algorithm 10) is kept; only the way there changes."""
    monkeypatch.setattr(approach, "drive_to", _Planner(base, []))
    free = np.ones((40, 40), dtype=bool)
    surface = table(free)
    robot = SimpleNamespace(base=base, head=SimpleNamespace(look_at=lambda target: None))
    context = SimpleNamespace(seen=np.zeros((0, 3)), carried=np.zeros((0, 3)))
    result = ClosestPointApproach().run(robot, surface, context, np.random.default_rng(0))  # type: ignore[arg-type]
    assert result.goal == approach.approach_goal(surface, PlanarPose(0.0, 0.0, 0.0))
    assert moves(base) == [("planned", CORNER_CLEARANCE), ("straight", None)]
    assert base.moves[0][1] == turning_point(result.goal)
    assert not result.skipped
    assert result.reached
    base.moves.clear()
    again = ClosestPointApproach().run(robot, surface, context, np.random.default_rng(0))  # type: ignore[arg-type]
    assert again.skipped
    assert base.moves == []


def test_a_goal_the_stand_off_clearance_rules_out_is_refused_before_the_base_moves(
    base: _Base, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Driving in must not reach a goal that planning straight to it refuses (a chair beside it)."""
    monkeypatch.setattr(approach, "drive_to", _Planner(base, []))
    goal = PlanarPose(2.0, 0.0, 0.0)
    chair = np.array([[2.0, 0.3]])  # 0.3 m beside the goal: inside the 0.4 m stand-off clearance
    with pytest.raises(BasePathError, match=r"within 0\.4 m"):
        drive_in(SimpleNamespace(base=base), goal, chair, direct=True)  # type: ignore[arg-type]
    assert base.moves == []
    drive_in(SimpleNamespace(base=base), goal, np.array([[2.0, 0.45]]))  # type: ignore[arg-type]
    assert base.moves[-1] == ("straight", goal, None)


def test_edge_goals_face_each_edge_squarely_at_the_stand_off_nearest_first() -> None:
    surface = table()  # 0.8 m square top: x 0.61-1.39, y -0.39-0.39
    goals = edge_goals(surface, PlanarPose(0.0, 0.0, 0.0))
    assert len(goals) == 4
    lo, hi = surface.polygon.min(axis=0), surface.polygon.max(axis=0)
    mid = (lo + hi) / 2
    near = goals[0]  # before the edge x = lo[0], facing +x
    assert (near.x, near.y, near.yaw) == pytest.approx((lo[0] - approach.STANDOFF, mid[1], 0.0))
    far = goals[-1]
    assert (far.x, far.y) == pytest.approx((hi[0] + approach.STANDOFF, mid[1]))
    assert abs(far.yaw) == pytest.approx(math.pi)


def test_when_the_closest_point_goal_is_ruled_out_room_drives_to_another_edge(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The thesis's goal stood within 0.4 m of other furniture (``full`` trials 34, 160)."""
    import placebench.motion.room_approach as ra

    base = _Base()
    surface = table(np.zeros((40, 40), dtype=bool))  # no room seen yet
    first = approach.approach_goal(surface, base.at)
    refused: list[PlanarPose] = []

    def drive_to_stand_off(
        robot: object,
        goal: PlanarPose,
        obstacles: object,
        carried: object = None,
        refuse_sweeping: bool = False,
    ) -> bool:
        refused.append(goal)
        raise BasePathError("the base goal is within 0.4 m of an obstacle")

    monkeypatch.setattr(ra, "drive_to_stand_off", drive_to_stand_off)
    monkeypatch.setattr(approach, "drive_to", _Planner(base, []))
    monkeypatch.setattr(RoomApproach, "look_again", lambda self, robot, surface, rng: surface)
    robot = SimpleNamespace(base=base, head=SimpleNamespace(look_at=lambda target: None))
    none = np.zeros((0, 3))
    context = SimpleNamespace(seen=none, side=None, footprint=FOOTPRINT, footprints=(FOOTPRINT,))
    context.carried = none  # nothing modelled: no carried check
    result = RoomApproach().run(robot, surface, context, np.random.default_rng(0))  # type: ignore[arg-type]
    assert refused == [first]
    assert result.goal == edge_goals(surface, PlanarPose(0.0, 0.0, 0.0))[0]
    assert base.at == result.goal
