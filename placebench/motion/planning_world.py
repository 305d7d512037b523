"""The planning world: what the robot believes is around its arm, for collision checking.

A MuJoCo model that is never the simulated world: the robot's own MJCF with every joint but one
arm's seven frozen at their current values (base pose, torso, head, other arm, finger gap), plus
what the robot has sensed or been told: the placement surface as a box or mesh, obstacles as
occupied voxels (boxes) from its self-filtered clouds, and the held object's collision mesh attached
to the palm. Frames: the world (odometry) frame, as the sensed clouds.
"""

from __future__ import annotations

import copy
import functools
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import pairwise

import mujoco
import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.point_cloud import voxel_downsample_indices
from placebench.geometry.pose import Pose, quat_angle
from placebench.robot.limits import ARM_REACH
from placebench.robot.model import pr2_xml
from placebench.robot.names import ArmNames, Side
from placebench.robot.sensors import JointStates
from placebench.sim.mjcf import compile_spec

#: Group and contact bits of obstacles in the planning model.
OBSTACLE_GROUP = 1
#: Body (and geom) name of the held object attached to the palm.
ATTACHED_BODY = "attached_object"


@dataclass(frozen=True)
class BoxObstacle:
    """A box obstacle in the world frame.

    Attributes:
        center: Centre, shape (3,), metres.
        half_extents: Half sizes, shape (3,), metres.
        quaternion: Orientation ``(w, x, y, z)``.
    """

    center: NDArray[np.float64]
    half_extents: NDArray[np.float64]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


