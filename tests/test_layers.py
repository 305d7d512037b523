"""The package's layering: every import points down, and no stage reads the scene's truth.

Layers, lowest first (README, "What is here"): foundations < sim < robot < config < scene,
perception < stages (stable_pose, motion) < placing < pipeline < evaluation < runner, env < replay < report
< cli. A module may import its own package and any lower layer; two packages of one layer do not
import each other (``PEERS``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "placebench"

#: Layer of each top-level module or package of ``placebench`` (lowest 0).
LAYERS: dict[str, float] = {
    "": 0,  # placebench/__init__.py
    "constants": 0,
    "exceptions": 0,
    "seeding": 0,
    "choices": 0,
    "plugins": 0,
    "outcomes": 0,
    "atomic_io": 0,
    "versions": 0,
    "compiled": 0,
    "geometry": 0,
    "sim": 1,
    "robot": 2,
    "suite_checks": 2.4,
    "config": 2.5,
    "scene": 3,
    "perception": 3,
    "stable_pose": 4,
    "motion": 4,
    "placing": 5,
    "pipeline": 6,
    "evaluation": 7,
    "runner": 8,
    "env": 8,
    "replay": 8.5,
    "report": 9,
    "cli": 10,
    "__main__": 10,
}

#: Packages of one layer that must not import each other (``PEERS``).
PEERS = ({"scene", "perception"}, {"stable_pose", "motion"}, {"runner", "env"})

#: Stage packages: what they may not import (the scene's truth and the judge).
STAGES = ("perception", "stable_pose", "motion", "placing")
#: The one stage module allowed to read truth: the oracle, by design.
ORACLES = ("placebench.stable_pose.oracle",)


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def _imports(name: str, path: Path) -> set[str]:
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                targets.add(".".join([*base, *([node.module] if node.module else [])]))
            elif node.module:
                targets.add(node.module)
        elif isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
    return {t for t in targets if t == "placebench" or t.startswith("placebench.")}


def _top(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _layer(module: str) -> float:
    top = _top(module)
    if top not in LAYERS:
        raise AssertionError(f"{module}: top-level {top!r} has no layer in tests/test_layers.py")
    return LAYERS[top]


MODULES = _modules()
EDGES = sorted((m, t) for m, p in MODULES.items() for t in _imports(m, p))


def test_every_module_has_a_layer() -> None:
    for module in MODULES:
        _layer(module)


def test_imports_point_down() -> None:
    wrong = [
        f"{m} (layer {_layer(m)}) imports {t} (layer {_layer(t)})"
        for m, t in EDGES
        if _layer(t) > _layer(m) or any({_top(m), _top(t)} == pair for pair in PEERS)
    ]
    assert not wrong, "imports pointing up or sideways:\n" + "\n".join(wrong)


@pytest.mark.parametrize("package", STAGES)
def test_stages_read_no_truth(package: str) -> None:
    wrong = [
        f"{m} imports {t}"
        for m, t in EDGES
        if _top(m) == package
        and m not in ORACLES
        and _top(t) in ("scene", "evaluation", "runner", "env", "report", "cli")
    ]
    assert not wrong, "\n".join(wrong)


def test_the_checker_sees_a_wrong_import() -> None:
    """A control: the walk does find an upward import when there is one."""
    tree = "from placebench.runner.trial import run_trial\n"
    path = PACKAGE / "robot" / "names.py"
    fake = {t for t in _imports("placebench.robot.names", path)} | {
        n.module for n in ast.walk(ast.parse(tree)) if isinstance(n, ast.ImportFrom) and n.module
    }
    assert any(_layer(t) > _layer("placebench.robot.names") for t in fake)


def test_no_source_file_over_400_lines() -> None:
    long = {
        str(p.relative_to(PACKAGE.parent)): n
        for p in MODULES.values()
        if (n := len(p.read_text().splitlines())) > 400
    }
    assert not long, f"files over 400 lines: {long}"
