"""A learned placing decision against the thesis's and the clearance-aware ones, on identical trials.

The decision environment (``placebench/PlaceDecision-v0``) runs each trial's Modules 0-4 with the
thesis's plug-ins and lets a policy choose the stable pose, site and roll. ``PoseBandit``
(:mod:`placebench.env.baselines`) is trained with full information on training trials (every
candidate pose of trials ``--train-from`` .. ``--train-from + --train - 1`` tried once), then the
three policies run on the test trials 0 .. ``--test - 1``:

- ``thesis``: pose 0, site 0 of ``any-reachable``, the placer's roll order (the thesis exactly);
- ``clearance``: the same with the ``clearance`` site selection;
- ``bandit``: the bandit's pose, then as ``thesis``.

Training and test trials are disjoint (different trial indices of the same suite and master seed).
Prints each paired comparison against ``thesis`` (McNemar) and one JSON line as its last line.

Usage: MUJOCO_GL=egl python benchmarks/bench_decisions.py [--suite basic] [--train 40] [--test 40]
       [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
import pandas as pd

from placebench.env.baselines import PoseBandit, thesis_action
from placebench.report.compare import paired


def _episode(job: tuple[str, int, str, tuple[int, int, int] | None, str | None]) -> dict[str, Any]:
    """One trial: reset, then one decision (None: every candidate pose, for training)."""
    import gymnasium as gym

    import placebench.env  # noqa: F401  (registers the environments)

    suite, trial, sites, action, policy = job
    env = gym.make("placebench/PlaceDecision-v0", suite=suite, sites=sites)
    obs, _ = env.reset(seed=trial)
    if action is None:  # training: each candidate pose of this trial, from the same start
        out = []
        for k in range(int(np.sum(obs["pose_mask"]))):
            if k:
                obs, _ = env.reset(seed=trial)
            _, reward, *_ = env.step(np.array([k, 0, 0]))
            out.append({"trial": trial, "pose": k, "features": obs["poses"][k].tolist(), "reward": reward})
        return {"trial": trial, "tried": out}
    _, reward, *_ = env.step(np.asarray(action))
    seen = {k: np.asarray(v).tolist() for k, v in obs.items() if k in ("poses", "pose_mask")}
    return {"trial": trial, "reward": reward, "policy": policy, "obs": seen}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="basic")
    parser.add_argument("--train", type=int, default=40, help="training trials")
    parser.add_argument("--train-from", type=int, default=100000, help="first training trial index")
    parser.add_argument("--test", type=int, default=40, help="test trials (0 .. N-1)")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    t0 = time.perf_counter()
    train = range(args.train_from, args.train_from + args.train)
    with ProcessPoolExecutor(args.workers) as pool:
        tried = [
            row
            for r in pool.map(_episode, [(args.suite, t, "any-reachable", None, None) for t in train])
            for row in r["tried"]
        ]
        features = np.array([r["features"] for r in tried])
        rewards = np.array([r["reward"] for r in tried])
        bandit = PoseBandit().fit(features, rewards)
        test = range(args.test)
        start = tuple(int(v) for v in thesis_action())
        jobs = [(args.suite, t, "any-reachable", start, "thesis") for t in test]
        jobs += [(args.suite, t, "clearance", start, "clearance") for t in test]
        results = list(pool.map(_episode, jobs))
        # The bandit sees what the thesis's run saw (the same trial, the same start); where it
        # decides as the thesis does, the outcome is the thesis's (the runs are deterministic).
        thesis = {r["trial"]: r for r in results if r["policy"] == "thesis"}
        choices = {
            t: tuple(int(v) for v in bandit.act({k: np.array(v) for k, v in r["obs"].items()}))
            for t, r in thesis.items()
        }
        changed = [(args.suite, t, "any-reachable", c, "bandit") for t, c in choices.items() if c != start]
        bandit_runs = {r["trial"]: r for r in pool.map(_episode, changed)}
        for t in test:
            r = bandit_runs.get(t, {**thesis[t], "policy": "bandit"})
            results.append({**r, "policy": "bandit"})
    for r in results:
        r.pop("obs", None)
    table = pd.DataFrame(results).pivot(index="trial", columns="policy", values="reward").astype(bool)
    figures: dict[str, Any] = {
        "benchmark": "decisions",
        "suite": args.suite,
        "train_trials": args.train,
        "train_episodes": len(tried),
        "train_success_rate": round(float(rewards.mean()), 3),
        "test_trials": args.test,
        "rates": {p: round(float(table[p].mean()), 3) for p in table},
        "bandit_pose_choices": {
            str(k): int(v) for k, v in pd.Series([c[0] for c in choices.values()]).value_counts().items()
        },
        "bandit_changed_decisions": len(changed),
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    for other in ("clearance", "bandit"):
        c = paired("thesis", other, table["thesis"], table[other])
        figures[f"{other}_vs_thesis"] = {
            "difference": round(c.difference, 3),
            "ci": [round(c.ci_low, 3), round(c.ci_high, 3)],
            "only_thesis": c.only_a,
            "only_" + other: c.only_b,
            "mcnemar_p": round(c.p_value, 4),
        }
        print(f"{other} vs thesis: {figures[f'{other}_vs_thesis']}", file=sys.stderr, flush=True)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
