"""The placing judge on constructed final states (each rule of benchmark version 1)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from placebench.config import load_suite
from placebench.evaluation.placing_judge import judge_placing
from placebench.evaluation.trial_monitor import TrialMonitor
from placebench.geometry.pose import PlanarPose, Pose
from placebench.outcomes import FailureReason
from placebench.robot.driver import RobotDriver
from placebench.scene.ground_truth import quaternion_for_normal, stable_poses
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import HELD_BODY, START_KEYFRAME, TrialScene
from placebench.sim.simulation import Simulation


class Bench:
    """A trial scene with the judge's monitor, the gripper open and the object free."""

    def __init__(self, scene: TrialScene) -> None:
        self.scene = scene
        self.sim = Simulation(scene.model)
        self.sim.reset(START_KEYFRAME)
        self.driver = RobotDriver(self.sim)
        self.monitor = TrialMonitor(scene.model, HELD_BODY)
        self.sim.add_controller(self.monitor)
        m = scene.model
        self.held = m.body(HELD_BODY).id
        self.qadr = int(m.jnt_qposadr[m.body_jntadr[self.held]])
        self.dadr = int(m.jnt_dofadr[m.body_jntadr[self.held]])

    def put(self, xy: tuple[float, float], height: float, quat: np.ndarray) -> Pose:
        """Sets the held object resting (lowest point at ``height``) at ``xy``."""
        assert self.scene.held is not None
        verts = Pose.from_arrays(np.zeros(3), quat).transform_points(self.scene.held.mesh.vertices)
        pos = np.array([xy[0], xy[1], height - verts[:, 2].min() + 0.0005])
        d = self.sim.data
        d.qpos[self.qadr : self.qadr + 3] = pos
        d.qpos[self.qadr + 3 : self.qadr + 7] = quat
        d.qvel[self.dadr : self.dadr + 6] = 0.0
        self.sim.forward()
        return Pose.from_arrays(pos, quat)

    def let_go(self) -> None:
        """Opens the gripper (the object stays in it)."""
        side = self.scene.truth.side
        assert side is not None
        self.driver.gripper(side).open()

    def resting_quat(self) -> np.ndarray:
        assert self.scene.held is not None
        return quaternion_for_normal(stable_poses(self.scene.held)[0].support_normal, 0.3)

    def on_table(self) -> Pose:
        surface = self.scene.truth.surfaces[0]
        self.let_go()
        self.monitor.watch_collisions = False
        return self.put(tuple(surface.centroid), surface.height, self.resting_quat())

    def judge(self, intended: Pose, surface: str | None = "default"):  # type: ignore[no-untyped-def]
        body = self.scene.truth.surfaces[0].body if surface == "default" else surface
        return judge_placing(self.sim, self.scene.truth, self.monitor, self.sim.time, intended, body)


@pytest.fixture
def bench() -> Bench:
    return Bench(generate_scene(load_suite("basic"), 0))


def test_an_object_set_down_on_the_table_is_a_success(bench: Bench) -> None:
    verdict = bench.judge(bench.on_table())
    assert verdict.success, verdict
    assert verdict.failure is None
    assert verdict.resting_on == (bench.scene.truth.surfaces[0].body,)
    assert verdict.settled
    assert verdict.rotation < math.radians(1.0)


def test_a_turned_object_is_the_wrong_pose(bench: Bench) -> None:
    placed = bench.on_table()
    turn = Pose.from_arrays(np.zeros(3), [math.cos(math.radians(7.5)), 0, 0, math.sin(math.radians(7.5))])
    verdict = bench.judge(Pose(placed.position, (placed @ turn).quaternion))  # intended 15 deg off
    assert verdict.failure is FailureReason.WRONG_POSE
    assert verdict.rotation == pytest.approx(math.radians(15.0), abs=math.radians(1.0))


def test_an_object_on_the_floor_fell_off(bench: Bench) -> None:
    bench.let_go()
    bench.monitor.watch_collisions = False
    placed = bench.put((-1.0, 1.0), 0.0, bench.resting_quat())
    assert bench.judge(placed).failure is FailureReason.FELL_OFF


def test_an_object_on_another_surface_than_the_chosen_one(bench: Bench) -> None:
    # The robot's surface matched no true surface (None), but the object rests on one.
    assert bench.judge(bench.on_table(), surface=None).failure is FailureReason.WRONG_SURFACE


def test_an_object_still_in_the_hand_was_not_released(bench: Bench) -> None:
    d = bench.sim.data
    held = Pose.from_arrays(d.xpos[bench.held].copy(), d.xquat[bench.held].copy())
    assert bench.judge(held).failure is FailureReason.NOT_RELEASED


def test_an_object_let_go_onto_the_robots_base_fell_off(bench: Bench) -> None:
    """Off the table and resting on the base's top (it touches no gripper): it fell off; it was
    released."""
    bench.let_go()
    bench.monitor.watch_collisions = False
    m, d = bench.sim.model, bench.sim.data
    base = d.xpos[m.body("base_link").id]
    hit = np.zeros(1, dtype=np.int32)
    above = np.array([base[0] + 0.17, base[1], 2.0])  # the top's front half, before the torso
    depth = mujoco.mj_ray(m, d, above, np.array([0.0, 0.0, -1.0]), None, 1, bench.held, hit)
    assert m.body(int(m.geom_bodyid[hit[0]])).name == "base_link"
    placed = bench.put((float(above[0]), float(above[1])), 2.0 - depth, bench.resting_quat())
    verdict = bench.judge(placed)
    assert "base_link" in verdict.resting_on
    assert verdict.failure is FailureReason.FELL_OFF


