"""Point-cloud and geometry tools: exact answers on constructed cases, named errors on bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from placebench.geometry.clustering import euclidean_clusters
from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.hull import convex_hull_2d, convex_hull_3d, points_in_polygon, polygon_area
from placebench.geometry.point_cloud import (
    nearest_neighbors,
    radius_outlier_mask,
    statistical_outlier_mask,
    voxel_downsample,
    voxel_downsample_indices,
)
from placebench.geometry.ransac import Plane, centred_offset, fit_plane_lstsq, ransac_plane


def test_ransac_finds_a_plane_among_70_percent_outliers(rng: np.random.Generator) -> None:
    n_in, n_out = 300, 700
    xy = rng.uniform(-1, 1, size=(n_in, 2))
    normal = np.array([0.1, -0.2, 1.0]) / np.linalg.norm([0.1, -0.2, 1.0])
    inliers = np.column_stack([xy, -(normal[0] * xy[:, 0] + normal[1] * xy[:, 1] + 0.3) / normal[2]])
    inliers += rng.normal(scale=0.002, size=inliers.shape)
    outliers = rng.uniform(-1, 1, size=(n_out, 3))
    pts = np.vstack([inliers, outliers])
    fit = ransac_plane(pts, rng, threshold=0.01, iterations=800)
    assert abs(abs(float(fit.plane.normal @ normal)) - 1.0) < 1e-3
    found = set(fit.inliers.tolist())
    assert len(found & set(range(n_in))) >= 0.98 * n_in
    assert len(found - set(range(n_in))) < 0.03 * n_out


@pytest.mark.parametrize("start", [-0.012, -0.006, 0.0, 0.009])
def test_centred_offset_moves_a_band_to_the_centre_of_its_points(start: float) -> None:
    """A top seen at 2.5 m: 9 mm of noise in 5 mm steps, the 2 cm band started up to 1.2 cm off."""
    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 1, size=(3000, 2))
    z = 0.7 + np.round(rng.normal(scale=0.009, size=len(xy)) / 0.005) * 0.005
    pts = np.column_stack([xy, z])
    plane = centred_offset(Plane(np.array([0.0, 0.0, 1.0]), -(0.7 + start)), pts, 0.02, 0.02)
    np.testing.assert_allclose(plane.normal, [0, 0, 1])
    assert -plane.offset == pytest.approx(0.7, abs=0.0015)


def test_centred_offset_moves_at_most_max_shift_and_not_without_points() -> None:
    pts = np.column_stack([np.zeros((50, 2)), np.full(50, 0.715)])
    up = np.array([0.0, 0.0, 1.0])
    assert -centred_offset(Plane(up, -0.7), pts, 0.02, 0.005).offset == pytest.approx(0.705)
    assert -centred_offset(Plane(up, -0.7), pts, 0.02, 0.02).offset == pytest.approx(0.715)
    far = Plane(up, -0.5)
    assert centred_offset(far, pts, 0.01, 0.02).offset == far.offset
    assert centred_offset(far, np.zeros((0, 3)), 0.01, 0.02).offset == far.offset
    with pytest.raises(DegenerateGeometryError, match="threshold must be > 0"):
        centred_offset(far, pts, 0.0, 0.02)


def test_plane_fit_is_exact_and_orientable() -> None:
    pts = np.array([[0, 0, 1.0], [1, 0, 1.0], [0, 1, 1.0], [1, 1, 1.0]])
    plane = fit_plane_lstsq(pts).oriented([0, 0, 1])
    np.testing.assert_allclose(plane.normal, [0, 0, 1], atol=1e-12)
    assert plane.offset == pytest.approx(-1.0)
    np.testing.assert_allclose(plane.distances([[0, 0, 3.0]]), [2.0])


def test_cube_hull_is_exact() -> None:
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 2) for z in (0, 3)], float)
    inside = np.random.default_rng(0).uniform([0, 0, 0], [1, 2, 3], size=(50, 3))
    hull = convex_hull_3d(np.vstack([corners, inside]))
    assert hull.volume == pytest.approx(6.0)
    assert hull.areas.sum() == pytest.approx(2 * (2 + 3 + 6))
    np.testing.assert_allclose(hull.volume_centroid(), [0.5, 1.0, 1.5], atol=1e-12)
    np.testing.assert_allclose(hull.area_centroid(), [0.5, 1.0, 1.5], atol=1e-12)
    assert len(hull.vertices) == 8
    # Outward normals: every vertex is on the inner side of every facet.
    assert np.all(hull.vertices @ hull.normals.T + hull.offsets <= 1e-9)
    tri = hull.vertices[hull.triangles]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.all(np.einsum("ij,ij->i", cross, hull.normals) > 0)
    assert hull.contains([0.5, 1.0, 1.5])
    assert not hull.contains([2.0, 1.0, 1.5])


def test_polygon_routines_are_exact() -> None:
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    assert polygon_area(square) == pytest.approx(4.0)
    assert polygon_area(square[::-1]) == pytest.approx(-4.0)
    hull = convex_hull_2d(np.vstack([square, [[1, 1], [0.5, 1.5]]]))
    assert polygon_area(hull) == pytest.approx(4.0)
    mask = points_in_polygon([[1, 1], [3, 1], [2, 1], [0, 0], [-0.1, 1]], square)
    assert mask.tolist() == [True, False, True, True, False]
    l_shape = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float)
    assert points_in_polygon([[1.5, 1.5], [0.5, 1.5]], l_shape).tolist() == [False, True]
    assert polygon_area(l_shape) == pytest.approx(3.0)


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (np.zeros((0, 3)), "at least 4"),
        (np.zeros((1, 3)), "at least 4"),
        (np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3.0]]), "coplanar or collinear"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0], [0.5, 0.2, 0]]), "coplanar"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]]), "finite"),
        (np.zeros((5, 2)), r"shape \(N, 3\)"),
    ],
)
def test_degenerate_hulls_raise_named_errors(points: np.ndarray, message: str) -> None:
    with pytest.raises(DegenerateGeometryError, match=message):
        convex_hull_3d(points)


def test_other_degenerate_inputs(rng: np.random.Generator) -> None:
    with pytest.raises(DegenerateGeometryError, match="collinear"):
        convex_hull_2d([[0, 0], [1, 1], [2, 2]])
    with pytest.raises(DegenerateGeometryError, match="at least 3"):
        ransac_plane(np.zeros((2, 3)), rng)
    with pytest.raises(DegenerateGeometryError, match="collinear"):
        ransac_plane(np.array([[i, 2 * i, 3 * i] for i in range(10)], float), rng)
    with pytest.raises(DegenerateGeometryError, match="finite"):
        voxel_downsample([[np.inf, 0, 0]], 0.1)
    with pytest.raises(DegenerateGeometryError, match="voxel size"):
        voxel_downsample([[0, 0, 0]], 0.0)
    assert len(voxel_downsample(np.zeros((0, 3)), 0.1)) == 0
    assert euclidean_clusters(np.zeros((0, 3)), 0.1) == []


def test_voxel_downsample_keeps_one_point_per_voxel(rng: np.random.Generator) -> None:
    pts = rng.uniform(0, 1, size=(5000, 3))
    idx = voxel_downsample_indices(pts, 0.25)
    keys = {tuple(k) for k in np.floor(pts[idx] / 0.25).astype(int)}
    assert len(keys) == len(idx) == 64


def _nearest_per_voxel_by_sorting(pts: np.ndarray, voxel: float) -> np.ndarray:
    """The definition, by brute force: per voxel, the point nearest its mean, ties to the first."""
    keys = np.floor(pts / voxel).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    sums = np.stack(
        [np.bincount(inverse, weights=pts[:, a], minlength=len(counts)) for a in range(3)], axis=1
    )
    dist = np.linalg.norm(pts - (sums / counts[:, None])[inverse], axis=1)
    order = np.lexsort((np.arange(len(pts)), dist, inverse))
    first = np.ones(len(order), dtype=bool)
    first[1:] = inverse[order][1:] != inverse[order][:-1]
    return np.sort(order[first])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 3000), st.sampled_from([0.003, 0.01, 0.05]), st.booleans())
def test_voxel_downsample_picks_what_sorting_picks(seed: int, n: int, voxel: float, coarse: bool) -> None:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.2, 0.2, size=(n, 3))
    if coarse:  # points on a grid: many exactly equal distances, and duplicate points
        pts = np.round(pts / 0.004) * 0.004
    np.testing.assert_array_equal(
        voxel_downsample_indices(pts, voxel), _nearest_per_voxel_by_sorting(pts, voxel)
    )


def test_voxel_downsample_over_more_cells_than_an_int64_key_takes_the_numpy_form() -> None:
    rng = np.random.default_rng(6)
    pts = np.vstack([rng.uniform(-0.01, 0.01, (300, 3)), rng.uniform(-0.01, 0.01, (300, 3)) + 1e6])
    assert float(np.prod(np.ptp(pts, axis=0) / 0.001)) > 2**62  # the compiled form's keys overflow
    from placebench.geometry.voxel_kernel import nearest_to_voxel_means

    assert nearest_to_voxel_means(pts, 0.001).size == 0  # so it declines, and NumPy's form answers
    assert nearest_to_voxel_means(pts[:300], 0.001).size > 0
    np.testing.assert_array_equal(
        voxel_downsample_indices(pts, 0.001), _nearest_per_voxel_by_sorting(pts, 0.001)
    )


def test_the_compiled_voxel_pass_is_the_numpy_form_on_a_view() -> None:
    """A head view's cloud: neighbouring points share voxels (the pass's shortcut)."""
    from placebench.geometry.point_cloud import _nearest_by_arrays
    from placebench.geometry.voxel_kernel import nearest_to_voxel_means

    u, v = np.meshgrid(np.linspace(-0.5, 0.5, 320), np.linspace(-0.4, 0.4, 240))
    depth = 2.0 + 0.3 * np.sin(3 * u) * np.cos(2 * v) + np.random.default_rng(1).normal(0, 0.002, u.shape)
    pts = np.column_stack([(u * depth).ravel(), (v * depth).ravel(), depth.ravel()])
    for voxel in (0.005, 0.01, 0.03):
        got = nearest_to_voxel_means(pts, voxel)
        np.testing.assert_array_equal(got, _nearest_by_arrays(pts, voxel))
        assert 100 < len(got) < len(pts)


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 5), st.floats(0.05, 0.3))
def test_clusters_separate_distant_blobs(k: int, spread: float) -> None:
    rng = np.random.default_rng(k)
    centers = np.arange(k)[:, None] * np.array([[5.0, 0, 0]])
    pts = np.vstack([c + rng.uniform(-spread, spread, size=(40, 3)) for c in centers])
    clusters = euclidean_clusters(pts, tolerance=1.0)
    assert len(clusters) == k
    assert sorted(len(c) for c in clusters) == [40] * k


def test_outlier_removal_and_neighbours(rng: np.random.Generator) -> None:
    dense = rng.normal(scale=0.01, size=(500, 3))
    far = np.array([[1.0, 1.0, 1.0], [-1.0, 0.5, 0.0]])
    pts = np.vstack([dense, far])
    assert not radius_outlier_mask(pts, 0.05, 3)[-2:].any()
    assert radius_outlier_mask(pts, 0.05, 3)[:500].mean() > 0.95
    assert not statistical_outlier_mask(pts, k=8, std_ratio=2.0)[-2:].any()
    dist, idx = nearest_neighbors(pts, [[1.0, 1.0, 1.1]])
    assert idx[0] == 500
    assert dist[0] == pytest.approx(0.1)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 2000), st.sampled_from([0.0, 0.01, 0.15]))
def test_the_box_selections_are_the_array_expressions(seed: int, n: int, half: float) -> None:
    from placebench.geometry.point_select import beyond, inside_box, within_ball, within_cube

    rng = np.random.default_rng(seed)
    pts = np.round(rng.uniform(-0.3, 0.3, (n, 3)), 2)  # on a grid: points on the boxes' faces
    centre = np.round(rng.uniform(-0.1, 0.1, 3), 2)
    np.testing.assert_array_equal(
        within_cube(pts, centre, half), np.all(np.abs(pts - centre) <= half, axis=1)
    )
    lo, hi = centre - half, centre + 2 * half
    want = np.flatnonzero(np.all((pts >= lo) & (pts <= hi), axis=1))
    np.testing.assert_array_equal(inside_box(pts, lo, hi), want)
    radius = 0.1 + half
    ball = np.flatnonzero(np.sum((pts - centre) ** 2, axis=1) < radius**2)
    np.testing.assert_array_equal(within_ball(pts, centre, radius), ball)
    far = np.linalg.norm(pts - centre, axis=1) > radius
    np.testing.assert_array_equal(beyond(pts, centre, radius), far)
    if n:  # a column-major cloud is taken as well
        np.testing.assert_array_equal(inside_box(np.asfortranarray(pts), lo, hi), want)
