"""Parametric object generators."""

from __future__ import annotations

import numpy as np
import pytest

from placebench.exceptions import InvalidChoiceError
from placebench.scene.generators import Primitive, ShapeError, generator, generator_names


@pytest.mark.parametrize("name", generator_names())
def test_every_generator_is_watertight_and_on_its_base(name: str) -> None:
    mesh = generator(name)()
    assert mesh.is_watertight
    assert mesh.volume > 0
    assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(mesh.bounds.mean(axis=0)[:2], 0.0, atol=1e-9)


def test_parameters_change_the_shape() -> None:
    small = generator("mug")({"radius": 0.035})
    large = generator("mug")({"radius": 0.045})
    assert large.extents[1] > small.extents[1] + 0.015


def test_primitives_are_exact() -> None:
    box = generator("box")({"x": 0.1, "y": 0.05, "z": 0.02})
    assert generator("box").primitive is Primitive.BOX
    assert box.volume == pytest.approx(1e-4)
    assert generator("mug").primitive is None


def test_unknown_generator_and_parameters_are_named() -> None:
    with pytest.raises(InvalidChoiceError, match="mug"):
        generator("teapot")
    with pytest.raises(ShapeError, match="no parameter 'diameter'; valid: radius"):
        generator("mug")({"diameter": 0.1})
    with pytest.raises(ShapeError, match="must be > 0"):
        generator("box")({"x": -1.0})
