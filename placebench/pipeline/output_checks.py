"""Checking every plug-in's product at its stage's boundary (benchmark version 2).

A plug-in's output is judged only when it is a valid product of its stage: the right type, finite
numbers, unit normals, a support polygon that spans an area. Anything else is the stage's
failure ``invalid_output`` with what was wrong, never a verdict (a ``StablePose`` made of NaN
used to be "judged" stable with 0 deg drift).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from placebench.geometry.pose import PlanarPose, Pose
from placebench.motion.approach import ApproachResult
from placebench.outcomes import FailureReason, StageError
from placebench.perception.multiview import ScanResult
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface, SurfaceSearch
from placebench.placing.placer import PlaceResult
from placebench.stable_pose.stable_pose import StablePose

#: How far from 1 a unit normal's length may be.
UNIT_TOLERANCE = 1e-6
#: Smallest support polygon area, m^2 (1 mm^2).
MIN_POLYGON_AREA = 1e-6


class InvalidOutputError(StageError):
    """A plug-in returned something that is not a valid product of its stage."""

    def __init__(self, what: str, problem: str) -> None:
        super().__init__(FailureReason.INVALID_OUTPUT, f"{what}: {problem}")


def _finite(what: str, value: Any, shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidOutputError(what, f"not numbers ({type(value).__name__})") from None
    if shape is not None and (
        array.ndim != len(shape)
        or any(n is not None and n != m for n, m in zip(shape, array.shape, strict=False))
    ):
        raise InvalidOutputError(what, f"shape {array.shape}, expected {shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidOutputError(what, "not finite (NaN or inf)")
    return array


def _instance(what: str, value: Any, kind: type) -> None:
    if not isinstance(value, kind):
        raise InvalidOutputError(what, f"a {type(value).__name__}, expected {kind.__name__}")


def _unit(what: str, value: Any) -> np.ndarray:
    v = _finite(what, value, (3,))
    if abs(float(np.linalg.norm(v)) - 1.0) > UNIT_TOLERANCE:
        raise InvalidOutputError(what, f"length {np.linalg.norm(v):.6g}, expected a unit vector")
    return v


def _pose(what: str, value: Any) -> None:
    _instance(what, value, Pose)
    _finite(f"{what}.position", value.position, (3,))
    q = _finite(f"{what}.quaternion", value.quaternion, (4,))
    if abs(float(np.linalg.norm(q)) - 1.0) > 1e-6:
        raise InvalidOutputError(f"{what}.quaternion", "not a unit quaternion")


def _model(what: str, model: Any) -> None:
    _instance(what, model, ObjectModel)
    points = _finite(f"{what}.points", model.points, (None, 3))
    if len(points) < 4:
        raise InvalidOutputError(f"{what}.points", f"{len(points)} points, a model needs at least 4")
    _finite(f"{what}.com_area_weighted", model.com_area_weighted, (3,))


def check_scan(scan: Any) -> None:
    """Module 1's product: a :class:`ScanResult` with a finite model of at least 4 points."""
    _instance("model_object result", scan, ScanResult)
    _model("model_object result.model", scan.model)


def check_stable_poses(poses: Any) -> None:
    """Module 2's product: a list of valid :class:`StablePose` (possibly empty)."""
    if not isinstance(poses, list | tuple):
        raise InvalidOutputError(
            "stable_pose result", f"a {type(poses).__name__}, expected a list of StablePose"
        )
    for i, pose in enumerate(poses):
        what = f"stable_pose result[{i}]"
        _instance(what, pose, StablePose)
        _unit(f"{what}.normal", pose.normal)
        _finite(f"{what}.offset", pose.offset, ())
        _finite(f"{what}.com", pose.com, (3,))
        _finite(f"{what}.score", pose.score, ())
        polygon = _finite(f"{what}.polygon", pose.polygon, (None, 3))
        if len(polygon) < 3:
            raise InvalidOutputError(f"{what}.polygon", f"{len(polygon)} vertices, a polygon needs 3")
        centred = polygon - polygon.mean(axis=0)
        area = 0.5 * float(np.linalg.norm(np.cross(centred, np.roll(centred, -1, axis=0)).sum(axis=0)))
        if area < MIN_POLYGON_AREA:
            raise InvalidOutputError(f"{what}.polygon", f"area {area:.3g} m^2: degenerate")
        _pose(f"{what}.support_in_tool", pose.support_in_tool)


def check_surface_search(found: Any) -> None:
    """Module 3's product: a :class:`SurfaceSearch` holding a valid :class:`Surface`."""
    _instance("find_surface result", found, SurfaceSearch)
    surface = found.surface
    _instance("find_surface result.surface", surface, Surface)
    _unit("find_surface result.surface.plane.normal", surface.plane.normal)
    if float(surface.plane.normal[2]) <= 0.0:
        raise InvalidOutputError(
            "find_surface result.surface.plane.normal",
            f"{np.round(surface.plane.normal, 3).tolist()} points down: a surface's normal points up "
            "(Plane.oriented([0, 0, 1]))",
        )
    _finite("find_surface result.surface.plane.offset", surface.plane.offset, ())
    _finite("find_surface result.surface.height", surface.height, ())
    _finite("find_surface result.surface.centroid", surface.centroid, (3,))
    if len(_finite("find_surface result.surface.polygon", surface.polygon, (None, 2))) < 3:
        raise InvalidOutputError("find_surface result.surface.polygon", "fewer than 3 vertices")
    _finite("find_surface result.seen", found.seen, (None, 3))


def check_approach(result: Any) -> None:
    """Module 4's product: an :class:`ApproachResult` with a finite goal."""
    _instance("approach result", result, ApproachResult)
    _instance("approach result.goal", result.goal, PlanarPose)
    _finite("approach result.goal", (result.goal.x, result.goal.y, result.goal.yaw), (3,))
    if result.surface is not None:
        check_surface_search(SurfaceSearch(result.surface, np.zeros((0, 3))))


def check_place(result: Any) -> None:
    """Module 5's product: a :class:`PlaceResult`; released, with a finite release pose and time."""
    _instance("place result", result, PlaceResult)
    if result.released:
        _pose("place result.tool_pose", result.tool_pose)
        _finite("place result.release_time", result.release_time, ())
    elif not isinstance(result.failure, FailureReason):
        raise InvalidOutputError("place result.failure", "not released, and no FailureReason given")
