"""Clutter layout: real footprints packed without overlap, clear of the edge, deterministic."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from placebench.scene.clutter_layout import CLUTTER_GAP, SurfaceLayout

TABLE = np.array([[0.0, 0.0], [0.8, 0.0], [0.8, 0.6], [0.0, 0.6]])


def square(half: float) -> np.ndarray:
    return np.array([[-half, -half], [half, -half], [half, half], [-half, half]])


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), half=st.floats(0.02, 0.08))
def test_packed_squares_keep_the_gap_between_them_and_from_the_edge(seed: int, half: float) -> None:
    rng = np.random.default_rng(seed)
    layout = SurfaceLayout(TABLE)
    centres = []
    while (xy := layout.place(square(half), rng)) is not None:
        centres.append(xy)
    assert centres, "an empty table takes at least one square"
    c = np.array(centres)
    # Axis-aligned squares: apart by their side plus the gap in one axis at least.
    for i in range(len(c)):
        for j in range(i + 1, len(c)):
            assert np.max(np.abs(c[i] - c[j])) >= 2 * half + CLUTTER_GAP - 1e-9
    lo, hi = TABLE.min(axis=0), TABLE.max(axis=0)
    assert np.all(c - half >= lo + CLUTTER_GAP / 2 - 1e-9)
    assert np.all(c + half <= hi - CLUTTER_GAP / 2 + 1e-9)
    # Full means full: the coverage is what the squares add up to, and no square fits any more.
    assert layout.coverage == pytest.approx(len(c) * (2 * half) ** 2 / 0.48)
    assert layout.place(square(half), rng) is None


def test_a_table_fills_much_denser_than_bounding_circles_allow() -> None:
    # Long thin items (a 24 x 4 cm outline): circles of 12 cm radius would take 0.045 m^2 each.
    rng = np.random.default_rng(1)
    layout = SurfaceLayout(TABLE)
    stick = np.array([[-0.12, -0.02], [0.12, -0.02], [0.12, 0.02], [-0.12, 0.02]])
    count = 0
    while layout.place(stick, rng) is not None:
        count += 1
    assert count * np.pi * 0.12**2 > 0.48, "more sticks fit than their bounding circles could"
    assert layout.coverage > 0.2


def test_the_layout_is_deterministic_given_the_generator() -> None:
    def run(seed: int) -> list[tuple[float, float]]:
        rng = np.random.default_rng(seed)
        layout = SurfaceLayout(TABLE)
        return [tuple(layout.place(square(0.04), rng)) for _ in range(6)]  # type: ignore[arg-type]

    assert run(3) == run(3)
    assert run(3) != run(4)
