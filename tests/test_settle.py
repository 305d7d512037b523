"""The pose-window settle rule."""

from __future__ import annotations

import math
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from placebench.constants import SETTLE, SettleTolerance
from placebench.robot.model import load_scene_spec
from placebench.sim.mjcf import compile_spec
from placebench.sim.settle import SettleMonitor, wait_until_settled
from placebench.sim.simulation import Simulation


def _quat_z(angle: float) -> np.ndarray:
    return np.array([[math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]])


def _feed(monitor: SettleMonitor, speed: float, omega: float, duration: float, dt: float) -> None:
    t = 0.0
    while t <= duration + 1e-12:
        monitor.record(
            SimpleNamespace(
                time=t,
                xpos=np.array([[speed * t, 0.0, 0.0]]),
                xquat=_quat_z(omega * t),
            )
        )
        t += dt


def test_angular_jitter_of_a_resting_object_counts_as_settled() -> None:
    # 0.03 rad/s never passes a 1e-2 rad/s speed threshold, but turns only 0.34 deg in 0.2 s.
    monitor = SettleMonitor([0])
    _feed(monitor, speed=0.0, omega=0.03, duration=1.0, dt=0.01)
    assert monitor.settled()


def test_slow_sliding_is_not_settled() -> None:
    monitor = SettleMonitor([0])
    _feed(monitor, speed=0.01, omega=0.0, duration=1.0, dt=0.01)  # 2 mm per window
    assert not monitor.settled()


def test_window_must_be_covered() -> None:
    monitor = SettleMonitor([0])
    _feed(monitor, speed=0.0, omega=0.0, duration=0.1, dt=0.01)
    assert not monitor.settled()


@settings(max_examples=60, deadline=None)
@given(
    speed=st.floats(0.0, 0.02),
    omega=st.floats(0.0, 0.2),
)
def test_rule_matches_its_definition(speed: float, omega: float) -> None:
    tol = SETTLE
    monitor = SettleMonitor([0], tol)
    _feed(monitor, speed=speed, omega=omega, duration=0.6, dt=0.01)
    moved = speed * tol.window
    turned = omega * tol.window
    margin = 1.06  # the window holds samples a little longer than `window`
    if moved * margin < tol.max_translation and turned * margin < tol.max_rotation:
        assert monitor.settled()
    if moved > tol.max_translation or turned > tol.max_rotation:
        assert not monitor.settled()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), bodies=st.integers(1, 4), samples=st.integers(1, 30))
def test_motion_is_the_largest_change_of_any_sample_bit_for_bit(seed: int, bodies: int, samples: int) -> None:
    """The vectorized window against its definition, one sample at a time (identical floats)."""
    rng = np.random.default_rng(seed)
    monitor = SettleMonitor(list(range(bodies)), SettleTolerance(window=10.0))
    poses = []
    for i in range(samples):
        xpos = rng.normal(scale=0.01, size=(bodies, 3))
        xquat = rng.normal(size=(bodies, 4))
        xquat /= np.linalg.norm(xquat, axis=1, keepdims=True)
        poses.append((xpos, xquat))
        monitor.record(SimpleNamespace(time=0.01 * i, xpos=xpos, xquat=xquat))
    p_last, q_last = poses[-1]
    max_t = max(float(np.max(np.linalg.norm(p - p_last, axis=1))) for p, _ in poses)
    dots = [np.clip(np.abs(np.sum(q * q_last, axis=1)), 0.0, 1.0) for _, q in poses]
    max_r = max(float(np.max(2.0 * np.arccos(d))) for d in dots)
    assert monitor.motion() == (max_t, max_r)


def _drop_box_scene(height: float) -> Simulation:
    spec = load_scene_spec()
    body = spec.worldbody.add_body(name="box", pos=[2.0, 0.0, height])
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.03, 0.04, 0.05], mass=0.2)
    sim = Simulation(compile_spec(spec))
    sim.reset("home")
    return sim


def test_a_dropped_box_settles_on_the_floor() -> None:
    sim = _drop_box_scene(0.3)
    result = wait_until_settled(sim, ["box"])
    assert result.settled
    assert result.elapsed < SETTLE.timeout
    assert result.max_translation < SETTLE.max_translation
    assert sim.data.xpos[sim.model.body("box").id][2] == pytest.approx(0.05, abs=2e-3)


def test_a_falling_box_is_not_settled_within_a_short_timeout() -> None:
    sim = _drop_box_scene(2.0)
    result = wait_until_settled(sim, ["box"], SettleTolerance(timeout=0.3))
    assert not result.settled
