"""The choice of the way out of a grasp just let go (placebench.placing.way_out)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from placebench.placing.way_out import Path, choose_way_out

PADS = (0.02, 0.0)


def _ways(
    numbers: range, made: list[int], unreachable: tuple[int, ...] = ()
) -> dict[str, Callable[[], Path]]:
    """Ways named by number; making one records it; an unreachable one is a single waypoint."""

    def make(k: int) -> Callable[[], Path]:
        def path() -> Path:
            made.append(k)
            ends = [np.zeros(2)] if k in unreachable else [np.zeros(2), np.full(2, float(k))]
            return ends

        return path

    return {str(k): make(k) for k in numbers}


def _choose(
    sparing: tuple[int, ...], clear: dict[float, tuple[int, ...]], unreachable: tuple[int, ...] = ()
) -> tuple[str | None, list[int]]:
    made: list[int] = []
    taken = choose_way_out(
        _ways(range(1, 4), made, unreachable),
        _ways(range(4, 6), made, unreachable),
        lambda p: int(p[-1][0]) in sparing,
        lambda p, pad: int(p[-1][0]) in clear[pad],
        PADS,
    )
    return (None if taken is None else taken[0]), made


EVERY = (1, 2, 3, 4, 5)


def test_the_slides_are_not_worked_out_where_a_first_way_will_do() -> None:
    """Working a slide out draws on the trial's generator: every plan after it would change."""
    assert _choose(EVERY, {PADS[0]: EVERY, PADS[1]: EVERY}) == ("1", [1, 2, 3])
    assert _choose((3,), {PADS[0]: (3,), PADS[1]: EVERY}) == ("3", [1, 2, 3])


@pytest.mark.parametrize(
    ("sparing", "clear", "taken"),
    [
        ((4,), {PADS[0]: EVERY, PADS[1]: EVERY}, "4"),  # only a slide spares it (a finger under a handle)
        ((2, 5), {PADS[0]: (5,), PADS[1]: EVERY}, "5"),  # room from the rest before the order
        ((2,), {PADS[0]: (), PADS[1]: EVERY}, "2"),  # sparing, touching nothing: before any other
        ((), {PADS[0]: (3,), PADS[1]: EVERY}, "3"),  # none spares it: room first, over every way
        ((), {PADS[0]: (), PADS[1]: (4,)}, "4"),
        ((), {PADS[0]: (), PADS[1]: ()}, None),  # every way touches something seen: no move
    ],
)
def test_the_order_of_the_ways_out(
    sparing: tuple[int, ...], clear: dict[float, tuple[int, ...]], taken: str
) -> None:
    name, made = _choose(sparing, clear)
    assert name == taken
    assert made == [1, 2, 3, 4, 5]


def test_a_way_the_arm_cannot_make_is_never_taken() -> None:
    """A way whose IK failed is one waypoint: free of everything, and no move at all."""
    assert _choose(EVERY, {PADS[0]: EVERY, PADS[1]: EVERY}, unreachable=(1, 2))[0] == "3"
    assert _choose(EVERY, {PADS[0]: EVERY, PADS[1]: EVERY}, unreachable=EVERY)[0] is None
