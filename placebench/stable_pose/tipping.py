"""``tipping``: the thesis's candidate faces, ranked by the energy it takes to tip the object off.

The thesis takes the largest flat patch whose support polygon holds the centre of mass. That
patch is often a curved side (a can, a bottle, a rod, a rounded blob): its merged triangles are
within the relaxation angle of each other, and the support tolerance (3 mm) makes a strip of a
curved surface look like a face. Released with a kick, such an object rolls.

``tipping`` asks, for each candidate face, how far the centre of mass must rise before the
object rolls or tips off it: the potential-energy barrier per unit weight (metres). The object
is turned about horizontal axes (a fan of :data:`DIRECTIONS`, and the axis of each edge of the
face's support polygon, the way a curved side rolls), always resting on the lowest
point of its modelled hull (a rigid convex body rolling without slipping, quasi-static). In each
direction the centre of mass's height over that point, ``U(theta)``, is followed in steps of
:data:`STEP` up to its first maximum::

    barrier = min over directions of ( max of U(theta) up to its first maximum - U(valley) )

where the valley is ``U(0)``, or lower where a modelled face, uneven by a fraction of a
millimetre, first rocks onto its edge within :data:`ROCK_ANGLE` (sinking further is rolling off
the face: 0), and rises and falls under :data:`ROCK` do not count (:func:`_first_hump`).

On a flat face with an edge at distance ``d`` from the centre of mass's projection, this is the
textbook ``sqrt(h^2 + d^2) - h`` (``h`` the centre of mass's height); on a curved side the
lowest point moves as the object rolls, ``U`` barely rises, and the barrier is near zero however
wide the 3 mm strip of that side is. Faces are ranked by barrier, largest first.

Faces the gripper spares (the thesis's rule) come first. Only when none of them has a barrier of
at least :data:`MIN_BARRIER` (every one would roll: a ball-like blob, a bottle's rounded base
seen in part) are faces the fingers cut by at most ``max_drop`` taken too, released as a short
drop as in ``thesis-drop``. A drop can turn an object that would have stood anyway (measured on
``basic``, 200 trials: with drops allowed on every face the robot placed 55.0 %, with none
73.0 %; README), so it is the last resort, not a choice among equals. Where the gripper spares
any face, a drop onto a face along the closing axis (:func:`on_a_finger`) is not taken: the
finger pressing on that face is under the object as it opens, the object lands on it, and the
hand drags it backing out (``clutter`` level 12, ``best``, stop 59: of 15 objects dropped so, 2
were placed, against 8 on the thesis's faces). Where no drop is taken, the spared faces come in
the thesis's order: below :data:`MIN_BARRIER` the barrier does not tell them apart.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.drop_release import MAX_DROP, AllowedCut
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose
from placebench.stable_pose.thesis import MAX_PATCHES, RELAXATION, ThesisStablePose

#: Horizontal directions the object is tipped in.
DIRECTIONS = 16
#: Tilt step, radians.
STEP = math.radians(2.0)
#: Largest tilt followed, radians (a face still rising there is as stable as can be told).
MAX_TILT = math.radians(88.0)
#: A face whose barrier is below this rolls or tips at a release's kick, metres: the judge's
#: 1.5 rad/s kick lifts a 5 cm object's centre of mass by about 0.6 mm, a can's side is 0-0.1 mm.
MIN_BARRIER = 0.001
#: A rise or fall of the centre of mass below this is a modelled face's unevenness, metres
#: (scanned faces are uneven by a fraction of a millimetre).
ROCK = 0.0005
#: Tilt within which a face may rock onto its edge before it rises, radians (a scanned wood
#: cube's face, `full` 161: its centre of mass sank 0.75 mm over 6 deg, then rose 7 mm).
ROCK_ANGLE = math.radians(8.0)
#: A support normal within this angle of the closing axis (tool y) is on a finger, radians.
FINGER_AXIS_ANGLE = math.radians(30.0)


def on_a_finger(pose: StablePose) -> bool:
    """Whether ``pose``'s face is within :data:`FINGER_AXIS_ANGLE` of the gripper's closing axis.

    Such a face is cut by the finger pressing on it: released as a drop, the object lands on the
    lower finger as it opens, and the hand drags it as it backs out (`clutter` level 12, `best`
    at stop 59: 6 of its 7 objects that fell off the table had been dropped onto such a face).
    """
    return abs(float(pose.normal[1])) > math.cos(FINGER_AXIS_ANGLE)  # tool y: the closing axis


def tipping_barrier(vertices: NDArray[np.float64], pose: StablePose) -> float:
    """The rise of the centre of mass needed to roll or tip the object off ``pose``'s face, metres.

    Args:
        vertices: The modelled hull's vertices, shape (V, 3), tool frame.
        pose: The candidate face (its support frame: origin at the centre of mass's projection,
            z into the object).

    Returns:
        The smallest barrier over :data:`DIRECTIONS` horizontal directions and the directions
        straight over each edge of the pose's support polygon (>= 0; 0 where the object tips at
        once in some direction).
    """
    to_support = pose.support_in_tool.inverse()
    local = to_support.transform_points(vertices)
    base = float(local[:, 2].min())  # it rests on its lowest point
    local[:, 2] -= base
    h = float(to_support.transform_points(pose.com[None, :])[0, 2]) - base  # the CoM is over (0, 0)
    phi = np.arange(DIRECTIONS) * (2.0 * math.pi / DIRECTIONS)
    directions = [np.stack([np.cos(phi), np.sin(phi)])]
    # Also straight over each edge of the support polygon: the way a curved side rolls (its
    # strip's long edges run along the axis it rolls about), which a fixed fan could miss.
    polygon = to_support.transform_points(pose.polygon)[:, :2]
    edges = np.roll(polygon, -1, axis=0) - polygon
    lengths = np.linalg.norm(edges, axis=1)
    keep = lengths > 1e-9
    directions.append((np.column_stack([edges[keep, 1], -edges[keep, 0]]) / lengths[keep, None]).T)
    fan = np.hstack(directions)  # (2, K), unit: outward of a counter-clockwise polygon
    theta = np.arange(0.0, MAX_TILT + 1e-12, STEP)
    along = local[:, :2] @ fan  # (V, K): toward each direction
    cos, sin = np.cos(theta), np.sin(theta)
    # Heights after tipping by theta toward phi: z cos(theta) - (p . u) sin(theta), (K, M, V).
    heights = local[None, None, :, 2] * cos[None, :, None] - along.T[:, None, :] * sin[None, :, None]
    rise = h * cos[None, :] - heights.min(axis=2)  # the centre of mass over the lowest point, (K, M)
    return float(max(0.0, min(_first_hump(row) for row in rise)))


def _first_hump(rise: NDArray[np.float64]) -> float:
    """The height of the first hump of ``rise`` (one direction, by :data:`STEP`) over its valley, metres.

    A modelled face is not flat: its points spread by a fraction of a millimetre, and the hull
    may first rock from its lowest point onto the face's edge, the centre of mass sinking a
    little before it rises. Sinking within :data:`ROCK_ANGLE` of tilt is that rocking, and the
    hump is measured from its valley (the object settles there, within the judge's 10 deg of the
    face); sinking further is the object rolling off the face (0). Once risen more than
    :data:`ROCK` over the valley, a fall of more than :data:`ROCK` from the highest point so far
    ends the hump (the object tips over).
    """
    valley = peak = float(rise[0])
    best = 0.0
    for k, u in enumerate(map(float, rise[1:]), start=1):
        if peak - valley <= ROCK and u < valley:  # rocking onto the face, or rolling off it
            if k * STEP > ROCK_ANGLE:
                return best
            valley = peak = u
            continue
        if u > peak:
            peak = u
        elif peak - u > ROCK:
            break
        best = max(best, peak - valley)
    return best


class TippingStablePose(ThesisStablePose):
    """The thesis's feasible patches, ranked by tipping barrier (largest first).

    Args:
        relaxation: The patches' relaxation angle, radians (the thesis's 10 deg).
        max_drop: Deepest cut of the fingers into a support plane that is released as a drop
            when every face the gripper spares would roll, metres (0: never, as in the thesis).
        seed: The RANSAC's seed.
    """

    name = "tipping"

    def __init__(
        self,
        relaxation: float = RELAXATION,
        max_drop: float = MAX_DROP,
        seed: int = 0,
    ) -> None:
        super().__init__(relaxation, seed)
        self.max_drop = max_drop

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The faces the gripper spares, largest barrier first; drops only if they all would roll.

        Where every face the gripper spares would roll, a drop is taken if one has a larger
        barrier, but not onto a face along the closing axis (:func:`on_a_finger`) while the
        gripper spares any face; else the spared faces in the thesis's order (below
        :data:`MIN_BARRIER` the barrier does not tell them apart).
        """
        thesis_order = with_barriers(self, model, gripper)
        spared = _by_barrier(thesis_order)
        if spared and spared[0].score >= MIN_BARRIER:
            return spared
        if self.max_drop <= 0 or not len(gripper.corners()):
            return thesis_order
        dropped = self._ranked(model, AllowedCut(gripper.boxes, self.max_drop))
        if spared:
            dropped = [p for p in dropped if not on_a_finger(p)]
        return dropped if dropped and (not spared or dropped[0].score > spared[0].score) else thesis_order

    def _ranked(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """Every feasible patch (at most :data:`MAX_PATCHES`), largest barrier first."""
        return _by_barrier(with_barriers(self, model, gripper))


def _by_barrier(poses: list[StablePose]) -> list[StablePose]:
    """``poses`` largest barrier first (stable: the thesis's order among equals)."""
    return sorted(poses, key=lambda p: -p.score)


def with_barriers(algorithm: ThesisStablePose, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
    """The thesis's feasible patches (at most :data:`MAX_PATCHES`), in its order.

    Each is scored by its :func:`tipping_barrier` on the modelled hull, metres.
    """
    vertices = model.hull.vertices
    return [
        StablePose(p.normal, p.offset, p.polygon, p.com, tipping_barrier(vertices, p), p.support_in_tool)
        for p in algorithm.candidates(model, gripper, limit=MAX_PATCHES)
    ]
