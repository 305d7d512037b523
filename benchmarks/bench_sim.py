"""Real-time factor of the PR2 scene under the placebench wrapper vs raw ``mj_step``.

Scene: the PR2 at ``home``, a table 1.2 m ahead and ten resting objects on it (boxes and cylinders).
The wrapper run steps through :class:`placebench.sim.Simulation` with every driver controller active
and both arms following (holding) trajectories; the peer run steps the same model from the same state
with one ``mujoco.mj_step(model, data, nstep=N)`` call (no Python per step). Both run in this
process, on one core. Times are CPU seconds of this process (``time.process_time``), which a busy
neighbour on the machine disturbs less than wall time. Prints one JSON line as its last line.

The scene enables MuJoCo's sleeping of resting bodies (scene.xml); the figures with sleeping
switched off are reported beside, prefixed ``no_sleep_``.

Usage: python benchmarks/bench_sim.py [--seconds 10] [--repeats 15]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import mujoco
import numpy as np

from placebench.robot.driver import RobotDriver
from placebench.robot.model import load_scene_spec
from placebench.robot.trajectory import JointTrajectory
from placebench.sim.mjcf import compile_spec
from placebench.sim.settle import wait_until_settled
from placebench.sim.simulation import Simulation


def build_scene() -> tuple[mujoco.MjModel, list[str]]:
    spec = load_scene_spec()
    table = spec.worldbody.add_body(name="table", pos=[1.3, 0.0, 0.0])
    table.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.4, 0.6, 0.02], pos=[0, 0, 0.73])
    for sx in (-1, 1):
        for sy in (-1, 1):
            table.add_geom(
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.02, 0.02, 0.355],
                pos=[sx * 0.36, sy * 0.56, 0.355],
            )
    names = []
    rng = np.random.default_rng(7)
    for i in range(10):
        x = 1.3 + (-0.25 + 0.25 * (i % 3))
        y = -0.45 + 0.3 * (i // 3) if i < 9 else 0.45
        x = 1.3 if i == 9 else x
        body = spec.worldbody.add_body(name=f"obj{i}", pos=[x, y, 0.9])
        body.add_freejoint()
        if i % 2 == 0:
            half = rng.uniform(0.02, 0.05, size=3)
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=half, mass=0.3)
        else:
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.035, 0.05], mass=0.3)
        names.append(f"obj{i}")
    return compile_spec(spec), names


def measure(seconds: float, repeats: int, sleep: bool) -> dict[str, float]:
    """Best-of-``repeats`` wall times of the wrapper and of raw stepping, in seconds."""
    model, objects = build_scene()
    if not sleep:
        model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    sim = Simulation(model)
    sim.reset("home")
    driver = RobotDriver(sim)
    settle = wait_until_settled(sim, objects, timeout=5.0)
    state_size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION)
    start_state = np.empty(state_size)
    mujoco.mj_getState(model, sim.data, start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
    n_ticks = round(seconds / sim.control_period)
    n_steps = n_ticks * sim.substeps

    def restore() -> None:
        mujoco.mj_setState(model, sim.data, start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(model, sim.data)

    wrapper_times, raw_times = [], []
    for _ in range(repeats):
        restore()
        for side in ("left", "right"):
            arm = driver.arm(side)
            q0 = arm.joint_positions()
            # Holding trajectory: the controllers do all their work while the physics stays
            # identical to the raw run's, so the ratio measures the wrapper alone.
            wps = np.array([q0, q0, q0])
            arm.follow(JointTrajectory(np.linspace(0, seconds, 3), wps), wait=False)
        t = time.process_time()
        sim.step(n_ticks)
        wrapper_times.append(time.process_time() - t)

        restore()
        t = time.process_time()
        mujoco.mj_step(model, sim.data, nstep=n_steps)
        raw_times.append(time.process_time() - t)

    return {
        "wrapper": min(wrapper_times),
        "raw": min(raw_times),
        "steps": n_steps,
        "bodies": model.nbody,
        "geoms": model.ngeom,
        "settled": float(settle.settled),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=15, help="interleaved runs of each; the best is kept")
    args = parser.parse_args()
    on = measure(args.seconds, args.repeats, sleep=True)
    off = measure(args.seconds, args.repeats, sleep=False)
    result = {
        "benchmark": "sim",
        "simulated_seconds": args.seconds,
        "physics_steps": int(on["steps"]),
        "bodies": int(on["bodies"]),
        "geoms": int(on["geoms"]),
        "objects_settled": bool(on["settled"]),
        "wrapper_cpu_s": round(on["wrapper"], 4),
        "raw_cpu_s": round(on["raw"], 4),
        "wrapper_real_time_factor": round(args.seconds / on["wrapper"], 2),
        "raw_real_time_factor": round(args.seconds / on["raw"], 2),
        "overhead_ratio_vs_raw_mj_step": round(on["wrapper"] / on["raw"], 3),
        "no_sleep_wrapper_real_time_factor": round(args.seconds / off["wrapper"], 2),
        "no_sleep_raw_real_time_factor": round(args.seconds / off["raw"], 2),
        "no_sleep_overhead_ratio_vs_raw_mj_step": round(off["wrapper"] / off["raw"], 3),
        "goal_overhead_ratio_max": 1.2,
        "goal_real_time_factor_min": 20.0,
        "mujoco": mujoco.__version__,
        "python": platform.python_version(),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
