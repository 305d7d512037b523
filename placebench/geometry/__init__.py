"""Geometry: poses, transforms and (later) point-cloud tools."""

from placebench.geometry.pose import PlanarPose, Pose, quat_angle, wrap_angle

__all__ = ["PlanarPose", "Pose", "quat_angle", "wrap_angle"]
