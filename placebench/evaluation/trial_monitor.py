"""The judge's eyes during a trial: robot-scene contacts and the held object's pose history.

A :class:`TrialMonitor` runs as a controller that writes nothing: at every control tick it records
which scene bodies the robot touches (the floor under the base excepted, the held object excepted)
and the held object's pose. It reads ground truth and belongs to the judge only.
"""

from __future__ import annotations

from collections import Counter

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.robot.names import BASE_BODY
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
        self._names: dict[int, str] = {}
        self.collisions: Counter[str] = Counter()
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
        robot, scene = self._robot_geom[geoms], self._scene_geom[geoms]
        first, second = robot[:, 0] & scene[:, 1], robot[:, 1] & scene[:, 0]
        if not (first.any() or second.any()):  # most ticks
            return
        m = self._model
        hit = np.concatenate([m.geom_bodyid[geoms[first, 1]], m.geom_bodyid[geoms[second, 0]]])
        for body in np.unique(hit).tolist():
            name = self._names.get(body)
            if name is None:
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
                self._names[body] = name
            self.collisions[name] += 1

    def poses_between(
        self, t0: float, t1: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The held object's recorded (times (N,), positions (N, 3), quaternions (N, 4)) in [t0, t1]."""
        t = np.asarray(self._times)
        sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        if not np.any(sel):
            return np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4))
        return t[sel], np.asarray(self._pos)[sel], np.asarray(self._quat)[sel]
