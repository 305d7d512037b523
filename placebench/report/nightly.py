"""``placebench nightly --config FILE``: run the listed suites, index the night, report with trends.

The configuration (TOML)::

    results = "results"          # where nights go (results/<date>-<revision>/)
    workers = 2                  # optional, default: the cores
    fail_on_regression = true    # exit 1 when a metric dropped significantly against last night
    [[suites]]
    name = "basic"
    trials = 20                  # optional, default: the suite's
    seed = 0                     # optional
    algo = ["stable_pose=thesis,bbox"]   # optional
    stacks = ["thesis", "best"]          # optional: named stacks (stacks/*.toml), same trials

Each night's suites go to ``results/<date>-<revision>/<suite>/``; ``results/index.json`` lists the
nights in order; the night's report (``results/<date>-<revision>/report/index.html``) shows the
trends over every indexed night and the regressions against the previous one. Cron or CI runs it
as one command.
"""

from __future__ import annotations

import datetime as dt
import json
import logging
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from placebench.atomic_io import atomic_write
from placebench.config import ConfigError, load_suite
from placebench.constants import BENCHMARK_VERSION
from placebench.exceptions import PlacebenchError
from placebench.report.html_report import write_report
from placebench.report.regression import Change
from placebench.runner.executor import ExecutorKind
from placebench.runner.progress import Progress
from placebench.runner.suite_runner import RunOptions, algorithm_groups, run_suite
from placebench.versions import git_revision

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class NightlySuite:
    """One suite of the night."""

    name: str
    trials: int | None = None
    seed: int | None = None
    algo: tuple[str, ...] = ()
    stacks: tuple[str, ...] = ()


@dataclass(frozen=True)
class NightlyConfig:
    """The nightly configuration (see the module docstring)."""

    results: Path
    suites: tuple[NightlySuite, ...]
    workers: int | None = None
    fail_on_regression: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


