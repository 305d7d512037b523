"""Clutter-aware placement: footprints, the ``clearance`` site selection and ``ransac-freespace``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.geometry.footprint import Footprint
from placebench.geometry.pose import Pose
from placebench.perception.object_model import ObjectModel
from placebench.perception.ransac_surface import RansacFreespaceFinder
from placebench.perception.surface import NoRoomError
from placebench.pipeline.catalog import FIND_SURFACE, SITE, STABLE_POSE
from placebench.placing.clearance import Clearance
from placebench.robot.names import Side
from placebench.stable_pose.footprint import FINGER_MARGIN, object_footprint
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose
from placebench.stable_pose.thesis import ThesisStablePose
from tests.test_placing import table

CELL = 0.02
SHOULDER = np.array([0.9, 0.0, 1.1])  # over the middle of the test table: everything is in reach


def cube(edge: float = 0.04) -> tuple[ObjectModel, StablePose]:
    rng = np.random.default_rng(1)
    pts = rng.uniform(-edge / 2, edge / 2, size=(2000, 3))
    axis = rng.integers(0, 3, size=len(pts))
    pts[np.arange(len(pts)), axis] = np.sign(rng.uniform(-1, 1, len(pts))) * edge / 2
    model = ObjectModel.from_points(pts + np.array([0.04, 0.0, 0.0]), Side.RIGHT)
    return model, ThesisStablePose().compute(model, GripperModel.none())[0]


def test_a_footprint_rasterizes_its_grown_outline() -> None:
    f = Footprint(np.array([[-0.05, -0.01], [0.05, -0.01], [0.05, 0.01], [-0.05, 0.01]]), 0.0)
    k = f.kernel(CELL, 0.0)
    assert k.shape[0] % 2 == 1
    assert k.sum(axis=0).max() > k.sum(axis=1).max()  # long in x (the first index)
    turned = f.kernel(CELL, math.pi / 2)
    assert turned.sum(axis=1).max() > turned.sum(axis=0).max()
    grown = Footprint(f.polygon, 0.02).kernel(CELL, 0.0)
    assert grown.sum() > k.sum()
    assert f.area == pytest.approx(0.002)
    assert Footprint.disk(0.01).area == pytest.approx(0.01, rel=0.02)


def test_the_cube_footprint_is_its_face_plus_the_finger_margin() -> None:
    model, pose = cube()
    f = object_footprint(model, pose)
    assert f.margin == FINGER_MARGIN
    assert f.area == pytest.approx(0.04 * 0.04, rel=0.1)


def _corridor(gap_cells: int) -> np.ndarray:
    """A 40 x 40 cell table, full but for a corridor ``gap_cells`` wide along x."""
    free = np.zeros((40, 40), dtype=bool)
    lo = 20 - gap_cells // 2
    free[:, lo : lo + gap_cells] = True
    return free


def test_a_gap_just_wider_than_the_footprint_is_used() -> None:
    model, pose = cube()  # 4 cm, grown by 2 cm: 8 cm; its kernel spans 5 cells (10 cm) across
    sites = SITE.create("clearance").select(table(_corridor(6)), pose, model, SHOULDER)
    assert sites
    y = np.array([s.position[1] for s in sites])
    surface = table(_corridor(6))
    lo = surface.free_space.origin[1] + 17 * CELL
    assert np.all((y > lo) & (y < lo + 6 * CELL))  # inside the corridor
    assert all(s.rolls for s in sites)


def test_a_gap_just_narrower_than_the_footprint_is_rejected() -> None:
    model, pose = cube()
    assert SITE.create("clearance").select(table(_corridor(4)), pose, model, SHOULDER) == []
    assert Clearance.empty_reason.value == "no_room"
    # The thesis's choice takes the corridor anyway: the footprint is not its concern.
    assert SITE.create("any-reachable").select(table(_corridor(4)), pose, model, SHOULDER)


def test_no_site_is_within_the_margin_of_an_edge() -> None:
    model, pose = cube(0.06)
    surface = table()
    fs = surface.free_space
    lo, hi = fs.origin, fs.origin + np.array(fs.free.shape) * CELL
    footprint = object_footprint(model, pose)
    sites = Clearance().select(surface, pose, model, SHOULDER)
    assert sites
    for site in sites:
        for roll in site.rolls or ():
            corners = site.position[:2] + footprint.rotated(roll)
            assert np.all(corners - footprint.margin >= lo - 1e-9)
            assert np.all(corners + footprint.margin <= hi + 1e-9)
    # Clear enough first, then the preferred reach: the first site is 6 cm from every edge at least.
    first = sites[0].position[:2]
    assert np.all(first - lo >= 0.06 - 1e-9)
    assert np.all(hi - first >= 0.06 - 1e-9)


def test_clutter_is_kept_clear_of() -> None:
    model, pose = cube()
    free = np.ones((40, 40), dtype=bool)
    free[18:22, 18:22] = False  # a box in the middle
    sites = Clearance().select(table(free), pose, model, SHOULDER)
    centre = table(free).free_space.origin + 20 * CELL
    footprint = object_footprint(model, pose)
    assert sites
    for site in sites:
        gap = np.max(np.abs(site.position[:2] - centre)) - 2 * CELL  # distance to the box's side
        assert gap >= footprint.radius * 0.5  # never up against it


def test_a_full_table_makes_the_robot_choose_the_second() -> None:
    model, pose = cube()
    footprint = object_footprint(model, pose)
    full = table(_corridor(3))
    clear = table(origin=(0.0, 1.0))
    finder = FIND_SURFACE.create("ransac-freespace")
    assert isinstance(finder, RansacFreespaceFinder)
    assert finder.choose([full, clear], footprint) is clear
    with pytest.raises(NoRoomError, match="none with room"):
        finder.choose([full, full], footprint)
    assert FIND_SURFACE.create("ransac").choose([full, clear], footprint) is full  # the thesis's


class _World:
    """Just enough of a planning world for candidate generation: everything is free."""

    finger_gap = 0.08

    def shoulder_position(self, q: np.ndarray) -> np.ndarray:
        return SHOULDER

    def segment_free(self, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
        return True

    def tool_sweep(self, a: np.ndarray, b: np.ndarray, resolution: float) -> tuple[float, float]:
        return 0.0, 0.0  # a straight descent


class _IK:
    def solve(self, pose: object, q: np.ndarray, rng: np.random.Generator) -> object:
        from types import SimpleNamespace

        return SimpleNamespace(success=True, q=np.zeros(7))


def test_a_pose_with_no_room_falls_back_on_the_next_ranked_one() -> None:
    from collections import Counter

    from placebench.placing.thesis_placer import ThesisPlacer
    from tests.test_placing import box_model

    model = box_model()  # 6 x 10 x 16 cm
    poses = STABLE_POSE.create("bbox").compute(model, GripperModel.none())  # every face
    area = [object_footprint(model, p).area for p in poses]
    big, small = poses[int(np.argmax(area))], poses[int(np.argmin(area))]
    surface = table(_corridor(8))  # 16 cm: room for the 6 x 10 face, none for the 10 x 16 one
    placer = ThesisPlacer(site=SITE.create("clearance"))
    assert placer.site.select(surface, big, model, SHOULDER) == []
    args = (_World(), _IK(), np.zeros(7), surface)
    failures: Counter[str] = Counter()
    found = placer.search.ranked(*args, [big, small], model, np.random.default_rng(0), failures)  # type: ignore[arg-type]
    assert found
    assert {c.pose_rank for c in found} == {1}
    # Without an alternative there is nothing to place: the failure is no room, not a topple.
    assert placer.search.ranked(*args, [big], model, np.random.default_rng(0), Counter()) == []  # type: ignore[arg-type]


class _IKOutOfReach:
    """IK that fails for every release (and pre-place) pose resting the object on ``pose``'s face."""

    def __init__(self, pose: StablePose) -> None:
        self.normal = pose.normal

    def solve(self, release: Pose, q: np.ndarray, rng: np.random.Generator) -> object:
        from types import SimpleNamespace

        up = float((release.rotation @ self.normal)[2])  # the face's normal turned into the world
        return SimpleNamespace(success=up < 0.99, q=np.zeros(7))


