"""Parametric generators of YCB-like object meshes (trimesh, booleans with manifold3d).

Every generator takes named shape parameters in metres and returns a watertight
:class:`trimesh.Trimesh` in the object's own frame: z up, resting on its natural base at ``z = 0``
and centred in x and y. The sizes of the YCB reference objects are the defaults of the named
set (``objects/*.toml``); a suite draws unseen variants by changing the parameters.

A generator is *primitive* when the shape is exactly a MuJoCo box or cylinder; then the collision
geometry is that primitive rather than a convex decomposition.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import Enum

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.exceptions import InvalidChoiceError, PlacebenchError
from placebench.scene.mesh_blocks import (
    SECTIONS,
    box,
    cylinder,
    difference,
    extrude,
    on_floor,
    revolve,
    rotate,
    rounded_rect,
    tube,
    union,
)
from placebench.scene.procedural_shapes import build_shape


class Primitive(Enum):
    """The MuJoCo primitive a generator's shape is exactly, if any."""

    BOX = "box"
    CYLINDER = "cylinder"


class ShapeError(PlacebenchError, ValueError):
    """Shape parameters are missing, unknown or out of range."""


@dataclass(frozen=True)
class Generator:
    """A registered shape generator.

    Attributes:
        name: Registry name, used in object TOML files as ``generator = "..."``.
        build: Function from the full parameter mapping to the mesh.
        defaults: Default parameters, metres.
        primitive: The exact MuJoCo primitive of the shape, or None.
        description: One line.
        convex_parts: For a shape made of convex pieces, the function from the parameters to
            the pieces' vertices (each shape (K, 3), object frame): its collision geometry, with
            no convex decomposition to compute. None for the others.
    """

    name: str
    build: Callable[[Mapping[str, float]], trimesh.Trimesh]
    defaults: Mapping[str, float]
    primitive: Primitive | None
    description: str
    convex_parts: Callable[[Mapping[str, float]], tuple[NDArray[np.float64], ...]] | None = None

    def params(self, overrides: Mapping[str, float] | None = None) -> dict[str, float]:
        """The defaults updated with ``overrides``, checked.

        Raises:
            ShapeError: If an override names an unknown parameter or is not a positive number.
        """
        params = dict(self.defaults)
        for key, value in (overrides or {}).items():
            if key not in params:
                raise ShapeError(
                    f"generator {self.name!r} has no parameter {key!r}; valid: {', '.join(params)}"
                )
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise ShapeError(f"parameter {key!r} of {self.name!r} must be > 0, got {value!r}")
            params[key] = float(value)
        return params

    def __call__(self, overrides: Mapping[str, float] | None = None) -> trimesh.Trimesh:
        """Builds the mesh for the given parameters."""
        mesh = self.build(self.params(overrides))
        if not mesh.is_watertight or mesh.volume <= 0:
            raise ShapeError(f"generator {self.name!r} produced a non-watertight mesh for {overrides}")
        return mesh


_REGISTRY: dict[str, Generator] = {}


def _register(
    name: str, defaults: Mapping[str, float], primitive: Primitive | None = None
) -> Callable[[Callable[[Mapping[str, float]], trimesh.Trimesh]], Callable[..., trimesh.Trimesh]]:
    def deco(fn: Callable[[Mapping[str, float]], trimesh.Trimesh]) -> Callable[..., trimesh.Trimesh]:
        doc = (fn.__doc__ or "").strip().splitlines()[0]
        _REGISTRY[name] = Generator(name, fn, dict(defaults), primitive, doc)
        return fn

    return deco


def generator(name: str) -> Generator:
    """Looks up a generator by name.

    Raises:
        InvalidChoiceError: If no generator has that name.
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise InvalidChoiceError("shape generator", name, sorted(_REGISTRY)) from None


def generator_names() -> list[str]:
    """Names of every registered generator, sorted."""
    return sorted(_REGISTRY)


# --------------------------------------------------------------------------- simple shapes


@_register("box", {"x": 0.05, "y": 0.05, "z": 0.05}, Primitive.BOX)
def box_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A rectangular box of extents x, y, z."""
    return box(p["x"], p["y"], p["z"], (0.0, 0.0, p["z"] / 2.0))