def load_nightly(path: Path) -> NightlyConfig:
    """Reads and checks a nightly configuration, every suite and algorithm of it included.

    Raises:
        ConfigError: Naming the file, the key and what is valid.
        InvalidChoiceError, PluginError: For an unknown suite or algorithm.
    """
    try:
        data = tomllib.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read the nightly configuration: {exc}") from None
    known = {"results", "workers", "fail_on_regression", "suites"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(f"{path}: unknown key(s) {unknown}; valid keys: {', '.join(sorted(known))}")
    results = data.get("results", "results")
    if not isinstance(results, str) or not results:
        raise ConfigError(f"{path}: results must be a directory name (a string), got {results!r}")
    workers = _integer(data.get("workers"), f"{path}: workers", 1)
    fail = data.get("fail_on_regression", False)
    if not isinstance(fail, bool):
        raise ConfigError(f"{path}: fail_on_regression must be true or false, got {fail!r}")
    suites = data.get("suites")
    if not isinstance(suites, list) or not suites or not all(isinstance(s, dict) for s in suites):
        raise ConfigError(f"{path}: needs at least one [[suites]] table with a name")
    parsed = []
    for i, s in enumerate(suites):
        where = f"{path}: [[suites]] #{i + 1}"
        bad = sorted(set(s) - {"name", "trials", "seed", "algo", "stacks"})
        if bad or "name" not in s:
            raise ConfigError(f"{where} needs name and may set trials, seed, algo, stacks; got {sorted(s)}")
        algo = s.get("algo", [])
        if not isinstance(algo, list) or not all(isinstance(a, str) for a in algo):
            raise ConfigError(f"{where}: algo must be a list of 'stage=name' strings, got {algo!r}")
        stacks = s.get("stacks", [])
        if not isinstance(stacks, list) or not all(isinstance(a, str) for a in stacks):
            raise ConfigError(
                f"{where}: stacks must be a list of stack names (stacks/*.toml), got {stacks!r}"
            )
        if not isinstance(s["name"], str):
            raise ConfigError(f"{where}: name must be a suite name (a string), got {s['name']!r}")
        suite = NightlySuite(
            s["name"],
            _integer(s.get("trials"), f"{where}: trials", 1),
            _integer(s.get("seed"), f"{where}: seed", 0),
            tuple(algo),
            tuple(stacks),
        )
        try:
            load_suite(suite.name)  # a name from tasks/ only; unknown names list the valid ones
            algorithm_groups(suite.algo, suite.stacks)
        except PlacebenchError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        parsed.append(suite)
    names = [s.name for s in parsed]
    if len(set(names)) != len(names):
        raise ConfigError(
            f"{path}: a suite is listed twice ({', '.join(names)}); each goes to its own directory"
        )
    return NightlyConfig(Path(results), tuple(parsed), workers, fail)


def _integer(value: Any, where: str, low: int) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(f"{where} must be an integer >= {low}, got {value!r}")
    return value


def run_nightly(
    cfg: NightlyConfig,
    today: dt.date | None = None,
    progress: Callable[[Progress], None] | None = None,
    executor: ExecutorKind = ExecutorKind.LOCAL,
    address: str | None = None,
) -> tuple[Path, list[Change]]:
    """Runs the night; returns the report's path and the changes against the previous night."""
    day = (today or dt.datetime.now(dt.UTC).date()).isoformat()
    revision = git_revision() or "norev"
    night = f"{day}-{revision}"
    root = cfg.results
    out = root / night
    for suite in cfg.suites:
        target = out / suite.name
        run_suite(
            RunOptions(
                suite.name,
                target,
                trials=suite.trials,
                master_seed=suite.seed,
                workers=cfg.workers,
                algorithms=suite.algo,
                stacks=suite.stacks,
                resume=(target / "run.json").is_file(),
                executor=executor,
                address=address,
            ),
            progress,
        )
    index_path = root / "index.json"
    index = json.loads(index_path.read_text()) if index_path.is_file() else {"nights": []}
    index["nights"] = [n for n in index["nights"] if n["night"] != night]
    index["nights"].append(
        {"night": night, "date": day, "revision": revision, "suites": [s.name for s in cfg.suites]}
    )
    index["nights"].sort(key=lambda n: (n["date"], n["night"]))
    atomic_write(index_path, json.dumps(index, indent=1).encode())
    dirs = [
        root / n["night"] / s.name
        for s in cfg.suites
        for n in index["nights"]
        if (root / n["night"] / s.name / "summary.json").is_file()
    ]
    summaries = {d: _summary(d) for d in dirs}
    # Nights of another benchmark version are not comparable: the trends start at this version.
    dirs = _leave_out(
        dirs,
        [d for d in dirs if summaries[d].get("benchmark_version") != BENCHMARK_VERSION],
        "are of another benchmark version",
    )
    # Nights measured with another depth backend (another machine) are left out the same way.
    tonight = {s.name: _summary(out / s.name).get("depth_backend") for s in cfg.suites}
    dirs = _leave_out(
        dirs,
        [
            d
            for d in dirs
            if (b := summaries[d].get("depth_backend")) and tonight.get(d.name) and b != tonight[d.name]
        ],
        "used another depth backend",
    )
    # Trend ticks name each night by its date and revision (every night's directory is the suite's name).
    when = {n["night"]: f"{n['date']}\n{n.get('revision', '')}" for n in index["nights"]}
    return write_report(
        dirs, out / "report", labels=[f"{when.get(d.parent.name, d.parent.name)}" for d in dirs]
    )


def _leave_out(dirs: list[Path], other: list[Path], why: str) -> list[Path]:
    """``dirs`` without ``other``, saying which were left out of the trends and why."""
    if other:
        logger.warning(
            "%d earlier result(s) %s and are left out of the trends: %s",
            len(other),
            why,
            ", ".join(str(d) for d in other),
        )
    return [d for d in dirs if d not in other]


def _summary(result: Path) -> dict[str, Any]:
    data = json.loads((result / "summary.json").read_text())
    return data if isinstance(data, dict) else {}