def test_a_pose_the_arm_cannot_reach_falls_back_on_the_next_ranked_one() -> None:
    from collections import Counter

    from placebench.placing.thesis_placer import ThesisPlacer
    from tests.test_placing import box_model

    model = box_model()
    first, second = STABLE_POSE.create("bbox").compute(model, GripperModel.none())[:2]
    placer = ThesisPlacer(site=SITE.create("any-reachable"))
    ik = _IKOutOfReach(first)
    args = (_World(), ik, np.zeros(7), table())
    failures: Counter[str] = Counter()
    found = placer.search.ranked(*args, [first, second], model, np.random.default_rng(0), failures)  # type: ignore[arg-type]
    assert found
    assert {c.pose_rank for c in found} == {1}
    assert failures["ik_failed"] > 0  # the first pose's candidates, every one out of reach
    # With no alternative, the failures are the answer.
    alone: Counter[str] = Counter()
    assert placer.search.ranked(*args, [first], model, np.random.default_rng(0), alone) == []  # type: ignore[arg-type]
    assert set(alone) == {"ik_failed"}


class _Blocked:
    """The opened fingers' world where every release has the fingers opening into something."""

    def in_collision(self, q: np.ndarray) -> bool:
        return True


def test_a_release_whose_opened_fingers_would_touch_is_left_out() -> None:
    from collections import Counter

    from placebench.placing.candidates import FINGERS_BLOCKED
    from placebench.placing.thesis_placer import ThesisPlacer
    from tests.test_placing import box_model

    model = box_model()
    pose = STABLE_POSE.create("bbox").compute(model, GripperModel.none())[0]
    placer = ThesisPlacer(site=SITE.create("clearance"))
    args = (_World(), _IK(), np.zeros(7), table())
    free: Counter[str] = Counter()
    assert placer.search.ranked(*args, [pose], model, np.random.default_rng(0), free)  # type: ignore[arg-type]
    blocked: Counter[str] = Counter()
    found = placer.search.ranked(*args, [pose], model, np.random.default_rng(0), blocked, _Blocked())  # type: ignore[arg-type]
    assert found == []
    assert blocked[FINGERS_BLOCKED] > 0
    assert set(blocked) == {FINGERS_BLOCKED}


