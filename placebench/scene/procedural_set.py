"""The ``procedural`` object set: a random irregular solid per trial, named by its seed.

A trial of a suite with ``objects.set = "procedural"`` draws a shape seed from its own generator
(so the object derives from the master seed, the suite and the trial index, like every other
choice) and holds :func:`~placebench.scene.procedural_shapes.build_shape` of that seed. The
object's name is ``procedural-SEED``: any trial's object can be rebuilt, re-run
(``--set objects.set='named' objects.names=['procedural-SEED']``) or scanned by that name.

The definition follows from the seed too: the class (``blob`` is simple, as a box or a can is;
the other kinds are complex), a density of 400-1200 kg/m^3 (mass kept within 0.03-1.0 kg) and a
friction of 0.6-1.0. A seed whose shape the gripper cannot hold (the one gripper-fit rule,
:func:`~placebench.scene.gripper_fit.fit_problem`) is never drawn: the next one is.
"""

from __future__ import annotations

import re

import numpy as np

from placebench.exceptions import PlacebenchError
from placebench.scene.gripper_fit import fit_problem
from placebench.scene.object_definition import ObjectClass, ObjectDefinition
from placebench.scene.procedural_shapes import ProceduralKind, build_shape, kind_of

#: The generator name of procedural shapes (``generator = "procedural"``, ``[params] seed = N``).
GENERATOR = "procedural"
#: Object names of the set: this prefix and the decimal seed.
PREFIX = "procedural-"
#: Seeds are drawn from [1, SEED_LIMIT): exact as the generators' float parameters.
SEED_LIMIT = 2**53
#: Seeds tried per draw before giving up (none has been refused in 40 tried: see the tests).
DRAW_TRIES = 50
#: Mass bounds, kg.
MASS_RANGE = (0.03, 1.0)

_NAME = re.compile(rf"^{PREFIX}([0-9]+)$")


class ProceduralDrawError(PlacebenchError):
    """No graspable procedural shape in :data:`DRAW_TRIES` seeds (never seen; named, not hidden)."""


def procedural_name(seed: int) -> str:
    """The object name of a seed's shape."""
    return f"{PREFIX}{seed}"


def seed_of(name: str) -> int | None:
    """The seed a ``procedural-SEED`` name stands for, or None for any other name."""
    found = _NAME.match(name)
    if found is None:
        return None
    seed = int(found.group(1))
    return seed if 1 <= seed < SEED_LIMIT else None


def procedural_definition(seed: int) -> ObjectDefinition:
    """The object definition of a seed's shape (class, mass and friction follow from the seed).

    Raises:
        ValueError: If the seed is outside [1, 2^53).
    """
    if not 1 <= seed < SEED_LIMIT:
        raise ValueError(f"a procedural seed must be in [1, 2^53), got {seed}")
    shape = build_shape(seed)
    rng = np.random.default_rng([seed, 1])  # a stream of its own, apart from the shape's
    density = float(rng.uniform(400.0, 1200.0))
    mass = float(np.clip(density * shape.mesh.volume, *MASS_RANGE))
    simple = kind_of(seed) is ProceduralKind.BLOB
    return ObjectDefinition(
        name=procedural_name(seed),
        object_class=ObjectClass.SIMPLE if simple else ObjectClass.COMPLEX,
        generator=GENERATOR,
        params={"seed": float(seed)},
        density=density,
        mass=mass,
        friction=float(rng.uniform(0.6, 1.0)),
        source=f"procedural seed {seed}",
    )


def draw_procedural(rng: np.random.Generator) -> ObjectDefinition:
    """A graspable procedural object drawn from ``rng`` (a trial's generator).

    Raises:
        ProceduralDrawError: If none of :data:`DRAW_TRIES` seeds gives a graspable shape.
    """
    for _ in range(DRAW_TRIES):
        seed = int(rng.integers(1, SEED_LIMIT))
        if fit_problem(build_shape(seed).mesh) is None:
            return procedural_definition(seed)
    raise ProceduralDrawError(f"no graspable procedural shape in {DRAW_TRIES} seeds")
