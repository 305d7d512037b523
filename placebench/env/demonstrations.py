"""The pipeline's successful trials as demonstrations, in robomimic's HDF5 layout.

``placebench demos --suite basic --trials N --out FILE.hdf5`` runs trials 0..N-1 with the thesis's
pipeline; each trial that places its object becomes ``data/demo_K``: ``obs/<key>`` (the Gymnasium
environment's observation keys, depth left out unless asked), ``actions`` (``joint_targets``
actions, :mod:`placebench.env.actions`), ``rewards`` (1 at the last step), ``dones``, and the
attributes ``num_samples``, ``trial``, ``seed``, ``object`` and ``final_object_pose`` (the judge's
final pose: position, quaternion w x y z). The file's ``data`` group holds ``total``, ``env_args``
(JSON: the environment id and its arguments, as robomimic expects), the suite, master seed, step
and versions. The file is readable with h5py alone.

How actions are taken from a trial: a :class:`DemoRecorder` joins the trial's controllers and, at
every ``step`` simulated seconds, records the observation and what the pipeline's servos are aimed
at (the holding arm's, torso's and head's position commands, the base controller's goal) at the
end of the step. The gripper action opens from the step in which the pipeline opened it; the
demonstration ends where the environment's episode would (the tool backed away from the object,
:mod:`placebench.env.release`), and replaying the actions in ``placebench/Place-v0`` (``action_mode=
"joint_targets"``, the same ``control_period``) reproduces the trial (tested: reward 1, the final
object pose within 1 cm).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from placebench.config import SuiteConfig
from placebench.env.episode import robot_observation
from placebench.env.release import Release
from placebench.env.targets import Targets
from placebench.env.trial_judge import JudgeNotes, trial_world
from placebench.evaluation.trial_world import TrialWorld
from placebench.geometry.pose import Pose
from placebench.pipeline.pipeline import Pipeline
from placebench.robot.names import Side
from placebench.seeding import Stream, stream_seed
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation

logger = logging.getLogger(__name__)

#: The Gymnasium id the demonstrations replay in.
ENV_ID = "placebench/Place-v0"


class DemoRecorder(Controller):
    """Samples observations and the servos' aims every ``step`` simulated seconds (read-only).

    Args:
        world: The trial's world.
        side: The holding arm.
        step: Simulated seconds between samples (the environment's control period).
    """

    def __init__(self, world: TrialWorld, side: Side, step: float) -> None:
        self._world, self._side, self._step = world, side, step
        self._idle = world.driver.base.pose()  # the base's target until it gets a goal
        self._next_obs = world.sim.time
        self._next_aim = world.sim.time + step
        self.observations: list[dict[str, NDArray[Any]]] = []
        self.aims: list[Targets] = []
        self.release_index: int | None = None
        self._release = Release()
        #: Whether the episode would be over (the tool clear of the object after the release).
        self.done = False

    def update(self, sim: Simulation) -> None:
        """Observes at each step's first tick and takes its aim at its last; follows the release.

        Run after the driver's controllers: the commands read are this tick's, each the
        reference for the tick's end. The release is checked where the environment checks it, at
        each step's end (the next step's first tick), by the same rule.
        """
        driver = self._world.driver
        gripper = driver.gripper(self._side)
        if self.release_index is None and gripper.last_open_time is not None and self.observations:
            self.release_index = len(self.observations) - 1  # opened during the latest step
            self._release.noted(gripper.last_open_time, float(gripper.controller.target_gap or 0.0))
        if self.done:
            return
        t = sim.time + 1e-9
        if t >= self._next_obs:
            if self._release.update(driver, self._side):
                self.done = True
                return
            self._next_obs += self._step
            self.observations.append(robot_observation(driver, self._side))
        if t + sim.control_period >= self._next_aim:
            self._next_aim += self._step
            self.aims.append(Targets.current(driver, self._side, self._idle))

    def demo(self) -> tuple[dict[str, NDArray[Any]], NDArray[np.float64]] | None:
        """Observations (K steps) and actions (K, 14) until the episode would be over (else None)."""
        if self.release_index is None or not self.done:
            return None
        k = len(self.observations)
        actions = np.stack([a.as_action() for a in self.aims[:k]])
        actions[self.release_index :, -1] = 1.0  # open from the step in which the gripper opened
        obs = {key: np.stack([o[key] for o in self.observations]) for key in self.observations[0]}
        return obs, actions


@dataclass(frozen=True)
class Demo:
    """One demonstration.

    Attributes:
        trial: The trial index.
        object: The held object's name.
        obs: Observations by key, each of shape (K, ...).
        actions: ``joint_targets`` actions, shape (K, 14).
        final_pose: The judge's final object pose.
    """

    trial: int
    object: str
    obs: dict[str, NDArray[Any]]
    actions: NDArray[np.float64]
    final_pose: Pose


def record_demo(suite: SuiteConfig, master_seed: int, trial: int, step: float) -> Demo | None:
    """Runs one trial with the thesis's pipeline; its demonstration if it placed the object."""
    world = trial_world(suite, master_seed, trial)
    recorder = DemoRecorder(world, world.side, step)
    world.sim.add_controller(recorder)
    notes = JudgeNotes(world)
    result = Pipeline().run(
        world.robot, world.side, stream_seed(master_seed, suite.name, trial, Stream.PIPELINE), notes
    )
    verdict = notes.verdict(result.place)
    demo = recorder.demo()
    if verdict is None or not verdict.success or demo is None:
        return None
    return Demo(trial, world.scene.truth.held_object, demo[0], demo[1], verdict.final)


