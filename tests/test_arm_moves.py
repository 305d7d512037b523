"""The placer's moves near the surface: straight paths stay on one arm branch, the release spares
the surface from the opening fingers, and the back-out never makes a move known to touch and
spares the object just placed where a way out does."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise
from types import SimpleNamespace

import numpy as np
import pytest

from placebench.geometry.pose import Pose
from placebench.placing.arm_moves import straight_path
from placebench.placing.candidates import release_lift
from placebench.placing.place_config import PlaceConfig
from placebench.robot.arm import TrackingResult
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import FINGER_THICKNESS, PALM_HALF_Y, PALM_HALF_Z, GripperModel
from placebench.stable_pose.stable_pose import StablePose, support_frame


@dataclass(frozen=True)
class _Solution:
    success: bool
    q: np.ndarray


class _ScriptedIK:
    """IK that answers each query with the next scripted joint vector (all successful)."""

    def __init__(self, answers: list[np.ndarray]) -> None:
        self.answers = list(answers)

    def solve(self, target: Pose, seed: np.ndarray, rng: np.random.Generator) -> _Solution:
        return _Solution(True, self.answers.pop(0))


def _q(value: float) -> np.ndarray:
    return np.full(7, value)


def _path(ik: _ScriptedIK, steps: int, **kw: object) -> list[np.ndarray]:
    start = Pose.from_matrix(np.zeros(3), np.eye(3))
    move = (np.array([0.0, 0.0, 0.1]),)
    rng = np.random.default_rng(0)
    return straight_path(ik, _q(0.0), start, move, steps, rng, **kw)  # type: ignore[arg-type]


def test_a_waypoint_on_another_arm_branch_ends_the_path() -> None:
    ik = _ScriptedIK([_q(0.05), _q(3.0), _q(0.15)])  # a restart landed 2.95 rad away
    path = _path(ik, 3, max_step=0.5)
    assert len(path) == 2
    np.testing.assert_allclose(path[-1], _q(0.05))


def test_without_a_bound_the_jump_is_taken() -> None:
    ik = _ScriptedIK([_q(0.05), _q(3.0), _q(0.15)])
    assert len(_path(ik, 3)) == 4


def test_skipped_jumps_and_waypoints_far_from_the_end_are_left_out() -> None:
    ik = _ScriptedIK([_q(0.1), _q(2.0), _q(1.5)])  # the third target is the known end
    path = _path(ik, 4, max_step=0.5, skip_failed=True, end=_q(0.3))
    # 2.0 is a jump from 0.1 and skipped; 1.5 is a jump too; the end follows 0.1 directly.
    assert [float(q[0]) for q in path] == [0.0, 0.1, 0.3]
    far_end = _ScriptedIK([_q(0.1), _q(0.2), _q(0.3)])
    path = _path(far_end, 4, max_step=0.5, skip_failed=True, end=_q(0.75))
    # Every waypoint is within 0.5 rad of the one before, but only 0.3 is within 0.5 of the end.
    assert [float(q[0]) for q in path] == [0.0, 0.1, 0.2, 0.3, 0.75]
    path = _path(_ScriptedIK([_q(0.1), _q(0.2), _q(0.3)]), 4, max_step=0.5, skip_failed=True, end=_q(2.0))
    assert [float(q[0]) for q in path] == [0.0, 2.0]


def _pose_along(normal: np.ndarray, height: float) -> StablePose:
    """A support face ``height`` below the tool frame's centre along ``-normal`` (tool frame)."""
    n = normal / np.linalg.norm(normal)
    offset = height
    com = np.zeros(3)
    return StablePose(n, offset, np.zeros((0, 3)), com, 0.0, support_frame(n, offset, com))


