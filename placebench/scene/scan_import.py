"""Turning a scanned object's MJCF (LIBERO, robosuite) into one watertight mesh in metres, z up.

Used by ``scripts/build_real_set.py`` to build the ``real`` object set, and usable on any
robosuite-style object MJCF. The steps, each recorded in :class:`ImportedMesh`:

1. **Read the MJCF with MuJoCo** (:func:`mjcf_visual_mesh`): every visual mesh geom (group 1) in
   the object's body frame, with the MJCF's mesh ``scale`` and geom poses applied, so the units
   and poses are MuJoCo's own reading of the file, not a re-implementation.
2. **Repair** (:func:`repair`): drop specks (pieces under 1 % of the area), close holes; where the
   pieces stay open or separate, a solid the object fills (the convex hull, for objects declared
   convex, like a book), or a voxel remesh as the last resort.
3. **Simplify** (:func:`simplify`): manifold3d's simplification, which keeps the mesh manifold,
   to at most a face budget within a distance tolerance.
4. **Stand it up** (:func:`stand_up`): turn a named file axis to +z, then about z so that its
   axis-aligned box is smallest (the loader's "turned in its file" test then leaves it alone).

A trap when reading LIBERO's own per-class rotations: its samplers build a quaternion as
``(x, y, z, w)`` and write it where MuJoCo reads ``(w, x, y, z)``, so a nominal 90 deg turn
about x really turns the object 90 deg about z (:func:`libero_written_rotation`). The real set
therefore names each object's up axis itself, checked on a rendered contact sheet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import mujoco
import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.exceptions import PlacebenchError

#: Pieces below this share of the total surface area are specks and are dropped.
SPECK_AREA = 0.01
#: Face budget of a simplified mesh.
MAX_FACES = 4000
#: Simplification tolerances tried in turn (metres), the first that meets the face budget wins.
SIMPLIFY_TOLERANCES = (0.0003, 0.0005, 0.0008, 0.0012)
#: Voxel pitch limits of the last-resort remesh, metres.
VOXEL_PITCH = (0.0008, 0.002)


class ScanImportError(PlacebenchError):
    """A scanned object cannot be read or repaired."""


class Repair(Enum):
    """How a mesh was made watertight."""

    NONE = "none"
    SPECKS = "specks dropped"
    HOLES = "holes filled"
    UNION = "watertight pieces joined"
    HULL = "convex hull"
    VOXEL = "voxel remesh"


class Axis(Enum):
    """A signed axis of a mesh file."""

    PX = "+x"
    NX = "-x"
    PY = "+y"
    NY = "-y"
    PZ = "+z"
    NZ = "-z"

    @property
    def vector(self) -> NDArray[np.float64]:
        """The unit vector, shape (3,)."""
        v = np.zeros(3)
        v["xyz".index(self.value[1])] = 1.0 if self.value[0] == "+" else -1.0
        return v


@dataclass(frozen=True)
class ImportedMesh:
    """A converted scan.

    Attributes:
        mesh: Watertight, one piece, metres, z up, resting on z = 0, centred in x and y.
        repair: How it was made watertight.
        source_faces: Faces of the visual meshes read from the MJCF.
        tolerance: Simplification tolerance used, metres (0 if not simplified).
    """

    mesh: trimesh.Trimesh
    repair: Repair
    source_faces: int
    tolerance: float


def mjcf_visual_mesh(xml: Path) -> trimesh.Trimesh:
    """Every visual mesh geom (group 1) of an object MJCF, in its bodies' frames, metres.

    Raises:
        ScanImportError: If MuJoCo cannot load the file or it has no visual mesh.
    """
    try:
        model = mujoco.MjModel.from_xml_path(str(xml))
    except ValueError as exc:
        raise ScanImportError(f"{xml}: MuJoCo cannot load it: {exc}") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    vertices, faces, count = [], [], 0
    for g in range(model.ngeom):
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or model.geom_group[g] != 1:
            continue
        mesh_id = model.geom_dataid[g]
        start, n = model.mesh_vertadr[mesh_id], model.mesh_vertnum[mesh_id]
        rotation = data.geom_xmat[g].reshape(3, 3)
        vertices.append(model.mesh_vert[start : start + n] @ rotation.T + data.geom_xpos[g])
        fstart, fn = model.mesh_faceadr[mesh_id], model.mesh_facenum[mesh_id]
        faces.append(model.mesh_face[fstart : fstart + fn] + count)
        count += n
    if not vertices:
        raise ScanImportError(f"{xml}: no visual mesh geom (group 1)")
    return trimesh.Trimesh(np.vstack(vertices), np.vstack(faces), process=True)


def _one_watertight(mesh: trimesh.Trimesh) -> bool:
    return bool(mesh.is_watertight) and len(mesh.split(only_watertight=False)) == 1


def _voxel_remesh(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    pitch = float(np.clip(min(mesh.extents) / 30.0, *VOXEL_PITCH))
    grid = mesh.voxelized(pitch).fill()
    try:
        solid = grid.marching_cubes  # needs scikit-image (the `scans` extra)
    except ImportError as exc:
        raise ScanImportError("the voxel remesh needs scikit-image: pip install 'placebench[scans]'") from exc
    solid.apply_transform(grid.transform)
    return max(solid.split(only_watertight=False), key=lambda p: p.area)


def repair(mesh: trimesh.Trimesh, convex: bool = False) -> tuple[trimesh.Trimesh, Repair]:
    """A watertight, one-piece version of a scanned mesh.

    Args:
        mesh: The mesh as read.
        convex: The object is solid and convex (a book, a box): its convex hull is faithful, and
            is used when the mesh itself is open.

    Raises:
        ScanImportError: If no repair gives a watertight piece.
    """
    if _one_watertight(mesh):
        return mesh, Repair.NONE
    pieces = mesh.split(only_watertight=False)
    total = sum(p.area for p in pieces)
    kept = [p for p in pieces if p.area >= SPECK_AREA * total]
    joined_pieces = trimesh.util.concatenate(kept) if len(kept) > 1 else kept[0].copy()
    assert isinstance(joined_pieces, trimesh.Trimesh)
    candidate: trimesh.Trimesh = joined_pieces
    if _one_watertight(candidate):  # (trimesh's split closes a missing triangle by itself)
        return candidate, Repair.SPECKS if len(kept) < len(pieces) else Repair.HOLES
    filled = candidate.copy()
    trimesh.repair.fill_holes(filled)
    trimesh.repair.fix_normals(filled)
    if _one_watertight(filled):
        return filled, Repair.HOLES
    closed = [p for p in kept if p.is_watertight and p.is_volume]
    if len(closed) > 1 and sum(p.area for p in closed) > 0.9 * sum(p.area for p in kept):
        joined = trimesh.boolean.union(closed, engine="manifold")
        if isinstance(joined, trimesh.Trimesh) and _one_watertight(joined):
            return joined, Repair.UNION
    if convex:
        return mesh.convex_hull, Repair.HULL
    remeshed = _voxel_remesh(mesh)
    if not _one_watertight(remeshed):
        raise ScanImportError("the mesh stays open after every repair")
    return remeshed, Repair.VOXEL


def simplify(mesh: trimesh.Trimesh, max_faces: int = MAX_FACES) -> tuple[trimesh.Trimesh, float]:
    """The mesh with at most ``max_faces`` faces where a tolerance allows, still watertight.

    Returns:
        The mesh (the input if it is small enough or no tolerance keeps it watertight) and the
        tolerance used, metres (0 when unchanged).
    """
    if len(mesh.faces) <= max_faces:
        return mesh, 0.0
    import manifold3d

    solid = manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.asarray(mesh.vertices, dtype=np.float32),
            tri_verts=np.asarray(mesh.faces, dtype=np.uint32),
        )
    )
    best: tuple[trimesh.Trimesh, float] = (mesh, 0.0)
    for tolerance in SIMPLIFY_TOLERANCES:
        out = solid.simplify(tolerance).to_mesh()
        simple = trimesh.Trimesh(
            np.asarray(out.vert_properties)[:, :3], np.asarray(out.tri_verts), process=True
        )
        if not _one_watertight(simple):
            continue
        best = (simple, tolerance)
        if len(simple.faces) <= max_faces:
            break
    return best


def _rotation_between(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``, shape (3, 3)."""
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        perp = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        axis = np.cross(a, perp)
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    k = axis / s
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * skew + (1 - c) * skew @ skew


