"""The honesty rule: pipeline stages see only what a real PR2 sees.

Stages (everything registered under a plug-in point except ``oracle``) must not import the scene's
ground truth (scene builder, ground-truth stable poses, object definitions and meshes, the judge)
and must not read ground-truth fields (``truth``, ``truth_geom_ids`` other than passing the
judge's labels through, simulator body poses of objects). The check is static, over the stage
modules' source, so a new stage that breaks the rule fails here.
"""

from __future__ import annotations

import ast
import inspect
import re
from types import ModuleType

import pytest

import placebench.motion.approach as approach
import placebench.perception.multiview as multiview
import placebench.perception.surface as surface
import placebench.pipeline.pipeline as pipeline
import placebench.placing.gripper_poses as gripper_poses
import placebench.placing.placer as placer
import placebench.placing.site_selection as site_selection
import placebench.stable_pose.bbox as bbox
import placebench.stable_pose.quasi_static as quasi_static
import placebench.stable_pose.ransac_plane as ransac_plane
import placebench.stable_pose.stable_pose as stable_pose
import placebench.stable_pose.thesis as thesis

STAGES = [
    multiview,
    surface,
    approach,
    thesis,
    quasi_static,
    ransac_plane,
    bbox,
    stable_pose,
    site_selection,
    gripper_poses,
    placer,
    pipeline,
]
FORBIDDEN_MODULES = (
    "placebench.scene.scene_builder",
    "placebench.scene.ground_truth",
    "placebench.scene.object_definition",
    "placebench.scene.physical_object",
    "placebench.scene.grasp_sampler",
    "placebench.evaluation",
)
#: Simulator fields that hold other bodies' true poses.
FORBIDDEN_ATTRIBUTES = {
    "xpos",
    "xquat",
    "xmat",
    "xipos",
    "geom_xpos",
    "geom_xmat",
    "body_pos",
    "truth",
    "touched_bodies",  # the gripper's simulator-side contact list
    "oracle",  # PlanningWorld.oracle reads the true scene
    "sim",
    "_sim",
}


@pytest.mark.parametrize("module", STAGES, ids=lambda m: m.__name__)
def test_stage_imports_no_ground_truth(module: ModuleType) -> None:
    tree = ast.parse(inspect.getsource(module))
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        for name in names:
            assert not name.startswith(FORBIDDEN_MODULES), f"{module.__name__} imports {name}"


@pytest.mark.parametrize("module", STAGES, ids=lambda m: m.__name__)
def test_stage_reads_no_true_poses(module: ModuleType) -> None:
    tree = ast.parse(inspect.getsource(module))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr in FORBIDDEN_ATTRIBUTES:
            raise AssertionError(f"{module.__name__} reads .{node.attr} (line {node.lineno})")


def test_truth_labels_are_only_passed_through() -> None:
    # Module 1 carries the ray's geom ids beside each point for the judge's metrics; it must not
    # use them in any decision (no comparison, no indexing of points by them).
    source = inspect.getsource(multiview)
    uses = [
        line.strip()
        for line in source.splitlines()
        if "truth_geom_ids" in line or re.search(r"\bids\b", line)
    ]
    for line in uses:
        assert not re.search(r"ids\s*(==|!=|<|>|in\b)", line), line
        assert "points[ids" not in line, line


def test_the_oracle_is_labelled() -> None:
    from placebench.pipeline.catalog import STABLE_POSE

    entry = next(e for e in STABLE_POSE.entries() if e.name == "oracle")
    assert "ORACLE" in entry.description