@_register("cylinder", {"radius": 0.033, "height": 0.101}, Primitive.CYLINDER)
def cylinder_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """An upright cylinder (a can)."""
    return cylinder(p["radius"], p["height"])


# --------------------------------------------------------------------------- complex shapes


@_register(
    "mug",
    {
        "radius": 0.04,
        "height": 0.082,
        "wall": 0.006,
        "base": 0.008,
        "handle": 0.026,
        "handle_thickness": 0.008,
    },
)
def mug_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A hollow cylinder with a base and a ring handle."""
    r, h, w = p["radius"], p["height"], p["wall"]
    body = difference(cylinder(r, h), cylinder(r - w, h, z0=p["base"]))
    ring = trimesh.creation.torus(
        major_radius=p["handle"] * 0.8,
        minor_radius=p["handle_thickness"] / 2,
        major_sections=32,
        minor_sections=16,
    )
    rotate(ring, math.pi / 2, (1.0, 0.0, 0.0))
    ring.apply_translation([r + p["handle"] * 0.35, 0.0, h * 0.55])
    return on_floor(union(body, ring))


@_register("bowl", {"diameter": 0.159, "height": 0.053, "wall": 0.005, "foot": 0.05})
def bowl_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A hollow spherical cap with a flat foot."""
    d, h, w = p["diameter"], p["height"], p["wall"]
    radius = (d * d / 4.0 + h * h) / (2.0 * h)
    sphere_z = radius  # sphere centre above the lowest point
    outer = trimesh.creation.icosphere(subdivisions=4, radius=radius)
    outer.apply_translation([0.0, 0.0, sphere_z])
    inner = trimesh.creation.icosphere(subdivisions=4, radius=radius - w)
    inner.apply_translation([0.0, 0.0, sphere_z])
    shell = difference(outer, inner)
    big = 4.0 * radius
    keep = box(big, big, h, (0.0, 0.0, h / 2.0 + 0.004))  # cut the rim plane and a flat foot
    cap = trimesh.boolean.intersection([shell, keep], engine="manifold")
    foot_r = min(p["foot"] / 2.0, 0.45 * d)
    foot = cylinder(foot_r, 0.006, z0=0.002)
    return on_floor(union(cap, foot))


@_register(
    "mustard_bottle", {"x": 0.05, "y": 0.085, "height": 0.15, "cap_radius": 0.013, "cap_height": 0.025}
)
def mustard_bottle_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A rounded flat bottle with a shoulder and a cap."""
    body = extrude(rounded_rect(p["x"], p["y"], 0.45 * p["x"]), p["height"])
    shoulder_h = 0.2 * p["height"]
    top = extrude(rounded_rect(0.6 * p["x"], 0.5 * p["y"], 0.25 * p["x"]), shoulder_h, z0=p["height"])
    shoulder = trimesh.Trimesh(
        np.vstack([body.vertices[body.vertices[:, 2] > p["height"] - 1e-6], top.vertices])
    ).convex_hull
    cap_z = p["height"] + shoulder_h - 0.002
    cap = cylinder(p["cap_radius"], p["cap_height"], z0=cap_z)
    nozzle = cylinder(0.4 * p["cap_radius"], 0.012, z0=cap_z + p["cap_height"] - 0.001)
    return on_floor(union(body, shoulder, cap, nozzle))


@_register(
    "bleach_bottle", {"x": 0.065, "y": 0.098, "height": 0.19, "neck_radius": 0.016, "neck_height": 0.045}
)
def bleach_bottle_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A bottle with an off-centre neck rising from a sloped shoulder, like a bleach cleanser."""
    x, y, h = p["x"], p["y"], p["height"]
    body = extrude(rounded_rect(x, y, 0.3 * x), h)
    neck_y = 0.22 * y
    neck_base = cylinder(p["neck_radius"] * 1.6, 0.01, z0=h + 0.01)
    neck_base.apply_translation([0.0, neck_y, 0.0])
    shoulder = trimesh.Trimesh(
        np.vstack([body.vertices[body.vertices[:, 2] > h - 1e-6], neck_base.vertices])
    ).convex_hull
    neck = cylinder(p["neck_radius"], p["neck_height"], z0=h + 0.015)
    neck.apply_translation([0.0, neck_y, 0.0])
    return on_floor(union(body, shoulder, neck))


