"""User objects: ``--objects DIR`` meshes (.obj, .stl, .ply) with optional ``NAME.toml`` sidecars.

Each mesh is checked before use: readable, non-empty, finite, watertight (or repairable by
trimesh), non-zero volume, at most 0.40 m across (a mesh turned in its file is put in its
oriented bounding box's frame first), one piece, graspable by the scene generator's
own grasp rules, with a plausible mass, density, friction and centre of mass
(:mod:`placebench.scene.user_object_checks`). :func:`load_directory` checks every file of a
directory and raises one :class:`UserObjectError` listing every problem with its file; two meshes
with one name and a sidecar without a mesh are problems too.
"""

from __future__ import annotations

import tomllib
from collections.abc import Collection
from pathlib import Path

import numpy as np
import trimesh

from placebench.exceptions import PlacebenchError
from placebench.scene.object_definition import (
    ObjectClass,
    ObjectDefinition,
    ObjectDefinitionError,
    parse_definition,
)
from placebench.scene.user_object_checks import physical_problems

#: Mesh file types accepted.
MESH_SUFFIXES = (".obj", ".stl", ".ply")
#: Largest object accepted, metres across (the thesis's limit).
MAX_SIZE = 0.40
#: Smallest volume accepted, m^3 (1 cm^3).
MIN_VOLUME = 1e-6
#: A mesh whose oriented bounding box is below this share of its axis-aligned one is turned in
#: its file and is put in its oriented box's frame.
TURNED = 0.8
#: Sidecar keys a user may set.
SIDECAR_KEYS = ("scale", "density", "mass", "class", "friction", "com_offset")


class UserObjectError(PlacebenchError, ValueError):
    """A user mesh or its sidecar is unusable."""


