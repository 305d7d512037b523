"""Ground-truth stable poses of an object, computed by physics and cached.

Drop the object onto a plane from many random orientations, let it settle (the benchmark's settle
rule), cluster the resting orientations by their support normal, and keep the clusters whose pose
survives a small perturbation (a tilt and an angular-velocity kick). Only the judge and the
``oracle`` stages may read these: they come from the object's true mesh.

Cached as JSON by the physical object's fingerprint: shipped for the named set in
``objects/generated/ground_truth``, written for others to ``$PLACEBENCH_CACHE_DIR/ground_truth``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.atomic_io import atomic_write
from placebench.constants import SETTLE
from placebench.scene.decomposition import user_cache_dir
from placebench.scene.physical_object import PhysicalObject
from placebench.scene.physics_world import options_digest, physics_only_spec
from placebench.sim.settle import SettleMonitor

#: Version of the ground-truth procedure; part of the cache key.
GROUND_TRUTH_VERSION = 3
#: Support normals closer than this belong to one stable pose, radians.
CLUSTER_ANGLE = math.radians(8.0)
#: Number of largest convex-hull facets the object is also dropped from.
HULL_FACET_DROPS = 24
#: Angular speed of the perturbation kick, rad/s: enough to roll a polygonal cylinder off a
#: facet, far too little to tip a box or a standing can.
KICK_SPEED = 1.5
#: A perturbed pose that turns more than this has not survived, radians.
SURVIVAL_ANGLE = math.radians(10.0)
#: Tilt of the perturbation, radians.
TILT = math.radians(3.0)
#: Perturbed drops per pose: horizontal axes 45 deg apart, so a pose that rolls about some
#: horizontal axis (a can on its side) is always caught.
PERTURBATIONS = 4


@dataclass(frozen=True)
class StablePoseTruth:
    """One ground-truth stable resting pose.

    Attributes:
        support_normal: Outward normal of the supporting face in the object frame, unit (3,):
            it points straight down (world -z) when the object rests in this pose.
        quaternion: A resting orientation ``(w, x, y, z)`` of the object in the world (any yaw).
        height: Height of the object frame's origin above the plane when resting, metres.
        probability: Fraction of random drops that ended in this pose.
    """

    support_normal: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    height: float
    probability: float


def resting_world(obj: PhysicalObject, v1_world: bool = False) -> mujoco.MjModel:
    """A model of the object alone (free body ``object``) above a horizontal plane.

    Args:
        obj: The object.
        v1_world: Benchmark version 1's world (only ``scene.xml``'s timestep, integrator and
            cone), for measuring how the versions differ; never used for a version 2 verdict.
    """
    spec = physics_only_spec(v1_world)
    spec.worldbody.add_geom(
        name="plane", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1], friction=[1.0, 0.005, 0.0001]
    )
    obj.add_to_spec(spec, "object", (0.0, 0.0, 1.0))
    return spec.compile()


def _lowest_point_height(obj: PhysicalObject, quat: NDArray[np.float64]) -> float:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    z = np.asarray(obj.mesh.vertices) @ rot.reshape(3, 3).T
    return float(-z[:, 2].min())


def random_quaternion(rng: np.random.Generator) -> NDArray[np.float64]:
    """A uniformly random unit quaternion ``(w, x, y, z)``."""
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def quaternion_for_normal(normal: NDArray[np.float64], yaw: float = 0.0) -> NDArray[np.float64]:
    """An orientation that turns the object-frame ``normal`` to world -z, then yaws by ``yaw``."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    q = np.zeros(4)
    mujoco.mju_quatZ2Vec(q, -n)  # rotation taking +z to -n
    q_inv = np.zeros(4)
    mujoco.mju_negQuat(q_inv, q)  # takes -n to +z, so n to -z
    q_yaw = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, q_yaw, q_inv)
    return out


