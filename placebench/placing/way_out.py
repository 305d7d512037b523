"""The choice of the straight way out of a grasp just let go (the retreat's first move).

The ways are tried in a fixed order. Those that keep the opened gripper clear of the placed
object come first: a finger under a lying handle lifts the object with it, and backing out along a
handle drives the fingers into its head. Of those, the first with room to spare from everything
else seen is taken, else the first that touches nothing seen; where none spares the object, the
same order over every way.

The *later* ways (the slides) are worked out only where no *first* way spares the object with room
to spare: working one out draws on the trial's generator (its IK), and so would change every plan
after it in trials that never need it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray

Path = list[NDArray[np.float64]]
"""Joint waypoints of a straight move, shape (n, dof) as a list; one waypoint: no move."""


def choose_way_out(
    first: Mapping[str, Callable[[], Path]],
    later: Mapping[str, Callable[[], Path]],
    spares: Callable[[Path], bool],
    free: Callable[[Path, float], bool],
    pads: tuple[float, float],
) -> tuple[str, Path, int, int] | None:
    """Picks the way out.

    Args:
        first: The ways always worked out, by name in order, each a function making its path.
        later: The ways worked out only when no first way spares the object with ``pads[0]``.
        spares: Whether a path keeps the opened gripper clear of the placed object.
        free: Whether a path keeps a pad (m) from everything else seen.
        pads: The room to keep (m), the wanted one first, then the least (usually 0).

    Returns:
        The name and path of the way taken, the number of ways that spare the object and the
        number worked out; None where every way touches something seen (or none could be made).
    """
    named: dict[str, Path] = {}
    sparing: list[Path] = []

    def work_out(ways: Mapping[str, Callable[[], Path]]) -> None:
        for name, make in ways.items():
            named[name] = path = make()
            if len(path) > 1 and spares(path):
                sparing.append(path)

    def first_free(order: list[Path], pad: float) -> Path | None:
        return next((p for p in order if free(p, pad)), None)

    work_out(first)
    chosen = first_free(sparing, pads[0])
    if chosen is None:
        work_out(later)
        every = [p for p in named.values() if len(p) > 1]
        orders = [(sparing, pads[0]), (sparing, pads[1]), (every, pads[0]), (every, pads[1])]
        chosen = next((c for order, pad in orders if (c := first_free(order, pad)) is not None), None)
    if chosen is None:
        return None
    name = next(n for n, p in named.items() if p is chosen)
    return name, chosen, len(sparing), len(named)
