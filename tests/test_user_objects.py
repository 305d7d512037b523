"""User meshes: good ones load, broken ones get a clear error naming the file and the problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from placebench.scene.physical_object import build_physical
from placebench.scene.user_objects import UserObjectError, definition_for, load_directory, load_user_mesh


def _write(mesh: trimesh.Trimesh, path: Path) -> Path:
    mesh.export(path)
    return path


def _load(path: Path) -> trimesh.Trimesh:
    return load_user_mesh(definition_for(path))


def test_a_good_mesh_with_sidecar_loads(tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=[40.0, 60.0, 100.0])  # millimetres
    path = _write(box, tmp_path / "carton.stl")
    (tmp_path / "carton.toml").write_text('scale = 0.001\nmass = 0.2\nclass = "simple"\n')
    definition = definition_for(path)
    mesh = load_user_mesh(definition)
    np.testing.assert_allclose(sorted(mesh.extents), [0.04, 0.06, 0.1], atol=1e-9)
    assert mesh.bounds[0][2] == pytest.approx(0.0)
    obj = build_physical(definition)
    assert obj.mass == pytest.approx(0.2)
    assert definition.object_class.value == "simple"
    assert [d.name for d in load_directory(tmp_path)] == ["carton"]


def test_empty_mesh(tmp_path: Path) -> None:
    path = tmp_path / "empty.obj"
    path.write_text("# nothing here\n")
    with pytest.raises(UserObjectError, match=r"empty\.obj: .*(empty|cannot read)"):
        _load(path)


def test_non_manifold_mesh(tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
    # Two boxes sharing one edge only, with one box's faces removed: open and non-manifold.
    other = box.copy()
    other.apply_translation([0.05, 0.05, 0.0])
    broken = trimesh.Trimesh(
        np.vstack([box.vertices, other.vertices]),
        np.vstack([box.faces[:-3], other.faces[2:] + len(box.vertices)]),
        process=False,
    )
    path = _write(broken, tmp_path / "torn.ply")
    with pytest.raises(UserObjectError, match=r"torn\.ply: the mesh is not watertight"):
        _load(path)


def test_zero_volume_mesh(tmp_path: Path) -> None:
    flat = trimesh.Trimesh(
        vertices=[[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0.1, 0.1, 0]],
        faces=[[0, 1, 2], [1, 3, 2], [0, 2, 1], [1, 2, 3]],
        process=False,
    )
    path = _write(flat, tmp_path / "flat.obj")
    with pytest.raises(UserObjectError, match=r"flat\.obj: .*(volume|watertight)"):
        _load(path)


def test_nan_vertices(tmp_path: Path) -> None:
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    with pytest.raises(UserObjectError, match=r"nan\.obj: the mesh has NaN"):
        _load(path)


def test_two_metres_across(tmp_path: Path) -> None:
    path = _write(trimesh.creation.box(extents=[2.0, 0.05, 0.05]), tmp_path / "beam.stl")
    with pytest.raises(UserObjectError, match=r"beam\.stl: the object is 2\.00 m across; at most 0\.4"):
        _load(path)


def test_too_wide_for_the_gripper(tmp_path: Path) -> None:
    path = _write(trimesh.creation.box(extents=[0.2, 0.2, 0.2]), tmp_path / "crate.stl")
    with pytest.raises(UserObjectError, match=r"crate\.stl: .*wide in every direction; it cannot be held"):
        load_directory(path.parent)


def test_bad_sidecar_and_directory(tmp_path: Path) -> None:
    path = _write(trimesh.creation.box(extents=[0.05, 0.05, 0.05]), tmp_path / "cube.stl")
    (tmp_path / "cube.toml").write_text("colour = 'red'\n")
    with pytest.raises(UserObjectError, match=r"cube\.toml: unknown key.*valid keys: scale"):
        definition_for(path)
    with pytest.raises(UserObjectError, match="not a directory"):
        load_directory(tmp_path / "missing")
    empty = tmp_path / "none"
    empty.mkdir()
    with pytest.raises(UserObjectError, match="no mesh files"):
        load_directory(empty)
