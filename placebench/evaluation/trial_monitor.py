"""The judge's eyes during a trial: robot-scene contacts, the held object's, and its pose history.

A :class:`TrialMonitor` runs as a controller that writes nothing: at every control tick it records
which scene bodies the robot touches (the floor under the base excepted, the held object excepted),
which scene bodies the object touches while a gripper holds it (the floor included: a carried
object the robot swings into a shelf is not the robot's contact, but it is a strike), and the held
object's pose. It reads ground truth and belongs to the judge only.
"""

from __future__ import annotations

from collections import Counter

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.robot.names import BASE_BODY, ArmNames, Side
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation


class TrialMonitor(Controller):
    """Records robot contacts with the scene and the held object's trajectory.

    Args:
        model: The trial's model.
        held_body: Name of the held object's body.
    """

    def __init__(self, model: mujoco.MjModel, held_body: str) -> None:
        self._model = model
        root = model.body(BASE_BODY).id
        self._robot = np.asarray(model.body_rootid == root)
        self._held = model.body(held_body).id
        body = np.asarray(model.geom_bodyid)
        # Per geom, shape (ngeom,): on the robot; on a scene body it may strike (not the world,
        # whose floor the base stands on, not the robot, not the held object).
        self._robot_geom = self._robot[body]
        self._scene_geom = ~self._robot_geom & (body != 0) & (body != self._held)
        # Per geom: the held object's; a gripper's (a palm or below it); what the held object
        # may strike (not the robot, not itself; the world's floor included).
        self._held_geom = body == self._held
        self._gripper_geom = gripper_bodies(model)[body]
        self._struck_geom = ~self._robot_geom & ~self._held_geom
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
        self._count_robot(geoms)
        self._count_held(geoms)

    def _count_robot(self, geoms: NDArray[np.int32]) -> None:
        """Counts the scene bodies the robot touches in contacts ``geoms`` (shape (n, 2))."""
        robot, scene = self._robot_geom[geoms], self._scene_geom[geoms]
        first, second = robot[:, 0] & scene[:, 1], robot[:, 1] & scene[:, 0]
        if not (first.any() or second.any()):  # most ticks
            return
        m = self._model
        hit = np.concatenate([m.geom_bodyid[geoms[first, 1]], m.geom_bodyid[geoms[second, 0]]])
        self._count(self.collisions, hit)

    def _count_held(self, geoms: NDArray[np.int32]) -> None:
        """Counts the scene bodies the object touches in contacts ``geoms`` while a gripper holds it."""
        held = self._held_geom[geoms]
        one = held[:, 0] ^ held[:, 1]
        if not one.any():
            return
        other = np.where(held[one, 0], geoms[one, 1], geoms[one, 0])
        struck = other[self._struck_geom[other]]
        if len(struck) == 0 or not self._gripper_geom[other].any():  # most ticks: not both
            return
        self._count(self.object_contacts, self._model.geom_bodyid[struck])

    def _count(self, counter: Counter[str], bodies: NDArray[np.int32]) -> None:
        """Adds one to each of ``bodies``' names in ``counter`` (once per body)."""
        for body in np.unique(bodies).tolist():
            name = self._names.get(body)
            if name is None:
                name = mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
                self._names[body] = name
            counter[name] += 1

    def object_struck(self, set_on: str | None = None) -> tuple[str, ...]:
        """The scene bodies the object touched while held, but ``set_on`` (the surface it was set down on).

        Args:
            set_on: The true surface the object was set down on (None: none is left out).

        Returns:
            Their names, sorted (the floor is ``world``).
        """
        return tuple(sorted(name for name in self.object_contacts if name != set_on))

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
