"""Joint-space motion planning: the ``planner`` plug-in point and our RRT-Connect.

RRT-Connect (Kuffner and LaValle 2000): two trees, from the start and from the goal, each extending
toward random samples (or, with ``goal_bias``, toward the other tree's root) and then trying to
connect to the other tree greedily. Every edge is checked at ``resolution`` (the largest joint step
between checks). The path is then shortcut (random pairs joined by a straight segment when it is
free), smoothed (intermediate waypoints dropped greedily) and checked once more segment by segment.
Every random choice comes from the caller's generator, so a plan is deterministic for a seed.
"""

from __future__ import annotations

import abc
import time
from dataclasses import dataclass
from enum import Enum
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.motion.planning_world import PlanningWorld, joint_step_for


class PlanFailure(Enum):
    """Why planning failed."""

    START_IN_COLLISION = "start_in_collision"
    GOAL_IN_COLLISION = "goal_in_collision"
    #: The collision-check budget ran out (the deterministic limit).
    CHECK_LIMIT = "check_limit"
    ITERATION_LIMIT = "iteration_limit"
    #: The wall-clock safety net fired (the machine was far slower than expected): never a
    #: silent ``plan_failed``, the trial reports ``wall_timeout``.
    WALL_TIMEOUT = "wall_timeout"


@dataclass(frozen=True)
class PlanResult:
    """Outcome of a planning query.

    Attributes:
        success: Whether a collision-free path was found.
        path: Waypoints from start to goal, shape (N, 7) (empty on failure).
        planning_time: Wall seconds.
        iterations: Planner iterations.
        collision_checks: Validity checks made.
        failure: Why it failed (None on success).
    """

    success: bool
    path: NDArray[np.float64]
    planning_time: float
    iterations: int
    collision_checks: int
    failure: PlanFailure | None

    @property
    def length(self) -> float:
        """Joint-space path length (sum of Euclidean segment lengths), radians."""
        if len(self.path) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())


@dataclass(frozen=True)
class PlannerConfig:
    """Planner settings.

    Attributes:
        resolution: Largest joint step between collision checks along an edge, radians
            (default: 5 mm of arm motion).
        max_step: Longest tree extension, radians.
        goal_bias: Probability of extending toward the other tree's root instead of a sample.
        max_checks: Budget of collision checks per query: the limit that decides an outcome, the
            same on any machine and under any load (about 1 s of checking on an idle core).
        max_iterations: Iteration limit.
        wall_limit: Wall-clock safety net, seconds: a query still running then ends with
            ``wall_timeout`` (reported as its own reason, never as a planning failure).
        shortcut_iterations: Random shortcut attempts.
    """

    resolution: float = joint_step_for(0.005)
    max_step: float = 0.35
    goal_bias: float = 0.05
    max_checks: int = 20000
    max_iterations: int = 20000
    wall_limit: float = 60.0
    shortcut_iterations: int = 60


class Planner(abc.ABC):
    """Plug-in point ``planner``: a collision-free joint path between two configurations."""

    name: ClassVar[str] = ""

    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.config = config or PlannerConfig()

    @abc.abstractmethod
    def plan(
        self, world: PlanningWorld, start: ArrayLike, goal: ArrayLike, rng: np.random.Generator
    ) -> PlanResult:
        """Plans from ``start`` to ``goal`` (shape (7,)) in ``world``."""


def endpoint_failure(
    world: PlanningWorld, start: NDArray[np.float64], goal: NDArray[np.float64]
) -> PlanFailure | None:
    """The failure to report when the start or the goal is itself in collision, else None."""
    if world.in_collision(start):
        return PlanFailure.START_IN_COLLISION
    if world.in_collision(goal):
        return PlanFailure.GOAL_IN_COLLISION
    return None


class _Tree:
    def __init__(self, root: NDArray[np.float64], capacity: int = 4096) -> None:
        self.nodes = np.empty((capacity, len(root)))
        self.parents = np.empty(capacity, dtype=int)
        self.nodes[0] = root
        self.parents[0] = -1
        self.size = 1

    def add(self, q: NDArray[np.float64], parent: int) -> int:
        if self.size == len(self.nodes):
            self.nodes = np.vstack([self.nodes, np.empty_like(self.nodes)])
            self.parents = np.concatenate([self.parents, np.empty_like(self.parents)])
        self.nodes[self.size] = q
        self.parents[self.size] = parent
        self.size += 1
        return self.size - 1

    def nearest(self, q: NDArray[np.float64]) -> int:
        d = self.nodes[: self.size] - q
        return int(np.argmin(np.einsum("ij,ij->i", d, d)))

    def branch(self, index: int) -> list[NDArray[np.float64]]:
        out = []
        while index >= 0:
            out.append(self.nodes[index].copy())
            index = int(self.parents[index])
        return out


def shortcut(
    world: PlanningWorld,
    path: NDArray[np.float64],
    rng: np.random.Generator,
    iterations: int,
    resolution: float,
) -> NDArray[np.float64]:
    """Random shortcutting, then greedy waypoint removal (smoothing)."""
    pts = [p for p in path]
    for _ in range(iterations):
        if len(pts) < 3:
            break
        i, j = sorted(rng.choice(len(pts), size=2, replace=False))
        if j - i < 2:
            continue
        if world.segment_free(pts[i], pts[j], resolution):
            pts = pts[: i + 1] + pts[j:]
    out = [pts[0]]
    k = 0
    while k < len(pts) - 1:
        j = len(pts) - 1
        while j > k + 1 and not world.segment_free(pts[k], pts[j], resolution):
            j -= 1
        out.append(pts[j])
        k = j
    return np.array(out)


