"""The placer's world model: fine voxels where the object goes down, the opened fingers' world."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from placebench.placing.world_model import NEAR_SURFACE_HEIGHT, near_surface, planning_world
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
