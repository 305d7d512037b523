"""Every object of the named library: mesh, collision geometry, mass, ground truth, graspability."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.scene.decomposition import ConvexDecomposition
from placebench.scene.generators import Primitive
from placebench.scene.grasp_sampler import sample_grasp
from placebench.scene.ground_truth import stable_poses
from placebench.scene.object_definition import named_objects
from placebench.scene.physical_object import named_physical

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
