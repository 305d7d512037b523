"""``thesis`` and ``thesis-margin``: the thesis's Algorithms 2-7 on the convex hull.

1. Alg. 2: the hull of the model points, triangle normals oriented outward (away from the hull's
   centroid).
2. Alg. 3: flat patches: for each triangle, every triangle whose normal lies within the relaxation
   angle of its normal; patches sorted by area, largest first (duplicates dropped).
3. Alg. 4: the centre of mass: the area-weighted centroid of the hull triangles.
4. Alg. 5: each patch flattened by RANSAC over its vertices (threshold from the patch's bounding
   box), the plane pushed against the hull, and its outline taken as the 2-D hull of the points on
   it.
5. Alg. 6: the gripper's three boxes must lie on the object's side of the plane.
6. Alg. 7: the first patch, largest first, whose CoM projection falls inside its polygon and which
   spares the gripper wins; the others that pass follow in area order.

``thesis-margin`` (the thesis's future work) ranks the feasible patches by stability margin (the
CoM projection's distance to the polygon's edge over the CoM's height) and drops those below a
minimum margin.
"""

from __future__ import annotations

import math

import numpy as np

from placebench.geometry.pose import tangent_basis
from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import (
    SUPPORT_TOLERANCE,
    StablePose,
    StablePoseAlgorithm,
    make_pose,
    stability_margin_2d,
)

#: Default relaxation angle of a flat patch, radians.
RELAXATION = math.radians(10.0)
#: RANSAC threshold as a fraction of a patch's bounding-box diagonal.
RANSAC_FRACTION = 0.02
#: Patches tried at most (largest first).
MAX_PATCHES = 64
#: Depth (metres) by which a patch's mean-normal plane may cut the gripper and still be refined.
PRESCREEN_SLACK = 0.01
#: Feasible candidates returned at most.
MAX_CANDIDATES = 3


def _plane_basis(normal: np.ndarray) -> np.ndarray:
    """Two unit vectors spanning the plane normal to ``normal``, shape (3, 2)."""
    return np.stack(tangent_basis(normal), axis=1)


def _com_projects_inside(contact: np.ndarray, normal: np.ndarray, com: np.ndarray) -> bool:
    """Whether ``com`` projects inside the convex hull of the ``contact`` points on the plane.

    The origin (the CoM's projection) lies inside the hull of 2-D points exactly when the points'
    directions around it leave no angular gap of pi or more: no hull construction needed.
    """
    if len(contact) < 3:
        return False
    pts = (contact - com) @ _plane_basis(normal)
    angles = np.sort(np.arctan2(pts[:, 1], pts[:, 0]))
    gaps = np.diff(np.concatenate([angles, angles[:1] + 2.0 * math.pi]))
    return bool(gaps.max() < math.pi - 1e-9)


def _flatten(
    verts: np.ndarray,
    mean_normal: np.ndarray,
    threshold: float,
    rng: np.random.Generator,
    iterations: int = 30,
) -> np.ndarray:
    """Algorithm 5's RANSAC plane through a patch's vertices, refined by least squares.

    Returns the plane's unit normal on the side of ``mean_normal`` (the patch's mean normal if the
    vertices are degenerate).
    """
    n = len(verts)
    idx = rng.integers(0, n, size=(iterations, 3))
    first = verts[idx[:, 0]]
    u = verts[idx[:, 1]] - first
    v = verts[idx[:, 2]] - first
    normals = np.empty((iterations, 3))
    normals[:, 0] = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
    normals[:, 1] = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
    normals[:, 2] = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    norms = np.sqrt((normals**2).sum(axis=1))
    ok = norms > 1e-12
    if ok.all():  # the usual case: no boolean indexing
        normals /= norms[:, None]
    elif ok.any():
        normals, first = normals[ok] / norms[ok, None], first[ok]
    else:
        return mean_normal
    offsets = -(normals * first).sum(axis=1)
    counts = (np.abs(verts @ normals.T + offsets) < threshold).sum(axis=0)
    best = int(np.argmax(counts))
    inliers = verts[np.abs(verts @ normals[best] + offsets[best]) < threshold]
    if len(inliers) >= 3:
        centered = inliers - inliers.mean(axis=0)
        _, vecs = np.linalg.eigh(centered.T @ centered)
        normal = vecs[:, 0]
    else:
        normal = normals[best]
    return normal if float(normal @ mean_normal) >= 0 else -normal


