"""The held object's footprint in a stable pose: what stages 3-5 fit onto the surface."""

from __future__ import annotations

from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.footprint import Footprint
from placebench.geometry.hull import convex_hull_2d, polygon_area
from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.stable_pose import StablePose

#: Room kept around the object's shadow for the fingers holding it, metres.
FINGER_MARGIN = 0.02


def object_footprint(model: ObjectModel, pose: StablePose, margin: float = FINGER_MARGIN) -> Footprint:
    """The modelled object's footprint in ``pose`` (support frame), grown by ``margin``.

    Raises:
        DegenerateGeometryError: If the model's shadow spans no area.
    """
    local = pose.support_in_tool.inverse().transform_points(model.points)
    return Footprint.of_points(local[:, :2], margin)


def footprint_area(model: ObjectModel, pose: StablePose) -> float:
    """Area of the modelled object's shadow on its support plane, m^2 (0 if degenerate)."""
    local = pose.support_in_tool.inverse().transform_points(model.points)[:, :2]
    try:
        return float(polygon_area(convex_hull_2d(local)))
    except DegenerateGeometryError:
        return 0.0


def stage_footprint(model: ObjectModel, pose: StablePose) -> Footprint:
    """The footprint handed to stages 3-5.

    :func:`object_footprint`, or a disk of the shadow's area (at least 1 mm^2) where the shadow is
    flat (only its area matters then, and it is ~0).
    """
    try:
        return object_footprint(model, pose)
    except DegenerateGeometryError:
        return Footprint.disk(max(footprint_area(model, pose), 1e-6), FINGER_MARGIN)
