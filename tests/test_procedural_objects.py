"""The procedural object set: random irregular solids, a pure function of a seed, drawn per trial."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from placebench.cli import main
from placebench.config import ConfigError, load_suite
from placebench.exceptions import InvalidChoiceError
from placebench.scene import procedural_shapes
from placebench.scene.gripper_fit import fit_problem, min_width
from placebench.scene.object_definition import ObjectClass, named_object
from placebench.scene.physical_object import build_physical
from placebench.scene.procedural_set import draw_procedural, procedural_definition, seed_of
from placebench.scene.procedural_shapes import (
    MAX_DIAGONAL,
    MAX_NARROW_WIDTH,
    ProceduralKind,
    build_shape,
    kind_of,
)
from placebench.scene.scene_builder import generate_scene
from placebench.seeding import trial_rng

SEEDS = range(1, 41)


def test_every_kind_is_drawn_and_each_shape_is_one_watertight_graspable_solid() -> None:
    kinds = set()
    for seed in SEEDS:
        shape = build_shape(seed)
        kinds.add(shape.kind)
        assert shape.kind is kind_of(seed)
        mesh = shape.mesh
        assert mesh.is_watertight
        assert mesh.body_count == 1
        assert mesh.volume > 5e-6
        assert np.linalg.norm(mesh.extents) <= MAX_DIAGONAL + 1e-9
        assert min_width(mesh) <= MAX_NARROW_WIDTH + 1e-6
        lo, hi = mesh.bounds
        assert abs(lo[2]) < 1e-9
        assert np.allclose(lo[:2], -hi[:2])
        assert fit_problem(mesh) is None, seed
    assert kinds == set(ProceduralKind)


@pytest.mark.parametrize("seed", [3, 9, 25])
def test_the_pieces_are_convex_and_their_union_is_the_mesh(seed: int) -> None:
    shape = build_shape(seed)
    pieces = [trimesh.convex.convex_hull(p) for p in shape.parts]
    for piece, part in zip(pieces, shape.parts, strict=True):
        assert len(piece.vertices) == len(part)  # every vertex of a piece is on its hull
    union = trimesh.boolean.union(pieces, engine="manifold")
    assert union.volume == pytest.approx(shape.mesh.volume, rel=1e-6)
    assert max(p.volume for p in pieces) <= shape.mesh.volume + 1e-12


def test_a_shape_is_a_function_of_its_seed_alone() -> None:
    first = build_shape(17).mesh.vertices.copy()
    procedural_shapes.build_shape.cache_clear()
    np.testing.assert_array_equal(build_shape(17).mesh.vertices, first)
    other = build_shape(18).mesh.vertices
    assert other.shape != first.shape or not np.allclose(other, first)


def test_names_stand_for_seeds_and_rebuild_the_object() -> None:
    definition = draw_procedural(trial_rng(0, "test", 0))
    seed = seed_of(definition.name)
    assert seed is not None
    assert definition.name == f"procedural-{seed}"
    assert named_object(definition.name) == definition == procedural_definition(seed)
    for bad in ("procedural-0", "procedural-x", "procedural-", "procedural-99999999999999999999", "cube"):
        assert seed_of(bad) is None
    with pytest.raises(InvalidChoiceError, match="procedural-SEED"):
        named_object("procedural-0")
    assert definition.object_class is (
        ObjectClass.SIMPLE if kind_of(seed) is ProceduralKind.BLOB else ObjectClass.COMPLEX
    )
    assert 0.03 <= (definition.mass or 0.0) <= 1.0


def test_the_physical_object_collides_with_the_pieces_no_decomposition() -> None:
    definition = procedural_definition(25)
    obj = build_physical(definition)
    assert obj.primitive is None
    assert len(obj.parts) == len(build_shape(25).parts)
    for got, want in zip(obj.parts, build_shape(25).parts, strict=True):
        np.testing.assert_array_equal(got, want)
    assert obj.mass == pytest.approx(definition.mass)


def test_a_suite_draws_a_new_object_per_trial_the_same_for_the_same_trial() -> None:
    cfg = load_suite("basic", ["objects.set='procedural'"])
    names = [generate_scene(cfg, trial).truth.held_object for trial in (0, 1)]
    assert all(n.startswith("procedural-") for n in names)
    assert names[0] != names[1]
    assert generate_scene(cfg, 0).truth.held_object == names[0]


def test_clutter_cannot_be_procedural() -> None:
    with pytest.raises(ConfigError, match=r"clutter\.set"):
        load_suite("clutter", ["clutter.set='procedural'"])


def test_the_stable_pose_command_runs_on_procedural_objects(tmp_path) -> None:  # type: ignore[no-untyped-def]
    args = ["stable-pose", "--set", "procedural", "--count", "1", "--conditions", "perfect"]
    assert main([*args, "--algo", "thesis,tipping", "--out", str(tmp_path), "-q"]) == 0
    assert main(["stable-pose", "--set", "bogus", "--out", str(tmp_path)]) == 2


def test_a_procedural_object_that_slips_is_drawn_again(monkeypatch: pytest.MonkeyPatch) -> None:
    from placebench.scene import scene_builder

    cfg = load_suite("basic", ["objects.set='procedural'"])
    first = generate_scene(cfg, 3).truth.held_object
    held = scene_builder._try_grasp
    tried: list[int] = []

    def slips_first(sim, cfg, side, grasp, bodies):  # type: ignore[no-untyped-def]
        tried.append(1)  # every grasp of the first object slips
        return len(tried) > scene_builder.GRASP_ATTEMPTS and held(sim, cfg, side, grasp, bodies)

    monkeypatch.setattr(scene_builder, "_try_grasp", slips_first)
    scene = generate_scene(cfg, 3)
    assert scene.truth.held_object.startswith("procedural-")
    assert scene.truth.held_object != first  # the first object's 20 grasps slipped
    named = load_suite("basic", ["objects.set='named'", "objects.names=['wood_cube']"])
    tried.clear()
    with pytest.raises(scene_builder.GraspSlippedError, match="wood_cube"):
        generate_scene(named, 3)  # a named object is never swapped for another
