"""Reading the simulator's active contacts by body (the judge's and the scene generator's view)."""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray


def contact_bodies(
    model: mujoco.MjModel, data: mujoco.MjData
) -> tuple[NDArray[np.int_], NDArray[np.int_], NDArray[np.float64]]:
    """The two bodies and the distance of every active contact.

    Returns:
        ``(body1, body2, dist)``, each shape (ncon,); ``dist`` < 0 is penetration, metres.
    """
    n = data.ncon
    if n == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros(0)
    return (
        model.geom_bodyid[data.contact.geom1[:n]],
        model.geom_bodyid[data.contact.geom2[:n]],
        np.asarray(data.contact.dist[:n], dtype=float),
    )


def bodies_touching(model: mujoco.MjModel, data: mujoco.MjData, group: NDArray[np.bool_]) -> NDArray[np.int_]:
    """For every contact between a body of ``group`` and one outside it, the outside body.

    Args:
        model: The model.
        data: The data, with contacts computed.
        group: True for the bodies of the group, shape (nbody,).

    Returns:
        Body ids, one per such contact (repeats kept), shape (K,).
    """
    b1, b2, _ = contact_bodies(model, data)
    g1, g2 = group[b1], group[b2]
    other = np.where(g1 & ~g2, b2, np.where(g2 & ~g1, b1, -1))
    return other[other >= 0]
