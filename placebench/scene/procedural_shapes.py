"""Random irregular solids for the ``procedural`` object set, each a pure function of one seed.

Shapes nobody designed, to measure stable-pose algorithms beyond the named set (issue 24). Four
kinds (:class:`ProceduralKind`), drawn with equal probability from the seed:

- ``blob``: a lumpy convex body, an ellipsoid whose radius is raised by a few random Gaussian
  bumps (one convex piece).
- ``union``: two to four convex pieces (boxes, blobs, rods) overlapping at random angles: a
  non-convex solid with re-entrant corners.
- ``slab``: a thin flat part (an irregular convex plate 1.2-3 cm thick), sometimes with a lump.
- ``rod``: an elongated part (a faceted rod 12-22 cm long, a pencil's irregular 5- to 8-sided
  section), sometimes bent into an L or a V.

Every shape is built from convex pieces, so its collision geometry is those pieces (no convex
decomposition to compute) and its visual mesh is their boolean union (manifold3d). The object
frame is the generators' convention: z up, lowest point at z = 0, centred in x and y on the
bounding box. Sizes are metres; an object's narrowest width (over every direction) is at most
:data:`MAX_NARROW_WIDTH`, so the PR2's gripper (0.09 m) can close on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from functools import lru_cache

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from placebench.scene.mesh_blocks import union

#: Largest narrowest width of a shape, metres: the gripper opens to 0.09 m.
MAX_NARROW_WIDTH = 0.07
#: Largest bounding-box diagonal of a shape, metres (a shape is scaled down to it).
MAX_DIAGONAL = 0.26
#: Points on each blob's sphere before its hull is taken.
BLOB_POINTS = 160


class ProceduralKind(Enum):
    """The kinds of procedural solid."""

    BLOB = "blob"
    UNION = "union"
    SLAB = "slab"
    ROD = "rod"


@dataclass(frozen=True)
class ProceduralShape:
    """One procedural solid.

    Attributes:
        seed: The seed it is a function of.
        kind: Its kind.
        mesh: The watertight visual mesh (the union of the pieces), object frame, metres.
        parts: The convex pieces' hull vertices, object frame, each shape (K, 3), metres.
    """

    seed: int
    kind: ProceduralKind
    mesh: trimesh.Trimesh
    parts: tuple[NDArray[np.float64], ...]


def kind_of(seed: int) -> ProceduralKind:
    """The kind a seed builds (its generator's first draw), without building the shape."""
    return list(ProceduralKind)[int(np.random.default_rng(seed).integers(len(ProceduralKind)))]


def _hull_points(points: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(points[ConvexHull(points).vertices], dtype=float)


def _sphere(n: int) -> NDArray[np.float64]:
    """``n`` nearly even unit directions (a Fibonacci lattice), shape (n, 3)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = math.pi * (3.0 - math.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _blob(rng: np.random.Generator, radii: NDArray[np.float64]) -> NDArray[np.float64]:
    """A lumpy convex blob about the origin with semi-axes near ``radii``, hull vertices (K, 3)."""
    dirs = _sphere(BLOB_POINTS)
    scale = np.ones(len(dirs))
    for _ in range(int(rng.integers(2, 6))):
        centre = rng.normal(size=3)
        centre /= np.linalg.norm(centre)
        width = float(rng.uniform(0.3, 0.8))
        scale += float(rng.uniform(0.08, 0.35)) * np.exp(-(((1.0 - dirs @ centre) / width) ** 2) * 4.0)
    return _hull_points(dirs * scale[:, None] * radii)


def _box(extents: NDArray[np.float64]) -> NDArray[np.float64]:
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    return corners * extents / 2.0


def _rod(rng: np.random.Generator, length: float, radius: float) -> NDArray[np.float64]:
    """A faceted rod along x from 0 to ``length``, hull vertices (K, 3).

    A pencil: an irregular 5- to 8-sided section of about ``radius``, the far end's section
    scaled by 0.6-1.2.
    """
    sides = int(rng.integers(5, 9))
    even = np.linspace(0.0, 2.0 * math.pi, sides, endpoint=False)
    angles = even + rng.uniform(-0.4, 0.4, sides) * (math.pi / sides)
    spokes = np.column_stack([np.cos(angles), np.sin(angles)])
    section = radius * rng.uniform(0.8, 1.0, sides)[:, None] * spokes
    taper = float(rng.uniform(0.6, 1.2))
    near = np.column_stack([np.zeros(sides), section])
    far = np.column_stack([np.full(sides, length), section * taper])
    return _hull_points(np.vstack([near, far]))


def _turned(
    points: NDArray[np.float64], rng: np.random.Generator, at: NDArray[np.float64]
) -> NDArray[np.float64]:
    rot = Rotation.random(random_state=np.random.default_rng(int(rng.integers(2**32))))
    return np.asarray(rot.apply(points), dtype=float) + at


def _pieces(kind: ProceduralKind, rng: np.random.Generator) -> list[NDArray[np.float64]]:
    if kind is ProceduralKind.BLOB:
        return [_blob(rng, rng.uniform([0.025, 0.025, 0.02], [0.045, 0.06, 0.07]))]
    if kind is ProceduralKind.SLAB:
        angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, int(rng.integers(5, 10))))
        radius = rng.uniform(0.035, 0.075, len(angles))
        outline = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
        thickness = float(rng.uniform(0.012, 0.03))
        plate = np.vstack(
            [
                np.column_stack([outline, np.zeros(len(outline))]),
                np.column_stack([outline, np.full(len(outline), thickness)]),
            ]
        )
        pieces = [_hull_points(plate)]
        if rng.random() < 0.5:  # a lump on top, off centre
            centre = outline.mean(axis=0)  # inside the convex plate, as is any point toward a vertex
            toward = outline[int(rng.integers(len(outline)))] - centre
            spot = np.append(centre + float(rng.uniform(0.1, 0.6)) * toward, thickness)
            pieces.append(_blob(rng, rng.uniform(0.012, 0.022, 3)) + spot)
        return pieces
    if kind is ProceduralKind.ROD:
        thick = float(rng.uniform(0.01, 0.022))
        length = float(rng.uniform(0.12, 0.22))
        if rng.random() < 0.5:
            return [_rod(rng, length, thick)]
        bend = float(rng.uniform(math.radians(40), math.radians(120)))
        first = _rod(rng, length * 0.55, thick)
        second = Rotation.from_euler("z", math.pi - bend).apply(_rod(rng, length * 0.45, thick))
        return [first, np.asarray(second, dtype=float)]
    pieces = []
    for _ in range(int(rng.integers(2, 5))):
        at = np.zeros(3)
        if pieces:  # inside a piece already there (convex: between its centroid and a vertex)
            host = pieces[int(rng.integers(len(pieces)))]
            centroid = host.mean(axis=0)
            at = centroid + float(rng.uniform(0.4, 0.9)) * (host[int(rng.integers(len(host)))] - centroid)
        which = int(rng.integers(3))
        if which == 0:
            piece = _box(rng.uniform(0.02, 0.08, 3))
        elif which == 1:
            piece = _blob(rng, rng.uniform(0.015, 0.035, 3))
        else:
            piece = _rod(rng, float(rng.uniform(0.05, 0.12)), float(rng.uniform(0.008, 0.018))) - [
                0.025,
                0.0,
                0.0,
            ]
        pieces.append(_turned(piece, rng, at))
    return pieces


def _narrowest(points: NDArray[np.float64]) -> float:
    hull = ConvexHull(points)
    proj = points[hull.vertices] @ hull.equations[:, :3].T
    return float(np.min(proj.max(axis=0) - proj.min(axis=0)))


@lru_cache(maxsize=32)
def build_shape(seed: int) -> ProceduralShape:
    """The procedural solid of ``seed`` (memoized: a trial builds its object more than once).

    The result is shared: copy its mesh before changing it (the ``procedural`` generator does).

    Args:
        seed: Any integer in [0, 2^63).

    Returns:
        The shape, scaled so that its diagonal is at most :data:`MAX_DIAGONAL` and its narrowest
        width at most :data:`MAX_NARROW_WIDTH`.
    """
    rng = np.random.default_rng(seed)
    kind = list(ProceduralKind)[int(rng.integers(len(ProceduralKind)))]  # as kind_of reads it
    pieces = _pieces(kind, rng)
    every = np.vstack(pieces)
    diagonal = float(np.linalg.norm(np.ptp(every, axis=0)))
    scale = min(1.0, MAX_DIAGONAL / diagonal, MAX_NARROW_WIDTH / _narrowest(every))
    pieces = [p * scale for p in pieces]
    hulls = [trimesh.convex.convex_hull(p) for p in pieces]
    mesh = hulls[0] if len(hulls) == 1 else union(*hulls)
    lo, hi = mesh.bounds
    shift = np.array([-(lo[0] + hi[0]) / 2.0, -(lo[1] + hi[1]) / 2.0, -lo[2]])
    mesh.apply_translation(shift)
    parts = tuple(p + shift for p in pieces)
    for part in parts:
        part.flags.writeable = False  # shared by every caller of the memo
    return ProceduralShape(seed, kind, mesh, parts)