class RRTConnect(Planner):
    """Bidirectional RRT-Connect in joint space."""

    name = "rrt-connect"

    def plan(
        self, world: PlanningWorld, start: ArrayLike, goal: ArrayLike, rng: np.random.Generator
    ) -> PlanResult:
        """Plans a path (see the module docstring)."""
        cfg = self.config
        t0 = time.perf_counter()
        checks0 = world.checks
        qs, qg = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)

        def result(ok: bool, path: NDArray[np.float64], it: int, failure: PlanFailure | None) -> PlanResult:
            return PlanResult(ok, path, time.perf_counter() - t0, it, world.checks - checks0, failure)

        empty = np.zeros((0, len(qs)))
        bad_end = endpoint_failure(world, qs, qg)
        if bad_end is not None:
            return result(False, empty, 0, bad_end)
        if world.segment_free(qs, qg, cfg.resolution):
            return result(True, np.stack([qs, qg]), 0, None)
        trees = (_Tree(qs), _Tree(qg))
        lo, hi = world.lower, world.upper

        def extend(tree: _Tree, target: NDArray[np.float64]) -> tuple[int, bool]:
            """One step toward target: (new node index or -1, reached)."""
            near = tree.nearest(target)
            q_near = tree.nodes[near]
            delta = target - q_near
            dist = float(np.linalg.norm(delta))
            reached = dist <= cfg.max_step
            q_new = target if reached else q_near + delta * (cfg.max_step / dist)
            if not world.segment_free(q_near, q_new, cfg.resolution):
                return -1, False
            return tree.add(q_new, near), reached

        for it in range(1, cfg.max_iterations + 1):
            if world.checks - checks0 > cfg.max_checks:
                return result(False, empty, it, PlanFailure.CHECK_LIMIT)
            if time.perf_counter() - t0 > cfg.wall_limit:
                return result(False, empty, it, PlanFailure.WALL_TIMEOUT)
            a, b = trees if it % 2 else trees[::-1]
            sample = b.nodes[0] if rng.random() < cfg.goal_bias else rng.uniform(lo, hi)
            new, _ = extend(a, sample)
            if new < 0:
                continue
            q_new = a.nodes[new]
            while True:  # connect b toward q_new
                idx, reached = extend(b, q_new)
                if idx < 0:
                    break
                if reached:
                    first, second = (a, b) if a is trees[0] else (b, a)
                    i_first, i_second = (new, idx) if a is trees[0] else (idx, new)
                    path = np.array(first.branch(i_first)[::-1] + second.branch(i_second)[1:])
                    path = shortcut(world, path, rng, cfg.shortcut_iterations, cfg.resolution)
                    if not world.path_free(path, cfg.resolution):
                        break  # cannot happen with exact checks; kept as the final check
                    return result(True, path, it, None)
        return result(False, empty, cfg.max_iterations, PlanFailure.ITERATION_LIMIT)


class OmplRRTConnect(Planner):
    """OMPL's RRTConnect through placebench's validity checker (needs ``pip install ompl``)."""

    name = "ompl-rrtconnect"
    #: Optional dependencies, checked before a run that chooses this planner.
    requires: tuple[str, ...] = ("ompl",)
    install = "pip install ompl (or pip install 'placebench[ompl]')"

    def plan(
        self, world: PlanningWorld, start: ArrayLike, goal: ArrayLike, rng: np.random.Generator
    ) -> PlanResult:
        """Plans with OMPL, then applies the same shortcutting as ours."""
        try:
            from ompl import base as ob
            from ompl import geometric as og
            from ompl import util as ou
        except ImportError as exc:
            raise ImportError("the ompl-rrtconnect planner needs OMPL: pip install ompl") from exc
        cfg = self.config
        t0 = time.perf_counter()
        checks0 = world.checks
        qs, qg = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        empty = np.zeros((0, len(qs)))

        def result(ok: bool, path: NDArray[np.float64], failure: PlanFailure | None) -> PlanResult:
            return PlanResult(ok, path, time.perf_counter() - t0, 0, world.checks - checks0, failure)

        bad_end = endpoint_failure(world, qs, qg)
        if bad_end is not None:
            return result(False, empty, bad_end)
        ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
        ou.setLogLevel(ou.LogLevel.LOG_NONE)
        n = len(qs)
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, float(world.lower[i]))
            bounds.setHigh(i, float(world.upper[i]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        buf = np.empty(n)

        def valid(state: object) -> bool:
            for i in range(n):
                buf[i] = state[i]  # type: ignore[index]
            return not world.in_collision(buf)

        si.setStateValidityChecker(valid)
        si.setStateValidityCheckingResolution(cfg.resolution / space.getMaximumExtent())
        si.setup()
        s, g = space.allocState(), space.allocState()
        for i in range(n):
            s[i], g[i] = float(qs[i]), float(qg[i])
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(s, g)
        planner = og.RRTConnect(si)
        planner.setRange(cfg.max_step)
        planner.setProblemDefinition(pdef)
        planner.setup()
        budget = ob.PlannerTerminationCondition(lambda: world.checks - checks0 > cfg.max_checks)
        wall = ob.timedPlannerTerminationCondition(cfg.wall_limit)
        planner.solve(ob.plannerOrTerminationCondition(budget, wall))
        if not pdef.hasExactSolution():
            late = time.perf_counter() - t0 > cfg.wall_limit
            return result(False, empty, PlanFailure.WALL_TIMEOUT if late else PlanFailure.CHECK_LIMIT)
        states = pdef.getSolutionPath().getStates()
        path = np.array([[st[i] for i in range(n)] for st in states])
        path = shortcut(world, path, rng, cfg.shortcut_iterations, cfg.resolution)
        return result(True, path, None)
