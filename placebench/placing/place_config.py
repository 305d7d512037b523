"""Parameters of the thesis's placer (:class:`PlaceConfig`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from placebench.geometry.footprint import DEFAULT_ROLLS


@dataclass(frozen=True)
class PlaceConfig:
    """Parameters of the thesis's placer.

    Attributes:
        rolls: Roll angles per site (the thesis: 10).
        release_height: Height of the object's support face above the surface at release, metres.
        finger_clearance: Least height of the gripper above the surface at release (the release
            is raised when the object is held so low that its fingers would come closer), metres.
        drop_clearance: The same for a face whose plane the gripper's boxes cut (a stable pose
            released as a drop, ``thesis-drop``): the finger and palm links reach beyond the
            boxes, and the fingers open by ``release_opening``, metres.
        release_opening: How far the fingers open to let go, metres (the gap grows by this).
        pre_place_height: Height of the pre-place pose above the release pose, metres.
        descent_steps: IK waypoints of the straight descent.
        max_waypoint_step: Largest joint change between two waypoints of a straight move (the
            descent, the back-out), radians: an IK solution farther from the waypoint before is
            on another branch of the arm, and is not taken.
        retreat: Distance to back out along the gripper's approach axis after release, metres.
        retreat_rise: Height gained while backing out, metres.
        retreat_clearance: Room the way out should keep from everything seen (the voxels grown
            by it; a way out that keeps less but touches nothing is the fallback), metres.
        lift: Height to lift the gripper after the retreat, metres.
        max_candidates: IK queries at most (sites x rolls), before giving up.
        pose_fallbacks: Alternative stable poses tried, in rank order, while the pose before has
            no feasible candidate: no site at all (none with room for its footprint) or no site
            and roll that passes IK and the descent check.
        rolls_per_site: Roll angles tried at one site before moving on to the next (the rolls
            are ordered by how well the arm suits them: where the best few fail, the rest do).
        max_plans: Planner queries at most.
        ik_restarts: Random IK restarts per candidate.
        speed_scale: Fraction of the joint velocity limits for transfers.
        transfer_clearance: Room the planned transfer to the pre-place pose and the way back to
            the carry pose keep from everything seen (the surface slab, the board over it, the
            voxels), at most: the plan keeps the least of it and each end's room, less 1 mm
            (:func:`~placebench.placing.arm_moves.plan_with_room`), where a plan that keeps that
            exists; else the plan keeps none (0: never asked), metres. The arm follows a plan
            within millimetres, and a plan at contact grazed the shelves it passed
            (``surfaces``: the forearm on a board's front edge, a finger on a side panel's top).
        transfer_tolerance: Largest joint error, radians, at which a transfer that ended at rest
            short of the pre-place pose still goes on to the descent. A held load sags the wrist
            by about 0.01-0.02 rad, above the driver's 0.5 deg for "reached"; the pre-place pose
            is a waypoint 10 cm above the release, and the descent starts from where the arm is.
        descent_speed: Fraction of the joint velocity limits for the descent and retreat.
        views: Head views of the surface's surroundings taken from where the base stands (the
            centroid, then the ends of the outline's longest diagonal): what they see is the
            planning world's obstacles and updates the free-space map.
        obstacle_voxel: Voxel size of the sensed obstacles, metres.
        near_surface_voxel: Voxel size of the sensed obstacles on and just around the surface
            (:func:`~placebench.placing.world_model.near_surface`), metres (None: all at
            ``obstacle_voxel``). 3 cm cells on a world grid block up to 3 cm beside what stands
            there: on a crowded table, every site the free-space map offered (2 cm cells).
        object_margin: Points this close to the modelled held object are its own, metres.
        roof: Take a board seen over the surface (a shelf's upper board) as spanning the
            surface's whole outline (:func:`~placebench.placing.world_model.roof`): the head
            sees only its far part, and the arm struck the part it did not see.
        remembered: Add what the surface search saw around the surface, but not on its top
            (:func:`~placebench.placing.world_model.remembered`), to the obstacles: from beside
            the surface the head sees nothing nearer than 0.8 m, and the arm struck the upper
            parts of shelves' side panels it had not seen from there.
        release_wait: Seconds to wait with the fingers open before retreating.
        caught_force: Pad force during the retreat that means a finger caught the object just
            let go, newtons: the arm stops, the fingers open fully, then it goes on
            (:func:`~placebench.placing.arm_moves.move_away`).
        contact_imbalance: Change of the difference between the pads' normal forces that means
            the object touched, newtons.
        block_height: Height above the release at which a stopped descent is checked again,
            metres: the release is 4 mm above the modelled face, and the model's face is within a
            centimetre or two of the object's.
        descent_rechecks: Times a descent stopped higher than ``block_height`` holds still for
            ``release_wait`` and, where the pads' imbalance died away (a load swinging from the
            transfer unbalances them as a touch does), goes on down; 0: the thesis's single
            descent.
        descent_stray: Largest distance the tool may stray from the straight descent on the
            joint-space segment from the pre-place joints to the release's, metres (on one branch
            of the arm it strays at most 8 mm; a pre-place solution on another branch, 35-69 cm).
        descent_turn: Largest angle the tool may turn on that segment, radians (at most 2.3 deg
            on one branch; 120-180 deg on another).
    """

    rolls: int = DEFAULT_ROLLS
    release_height: float = 0.004
    finger_clearance: float = 0.01
    drop_clearance: float = 0.025
    release_opening: float = 0.04
    pre_place_height: float = 0.10
    descent_steps: int = 4
    max_waypoint_step: float = 0.5
    retreat: float = 0.10
    retreat_rise: float = 0.03
    retreat_clearance: float = 0.01
    lift: float = 0.10
    max_candidates: int = 60
    pose_fallbacks: int = 2
    rolls_per_site: int = 3
    max_plans: int = 6
    ik_restarts: int = 4
    speed_scale: float = 0.5
    transfer_clearance: float = 0.01
    descent_speed: float = 0.15
    views: int = 3
    obstacle_voxel: float = 0.03
    near_surface_voxel: float | None = 0.015
    object_margin: float = 0.03
    roof: bool = True
    remembered: bool = True
    release_wait: float = 0.3
    caught_force: float = 2.0
    contact_imbalance: float = 6.0
    transfer_tolerance: float = 0.03
    block_height: float = 0.02
    descent_rechecks: int = 2
    descent_stray: float = 0.02
    descent_turn: float = math.radians(10.0)
