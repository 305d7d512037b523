"""User meshes and their sidecars: every problem found before the first trial, all at once."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import trimesh

from placebench.scene.user_objects import load_directory
from tests.faults.helpers import good_box, refused, write_mesh


def _garbage(d: Path) -> None:
    (d / "junk.stl").write_bytes(np.random.default_rng(0).bytes(300))


def _empty(d: Path) -> None:
    (d / "empty.obj").write_text("# nothing here\n")


def _nan(d: Path) -> None:
    (d / "nan.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")


def _open(d: Path) -> None:
    m = trimesh.creation.cylinder(radius=0.03, height=0.1, sections=16)
    m.update_faces(np.arange(len(m.faces)) % 3 != 0)
    m.remove_unreferenced_vertices()
    write_mesh(m, d / "open.stl")


def _flat(d: Path) -> None:
    (d / "sheet.obj").write_text(
        "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\nf 3 2 1\nf 3 4 2\n"
    )


def _huge(d: Path) -> None:
    good_box(d / "beam.stl", (2.0, 0.05, 0.05))


def _millimetres(d: Path) -> None:
    good_box(d / "carton.stl", (60.0, 40.0, 100.0))


def _wide(d: Path) -> None:
    good_box(d / "crate.stl", (0.2, 0.2, 0.2))


def _plate(d: Path) -> None:  # a 4 mm plate 24 cm across: too thin to pinch, too wide to span
    write_mesh(trimesh.creation.cylinder(radius=0.12, height=0.004, sections=48), d / "plate.stl")


def _two_parts(d: Path) -> None:
    a = trimesh.creation.box(extents=[0.04] * 3)
    b = a.copy()
    b.apply_translation([0.1, 0, 0])
    write_mesh(trimesh.util.concatenate([a, b]), d / "pair.stl")


def _same_name(d: Path) -> None:
    good_box(d / "thing.obj")
    good_box(d / "thing.stl")


def _orphan(d: Path) -> None:
    good_box(d / "cube.stl")
    (d / "ghost.toml").write_text("mass = 0.2\n")


def _no_meshes(d: Path) -> None:
    (d / "model.fbx").write_text("not a supported mesh")


def _sidecar(text: str, name: str = "box") -> Callable[[Path], None]:
    def build(d: Path) -> None:
        good_box(d / f"{name}.stl")
        (d / f"{name}.toml").write_text(text)

    return build


def _run(meshes: Path, out: Path) -> list[str]:
    return ["run", "--objects", str(meshes), "--trials", "1", "--out", str(out), "-q"]


MESH_CASES = {
    "unreadable bytes": (_garbage, r"junk\.stl: the mesh is empty"),
    "no faces": (_empty, r"empty\.obj: the mesh is empty"),
    "NaN vertex": (_nan, r"nan\.obj: the mesh has NaN"),
    "open surface": (_open, r"open\.stl: the mesh is not watertight .* could not be repaired"),
    "no volume": (_flat, r"sheet\.obj: the mesh (encloses no usable volume|is not watertight)"),
    "too large": (_huge, r"beam\.stl: the object is 2\.00 m across; at most 0\.4"),
    "millimetres, no scale": (_millimetres, r"carton\.stl: .* m across.*scale = 0\.001"),
    "wider than the gripper": (
        _wide,
        r"crate\.stl: no grasp of the PR2 gripper fits.*at least 0\.200 m wide in every direction",
    ),
    "no grasp fits": (_plate, r"plate\.stl: no grasp of the PR2 gripper fits"),
    "two disjoint parts": (_two_parts, r"pair\.stl: the mesh has 2 disjoint parts"),
    "two files, one name": (_same_name, r"2 meshes are named 'thing' \(thing\.obj, thing\.stl\)"),
    "sidecar without mesh": (_orphan, r"ghost\.toml: a sidecar without a mesh"),
    "no supported mesh": (_no_meshes, r"no mesh files \(\.obj, \.stl, \.ply\)"),
}

SIDECAR_CASES = {
    "malformed TOML": ("mass = [\n", r"box\.toml: malformed TOML"),
    "unknown key": ("colour = 'red'\n", r"box\.toml: unknown key\(s\) \['colour'\]; valid keys: scale"),
    "mass of a dust grain": (
        "mass = 1e-9\n",
        r"box\.toml: mass = 1e-09 kg is implausible; valid: \[0\.005, 1\.8\]",
    ),
    "mass of a tonne": ("mass = 1000\n", r"box\.toml: mass = 1000 kg is implausible"),
    "density of a gas": ("density = 1e-6\n", r"box\.toml: density = 1e-06 kg/m\^3 is implausible"),
    "density making it too heavy": ("density = 19000\n", r"box\.toml: density = 19000 .* makes the object"),
    "friction 1e9": ("friction = 1e9\n", r"box\.toml: friction = 1e\+09 is implausible; valid: \[0\.05, 2"),
    "friction 0": ("friction = 0\n", r"box\.toml: friction must be > 0"),
    "centre of mass 5 m away": (
        "com_offset = [5, 0, 0]\n",
        r"box\.toml: com_offset = \[5\.0, 0\.0, 0\.0\] m",
    ),
    "centre of mass not numbers": ("com_offset = ['a']\n", r"box\.toml: com_offset must be three numbers"),
    "negative scale": ("scale = -1\n", r"box\.toml: scale must be > 0"),
    "unknown class": (
        "class = 'heavy'\n",
        r"box\.toml: Unknown object class 'heavy'\. Valid choices",
    ),
    "mass as a word": ("mass = 'heavy'\n", r"box\.toml: mass must be a number, got 'heavy'"),
}


@pytest.mark.parametrize("case", list(MESH_CASES))
def test_a_bad_mesh_is_named_before_any_trial(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    build, match = MESH_CASES[case]
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    build(meshes)
    out = tmp_path / "out"
    refused(
        capsys, out, "run", "--objects", str(meshes), "--trials", "1", "--out", str(out), "-q", match=match
    )


@pytest.mark.parametrize("case", list(SIDECAR_CASES))
def test_a_bad_sidecar_is_named_before_any_trial(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, match = SIDECAR_CASES[case]
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    _sidecar(text)(meshes)
    out = tmp_path / "out"
    refused(
        capsys, out, "run", "--objects", str(meshes), "--trials", "1", "--out", str(out), "-q", match=match
    )


def test_every_problem_of_a_directory_is_listed_at_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    for build in (_empty, _huge, _two_parts, _sidecar("friction = 1e9\n", "slippery")):
        build(meshes)
    good_box(meshes / "fine.stl")
    out = tmp_path / "out"
    ran = refused(
        capsys,
        out,
        "run",
        "--objects",
        str(meshes),
        "--trials",
        "1",
        "--out",
        str(out),
        "-q",
        match="4 problems",
    )
    for name in ("empty.obj", "beam.stl", "pair.stl", "slippery.toml"):
        assert name in ran.err
    assert "fine.stl" not in ran.err


def test_a_missing_objects_directory_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    missing = tmp_path / "nowhere"
    refused(
        capsys,
        out,
        "run",
        "--objects",
        str(missing),
        "--out",
        str(out),
        "-q",
        match=r"nowhere: not a directory",
    )


def test_a_plate_tilted_in_its_file_is_held_like_a_flat_one(tmp_path: Path) -> None:
    """A 17 mm plate tilted 45 deg (refused as 0.095 m wide in every direction before)."""
    m = trimesh.creation.cylinder(radius=0.1, height=0.017, sections=48)
    m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [1, 0, 0]))
    write_mesh(m, tmp_path / "plate.stl")
    assert [d.name for d in load_directory(tmp_path)] == ["plate"]


def test_a_thin_object_turned_in_its_file_is_judged_by_its_true_width(tmp_path: Path) -> None:
    """A cracker box turned 45 deg in its file is 60 mm thin (the axis-aligned extents said 0.156 m)."""
    slab = trimesh.creation.box(extents=[0.06, 0.16, 0.21])
    slab.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [0, 0, 1]))
    assert float(np.min(slab.extents)) > 0.09
    write_mesh(slab, tmp_path / "slab.stl")
    assert [d.name for d in load_directory(tmp_path)] == ["slab"]


def test_a_scan_in_millimetres_with_its_scale_is_accepted(tmp_path: Path) -> None:
    good_box(tmp_path / "carton.stl", (60.0, 40.0, 100.0))
    (tmp_path / "carton.toml").write_text("scale = 0.001\nmass = 0.2\n")
    assert os.path.exists(tmp_path / "carton.toml")
    assert [d.name for d in load_directory(tmp_path)] == ["carton"]
