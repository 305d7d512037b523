"""Building blocks of the parametric object meshes: primitives, revolutions, extrusions, booleans."""

from __future__ import annotations

import numpy as np
import trimesh
from shapely.geometry import Polygon
from shapely.geometry import box as shapely_box

#: Number of segments around revolved and cylindrical shapes.
SECTIONS = 48


def union(*meshes: trimesh.Trimesh) -> trimesh.Trimesh:
    """The boolean union of closed meshes (manifold3d)."""
    return trimesh.boolean.union(list(meshes), engine="manifold")


def difference(a: trimesh.Trimesh, b: trimesh.Trimesh) -> trimesh.Trimesh:
    """``a`` minus ``b`` (manifold3d)."""
    return trimesh.boolean.difference([a, b], engine="manifold")


def cylinder(radius: float, height: float, z0: float = 0.0) -> trimesh.Trimesh:
    """Vertical cylinder from ``z0`` to ``z0 + height``."""
    mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=SECTIONS)
    mesh.apply_translation([0.0, 0.0, z0 + height / 2.0])
    return mesh


def box(x: float, y: float, z: float, center: tuple[float, float, float]) -> trimesh.Trimesh:
    """A box of extents ``(x, y, z)`` centred at ``center``, metres."""
    mesh = trimesh.creation.box(extents=[x, y, z])
    mesh.apply_translation(center)
    return mesh


def revolve(profile: list[tuple[float, float]]) -> trimesh.Trimesh:
    """Solid of revolution about z of a (radius, z) profile running from the axis to the axis."""
    return trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=SECTIONS)


def extrude(polygon: Polygon, height: float, z0: float = 0.0) -> trimesh.Trimesh:
    """A vertical prism of ``polygon`` from ``z0`` to ``z0 + height``."""
    mesh = trimesh.creation.extrude_polygon(polygon, height)
    mesh.apply_translation([0.0, 0.0, z0])
    return mesh


def rounded_rect(x: float, y: float, radius: float) -> Polygon:
    """An ``x`` by ``y`` rectangle centred at the origin with corners rounded by ``radius``."""
    r = min(radius, 0.49 * min(x, y))
    return shapely_box(-x / 2 + r, -y / 2 + r, x / 2 - r, y / 2 - r).buffer(r, quad_segs=8)


def rotate(mesh: trimesh.Trimesh, angle: float, axis: tuple[float, float, float]) -> trimesh.Trimesh:
    """``mesh`` turned in place by ``angle`` (radians) about ``axis`` through the origin."""
    mesh.apply_transform(trimesh.transformations.rotation_matrix(angle, axis))
    return mesh


def tube(points: np.ndarray, radii: np.ndarray) -> trimesh.Trimesh:
    """A smooth tapered tube: the union of convex hulls of consecutive spheres along a path."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    pieces = []
    for i in range(len(points) - 1):
        a = sphere.vertices * radii[i] + points[i]
        b = sphere.vertices * radii[i + 1] + points[i + 1]
        pieces.append(trimesh.Trimesh(np.vstack([a, b])).convex_hull)
    return union(*pieces)


def on_floor(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Centres in x, y on the bounding box and puts the lowest point at z = 0."""
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2.0, -(lo[1] + hi[1]) / 2.0, -lo[2]])
    return mesh
