"""Furniture: placement surfaces and non-surfaces, sampled and added to a scene spec.

Surfaces: table, bookshelf shelf, cabinet, plastic drum. Non-surfaces: ramp, traffic cone, signage
drum. All are static bodies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.config import NonSurfaceKind, SurfaceKind, SurfacesConfig

#: Geom group of furniture (visible to cameras and depth rays).
FURNITURE_GROUP = 0
WOOD = (0.62, 0.47, 0.32, 1.0)
GREY = (0.55, 0.55, 0.58, 1.0)
ORANGE = (0.95, 0.45, 0.1, 1.0)
BLUE = (0.2, 0.35, 0.7, 1.0)


@dataclass(frozen=True)
class PlacementSurface:
    """Ground truth of a flat top the object may be placed on (for the judge only).

    Attributes:
        body: Name of the furniture body.
        geom: Name of the geom whose top face is the surface.
        kind: What kind of furniture it belongs to.
        height: Height of the top face above the floor, metres.
        polygon: Outline of the free top in the world xy plane, shape (K, 2), counter-clockwise.
        clearance: Free height above the surface (inf where nothing is above), metres.
    """

    body: str
    geom: str
    kind: SurfaceKind
    height: float
    polygon: NDArray[np.float64]
    clearance: float = math.inf

    @property
    def centroid(self) -> NDArray[np.float64]:
        """Centroid of the outline's vertices, shape (2,)."""
        return self.polygon.mean(axis=0)


@dataclass(frozen=True)
class Furniture:
    """One piece of furniture in a trial scene.

    Attributes:
        name: Body name.
        kind: Surface or non-surface kind.
        x: World x of its centre, metres.
        y: World y of its centre, metres.
        yaw: Heading, radians.
        params: Sampled dimensions, metres.
        radius: Radius of a floor-plan circle that contains it, metres.
    """

    name: str
    kind: SurfaceKind | NonSurfaceKind
    x: float
    y: float
    yaw: float
    params: dict[str, float] = field(default_factory=dict)
    radius: float = 0.5

    @property
    def is_surface(self) -> bool:
        """Whether it offers a placement surface."""
        return isinstance(self.kind, SurfaceKind)


def sample_params(
    kind: SurfaceKind | NonSurfaceKind, cfg: SurfacesConfig, rng: np.random.Generator
) -> tuple[dict[str, float], float]:
    """Random dimensions of a piece of furniture and its floor-plan radius."""
    u = rng.uniform
    if kind is SurfaceKind.TABLE:
        p = {
            "sx": u(*cfg.table_size),
            "sy": u(cfg.table_size[0], min(cfg.table_size[1], 1.0)),
            "height": u(*cfg.table_height),
            "thickness": u(0.02, 0.05),
        }
        p["sy"] = min(p["sy"], p["sx"])
    elif kind is SurfaceKind.SHELF:
        p = {"sx": u(0.7, 1.0), "sy": u(0.32, 0.4), "height": u(0.7, 0.95), "gap": u(0.38, 0.45)}
    elif kind is SurfaceKind.CABINET:
        p = {"sx": u(0.6, 1.0), "sy": u(0.45, 0.6), "height": u(0.75, 0.95)}
    elif kind is SurfaceKind.DRUM:
        p = {"radius": u(0.27, 0.3), "height": u(0.8, 0.9)}
    elif kind is NonSurfaceKind.RAMP:
        p = {"sx": u(0.7, 0.9), "sy": u(0.5, 0.7), "incline": math.radians(30.0), "height": u(0.7, 0.9)}
    elif kind is NonSurfaceKind.CONE:
        p = {"radius": u(0.16, 0.2), "height": u(0.7, 0.9)}
    else:  # signage drum: a drum with a rounded top
        p = {"radius": u(0.25, 0.3), "height": u(0.8, 0.95)}
    radius = p["radius"] + 0.05 if "radius" in p else 0.5 * math.hypot(p["sx"], p["sy"])
    return {k: float(v) for k, v in p.items()}, float(radius)


def _rot(yaw: float) -> NDArray[np.float64]:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _quat_yaw(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def _box(
    body: mujoco.MjsBody,
    name: str,
    half: tuple[float, float, float],
    pos: tuple[float, float, float],
    rgba: tuple[float, ...],
    quat: list[float] | None = None,
) -> None:
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(half),
        pos=list(pos),
        quat=quat or [1.0, 0.0, 0.0, 0.0],
        rgba=list(rgba),
        group=FURNITURE_GROUP,
        friction=[0.8, 0.005, 0.0001],
    )


def _mesh_geom(
    spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, mesh: trimesh.Trimesh, rgba: tuple[float, ...]
) -> None:
    """Adds ``mesh`` as a mesh asset named ``name`` and a furniture geom of the same name."""
    asset = spec.add_mesh(name=name)
    asset.uservert = np.asarray(mesh.vertices).reshape(-1).tolist()
    asset.userface = np.asarray(mesh.faces).reshape(-1).tolist()
    body.add_geom(
        name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, rgba=list(rgba), group=FURNITURE_GROUP
    )


