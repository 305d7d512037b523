"""Walking what a stage is handed: every object reachable through public attributes.

Properties are evaluated, containers and dataclasses entered, bound methods' owners and
functions' closures and defaults followed; names starting with ``_`` are private (reaching into
them is deliberate cheating, out of scope: README, "Design notes").
"""

from __future__ import annotations

import dataclasses
import types
from collections import deque
from typing import Any

import mujoco
import numpy as np
import trimesh

#: Objects not entered: numbers, arrays, generators, classes, and meshes (the robot's own model of
#: the object, whose lazily computed properties cost seconds each and hold only geometry).
LEAVES = (np.ndarray, int, np.generic, np.random.Generator, type, trimesh.Trimesh, trimesh.caching.Cache)

#: Where an integer array named like this holds simulator ids.
ID_WORDS = ("geom", "body", "jnt", "joint_id", "actuator", "site_id", "qadr", "vadr", "_ids", "camera_id")


def reachable(root: Any, depth: int = 7) -> list[tuple[str, Any]]:
    """Every ``(path, object)`` reachable from ``root`` (see the module docstring)."""
    seen: set[int] = set()
    out: list[tuple[str, Any]] = []
    queue: deque[tuple[str, Any, int]] = deque([("", root, 0)])
    while queue:
        path, obj, level = queue.popleft()
        if id(obj) in seen or level > depth or isinstance(obj, str | bytes | bool | float | types.ModuleType):
            continue
        seen.add(id(obj))
        out.append((path, obj))
        children: list[tuple[str, Any]] = []
        if isinstance(obj, dict):
            children = [(f"{path}[{k!r}]", v) for k, v in obj.items()]
        elif isinstance(obj, list | tuple | set | frozenset | deque):
            children = [(f"{path}[{i}]", v) for i, v in enumerate(obj)]
        elif isinstance(obj, types.MethodType):
            children = [(f"{path}.__self__", obj.__self__)]
        elif isinstance(obj, types.FunctionType):
            cells = [c.cell_contents for c in obj.__closure__ or () if _filled(c)]
            children = [(f"{path}<closure>", c) for c in cells]
            children += [(f"{path}<default>", d) for d in obj.__defaults__ or ()]
        elif isinstance(obj, LEAVES):
            continue
        elif hasattr(obj, "__dict__") or hasattr(obj, "__slots__") or dataclasses.is_dataclass(obj):
            for name in dir(obj):
                if name.startswith("_"):
                    continue
                try:
                    value = getattr(obj, name)
                except Exception:
                    continue
                children.append((f"{path}.{name}", value))
        queue.extend((p, v, level + 1) for p, v in children)
    return out


def _filled(cell: Any) -> bool:
    try:
        cell.cell_contents  # noqa: B018
    except ValueError:
        return False
    return True


def leaks(found: list[tuple[str, Any]], forbidden: tuple[type, ...]) -> list[str]:
    """The paths to simulator objects, truth, or integer arrays of simulator ids."""
    bad = [p for p, o in found if isinstance(o, (*forbidden, mujoco.MjModel, mujoco.MjData))]
    bad += [
        p
        for p, o in found
        if isinstance(o, np.ndarray) and o.dtype.kind in "iu" and any(w in p.lower() for w in ID_WORDS)
    ]
    return bad
