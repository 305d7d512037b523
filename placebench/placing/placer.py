"""The plug-in point ``place`` and the thesis's placer (Algorithms 11 and 12).

``thesis`` turns the stable pose into gripper poses at the sites its ``site`` selection offers
(10 roll angles each), and for each candidate in order: solves IK for the release pose and for a
pre-place pose above it, checks the straight descent between them, plans to the pre-place pose,
moves there, descends along the surface normal to the planned release height (stopping early
when the arm is blocked, i.e. the object touched), opens the gripper, retreats back along the
gripper's approach axis (the thesis's Ill. 35), lifts and moves the arm aside. It stops at the
first candidate that gets executed; when none does it reports why each failed.

The placer's world model is the robot's own: the found surface as a slab, a fresh self-filtered
depth views of the surface's surroundings as voxel obstacles (minus the held object's points) and
the object model attached to the gripper. The same views (the surface's centroid and the ends of
its outline's longest diagonal), taken from where the base now stands, update the surface's
free-space map before the sites are chosen (from closer by, less of the top
hides behind what stands on it). At most ``rolls_per_site`` rolls are tried per site, the best
suited to the arm first, so that a site the arm cannot work at does not use up the IK budget.
"""

from __future__ import annotations

import abc
import itertools
import logging
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld, voxel_obstacles
from placebench.motion.rrt import PLANNER, Planner, PlannerConfig
from placebench.perception.depth_camera import DepthMode
from placebench.perception.object_model import ObjectModel
from placebench.perception.self_filter import RobotSelfModel, self_filter_mask
from placebench.perception.surface import Surface
from placebench.pipeline.failure import FailureReason
from placebench.pipeline.registry import Registry
from placebench.placing.gripper_poses import DEFAULT_ROLLS, order_rolls, placement_tool_pose, roll_angles
from placebench.placing.site_selection import SITE, PlacementSite, SiteSelector
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose

if TYPE_CHECKING:
    from placebench.pipeline.robot_interface import RobotInterface

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class PlaceConfig:
    """Parameters of the thesis's placer.

    Attributes:
        rolls: Roll angles per site (the thesis: 10).
        release_height: Height of the object's support face above the surface at release, metres.
        finger_clearance: Least height of the gripper above the surface at release (the release
            is raised when the object is held so low that its fingers would come closer), metres.
        pre_place_height: Height of the pre-place pose above the release pose, metres.
        descent_steps: IK waypoints of the straight descent.
        retreat: Distance to back out along the gripper's approach axis after release, metres.
        retreat_rise: Height gained while backing out, metres.
        lift: Height to lift the gripper after the retreat, metres.
        max_candidates: IK queries at most (sites x rolls), before giving up.
        pose_fallbacks: Alternative stable poses tried, in rank order, while the site selection
            offers no site at all for the pose before (none with room for its footprint).
        rolls_per_site: Roll angles tried at one site before moving on to the next (the rolls
            are ordered by how well the arm suits them: where the best few fail, the rest do).
        max_plans: Planner queries at most.
        ik_restarts: Random IK restarts per candidate.
        speed_scale: Fraction of the joint velocity limits for transfers.
        descent_speed: Fraction of the joint velocity limits for the descent and retreat.
        views: Head views of the surface's surroundings taken from where the base stands (the
            centroid, then the ends of the outline's longest diagonal): what they see is the
            planning world's obstacles and updates the free-space map.
        obstacle_voxel: Voxel size of the sensed obstacles, metres.
        object_margin: Points this close to the modelled held object are its own, metres.
        release_wait: Seconds to wait with the fingers open before retreating.
        contact_imbalance: Change of the difference between the pads' normal forces that means
            the object touched, newtons.
    """

    rolls: int = DEFAULT_ROLLS
    release_height: float = 0.004
    finger_clearance: float = 0.01
    pre_place_height: float = 0.10
    descent_steps: int = 4
    retreat: float = 0.10
    retreat_rise: float = 0.03
    lift: float = 0.10
    max_candidates: int = 60
    pose_fallbacks: int = 2
    rolls_per_site: int = 3
    max_plans: int = 6
    ik_restarts: int = 4
    speed_scale: float = 0.5
    descent_speed: float = 0.15
    views: int = 3
    obstacle_voxel: float = 0.03
    object_margin: float = 0.03
    release_wait: float = 0.3
    contact_imbalance: float = 6.0


