"""The physical model of an object: visual mesh, collision geometry, mass, centre of mass, inertia."""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.scene.decomposition import CLASSIC, SCAN, ConvexDecomposition, decompose
from placebench.scene.generators import Primitive, generator
from placebench.scene.object_definition import ObjectClass, ObjectDefinition

#: Geom group of object visual meshes (rendered) and collision parts (hidden by default).
VISUAL_GROUP = 2
COLLISION_GROUP = 3


@dataclass(frozen=True)
class PhysicalObject:
    """An object ready to be put in a scene.

    Attributes:
        name: Object name.
        object_class: Simple or complex.
        mesh: Visual (and ground-truth) mesh in the object frame, metres.
        primitive: The MuJoCo primitive the collision uses, or None for convex parts.
        primitive_size: MuJoCo ``size`` of that primitive (box half-extents, or radius and
            half-height), metres; empty for convex parts.
        parts: Convex collision parts (vertex arrays in the object frame), empty for primitives.
        mass: Mass, kg.
        com: Centre of mass in the object frame, shape (3,), metres.
        inertia: Inertia tensor about the centre of mass, shape (3, 3), kg m^2.
        friction: Sliding friction coefficient.
    """

    name: str
    object_class: ObjectClass
    mesh: trimesh.Trimesh
    primitive: Primitive | None
    primitive_size: tuple[float, ...]
    parts: tuple[NDArray[np.float64], ...]
    mass: float
    com: NDArray[np.float64]
    inertia: NDArray[np.float64]
    friction: float

    @property
    def extents(self) -> NDArray[np.float64]:
        """Axis-aligned extents of the mesh, shape (3,), metres."""
        return np.asarray(self.mesh.extents, dtype=float)

    @property
    def max_dimension(self) -> float:
        """Largest distance across the object (the diagonal of its bounding box), metres."""
        return float(np.linalg.norm(self.mesh.extents))

    def fingerprint(self) -> str:
        """A hash of everything that affects the object's physics (for ground-truth caches)."""
        h = hashlib.sha256()
        h.update(np.round(np.asarray(self.mesh.vertices), 7).tobytes())
        for part in self.parts:
            h.update(np.round(part, 7).tobytes())
        h.update(np.round([self.mass, *self.com, self.friction, *self.primitive_size], 9).tobytes())
        return h.hexdigest()

    def add_to_spec(
        self,
        spec: mujoco.MjSpec,
        body_name: str,
        pos: NDArray[np.float64] | tuple[float, float, float],
        quat: NDArray[np.float64] | tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
        free: bool = True,
        rgba: tuple[float, float, float, float] = (0.8, 0.5, 0.3, 1.0),
    ) -> mujoco.MjsBody:
        """Adds the object as a body of ``spec`` under the world body.

        Args:
            spec: The scene spec.
            body_name: Unique body name (also the prefix of its mesh assets and geoms).
            pos: Body position in the world, metres.
            quat: Body orientation ``(w, x, y, z)``.
            free: Whether the body gets a free joint.
            rgba: Visual colour.

        Returns:
            The new body.
        """
        body = spec.worldbody.add_body(name=body_name, pos=list(map(float, pos)), quat=list(map(float, quat)))
        if free:
            body.add_freejoint(name=f"{body_name}_joint")
        body.explicitinertial = True
        body.mass = self.mass
        body.ipos = self.com.tolist()
        inertia = self.inertia
        body.fullinertia = [
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            inertia[0, 1],
            inertia[0, 2],
            inertia[1, 2],
        ]
        visual = spec.add_mesh(name=f"{body_name}_visual")
        visual.uservert = np.asarray(self.mesh.vertices, dtype=float).reshape(-1).tolist()
        visual.userface = np.asarray(self.mesh.faces, dtype=int).reshape(-1).tolist()
        body.add_geom(
            name=f"{body_name}_visual",
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=f"{body_name}_visual",
            contype=0,
            conaffinity=0,
            group=VISUAL_GROUP,
            rgba=list(rgba),
            density=0.0,
        )
        friction = [self.friction, 0.005, 0.0001]
        if self.primitive is not None:
            geom_type = {
                Primitive.BOX: mujoco.mjtGeom.mjGEOM_BOX,
                Primitive.CYLINDER: mujoco.mjtGeom.mjGEOM_CYLINDER,
            }[self.primitive]
            body.add_geom(
                name=f"{body_name}_collision",
                type=geom_type,
                size=list(self.primitive_size),
                pos=self.mesh.bounds.mean(axis=0).tolist(),
                group=COLLISION_GROUP,
                friction=friction,
                density=0.0,
            )
        else:
            for i, part in enumerate(self.parts):
                mesh = spec.add_mesh(name=f"{body_name}_part{i}")
                mesh.uservert = part.reshape(-1).tolist()
                body.add_geom(
                    name=f"{body_name}_part{i}",
                    type=mujoco.mjtGeom.mjGEOM_MESH,
                    meshname=f"{body_name}_part{i}",
                    group=COLLISION_GROUP,
                    friction=friction,
                    density=0.0,
                )
        return body