@_register("banana", {"length": 0.19, "radius": 0.018, "bend": 0.6})
def banana_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A curved, tapered capsule."""
    n = 9
    s = np.linspace(-0.5, 0.5, n)
    bend = p["bend"]
    arc_r = p["length"] / max(bend, 1e-3)
    angles = s * bend
    pts = np.stack([arc_r * np.sin(angles), np.zeros(n), arc_r * (1.0 - np.cos(angles))], axis=1)
    radii = p["radius"] * (0.45 + 0.55 * np.cos(np.pi * s) ** 0.7)
    return on_floor(tube(pts, radii))


@_register(
    "power_drill",
    {"body_length": 0.184, "body_radius": 0.028, "handle_length": 0.13, "handle_x": 0.035, "handle_y": 0.046},
)
def power_drill_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """An L-shaped drill: battery base, handle, motor body and chuck."""
    hx, hy, hl = p["handle_x"], p["handle_y"], p["handle_length"]
    base = box(0.11, 0.075, 0.035, (0.0, 0.0, 0.0175))
    handle = box(hx, hy, hl, (0.0, 0.0, 0.035 + hl / 2.0 - 0.005))
    body_z = 0.035 + hl + p["body_radius"] * 0.7
    body = trimesh.creation.cylinder(radius=p["body_radius"], height=p["body_length"], sections=SECTIONS)
    rotate(body, math.pi / 2, (0.0, 1.0, 0.0))
    body.apply_translation([p["body_length"] * 0.3, 0.0, body_z])
    chuck = trimesh.creation.cylinder(radius=0.45 * p["body_radius"], height=0.05, sections=SECTIONS)
    rotate(chuck, math.pi / 2, (0.0, 1.0, 0.0))
    chuck.apply_translation([p["body_length"] * 0.8 + 0.02, 0.0, body_z])
    return on_floor(union(base, handle, body, chuck))


@_register(
    "door_handle",
    {
        "lever_length": 0.13,
        "lever_width": 0.022,
        "lever_thickness": 0.014,
        "rose_radius": 0.03,
        "rose_thickness": 0.012,
    },
)
def door_handle_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A lever handle on a round rose with a short neck."""
    rose = cylinder(p["rose_radius"], p["rose_thickness"])
    neck = cylinder(0.011, 0.04, z0=p["rose_thickness"] - 0.001)
    lz = p["rose_thickness"] + 0.04 - p["lever_thickness"] / 2
    lever = box(
        p["lever_length"], p["lever_width"], p["lever_thickness"], (p["lever_length"] / 2 - 0.012, 0.0, lz)
    )
    return on_floor(union(rose, neck, lever))


@_register("rubber_duck", {"length": 0.09, "width": 0.07, "height": 0.05, "head_radius": 0.022})
def rubber_duck_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A blobby toy: a flattened ellipsoid body, a head and a beak, with a flat bottom."""
    body = trimesh.creation.icosphere(subdivisions=3)
    body.apply_scale([p["length"] / 2, p["width"] / 2, p["height"] / 2])
    body.apply_translation([0.0, 0.0, p["height"] / 2])
    hr = p["head_radius"]
    head = trimesh.creation.icosphere(subdivisions=3, radius=hr)
    head.apply_translation([0.22 * p["length"], 0.0, p["height"] + 0.6 * hr])
    beak = trimesh.creation.icosphere(subdivisions=2)
    beak.apply_scale([0.6 * hr, 0.45 * hr, 0.25 * hr])
    beak.apply_translation([0.22 * p["length"] + 0.95 * hr, 0.0, p["height"] + 0.45 * hr])
    duck = union(body, head, beak)
    cut = box(1.0, 1.0, 1.0, (0.0, 0.0, 0.5 + 0.006))
    return on_floor(trimesh.boolean.intersection([duck, cut], engine="manifold"))


@_register("toy_car", {"length": 0.12, "width": 0.06, "height": 0.03, "wheel_radius": 0.014})
def toy_car_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A car body with a cabin and four wheels."""
    length, width, height, wr = p["length"], p["width"], p["height"], p["wheel_radius"]
    chassis = box(length, width * 0.9, height, (0.0, 0.0, wr + height / 2 - 0.004))
    cabin = box(
        0.5 * length, width * 0.8, 0.6 * height, (-0.05 * length, 0.0, wr + height + 0.3 * height - 0.006)
    )
    parts = [chassis, cabin]
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            wheel = trimesh.creation.cylinder(radius=wr, height=0.012, sections=32)
            rotate(wheel, math.pi / 2, (1.0, 0.0, 0.0))
            wheel.apply_translation([sx * 0.32 * length, sy * (width / 2 - 0.006), wr])
            parts.append(wheel)
    return on_floor(union(*parts))


