"""The honesty rule: pipeline stages see only what a real PR2 sees.

Which modules are stages is not a hand-written list: it is derived from the plug-in registries
(every registered built-in except the ``oracle``), with the modules their classes inherit from and
the stage-package modules they import. Those modules must not import the scene's ground truth or
the judge and must not read simulator state of other bodies (a static check over their source);
and plug-ins that walk everything they are handed in a real trial reach no ``MjModel``, ``MjData``,
simulator id or truth (a dynamic check). Deliberate cheating inside one process (reaching into
private slots, importing the simulator module) is out of scope (README, "Design notes").
"""

from __future__ import annotations

import ast
import importlib
import inspect
from types import ModuleType

import pytest

from placebench.pipeline.catalog import REGISTRIES

#: Packages whose modules are stage code.
STAGE_PACKAGES = (
    "placebench.perception",
    "placebench.stable_pose",
    "placebench.motion",
    "placebench.placing",
)
#: Modules that model the robot itself (its own MJCF, never the simulated world): they read
#: their own model's kinematics, which the attribute check cannot tell from the simulator's.
OWN_MODEL = (
    "placebench.motion.planning_world",
    "placebench.motion.ik",
    "placebench.perception.self_filter",
    "placebench.perception.view_poses",
)
FORBIDDEN_MODULES = (
    "placebench.scene",
    "placebench.evaluation",
    "placebench.runner",
    "placebench.sim.simulation",
)
#: Simulator fields that hold other bodies' true poses, and the driver's simulator handles.
FORBIDDEN_ATTRIBUTES = {
    "xpos",
    "xquat",
    "xmat",
    "xipos",
    "geom_xpos",
    "geom_xmat",
    "body_pos",
    "truth",
    "touched_bodies",
    "sim",
    "_sim",
    "_driver",
    "_noise",
    "_log",
}


def _imports(module: ModuleType) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(inspect.getsource(module))):
        if isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return found


def stage_modules() -> list[str]:
    """Every module of a registered non-oracle plug-in, its bases, and what they import of the stages."""
    todo: list[str] = []
    for registry in REGISTRIES.values():
        for entry in registry.entries():
            if entry.name == "oracle":
                continue
            for cls in entry.cls.__mro__:
                if cls.__module__.startswith("placebench."):
                    todo.append(cls.__module__)
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for imported in _imports(importlib.import_module(name)):
            if imported.startswith(STAGE_PACKAGES) and imported != "placebench.stable_pose.oracle":
                todo.append(imported)
    return sorted(seen)


STAGES = stage_modules()


def test_the_list_comes_from_the_registries() -> None:
    # The newer plug-ins are in it without anyone adding them by hand.
    for module in (
        "placebench.motion.room_approach",
        "placebench.placing.clearance",
        "placebench.perception.ransac_surface",
        "placebench.placing.thesis_placer",
    ):
        assert module in STAGES
    assert "placebench.stable_pose.oracle" not in STAGES


@pytest.mark.parametrize("name", STAGES)
def test_stage_imports_no_ground_truth(name: str) -> None:
    for imported in _imports(importlib.import_module(name)):
        assert not imported.startswith(FORBIDDEN_MODULES), f"{name} imports {imported}"


@pytest.mark.parametrize("name", [s for s in STAGES if s not in OWN_MODEL])
def test_stage_reads_no_true_poses(name: str) -> None:
    tree = ast.parse(inspect.getsource(importlib.import_module(name)))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr in FORBIDDEN_ATTRIBUTES:
            raise AssertionError(f"{name} reads .{node.attr} (line {node.lineno})")


def test_the_static_check_can_fail() -> None:
    """A control: the same check finds the forbidden reads in the oracle and the judge."""
    for name in ("placebench.stable_pose.oracle", "placebench.evaluation.placing_judge"):
        source = inspect.getsource(importlib.import_module(name))
        imports = _imports(importlib.import_module(name))
        reads = {n.attr for n in ast.walk(ast.parse(source)) if isinstance(n, ast.Attribute)}
        assert reads & FORBIDDEN_ATTRIBUTES or any(i.startswith(FORBIDDEN_MODULES) for i in imports)


def test_plug_ins_that_walk_what_they_are_handed_find_no_simulator_and_no_truth() -> None:
    from placebench.config import load_suite
    from placebench.evaluation.trial_world import TrialWorld
    from placebench.pipeline.algorithms import Algorithms
    from placebench.robot.driver import RobotDriver
    from placebench.runner.trial import run_trial
    from placebench.runner.trial_spec import TrialSpec
    from placebench.scene.ground_truth import StablePoseTruth
    from placebench.scene.physical_object import PhysicalObject
    from placebench.scene.trial_scene import SceneTruth, TrialScene
    from placebench.sim.simulation import Simulation
    from tests.plugins import scenarios
    from tests.reach import leaks

    algorithms = Algorithms().with_choices(
        [
            "stable_pose=tests.plugins.scenarios:WalkingPose",
            "regrasp=tests.plugins.scenarios:WalkingRegrasp",
            "find_surface=tests.plugins.scenarios:WalkingFinder",
            "approach=tests.plugins.scenarios:WalkingApproach",
            "place=tests.plugins.scenarios:WalkingPlacer",
        ]
    )
    scenarios.REACHED.clear()
    row = run_trial(TrialSpec(load_suite("basic"), 0, 0, algorithms)).row
    assert set(scenarios.REACHED) == {"stable_pose", "regrasp", "find_surface", "approach", "place"}, row
    forbidden = (Simulation, RobotDriver, TrialWorld, TrialScene, SceneTruth, PhysicalObject, StablePoseTruth)
    for stage, found in scenarios.REACHED.items():
        assert len(found) > 20, stage  # the walk does go deep
        assert leaks(found, forbidden) == [], stage
    # A control: the same walk from the driver the interface wraps finds the simulator and its ids.
    from placebench.evaluation.trial_world import build_trial_world
    from placebench.scene.scene_builder import generate_scene
    from tests.reach import reachable

    world = build_trial_world(generate_scene(load_suite("basic"), 0))
    assert leaks(reachable({"driver": world.driver}), forbidden)