def support_normal_of(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """The object-frame direction that points straight down at orientation ``quat``."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    return rot.reshape(3, 3).T @ np.array([0.0, 0.0, -1.0])


def settle_on_plane(model: mujoco.MjModel, data: mujoco.MjData, timeout: float) -> bool:
    """Steps a :func:`resting_world` until the object settles (the benchmark's rule) or times out."""
    monitor = SettleMonitor([1], SETTLE)
    steps = round(0.01 / model.opt.timestep)
    t_end = data.time + timeout
    while data.time < t_end:
        mujoco.mj_step(model, data, nstep=steps)
        monitor.record(data)
        if monitor.settled():
            return True
    return False


def place_on_plane(
    model: mujoco.MjModel, data: mujoco.MjData, obj: PhysicalObject, quat: NDArray[np.float64], gap: float
) -> None:
    """Resets a :func:`resting_world` with the object at ``quat``, its lowest point ``gap`` up."""
    mujoco.mj_resetData(model, data)
    data.qpos[0:3] = (0.0, 0.0, _lowest_point_height(obj, quat) + gap)
    data.qpos[3:7] = quat
    mujoco.mj_forward(model, data)


def compute_stable_poses(
    obj: PhysicalObject, rng: np.random.Generator, drops: int = 32
) -> tuple[StablePoseTruth, ...]:
    """Computes the ground-truth stable poses of an object by simulated drops.

    Args:
        obj: The object.
        rng: Random generator for the drop orientations and perturbations.
        drops: Number of random drops.

    Returns:
        The stable poses, most probable first.
    """
    model = resting_world(obj)
    data = mujoco.MjData(model)
    finals: list[NDArray[np.float64]] = []
    starts = [random_quaternion(rng) for _ in range(drops)]
    # Also drop once from resting on each large flat facet of the convex hull (slightly tilted),
    # so that rarely-reached faces are tried too; physics still decides where it ends up.
    hull = obj.mesh.convex_hull
    areas = np.array([hull.area_faces[f].sum() for f in hull.facets], dtype=float)
    for i in np.argsort(areas)[::-1][:HULL_FACET_DROPS]:
        normal = hull.facets_normal[i]
        tilt_axis = np.cross(normal, rng.normal(size=3))
        q = quaternion_for_normal(normal, float(rng.uniform(-math.pi, math.pi)))
        small = np.concatenate([[math.cos(0.02)], math.sin(0.02) * tilt_axis / np.linalg.norm(tilt_axis)])
        out = np.zeros(4)
        mujoco.mju_mulQuat(out, q, small)
        starts.append(out)
    for start in starts:
        place_on_plane(model, data, obj, start, gap=0.005)
        if settle_on_plane(model, data, timeout=6.0):
            finals.append(data.qpos[3:7].copy())
    clusters: list[list[NDArray[np.float64]]] = []
    normals: list[NDArray[np.float64]] = []
    for q in finals:
        n = support_normal_of(q)
        for i, c in enumerate(normals):
            if math.acos(float(np.clip(np.dot(c, n), -1.0, 1.0))) < CLUSTER_ANGLE:
                clusters[i].append(q)
                break
        else:
            normals.append(n)
            clusters.append([q])
    # Merge clusters whose mean normals ended up within the clustering angle of each other.
    merged: list[tuple[NDArray[np.float64], int]] = []
    for members in sorted(clusters, key=len, reverse=True):
        mean = np.mean([support_normal_of(q) for q in members], axis=0)
        mean /= np.linalg.norm(mean)
        for i, (other, count) in enumerate(merged):
            if math.acos(float(np.clip(np.dot(other, mean), -1.0, 1.0))) < CLUSTER_ANGLE:
                merged[i] = (other, count + len(members))
                break
        else:
            merged.append((mean, len(members)))
    poses: list[StablePoseTruth] = []
    for mean, count in merged:
        if not _survives(model, data, obj, mean, rng):
            continue
        quat = quaternion_for_normal(mean)
        place_on_plane(model, data, obj, quat, gap=0.0)
        settle_on_plane(model, data, timeout=2.0)
        rest_quat = data.qpos[3:7].copy()
        rest_normal = support_normal_of(rest_quat)
        probability = count / max(1, len(starts))
        for i, p in enumerate(poses):  # settling can bring two clusters to the same face
            if math.acos(float(np.clip(np.dot(p.support_normal, rest_normal), -1.0, 1.0))) < CLUSTER_ANGLE:
                poses[i] = StablePoseTruth(
                    p.support_normal, p.quaternion, p.height, p.probability + probability
                )
                break
        else:
            poses.append(StablePoseTruth(rest_normal, rest_quat, float(data.qpos[2]), probability))
    poses.sort(key=lambda p: -p.probability)
    return tuple(poses)


def perturbation_axes(rng: np.random.Generator, count: int = PERTURBATIONS) -> list[NDArray[np.float64]]:
    """``count`` horizontal unit axes 180/``count`` deg apart, from a random offset, shape (3,) each."""
    offset = float(rng.uniform(0.0, math.pi))
    angles = [offset + k * math.pi / count for k in range(count)]
    return [np.array([math.cos(a), math.sin(a), 0.0]) for a in angles]


def perturbed_release(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    obj: PhysicalObject,
    quat: NDArray[np.float64],
    axis: NDArray[np.float64],
    timeout: float,
) -> bool:
    """Releases the object at ``quat`` tilted by :data:`TILT` about ``axis``, kicked about it.

    The object's lowest point touches the plane; the kick is :data:`KICK_SPEED` about the (world)
    tilt axis. This is the disturbance a real release gives (a small tilt, an angular kick).

    Returns:
        Whether it settled within ``timeout`` seconds (its final pose is in ``data``).
    """
    tilt = np.concatenate([[math.cos(TILT / 2)], math.sin(TILT / 2) * axis])
    tilted = np.zeros(4)
    mujoco.mju_mulQuat(tilted, tilt, quat)
    place_on_plane(model, data, obj, tilted, gap=0.0)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, tilted)
    data.qvel[3:6] = rot.reshape(3, 3).T @ (KICK_SPEED * axis)  # free-joint angular velocity is local
    return settle_on_plane(model, data, timeout=timeout)


def _survives(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    obj: PhysicalObject,
    normal: NDArray[np.float64],
    rng: np.random.Generator,
) -> bool:
    """Whether the pose resting on ``normal`` keeps its face after each perturbed release.

    A pose that wobbles but keeps its face (a can on its rim) survives; one that topples or rolls
    away does not.
    """
    for axis in perturbation_axes(rng):
        quat = quaternion_for_normal(normal, float(rng.uniform(-math.pi, math.pi)))
        perturbed_release(model, data, obj, quat, axis, timeout=6.0)
        n = support_normal_of(data.qpos[3:7])
        if math.acos(float(np.clip(np.dot(n, normal), -1.0, 1.0))) > SURVIVAL_ANGLE:
            return False
    return True


def shipped_dir() -> Path:
    """Ground truth shipped with the named object set."""
    return Path(__file__).resolve().parents[2] / "objects" / "generated" / "ground_truth"


def cache_dir() -> Path:
    """The writable ground-truth cache."""
    return user_cache_dir().parent / "ground_truth"


def _to_json(poses: tuple[StablePoseTruth, ...]) -> str:
    return json.dumps(
        {
            "version": GROUND_TRUTH_VERSION,
            "poses": [
                {
                    "support_normal": p.support_normal.tolist(),
                    "quaternion": p.quaternion.tolist(),
                    "height": p.height,
                    "probability": p.probability,
                }
                for p in poses
            ],
        },
        indent=1,
    )


def _from_json(text: str) -> tuple[StablePoseTruth, ...] | None:
    data = json.loads(text)
    if data.get("version") != GROUND_TRUTH_VERSION:
        return None
    return tuple(
        StablePoseTruth(
            np.array(p["support_normal"]),
            np.array(p["quaternion"]),
            float(p["height"]),
            float(p["probability"]),
        )
        for p in data["poses"]
    )


def file_name(obj: PhysicalObject, seed: int = 0) -> str:
    """The cache file of an object's ground truth.

    Keyed by the object's physics fingerprint, the scene's physics options
    (:func:`~placebench.scene.physics_world.options_digest`: a change of ``impratio`` drops
    the objects differently), the procedure's version and the seed.
    """
    return f"{obj.fingerprint()}-p{options_digest()}-v{GROUND_TRUTH_VERSION}-s{seed}.json"


def cached_stable_poses(
    obj: PhysicalObject, seed: int = 0, shipped_only: bool = False
) -> tuple[StablePoseTruth, ...] | None:
    """The object's ground-truth stable poses if a cache holds them (or the shipped data), else None."""
    key = file_name(obj, seed)
    for directory in (shipped_dir(),) if shipped_only else (shipped_dir(), cache_dir()):
        path = directory / key
        if path.is_file():
            found = _from_json(path.read_text())
            if found is not None:
                return found
    return None


def stable_poses(obj: PhysicalObject, seed: int = 0) -> tuple[StablePoseTruth, ...]:
    """The object's ground-truth stable poses, from a cache or computed (and cached).

    Args:
        obj: The object.
        seed: Seed of the drop experiment (part of the cache key).
    """
    found = cached_stable_poses(obj, seed)
    if found is not None:
        return found
    return compute_and_store(obj, None, seed)


def compute_and_store(
    obj: PhysicalObject, store: Path | None = None, seed: int = 0
) -> tuple[StablePoseTruth, ...]:
    """Computes the object's ground-truth stable poses and writes them (the user cache by default)."""
    poses = compute_stable_poses(obj, np.random.default_rng(seed))
    atomic_write((store or cache_dir()) / file_name(obj, seed), _to_json(poses).encode())
    return poses
