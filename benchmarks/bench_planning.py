"""Arm planning: our RRT-Connect against OMPL's RRTConnect with the same validity checker.

Problems: PR2 right-arm motions in table scenes with clutter, generated from seeds: a table of
random height and position with 0-6 box obstacles on it (the planning world the robot would have
from its sensing), start and goal from IK of random targets above the table (both collision-free).
Both planners run on every problem, in this process, with the same PlanningWorld validity checker,
the same 5 mm edge resolution, the same 1 s limit and the same shortcutting.
Reported: success within 1 s, median and 95th-percentile planning time, path length, collision
checks per second. Goal: success >= OMPL's, median time <= 1.0x OMPL's.

Usage: python benchmarks/bench_planning.py [--problems 100] [--seed 0]
Prints one JSON line as its last line.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import BoxObstacle, PlanningWorld
from placebench.motion.rrt import PlannerConfig
from placebench.pipeline.catalog import PLANNER
from placebench.robot.driver import RobotDriver
from placebench.robot.model import load_scene_model
from placebench.robot.names import Side
from placebench.seeding import trial_rng
from placebench.sim.simulation import Simulation

DOWN = np.array([math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0])


def make_problem(states, index: int, seed: int):
    rng = trial_rng(seed, "bench-planning", index)
    height = float(rng.uniform(0.65, 0.85))
    cx = float(rng.uniform(0.75, 0.95))
    obstacles = [BoxObstacle(np.array([cx, 0.0, height - 0.02]), np.array([0.3, 0.6, 0.02]))]
    for _ in range(int(rng.integers(0, 7))):
        half = rng.uniform([0.02, 0.02, 0.04], [0.05, 0.05, 0.12])
        xy = rng.uniform([cx - 0.25, -0.5], [cx + 0.25, 0.5])
        obstacles.append(BoxObstacle(np.array([xy[0], xy[1], height + half[2]]), half))
    world = PlanningWorld(states, Side.RIGHT, obstacles)
    ik = ArmIK(world, restarts=10)
    seed_q = 0.5 * (world.lower + world.upper)
    qs = []
    for _ in range(40):
        p = rng.uniform([0.45, -0.55, height + 0.1], [0.7, 0.25, height + 0.35])
        r = ik.solve(Pose.from_arrays(p, DOWN), seed_q, rng)
        if r.success:
            qs.append(r.q)
        if len(qs) == 2:
            return world, qs[0], qs[1], rng
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sim = Simulation(load_scene_model())
    sim.reset("home")
    states = RobotDriver(sim).sensors.joint_states()
    config = PlannerConfig()
    names = ("rrt-connect", "ompl-rrtconnect")
    stats = {n: {"ok": 0, "times": [], "lengths": [], "checks": 0, "check_time": 0.0} for n in names}
    problems = 0
    index = 0
    while problems < args.problems:
        made = make_problem(states, index, args.seed)
        index += 1
        if made is None:
            continue
        world, start, goal, rng = made
        problems += 1
        for name in names:
            planner = PLANNER.get(name)(config)
            r = planner.plan(world, start, goal, np.random.default_rng(int(rng.integers(2**31))))
            s = stats[name]
            s["times"].append(r.planning_time)
            s["checks"] += r.collision_checks
            s["check_time"] += r.planning_time
            if r.success:
                s["ok"] += 1
                s["lengths"].append(r.length)
    out = {"benchmark": "planning", "problems": problems, "max_checks": config.max_checks}
    for name in names:
        s = stats[name]
        out[name] = {
            "success_rate": s["ok"] / problems,
            "median_time_ms": round(float(np.median(s["times"])) * 1000, 2),
            "p95_time_ms": round(float(np.percentile(s["times"], 95)) * 1000, 2),
            "median_path_length_rad": round(float(np.median(s["lengths"])), 3) if s["lengths"] else None,
            "collision_checks_per_s": round(s["checks"] / max(s["check_time"], 1e-9)),
        }
    ours, ompl = out["rrt-connect"], out["ompl-rrtconnect"]
    out["ratio_median_time_ours_vs_ompl"] = round(ours["median_time_ms"] / ompl["median_time_ms"], 3)
    out["goal"] = "success >= OMPL's, median time <= 1.0x OMPL's"
    out["goal_met"] = bool(
        ours["success_rate"] >= ompl["success_rate"] and ours["median_time_ms"] <= ompl["median_time_ms"]
    )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