def test_where_no_pose_has_room_the_least_crowded_reachable_cells_are_offered() -> None:
    model, pose = cube(0.08)  # 8 cm, 12 cm with the finger margin
    free = np.zeros((40, 40), dtype=bool)
    free[10:15, 10:15] = True  # a 10 cm patch: room for no footprint
    free[25:29, 25:29] = True  # an 8 cm patch
    surface = table(free)
    selector = Clearance()
    assert selector.select(surface, pose, model, SHOULDER) == []
    sites = selector.crowded(surface, pose, model, SHOULDER)
    assert sites
    assert all(s.crowded for s in sites)
    assert all(s.rolls is None for s in sites)  # any roll: none fits
    best = surface.free_space.origin + 12.5 * CELL  # the 10 cm patch's middle cell: 3 cells clear
    assert np.allclose(sites[0].position[:2], best)
    assert sites[0].score >= max(s.score for s in sites)
    assert SITE.create("any-reachable").crowded(surface, pose, model, SHOULDER) == []  # the thesis's gives up


def test_a_search_offers_the_least_crowded_places_only_when_asked() -> None:
    from collections import Counter

    from placebench.placing.thesis_placer import ThesisPlacer
    from tests.test_placing import box_model

    model = box_model()  # 6 x 10 x 16 cm
    poses = STABLE_POSE.create("bbox").compute(model, GripperModel.none())
    placer = ThesisPlacer(site=SITE.create("clearance"))
    args = (_World(), _IK(), np.zeros(7))
    rng = np.random.default_rng(0)
    roomy = table(_corridor(8))  # room for the small face
    found = placer.search.ranked(*args, roomy, poses, model, rng, Counter())  # type: ignore[arg-type]
    assert found
    assert not any(c.site.crowded for c in found)
    cramped = table(_corridor(3))  # 6 cm: room for no face with its margin
    assert placer.search.ranked(*args, cramped, poses, model, rng, Counter()) == []  # type: ignore[arg-type]
    crowded = placer.search.ranked(*args, cramped, poses, model, rng, Counter(), None, True)  # type: ignore[arg-type]
    assert crowded
    assert all(c.site.crowded for c in crowded)
    assert {c.pose_rank for c in crowded} == {0}  # the best pose first, as ever


class _IKBeyond:
    """IK that reaches no release farther along x than ``x_max`` (the far part of a table)."""

    def __init__(self, x_max: float) -> None:
        self.x_max = x_max

    def solve(self, release: Pose, q: np.ndarray, rng: np.random.Generator) -> object:
        from types import SimpleNamespace

        return SimpleNamespace(success=float(release.position[0]) < self.x_max, q=np.zeros(7))


def test_where_every_roomy_site_fails_the_least_crowded_places_are_tried() -> None:
    from collections import Counter

    from placebench.placing.thesis_placer import ThesisPlacer
    from tests.test_placing import box_model

    model = box_model()  # 6 x 10 x 16 cm
    poses = STABLE_POSE.create("bbox").compute(model, GripperModel.none())
    free = np.zeros((40, 40), dtype=bool)
    free[28:38, 12:22] = True  # a 20 cm patch far along x: room for the small face
    free[4:9, 4:9] = True  # a 10 cm patch near the arm: room for no face with its margin
    surface = table(free)
    x_max = float(surface.free_space.origin[0] + 20 * CELL)  # the arm reaches only the near part
    args = (_World(), _IKBeyond(x_max), np.zeros(7), surface)
    placer = ThesisPlacer(site=SITE.create("clearance"))
    assert placer.search.ranked(*args, poses, model, np.random.default_rng(0), Counter()) == []  # type: ignore[arg-type]
    failures: Counter[str] = Counter()
    found, had_sites = placer.search.search(*args, poses, model, np.random.default_rng(0), failures)  # type: ignore[arg-type]
    assert had_sites
    assert failures["ik_failed"] > 0  # the roomy sites were tried first
    assert found
    assert all(c.site.crowded for c in found)
    assert all(c.release.position[0] < x_max for c in found)  # in the near patch
    # The thesis's selection offers no crowded places: where its sites fail, it tries nothing more.
    thesis = ThesisPlacer(site=SITE.create("any-reachable"))
    nowhere = (_World(), _IKBeyond(-math.inf), np.zeros(7), surface)
    alone: Counter[str] = Counter()
    assert thesis.search.ranked(*nowhere, poses, model, np.random.default_rng(0), alone) == []  # type: ignore[arg-type]
    both: Counter[str] = Counter()
    assert thesis.search.search(*nowhere, poses, model, np.random.default_rng(0), both) == ([], True)  # type: ignore[arg-type]
    assert both == alone
