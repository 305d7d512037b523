"""Composing one trial's scene with MjSpec: the PR2 at ``home``, furniture, clutter, held object.

Deterministic: every random choice comes from the trial's generator, derived from (master seed,
suite, trial index), so the same trial gives the same MJCF, byte for byte. The scene is settled
during generation (clutter at rest, fingers closed on the held object) and the settled state is
stored as the keyframe ``start``, which every trial begins from.

The :class:`SceneTruth` returned beside the spec is ground truth for the judge and ``oracle``
stages only.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

import mujoco
import numpy as np

from placebench.config import NonSurfaceKind, ObjectSetKind, SceneMode, SuiteConfig, SurfaceKind
from placebench.geometry.pose import Pose, quat_angle
from placebench.robot.driver import RobotDriver
from placebench.robot.grasp import add_grasp_welds
from placebench.robot.gripper import preload_fingers
from placebench.robot.model import load_scene_spec
from placebench.robot.names import Side
from placebench.scene.clutter_layout import SurfaceLayout
from placebench.scene.furniture import Furniture, PlacementSurface, add_furniture, sample_params
from placebench.scene.grasp_sampler import Grasp, GraspSamplingError
from placebench.scene.gripper_fit import largest_scale, trial_grasp
from placebench.scene.ground_truth import quaternion_for_normal, stable_poses
from placebench.scene.object_definition import ObjectDefinition
from placebench.scene.object_sets import held_pool, object_pool
from placebench.scene.physical_object import PhysicalObject, physical
from placebench.scene.procedural_set import draw_procedural
from placebench.scene.robot_free_scene import robot_free_scene
from placebench.scene.trial_scene import (
    HELD_BODY,
    SETTLE_TIMEOUT,
    START_KEYFRAME,
    ClutterItem,
    SceneGenerationError,
    TrialScene,
    scene_truth,
    write_start,
)
from placebench.seeding import trial_rng
from placebench.sim.contacts import contact_bodies
from placebench.sim.mjcf import compile_spec
from placebench.sim.settle import wait_until_settled
from placebench.sim.simulation import Simulation

logger = logging.getLogger(__name__)

#: Robot floor-plan radius kept free of furniture, metres.
ROBOT_CLEARANCE = 0.75
#: Draws (object, pose, heading) tried per clutter item before a surface counts as full.
CLUTTER_DRAWS = 20
#: Grasps tried before a trial's scene is given up.
GRASP_ATTEMPTS = 20
#: Seconds a settled grasp must hold still (< 1 mm, < 1 deg) to be accepted.
HOLD_CHECK = 2.0
#: Scenes drawn for a procedural trial before its slipping objects are given up.
PROCEDURAL_DRAWS = 5


def _scaled(obj: PhysicalObject, scale: float) -> PhysicalObject:
    if abs(scale - 1.0) < 1e-12:
        return obj
    mesh = obj.mesh.copy()
    mesh.apply_scale(scale)
    return replace(
        obj,
        mesh=mesh,
        primitive_size=tuple(s * scale for s in obj.primitive_size),
        parts=tuple(p * scale for p in obj.parts),
        mass=obj.mass * scale**3,
        com=obj.com * scale,
        inertia=obj.inertia * scale**5,
    )


def furniture_layout(cfg: SuiteConfig, rng: np.random.Generator) -> list[Furniture]:
    """The furniture of a trial: kinds, sizes and places drawn from the suite's ranges.

    A piece with no free place after 200 draws is left out (a suite that asks for more than
    fits is refused before the run, :mod:`placebench.scene.layout_capacity`).
    """
    s = cfg.surfaces
    if s.count[1] == 0 or rng.random() < s.none_probability:
        n_surfaces = 0
    else:
        n_surfaces = int(rng.integers(s.count[0], s.count[1] + 1))
    n_non = int(rng.integers(s.non_surface_count[0], s.non_surface_count[1] + 1)) if s.non_surfaces else 0
    kinds: list[SurfaceKind | NonSurfaceKind] = [
        s.kinds[int(rng.integers(len(s.kinds)))] for _ in range(n_surfaces)
    ]
    kinds += [s.non_surfaces[int(rng.integers(len(s.non_surfaces)))] for _ in range(n_non)]
    placed: list[Furniture] = []
    for i, kind in enumerate(kinds):
        params, radius = sample_params(kind, s, rng)
        for _ in range(200):
            dist = float(rng.uniform(*s.distance))
            bearing = float(rng.uniform(*s.bearing))
            x, y = dist * math.cos(bearing), dist * math.sin(bearing)
            if math.hypot(x, y) < ROBOT_CLEARANCE + radius * 0.7:
                continue
            if all(math.hypot(x - f.x, y - f.y) > radius + f.radius + 0.1 for f in placed):
                # Tables face the robot within +-45 deg, the rest at any heading.
                yaw = bearing + float(rng.uniform(-math.pi / 4, math.pi / 4))
                if kind.value == "shelf":
                    yaw = bearing - math.pi / 2  # the open front (local -y) faces the robot
                placed.append(Furniture(f"{kind.value}{i}", kind, x, y, yaw, params, radius))
                break
        else:
            logger.debug("could not place %s without overlap; left out", kind.value)
    return placed


def _add_clutter(
    spec: mujoco.MjSpec,
    surfaces: list[PlacementSurface],
    level: int,
    pool: list[ObjectDefinition],
    rng: np.random.Generator,
) -> tuple[list[tuple[str, str, str]], float]:
    """Adds up to ``level`` clutter objects per surface (see :mod:`placebench.scene.clutter_layout`).

    Returns:
        The (body, object, surface) triples, and the covered fraction of the most crowded surface.
    """
    added: list[tuple[str, str, str]] = []
    coverage = 0.0
    for surface in surfaces:
        layout = SurfaceLayout(surface.polygon)
        for k in range(level):
            for _ in range(CLUTTER_DRAWS):
                definition = pool[int(rng.integers(len(pool)))]
                obj = physical(definition)
                poses = stable_poses(obj)
                if not poses:
                    continue
                pose = poses[int(rng.integers(len(poses)))]
                quat = quaternion_for_normal(pose.support_normal, float(rng.uniform(-math.pi, math.pi)))
                rest = Pose.from_arrays(np.zeros(3), quat).transform_points(np.asarray(obj.mesh.vertices))
                xy = layout.place(rest[:, :2], rng)
                if xy is None:
                    continue
                z = surface.height - float(rest[:, 2].min()) + 0.001
                body = f"clutter_{surface.body}_{k}"
                obj.add_to_spec(spec, body, (xy[0], xy[1], z), quat, rgba=(0.3, 0.6, 0.3, 1.0))
                added.append((body, definition.name, surface.body))
                break
            else:
                logger.debug("%s is full after %d clutter objects", surface.body, k)
                break
        coverage = max(coverage, layout.coverage)
    return added, coverage


def _try_grasp(sim: Simulation, cfg: SuiteConfig, side: Side, grasp: Grasp, bodies: list[str]) -> bool:
    """Puts the object in the hand with ``grasp``, closes, settles; whether it then holds still."""
    model = sim.model
    for controller in sim.controllers:
        sim.remove_controller(controller)
    sim.reset("home")
    driver = RobotDriver(sim, grasp_mode=cfg.robot.grasp_mode)
    tool = driver.arm(side).tool_pose()
    obj_pose = tool @ grasp.object_in_tool
    bid = model.body(HELD_BODY).id
    qadr = int(model.jnt_qposadr[model.body_jntadr[bid]])
    sim.data.qpos[qadr : qadr + 3] = obj_pose.position
    sim.data.qpos[qadr + 3 : qadr + 7] = obj_pose.quaternion
    preload_fingers(sim, side, min(grasp.width + 0.004, 0.09))
    mujoco.mj_forward(model, sim.data)
    b1, b2, dist = contact_bodies(model, sim.data)
    if float(np.min(dist[(b1 == bid) | (b2 == bid)], initial=0.0)) < -0.003:
        return False  # the object would start inside the robot
    if not driver.gripper(side).close(force=60.0).in_contact:
        return False
    if not wait_until_settled(sim, bodies, timeout=SETTLE_TIMEOUT).settled:
        return False
    arm = driver.arm(side)

    def in_hand() -> Pose:
        return arm.tool_pose().inverse() @ Pose.from_arrays(sim.data.xpos[bid], sim.data.xquat[bid])

    before = in_hand()
    sim.run_for(HOLD_CHECK)
    after = in_hand()
    moved = float(np.linalg.norm(after.position - before.position))
    turned = quat_angle(after.quaternion, before.quaternion)
    return moved < 0.001 and turned < math.radians(1.0)


class GraspSlippedError(SceneGenerationError):
    """No grasp of the held object held still (the scene is otherwise fine)."""


def generate_scene(
    cfg: SuiteConfig, trial: int, master_seed: int | None = None, objects_dir: str | None = None
) -> TrialScene:
    """Generates the scene of one trial.

    A procedural object that no grasp holds still is replaced: the scene is drawn again, object
    and all, from the trial's generator as it then stands (at most :data:`PROCEDURAL_DRAWS`
    times), so every trial of the procedural set holds an object the PR2 can hold.

    Args:
        cfg: The suite.
        trial: Trial index (>= 0).
        master_seed: Master seed; the suite's default if None.
        objects_dir: A user mesh directory replacing the suite's held objects.

    Raises:
        SceneGenerationError: If no feasible layout or grasp exists for this trial.
    """
    seed0 = cfg.seed if master_seed is None else master_seed
    rng = trial_rng(seed0, cfg.name, trial)
    procedural = cfg.objects.set is ObjectSetKind.PROCEDURAL and not objects_dir
    draws = PROCEDURAL_DRAWS if procedural else 1
    for draw in range(draws):
        try:
            return _draw_scene(cfg, trial, seed0, objects_dir, rng, procedural)
        except GraspSlippedError as exc:
            if draw == draws - 1:
                raise
            logger.debug("trial %d: %s; drawing another procedural object", trial, exc)
    raise AssertionError("unreachable")  # pragma: no cover


def _draw_scene(
    cfg: SuiteConfig,
    trial: int,
    seed0: int,
    objects_dir: str | None,
    rng: np.random.Generator,
    procedural: bool,
) -> TrialScene:
    if procedural:
        definition = draw_procedural(rng)  # a shape of its own per trial
    else:
        pool = held_pool(cfg, objects_dir)
        if not pool:
            raise SceneGenerationError(f"suite {cfg.name!r} has no objects to hold")
        if cfg.mode is SceneMode.ROBOT_FREE:  # every object in turn
            definition = pool[trial % len(pool)]
        else:
            definition = pool[int(rng.integers(len(pool)))]
    scale = float(rng.uniform(*cfg.objects.scale))
    unscaled = physical(definition)
    if cfg.mode is SceneMode.ROBOT:
        # A size variant must still fit the gripper somewhere (the one gripper-fit rule).
        scale = largest_scale(unscaled.mesh, scale)
    held = _scaled(unscaled, scale)
    if cfg.mode is SceneMode.ROBOT_FREE:
        return robot_free_scene(cfg, trial, seed0, held, definition, scale, rng)

    spec = load_scene_spec()
    furniture = furniture_layout(cfg, rng)
    surfaces = [s for s in (add_furniture(spec, f) for f in furniture) if s is not None]
    level = cfg.clutter.levels[trial % len(cfg.clutter.levels)]
    clutter_pool = object_pool(cfg.clutter.set)
    clutter, coverage = _add_clutter(spec, surfaces, level, clutter_pool, rng) if level else ([], 0.0)

    side = Side.parse(cfg.robot.sides[int(rng.integers(len(cfg.robot.sides)))])
    held.add_to_spec(spec, HELD_BODY, (0.0, 0.0, 3.0), rgba=(0.85, 0.25, 0.2, 1.0))
    add_grasp_welds(spec, HELD_BODY)
    start = spec.add_key(name=START_KEYFRAME, time=0.0)  # the held grasp's state, once found
    model = compile_spec(spec)
    sim = Simulation(model)
    bodies = [b for b, _, _ in clutter] + [HELD_BODY]
    for attempt in range(GRASP_ATTEMPTS):
        try:
            grasp = trial_grasp(held.mesh, rng, com=held.com)
        except GraspSamplingError as exc:
            raise SceneGenerationError(f"trial {trial}: {definition.name}: {exc}") from None
        if _try_grasp(sim, cfg, side, grasp, bodies):
            break
        logger.debug("trial %d: grasp attempt %d of %s slipped", trial, attempt, definition.name)
    else:
        raise GraspSlippedError(
            f"trial {trial}: no grasp of {definition.name} held still in {GRASP_ATTEMPTS} attempts"
        )
    write_start(start, model, sim.data)  # the state the grasp held in (tested: the same model)
    d = sim.data
    items = tuple(
        ClutterItem(b, name, surf, d.xpos[model.body(b).id].copy(), d.xquat[model.body(b).id].copy())
        for b, name, surf in clutter
    )
    truth = scene_truth(
        cfg,
        trial,
        seed0,
        definition,
        scale,
        side=side,
        grasp=grasp.object_in_tool,
        surfaces=tuple(surfaces),
        non_surfaces=tuple(f.name for f in furniture if not f.is_surface),
        furniture=tuple(furniture),
        clutter=items,
        clutter_level=level,
        clutter_coverage=coverage,
    )
    return TrialScene(spec, model, truth, held)
