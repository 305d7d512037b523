"""How good an object model is, against the true mesh (judge only).

- coverage: fraction of the true surface within 5 mm of a model point;
- Chamfer distance: the mean of the model-to-surface and surface-to-model nearest distances;
- contamination: fraction of model points whose ray hit the robot or the scene, not the object
  (labels from the judge's capture log, :mod:`placebench.robot.capture_log`; a stage never sees them).
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.geometry.point_cloud import nearest_neighbors
from placebench.geometry.pose import Pose

#: A true surface point is covered when a model point lies this close, metres.
COVERAGE_RADIUS = 0.005
#: Surface samples used for the metrics.
SURFACE_SAMPLES = 20000
#: Acceptance figures for simple objects with noise on.
COVERAGE_TARGET = 0.80
CHAMFER_TARGET = 0.005


@dataclass(frozen=True)
class ObjectModelMetrics:
    """Quality of one object model.

    Attributes:
        coverage: Fraction of the true surface within 5 mm of a model point.
        chamfer: Symmetric mean nearest distance, metres.
        contamination: Fraction of model points not on the object.
        points: Number of model points.
    """

    coverage: float
    chamfer: float
    contamination: float
    points: int


def object_model_metrics(
    model_points: NDArray[np.float64],
    point_labels: NDArray[np.int32],
    true_mesh: trimesh.Trimesh,
    object_in_tool: Pose,
    object_geoms: Collection[int],
    seed: int = 0,
) -> ObjectModelMetrics:
    """Computes the metrics of a model.

    Args:
        model_points: Model points in the tool frame, shape (N, 3).
        point_labels: Geom behind each model point, shape (N,) (the judge's capture log).
        true_mesh: The object's true mesh, object frame.
        object_in_tool: True pose of the object in the tool frame at the scan.
        object_geoms: Geom ids of the object.
        seed: Seed of the surface sampling.
    """
    samples, _ = trimesh.sample.sample_surface_even(true_mesh, SURFACE_SAMPLES, seed=seed)
    surface = object_in_tool.transform_points(np.asarray(samples))
    to_model, _ = nearest_neighbors(model_points, surface)
    to_surface, _ = nearest_neighbors(surface, model_points)
    on_object = np.isin(point_labels, np.fromiter(object_geoms, dtype=int))
    return ObjectModelMetrics(
        coverage=float(np.mean(to_model <= COVERAGE_RADIUS)),
        chamfer=float(0.5 * (to_model.mean() + to_surface.mean())),
        contamination=float(1.0 - on_object.mean()) if len(on_object) else 0.0,
        points=len(model_points),
    )
