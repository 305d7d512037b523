"""Module 3's product: a surface's normal points up, and the stages after it rely on that."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from placebench.geometry.ransac import Plane
from placebench.perception.surface import SurfaceSearch
from placebench.pipeline.output_checks import InvalidOutputError, check_surface_search
from tests.test_placing import HEIGHT, table


def test_an_upward_normal_passes() -> None:
    check_surface_search(SurfaceSearch(table(), np.zeros((0, 3))))


def test_a_downward_normal_is_an_invalid_output_naming_the_field() -> None:
    down = replace(table(), plane=Plane(np.array([0.0, 0.0, -1.0]), HEIGHT))
    named = r"surface\.plane\.normal: \[0\.0, 0\.0, -1\.0\] points down"
    with pytest.raises(InvalidOutputError, match=named):
        check_surface_search(SurfaceSearch(down, np.zeros((0, 3))))


def test_the_same_plane_flipped_up_passes() -> None:
    down = Plane(np.array([0.0, 0.0, -1.0]), HEIGHT)
    flipped = replace(table(), plane=down.oriented([0.0, 0.0, 1.0]))
    check_surface_search(SurfaceSearch(flipped, np.zeros((0, 3))))