def _mass_properties(
    mesh: trimesh.Trimesh, definition: ObjectDefinition
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    volume = float(mesh.volume)
    mass = definition.mass if definition.mass is not None else definition.density * volume
    com = np.asarray(mesh.center_mass, dtype=float) + np.asarray(definition.com_offset)
    # trimesh's inertia is for unit density about the centre of mass.
    inertia = np.asarray(mesh.moment_inertia, dtype=float) * (mass / volume)
    return float(mass), com, inertia


def build_physical(definition: ObjectDefinition, mesh: trimesh.Trimesh | None = None) -> PhysicalObject:
    """Builds the physical model of an object definition.

    Args:
        definition: The object definition.
        mesh: The mesh, if already built or loaded (user meshes); generated from the definition
            otherwise.

    Raises:
        PlacebenchError: If the shape cannot be generated or decomposed.
    """
    primitive = None
    convex_parts = None
    if mesh is None and definition.mesh_path is not None:
        from placebench.scene.user_objects import load_user_mesh

        mesh = load_user_mesh(definition)
    if mesh is None:
        assert definition.generator is not None
        gen = generator(definition.generator)
        mesh = gen(definition.params)
        primitive = gen.primitive
        if gen.convex_parts is not None:
            convex_parts = gen.convex_parts(gen.params(definition.params))
    mass, com, inertia = _mass_properties(mesh, definition)
    parts: tuple[NDArray[np.float64], ...] = ()
    size: tuple[float, ...] = ()
    ext = mesh.extents
    if primitive is Primitive.BOX:
        size = (ext[0] / 2.0, ext[1] / 2.0, ext[2] / 2.0)
    elif primitive is Primitive.CYLINDER:
        size = (max(ext[0], ext[1]) / 2.0, ext[2] / 2.0)
    elif convex_parts is not None:  # built of convex pieces: they are the collision geometry
        parts = convex_parts
    else:
        settings = SCAN if definition.mesh_path is not None else CLASSIC  # files: scans, user meshes
        decomposition: ConvexDecomposition = decompose(mesh, settings=settings)
        parts = decomposition.parts
    return PhysicalObject(
        name=definition.name,
        object_class=definition.object_class,
        mesh=mesh,
        primitive=primitive,
        primitive_size=tuple(float(s) for s in size),
        parts=parts,
        mass=mass,
        com=com,
        inertia=inertia,
        friction=definition.friction,
    )


#: How many physical models a process keeps (:func:`physical`), the last used (as many as
#: `named_physical` kept before: a procedural run builds a new object per trial).
KEPT = 64
_kept: OrderedDict[str, PhysicalObject] = OrderedDict()


def physical(definition: ObjectDefinition) -> PhysicalObject:
    """The physical model of a definition, built once per process (:func:`build_physical`).

    A definition builds the same object every time, and a ``clutter`` trial built one for every
    clutter draw and its held object: 0.08 s of its scene's 0.38 s of CPU. The fork server
    builds the named set's before it forks a trial (:mod:`placebench.runner.prewarm`). The object
    is shared by every caller: it must not be changed (its arrays are read-only).

    Raises:
        PlacebenchError: If the shape cannot be generated or decomposed.
    """
    key = repr(definition)  # every field: the definitions are frozen, but hold a mapping
    obj = _kept.get(key)
    if obj is None:
        obj = build_physical(definition)
        for array in (obj.com, obj.inertia, *obj.parts):
            array.flags.writeable = False
        _kept[key] = obj
        if len(_kept) > KEPT:
            _kept.popitem(last=False)
    else:
        _kept.move_to_end(key)
    return obj


def named_physical(name: str) -> PhysicalObject:
    """The physical model of a named object (:func:`physical`, kept per process)."""
    from placebench.scene.object_definition import named_object

    return physical(named_object(name))
