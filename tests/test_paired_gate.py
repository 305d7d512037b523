"""The report's and nightly's regression gate: paired when two runs hold the same trials."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from placebench.evaluation.acceptance import summarize
from placebench.report.html_report import RunData, load_run, write_report
from placebench.report.paired_gate import paired_changes, run_changes
from placebench.report.regression import regressions

CONFIG = '# suite basic, fully resolved\ndescription = "x"\ntrials = 200\nseed = 0\nmode = "robot"\n'
GROUP = {"stable_pose": "thesis", "site": "any-reachable"}


def run_dir(path: Path, placed: np.ndarray, master_seed: int = 0, seeds: np.ndarray | None = None) -> Path:
    """A result directory (run.json, trials.parquet, summary.json) with these placing outcomes."""
    n = len(placed)
    seeds = np.arange(n) * 7 + master_seed if seeds is None else seeds
    table = pd.DataFrame(
        {
            "suite": "basic",
            "group": 0,
            "trial": np.arange(n),
            "seed": seeds.astype(str),
            "algo_stable_pose": "thesis",
            "algo_site": "any-reachable",
            "object": "cracker_box",
            "object_class": "simple",
            "outcome": np.where(placed, "success", "failure"),
            "failure_stage": np.where(placed, "", "place"),
            "failure_reason": np.where(placed, "", "wrong_pose"),
            "message": "",
            "time_total": 5.0,
            "placing": placed,
            "surface_detection": True,
            "object_model": True,
            "benchmark_version": 2,
        }
    )
    path.mkdir(parents=True)
    table.to_parquet(path / "trials.parquet", index=False)
    summary = summarize(table, "basic")
    (path / "summary.json").write_text(json.dumps(summary))
    (path / "config.toml").write_text(CONFIG)
    identity = {"suite": "basic", "config": CONFIG, "groups": [GROUP], "master_seed": master_seed}
    identity["trials"] = n
    (path / "run.json").write_text(json.dumps({"benchmark_version": 2, **identity}))
    return path


def _loaded(path: Path) -> RunData:
    return load_run(path)  # as the report reads a result directory


def _twelve_lost(tmp_path: Path, **current: object) -> tuple[Path, Path]:
    before = np.zeros(200, dtype=bool)
    before[np.random.default_rng(0).choice(200, 170, replace=False)] = True  # 85 %
    after = before.copy()
    after[np.flatnonzero(before)[:12]] = False  # 12 trials lost, none gained: 79 %
    return run_dir(tmp_path / "a", before), run_dir(tmp_path / "b", after, **current)  # type: ignore[arg-type]


def test_the_same_trials_are_compared_one_by_one(tmp_path: Path) -> None:
    a, b = _twelve_lost(tmp_path)
    # As independent rates, -6 points is within the noise.
    assert regressions(_loaded(a).summary, _loaded(b).summary) == []
    found = {c.metric: c for c in run_changes(_loaded(a), _loaded(b))}
    placing = found["placing"]
    assert placing.regression  # 12 discordant trials, all lost: exact McNemar p = 2 / 2**12
    assert placing.paired_trials == 200
    assert placing.p_value is not None
    assert abs(placing.p_value - 2 / 2**12) < 1e-12
    assert placing.ci_high < 0
    assert "McNemar p" in placing.describe()
    assert not found["surface_detection"].regression  # no trial changed
    _, changes = write_report([a, b], tmp_path / "report")
    assert [c.metric for c in changes if c.regression] == ["placing", "placing_simple"]
    assert "paired on 200 trials" in (tmp_path / "report" / "index.html").read_text()


def test_runs_of_other_trials_are_compared_as_independent_rates(tmp_path: Path) -> None:
    a, b = _twelve_lost(tmp_path, master_seed=1)  # another master seed: other trials
    found = run_changes(_loaded(a), _loaded(b))
    assert found
    assert not any(c.paired_trials for c in found)
    assert not any(c.regression for c in found)


def test_a_shared_trial_with_another_seed_unpairs_the_runs(tmp_path: Path) -> None:
    seeds = np.arange(200) * 7
    seeds[5] += 1
    a, b = _twelve_lost(tmp_path, seeds=seeds)
    assert paired_changes(_loaded(a).table, _loaded(b).table, "basic") is None
    assert not any(c.paired_trials for c in run_changes(_loaded(a), _loaded(b)))
