"""Judging a placement (benchmark version 1, README "Design notes"), from the true final state.

Placing succeeds when the released object

1. was let go (it touches neither gripper once the arm has moved away: ``not_released``),
2. and the robot touched nothing of the scene during its motions (``collision``),
3. settled: over the 0.2 s window ending 3 s after release (or when the arm is done, if later)
   it moved < 1 mm and turned < 0.5 deg (``unstable_after_release``),
4. rests on the true placement surface the robot chose: touching it, not the floor nor any
   other part of the robot, such as the base it fell onto (``fell_off``), not another surface
   (``wrong_surface``), and not clutter (``on_clutter``),
5. turned < 10 deg between the intended pose at release and its final pose (``wrong_pose``),
6. and moved no clutter object by more than 2 cm (``clutter_disturbed``).

The intended pose is the robot's plan: the planned tool pose at release composed with the object's
true pose in the tool frame when the robot modelled it. The conditions are checked in this order
and the first violated one is the failure reason.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import mujoco
import numpy as np

from placebench.constants import PLACING, SETTLE, PlacingTolerance, SettleTolerance
from placebench.evaluation.trial_monitor import TrialMonitor, gripper_bodies
from placebench.geometry.pose import Pose, quat_angle
from placebench.outcomes import FailureReason
from placebench.robot.names import BASE_BODY
from placebench.scene.trial_scene import HELD_BODY, SceneTruth
from placebench.sim.contacts import bodies_touching
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class PlacingVerdict:
    """The judge's verdict on a released object.

    Attributes:
        success: Placing success by the benchmark's definition.
        failure: The first violated condition (None on success).
        settled: Whether the object settled within the window.
        resting_on: Names of the bodies the object rests on at the end.
        rotation: Rotation between the intended and the final pose, radians.
        clutter_moved: Largest clutter displacement, metres.
        collisions: Scene bodies the robot touched (with contact-tick counts).
        intended: The intended object pose at release (world).
        final: The final object pose (world).
        object_struck: Scene bodies the object touched while a gripper held it, but the chosen
            surface (:meth:`TrialMonitor.object_struck`); a measurement, not part of the verdict.
    """

    success: bool
    failure: FailureReason | None
    settled: bool
    resting_on: tuple[str, ...]
    rotation: float
    clutter_moved: float
    collisions: dict[str, int]
    intended: Pose
    final: Pose
    object_struck: tuple[str, ...] = ()


def _settled(monitor: TrialMonitor, end: float, tol: SettleTolerance) -> bool:
    t, pos, quat = monitor.poses_between(end - tol.window, end)
    if len(t) < 2 or t[-1] - t[0] < tol.window - 0.011:
        return False
    moved = float(np.max(np.linalg.norm(pos - pos[-1], axis=1)))
    turned = max(quat_angle(q, quat[-1]) for q in quat)
    return moved < tol.max_translation and turned < tol.max_rotation


def _touching(sim: Simulation, body: int) -> set[int]:
    """Bodies in contact with ``body``.

    Computed with sleeping off: a sleeping island has no fresh contacts.
    """
    m, d = sim.model, sim.data
    flags = int(m.opt.enableflags)
    m.opt.enableflags = flags & ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    try:
        mujoco.mj_forward(m, d)
    finally:
        m.opt.enableflags = flags
    return {int(x) for x in bodies_touching(m, d, np.arange(m.nbody) == body)}


def judge_placing(
    sim: Simulation,
    truth: SceneTruth,
    monitor: TrialMonitor,
    release_time: float,
    intended: Pose,
    surface_body: str | Collection[str] | None,
    tolerance: PlacingTolerance = PLACING,
    settle: SettleTolerance = SETTLE,
) -> PlacingVerdict:
    """Judges the final state of a trial whose object was released.

    Simulates on (robot commands unchanged) until the settle window ending ``settle.timeout``
    after release has been recorded.

    Args:
        sim: The trial's simulation, after the place stage.
        truth: The scene's ground truth.
        monitor: The trial's monitor (added to ``sim`` from the start).
        release_time: Simulated time the gripper opened, seconds.
        intended: The intended object pose at release (world).
        surface_body: Body of the true surface matched to the robot's chosen one (None if the
            robot's surface is not a true placement surface), or several bodies any of which
            counts (a policy that chose no surface: every true surface).
        tolerance: The placing rule.
        settle: The settle rule.
    """
    end = max(release_time + settle.timeout, sim.time)
    if sim.time < end:
        sim.run_for(end - sim.time)
    m, d = sim.model, sim.data
    held = m.body(HELD_BODY).id
    final = Pose.from_arrays(d.xpos[held].copy(), d.xquat[held].copy())
    touching = _touching(sim, held)
    names = tuple(sorted(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or "world" for b in touching))
    robot_root = m.body(BASE_BODY).id
    clutter = {c.body for c in truth.clutter}
    surfaces = {s.body for s in truth.surfaces}
    moved = 0.0
    for item in truth.clutter:
        moved = max(moved, float(np.linalg.norm(d.xpos[m.body(item.body).id] - item.position)))
    chosen = {surface_body} if isinstance(surface_body, str) else set(surface_body or ())
    rotation = quat_angle(intended.quaternion, final.quaternion)
    settled = _settled(monitor, end, settle)
    collisions = dict(monitor.collisions)

    on_robot = {b for b in touching if b > 0 and int(m.body_rootid[b]) == robot_root}
    failure: FailureReason | None = None
    if gripper_bodies(m)[sorted(on_robot)].any():
        failure = FailureReason.NOT_RELEASED
    elif collisions:
        failure = FailureReason.COLLISION
    elif not settled:
        failure = FailureReason.UNSTABLE_AFTER_RELEASE
    elif 0 in touching or not touching or on_robot:
        failure = FailureReason.FELL_OFF
    elif clutter & set(names):
        failure = FailureReason.ON_CLUTTER
    elif not chosen & set(names):
        failure = FailureReason.WRONG_SURFACE if surfaces & set(names) else FailureReason.FELL_OFF
    elif rotation >= tolerance.max_rotation:
        failure = FailureReason.WRONG_POSE
    elif moved > tolerance.max_clutter_motion:
        failure = FailureReason.CLUTTER_DISTURBED
    return PlacingVerdict(
        failure is None,
        failure,
        settled,
        names,
        float(rotation),
        moved,
        collisions,
        intended,
        final,
        monitor.object_struck(chosen),
    )
