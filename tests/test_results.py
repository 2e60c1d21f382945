"""python -m evaluation.results: the pretrained runs against their baselines on a tiny budget,
the Markdown tables, verdicts, figures and the README section between its markers."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import pytest
from matplotlib.image import imread

from evaluation import EvaluationError
from evaluation.results import (
    BEGIN,
    END,
    episode_values,
    judge,
    main,
    replace_between_markers,
)
from evaluation.seeds import Target

ROOT = Path(__file__).resolve().parents[1]
TABLE = f"""
columns:
  - {{metric: convergence_time_s, statistic: median}}
  - {{metric: energy_per_m_j, statistic: mean}}
  - {{metric: time_to_finish_s, statistic: mean}}   # the batoid's: no snake episode reports it
runs:
  steer:
    run: {ROOT / "pretrained" / "snake_steer_ppo"}
    suite: paper
    baselines: [los, {{gains}}]
    targets:
      - {{metric: steady_state_mean_abs_cross_track_m, at_most: 5.0}}
      - {{metric: energy_per_m_j, relative_to: los-short, at_most: 1.05}}
"""


def test_results_on_a_tiny_budget(tmp_path, capsys):
    gains = tmp_path / "los-short.json"
    gains.write_text(json.dumps({"controller": "los", "gains": {"look_ahead_distance": 0.4}}))
    table = tmp_path / "results.yaml"
    table.write_text(TABLE.replace("{gains}", str(gains)))
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\n## Results\n\n{BEGIN}\nstale table\n{END}\n\n## After\n")
    page = tmp_path / "docs" / "results.md"
    argv = ["--table", str(table), "--episodes", "1", "--max-seconds", "5", "--readme"]
    argv += [str(readme), "--markdown", str(page), "--figures", str(tmp_path / "docs")]
    assert main([*argv, "--reports", str(tmp_path / "reports")]) == 0
    err = capsys.readouterr().err
    assert "steer: skipped 3 eel-like scenarios" in err  # trained on lateral undulation
    text = page.read_text()
    assert "### `steer`: suite `paper`, 3 episodes" in text
    overview_row = next(line for line in text.splitlines() if line.startswith("| `steer` |"))
    met, unresolved, missed = (int(n) for n in overview_row.split("|")[4:7])
    assert overview_row.startswith("| `steer` | `paper` | 3 |") and met + unresolved + missed == 2
    assert met >= 1 and text.index(overview_row) < text.index("### `steer`")
    for name in ("policy", "los", "los-short"):
        assert f"| `{name}` |" in text
    assert "| mean steady_state_mean_abs_cross_track_m <= 5 |" in text
    assert "**met** |" in text  # 5 m: every controller holds that
    assert "| mean energy_per_m_j / los-short's <= 1.05 |" in text
    assert "time_to_finish_s" not in text  # a column no controller of the run reports
    image = imread(tmp_path / "docs" / "results_steer.png")
    assert image[..., :3].std() > 0.05
    assert image.shape[1] == 2 * 4 * 110  # two panels (4 inches each at 110 dpi), not three
    assert "](results_steer.png)" in text
    new = readme.read_text()
    assert new.startswith("# title\n\n## Results\n\n" + BEGIN) and new.endswith(
        END + "\n\n## After\n"
    )
    assert "stale table" not in new and "](docs/results_steer.png)" in new
    doc = json.loads((tmp_path / "reports" / "steer" / "metrics.json").read_text())
    assert list(doc["controllers"]) == ["policy", "los", "los-short"]
    assert len(doc["scenarios"]) == 3


def test_runs_reevaluates_only_the_named_runs(tmp_path, capsys):
    """--runs evaluates the runs it names; the others' sections come from the stored
    results beside the page, and without them it refuses with one line."""
    run = ROOT / "pretrained" / "snake_steer_ppo"
    (tmp_path / "results.yaml").write_text(
        "columns: [{metric: energy_per_m_j, statistic: mean}]\n"
        f"runs:\n  a: {{run: {run}, suite: paper, baselines: [los]}}\n"
        f"  b: {{run: {run}, suite: paper, baselines: [los]}}\n"
    )
    readme = tmp_path / "README.md"
    readme.write_text(f"{BEGIN}\n{END}\n")
    page = tmp_path / "docs" / "results.md"
    argv = ["--table", str(tmp_path / "results.yaml"), "--episodes", "1", "--max-seconds", "3"]
    argv += ["--readme", str(readme), "--markdown", str(page), "--figures", str(tmp_path / "docs")]
    argv += ["--reports", str(tmp_path / "reports")]
    assert main([*argv, "--runs", "a"]) == 2  # nothing stored for b yet
    assert "no stored results of ['b']" in capsys.readouterr().err
    assert main(argv) == 0
    stored = json.loads(page.with_suffix(".json").read_text())
    assert set(stored) == {"a", "b"} and stored["b"]["figure"] == "results_b.png"
    stored["b"]["controllers"]["policy"]["converged"] = 0.123  # marks b's stored section
    page.with_suffix(".json").write_text(json.dumps(stored))
    assert main([*argv, "--runs", "a"]) == 0
    text = page.read_text()
    a, b = text.split("### `b`")
    assert "| `policy` | 12% |" in b and "12%" not in a  # b from the store, a evaluated
    assert "](results_b.png)" in b and "](docs/results_b.png)" in readme.read_text()
    stored = json.loads(page.with_suffix(".json").read_text())
    stored["a"]["controllers"]["policy"]["converged"] = 0.456  # marks a's stored section too
    page.with_suffix(".json").write_text(json.dumps(stored))
    assert main([*argv, "--stored"]) == 0  # evaluates nothing: both sections from the store
    a, b = readme.read_text().split("### `b`")
    assert "| `policy` | 46% |" in a and "| `policy` | 12% |" in b
    assert "Generated by `python -m evaluation.results --stored`" in a
    assert main([*argv, "--stored", "--runs", "a"]) == 2
    assert "--stored evaluates no run" in capsys.readouterr().err


def test_verdicts_respect_the_interval():
    target = Target("convergence_time_s", "median", 20.0, at_most=True)
    assert judge([10.0, 11.0, 12.0, 13.0], None, target)["verdict"] == "met"
    assert judge([30.0, 31.0, 32.0, 33.0], None, target)["verdict"] == "missed"
    assert judge([10.0, 30.0, 12.0, 33.0], None, target)["verdict"] == "not resolved"
    # A median counts an episode that never converged as the worst.
    judged = judge([10.0] + [None] * 9, None, target)
    assert math.isinf(judged["value"]) and judged["verdict"] == "missed"
    ratio = Target("convergence_time_s", "median", 0.75, at_most=True, relative_to="los")
    judged = judge([10.0, 10.5, 11.0, 9.5], [20.0, 21.0, 22.0, 19.0], ratio)
    assert judged["value"] == pytest.approx(0.5) and judged["verdict"] == "met"


def test_a_scenario_target_judges_that_scenarios_episodes_only():
    def result(name, times):
        episodes = [{"convergence_time_s": t} for t in times]
        return SimpleNamespace(
            scenario=SimpleNamespace(name=name), runs={"policy": SimpleNamespace(episodes=episodes)}
        )

    results = [result("slow", [10.0, 11.0]), result("fast", [30.0, 31.0, 32.0])]
    assert episode_values(results, "policy", "convergence_time_s", "fast") == [30.0, 31.0, 32.0]
    assert len(episode_values(results, "policy", "convergence_time_s")) == 5
    with pytest.raises(EvaluationError, match="scenario 'other' is not in the suite"):
        episode_values(results, "policy", "convergence_time_s", "other")


BAD_TABLES = {
    "unknown metric": "columns: [{metric: speed, statistic: mean}]\nruns: {a: {}}\n",
    "unknown statistic": "columns: [{metric: energy_j, statistic: mode}]\nruns: {a: {}}\n",
    "no runs": "columns: [{metric: energy_j, statistic: mean}]\nruns: {}\n",
    "target without bound": (
        "columns: [{metric: energy_j, statistic: mean}]\n"
        "runs: {a: {targets: [{metric: energy_j}]}}\n"
    ),
    "target relative to no baseline": (
        "columns: [{metric: energy_j, statistic: mean}]\n"
        f"runs: {{a: {{run: {ROOT / 'pretrained' / 'snake_steer_ppo'}, baselines: [los], "
        "targets: [{metric: energy_j, relative_to: ilos, at_most: 1}]}}\n"
    ),
    "not YAML": "columns: [\n",
}


@pytest.mark.parametrize("case", list(BAD_TABLES))
def test_a_bad_table_exits_2_with_one_line(case, tmp_path, capsys):
    table = tmp_path / "results.yaml"
    table.write_text(BAD_TABLES[case])
    assert main(["--table", str(table), "--readme", str(tmp_path / "README.md")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err, err


def test_the_readme_needs_its_markers():
    with pytest.raises(EvaluationError, match="needs one"):
        replace_between_markers("no markers", "body", "README.md")
    assert replace_between_markers(f"a{BEGIN}x{END}b", "new", "R") == f"a{BEGIN}\nnew\n{END}b"


def test_targets_may_be_an_evaluation_seeds_targets_file(tmp_path):
    from evaluation.results import load_table

    (tmp_path / "targets.yaml").write_text(
        "targets:\n  - {metric: energy_j, statistic: median, relative_to: los, at_most: 1.1}\n"
    )
    (tmp_path / "results.yaml").write_text(
        "columns: [{metric: energy_j, statistic: mean}]\n"
        "runs: {a: {baselines: [los], targets: targets.yaml}}\n"
    )
    _, (run,) = load_table(tmp_path / "results.yaml")
    assert run.targets == (Target("energy_j", "median", 1.1, True, "los"),)
    assert run.run == tmp_path / "a" and run.baselines == ("los",)
