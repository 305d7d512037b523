"""A PR2 parallel gripper: open, close with a force, report gap and contact."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import mujoco

from placebench.constants import DRIVER, DriverTolerance
from placebench.exceptions import DriverError
from placebench.robot.grasp import GraspMode, grasp_weld_name, set_weld_to_current
from placebench.robot.limits import GRIPPER_COMMAND_RATE, GRIPPER_GAP_RANGE
from placebench.robot.names import ArmNames, Side
from placebench.sim.controller import Controller
from placebench.sim.mjcf import element_id
from placebench.sim.simulation import Simulation

#: Default squeeze force of :meth:`Gripper.close`, in newtons.
DEFAULT_GRIP_FORCE = 60.0
#: Largest squeeze force the model's actuator allows, in newtons.
MAX_GRIP_FORCE = 100.0


@dataclass(frozen=True)
class GripperState:
    """What the gripper reports about itself.

    Attributes:
        gap: Distance between the finger-tip pads, in metres.
        pad_forces: Normal force on the (left, right) finger pad, in newtons.
        in_contact: Whether both pads touch something.
        holding_weld: Whether an assisted-grasp weld is active (always False in physical mode).
    """

    gap: float
    pad_forces: tuple[float, float]
    in_contact: bool
    holding_weld: bool


class _GripMode(Enum):
    POSITION = "position"
    FORCE = "force"


class GripperController(Controller):
    """Position control of the finger gap, or a constant squeeze force when closing.

    In position mode the commanded gap moves toward the target at
    :data:`~placebench.robot.limits.GRIPPER_COMMAND_RATE`, from the gap the fingers had when
    the target was set. A step to the target would let the model's servo (kp 3000 on the gap
    tendon, finger damping 20) overshoot by about a quarter of the step: opening 4 cm to let go,
    each finger swung 9 mm past its target (`full` trial 99: into the table under the object).
    """

    def __init__(self, model: mujoco.MjModel, names: ArmNames) -> None:
        self.actuator = element_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, names.gripper_actuator)
        self.tendon = element_id(model, mujoco.mjtObj.mjOBJ_TENDON, names.gripper_tendon)
        self.kp = float(model.actuator_gainprm[self.actuator, 0])
        self.mode = _GripMode.POSITION
        self.target_gap: float | None = None
        self.command: float | None = None  # the ramped gap command (None: start from the gap)
        self.force = 0.0

    def update(self, sim: Simulation) -> None:
        """Writes the gripper actuator command."""
        d = sim.data
        if self.mode is _GripMode.FORCE:
            gap = float(d.ten_length[self.tendon])
            d.ctrl[self.actuator] = gap - self.force / self.kp
        elif self.target_gap is not None:
            if self.command is None:
                self.command = float(d.ten_length[self.tendon])
            step = GRIPPER_COMMAND_RATE * sim.control_period
            self.command += min(max(self.target_gap - self.command, -step), step)
            d.ctrl[self.actuator] = self.command


class Gripper:
    """One gripper part of the driver.

    Args:
        sim: The simulation.
        side: Which gripper.
        mode: How a closed gripper holds objects.
        tolerance: Convergence and contact thresholds.
    """

    def __init__(
        self,
        sim: Simulation,
        side: Side,
        mode: GraspMode = GraspMode.PHYSICAL,
        tolerance: DriverTolerance = DRIVER,
    ) -> None:
        self._sim = sim
        self._tol = tolerance
        self.side = side
        self.mode = mode
        self.names = ArmNames.of(side)
        m = sim.model
        self.controller = GripperController(m, self.names)
        self._pads = tuple(element_id(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in self.names.pad_geoms)
        sensors = [element_id(m, mujoco.mjtObj.mjOBJ_SENSOR, s) for s in self.names.touch_sensors]
        self._touch_adr = tuple(int(m.sensor_adr[s]) for s in sensors)
        self._weld: int | None = None
        #: Simulated time of the last :meth:`open` command (None: never opened).
        self.last_open_time: float | None = None
        sim.add_controller(self.controller)

    def gap(self) -> float:
        """Current distance between the finger-tip pads, in metres."""
        return float(self._sim.data.ten_length[self.controller.tendon])

    def pad_forces(self) -> tuple[float, float]:
        """Normal forces on the (left, right) pads from the touch sensors, in newtons."""
        d = self._sim.data
        return float(d.sensordata[self._touch_adr[0]]), float(d.sensordata[self._touch_adr[1]])

    def state(self) -> GripperState:
        """The gripper's current state."""
        forces = self.pad_forces()
        contact = min(forces) > self._tol.contact_force
        return GripperState(self.gap(), forces, contact, self._weld is not None)

    def open(
        self, gap: float = GRIPPER_GAP_RANGE[1], timeout: float = 2.0, wait: bool = True
    ) -> GripperState:
        """Opens the fingers to ``gap`` (releasing any assisted-grasp weld first).

        Raises:
            DriverError: If ``gap`` is outside 0-0.09 m.
        """
        lo, hi = GRIPPER_GAP_RANGE
        if not lo <= gap <= hi:
            raise DriverError(f"gripper gap {gap} m is outside [{lo}, {hi}] m")
        self._release_weld()
        self.last_open_time = self._sim.time
        self.controller.mode = _GripMode.POSITION
        self.controller.target_gap = gap
        self.controller.command = None
        if wait:
            self._sim.run_until(lambda: abs(self.gap() - gap) < self._tol.gripper_gap, timeout)
        return self.state()

    def close(
        self, force: float = DEFAULT_GRIP_FORCE, timeout: float = 2.0, wait: bool = True
    ) -> GripperState:
        """Closes the fingers until they stop, squeezing with ``force``.

        In assisted mode, when both pads end up touching the same body for which the scene has an
        assisted-grasp weld, the weld is switched on at the current relative pose.

        Args:
            force: Squeeze force, in newtons, in (0, 100].
            timeout: Simulated seconds allowed for the fingers to stop.
            wait: If False, starts closing and returns at once.

        Raises:
            DriverError: If the force is out of range.
        """
        if not 0.0 < force <= MAX_GRIP_FORCE:
            raise DriverError(f"grip force {force} N must be in (0, {MAX_GRIP_FORCE}] N")
        self.controller.mode = _GripMode.FORCE
        self.controller.force = force
        if not wait:
            return self.state()
        history: list[float] = []

        def stopped() -> bool:
            history.append(self.gap())
            if len(history) < 10:
                return False
            return max(history[-10:]) - min(history[-10:]) < 2e-4

        self._sim.run_until(stopped, timeout)
        if self.mode is GraspMode.ASSISTED:
            self._attach_weld()
        return self.state()

    def touched_bodies(self) -> set[int]:
        """Ids of the bodies touching both finger pads (simulator-side; not for the pipeline)."""
        d = self._sim.data
        m = self._sim.model
        touching: list[set[int]] = [set(), set()]
        for c in d.contact[: d.ncon]:
            for i, pad in enumerate(self._pads):
                if c.geom1 == pad:
                    touching[i].add(int(m.geom_bodyid[c.geom2]))
                elif c.geom2 == pad:
                    touching[i].add(int(m.geom_bodyid[c.geom1]))
        return touching[0] & touching[1]

    def _attach_weld(self) -> None:
        m, d = self._sim.model, self._sim.data
        for body in sorted(self.touched_bodies()):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or ""
            eq = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, grasp_weld_name(self.side, name))
            if eq >= 0:
                set_weld_to_current(m, d, eq)
                d.eq_active[eq] = 1
                self._weld = int(eq)
                return

    def _release_weld(self) -> None:
        if self._weld is not None:
            self._sim.data.eq_active[self._weld] = 0
            self._weld = None


def assert_gap_fits(width: float) -> None:
    """Raises :class:`DriverError` if an object ``width`` (m) cannot fit between the pads."""
    lo, hi = GRIPPER_GAP_RANGE
    if not lo < width < hi:
        raise DriverError(f"object width {width} m does not fit the gripper's gap range ({lo}, {hi})")


def preload_fingers(sim: Simulation, side: Side, gap: float) -> None:
    """Sets the fingers of ``side`` to ``gap`` directly in the state (scene set-up only).

    Used to start a trial with an object already between the fingers.
    """
    assert_gap_fits(gap)
    names = ArmNames.of(side)
    for j in names.finger_joints:
        jid = element_id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, j)
        sim.data.qpos[sim.model.jnt_qposadr[jid]] = gap / 2.0
    act = element_id(sim.model, mujoco.mjtObj.mjOBJ_ACTUATOR, names.gripper_actuator)
    sim.data.ctrl[act] = gap
    mujoco.mj_forward(sim.model, sim.data)
