"""The self-filter: remove points on the robot's own body (as MoveIt's self-filter does).

The robot knows its own model and joint states, nothing else: :class:`RobotSelfModel` compiles the
robot-only MJCF (``pr2.xml``), sets its joints from :class:`~placebench.robot.sensors.JointStates`
and computes where each collision primitive is. Points closer than ``padding`` to any of them are
removed (signed distances of boxes, spheres, capsules and cylinders, vectorized).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.point_select import inside_box, within_ball
from placebench.robot.model import pr2_xml
from placebench.robot.sensors import JointStates
from placebench.sim.mjcf import compile_spec

#: The thesis's best self-filter padding, metres.
DEFAULT_PADDING = 0.009
#: Geom group of the robot's collision geoms.
ROBOT_COLLISION_GROUP = 3
#: How far beyond a geom's bounding sphere :meth:`RobotSelfModel.signed_distance` measures, metres
#: (points farther away get inf for that geom).
SIGNED_DISTANCE_REACH = 0.05


class RobotSelfModel:
    """The robot's own kinematic model, driven by its joint states."""

    def __init__(self) -> None:
        self.model = compile_spec(mujoco.MjSpec.from_file(str(pr2_xml())))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._qadr = {m.joint(j).name: int(m.jnt_qposadr[j]) for j in range(m.njnt)}
        self.geoms = np.array(
            [g for g in range(m.ngeom) if m.geom_group[g] == ROBOT_COLLISION_GROUP], dtype=int
        )

    def update(self, states: JointStates) -> None:
        """Sets the joints from joint states and recomputes the kinematics."""
        for name, q in zip(states.names, states.positions, strict=True):
            adr = self._qadr.get(name)
            if adr is not None:
                self.data.qpos[adr] = q
        mujoco.mj_kinematics(self.model, self.data)

    def arm_positions(self, joints: tuple[str, ...]) -> NDArray[np.float64]:
        """The model's current positions of ``joints``, shape (len(joints),)."""
        return np.array([self.data.qpos[self._qadr[j]] for j in joints])

    def set_arm(self, joints: tuple[str, ...], q: ArrayLike) -> None:
        """Sets ``joints`` to ``q`` (the rest as they are) and recomputes the kinematics."""
        for name, value in zip(joints, np.asarray(q, dtype=float), strict=True):
            self.data.qpos[self._qadr[name]] = value
        mujoco.mj_kinematics(self.model, self.data)

    def site_frame(self, site: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A site's world position (3,) and rotation matrix (9,) at the current joints."""
        i = self.model.site(site).id
        return self.data.site_xpos[i].copy(), self.data.site_xmat[i].copy()

    def geom_positions(self, geoms: ArrayLike) -> NDArray[np.float64]:
        """World positions of the robot's own geoms ``geoms`` at the current joints, shape (G, 3)."""
        return self.data.geom_xpos[np.asarray(geoms, dtype=int)].copy()

    def _candidates(
        self, points: NDArray[np.float64], used: NDArray[np.int_], reach: float
    ) -> NDArray[np.int_]:
        """Indices of the points inside the box around every used geom's sphere grown by ``reach``."""
        m, d = self.model, self.data
        grown = m.geom_rbound[used][:, None] + reach
        lo = (d.geom_xpos[used] - grown).min(axis=0)
        hi = (d.geom_xpos[used] + grown).max(axis=0)
        return inside_box(points, lo, hi)

    def _near(self, points: NDArray[np.float64], g: int, reach: float) -> NDArray[np.int_]:
        """Indices of the points within geom ``g``'s bounding sphere grown by ``reach``."""
        return within_ball(points, self.data.geom_xpos[g], float(self.model.geom_rbound[g]) + reach)

    def _distance(self, points: NDArray[np.float64], g: int) -> NDArray[np.float64]:
        """Signed distance of each point to geom ``g``, shape (N,), metres (negative inside)."""
        m, d = self.model, self.data
        local = (points - d.geom_xpos[g]) @ d.geom_xmat[g].reshape(3, 3)
        size = m.geom_size[g]
        kind = m.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            q = np.abs(local) - size
            return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            return np.linalg.norm(local, axis=1) - size[0]
        if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            z = np.clip(local[:, 2], -size[1], size[1])
            return np.linalg.norm(local - np.stack([0 * z, 0 * z, z], 1), axis=1) - size[0]
        if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            radial = np.hypot(local[:, 0], local[:, 1]) - size[0]
            axial = np.abs(local[:, 2]) - size[1]
            outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
            return outside + np.minimum(np.maximum(radial, axial), 0.0)
        return np.linalg.norm(local, axis=1) - float(m.geom_rbound[g])  # any other shape: its sphere

    def signed_distance(self, points: ArrayLike, geoms: ArrayLike | None = None) -> NDArray[np.float64]:
        """Smallest signed distance of each point to the robot's collision geometry, metres.

        Args:
            points: World points, shape (N, 3).
            geoms: The collision geoms to measure against; all of them if None.

        Returns:
            Distances, shape (N,): negative inside a geom; inf farther than
            :data:`SIGNED_DISTANCE_REACH` beyond every geom's bounding sphere.
        """
        all_pts = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.full(len(all_pts), np.inf)
        used = self.geoms if geoms is None else np.asarray(geoms, dtype=int)
        if used.size == 0:
            return out
        # Only points inside the box around every geom's bounding sphere can be near the robot.
        candidates = self._candidates(all_pts, used, SIGNED_DISTANCE_REACH)
        pts = all_pts[candidates]
        best = np.full(len(pts), np.inf)
        for g in used:
            near = self._near(pts, int(g), SIGNED_DISTANCE_REACH)
            if near.size:
                best[near] = np.minimum(best[near], self._distance(pts[near], int(g)))
        out[candidates] = best
        return out

    def within(self, points: ArrayLike, padding: float) -> NDArray[np.bool_]:
        """Which points lie closer than ``padding`` to the robot's collision geometry.

        The same verdict as ``signed_distance(points) < padding``, at a fraction of the cost: a
        geom measures only the points inside its bounding sphere grown by ``padding`` (plus 1 um,
        so that no rounding at the sphere can flip a verdict), and a point found within one geom
        is not measured against the rest.

        Args:
            points: World points, shape (N, 3).
            padding: Distance from the robot's surface, metres (>= 0).

        Returns:
            Shape (N,).
        """
        all_pts = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.zeros(len(all_pts), dtype=bool)
        if self.geoms.size == 0:
            return out
        reach = padding + 1e-6
        open_ = self._candidates(all_pts, self.geoms, reach)  # points not yet found within
        if open_.size == 0:
            return out
        # Geoms nearest the points first: they settle most points, which the rest then skip.
        centre = all_pts[open_].mean(axis=0)
        order = np.argsort(np.linalg.norm(self.data.geom_xpos[self.geoms] - centre, axis=1), kind="stable")
        for g in self.geoms[order]:
            if open_.size == 0:
                break
            near = self._near(all_pts[open_], int(g), reach)
            if near.size == 0:
                continue
            hit = near[self._distance(all_pts[open_[near]], int(g)) < padding]
            out[open_[hit]] = True
            open_ = np.delete(open_, hit)
        return out


def self_filter_mask(
    robot: RobotSelfModel, points: ArrayLike, padding: float = DEFAULT_PADDING
) -> NDArray[np.bool_]:
    """Which points are not on the robot (kept = True), for a robot model already updated."""
    return ~robot.within(points, padding)
