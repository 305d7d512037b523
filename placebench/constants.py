"""Named tolerances and physical constants, in one place (the trimesh ``tol`` style).

Every threshold the simulation core and the judge compare against lives here, so that a change of a
success definition is one visible edit. Units are SI: metres, radians, seconds, kilograms, newtons.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SettleTolerance:
    """The "settled" rule of benchmark version 1 (README, "Design notes").

    Attributes:
        window: Length of the pose window, in seconds of simulated time.
        max_translation: Largest allowed displacement of a body over the window, in metres.
        max_rotation: Largest allowed rotation of a body over the window, in radians.
        timeout: Time after release within which the object must settle, in seconds.
    """

    window: float = 0.2
    max_translation: float = 1e-3
    max_rotation: float = math.radians(0.5)
    timeout: float = 3.0


@dataclass(frozen=True)
class StabilityTolerance:
    """Thresholds that declare a simulation diverged.

    Attributes:
        max_kinetic_energy: Kinetic energy of the whole system above which it has blown up, in J.
        max_speed: Largest allowed generalized velocity magnitude of any dof (m/s or rad/s).
    """

    max_kinetic_energy: float = 2.0e4
    max_speed: float = 200.0


@dataclass(frozen=True)
class DriverTolerance:
    """Convergence tolerances of the robot driver's blocking commands.

    Attributes:
        base_position: Distance to a base goal that counts as reached, in metres.
        base_yaw: Heading error to a base goal that counts as reached, in radians.
        joint_position: Joint error that counts as reached, in rad (or m for prismatic joints).
        head_angle: Pan/tilt error that counts as reached by the head, in radians.
        torso_position: Torso height error that counts as reached, in metres.
        gripper_gap: Finger gap error that counts as reached when opening, in metres.
        contact_force: Pad normal force above which a pad is in contact, in newtons.
        rest_motion: Largest joint motion over ``rest_window`` for an arm to count as at rest,
            in rad.
        rest_window: Length of the window in which a blocking arm move that has not reached its
            goal checks for rest after the trajectory's end, in seconds of simulated time.
    """

    base_position: float = 0.01
    base_yaw: float = math.radians(1.0)
    joint_position: float = math.radians(0.5)
    head_angle: float = math.radians(0.1)
    torso_position: float = 0.002
    gripper_gap: float = 0.002
    contact_force: float = 0.5
    rest_motion: float = 1e-3
    rest_window: float = 0.25


@dataclass(frozen=True)
class PlacingTolerance:
    """The placing-success rule of benchmark version 1 (README, "Design notes").

    Attributes:
        max_rotation: Largest rotation between the intended pose at release and the final pose,
            in radians.
        max_clutter_motion: Largest displacement of any clutter object, in metres.
        stable_pose_drift: Largest rotation drift of the robot-free stable-pose check, in radians.
        face_match: Largest angle between a predicted support normal and a true stable pose's
            for the prediction to count as that face, in radians.
        surface_height: Largest height error of a detected surface, in metres.
    """

    max_rotation: float = math.radians(10.0)
    max_clutter_motion: float = 0.02
    stable_pose_drift: float = math.radians(10.0)
    face_match: float = math.radians(10.0)
    surface_height: float = 0.01


@dataclass(frozen=True)
class ThesisTargets:
    """The thesis's acceptance targets, as rates in [0, 1] (None where it set none).

    Attributes:
        surface_detection: A surface found whenever one exists.
        object_model: An object model always obtained.
        stable_pose: The stable pose right.
        placing_simple: Placing simple objects.
        placing_complex: Placing complex objects.
    """

    surface_detection: float = 1.0
    object_model: float = 1.0
    stable_pose: float = 0.70
    placing_simple: float = 0.80
    placing_complex: float = 0.50


#: Version of the success definitions; stored with every result. Bump it whenever a rule or a
#: tolerance of the judge changes, so results of different versions are never compared.
BENCHMARK_VERSION = 2

SETTLE = SettleTolerance()
PLACING = PlacingTolerance()
THESIS_TARGETS = ThesisTargets()
STABILITY = StabilityTolerance()
DRIVER = DriverTolerance()

#: Control period of the robot controllers (a multiple of the physics timestep), in seconds.
CONTROL_PERIOD = 0.01