def voxel_obstacles(points: ArrayLike, voxel: float = 0.03) -> list[BoxObstacle]:
    """Occupied voxels of a (self-filtered, world-frame) cloud as box obstacles."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        return []
    keys = np.unique(np.floor(pts[voxel_downsample_indices(pts, voxel)] / voxel).astype(int), axis=0)
    half = np.full(3, voxel / 2.0)
    return [BoxObstacle((k + 0.5) * voxel, half) for k in keys]


class PlanningWorld:
    """Collision checking of one arm's configurations against the believed world.

    Args:
        states: The robot's joint states (fix every joint but the arm's).
        side: The arm that moves.
        obstacles: Box obstacles (surface slabs, voxels), world frame.
        meshes: Convex mesh obstacles ``(vertices (V, 3), name)``, world frame.
        attached: The held object's collision mesh in the tool frame, if any.
        clearance: Room the arm and the held object must keep from every obstacle, metres: a
            configuration closer than this to an obstacle is in collision (0: touching is).
            MuJoCo reports the near pairs through the obstacle geoms' ``margin``.
    """

    def __init__(
        self,
        states: JointStates,
        side: Side,
        obstacles: Sequence[BoxObstacle] = (),
        meshes: Sequence[trimesh.Trimesh] = (),
        attached: trimesh.Trimesh | None = None,
        clearance: float = 0.0,
    ) -> None:
        if clearance < 0:
            raise ValueError(f"clearance must be >= 0 m, got {clearance}")
        self.side = side
        #: Room kept from every obstacle, metres.
        self.clearance = float(clearance)
        #: Shortfall of that room tolerated everywhere (:meth:`tolerating`), metres.
        self.tolerance = 0.0
        self.names = ArmNames.of(side)
        values = dict(zip(states.names, states.positions, strict=True))
        #: The moving arm's finger gap (from its finger joints), metres.
        self.finger_gap = float(sum(values.get(j, 0.0) for j in self.names.finger_joints))
        template, frozen = frozen_robot(side)
        spec = template.copy()
        # Bake each frozen joint's value into its body's pose, in the model's joint order.
        for joint in frozen:
            body = spec.body(joint.body)
            q = float(values.get(joint.name, 0.0))
            if joint.slide:
                rot = np.zeros(9)
                mujoco.mju_quat2Mat(rot, np.asarray(body.quat, dtype=float))
                body.pos = (np.asarray(body.pos) + rot.reshape(3, 3) @ (joint.axis * q)).tolist()
            else:
                dq = np.zeros(4)
                mujoco.mju_axisAngle2Quat(dq, joint.axis, q)
                out = np.zeros(4)
                mujoco.mju_mulQuat(out, np.asarray(body.quat, dtype=float), dq)
                body.quat = out.tolist()
        for i, ob in enumerate(obstacles):
            spec.worldbody.add_geom(
                name=f"obstacle{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=list(ob.half_extents),
                pos=list(ob.center),
                quat=list(ob.quaternion),
                group=OBSTACLE_GROUP,
                margin=self.clearance,
            )
        for i, mesh in enumerate(meshes):
            asset = spec.add_mesh(name=f"obstacle_mesh{i}")
            asset.uservert = np.asarray(mesh.vertices).reshape(-1).tolist()
            spec.worldbody.add_geom(
                name=f"obstacle_mesh{i}",
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=f"obstacle_mesh{i}",
                group=OBSTACLE_GROUP,
                margin=self.clearance,
            )
        if attached is not None:
            # The held object rides in its own body at the tool frame; it touches the fingers
            # that hold it by design, so it is excluded from the whole gripper.
            palm = spec.body(self.names.palm_body)
            asset = spec.add_mesh(name="attached_object")
            asset.uservert = np.asarray(attached.vertices).reshape(-1).tolist()
            holder = palm.add_body(name=ATTACHED_BODY, pos=list(spec.site(self.names.tool_frame).pos))
            holder.add_geom(
                name=ATTACHED_BODY,
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname="attached_object",
                group=3,
                density=0.0,
            )
            for body in (self.names.palm_body, *self.names.finger_bodies):
                spec.add_exclude(bodyname1=ATTACHED_BODY, bodyname2=body)
        self.model = compile_spec(spec)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in self.names.joints])
        lim = np.array([m.jnt_limited[m.joint(j).id] for j in self.names.joints], dtype=bool)
        rng = np.array([m.jnt_range[m.joint(j).id] for j in self.names.joints])
        self.lower = np.where(lim, rng[:, 0], -np.pi)
        self.upper = np.where(lim, rng[:, 1], np.pi)
        self.tool_site = m.site(self.names.tool_frame).id
        self.checks = 0

    def tool_pose(self, q: ArrayLike) -> Pose:
        """Tool-frame pose (world) at arm configuration ``q``."""
        self.data.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return Pose.from_matrix(self.data.site_xpos[self.tool_site], self.data.site_xmat[self.tool_site])

    def tool_sweep(self, a: ArrayLike, b: ArrayLike, resolution: float) -> tuple[float, float]:
        """How far the tool strays from a straight move on the joint-space segment ``a`` -> ``b``.

        The arm follows a joint-space segment, not the tool's straight line between its ends.
        Between two solutions on one branch of the arm, a few centimetres apart, the two agree
        within millimetres; between two branches the wrist swings the tool far off the line and
        turns it (``full`` trial 58 at f56c278: a descent of 10 cm swung a held bottle 18 cm up,
        24 cm above its release, and turned it 100 deg).

        Args:
            a: Joints at the start, shape (7,), radians.
            b: Joints at the end, shape (7,), radians.
            resolution: The largest joint-space step between the configurations measured, radians.

        Returns:
            The largest distance of the tool frame's origin from the straight segment between
            its ends (metres), and the largest angle of the tool frame from its orientation at
            ``a`` (radians).
        """
        qa, qb = np.asarray(a, float), np.asarray(b, float)
        n = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / resolution)))
        start, end = self.tool_pose(qa), self.tool_pose(qb)
        line = end.position - start.position
        length2 = float(line @ line)
        off = turn = 0.0
        for i in range(1, n):
            here = self.tool_pose(qa + (qb - qa) * (i / n))
            rel = here.position - start.position
            s = min(1.0, max(0.0, float(rel @ line) / length2)) if length2 > 0.0 else 0.0
            off = max(off, float(np.linalg.norm(rel - s * line)))
            turn = max(turn, quat_angle(start.quaternion, here.quaternion))
        return off, max(turn, quat_angle(start.quaternion, end.quaternion))

    def shoulder_position(self, q: ArrayLike) -> NDArray[np.float64]:
        """World position of the moving arm's shoulder (its first joint's link) at ``q``, shape (3,)."""
        self.tool_pose(q)
        link = self.names.joints[0].replace("_joint", "_link")
        return self.data.xpos[self.model.body(link).id].copy()

    def in_collision(self, q: ArrayLike, margin: float = 0.0) -> bool:
        """Whether ``q`` comes within :attr:`clearance` of an obstacle, hits the robot or leaves limits.

        Args:
            q: The arm's joint positions, shape (7,), radians.
            margin: Penetration tolerated, metres (the clearance is lowered by it).
        """
        qq = np.asarray(q, dtype=float)
        self.checks += 1
        if np.any(qq < self.lower - 1e-9) or np.any(qq > self.upper + 1e-9):
            return True
        n = self._contacts(qq)
        return n > 0 and bool(np.any(self.data.contact.dist[:n] < self.clearance - self.tolerance - margin))

    def room(self, q: ArrayLike) -> float:
        """The room between configuration ``q`` and the nearest obstacle, metres.

        At most :attr:`clearance` (what the obstacles' margins report; :attr:`clearance` where
        nothing is nearer), at most 0 where the arm touches an obstacle or the robot itself.
        """
        n = self._contacts(np.asarray(q, dtype=float))
        return float(min(self.clearance, *self.data.contact.dist[:n])) if n else self.clearance

    def _contacts(self, q: NDArray[np.float64]) -> int:
        """The number of contacts at arm configuration ``q``, in ``self.data.contact``.

        Near pairs within the obstacles' margin count too.
        """
        d = self.data
        d.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_collision(self.model, d)
        return int(d.ncon)

    def with_clearance(self, clearance: float) -> PlanningWorld:
        """This world keeping ``clearance`` (at most its own: its obstacles' margins), metres.

        The two share the model and data (check from one thread); each counts its own checks.
        """
        if not 0.0 <= clearance <= self.clearance + 1e-12:
            raise ValueError(f"clearance must be within [0, {self.clearance}] m, got {clearance}")
        kept = copy.copy(self)
        kept.clearance = float(clearance)
        kept.checks = 0
        return kept

    def tolerating(self, shortfall: float) -> PlanningWorld:
        """This world, its configurations checked ``shortfall`` short of its clearance, metres.

        For a plan from where the arm already is: its model's voxels reach up to a voxel's
        half-diagonal past the points they stand for, and a start a millimetre deep in one could
        not be planned from (:func:`placebench.placing.arm_moves.planned`). Shares the model
        and data, as :meth:`with_clearance`.
        """
        if shortfall < 0:
            raise ValueError(f"shortfall must be >= 0 m, got {shortfall}")
        kept = copy.copy(self)
        kept.tolerance = float(shortfall)
        kept.checks = 0
        return kept

    def segment_free(self, a: ArrayLike, b: ArrayLike, resolution: float) -> bool:
        """Whether the straight joint-space segment a -> b is collision-free at ``resolution``.

        The resolution bounds the joint-space step (radians); :func:`joint_step_for` converts a
        Cartesian resolution.
        """
        qa, qb = np.asarray(a, float), np.asarray(b, float)
        n = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / resolution)))
        # The end first, then coarse-to-fine (bisection order): a blocked segment fails early.
        return all(not self.in_collision(qa + (qb - qa) * (i / n)) for i in _bisection_order(n))

    def path_free(self, path: Iterable[ArrayLike], resolution: float) -> bool:
        """Whether every segment of ``path`` (joint waypoints, in order) is free (:meth:`segment_free`)."""
        return all(self.segment_free(a, b, resolution) for a, b in pairwise(path))


def _bisection_order(n: int) -> list[int]:
    """The indices 1..n, the last first, then midpoints of ever finer halvings."""
    order = [n]
    intervals = deque([(0, n)])
    while intervals:  # breadth first: every halving level before the next
        lo, hi = intervals.popleft()
        if hi - lo < 2:
            continue
        mid = (lo + hi) // 2
        order.append(mid)
        intervals.extend([(lo, mid), (mid, hi)])
    return order


def joint_step_for(cartesian: float) -> float:
    """A joint-space step (rad) that moves no arm point farther than ``cartesian`` metres."""
    return cartesian / ARM_REACH


@dataclass(frozen=True)
class FrozenJoint:
    """A robot joint the planning model freezes: its value goes into its body's pose."""

    name: str
    body: str
    slide: bool
    axis: NDArray[np.float64]


@functools.cache
def frozen_robot(side: Side) -> tuple[mujoco.MjSpec, tuple[FrozenJoint, ...]]:
    """The robot's MJCF with every joint but ``side``'s arm removed (made once per process).

    Also without equalities, actuators, tendons, sensors and keyframes, and with the parent-child
    contact exclusions that welding the frozen links to the world would lose. Returns the spec
    (copy it before changing it) and the frozen joints, in the model's order, whose values each
    planning world bakes into their bodies' poses (hinge and slide joints; the PR2 has no other
    kind below its fixed base).
    """
    names = ArmNames.of(side)
    spec = mujoco.MjSpec.from_file(str(pr2_xml()))
    frozen = []
    for joint in list(spec.joints):
        if joint.name in names.joints:
            continue
        if joint.type not in (mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_HINGE):
            raise ValueError(f"joint {joint.name!r} of the robot model is neither a hinge nor a slide")
        frozen.append(
            FrozenJoint(
                joint.name,
                joint.parent.name,
                joint.type == mujoco.mjtJoint.mjJNT_SLIDE,
                np.asarray(joint.axis, dtype=float),
            )
        )
        spec.delete(joint)
    # Frozen links are welded to the world, which disables MuJoCo's parent-child contact filter
    # for them: restore it with explicit exclusions.
    for body in spec.bodies:
        parent = body.parent
        if parent is not None and parent.name and parent.name != "world" and body.name:
            spec.add_exclude(bodyname1=parent.name, bodyname2=body.name)
    for kind in (spec.equalities, spec.actuators, spec.tendons, spec.sensors, spec.keys):
        for element in list(kind):
            spec.delete(element)
    return spec, tuple(frozen)
