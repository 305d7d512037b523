"""Every object of the named library: mesh, collision geometry, mass, ground truth, graspability."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from placebench.scene.decomposition import ConvexDecomposition
from placebench.scene.generators import Primitive
from placebench.scene.grasp_sampler import sample_grasp
from placebench.scene.ground_truth import stable_poses
from placebench.scene.object_definition import named_objects
from placebench.scene.physical_object import build_physical, named_physical, physical

NAMES = sorted(named_objects())


@pytest.mark.parametrize("name", NAMES)
def test_library_object(name: str) -> None:
    obj = named_physical(name)
    definition = named_objects()[name]
    assert obj.mesh.is_watertight
    assert obj.max_dimension <= 0.40 + 1e-9
    volume = float(obj.mesh.volume)
    if obj.primitive is Primitive.BOX:
        collision_volume = 8.0 * math.prod(obj.primitive_size)
    elif obj.primitive is Primitive.CYLINDER:
        r, half = obj.primitive_size
        collision_volume = math.pi * r * r * 2.0 * half
    else:
        collision_volume = ConvexDecomposition(obj.parts, "").volume()
    # The mesh of a primitive is a 48-gon prism, a little smaller than the true cylinder.
    assert collision_volume == pytest.approx(volume, rel=0.05), f"{name}: decomposition volume"
    assert definition.reference_mass is not None
    assert obj.mass == pytest.approx(definition.reference_mass, rel=0.10)
    assert np.all(np.linalg.eigvalsh(obj.inertia) > 0)
    poses = stable_poses(obj)
    assert len(poses) >= 1, f"{name}: no ground-truth stable pose"
    for p in poses:
        assert np.linalg.norm(p.support_normal) == pytest.approx(1.0)
        assert 0.0 < p.probability <= 1.0
    sample_grasp(obj.mesh, np.random.default_rng(0))


def test_a_physical_model_is_built_once_per_process_and_cannot_be_changed() -> None:
    definition = named_objects()["mug"]  # convex parts, not a primitive
    kept = physical(definition)
    assert physical(named_objects()["mug"]) is kept  # an equal definition, read again
    assert kept.fingerprint() == build_physical(definition).fingerprint()
    for array in (kept.com, kept.inertia, *kept.parts):
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0.0
    other = replace(definition, friction=definition.friction + 0.1)
    assert physical(other) is not kept  # any field is part of the key


def test_the_fork_server_prewarm_fills_the_caches_a_trial_uses() -> None:
    from placebench.motion.planning_world import frozen_robot
    from placebench.runner.prewarm import prewarm
    from placebench.scene import physical_object

    physical_object._kept.clear()
    frozen_robot.cache_clear()
    assert prewarm() >= 0.0
    generated = [d for d in named_objects().values() if d.mesh_path is None]
    assert len(generated) >= 20
    assert set(physical_object._kept) == {repr(d) for d in generated}
    assert frozen_robot.cache_info().currsize == 2  # both arms
