"""The generated data shipped in ``objects/generated/``: complete, and nothing stale.

A named object whose mesh changes (its generator, or a library that builds it) gets a new content
hash; without this test its decomposition and ground truth would silently be recomputed on every
fresh machine (minutes of CoACD and drops before the first trial) and the shipped files would lie
unused.
"""

from __future__ import annotations

import pytest

from placebench.scene import decomposition as dec
from placebench.scene import ground_truth
from placebench.scene.generators import generator
from placebench.scene.object_definition import ObjectDefinition, named_objects, real_objects
from placebench.scene.physical_object import build_physical
from placebench.scene.user_objects import load_user_mesh


def _decomposition_file(definition: ObjectDefinition) -> str | None:
    """The shipped file the object's decomposition must be in (None: primitives and pieces)."""
    if definition.mesh_path is not None:
        return dec.SCAN.file_name(dec.mesh_hash(load_user_mesh(definition)))
    assert definition.generator is not None
    gen = generator(definition.generator)
    if gen.primitive is not None or gen.convex_parts is not None:
        return None
    return dec.CLASSIC.file_name(dec.mesh_hash(gen(definition.params)))


DEFINITIONS = [*named_objects().values(), *real_objects().values()]


@pytest.fixture(scope="module")
def shipped() -> tuple[dict[str, str | None], dict[str, str]]:
    """Per object: its decomposition file and its ground-truth file."""
    decompositions = {d.name: _decomposition_file(d) for d in DEFINITIONS}
    missing = [n for n, f in decompositions.items() if f and not (dec.shipped_dir() / f).is_file()]
    assert not missing, f"decompositions not shipped (run scripts/build_real_set.py or ship them): {missing}"
    truths = {d.name: ground_truth.file_name(build_physical(d)) for d in DEFINITIONS}
    return decompositions, truths


def test_every_object_ships_its_decomposition_and_ground_truth(
    shipped: tuple[dict[str, str | None], dict[str, str]],
) -> None:
    _, truths = shipped
    missing = [n for n, key in truths.items() if not (ground_truth.shipped_dir() / key).is_file()]
    assert not missing, f"ground truth not shipped: {missing}"


def test_no_shipped_file_is_stale(shipped: tuple[dict[str, str | None], dict[str, str]]) -> None:
    decompositions, truths = shipped
    stale = sorted(
        {p.name for p in dec.shipped_dir().glob("*.npz")} - {f for f in decompositions.values() if f}
    ) + sorted({p.name for p in ground_truth.shipped_dir().glob("*.json")} - set(truths.values()))
    assert not stale, f"shipped files no object uses: {stale}"