class ThesisStablePose(StablePoseAlgorithm):
    """The thesis's flat-patch algorithm (Algorithms 2-7), patches largest first."""

    name = "thesis"

    def __init__(self, relaxation: float = RELAXATION, seed: int = 0) -> None:
        self.relaxation = relaxation
        self.seed = seed

    def _normals(self, model: ObjectModel) -> np.ndarray:
        """Algorithm 2: unit triangle normals, oriented away from the hull's centroid."""
        hull = model.hull
        tri = hull.vertices[hull.triangles]
        normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
        outward = np.einsum("ij,ij->i", normals, tri.mean(axis=1) - hull.vertices.mean(axis=0)) >= 0
        normals[~outward] *= -1.0
        return normals

    def patches(self, model: ObjectModel) -> list[tuple[float, np.ndarray]]:
        """Algorithm 3: (area, triangle indices) of every distinct flat patch, largest first."""
        close, patch_area = self._patch_matrix(model)
        seen: set[bytes] = set()
        found = []
        for i in np.argsort(-patch_area, kind="stable"):
            members = np.flatnonzero(close[i])
            key = members.tobytes()
            if key not in seen:
                seen.add(key)
                found.append((float(patch_area[i]), members))
        return found

    def _patch_matrix(self, model: ObjectModel) -> tuple[np.ndarray, np.ndarray]:
        normals = self._normals(model).astype(np.float32)
        close = (normals @ normals.T) >= np.float32(math.cos(self.relaxation))
        return close, close.astype(np.float32) @ model.hull.areas.astype(np.float32)

    def candidates(
        self, model: ObjectModel, gripper: GripperModel, limit: int = MAX_CANDIDATES
    ) -> list[StablePose]:
        """Algorithms 4-6 on the patches, largest first, until ``limit`` feasible ones are found.

        A patch is feasible when, flattened and pushed against the hull, the CoM projects inside
        its outline and the plane spares the gripper.
        """
        hull = model.hull
        com = model.com_area_weighted  # Algorithm 4
        rng = np.random.default_rng(self.seed)
        close, patch_area = self._patch_matrix(model)
        covered = np.zeros(len(patch_area), dtype=bool)
        out: list[StablePose] = []
        tried = 0
        for i in np.argsort(-patch_area, kind="stable"):
            if covered[i]:
                continue  # its patch is (nearly) one already tried
            members = np.flatnonzero(close[i])
            covered[members] = True
            tried += 1
            if tried > MAX_PATCHES or len(out) >= limit:
                break
            mean_normal = hull.normals[members].T @ hull.areas[members]
            mean_normal /= np.linalg.norm(mean_normal)
            normal = mean_normal
            # A cheap screen with the patch's mean normal: a plane that cuts deep into the gripper
            # (or leaves the CoM far outside) stays infeasible after the small RANSAC correction.
            if not gripper.spared_by(
                -mean_normal, float((hull.vertices @ mean_normal).max()), clearance=-PRESCREEN_SLACK
            ):
                continue
            used = np.zeros(len(hull.vertices), dtype=bool)
            used[hull.triangles[members]] = True
            verts = hull.vertices[used]  # ascending, as np.unique would give them
            if len(verts) >= 3:  # Algorithm 5: flatten by RANSAC
                diag = float(np.sqrt(((verts.max(axis=0) - verts.min(axis=0)) ** 2).sum()))
                normal = _flatten(verts, mean_normal, max(RANSAC_FRACTION * diag, 1e-4), rng)
            inward = -normal
            heights = hull.vertices @ inward
            offset = -float(heights.min())  # the plane pushed against the hull
            if not gripper.spared_by(inward, offset):  # Algorithm 6 (cheap, so first)
                continue
            if not _com_projects_inside(hull.vertices[heights + offset < SUPPORT_TOLERANCE], inward, com):
                continue
            pose = make_pose(hull.vertices, inward, com, float(patch_area[i]), offset=offset)
            if pose is not None:
                out.append(pose)
        return out

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """Algorithm 7: the feasible patches, largest first (the first one wins)."""
        return self.candidates(model, gripper)


class ThesisMarginStablePose(ThesisStablePose):
    """Thesis patches ranked by stability margin over CoM height, low margins dropped."""

    name = "thesis-margin"

    def __init__(self, relaxation: float = RELAXATION, min_margin: float = 0.15, seed: int = 0) -> None:
        super().__init__(relaxation, seed)
        self.min_margin = min_margin

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """Feasible patches by margin, best first."""
        ranked = []
        for pose in self.candidates(model, gripper, limit=MAX_PATCHES):
            local = pose.support_in_tool.inverse().transform_points(pose.polygon)[:, :2]
            height = float(pose.normal @ pose.com + pose.offset)
            margin = stability_margin_2d(local) / max(height, 1e-6)
            if margin >= self.min_margin:
                ranked.append((margin, pose))
        ranked.sort(key=lambda m: -m[0])
        return [StablePose(p.normal, p.offset, p.polygon, p.com, m, p.support_in_tool) for m, p in ranked]
