"""Two runs of the same trials, paired: what one version of the code gained and lost on the other.

Two runs of one suite with one master seed hold the same trials (a trial's seed derives from the
master seed, the suite and its index only), so a change of code, stack or plug-in between them
is measured trial by trial: the agreement table, the paired difference with its 95 % interval and
the exact McNemar test (:func:`placebench.report.compare.paired`), and the trials gained and lost
with how each ended on the other side. Comparing the two rates as independent samples (the
regression gate of ``report --baseline``, :mod:`placebench.report.regression`) ignores that
pairing and needs far larger differences to call one.

The runs must hold the same trials: the same suite, benchmark version and resolved suite settings
(trial count and description aside), and the same seed for every trial both finished.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from placebench.config import ConfigError
from placebench.evaluation.trial_row import StageMetric
from placebench.outcomes import ending_text
from placebench.replay.run_directory import RunDirectory
from placebench.report.compare import PairedComparison, check_columns, format_comparisons, paired

#: Suite settings two runs may differ in and still hold the same trials.
IGNORED_SETTINGS = ("trials", "description")
#: The McNemar p-value below which ``diff --fail-if-worse`` calls a loss real.
ALPHA = 0.05


class NotPairedError(ConfigError):
    """Two runs that do not hold the same trials (naming what differs)."""


@dataclass(frozen=True)
class TrialChange:
    """A trial whose outcome differs between the runs.

    Attributes:
        trial: The trial's index.
        object: The held object.
        before: How it ended in run A (:func:`~placebench.outcomes.ending_text`).
        after: How it ended in run B.
    """

    trial: int
    object: str
    before: str
    after: str


@dataclass(frozen=True)
class RunDiff:
    """Run B against run A on their shared trials.

    Attributes:
        a: Run A's directory.
        b: Run B's directory.
        metric: The per-trial success column compared.
        by: The column broken down by (None: overall only).
        comparisons: ``("all" or a value of ``by``, comparison)`` pairs, overall first.
        gained: Trials B succeeded in and A did not.
        lost: Trials A succeeded in and B did not.
    """

    a: str
    b: str
    metric: str
    by: str | None
    comparisons: tuple[tuple[Any, PairedComparison], ...]
    gained: tuple[TrialChange, ...]
    lost: tuple[TrialChange, ...]

    @property
    def overall(self) -> PairedComparison:
        """The comparison over every shared trial."""
        return self.comparisons[0][1]

    @property
    def worse(self) -> bool:
        """Whether B is worse than A with McNemar p below :data:`ALPHA`."""
        c = self.overall
        return c.trials > 0 and c.difference < 0 and c.p_value < ALPHA

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (``diff --json``)."""
        return {
            "a": self.a,
            "b": self.b,
            "metric": self.metric,
            "by": self.by,
            "comparisons": [{"group": str(value), **asdict(c)} for value, c in self.comparisons],
            "gained": [asdict(t) for t in self.gained],
            "lost": [asdict(t) for t in self.lost],
        }


def _settings(run: RunDirectory) -> dict[str, Any]:
    """The run's resolved suite settings that decide its trials."""
    return {k: v for k, v in run.settings.items() if k not in IGNORED_SETTINGS}


