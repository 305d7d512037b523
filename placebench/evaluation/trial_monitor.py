"""The judge's eyes during a trial: robot-scene contacts, the held object's, and its pose history.

A :class:`TrialMonitor` runs as a controller that writes nothing: at every control tick it records
which scene bodies the robot touches (the floor under the base excepted, the held object excepted),
which scene bodies the object touches while a gripper holds it (the floor included: a carried
object the robot swings into a shelf is not the robot's contact, but it is a strike), and the held
object's pose. It reads ground truth and belongs to the judge only.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Collection
from enum import IntEnum

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.robot.names import BASE_BODY, ArmNames, Side
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation


class _Kind(IntEnum):
    """What a geom is, for the monitor's contact test (the row index of its pair table)."""

    FLOOR = 0  # the world's: the floor the base stands on
    SCENE = 1  # a scene body's: furniture, clutter
    GRIPPER = 2  # a gripper's palm or below it
    ROBOT = 3  # the rest of the robot
    HELD = 4  # the held object's


#: Flags of a contact pair: the robot touches the scene; the held object touches the scene (the
#: floor included); a gripper touches the held object.
_ROBOT_SCENE, _HELD_SCENE, _HELD_GRIPPED = 1, 2, 4


def _pair_flags() -> NDArray[np.uint8]:
    """The flags of each (kind, kind) pair, indexed by ``kind_a * len(_Kind) + kind_b``."""
    flags = np.zeros((len(_Kind), len(_Kind)), dtype=np.uint8)
    for robot in (_Kind.GRIPPER, _Kind.ROBOT):
        flags[robot, _Kind.SCENE] = flags[_Kind.SCENE, robot] = _ROBOT_SCENE
    for scene in (_Kind.FLOOR, _Kind.SCENE):
        flags[_Kind.HELD, scene] = flags[scene, _Kind.HELD] = _HELD_SCENE
    flags[_Kind.HELD, _Kind.GRIPPER] = flags[_Kind.GRIPPER, _Kind.HELD] = _HELD_GRIPPED
    return flags.ravel()


class TrialMonitor(Controller):
    """Records robot contacts with the scene, the held object's, and the held object's trajectory.

    Args:
        model: The trial's model.
        held_body: Name of the held object's body.
    """

    _FLAGS = _pair_flags()

    def __init__(self, model: mujoco.MjModel, held_body: str) -> None:
        self._model = model
        root = model.body(BASE_BODY).id
        self._held = model.body(held_body).id
        body = np.asarray(model.geom_bodyid)
        kind = np.full(model.ngeom, _Kind.SCENE, dtype=np.intp)
        kind[body == 0] = _Kind.FLOOR
        kind[np.asarray(model.body_rootid == root)[body]] = _Kind.ROBOT
        kind[gripper_bodies(model)[body]] = _Kind.GRIPPER
        kind[body == self._held] = _Kind.HELD
        # Per geom, shape (ngeom,): its kind times the number of kinds, and its kind (a contact
        # pair's flags are at ``row[a] + kind[b]``).
        self._row = kind * len(_Kind)
        self._kind = kind
        self._names: dict[int, str] = {}
        self.collisions: Counter[str] = Counter()
        self.object_contacts: Counter[str] = Counter()
        self._times: list[float] = []
        self._pos: list[NDArray[np.float64]] = []
        self._quat: list[NDArray[np.float64]] = []
        self.watch_collisions = True

    def update(self, sim: Simulation) -> None:
        """Records the current state (writes no command)."""
        d = sim.data
        self._times.append(float(d.time))
        self._pos.append(d.xpos[self._held].copy())
        self._quat.append(d.xquat[self._held].copy())
        n = d.ncon
        if not self.watch_collisions or n == 0:
            return
        geoms = d.contact.geom[:n]  # shape (n, 2)
        flags = self._FLAGS[self._row[geoms[:, 0]] + self._kind[geoms[:, 1]]]
        seen = int(np.bitwise_or.reduce(flags))
        if seen & _ROBOT_SCENE:
            self._count(self.collisions, geoms[(flags & _ROBOT_SCENE) > 0], _Kind.SCENE)
        if seen & _HELD_SCENE and seen & _HELD_GRIPPED:  # held, and touching the scene
            self._count(self.object_contacts, geoms[(flags & _HELD_SCENE) > 0], _Kind.HELD, exclude=True)

    def _count(
        self, counter: Counter[str], pairs: NDArray[np.int32], kind: _Kind, exclude: bool = False
    ) -> None:
        """Adds one to the name of each body on the ``kind`` side of contact ``pairs`` (shape (n, 2)).

        With ``exclude``, each body on the other side of the ``kind`` one instead. Once per body.
        """
        first = (self._kind[pairs[:, 0]] == kind) != exclude
        geoms = np.where(first, pairs[:, 0], pairs[:, 1])
        for body in np.unique(self._model.geom_bodyid[geoms]).tolist():
            name = self._names.get(body)
            if name is None:
                name = mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
                self._names[body] = name
            counter[name] += 1

    def object_struck(self, set_on: str | Collection[str] | None = None) -> tuple[str, ...]:
        """The scene bodies the object touched while held, but ``set_on``.

        Args:
            set_on: The true surface the object was set down on, or several (None: none is left
                out).

        Returns:
            Their names, sorted (the floor is ``world``).
        """
        leave = {set_on} if isinstance(set_on, str) else set(set_on or ())
        return tuple(sorted(name for name in self.object_contacts if name not in leave))

    def poses_between(
        self, t0: float, t1: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The held object's recorded (times (N,), positions (N, 3), quaternions (N, 4)) in [t0, t1]."""
        t = np.asarray(self._times)
        sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        if not np.any(sel):
            return np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4))
        return t[sel], np.asarray(self._pos)[sel], np.asarray(self._quat)[sel]


def gripper_bodies(model: mujoco.MjModel) -> NDArray[np.bool_]:
    """Per body, shape (nbody,): whether it is a gripper's palm or below it (a finger, a tip)."""
    palms = {model.body(ArmNames.of(side).palm_body).id for side in Side}
    inside = np.zeros(model.nbody, dtype=bool)
    for body in range(1, model.nbody):
        parent = body
        while parent > 0 and parent not in palms:
            parent = int(model.body_parentid[parent])
        inside[body] = parent > 0
    return inside