def stand_up(mesh: trimesh.Trimesh, up: Axis) -> trimesh.Trimesh:
    """The mesh turned so that its file axis ``up`` points to +z, then yawed to its smallest box.

    The result rests on z = 0, centred in x and y on its bounding box.
    """
    out = mesh.copy()
    turn = np.eye(4)
    turn[:3, :3] = _rotation_between(up.vector, np.array([0.0, 0.0, 1.0]))
    out.apply_transform(turn)
    xy = np.asarray(out.convex_hull.vertices, dtype=float)[:, :2]
    best_yaw, best_area = 0.0, math.inf
    for yaw in np.radians(np.arange(0.0, 90.0, 1.0)):
        c, s = math.cos(yaw), math.sin(yaw)
        p = xy @ np.array([[c, -s], [s, c]]).T
        area = float(np.ptp(p[:, 0]) * np.ptp(p[:, 1]))
        if area < best_area - 1e-12:
            best_yaw, best_area = float(yaw), area
    out.apply_transform(trimesh.transformations.rotation_matrix(best_yaw, [0.0, 0.0, 1.0]))
    lo, hi = out.bounds
    out.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return out


def import_scan(xml: Path, up: Axis, convex: bool = False, max_faces: int = MAX_FACES) -> ImportedMesh:
    """Reads, repairs, simplifies and stands up one scanned object.

    Raises:
        ScanImportError: If it cannot be read or repaired.
    """
    raw = mjcf_visual_mesh(xml)
    try:
        fixed, how = repair(raw, convex=convex)
    except ScanImportError as exc:
        raise ScanImportError(f"{xml}: {exc}") from None
    small, tolerance = simplify(fixed, max_faces)
    return ImportedMesh(stand_up(small, up), how, len(raw.faces), tolerance)


def libero_written_rotation(axis: str, angle: float) -> NDArray[np.float64]:
    """The rotation LIBERO's samplers really apply for a nominal turn of ``angle`` about ``axis``.

    They build the quaternion ``(x, y, z, w)`` and write it into MuJoCo's ``(w, x, y, z)`` slot,
    so MuJoCo reads ``w = sin(angle/2)`` on the axis component's place.

    Returns:
        The rotation matrix MuJoCo applies, shape (3, 3).
    """
    half = angle / 2.0
    xyzw = np.zeros(4)
    xyzw["xyz".index(axis)] = math.sin(half)
    xyzw[3] = math.cos(half)
    matrix = np.zeros(9)
    mujoco.mju_quat2Mat(matrix, xyzw)  # read as (w, x, y, z): the trap
    return matrix.reshape(3, 3)