def _rect_polygon(f: Furniture, sx: float, sy: float, dx: float = 0.0) -> NDArray[np.float64]:
    corners = np.array([[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]])
    corners[:, 0] += dx
    return corners @ _rot(f.yaw).T + np.array([f.x, f.y])


def add_furniture(spec: mujoco.MjSpec, f: Furniture) -> PlacementSurface | None:
    """Adds a piece of furniture to the spec; returns its placement surface, if it has one."""
    body = spec.worldbody.add_body(name=f.name, pos=[f.x, f.y, 0.0], quat=_quat_yaw(f.yaw))
    p = f.params
    n = f.name
    if f.kind is SurfaceKind.TABLE:
        sx, sy, h, t = p["sx"], p["sy"], p["height"], p["thickness"]
        _box(body, f"{n}_top", (sx / 2, sy / 2, t / 2), (0.0, 0.0, h - t / 2), WOOD)
        leg = 0.025
        for i, (ix, iy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
            _box(
                body,
                f"{n}_leg{i}",
                (leg, leg, (h - t) / 2),
                (ix * (sx / 2 - 0.05), iy * (sy / 2 - 0.05), (h - t) / 2),
                WOOD,
            )
        return PlacementSurface(n, f"{n}_top", SurfaceKind.TABLE, h, _rect_polygon(f, sx, sy))
    if f.kind is SurfaceKind.SHELF:
        sx, sy, h, gap = p["sx"], p["sy"], p["height"], p["gap"]
        t = 0.02
        top = h + gap + t
        for i, side in enumerate((-1, 1)):
            _box(
                body, f"{n}_side{i}", (t / 2, sy / 2, top / 2), (side * (sx / 2 - t / 2), 0.0, top / 2), WOOD
            )
        _box(body, f"{n}_back", (sx / 2, t / 2, top / 2), (0.0, sy / 2 - t / 2, top / 2), WOOD)
        for k, z in enumerate((0.3, h, top)):
            _box(body, f"{n}_board{k}", (sx / 2 - t, sy / 2 - t / 2, t / 2), (0.0, -t / 2, z - t / 2), WOOD)
        inner = _rect_polygon(f, sx - 2 * t, sy - t)
        inner = inner - (_rot(f.yaw) @ np.array([0.0, t / 2]))
        return PlacementSurface(n, f"{n}_board1", SurfaceKind.SHELF, h, inner, clearance=gap)
    if f.kind is SurfaceKind.CABINET:
        sx, sy, h = p["sx"], p["sy"], p["height"]
        _box(body, f"{n}_body", (sx / 2, sy / 2, h / 2), (0.0, 0.0, h / 2), GREY)
        return PlacementSurface(n, f"{n}_body", SurfaceKind.CABINET, h, _rect_polygon(f, sx, sy))
    if f.kind is SurfaceKind.DRUM:
        r, h = p["radius"], p["height"]
        # A 48-sided prism mesh: convex-mesh contacts with a flat top rest without the
        # few-millimetre sinking seen on MuJoCo's cylinder primitive.
        prism = trimesh.creation.cylinder(radius=r, height=h, sections=48)
        prism.apply_translation([0.0, 0.0, h / 2])
        _mesh_geom(spec, body, f"{n}_body", prism, BLUE)
        angles = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
        poly = np.stack([f.x + r * np.cos(angles), f.y + r * np.sin(angles)], axis=1)
        return PlacementSurface(n, f"{n}_body", SurfaceKind.DRUM, h, poly)
    if f.kind is NonSurfaceKind.RAMP:
        sx, sy, h, inc = p["sx"], p["sy"], p["height"], p["incline"]
        length = h / math.sin(inc)
        half = (length / 2, sy / 2, 0.015)
        q = [math.cos(-inc / 2), 0.0, math.sin(-inc / 2), 0.0]
        _box(body, f"{n}_slope", half, (0.0, 0.0, h / 2), GREY, quat=q)
        return None
    if f.kind is NonSurfaceKind.CONE:
        r, h = p["radius"], p["height"]
        _mesh_geom(spec, body, f"{n}_cone", trimesh.creation.cone(radius=r, height=h, sections=32), ORANGE)
        _box(body, f"{n}_base", (r + 0.04, r + 0.04, 0.01), (0.0, 0.0, 0.01), (0.1, 0.1, 0.1, 1.0))
        return None
    r, h = p["radius"], p["height"]  # signage drum
    dome = 0.6 * r
    body.add_geom(
        name=f"{n}_body",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[r, (h - dome) / 2],
        pos=[0.0, 0.0, (h - dome) / 2],
        rgba=list(ORANGE),
        group=FURNITURE_GROUP,
    )
    body.add_geom(
        name=f"{n}_dome",
        type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        size=[r, r, dome],
        pos=[0.0, 0.0, h - dome],
        rgba=list(ORANGE),
        group=FURNITURE_GROUP,
    )
    return None