def test_a_finger_that_opens_toward_the_surface_raises_the_release() -> None:
    """The closing axis (tool y) along the surface normal: the lower finger opens downward."""
    config = PlaceConfig()
    gap = 0.035
    gripper = GripperModel.for_gap(gap)
    height = PALM_HALF_Y + 0.008  # the palm (10 cm wide) 8 mm above the face, the finger 20.5 mm
    pose = _pose_along(np.array([0.0, 1.0, 0.0]), height)
    assert float(np.min(gripper.corners() @ pose.normal + pose.offset)) == pytest.approx(0.008)
    closed_only = max(config.release_height, config.finger_clearance - 0.008)  # the rule before
    opened = gap / 2 + FINGER_THICKNESS + config.release_opening / 2  # the opened finger's outer face
    assert opened > PALM_HALF_Y
    # Opened, the finger is 0.5 mm above the face: the release rises to keep the finger clearance.
    expected = config.finger_clearance - (height - opened)
    assert release_lift(config, pose, gripper) == pytest.approx(expected)
    assert expected > closed_only


def test_a_finger_opening_parallel_to_the_surface_changes_nothing() -> None:
    config = PlaceConfig()
    gripper = GripperModel.for_gap(0.035)
    height = PALM_HALF_Z + 0.003  # the palm 3 mm above the face, the fingers opening sideways
    pose = _pose_along(np.array([0.0, 0.0, 1.0]), height)
    assert release_lift(config, pose, gripper) == pytest.approx(config.finger_clearance - 0.003)


def test_the_gripper_model_knows_its_gap() -> None:
    assert GripperModel.for_gap(0.035).gap == pytest.approx(0.035)
    assert GripperModel.for_gap(1.0).gap == pytest.approx(0.09)  # clipped to the PR2's range
    assert GripperModel.none().gap == 0.0


class _Arm:
    class joints:  # noqa: N801 - mirrors the robot's attribute
        @staticmethod
        def clip(q: np.ndarray) -> np.ndarray:
            return q

    def tool_pose(self) -> Pose:
        return Pose.from_matrix(np.zeros(3), np.eye(3))

    def joint_positions(self) -> np.ndarray:
        return _q(0.0)


class _Gripper:
    def gap(self) -> float:
        return 0.07


class _Robot:
    def __init__(self) -> None:
        self.moves: list[list[np.ndarray]] = []

    def arm(self, side: object) -> _Arm:
        return _Arm()

    def gripper(self, side: object) -> _Gripper:
        return _Gripper()

    def follow_path(
        self, side: object, path: list[np.ndarray], speed: float, until: object = None
    ) -> TrackingResult:
        self.moves.append(path)
        return TrackingResult(True, 0.0, 0.0, 0.0)  # nothing caught: no move is stopped


