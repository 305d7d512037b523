"""Reports: the HTML page, its numbers, trends, regression detection, nightly runs, Chromium."""

from __future__ import annotations

import datetime as dt
import io
import json
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from placebench.cli import main
from placebench.evaluation.acceptance import summarize
from placebench.report.html_report import write_report
from placebench.report.nightly import load_nightly, run_nightly
from placebench.report.regression import newcombe, regressions

OBJECTS = {"cracker_box": "simple", "tuna_can": "simple", "mug": "complex", "drill": "complex"}


def synthetic_run(path: Path, placed: int, trials: int = 100, seed: int = 0) -> dict:
    """A result directory with ``placed`` placing successes out of ``trials``."""
    rng = np.random.default_rng(seed)
    success = np.zeros(trials, dtype=bool)
    success[rng.choice(trials, placed, replace=False)] = True
    names = list(OBJECTS)
    rows = []
    for t in range(trials):
        obj = names[t % len(names)]
        ok = bool(success[t])
        rows.append(
            {
                "suite": "clutter",
                "group": 0,
                "trial": t,
                "algo_stable_pose": "thesis",
                "algo_site": "any-reachable",
                "object": obj,
                "object_class": OBJECTS[obj],
                "clutter_level": [0, 4, 9][t % 3],
                "outcome": "success" if ok else "failure",
                "failure_stage": "" if ok else "place",
                "failure_reason": "" if ok else ["wrong_pose", "collision", "fell_off"][t % 3],
                "message": "",
                "placing": ok,
                "stable_pose": bool(t % 5),
                "surface_detection": True,
                "object_model": True,
                "base_approach": True,
                "time_total": float(rng.uniform(5, 12)),
                "time_model_object": float(rng.uniform(2, 4)),
                "time_place": float(rng.uniform(0.5, 2)),
                "git_revision": "abc123",
                "mujoco_version": "4.0.1",
                "benchmark_version": 1,
            }
        )
    table = pd.DataFrame(rows)
    summary = summarize(table, "clutter")
    path.mkdir(parents=True)
    table.to_parquet(path / "trials.parquet", index=False)
    (path / "summary.json").write_text(json.dumps(summary))
    (path / "config.toml").write_text("# suite clutter, fully resolved\ntrials = 100\n")
    return summary


class Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.cells: dict[tuple[str, str], str] = {}
        self.images: list[str] = []
        self._open: tuple[str, str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("alt") or "")
            assert (a.get("src") or "").startswith("data:image/png;base64,")  # embedded, no network
        if tag in ("script", "link"):
            raise AssertionError(f"the page must be self-contained, found <{tag}>")
        if "data-metric" in a and "data-field" in a and "data-suite" in a:  # the current run's numbers
            self._open = (str(a["data-metric"]), str(a["data-field"]))

    def handle_data(self, data: str) -> None:
        if self._open is not None:
            self.cells[self._open] = self.cells.get(self._open, "") + data

    def handle_endtag(self, tag: str) -> None:
        self._open = None


@pytest.fixture
def nights(tmp_path: Path) -> list[Path]:
    dirs = [tmp_path / n for n in ("2026-12-01", "2026-12-02", "2026-12-03")]
    synthetic_run(dirs[0], 80, seed=1)
    synthetic_run(dirs[1], 76, seed=2)  # noise
    synthetic_run(dirs[2], 45, seed=3)  # a planted regression
    return dirs


def test_the_page_holds_every_figure_and_the_summary_numbers(nights: list[Path], tmp_path: Path) -> None:
    page_path, _ = write_report(nights, tmp_path / "report")
    page = Page()
    page.feed(page_path.read_text())
    text = page_path.read_text()
    # Every run given is shown; the baseline is named with why it was chosen.
    assert "earlier run 2026-12-01: acceptance" in text
    assert "earlier run 2026-12-02: acceptance" in text
    assert "Baseline: <b>2026-12-02</b> (the run before the current one)" in text
    summary = json.loads((nights[-1] / "summary.json").read_text())
    for name, m in summary["groups"][0]["metrics"].items():
        assert page.cells[(name, "successes")] == str(m["successes"])
        assert page.cells[(name, "trials")] == str(m["trials"])
        assert page.cells[(name, "rate")] == f"{m['rate']:.1%}"
        assert page.cells[(name, "ci")] == f"[{m['ci_low']:.1%}, {m['ci_high']:.1%}]"
    for figure in (
        "placing by object class",
        "placing by object",
        "placing by clutter level",
        "failures by stage and reason",
        "time per stage",
    ):
        assert figure in page.images, figure
    assert any(i.startswith("trend placing simple: thesis defaults") for i in page.images)
    assert sum(i.startswith("trend ") for i in page.images) >= 6
    assert "held object struck" not in text  # these runs have no object_struck column


