"""The thesis's placer, ``place=thesis`` (Algorithms 11 and 12).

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

import logging
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.motion.rrt import Planner, PlannerConfig, RRTConnect
from placebench.outcomes import FailureReason
from placebench.perception.object_model import ObjectModel
from placebench.perception.self_filter import RobotSelfModel
from placebench.perception.surface import Surface
from placebench.perception.views import obstacle_points
from placebench.placing.arm_moves import guarded_descent, move_away, plan_with_room, straight_path
from placebench.placing.candidates import Candidate, CandidateSearch
from placebench.placing.place_config import PlaceConfig
from placebench.placing.placer import Placer, PlaceResult
from placebench.placing.site_selection import AnyReachable, SiteSelector
from placebench.placing.way_out import choose_way_out
from placebench.placing.world_model import planning_world, remembered, roof, sensed_view, unoccupied
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.robot.names import Side
from placebench.stable_pose.stable_pose import StablePose

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class _Execution:
    """What the execution of a candidate works with (one placing attempt)."""

    robot: RobotInterface
    side: Side
    surface: Surface
    model: ObjectModel
    q_carry: NDArray[np.float64]
    obstacles: NDArray[np.float64]
    board: trimesh.Trimesh | None
    ik: ArmIK
    rng: np.random.Generator


class ThesisPlacer(Placer):
    """The thesis's placer (see the module docstring).

    Args:
        site: The site selection (default ``any-reachable``).
        planner: The arm planner (default ``rrt-connect``).
        config: Placer parameters.
    """

    name = "thesis"

    def __init__(
        self,
        site: SiteSelector | None = None,
        planner: Planner | None = None,
        config: PlaceConfig | None = None,
    ) -> None:
        self.site = site if site is not None else AnyReachable()
        self.planner = planner if planner is not None else RRTConnect(PlannerConfig())
        self.config = config or PlaceConfig()
        self._self_model = RobotSelfModel()
        #: The candidate search (Algorithm 11) with this placer's site selection and parameters.
        self.search = CandidateSearch(self.config, self.site, self.planner.config.resolution)

    @property
    def pose_fallbacks(self) -> int:
        """``config.pose_fallbacks``: see :attr:`Placer.pose_fallbacks`."""
        return self.config.pose_fallbacks

    def _world(
        self,
        robot: RobotInterface,
        side: Side,
        surface: Surface,
        obstacles: NDArray[np.float64],
        board: trimesh.Trimesh | None,
        attached: ObjectModel | None,
        placed: Candidate | None = None,
        pad: float = 0.0,
        gap: float | None = None,
        clearance: float = 0.0,
    ) -> PlanningWorld:
        release = placed.release if placed is not None else None
        cfg = self.config
        voxel, fine = cfg.obstacle_voxel, cfg.near_surface_voxel
        return planning_world(
            robot, side, surface, obstacles, attached, voxel, release, pad, fine, gap, board, clearance
        )

    def run(
        self,
        robot: RobotInterface,
        context: StageContext,
        surface: Surface,
        pose: StablePose,
        model: ObjectModel,
        rng: np.random.Generator,
        alternatives: Sequence[StablePose] = (),
    ) -> PlaceResult:
        """See the module docstring and :meth:`Placer.run`."""
        cfg = self.config
        side = context.side
        arm = robot.arm(side)
        q_carry = arm.joint_positions()
        view = sensed_view(robot, side, surface, model, self._self_model, cfg.views, cfg.object_margin)
        obstacles = obstacle_points(view, surface.plane)
        tool = arm.tool_pose()
        if cfg.remembered:
            far = unoccupied(remembered(context.seen, surface), robot, self._self_model, (tool, model))
            obstacles = np.vstack([obstacles, far])
        # What the robot sees from here updates the surface's free-space map before sites are chosen.
        surface = replace(surface, free_space=surface.free_space.seen_again(surface.plane, view))
        board = None
        if cfg.roof:  # the held object as it is now, which no board can cross
            carried = tool.transform_points(np.asarray(model.hull.vertices, dtype=float))
            board = roof(obstacles, surface, carried)
        world = self._world(robot, side, surface, obstacles, board, model)
        room = cfg.transfer_clearance  # the transfer and the way back keep room where they can
        clear = (
            self._world(robot, side, surface, obstacles, board, model, clearance=room) if room > 0 else None
        )
        ik = ArmIK(world, posture=q_carry, restarts=cfg.ik_restarts, avoid_collisions=False)
        failures: Counter[str] = Counter()
        poses = (pose, *alternatives[: cfg.pose_fallbacks])
        # The fingers open to let go: at the release they must not open into what stands there.
        opened_gap = min(world.finger_gap + cfg.release_opening, GRIPPER_GAP_RANGE[1])
        opened = self._world(robot, side, surface, obstacles, board, None, gap=opened_gap)
        found, had_sites = self.search.search(
            world, ik, q_carry, surface, poses, model, rng, failures, opened
        )
        tried = int(sum(failures.values())) + len(found)
        empty = (
            f"{self.site.name}: no reachable site on the surface"
            + (" has room for the object" if self.site.empty_reason is FailureReason.NO_ROOM else "")
            + (f" in any of its {len(poses)} best stable poses" if len(poses) > 1 else "")
        )
        if found and found[0].site.crowded:
            logger.info("%s; trying its least crowded places", "no site passed" if had_sites else empty)
        if not found and tried and not had_sites:
            return PlaceResult.not_released(
                tried,
                dict(failures),
                self.site.empty_reason,
                f"{empty}, and no candidate at its least crowded places passed IK and the descent "
                f"check ({dict(failures)})",
            )
        if not found:
            if tried == 0:
                return PlaceResult.not_released(0, {}, self.site.empty_reason, empty)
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
            start = arm.joints.clip(arm.joint_positions())
            plan = plan_with_room(self.planner, world, clear, start, candidate.q_pre, rng)
            if not plan.success:
                failures[FailureReason.PLAN_FAILED.value] += 1
                continue
            ex = _Execution(robot, side, surface, model, q_carry, obstacles, board, ik, rng)
            return self._execute(ex, candidate, plan.path, tried, failures)
        return PlaceResult.not_released(
            tried,
            dict(failures),
            FailureReason.PLAN_FAILED,
            f"no plan to any of {len(found)} pre-place poses ({dict(failures)})",
        )

    def _execute(
        self,
        ex: _Execution,
        candidate: Candidate,
        path: NDArray[np.float64],
        tried: int,
        failures: Counter[str],
    ) -> PlaceResult:
        cfg = self.config
        robot, side = ex.robot, ex.side
        gripper = robot.gripper(side)

        def failed(reason: FailureReason, message: str) -> PlaceResult:
            return PlaceResult(
                False, candidate.site, candidate.roll, None, None, tried, dict(failures), reason, message
            )

        transfer = robot.follow_path(side, path, cfg.speed_scale)
        if not gripper.state().in_contact:
            return failed(FailureReason.DROPPED_IN_TRANSIT, "the gripper lost the object on the way")
        if not transfer.ended_within(cfg.transfer_tolerance):
            return failed(
                FailureReason.EXECUTION_FAILED,
                f"the arm did not reach the pre-place pose (error {transfer.final_error:.3f} rad)",
            )
        top = candidate.release.position + cfg.pre_place_height * candidate.site.normal
        blocked = self._descend(ex, candidate, self._down_to_release(ex, candidate, candidate.q_pre, top))
        gripper.open(min(gripper.gap() + cfg.release_opening, GRIPPER_GAP_RANGE[1]), timeout=1.0)
        release_time = robot.time
        robot.wait(cfg.release_wait)
        self._retreat(ex, candidate)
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

    def _down_to_release(
        self, ex: _Execution, candidate: Candidate, q0: NDArray[np.float64], start: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Joint waypoints of the straight move from ``start`` (joints ``q0``) down to the release."""
        cfg = self.config
        return np.stack(
            straight_path(
                ex.ik,
                q0,
                replace(candidate.release, position=start),
                (candidate.release.position - start,),
                max(1, cfg.descent_steps),
                ex.rng,
                skip_failed=True,
                end=candidate.q_release,
                max_step=cfg.max_waypoint_step,
            )
        )

    def _descend(self, ex: _Execution, candidate: Candidate, descent: NDArray[np.float64]) -> bool:
        """The guarded descent along ``descent``, then ``release_wait`` for the arm to come to rest.

        A load still swinging from the transfer unbalances the pads as a touch does. Where the
        descent stopped more than ``block_height`` above the release, the arm holds still for
        ``release_wait``: a touch keeps the pads unbalanced, and the object is let go there (as
        without the check); a swing dies away, and the descent goes on down from where the arm is
        (at most ``descent_rechecks`` times).

        Returns:
            Whether the last descent stopped on a touch.
        """
        cfg = self.config
        robot, side = ex.robot, ex.side
        gripper, arm = robot.gripper(side), robot.arm(side)
        before = np.asarray(gripper.pad_forces())
        blocked = guarded_descent(robot, side, descent, cfg.descent_speed, cfg.contact_imbalance)
        for _ in range(cfg.descent_rechecks if blocked else 0):
            here = arm.tool_pose()
            above = float((here.position - candidate.release.position) @ candidate.site.normal)
            if above <= cfg.block_height:
                break
            robot.wait(cfg.release_wait)
            now = np.asarray(gripper.pad_forces())
            if abs((now[0] - now[1]) - (before[0] - before[1])) > cfg.contact_imbalance:
                logger.debug("the descent stopped %.3f m above the release on a touch", above)
                return True  # at rest already
            logger.debug("the descent stopped %.3f m above the release on a swing: on down", above)
            rest = self._down_to_release(ex, candidate, arm.joints.clip(arm.joint_positions()), here.position)
            blocked = guarded_descent(robot, side, rest, cfg.descent_speed, cfg.contact_imbalance)
            if not blocked:
                break
        robot.wait(cfg.release_wait)  # let the arm come to rest before letting go
        return blocked

    def _retreat(self, ex: _Execution, candidate: Candidate) -> None:
        """Backs out along the approach axis, lifts, and moves the arm aside (best effort).

        The ways out, in order: back out rising a little, then lift; lift, then back out; back out
        only; slide off sideways (along the tool's z, either way), then lift. The choice among them
        (sparing the object's modelled points where it was let go first: `full` trials 6 and 99,
        hammers dragged off their tops) is :func:`~placebench.placing.way_out.choose_way_out`'s.
        Where none is free, the arm makes no straight move (a move known to touch something is
        never made) and only the planner may take it away.
        """
        cfg = self.config
        robot, side, surface, obstacles, ik, rng = ex.robot, ex.side, ex.surface, ex.obstacles, ex.ik, ex.rng
        arm = robot.arm(side)
        here = arm.tool_pose()
        back = -cfg.retreat * here.rotation[:, 0]
        away = back + cfg.retreat_rise * candidate.site.normal
        up = cfg.lift * candidate.site.normal
        aside = cfg.retreat * here.rotation[:, 2]
        q_here = arm.joints.clip(arm.joint_positions())
        step, resolution = cfg.max_waypoint_step, self.planner.config.resolution

        def way(*moves: NDArray[np.float64]) -> Callable[[], list[NDArray[np.float64]]]:
            return lambda: straight_path(ik, q_here, here, moves, cfg.descent_steps, rng, max_step=step)

        # The fingers still surround the object just placed: its points, as modelled where it was
        # let go, are checked apart from the rest (its hull would hold the opened fingers).
        placed = candidate.release.transform_points(ex.model.points)
        own = self._world(robot, side, surface, placed, ex.board, None, gap=robot.gripper(side).gap())
        rooms: dict[float, PlanningWorld] = {}

        def free(path: list[NDArray[np.float64]], pad: float) -> bool:
            if pad not in rooms:
                rooms[pad] = self._world(robot, side, surface, obstacles, ex.board, None, pad=pad)
            return rooms[pad].path_free(path, resolution)

        taken = choose_way_out(
            {
                "back out rising, then lift": way(away, up),
                "lift, then back out": way(up, away),
                "back out": way(back),
            },
            {
                "slide off along +z, then lift": way(aside, up),
                "slide off along -z, then lift": way(-aside, up),
            },
            lambda path: own.path_free(path, resolution),
            free,
            (cfg.retreat_clearance, 0.0),
        )
        if taken is not None:
            name, path, n_sparing, n_ways = taken
            logger.debug("the way out: %s (%d of %d spare the object)", name, n_sparing, n_ways)
            move_away(robot, side, path, cfg.descent_speed, cfg.caught_force, cfg.release_wait)
        else:
            logger.debug("every straight way out touches something seen: none is taken")
        world = self._world(robot, side, surface, obstacles, ex.board, ex.model, placed=candidate)
        room = cfg.transfer_clearance
        clear = (
            self._world(robot, side, surface, obstacles, ex.board, ex.model, candidate, clearance=room)
            if room > 0
            else None
        )
        plan = plan_with_room(
            self.planner, world, clear, arm.joints.clip(arm.joint_positions()), ex.q_carry, rng
        )
        if plan.success:
            move_away(robot, side, plan.path, cfg.speed_scale, cfg.caught_force, cfg.release_wait)
        else:
            logger.debug("no plan back to the carry pose: the arm stays above the surface")
