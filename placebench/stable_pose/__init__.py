"""Module 2, ``stable_pose``: how the modelled object can rest on a flat surface.

Importing this package registers the built-in algorithms (``thesis``, ``thesis-margin``,
``quasi-static``, ``ransac-plane``, ``bbox``, ``oracle``) in :data:`STABLE_POSE`.
"""

from placebench.stable_pose import bbox, oracle, quasi_static, ransac_plane, thesis  # noqa: F401
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import STABLE_POSE, StablePose, StablePoseAlgorithm

__all__ = ["STABLE_POSE", "GripperModel", "StablePose", "StablePoseAlgorithm"]
