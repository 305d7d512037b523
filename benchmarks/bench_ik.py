"""mink IK of the PR2 arm: success on reachable targets and time per query.

Targets are forward kinematics of random collision-free configurations (so they are reachable),
each solved from a fixed mid-range seed with restarts. Goal: >= 99 % success, median <= 5 ms.
The peer is scipy's bounded least squares on the same forward kinematics (the method of the
scan's view poses), run on the same targets in the same process.

Usage: python benchmarks/bench_ik.py [--targets 500] [--seed 0]
Prints one JSON line as its last line.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from scipy.optimize import least_squares

from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.robot.driver import RobotDriver
from placebench.robot.model import load_scene_model
from placebench.robot.names import Side
from placebench.sim.simulation import Simulation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sim = Simulation(load_scene_model())
    sim.reset("home")
    world = PlanningWorld(RobotDriver(sim).sensors.joint_states(), Side.RIGHT)
    ik = ArmIK(world)
    rng = np.random.default_rng(args.seed)
    seed = 0.5 * (world.lower + world.upper)
    times, ok, peer_times, peer_ok = [], 0, [], 0
    n = 0
    while n < args.targets:
        q = rng.uniform(world.lower, world.upper)
        if world.in_collision(q):
            continue
        n += 1
        target = world.tool_pose(q)
        t = time.perf_counter()
        result = ik.solve(target, seed, rng)
        times.append(time.perf_counter() - t)
        ok += int(result.success)

        def residual(x: np.ndarray, tp=target) -> np.ndarray:
            p = world.tool_pose(x)
            return np.concatenate([p.position - tp.position, 0.3 * (p.rotation - tp.rotation).reshape(-1)])

        t = time.perf_counter()
        sol = least_squares(residual, seed, bounds=(world.lower, world.upper), xtol=1e-10, ftol=1e-10)
        peer_times.append(time.perf_counter() - t)
        reached = world.tool_pose(sol.x)
        peer_ok += int(np.linalg.norm(reached.position - target.position) < 1e-3)
    result = {
        "benchmark": "ik",
        "targets": n,
        "mink_success_rate": ok / n,
        "mink_median_ms": round(float(np.median(times)) * 1000, 3),
        "mink_p95_ms": round(float(np.percentile(times, 95)) * 1000, 3),
        "scipy_least_squares_success_rate": peer_ok / n,
        "scipy_least_squares_median_ms": round(float(np.median(peer_times)) * 1000, 3),
        "ratio_mink_vs_scipy_median_time": round(float(np.median(times) / np.median(peer_times)), 3),
        "goal": "success >= 0.99, median <= 5 ms",
        "goal_met": bool(ok / n >= 0.99 and np.median(times) <= 0.005),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
