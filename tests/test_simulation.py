"""The simulation wrapper: fixed stepping, controllers, divergence detection."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from placebench.exceptions import ModelError, PlacebenchError, SimulationUnstableError
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation
from placebench.sim.stability import StabilityMonitor, kinetic_energy


class _Recorder(Controller):
    def __init__(self, log: list[tuple[str, float]], name: str) -> None:
        self.log = log
        self.name = name

    def update(self, sim: Simulation) -> None:
        self.log.append((self.name, sim.time))


def test_control_period_must_be_a_multiple_of_the_timestep(scene_model: mujoco.MjModel) -> None:
    with pytest.raises(ModelError, match="multiple of the physics timestep"):
        Simulation(scene_model, control_period=0.003)
    with pytest.raises(ModelError):
        Simulation(scene_model, control_period=0.0)
    assert Simulation(scene_model, control_period=0.01).substeps == 5


def test_controllers_run_once_per_tick_in_order(sim: Simulation) -> None:
    log: list[tuple[str, float]] = []
    a, b = _Recorder(log, "a"), _Recorder(log, "b")
    sim.add_controller(a)
    sim.add_controller(b)
    sim.add_controller(a)  # no duplicate
    sim.step(3)
    assert [n for n, _ in log] == ["a", "b"] * 3
    assert sim.time == pytest.approx(0.03)
    sim.remove_controller(a)
    sim.step()
    assert log[-1][0] == "b"
    assert len(log) == 7


def test_run_for_and_run_until(sim: Simulation) -> None:
    sim.run_for(0.25)
    assert sim.time == pytest.approx(0.25, abs=1e-9)
    assert not sim.run_until(lambda: False, 0.1)
    assert sim.time == pytest.approx(0.35, abs=1e-9)
    assert sim.run_until(lambda: sim.time > 0.4, 1.0)
    assert sim.time < 0.42
    with pytest.raises(PlacebenchError):
        sim.run_until(lambda: True, -1.0)


def test_nan_state_is_detected(sim: Simulation) -> None:
    sim.data.qvel[5] = np.nan
    with pytest.raises(SimulationUnstableError, match="unstable"):
        sim.step()


def test_energy_blow_up_is_detected(sim: Simulation) -> None:
    sim.data.qvel[0] = 150.0  # the 245 kg base at 150 m/s: under the speed limit, 2.7 MJ
    with pytest.raises(SimulationUnstableError, match="kinetic energy"):
        sim.step(StabilityMonitor.ENERGY_CHECK_EVERY)


def test_speed_blow_up_names_the_joint(sim: Simulation) -> None:
    dof = sim.model.jnt_dofadr[sim.model.joint("r_wrist_roll_joint").id]
    sim.data.qvel[dof] = 400.0
    with pytest.raises(SimulationUnstableError, match="r_wrist_roll_joint"):
        sim.step()


def test_mujoco_warning_is_detected(sim: Simulation) -> None:
    sim.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number += 1
    with pytest.raises(SimulationUnstableError, match="mjWARN_BADQACC"):
        sim.step()


def test_kinetic_energy_matches_mujoco(sim: Simulation) -> None:
    m = sim.model
    m.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    try:
        sim.data.qvel[0] = 0.5
        mujoco.mj_forward(m, sim.data)
        assert kinetic_energy(m, sim.data) == pytest.approx(sim.data.energy[1], rel=1e-9)
        assert kinetic_energy(m, sim.data) == pytest.approx(0.5 * 245.0 * 0.25, rel=0.02)
    finally:
        m.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_ENERGY)


def test_reset_to_unknown_keyframe_lists_valid(sim: Simulation) -> None:
    with pytest.raises(PlacebenchError, match="home"):
        sim.reset("nope")


def test_resting_bodies_sleep_and_wake_when_hit() -> None:
    from placebench.robot.model import load_scene_spec
    from placebench.sim.mjcf import compile_spec

    spec = load_scene_spec()
    box = spec.worldbody.add_body(name="box", pos=[1.0, 0.0, 0.05])
    box.add_freejoint()
    box.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05] * 3, mass=0.3)
    ball = spec.worldbody.add_body(name="ball", pos=[1.02, 0.0, 0.6])
    ball.add_freejoint()
    ball.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.03], mass=0.5)
    sim = Simulation(compile_spec(spec))
    sim.reset("home")
    bid = sim.model.body("box").id
    sim.run_for(0.2)
    assert sim.data.body_awake[bid] == 0  # asleep while the ball falls
    z_asleep = sim.data.xpos[bid][2]
    sim.run_for(0.3)  # the ball lands on it
    assert sim.data.xpos[sim.model.body("ball").id][2] < 0.2
    moved = abs(sim.data.xpos[bid][2] - z_asleep) > 1e-4 or sim.data.body_awake[bid] == 1
    assert moved