@_register(
    "hammer",
    {"length": 0.33, "handle_radius": 0.014, "head_length": 0.135, "head_width": 0.032, "head_height": 0.024},
)
def hammer_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A handle with a box head across its end, lying flat."""
    handle = trimesh.creation.cylinder(radius=p["handle_radius"], height=p["length"], sections=32)
    rotate(handle, math.pi / 2, (0.0, 1.0, 0.0))
    handle.apply_translation([0.0, 0.0, p["head_height"] / 2])
    head = box(
        p["head_width"],
        p["head_length"],
        p["head_height"],
        (p["length"] / 2 - p["head_width"] / 2, 0.0, p["head_height"] / 2),
    )
    return on_floor(union(handle, head))


@_register("flashlight", {"length": 0.16, "radius": 0.016, "head_radius": 0.025, "head_length": 0.045})
def flashlight_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A cylindrical handle widening into a head: a solid of revolution standing on its tail."""
    r, hr, length, hl = p["radius"], p["head_radius"], p["length"], p["head_length"]
    profile = [(0.0, 0.0), (r, 0.0), (r, length - hl), (hr, length - 0.3 * hl), (hr, length), (0.0, length)]
    return on_floor(revolve(profile))


@_register(
    "dumbbell", {"bar_length": 0.16, "bar_radius": 0.013, "weight_radius": 0.035, "weight_length": 0.04}
)
def dumbbell_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A bar with a round weight at each end, lying on its weights."""
    wr, wl, bl = p["weight_radius"], p["weight_length"], p["bar_length"]
    parts = []
    bar = trimesh.creation.cylinder(radius=p["bar_radius"], height=bl + wl, sections=32)
    parts.append(rotate(bar, math.pi / 2, (0.0, 1.0, 0.0)))
    for sx in (-1.0, 1.0):
        w = trimesh.creation.cylinder(radius=wr, height=wl, sections=SECTIONS)
        rotate(w, math.pi / 2, (0.0, 1.0, 0.0))
        w.apply_translation([sx * bl / 2, 0.0, 0.0])
        parts.append(w)
    return on_floor(union(*parts))


@_register("spray_bottle", {"radius": 0.03, "height": 0.16, "head_length": 0.05, "head_height": 0.04})
def spray_bottle_shape(p: Mapping[str, float]) -> trimesh.Trimesh:
    """A round bottle with a narrow neck and a trigger head overhanging one side."""
    r, h = p["radius"], p["height"]
    profile = [(0.0, 0.0), (r, 0.0), (r, 0.8 * h), (0.45 * r, 0.9 * h), (0.45 * r, h), (0.0, h)]
    bottle = revolve(profile)
    head = box(
        p["head_length"],
        0.025,
        p["head_height"],
        (p["head_length"] / 2 - 0.012, 0.0, h + p["head_height"] / 2 - 0.003),
    )
    return on_floor(union(bottle, head))


# --------------------------------------------------------------------------- procedural shapes


def _procedural_seed(p: Mapping[str, float]) -> int:
    seed = p["seed"]
    if seed != int(seed):
        raise ShapeError(f"parameter 'seed' of 'procedural' must be a whole number, got {seed!r}")
    return int(seed)


_REGISTRY["procedural"] = Generator(
    "procedural",
    lambda p: build_shape(_procedural_seed(p)).mesh.copy(),
    {"seed": 1.0},
    None,
    "A random irregular solid of the seed (placebench.scene.procedural_shapes).",
    lambda p: build_shape(_procedural_seed(p)).parts,
)