@dataclass(frozen=True)
class PlaceResult:
    """Outcome of the place stage.

    Attributes:
        released: Whether the object was set down and let go.
        site: The site used (None if none).
        roll: The roll angle used, radians.
        tool_pose: The planned tool pose at release, world frame (None if not released).
        release_time: Simulated time the fingers opened, seconds.
        candidates: Candidates (site x roll) tried.
        failures: Count of each candidate failure reason.
        failure: The stage's failure reason (None when released).
        message: What happened.
        descent_blocked: Whether the descent stopped early (the object touched).
        pose_rank: Which stable pose was used: 0 the best-ranked, k the k-th alternative.
    """

    released: bool
    site: PlacementSite | None
    roll: float | None
    tool_pose: Pose | None
    release_time: float | None
    candidates: int
    failures: dict[str, int] = field(default_factory=dict)
    failure: FailureReason | None = None
    message: str = ""
    descent_blocked: bool = False
    pose_rank: int = 0

    @staticmethod
    def not_released(
        candidates: int, failures: dict[str, int], reason: FailureReason, message: str
    ) -> PlaceResult:
        """The outcome when no candidate got as far as being executed."""
        return PlaceResult(False, None, None, None, None, candidates, failures, reason, message)


class Placer(abc.ABC):
    """Plug-in point ``place``: set the held object down on the surface in the stable pose."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        pose: StablePose,
        model: ObjectModel,
        rng: np.random.Generator,
        alternatives: Sequence[StablePose] = (),
    ) -> PlaceResult:
        """Places the object held by ``side`` (the base already stands at the surface).

        Args:
            robot: The robot.
            side: The gripper holding the object.
            surface: The found surface.
            pose: The stable pose to set the object down in (tool frame).
            model: The modelled object (tool frame).
            rng: The trial's generator (IK restarts, planner).
            alternatives: The next-ranked stable poses, best first, for a placer that may fall
                back on one where its site selection finds no place for ``pose``.
        """


PLACE = Registry[Placer]("place", Placer)  # type: ignore[type-abstract]


@dataclass(frozen=True)
class _Candidate:
    site: PlacementSite
    roll: float
    release: Pose
    q_release: NDArray[np.float64]
    q_pre: NDArray[np.float64]
    pose_rank: int = 0


@PLACE.register("thesis", "the thesis's Algorithms 11-12: sites x 10 rolls, IK, plan, descend, release")
class ThesisPlacer(Placer):
    """The thesis's placer (see the module docstring).

    Args:
        site: The site selection (default ``any-reachable``), an instance or a registered name.
        planner: The arm planner (default ``rrt-connect``), an instance or a registered name.
        config: Placer parameters.
    """

    name = "thesis"

    def __init__(
        self,
        site: SiteSelector | str = "any-reachable",
        planner: Planner | str = "rrt-connect",
        config: PlaceConfig | None = None,
    ) -> None:
        self.site = SITE.create(site) if isinstance(site, str) else site
        self.planner = PLANNER.get(planner)(PlannerConfig()) if isinstance(planner, str) else planner
        self.config = config or PlaceConfig()
        self._self_model = RobotSelfModel()

    # -- the robot's world model --------------------------------------------------------------

    def sensed_view(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        model: ObjectModel,
        rng: np.random.Generator,
    ) -> NDArray[np.float64]:
        """Fresh self-filtered views of the surface from where the robot now stands, minus the held object.

        Returns:
            Points, shape (N, 3), world frame.
        """
        views = []
        for target in surface.survey_points()[: self.config.views]:
            robot.head.look_at(target)
            frame = robot.capture(rng, DepthMode.NORMAL)
            pts, _ = frame.world_points()
            self._self_model.update(robot.joint_states())
            views.append(pts[self_filter_mask(self._self_model, pts)])
        pts = np.vstack(views)
        if len(pts) == 0:
            return pts
        # The held object's own points: near the modelled object at the current tool pose.
        tool = robot.arm(side).tool_pose()
        local = tool.inverse().transform_points(pts)
        hull = model.hull
        inside = np.max(local @ hull.normals.T + hull.offsets, axis=1) < self.config.object_margin
        return pts[~inside]

    @staticmethod
    def obstacles_in(view: NDArray[np.float64], surface: Surface) -> NDArray[np.float64]:
        """The points of ``view`` that are obstacles: neither the floor nor the surface itself."""
        if len(view) == 0:
            return view
        height = surface.plane.distances(view)
        return view[(view[:, 2] > 0.05) & (np.abs(height) > 0.015)]

    def planning_world(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        obstacles: NDArray[np.float64],
        attached: ObjectModel | None,
        placed: Pose | None = None,
    ) -> PlanningWorld:
        """The planning world: surface slab, voxel obstacles, attached (or placed) object."""
        boxes = voxel_obstacles(obstacles, self.config.obstacle_voxel)
        meshes = [surface.collision_mesh()]
        if placed is not None and attached is not None:
            verts = placed.transform_points(np.asarray(attached.collision_mesh.vertices))
            meshes.append(trimesh.Trimesh(verts).convex_hull)
            attached = None
        mesh_attached = attached.collision_mesh if attached is not None else None
        return PlanningWorld(robot.joint_states(), side, boxes, meshes, mesh_attached)

    # -- candidates -----------------------------------------------------------------------------

    def candidates(
        self,
        world: PlanningWorld,
        ik: ArmIK,
        q_now: NDArray[np.float64],
        surface: Surface,
        pose: StablePose,
        model: ObjectModel,
        rng: np.random.Generator,
        failures: Counter[str],
    ) -> list[_Candidate]:
        """Feasible candidates in order (IK for release and pre-place, straight descent free)."""
        cfg = self.config
        shoulder = world.shoulder_position(q_now)
        lift = self.release_lift(pose, GripperModel.for_gap(world.finger_gap))
        sites = self.site.select(surface, pose, model, shoulder)
        found: list[_Candidate] = []
        tried = 0
        for site in sites:
            rolls = order_rolls(
                pose, site.position, site.normal, site.rolls or roll_angles(cfg.rolls), shoulder
            )
            for roll in rolls[: cfg.rolls_per_site]:
                if tried >= cfg.max_candidates:
                    return found
                tried += 1
                release = placement_tool_pose(pose, site.position, site.normal, roll, lift)
                sol = ik.solve(release, q_now, rng)
                if not sol.success:
                    failures[FailureReason.IK_FAILED.value] += 1
                    continue
                pre = Pose.from_matrix(
                    release.position + cfg.pre_place_height * site.normal, release.rotation
                )
                sol_pre = ik.solve(pre, sol.q, rng)
                if not sol_pre.success:
                    failures[FailureReason.IK_FAILED.value] += 1
                    continue
                if not world.segment_free(sol_pre.q, sol.q, self.planner.config.resolution):
                    failures[FailureReason.PLAN_FAILED.value] += 1
                    continue
                found.append(_Candidate(site, roll, release, sol.q, sol_pre.q))
                if len(found) >= cfg.max_plans:
                    return found
                break  # one roll per site is enough: the next site is a different choice
        return found

    def ranked_candidates(
        self,
        world: PlanningWorld,
        ik: ArmIK,
        q_now: NDArray[np.float64],
        surface: Surface,
        poses: Sequence[StablePose],
        model: ObjectModel,
        rng: np.random.Generator,
        failures: Counter[str],
    ) -> list[_Candidate]:
        """The candidates of the first of ``poses`` (best first) the site selection offers a site for.

        A pose whose footprint has no room anywhere in reach gets no site, and the next-ranked pose
        is tried; once sites are offered, their candidates are the answer (even if none passes).
        """
        found: list[_Candidate] = []
        for rank, pose in enumerate(poses):
            found = self.candidates(world, ik, q_now, surface, pose, model, rng, failures)
            if found or failures:  # sites were offered: this pose had room
                return [replace(c, pose_rank=rank) for c in found]
            logger.debug("no site for stable pose %d of %d", rank, len(poses))
        return found

    def release_lift(self, pose: StablePose, gripper: GripperModel) -> float:
        """Height of the support face above the surface at release, metres.

        The configured release height, raised where the gripper would come closer to the surface
        than the finger clearance (an object held near its support face).
        """
        corners = gripper.corners()
        if len(corners) == 0:
            return self.config.release_height
        lowest = float(np.min(corners @ pose.normal + pose.offset))  # gripper height above the face
        return max(self.config.release_height, self.config.finger_clearance - lowest)

    def guarded_descent(self, robot: RobotInterface, side: Side, path: NDArray[np.float64]) -> bool:
        """Descends along ``path``, stopping when the object touches; returns whether it touched.

        Contact is read from the gripper's pads: an object that meets the surface is pushed up in
        the grip and turns in it, which unbalances the two pads' normal forces.
        """
        gripper = robot.gripper(side)
        f0 = np.asarray(gripper.pad_forces())
        duration = robot.start_path(side, path, self.config.descent_speed)
        end = robot.time + duration + 0.5
        while robot.time < end:
            robot.wait(0.01)
            f = np.asarray(gripper.pad_forces())
            if abs((f[0] - f[1]) - (f0[0] - f0[1])) > self.config.contact_imbalance:
                robot.hold_arm(side)
                return True
        return False

    def _straight_path(
        self,
        q0: NDArray[np.float64],
        start: Pose,
        moves: tuple[NDArray[np.float64], ...],
        ik: ArmIK,
        rng: np.random.Generator,
    ) -> list[NDArray[np.float64]]:
        """Joint waypoints moving the tool in straight steps by each of ``moves`` in turn."""
        path = [q0]
        position = start.position.copy()
        for move in moves:
            for k in range(1, self.config.descent_steps + 1):
                target = Pose.from_matrix(position + move * (k / self.config.descent_steps), start.rotation)
                sol = ik.solve(target, path[-1], rng)
                if not sol.success:
                    return path
                path.append(sol.q)
            position = position + move
        return path

    def descent_path(self, ik: ArmIK, candidate: _Candidate, rng: np.random.Generator) -> NDArray[np.float64]:
        """Joint waypoints of a straight descent from the pre-place to the release pose."""
        steps = max(1, self.config.descent_steps)
        path = [candidate.q_pre]
        q = candidate.q_pre
        top = candidate.release.position + self.config.pre_place_height * candidate.site.normal
        for k in range(1, steps):
            p = top + (candidate.release.position - top) * (k / steps)
            sol = ik.solve(Pose.from_matrix(p, candidate.release.rotation), q, rng)
            if sol.success:
                q = sol.q
                path.append(q)
        path.append(candidate.q_release)
        return np.stack(path)

    # -- the stage ------------------------------------------------------------------------------

    def run(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        pose: StablePose,
        model: ObjectModel,
        rng: np.random.Generator,
        alternatives: Sequence[StablePose] = (),
    ) -> PlaceResult:
        """See the module docstring."""
        cfg = self.config
        arm = robot.arm(side)
        q_carry = arm.joint_positions()
        view = self.sensed_view(robot, side, surface, model, rng)
        obstacles = self.obstacles_in(view, surface)
        # What the robot sees from here updates the surface's free-space map before sites are chosen.
        surface = replace(surface, free_space=surface.free_space.seen_again(surface.plane, view))
        world = self.planning_world(robot, side, surface, obstacles, model)
        ik = ArmIK(world, posture=q_carry, restarts=cfg.ik_restarts, avoid_collisions=False)
        failures: Counter[str] = Counter()
        poses = (pose, *alternatives[: cfg.pose_fallbacks])
        found = self.ranked_candidates(world, ik, q_carry, surface, poses, model, rng, failures)
        tried = int(sum(failures.values())) + len(found)
        if not found:
            if tried == 0:
                return PlaceResult.not_released(
                    0,
                    {},
                    self.site.empty_reason,
                    f"{self.site.name}: no reachable site on the surface"
                    + (" has room for the object" if self.site.empty_reason is FailureReason.NO_ROOM else "")
                    + (f" in any of its {len(poses)} best stable poses" if len(poses) > 1 else ""),
                )
            reason = (
                FailureReason.PLAN_FAILED
                if failures[FailureReason.PLAN_FAILED.value]
                else FailureReason.IK_FAILED
            )
            return PlaceResult.not_released(
                tried,
                dict(failures),
                reason,
                f"no candidate passed IK and the descent check ({dict(failures)})",
            )
        for candidate in found:
            plan = self.planner.plan(world, arm.joints.clip(arm.joint_positions()), candidate.q_pre, rng)
            if not plan.success:
                failures[FailureReason.PLAN_FAILED.value] += 1
                continue
            return self._execute(
                robot,
                side,
                surface,
                model,
                candidate,
                plan.path,
                q_carry,
                obstacles,
                ik,
                rng,
                tried,
                failures,
            )
        return PlaceResult.not_released(
            tried,
            dict(failures),
            FailureReason.PLAN_FAILED,
            f"no plan to any of {len(found)} pre-place poses ({dict(failures)})",
        )

    def _execute(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        model: ObjectModel,
        candidate: _Candidate,
        path: NDArray[np.float64],
        q_carry: NDArray[np.float64],
        obstacles: NDArray[np.float64],
        ik: ArmIK,
        rng: np.random.Generator,
        tried: int,
        failures: Counter[str],
    ) -> PlaceResult:
        cfg = self.config
        gripper = robot.gripper(side)

        def failed(reason: FailureReason, message: str) -> PlaceResult:
            return PlaceResult(
                False, candidate.site, candidate.roll, None, None, tried, dict(failures), reason, message
            )

        transfer = robot.follow_path(side, path, cfg.speed_scale)
        if not gripper.state().in_contact:
            return failed(FailureReason.DROPPED_IN_TRANSIT, "the gripper lost the object on the way")
        if not transfer.reached:
            return failed(
                FailureReason.EXECUTION_FAILED,
                f"the arm did not reach the pre-place pose (error {transfer.final_error:.3f} rad)",
            )
        blocked = self.guarded_descent(robot, side, self.descent_path(ik, candidate, rng))
        robot.wait(cfg.release_wait)  # let the arm come to rest before letting go
        gripper.open(min(gripper.gap() + 0.04, GRIPPER_GAP_RANGE[1]), timeout=1.0)
        release_time = robot.time
        robot.wait(cfg.release_wait)
        self._retreat(robot, side, surface, model, candidate, q_carry, obstacles, ik, rng)
        return PlaceResult(
            True,
            candidate.site,
            candidate.roll,
            candidate.release,
            release_time,
            tried,
            dict(failures),
            None,
            "released",
            blocked,
            candidate.pose_rank,
        )

    def _retreat(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        model: ObjectModel,
        candidate: _Candidate,
        q_carry: NDArray[np.float64],
        obstacles: NDArray[np.float64],
        ik: ArmIK,
        rng: np.random.Generator,
    ) -> None:
        """Backs out along the approach axis, lifts, and moves the arm aside (best effort)."""
        cfg = self.config
        arm = robot.arm(side)
        # The fingers still surround the object just placed: check the way out against the rest.
        around = self.planning_world(robot, side, surface, obstacles, None)
        here = arm.tool_pose()
        # Back out along the approach axis, rising a little so the fingers never brush the surface;
        # if that would brush something seen (or the object just placed), rise straight up first.
        away = -cfg.retreat * here.rotation[:, 0] + cfg.retreat_rise * candidate.site.normal
        up = cfg.lift * candidate.site.normal
        for moves in ((away, up), (up, away)):
            path = self._straight_path(arm.joints.clip(arm.joint_positions()), here, moves, ik, rng)
            free = all(
                around.segment_free(a, b, self.planner.config.resolution) for a, b in itertools.pairwise(path)
            )
            if len(path) > 1 and free:
                break
        if len(path) > 1:
            robot.follow_path(side, path, cfg.descent_speed)
        world = self.planning_world(robot, side, surface, obstacles, model, placed=candidate.release)
        plan = self.planner.plan(world, arm.joints.clip(arm.joint_positions()), q_carry, rng)
        if plan.success:
            robot.follow_path(side, plan.path, cfg.speed_scale)
        else:
            logger.debug("no plan back to the carry pose: the arm stays above the surface")
