"""The key facts of each stage's product, as JSON values: for trial logs, recordings and ``show``.

Everything here is the robot's own belief (what the stage produced), never the scene's truth:
the chosen stable pose (in the tool frame), the surface found, the base goal, the site and roll.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from placebench.motion.approach import ApproachResult
from placebench.outcomes import Stage
from placebench.perception.multiview import ScanResult
from placebench.perception.surface import SurfaceSearch
from placebench.placing.placer import PlaceResult
from placebench.stable_pose.stable_pose import StablePose

#: Decimals kept for metres and radians (0.1 mm, about 0.006 deg).
_DECIMALS = 4


def _vec(values: Any) -> list[float]:
    return [round(float(v), _DECIMALS) for v in np.asarray(values, dtype=float).ravel()]


def product_facts(stage: Stage, product: Any) -> dict[str, Any]:
    """The key facts of ``stage``'s product (an empty dict for a stage with none).

    Args:
        stage: The stage that produced it.
        product: What the pipeline's observer is handed for that stage (the place stage's
            :class:`~placebench.placing.placer.PlaceResult` for ``place``).
    """
    if stage is Stage.MODEL_OBJECT and isinstance(product, ScanResult):
        return {
            "model_points": len(product.model.points),
            "scan_s": round(product.duration, 2),
            "skipped_views": list(product.skipped_views),
        }
    if stage is Stage.STABLE_POSE and isinstance(product, Sequence) and product:
        return _poses(product)
    if stage is Stage.FIND_SURFACE and isinstance(product, SurfaceSearch):
        s = product.surface
        return {
            "surface_height_m": round(s.height, _DECIMALS),
            "surface_centroid": _vec(s.centroid),
            "surface_area_m2": round(s.area, _DECIMALS),
        }
    if stage is Stage.APPROACH and isinstance(product, ApproachResult):
        g = product.goal
        return {
            "base_goal": _vec([g.x, g.y]),
            "base_goal_yaw_deg": round(math.degrees(g.yaw), 2),
            "reached": bool(product.reached),
            "position_error_m": round(product.position_error, _DECIMALS),
        }
    if stage is Stage.PLACE and isinstance(product, PlaceResult):
        return _place(product)
    return {}


def _poses(poses: Sequence[StablePose]) -> dict[str, Any]:
    best = poses[0]
    return {
        "candidates": len(poses),
        "chosen_normal_tool": _vec(best.normal),
        "chosen_score": round(float(best.score), _DECIMALS),
        "support_vertices": len(best.polygon),
    }


def _place(result: PlaceResult) -> dict[str, Any]:
    facts: dict[str, Any] = {
        "released": result.released,
        "candidates_tried": result.candidates,
        "pose_rank": result.pose_rank,
        "descent_blocked": result.descent_blocked,
    }
    if result.site is not None:
        facts["site"] = _vec(result.site.position)
        if result.site.crowded:
            facts["crowded_site"] = True
    if result.roll is not None:
        facts["roll_deg"] = round(math.degrees(result.roll), 1)
    if result.tool_pose is not None:
        facts["release_tool_position"] = _vec(result.tool_pose.position)
    if result.release_time is not None:
        facts["release_time_s"] = round(result.release_time, 3)
    if result.failures:
        facts["candidate_failures"] = dict(sorted(result.failures.items()))
    return facts