def _sidecar(mesh_path: Path) -> dict[str, object]:
    side = mesh_path.with_suffix(".toml")
    if not side.is_file():
        return {}
    try:
        data = tomllib.loads(side.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise UserObjectError(f"{side}: malformed TOML: {exc}") from None
    unknown = sorted(set(data) - set(SIDECAR_KEYS))
    if unknown:
        raise UserObjectError(f"{side}: unknown key(s) {unknown}; valid keys: {', '.join(SIDECAR_KEYS)}")
    return data


def definition_for(mesh_path: Path) -> ObjectDefinition:
    """The object definition of a user mesh and its sidecar (not yet loaded or checked)."""
    data: dict[str, object] = {"name": mesh_path.stem.replace(" ", "_"), "mesh": str(mesh_path)}
    data.update(_sidecar(mesh_path))
    data.setdefault("class", "complex")
    side = mesh_path.with_suffix(".toml")
    try:
        return parse_definition(data, str(side if side.is_file() else mesh_path))
    except ObjectDefinitionError as exc:
        raise UserObjectError(str(exc)) from None


def load_user_mesh(definition: ObjectDefinition) -> trimesh.Trimesh:
    """Loads and checks a user mesh, scaled to metres and put on its base.

    Raises:
        UserObjectError: Naming the file and the problem.
    """
    path = definition.mesh_path
    assert path is not None
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise UserObjectError(f"{path}: unsupported mesh type {path.suffix!r}; use one of {MESH_SUFFIXES}")
    if not path.is_file():
        raise UserObjectError(f"{path}: no such file")
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise UserObjectError(f"{path}: cannot read the mesh: {exc}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0 or len(loaded.vertices) < 4:
        raise UserObjectError(f"{path}: the mesh is empty (no faces)")
    vertices = np.asarray(loaded.vertices, dtype=float)
    if not np.isfinite(vertices).all():
        raise UserObjectError(f"{path}: the mesh has NaN or infinite vertex coordinates")
    mesh = trimesh.Trimesh(vertices * definition.scale, np.asarray(loaded.faces), process=True)
    if not mesh.is_watertight:
        trimesh.repair.fill_holes(mesh)
        trimesh.repair.fix_normals(mesh)
        if not mesh.is_watertight:
            raise UserObjectError(
                f"{path}: the mesh is not watertight (open or non-manifold edges) and could not be "
                "repaired; close it in a mesh editor"
            )
    if not mesh.is_volume or mesh.volume < MIN_VOLUME:
        raise UserObjectError(
            f"{path}: the mesh encloses no usable volume ({abs(float(mesh.volume)):.3g} m^3; at least "
            f"{MIN_VOLUME} m^3 needed). Is the scale right? (sidecar 'scale', e.g. 0.001 for mm)"
        )
    size = float(np.linalg.norm(mesh.extents))
    if size > MAX_SIZE:
        raise UserObjectError(
            f"{path}: the object is {size:.2f} m across; at most {MAX_SIZE} m is allowed. "
            "If the file is in millimetres, set scale = 0.001 in its sidecar TOML"
        )
    if mesh.bounding_box_oriented.volume < TURNED * mesh.bounding_box.volume:
        # Turned in its file: put it in its oriented box's frame, so the grasp sampler's closing
        # directions (the frame's axes) meet its true widths (a tilted plate is thin again).
        mesh.apply_transform(np.linalg.inv(mesh.bounding_box_oriented.primitive.transform))
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return mesh


def check_user_mesh(definition: ObjectDefinition, given: Collection[str] | None = None) -> list[str]:
    """Every problem of one user mesh and its sidecar (empty if it is usable).

    Args:
        definition: The mesh's definition.
        given: The keys its definition sets; read from the mesh's sidecar if None.
    """
    try:
        mesh = load_user_mesh(definition)
    except UserObjectError as exc:
        return [str(exc)]
    assert definition.mesh_path is not None
    keys = frozenset(_sidecar(definition.mesh_path) if given is None else given)
    return physical_problems(definition, mesh, keys)


def directory_definitions(directory: str | Path) -> tuple[list[ObjectDefinition], list[str]]:
    """The definitions of a directory's meshes, without loading the meshes (cheap, per trial).

    Returns:
        The definitions that parsed, and the problems found so far (duplicate names, orphan
        sidecars, bad sidecars), each naming its file.

    Raises:
        UserObjectError: If the directory is missing or has no meshes.
    """
    root = Path(directory)
    if not root.is_dir():
        raise UserObjectError(f"{root}: not a directory")
    paths = sorted(p for p in root.iterdir() if p.suffix.lower() in MESH_SUFFIXES and p.is_file())
    if not paths:
        raise UserObjectError(f"{root}: no mesh files ({', '.join(MESH_SUFFIXES)})")
    problems: list[str] = []
    stems: dict[str, list[Path]] = {}
    for path in paths:
        stems.setdefault(path.stem.replace(" ", "_"), []).append(path)
    for name, same in stems.items():
        if len(same) > 1:
            problems.append(
                f"{root}: {len(same)} meshes are named {name!r} ({', '.join(p.name for p in same)}); "
                "object names must be unique, rename or remove all but one"
            )
    for side in sorted(root.glob("*.toml")):
        if not any(side.stem == p.stem for p in paths):
            problems.append(
                f"{side}: a sidecar without a mesh (expected {side.stem}.obj, .stl or .ply beside it)"
            )
    definitions = []
    for path in paths:
        try:
            definitions.append(definition_for(path))
        except UserObjectError as exc:
            problems.append(str(exc))
    return definitions, problems


def load_directory(directory: str | Path) -> list[ObjectDefinition]:
    """The definitions of every mesh in a directory, each loaded and checked (before a run).

    Raises:
        UserObjectError: If the directory is missing or has no meshes, or listing every problem of
            every file (unreadable meshes, bad sidecars, duplicate names, orphan sidecars).
    """
    definitions, problems = directory_definitions(directory)
    for definition in definitions:
        problems += check_user_mesh(definition)
    if problems:
        count = f"{len(problems)} problem{'s' if len(problems) > 1 else ''}"
        raise UserObjectError(f"{directory}: {count} with the user objects:\n  " + "\n  ".join(problems))
    return definitions


__all__ = [
    "ObjectClass",
    "UserObjectError",
    "check_user_mesh",
    "definition_for",
    "directory_definitions",
    "load_directory",
    "load_user_mesh",
]