def _differences(a: Any, b: Any, key: str = "") -> list[str]:
    """The dotted keys where two settings tables differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[str] = []
        for k in sorted(set(a) | set(b)):
            out += _differences(a.get(k), b.get(k), f"{key}.{k}" if key else k)
        return out
    return [] if a == b else [f"{key} ({a!r} against {b!r})"]


def check_paired(a: RunDirectory, b: RunDirectory) -> None:
    """Checks two runs hold the same trials.

    Raises:
        NotPairedError: Naming the suite, version, settings or seeds that differ.
    """
    ia, ib = a.identity, b.identity
    for key in ("suite", "benchmark_version", "master_seed"):
        if ia.get(key) != ib.get(key):
            raise NotPairedError(
                f"{a.path} and {b.path} do not hold the same trials: {key} {ia.get(key)!r} against "
                f"{ib.get(key)!r} (diff pairs two runs of one suite, benchmark version and master seed)"
            )
    differ = _differences(_settings(a), _settings(b))
    if differ:
        raise NotPairedError(
            f"{a.path} and {b.path} do not hold the same trials: their suite settings differ in "
            + "; ".join(differ)
        )


def first_other_seed(a: pd.DataFrame, b: pd.DataFrame, shared: pd.Index) -> int | None:
    """The first of the ``shared`` trials (both tables indexed by trial) whose seed differs."""
    other = (a.loc[shared, "seed"].astype(str) != b.loc[shared, "seed"].astype(str)).to_numpy()
    return int(shared[other][0]) if other.any() else None


def _table(run: RunDirectory, group: int, metric: str, by: str | None) -> pd.DataFrame:
    """The run's finished rows of ``group``, by trial."""
    groups = len(run.identity["groups"])
    if not 0 <= group < groups:
        raise ConfigError(f"group {group}: {run.path} has groups 0 to {groups - 1}")
    table = run.store.table()
    if table.empty:
        raise ConfigError(f"{run.path} has no finished trial")
    check_columns(metric, by, table)
    return table[table["group"] == group].set_index("trial")


def diff_runs(
    path_a: str | Path,
    path_b: str | Path,
    metric: str = StageMetric.PLACING.value,
    by: str | None = None,
    groups: tuple[int, int] = (0, 0),
) -> RunDiff:
    """Run B against run A, trial by trial.

    Args:
        path_a: Run A's directory (the baseline).
        path_b: Run B's directory.
        metric: The per-trial success column (a :class:`StageMetric` value).
        by: Also break the comparison down by this column of the trials table (A's values).
        groups: The algorithm group of each run compared (``compare`` runs hold several).

    Raises:
        ConfigError: If a directory is not a run, has no finished trial or no such group, or
            the column names are not valid (listing the valid ones).
        NotPairedError: If the runs do not hold the same trials.
    """
    a, b = RunDirectory(path_a), RunDirectory(path_b)
    check_paired(a, b)
    ta, tb = _table(a, groups[0], metric, by), _table(b, groups[1], metric, by)
    shared = ta.index.intersection(tb.index)
    if len(shared) == 0:
        raise NotPairedError(f"{a.path} and {b.path} have no finished trial in common")
    first = first_other_seed(ta, tb, shared)
    if first is not None:
        raise NotPairedError(
            f"{a.path} and {b.path} do not hold the same trials: trial {first}'s seed differs "
            f"({ta.loc[first, 'seed']} against {tb.loc[first, 'seed']})"
        )
    ta, tb = ta.loc[shared], tb.loc[shared]
    comparisons: list[tuple[Any, PairedComparison]] = [("all", paired("A", "B", ta[metric], tb[metric]))]
    if by is not None:
        for value, index in ta.groupby(by, sort=True).groups.items():
            comparisons.append((value, paired("A", "B", ta.loc[index, metric], tb.loc[index, metric])))
    both = pd.concat([ta[metric].rename("a"), tb[metric].rename("b")], axis=1).dropna()
    x, y = both["a"].astype(bool), both["b"].astype(bool)

    def changes(which: pd.Series) -> tuple[TrialChange, ...]:
        return tuple(
            TrialChange(int(t), str(ta.loc[t, "object"]), ending_text(ta.loc[t]), ending_text(tb.loc[t]))
            for t in which[which].index
        )

    return RunDiff(str(a.path), str(b.path), metric, by, tuple(comparisons), changes(~x & y), changes(x & ~y))


def format_diff(diff: RunDiff) -> str:
    """The diff as terminal text: the paired table, then the trials gained and lost."""
    lines = [
        f"A = {diff.a}",
        f"B = {diff.b}",
        format_comparisons(list(diff.comparisons), diff.by, diff.metric),
    ]
    for title, trials in (("gained by B", diff.gained), ("lost by B", diff.lost)):
        lines.append(f"{title}: {len(trials)}")
        lines += [f"  trial {t.trial:4d} {t.object:<20s} A {t.before:<34s} B {t.after}" for t in trials]
    return "\n".join(lines)
