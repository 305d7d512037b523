"""Probe: of every face the thesis finds feasible, which would the true object rest on?

An exploration for issue 24, not a pipeline stage: it reads the trial's ground truth (the held
object and its pose in the tool frame), which no stage may. Each trial of a run directory is
rerun to the end of Module 2 (the same seed, the same code); then every patch the thesis finds
feasible (up to its 64 patches, not only the 3 it returns) is judged as the trial's row judges
the first (:func:`~placebench.evaluation.stable_pose_judge.judge_resting`, the same draws), and
so is the face the modelled hull rolls to from it (quasi-static: the centre of mass's height over
the support plane followed downhill, a pattern search over the inward normal). Run from the
repository root::

    MUJOCO_GL=egl python scripts/probe_faces.py RUN_DIR 9 40 104 > faces.jsonl
    python scripts/probe_faces.py --summary faces.jsonl

One JSON line per trial: the object and, per feasible face in the thesis's order, its patch area
(cm^2), whether it is right, how far the model rolls from it (deg), whether the rolled face spares
the gripper and whether it is right. ``--summary`` counts the trials each rule gets right.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import math
import sys
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

import placebench.runner.stage_metrics as stage_metrics
from placebench.evaluation.stable_pose_judge import judge_resting
from placebench.geometry.pose import tangent_basis
from placebench.perception.object_model import ObjectModel
from placebench.replay.run_directory import RunDirectory
from placebench.runner.trial import run_trial
from placebench.seeding import child_rng
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, com_inside, make_pose
from placebench.stable_pose.thesis import MAX_PATCHES, ThesisStablePose

logger = logging.getLogger("probe_faces")


def rolled_normal(
    vertices: NDArray[np.float64], com: NDArray[np.float64], normal: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The inward normal the hull rolls to from ``normal``: a local minimum of the CoM's height.

    The height for an inward normal ``n`` is ``n . com - min(vertices @ n)``; 16 directions are
    tried at each step, the step halved from 4 deg to 0.05 deg where none is lower.
    """
    n = normal / np.linalg.norm(normal)
    height = float(n @ com - (vertices @ n).min())
    step, phi = math.radians(4.0), np.arange(16) * (2.0 * math.pi / 16)
    for _ in range(2000):
        if step < math.radians(0.05):
            break
        a, b = tangent_basis(n)
        trial = n * math.cos(step) + (np.outer(np.cos(phi), a) + np.outer(np.sin(phi), b)) * math.sin(step)
        heights = trial @ com - (vertices @ trial.T).min(axis=0)
        k = int(heights.argmin())
        if heights[k] < height - 1e-9:
            n, height = trial[k] / np.linalg.norm(trial[k]), float(heights[k])
        else:
            step *= 0.5
    return n


class _JudgedError(Exception):
    """Ends the rerun once Module 2 has been judged (not an error: the probe's way out)."""


def probe(run_dir: str, trials: list[int]) -> None:
    """Prints one JSON line per trial (see the module docstring)."""
    captured: dict[str, Any] = {}
    candidates = ThesisStablePose.candidates

    def capture(
        self: ThesisStablePose, model: ObjectModel, gripper: GripperModel, limit: int = 3
    ) -> list[StablePose]:
        captured.update(algorithm=self, model=model, gripper=gripper)
        return candidates(self, model, gripper, limit)

    predicted = stage_metrics.StageJudge._predicted

    def judge_all(judge: stage_metrics.StageJudge, pose: StablePose) -> None:
        predicted(judge, pose)
        model, gripper = captured["model"], captured["gripper"]
        held, to_object = judge.world.scene.held, judge.object_in_tool
        assert held is not None
        assert to_object is not None
        vertices, com = model.hull.vertices, model.com_area_weighted

        def right(inward: NDArray[np.float64]) -> bool:
            outward = to_object.rotation.T @ (-inward)
            return bool(judge_resting(held, outward, child_rng(judge._seed, "stable_pose")).success)

        faces = []
        for face in candidates(captured["algorithm"], model, gripper, MAX_PATCHES):
            rolled = rolled_normal(vertices, com, face.normal)
            rested = make_pose(vertices, rolled, com, 0.0)
            faces.append(
                {
                    "area_cm2": round(face.score * 1e4, 1),
                    "right": right(face.normal),
                    "rolls_deg": round(math.degrees(math.acos(min(1.0, float(rolled @ face.normal)))), 1),
                    "rolled_spared": rested is not None
                    and com_inside(rested)
                    and gripper.spared_by(rested.normal, rested.offset),
                    "rolled_right": right(rolled),
                }
            )
        line = {"trial": captured["trial"], "object": captured["object"], "faces": faces}
        sys.stdout.write(json.dumps(line) + "\n")
        sys.stdout.flush()
        raise _JudgedError

    ThesisStablePose.candidates = capture  # type: ignore[method-assign]
    stage_metrics.StageJudge._predicted = judge_all  # type: ignore[method-assign,assignment]
    run = RunDirectory(run_dir)
    for trial in trials:
        tid = run.trial_id(trial)
        captured.update(trial=trial, object=run.row(tid)["object"])
        try:
            run_trial(dataclasses.replace(run.spec(tid), run_dir=None))
        except _JudgedError:
            continue
        logger.warning("trial %d ended before Module 2 was judged", trial)


Rule = Callable[[list[dict[str, Any]]], bool]


def _first_rolling_less(limit: float) -> Rule:
    def rule(faces: list[dict[str, Any]]) -> bool:
        steady = [f for f in faces if f["rolls_deg"] < limit]
        return bool((steady or faces)[0]["right"])

    return rule


RULES: dict[str, Rule] = {
    "the thesis's first face": lambda faces: bool(faces[0]["right"]),
    "some feasible face": lambda faces: any(f["right"] for f in faces),
    "one of the first three": lambda faces: any(f["right"] for f in faces[:3]),
    **{f"the first rolling under {x} deg": _first_rolling_less(x) for x in (2, 5, 10, 20)},
    "the least roll": lambda faces: bool(min(faces, key=lambda f: f["rolls_deg"])["right"]),
    "the first face's rolled face where spared": lambda faces: bool(
        faces[0]["rolled_right"]
        if faces[0]["rolls_deg"] > 5 and faces[0]["rolled_spared"]
        else faces[0]["right"]
    ),
}


def summary(paths: list[str]) -> None:
    """Prints, per rule, the trials whose chosen face is right, and per object."""
    rows = []
    for path in paths:
        with open(path, encoding="utf-8") as f:
            rows += [json.loads(line) for line in f if line.strip()]
    rows = [r for r in rows if r["faces"]]
    objects = Counter(r["object"] for r in rows)
    for name, rule in RULES.items():
        hits = Counter(r["object"] for r in rows if rule(r["faces"]))
        per = " ".join(f"{o} {hits[o]}/{n}" for o, n in sorted(objects.items()))
        sys.stdout.write(f"{name}: {sum(hits.values())}/{len(rows)} ({per})\n")


def main() -> None:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", nargs="?", help="a run directory (placebench run --out)")
    parser.add_argument("trials", nargs="*", type=int, help="trial indices")
    parser.add_argument("--summary", nargs="+", metavar="JSONL", help="count the rules' hits instead")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    if args.summary:
        summary(args.summary)
    elif args.run and args.trials:
        probe(args.run, args.trials)
    else:
        parser.error("give a run directory and trials, or --summary FILES")
        sys.exit(2)


if __name__ == "__main__":
    main()
