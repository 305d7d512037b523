"""A contact sheet of object meshes: each one rendered as it stands, in a grid of labelled tiles.

Used to check by eye that a converted set comes out upright (``docs/real-objects.png``). Each
object is shown as the loader hands it to a scene (:func:`placebench.scene.user_objects.load_user_mesh`),
resting on a floor, from the same oblique view.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np
import trimesh
from PIL import Image, ImageDraw

#: Tile side, pixels.
TILE = 256
#: Tiles per row.
COLUMNS = 6


def render_tile(mesh: trimesh.Trimesh, label: str, size: int = TILE) -> Image.Image:
    """One mesh on a floor from an oblique view, with its label.

    Args:
        mesh: The mesh in metres, resting on z = 0.
        label: Text written in the tile's corner.
        size: Tile side, pixels.
    """
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = size
    spec.visual.global_.offheight = size
    asset = spec.add_mesh(name="object")
    asset.uservert = np.asarray(mesh.vertices, dtype=float).reshape(-1).tolist()
    asset.userface = np.asarray(mesh.faces, dtype=int).reshape(-1).tolist()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2.0, 2.0, 0.01], rgba=[0.9, 0.9, 0.9, 1])
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="object", rgba=[0.8, 0.45, 0.25, 1])
    spec.worldbody.add_light(pos=[0.5, -0.5, 1.5], dir=[-0.3, 0.3, -1.0])
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = [0.0, 0.0, float(mesh.extents[2]) / 2.0]
    camera.distance = 2.4 * float(np.linalg.norm(mesh.extents)) + 0.05
    camera.azimuth, camera.elevation = -60.0, -20.0
    renderer = mujoco.Renderer(model, size, size)
    try:
        renderer.update_scene(data, camera)
        image = Image.fromarray(renderer.render())
    finally:
        renderer.close()
    ImageDraw.Draw(image).text((6, 6), label, fill=(0, 0, 0))
    return image


def contact_sheet(definitions: Sequence[Path], out: Path, size: int = TILE) -> Path:
    """Renders every object definition (``NAME.toml`` with a mesh) into one PNG grid.

    Args:
        definitions: Object definition files.
        out: The PNG to write.
        size: Tile side, pixels.

    Returns:
        ``out``.
    """
    from placebench.scene.object_definition import load_definition
    from placebench.scene.user_objects import load_user_mesh

    tiles = []
    for path in definitions:
        definition = load_definition(path)
        tiles.append(render_tile(load_user_mesh(definition), definition.name, size))
    rows = (len(tiles) + COLUMNS - 1) // COLUMNS
    sheet = Image.new("RGB", (COLUMNS * size, max(rows, 1) * size), "white")
    for i, tile in enumerate(tiles):
        sheet.paste(tile, ((i % COLUMNS) * size, (i // COLUMNS) * size))
    out.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(out)
    return out
