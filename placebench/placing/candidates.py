"""The thesis's candidate search (Algorithm 11): sites x rolls, IK for release and pre-place.

For each site the ``site`` selection offers, the rolls best suited to the arm first (at most
``rolls_per_site``), the release pose is solved by IK, then the pre-place pose above it, and the
straight descent between them is checked against the planning world. One feasible roll per site
is kept (the next site is a different choice), up to ``max_plans`` candidates and
``max_candidates`` IK queries. Where a stable pose has no feasible candidate (the site selection
offers no site, or none of its sites and rolls passes), the next-ranked pose is tried
(``pose_fallbacks``). Where no pose has one, the selection's least crowded places are searched
the same way (:meth:`CandidateSearch.search`).
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.footprint import roll_angles
from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.outcomes import FailureReason
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.placing.gripper_poses import order_rolls, placement_tool_pose
from placebench.placing.place_config import PlaceConfig
from placebench.placing.site_selection import PlacementSite, SiteSelector
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose

logger = logging.getLogger(__name__)


#: The count, among a search's failures, of releases where the opened fingers would touch something.
FINGERS_BLOCKED = "fingers_blocked"
#: The count, among a search's failures, of pre-place joints on another branch of the arm than the
#: release's: the descent between them would swing the tool off its straight line
#: (:meth:`~placebench.motion.planning_world.PlanningWorld.tool_sweep`).
DESCENT_SWINGS = "descent_swings"


@dataclass(frozen=True)
class Candidate:
    """A feasible placement: a site, a roll, the release pose and the arm's joints for it.

    Attributes:
        site: The site.
        roll: Roll angle about the surface normal, radians.
        release: The tool pose at release, world frame.
        q_release: Arm joints at release, shape (7,).
        q_pre: Arm joints at the pre-place pose above it, shape (7,).
        pose_rank: Which stable pose: 0 the best-ranked, k the k-th alternative.
    """

    site: PlacementSite
    roll: float
    release: Pose
    q_release: NDArray[np.float64]
    q_pre: NDArray[np.float64]
    pose_rank: int = 0


def release_lift(config: PlaceConfig, pose: StablePose, gripper: GripperModel) -> float:
    """Height of the support face above the surface at release, metres.

    The configured release height, raised where the gripper would come closer to the surface
    than the finger clearance (an object held near its support face), with its fingers closed
    on the object or opened by ``release_opening`` to let go: a finger that opens toward the
    surface (the closing axis not parallel to it) must not be driven into it. Where the closed
    gripper's boxes cut the support plane (a face released as a drop) the drop clearance applies
    instead, plus how far the opening fingers move toward the surface.
    """
    corners = gripper.corners()
    if len(corners) == 0:
        return config.release_height
    lowest = float(np.min(corners @ pose.normal + pose.offset))  # gripper height above the face
    if lowest >= 0.0:  # the gripper spares the face (every thesis pose)
        opened = GripperModel.for_gap(gripper.gap + config.release_opening).corners()
        lowest = min(lowest, float(np.min(opened @ pose.normal + pose.offset)))
        return max(config.release_height, config.finger_clearance - lowest)
    opening = 0.5 * config.release_opening * abs(float(pose.normal[1]))  # tool y: the closing axis
    return max(config.release_height, config.drop_clearance + opening - lowest)


class CandidateSearch:
    """Feasible candidates of a stable pose, in the order they are tried.

    Args:
        config: The placer's parameters.
        site: The site selection.
        resolution: Joint-space step of the descent's collision check, radians.
    """

    def __init__(self, config: PlaceConfig, site: SiteSelector, resolution: float) -> None:
        self.config = config
        self.site = site
        self.resolution = resolution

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
        opened: PlanningWorld | None = None,
        crowded: bool = False,
    ) -> list[Candidate]:
        """Feasible candidates in order (IK for release and pre-place, straight descent free).

        A pre-place solution whose descent to the release would swing the tool off the straight
        line by more than ``descent_stray`` or turn it by more than ``descent_turn`` (an IK
        restart landed on another branch of the arm: in ``full`` 58 at f56c278 the arm's three
        rolls differed by 2-5 rad, and the tool turned 124-180 deg on the way) is left out,
        counted as :data:`DESCENT_SWINGS`. With ``opened`` (the planning world with the fingers
        opened to let go, nothing held), a release where the opened fingers would touch something
        is left out too, counted as :data:`FINGERS_BLOCKED`. With ``crowded``, the sites are the
        selection's :meth:`~placebench.placing.site_selection.SiteSelector.crowded` ones.
        """
        cfg = self.config
        shoulder = world.shoulder_position(q_now)
        lift = release_lift(cfg, pose, GripperModel.for_gap(world.finger_gap))
        choose = self.site.crowded if crowded else self.site.select
        sites = choose(surface, pose, model, shoulder)
        found: list[Candidate] = []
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
                if opened is not None and opened.in_collision(sol.q):
                    failures[FINGERS_BLOCKED] += 1
                    continue
                pre = Pose.from_matrix(
                    release.position + cfg.pre_place_height * site.normal, release.rotation
                )
                sol_pre = ik.solve(pre, sol.q, rng)
                if not sol_pre.success:
                    failures[FailureReason.IK_FAILED.value] += 1
                    continue
                off, turn = world.tool_sweep(sol_pre.q, sol.q, self.resolution)
                if off > cfg.descent_stray or turn > cfg.descent_turn:
                    failures[DESCENT_SWINGS] += 1
                    continue
                if not world.segment_free(sol_pre.q, sol.q, self.resolution):
                    failures[FailureReason.PLAN_FAILED.value] += 1
                    continue
                found.append(Candidate(site, roll, release, sol.q, sol_pre.q))
                if len(found) >= cfg.max_plans:
                    return found
                break  # one roll per site is enough: the next site is a different choice
        return found

    def ranked(
        self,
        world: PlanningWorld,
        ik: ArmIK,
        q_now: NDArray[np.float64],
        surface: Surface,
        poses: Sequence[StablePose],
        model: ObjectModel,
        rng: np.random.Generator,
        failures: Counter[str],
        opened: PlanningWorld | None = None,
        crowded: bool = False,
    ) -> list[Candidate]:
        """The candidates of the first of ``poses`` (best first) that has any.

        The next-ranked pose is tried where a pose's footprint has no room anywhere in reach (the
        site selection offers no site), and where it has room but none of its candidates passes
        (a pose the arm cannot reach: the support face toward the wrist wants the gripper under
        the surface). ``failures`` counts every pose's failed candidates. With ``crowded``, each
        pose's sites are its selection's crowded ones (see :meth:`search`).
        """
        for rank, pose in enumerate(poses):
            before = sum(failures.values())
            found = self.candidates(world, ik, q_now, surface, pose, model, rng, failures, opened, crowded)
            if found:
                return [replace(c, pose_rank=rank) for c in found]
            if sum(failures.values()) > before:
                logger.debug("no candidate of stable pose %d of %d passes", rank, len(poses))
            else:
                logger.debug("no site for stable pose %d of %d", rank, len(poses))
        return []

    def search(
        self,
        world: PlanningWorld,
        ik: ArmIK,
        q_now: NDArray[np.float64],
        surface: Surface,
        poses: Sequence[StablePose],
        model: ObjectModel,
        rng: np.random.Generator,
        failures: Counter[str],
        opened: PlanningWorld | None = None,
    ) -> tuple[list[Candidate], bool]:
        """The :meth:`ranked` candidates; where none passes, those of the least crowded places.

        The selection's :meth:`~placebench.placing.site_selection.SiteSelector.crowded` places
        are searched where no pose has a site, and also where the poses' sites all fail (IK, the
        descent or the opened fingers: a site with room at the edge of reach): a place with less
        room that the arm reaches is a better try than none (``clearance``; the thesis's
        ``any-reachable`` offers no crowded places, so its search ends as before).

        Returns:
            The candidates, and whether the selection offered any site before the crowded ones.
        """
        before = sum(failures.values())
        found = self.ranked(world, ik, q_now, surface, poses, model, rng, failures, opened)
        had_sites = sum(failures.values()) > before
        if not found:
            found = self.ranked(world, ik, q_now, surface, poses, model, rng, failures, opened, True)
        return found, had_sites
