"""The simulation core: fixed-step physics with controllers and divergence checks."""

from __future__ import annotations

import logging
from collections.abc import Callable

import mujoco

from placebench.constants import CONTROL_PERIOD, STABILITY, StabilityTolerance
from placebench.exceptions import ModelError, PlacebenchError
from placebench.sim.controller import Controller
from placebench.sim.mjcf import element_id
from placebench.sim.stability import StabilityMonitor

logger = logging.getLogger(__name__)


class Simulation:
    """Steps a MuJoCo model at a fixed timestep, running controllers at a fixed control period.

    Every control tick runs all controllers once, then ``substeps`` physics steps in one call to
    ``mj_step`` (so the Python overhead is paid once per tick, not per physics step), then checks the
    state for divergence.

    Args:
        model: The model to simulate; its ``opt.timestep`` is the physics step.
        data: Optional data to use; a fresh one is created otherwise.
        control_period: Control period in seconds; a whole multiple of the physics timestep.
        stability: Divergence thresholds.

    Raises:
        ModelError: If the control period is not a positive multiple of the timestep.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData | None = None,
        control_period: float = CONTROL_PERIOD,
        stability: StabilityTolerance = STABILITY,
    ) -> None:
        dt = float(model.opt.timestep)
        ratio = control_period / dt
        if control_period <= 0 or abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ModelError(
                f"control_period {control_period} s must be a positive multiple of the physics "
                f"timestep {dt} s"
            )
        self.model = model
        self.data = data if data is not None else mujoco.MjData(model)
        self.substeps = round(ratio)
        self.control_period = self.substeps * dt
        self._controllers: list[Controller] = []
        self._monitor = StabilityMonitor(model, stability)
        self._monitor.reset(self.data)

    @property
    def time(self) -> float:
        """Simulated time, in seconds."""
        return float(self.data.time)

    @property
    def controllers(self) -> tuple[Controller, ...]:
        """The controllers run at each tick, in order."""
        return tuple(self._controllers)

    def add_controller(self, controller: Controller) -> None:
        """Adds a controller (run after those already added)."""
        if controller not in self._controllers:
            self._controllers.append(controller)

    def remove_controller(self, controller: Controller) -> None:
        """Removes a controller if present."""
        if controller in self._controllers:
            self._controllers.remove(controller)

    def reset(self, keyframe: str | None = None) -> None:
        """Resets the state, to a named keyframe if given, and runs a forward pass.

        Raises:
            MissingElementError: If the keyframe does not exist.
        """
        if keyframe is None:
            mujoco.mj_resetData(self.model, self.data)
        else:
            key = element_id(self.model, mujoco.mjtObj.mjOBJ_KEY, keyframe)
            mujoco.mj_resetDataKeyframe(self.model, self.data, key)
        mujoco.mj_forward(self.model, self.data)
        self._monitor.reset(self.data)

    def forward(self) -> None:
        """Recomputes derived quantities (kinematics, contacts, sensors) without stepping."""
        mujoco.mj_forward(self.model, self.data)

    def step(self, ticks: int = 1) -> None:
        """Advances by ``ticks`` control periods.

        Raises:
            SimulationUnstableError: If the state diverges.
        """
        m, d = self.model, self.data
        for _ in range(ticks):
            for controller in self._controllers:
                controller.update(self)
            mujoco.mj_step(m, d, nstep=self.substeps)
            self._monitor.check(d)

    def run_for(self, duration: float) -> None:
        """Advances by ``duration`` seconds (rounded up to whole control periods)."""
        ticks = max(0, int(-(-duration // self.control_period)))
        self.step(ticks)

    def run_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Steps until ``done()`` is true or ``timeout`` seconds of simulated time have passed.

        Args:
            done: Predicate checked after each control tick.
            timeout: Limit in simulated seconds.

        Returns:
            Whether ``done()`` became true in time.
        """
        if timeout < 0:
            raise PlacebenchError(f"timeout must be >= 0 s, got {timeout}")
        end = self.time + timeout
        if done():
            return True
        while self.time < end - 1e-9:
            self.step()
            if done():
                return True
        return False