def test_a_toppling_object_is_not_a_success(bench: Bench) -> None:
    surface = bench.scene.truth.surfaces[0]
    bench.let_go()
    bench.monitor.watch_collisions = False
    q = bench.resting_quat()
    tilt = np.zeros(4)
    mujoco.mju_mulQuat(tilt, np.array([math.cos(0.4), math.sin(0.4), 0.0, 0.0]), q)  # 46 deg on an edge
    placed = bench.put(tuple(surface.centroid), surface.height, tilt)
    verdict = bench.judge(placed)
    assert verdict.failure in (FailureReason.WRONG_POSE, FailureReason.UNSTABLE_AFTER_RELEASE)
    assert not verdict.success


def test_the_robot_bumping_the_table_is_a_collision(bench: Bench) -> None:
    surface = bench.scene.truth.surfaces[0]
    x, y = surface.centroid
    bench.driver.base.go_to(PlanarPose(float(x), float(y), 0.0), timeout=6.0)  # drive into the table
    assert bench.monitor.collisions, "the monitor saw no contact"
    assert surface.body in bench.monitor.collisions
    assert bench.judge(bench.on_table()).failure is FailureReason.COLLISION


def _clutter_bench() -> Bench:
    cfg = load_suite("clutter")
    trial = next(t for t in range(5) if cfg.clutter.levels[t % 5] > 0)
    return Bench(generate_scene(cfg, trial))


def test_moved_clutter_is_disturbed() -> None:
    bench = _clutter_bench()
    surface = bench.scene.truth.surfaces[0]
    # The free spot: of points halfway between the centroid and the corners, the farthest from clutter.
    spots = [0.5 * (surface.centroid + v) for v in surface.polygon]
    taken = np.array([c.position[:2] for c in bench.scene.truth.clutter])
    spot = max(spots, key=lambda p: float(np.min(np.linalg.norm(taken - p, axis=1))))
    bench.let_go()
    bench.monitor.watch_collisions = False
    placed = bench.put(tuple(spot), surface.height, bench.resting_quat())
    assert bench.judge(placed).success
    item = bench.scene.truth.clutter[0]
    m = bench.scene.model
    jnt = m.body_jntadr[m.body(item.body).id]
    bench.sim.data.qpos[m.jnt_qposadr[jnt]] += 0.05
    bench.sim.forward()
    verdict = bench.judge(placed)
    assert verdict.failure is FailureReason.CLUTTER_DISTURBED
    assert verdict.clutter_moved == pytest.approx(0.05, abs=0.01)


def test_an_object_on_clutter_is_not_on_the_surface() -> None:
    # Clutter trial 2: a tuna can set on a gelatin box (clutter item 1) stays there.
    bench = Bench(generate_scene(load_suite("clutter"), 2))
    m, d = bench.scene.model, bench.sim.data
    item = bench.scene.truth.clutter[1]  # its top found by a ray from above
    geom = np.zeros(1, dtype=np.int32)
    start = np.array([item.position[0], item.position[1], 2.0])
    drop = mujoco.mj_ray(m, d, start, np.array([0.0, 0.0, -1.0]), None, 1, m.body(HELD_BODY).id, geom)
    assert m.geom_bodyid[geom[0]] == m.body(item.body).id
    bench.let_go()
    bench.monitor.watch_collisions = False
    placed = bench.put(tuple(item.position[:2]), 2.0 - drop, bench.resting_quat())
    verdict = bench.judge(placed)
    assert verdict.failure is FailureReason.ON_CLUTTER, verdict


def test_what_the_held_object_strikes_is_recorded_not_judged() -> None:
    bench = _clutter_bench()
    m, d = bench.scene.model, bench.sim.data
    item = bench.scene.truth.clutter[0]
    joint = m.body_jntadr[m.body(item.body).id]
    # A clutter object dropped from 15 cm onto the object in the gripper.
    qadr, dadr = m.jnt_qposadr[joint], m.jnt_dofadr[joint]
    d.qpos[qadr : qadr + 3] = d.xpos[bench.held] + np.array([0.0, 0.0, 0.15])
    d.qvel[dadr : dadr + 6] = 0.0
    bench.sim.forward()
    bench.sim.run_for(0.6)
    assert bench.monitor.object_contacts[item.body] > 0
    assert item.body in bench.monitor.object_struck()
    assert item.body not in bench.monitor.object_struck(set_on=item.body)
    assert item.body not in bench.monitor.object_struck(set_on=("table0", item.body))
    # The verdict carries it (the environments' users read the verdict, not a row).
    bench.let_go()
    bench.monitor.watch_collisions = False
    surface = bench.scene.truth.surfaces[0]
    verdict = bench.judge(bench.put(tuple(surface.centroid), surface.height, bench.resting_quat()))
    assert item.body in verdict.object_struck


def test_an_object_resting_out_of_the_hand_strikes_nothing(bench: Bench) -> None:
    placed = bench.on_table()
    bench.monitor.watch_collisions = True  # the table under it, but no gripper on it
    bench.sim.run_for(0.5)
    assert not bench.monitor.object_contacts
    assert bench.judge(placed).success