class _World:
    clearance = 0.0

    def __init__(self, free: bool, free_ends: tuple[float, ...] | None = None) -> None:
        self.free = free
        self.free_ends = free_ends  # where given: free only toward these ends (the path's number)

    def segment_free(self, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
        return self.free if self.free_ends is None else float(b[0]) in self.free_ends

    def path_free(self, path: list[np.ndarray], resolution: float) -> bool:
        return all(self.segment_free(a, b, resolution) for a, b in pairwise(path))

    def room(self, q: np.ndarray) -> float:
        return 0.0


def _retreat(
    monkeypatch: pytest.MonkeyPatch, worlds: dict[float, _World], own: _World, plan: object = None
) -> list[list[np.ndarray]]:
    """Runs the placer's retreat with stand-ins; returns the straight moves it made.

    Each straight way out is ``[q(0), q(k)]``, ``k`` its number in the placer's order (1-5);
    ``worlds`` are the seen obstacles by pad, ``own`` the placed object's points, ``plan`` what
    the planner answers for the way back (default: no plan).
    """
    import placebench.placing.thesis_placer as tp

    made = iter(range(1, 100))
    monkeypatch.setattr(tp, "straight_path", lambda *a, **k: [_q(0.0), _q(float(next(made)))])
    placer = tp.ThesisPlacer(config=PlaceConfig(transfer_clearance=0.0))  # the way back: planned at contact

    def world(
        robot: object,
        side: object,
        surface: object,
        obstacles: object,
        board: object,
        attached: object,
        **kw: object,
    ) -> object:
        if "pad" in kw:
            return worlds[kw["pad"]]  # type: ignore[index]
        return own if "gap" in kw else _World(True)

    monkeypatch.setattr(placer, "_world", world)
    answer = SimpleNamespace(success=False, failure=None) if plan is None else plan
    monkeypatch.setattr(placer.planner, "plan", lambda *a: answer)
    robot = _Robot()
    normal = np.array([0.0, 0.0, 1.0])
    release = Pose.from_matrix(np.zeros(3), np.eye(3))
    candidate = SimpleNamespace(site=SimpleNamespace(normal=normal), release=release)
    ex = SimpleNamespace(
        robot=robot,
        side=None,
        surface=None,
        obstacles=None,
        board=None,
        ik=None,
        rng=None,
        model=SimpleNamespace(points=np.zeros((4, 3))),
        q_carry=None,
    )
    placer._retreat(ex, candidate)  # type: ignore[arg-type]
    return robot.moves


@pytest.mark.parametrize(
    ("padded", "unpadded", "moved"), [(True, True, 1), (False, True, 1), (False, False, 0)]
)
def test_the_back_out_is_never_a_move_known_to_touch(
    monkeypatch: pytest.MonkeyPatch, padded: bool, unpadded: bool, moved: int
) -> None:
    """Before, when neither way out was free the last one was made anyway (the arm swept the table)."""
    worlds = {PlaceConfig().retreat_clearance: _World(padded), 0.0: _World(unpadded)}
    assert len(_retreat(monkeypatch, worlds, own=_World(True))) == moved


@pytest.mark.parametrize(
    ("sparing", "taken"),
    [
        ((1.0, 2.0, 3.0, 4.0, 5.0), 1.0),  # every way spares the object: the first, as before
        ((4.0,), 4.0),  # only sliding off sideways spares it (a finger under a lying handle)
        ((3.0, 5.0), 3.0),  # backing out does, of those the first
        ((), 1.0),  # none does (or the opened fingers touch it already): the first of all
    ],
)
def test_the_way_out_spares_the_object_just_placed(
    monkeypatch: pytest.MonkeyPatch, sparing: tuple[float, ...], taken: float
) -> None:
    """`full` 6 and 99: rising out of the grasp, a finger under a hammer's handle dragged it off."""
    worlds = {PlaceConfig().retreat_clearance: _World(True), 0.0: _World(True)}
    moves = _retreat(monkeypatch, worlds, own=_World(False, sparing))
    assert len(moves) == 1
    assert moves[0][-1][0] == taken


def test_a_way_that_spares_the_object_but_grazes_the_clutter_comes_after_clear_ones(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Sparing the object first; among those, the room from everything else as before."""
    worlds = {PlaceConfig().retreat_clearance: _World(False, (5.0,)), 0.0: _World(True)}
    moves = _retreat(monkeypatch, worlds, own=_World(False, (4.0, 5.0)))
    assert moves[0][-1][0] == 5.0


class _LatePlanner:
    """A planner whose wall-clock safety net fires on the ``late``-th query (1-based)."""

    def __init__(self, late: int) -> None:
        self.late, self.queries = late, 0

    def plan(self, world: object, start: np.ndarray, goal: np.ndarray, rng: object) -> object:
        from types import SimpleNamespace

        from placebench.motion.rrt import PlanFailure

        self.queries += 1
        if self.queries == self.late:
            return SimpleNamespace(success=False, failure=PlanFailure.WALL_TIMEOUT, path=None)
        return SimpleNamespace(success=False, failure=PlanFailure.CHECK_LIMIT, path=None)


class _Roomy:
    """A planning world stand-in with ``room`` metres everywhere."""

    def __init__(self, room: float) -> None:
        self._room = self.clearance = room

    def room(self, q: np.ndarray) -> float:
        return self._room

    def with_clearance(self, clearance: float) -> _Roomy:
        return self


@pytest.mark.parametrize("late", [1, 2])
def test_the_wall_clock_safety_net_ends_the_stage_wherever_it_fires(late: int) -> None:
    """Before, a transfer's room plan that timed out was returned as a failed plan by one caller
    and a failure by another, and the retreat's way back ignored it (the arm stayed where it
    was): an outcome the wall clock decided. Now every arm plan ends the stage ``wall_timeout``."""
    from placebench.outcomes import FailureReason, StageError
    from placebench.placing.arm_moves import plan_with_room

    planner = _LatePlanner(late)  # 1: the plan keeping room; 2: the plan at contact after it
    with pytest.raises(StageError) as raised:
        plan_with_room(planner, _Roomy(0.0), _Roomy(0.01), _q(0.0), _q(1.0), None)  # type: ignore[arg-type]
    assert raised.value.reason is FailureReason.WALL_TIMEOUT
    assert planner.queries == late


def test_the_retreats_way_back_ends_the_stage_when_the_safety_net_fires(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from placebench.motion.rrt import PlanFailure
    from placebench.outcomes import FailureReason, StageError

    worlds = {PlaceConfig().retreat_clearance: _World(True), 0.0: _World(True)}
    late = SimpleNamespace(success=False, failure=PlanFailure.WALL_TIMEOUT, path=None)
    with pytest.raises(StageError) as raised:
        _retreat(monkeypatch, worlds, own=_World(True), plan=late)
    assert raised.value.reason is FailureReason.WALL_TIMEOUT


class _Tolerant:
    """A planning world stand-in whose start has ``room`` metres (negative: that deep)."""

    def __init__(self, room: float, tolerance: float = 0.0) -> None:
        self.clearance, self._room, self.tolerance = 0.0, room, tolerance

    def room(self, q: np.ndarray) -> float:
        return self._room

    def tolerating(self, shortfall: float) -> _Tolerant:
        return _Tolerant(self._room, shortfall)


class _Recording:
    def __init__(self) -> None:
        self.worlds: list[object] = []

    def plan(self, world: object, start: np.ndarray, goal: np.ndarray, rng: object) -> object:
        from placebench.motion.rrt import PlanFailure

        self.worlds.append(world)
        return SimpleNamespace(success=False, failure=PlanFailure.CHECK_LIMIT, path=None)


@pytest.mark.parametrize(("room", "tolerated"), [(-0.001, True), (0.0, False), (-0.02, False)])
def test_a_start_a_millimetre_deep_in_the_model_is_planned_from(room: float, tolerated: bool) -> None:
    """`full` 66: the carried bottle, at its carrying joints, 1 mm deep in a voxel of a shelf's
    board; every plan from there failed as starting in collision. The arm is there: a start at
    most `START_SHORTFALL` short of the world's clearance is planned from, tolerating that."""
    from placebench.placing.arm_moves import ROOM_SLACK, START_SHORTFALL, planned

    assert START_SHORTFALL < 0.02
    planner = _Recording()
    planned(planner, _Tolerant(room), _q(0.0), _q(1.0), None)  # type: ignore[arg-type]
    world = planner.worlds[0]
    assert world.tolerance == (pytest.approx(-room + ROOM_SLACK) if tolerated else 0.0)  # type: ignore[attr-defined]


def test_a_tolerating_world_lets_a_start_that_deep_be_free() -> None:
    from placebench.placing.world_model import planning_world
    from tests.test_motion import _home_states
    from tests.test_placing import table

    states = _home_states()
    robot = SimpleNamespace(joint_states=lambda: states)
    probe = planning_world(robot, Side.RIGHT, table(), np.zeros((0, 3)), None, 0.03)  # type: ignore[arg-type]
    q = np.array([states.positions[list(states.names).index(j)] for j in probe.names.joints])
    tool = probe.tool_pose(q)
    palm = tool.position - 0.1 * tool.rotation[:, 0]  # 10 cm behind the tool point, in the palm
    world = planning_world(robot, Side.RIGHT, table(), palm[None, :], None, 0.03)  # type: ignore[arg-type]
    depth = -world.room(q)
    assert depth > 0
    assert world.in_collision(q)
    assert not world.tolerating(depth + 1e-4).in_collision(q)
    assert world.tolerating(depth + 1e-4).tolerance == pytest.approx(depth + 1e-4)
    with pytest.raises(ValueError, match="shortfall"):
        world.tolerating(-0.001)