def test_the_failures_section_names_what_held_objects_struck(tmp_path: Path) -> None:
    run = tmp_path / "2026-12-04"
    synthetic_run(run, 80)
    table = pd.read_parquet(run / "trials.parquet")
    table["object_struck"] = ["shelf0" if t in (3, 4) else "" for t in table["trial"]]
    table.to_parquet(run / "trials.parquet", index=False)
    page_path, _ = write_report([run], tmp_path / "report")
    assert "held object struck the scene while held (object_struck, not judged): 2 of 100 trials" in (
        page_path.read_text()
    )


def test_a_planted_regression_is_flagged_and_noise_is_not(nights: list[Path], tmp_path: Path) -> None:
    s = [json.loads((d / "summary.json").read_text()) for d in nights]
    assert regressions(s[0], s[1]) == []  # 80 % -> 76 %: noise
    flagged = {c.metric for c in regressions(s[1], s[2])}  # 76 % -> 45 %
    assert "placing" in flagged
    assert "surface_detection" not in flagged
    _, found = write_report(nights, tmp_path / "report")
    text = (tmp_path / "report" / "regressions.txt").read_text()
    assert "placing" in text
    assert [c.metric for c in found if c.regression] == sorted(flagged, key=[c.metric for c in found].index)


def test_cli_fails_on_regression_only_when_asked(nights: list[Path], tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    args = ["report", *map(str, nights), "--out", str(tmp_path / "r")]
    assert main(args) == 0
    assert main([*args, "--fail-on-regression"]) == 1
    assert "REGRESSION clutter" in capsys.readouterr().out
    assert main(["report", *map(str, nights[:2]), "--out", str(tmp_path / "r2"), "--fail-on-regression"]) == 0
    assert (
        main(
            [
                "report",
                str(nights[2]),
                "--baseline",
                str(nights[0]),
                "--out",
                str(tmp_path / "r3"),
                "--fail-on-regression",
            ]
        )
        == 1
    )


def test_a_directory_that_is_no_result_is_named(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["report", str(tmp_path), "--out", str(tmp_path / "r")]) == 2
    assert "not a placebench result directory" in capsys.readouterr().err


def test_newcombe_interval_brackets_the_difference() -> None:
    low, high = newcombe(40, 100, 80, 100)
    assert low < -0.4 < high < 0
    low, high = newcombe(50, 100, 50, 100)
    assert low < 0 < high


def test_nightly_runs_indexes_and_reports_with_trends(tmp_path: Path) -> None:
    config = tmp_path / "nightly.toml"
    config.write_text(
        f'results = "{tmp_path / "results"}"\nworkers = 2\n[[suites]]\nname = "stable-pose"\ntrials = 3\n'
    )
    cfg = load_nightly(config)
    for day in (dt.date(2026, 12, 1), dt.date(2026, 12, 2)):
        page, changes = run_nightly(cfg, today=day)
    index = json.loads((tmp_path / "results" / "index.json").read_text())
    assert [n["date"] for n in index["nights"]] == ["2026-12-01", "2026-12-02"]
    assert page.is_file()
    text = page.read_text()
    assert "trend stable pose right: thesis defaults" in text  # a readable title
    assert "2026-12-01" in text
    assert "2026-12-02" in text
    assert changes
    assert not any(c.regression for c in changes)  # the same seeds: the same numbers


def test_nightly_config_errors_are_clear(tmp_path: Path) -> None:
    from placebench.config import ConfigError

    bad = tmp_path / "n.toml"
    bad.write_text("[[suites]]\ntrials = 3\n")
    with pytest.raises(ConfigError, match="needs name"):
        load_nightly(bad)
    bad.write_text("nonsense = 1\n[[suites]]\nname='basic'\n")
    with pytest.raises(ConfigError, match="unknown key"):
        load_nightly(bad)


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium installed (Debian: apt-get install chromium)")
def test_the_page_renders_in_headless_chromium(nights: list[Path], tmp_path: Path) -> None:
    from PIL import Image

    page, _ = write_report(nights, tmp_path / "report")
    shot = tmp_path / "shot.png"
    run = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1200,1600",
            "--enable-logging=stderr",
            "--v=0",
            f"--screenshot={shot}",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert shot.is_file(), run.stderr[-2000:]
    image = np.asarray(Image.open(io.BytesIO(shot.read_bytes())).convert("L"), dtype=float)
    assert image.std() > 10.0  # not blank: text, tables and plots
    assert (image < 128).mean() > 0.01
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert console == []


def test_rate_bars_draw_groups_placed_never_and_every_time() -> None:
    """A group at 0/3 or 10/10 had error bars of -6e-17, which matplotlib refused: the report crashed."""
    from placebench.report.figures import rate_bars

    table = pd.DataFrame({"object": ["a"] * 3 + ["b"] * 10, "placing": [False] * 3 + [True] * 10})
    assert rate_bars(table, "object", "placing", "placing by object").startswith(b"\x89PNG")
