"""Judging surface detection and the base approach (reads ground truth).

Surface detection succeeds when the chosen surface is a true placement surface (its plane within
1 cm of the top's height and its centroid over the top) whenever one exists, and when "none found"
is reported where none exists. A surface reported on a ramp, cone or signage drum is counted
separately as a false detection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from placebench.constants import PLACING
from placebench.geometry.hull import points_in_polygon
from placebench.perception.surface import Surface
from placebench.scene.trial_scene import SceneTruth

#: Largest height error of a detected surface, metres.
HEIGHT_TOLERANCE = PLACING.surface_height


@dataclass(frozen=True)
class SurfaceVerdict:
    """The judge's view of a surface search.

    Attributes:
        success: Detection success by the benchmark's definition.
        matched: Body name of the true surface found (None if none).
        false_detection: Name of the non-surface the reported surface lies on, if any.
        height_error: The found height minus that of the true top under its centroid (the
            nearest in height where tops overlap), metres; None where no true top lies under it.
    """

    success: bool
    matched: str | None
    false_detection: str | None
    height_error: float | None = None


def judge_surface(found: Surface | None, truth: SceneTruth) -> SurfaceVerdict:
    """Judges one surface search against the scene's ground truth."""
    if found is None:
        return SurfaceVerdict(not truth.surfaces, None, None)
    center = found.centroid[None, :2]
    under = [s for s in truth.surfaces if points_in_polygon(center, s.polygon)[0]]
    error = min((found.height - s.height for s in under), key=abs, default=None)
    for s in under:
        if abs(found.height - s.height) <= HEIGHT_TOLERANCE:
            return SurfaceVerdict(True, s.body, None, error)
    for f in truth.furniture:
        if not f.is_surface and math.hypot(found.centroid[0] - f.x, found.centroid[1] - f.y) < f.radius:
            return SurfaceVerdict(False, None, f.name, error)
    return SurfaceVerdict(False, None, None, error)


def centroid_reach(shoulder_xy: np.ndarray, surface: Surface) -> float:
    """Horizontal distance from a shoulder to the surface centroid, metres."""
    return float(np.linalg.norm(surface.centroid[:2] - np.asarray(shoulder_xy, dtype=float)))
