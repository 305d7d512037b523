"""The view filters' shortcuts give exactly what the plain computations give."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import trimesh

from placebench.geometry.point_cloud import voxel_downsample_indices
from placebench.geometry.pose import Pose
from placebench.perception.views import without_held


@pytest.mark.parametrize("margin", [-0.005, 0.0, 0.01, 0.03])
def test_without_held_tests_only_points_that_can_be_inside_and_drops_the_same(margin: float) -> None:
    rng = np.random.default_rng(7)
    for _ in range(10):
        hull = trimesh.convex.convex_hull(rng.normal(size=(30, 3)) * rng.uniform(0.005, 0.08, size=3))
        normals = np.asarray(hull.face_normals)
        offsets = -np.einsum("ij,ij->i", normals, np.asarray(hull.triangles_center))
        model = SimpleNamespace(
            hull=SimpleNamespace(vertices=np.asarray(hull.vertices), normals=normals, offsets=offsets)
        )
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        tool = Pose.from_matrix(rng.normal(size=3) * 0.1, q * np.sign(np.linalg.det(q)))
        pts = tool.transform_points(rng.normal(size=(20000, 3)) * 0.1)
        local = tool.inverse().transform_points(pts)
        plain = pts[~(np.max(local @ normals.T + offsets, axis=1) < margin)]
        got = without_held(pts, tool, model, margin)  # type: ignore[arg-type]
        assert np.array_equal(got, plain)
        assert len(got) < len(pts) or margin < 0


def test_voxel_downsampling_keeps_the_point_nearest_each_voxel_mean() -> None:
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 0.1, size=(5000, 3))
    kept = voxel_downsample_indices(pts, 0.02)
    keys = np.floor(pts / 0.02).astype(int)
    for index in kept[:50]:
        same = np.flatnonzero((keys == keys[index]).all(axis=1))
        mean = pts[same].mean(axis=0)
        nearest = same[np.argmin(np.linalg.norm(pts[same] - mean, axis=1))]
        assert index == nearest
    assert len(kept) == len({tuple(k) for k in keys})