def write_demos(
    suite: SuiteConfig,
    trials: int | Sequence[int],
    out: Path,
    master_seed: int | None = None,
    step: float = 0.01,
    progress: Callable[[int, int, int], None] | None = None,
) -> int:
    """Records trials and writes the successful ones; returns how many.

    Args:
        suite: The suite.
        trials: Trials to run: a count (trials 0 to ``trials`` - 1) or the trial indices.
        out: The HDF5 file (replaced).
        master_seed: The master seed (default: the suite's).
        step: Simulated seconds per step (the replaying environment's ``control_period``).
        progress: Called with (trials done, trials, demonstrations so far).
    """
    import h5py

    from placebench.versions import versions

    seed = suite.seed if master_seed is None else master_seed
    out.parent.mkdir(parents=True, exist_ok=True)
    count = 0
    with h5py.File(out, "w") as f:
        data = f.create_group("data")
        env_args = {
            "env_name": ENV_ID,
            "type": 4,
            "env_kwargs": {
                "suite": suite.name,
                "master_seed": seed,
                "action_mode": "joint_targets",
                "control_period": step,
                "image_size": [0, 0],
            },
        }
        data.attrs.update(
            {
                "env_args": json.dumps(env_args),
                "suite": suite.name,
                "master_seed": seed,
                "control_period": step,
                **versions(),
            }
        )
        total = 0
        indices = list(range(trials)) if isinstance(trials, int) else [int(t) for t in trials]
        for done, trial in enumerate(indices, start=1):
            demo = record_demo(suite, seed, trial, step)
            if demo is not None:
                g = data.create_group(f"demo_{count}")
                for key, values in demo.obs.items():
                    g.create_dataset(f"obs/{key}", data=values, compression="gzip")
                k = len(demo.actions)
                g.create_dataset("actions", data=demo.actions)
                rewards = np.zeros(k)
                rewards[-1] = 1.0
                g.create_dataset("rewards", data=rewards)
                g.create_dataset("dones", data=(rewards > 0).astype(np.int64))
                g.attrs.update(
                    {
                        "num_samples": k,
                        "trial": trial,
                        "seed": seed,
                        "object": demo.object,
                        "final_object_pose": np.concatenate(
                            [demo.final_pose.position, demo.final_pose.quaternion]
                        ),
                    }
                )
                total += k
                count += 1
            if progress is not None:
                progress(done, len(indices), count)
        data.attrs["total"] = total
    logger.info("wrote %d demonstrations of %d trials to %s", count, len(indices), out)
    return count
