"""Approach ``room-around``: where no room is seen from the first side, look from the others."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import placebench.motion.approach as approach
from placebench.geometry.pose import PlanarPose
from placebench.motion.base_planner import BasePathError
from placebench.motion.room_approach import RoomApproach
from placebench.motion.room_around import RoomAroundApproach
from placebench.perception.surface import Surface
from placebench.pipeline.catalog import APPROACH
from tests.test_drive_in import _Base, _Planner
from tests.test_placing import table
from tests.test_room_approach import FOOTPRINT

#: Free only by the middle of the far edge (x = 1.4 m), 0.8 m beyond the near one.
FAR = np.zeros((40, 40), dtype=bool)
FAR[30:, 12:28] = True


class _Walls(_Planner):
    """Refuses every path to a goal beyond y = -0.9 m (a wall along that side of the table)."""

    def __call__(
        self, robot: object, goal: PlanarPose, obstacles: object, radius: float | None = None
    ) -> None:
        if goal.y < -0.9:
            raise BasePathError("no path")
        super().__call__(robot, goal, obstacles, radius)


def run(
    approacher: RoomApproach, monkeypatch: pytest.MonkeyPatch, wall: bool = False
) -> tuple[object, _Base, list[PlanarPose]]:
    """Runs ``approacher`` on a table seen full from everywhere but beyond its far edge."""
    base = _Base()
    looked_from: list[PlanarPose] = []

    def look_again(self: object, robot: object, surface: Surface, rng: object) -> Surface:
        looked_from.append(base.at)
        return table(FAR) if base.at.x > 1.4 else surface

    monkeypatch.setattr(approach, "drive_to", (_Walls if wall else _Planner)(base, []))
    monkeypatch.setattr(RoomApproach, "look_again", look_again)
    robot = SimpleNamespace(base=base, head=SimpleNamespace(look_at=lambda target: None))
    context = SimpleNamespace(seen=np.zeros((0, 3)), side=None, footprint=FOOTPRINT)
    surface = table(np.zeros((40, 40), dtype=bool))
    return approacher.run(robot, surface, context, np.random.default_rng(0)), base, looked_from  # type: ignore[arg-type]


def test_room_alone_stays_where_it_sees_no_room(monkeypatch: pytest.MonkeyPatch) -> None:
    result, base, looked_from = run(RoomApproach(), monkeypatch)
    assert len(looked_from) == 1
    assert base.at.x < 0.61  # before the near edge
    assert result.goal == base.at  # type: ignore[attr-defined]


def test_room_around_looks_from_the_other_sides_and_stays_where_room_is_in_reach(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    result, base, looked_from = run(RoomAroundApproach(), monkeypatch)
    # The near side, then the two lateral edges (nearer), then the far edge, where room is seen.
    assert len(looked_from) == 4
    assert [abs(p.yaw) for p in looked_from[1:3]] == pytest.approx([math.pi / 2] * 2)
    assert base.at.x == pytest.approx(1.39 + approach.STANDOFF)
    assert abs(base.at.yaw) == pytest.approx(math.pi)
    assert result.goal == base.at  # type: ignore[attr-defined]
    assert result.reached  # type: ignore[attr-defined]
    assert result.surface.free_space.free.any()  # type: ignore[attr-defined]


def test_an_edge_without_a_path_is_passed_over_and_the_base_goes_back_in(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The first lateral edge's turning point has no way to it: back in, then the next edges."""
    result, base, looked_from = run(RoomAroundApproach(), monkeypatch, wall=True)
    assert len(looked_from) == 3  # the near side, the other lateral edge, the far edge
    assert all(p.y > -0.9 for p in looked_from)
    assert base.at.x > 1.4
    assert result.reached  # type: ignore[attr-defined]


def test_room_around_is_registered() -> None:
    assert "room-around" in APPROACH.names()
