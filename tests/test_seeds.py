"""Across-seeds claims (evaluation/seeds.py): statistics, intervals, verdicts, inputs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from scipy import stats

import evaluate
from evaluation import EvaluationError
from evaluation.seeds import Target, aggregate, main, seed_statistic, verdict


def _document(policy_times: list[float | None], los_times: list[float], energy: float) -> dict:
    """A minimal metrics.json: one scenario, a policy and LOS on the same episode seeds."""
    seeds = list(range(len(los_times)))

    def episodes(times, e):
        return [
            {"seed": s, "convergence_time_s": t, "energy_per_m_j": e}
            for s, t in zip(seeds, times, strict=True)
        ]

    return {
        "suite": "randomized",
        "scenarios": [{"name": "random-00", "seeds": seeds}],
        "results": {
            "policy": {"random-00": {"episodes": episodes(policy_times, energy)}},
            "los": {"random-00": {"episodes": episodes(los_times, 60.0)}},
        },
    }


def _write(tmp_path: Path, documents: list[dict]) -> list[Path]:
    paths = []
    for k, document in enumerate(documents):
        folder = tmp_path / f"seed-{k}"
        folder.mkdir()
        (folder / "metrics.json").write_text(json.dumps(document))
        paths.append(folder)
    return paths


def test_a_never_converging_episode_counts_as_slowest_in_the_median():
    assert seed_statistic([10.0, None, 30.0], "median") == 30.0
    assert seed_statistic([10.0, None, None], "median") == math.inf
    assert seed_statistic([10.0, None, 30.0], "mean") == 20.0


def test_ratios_to_the_baseline_are_averaged_over_seeds_with_a_t_interval(tmp_path):
    los = [20.0, 22.0, 24.0]  # median 22 s
    medians = [11.0, 13.2, 15.4]  # per seed: ratios 0.5, 0.6, 0.7
    documents = [_document([m - 1.0, m, m + 1.0], los, 62.0) for m in medians]
    target = Target("convergence_time_s", "median", 0.75, at_most=True, relative_to="los")
    out = aggregate(_write(tmp_path, documents), "policy", [target], ("energy_per_m_j",))
    result = out["targets"][0]
    assert result["per_seed"] == pytest.approx([0.5, 0.6, 0.7])
    half = stats.t.ppf(0.975, 2) * 0.1 / math.sqrt(3)
    assert result["ci95"] == pytest.approx([0.6 - half, 0.6 + half])
    assert result["verdict"] == "not resolved"  # 0.6 + 0.248 straddles 0.75
    energy = out["metrics"]["mean energy_per_m_j"]
    assert energy["mean"] == 62.0 and energy["baselines"] == {"los": 60.0}


def test_a_reference_evaluation_adds_its_controllers_as_baselines(tmp_path):
    documents = [_document([10.0, 12.0], [20.0, 22.0], 60.0) for _ in range(2)]
    reference = _document([15.0, 17.0], [20.0, 22.0], 50.0)
    reference["results"] = {"los-tuned": reference["results"]["policy"], **reference["results"]}
    # The reference keeps its own "policy" (one seed's, as evaluate.py --run --baseline
    # writes it): not a baseline, and not one of the seeds.
    (tmp_path / "ref").mkdir()
    (ref,) = _write(tmp_path / "ref", [reference])
    target = Target("convergence_time_s", "median", 1.0, at_most=True, relative_to="los-tuned")
    out = aggregate(_write(tmp_path, documents), "policy", [target], (), (ref,))
    assert out["metrics"]["median convergence_time_s"]["baselines"] == {
        "los": 21.0,
        "los-tuned": 16.0,
    }
    assert out["targets"][0]["per_seed"] == pytest.approx([11.0 / 16.0] * 2)
    assert out["targets"][0]["verdict"] == "met"  # identical seeds: a zero-width interval


def test_an_every_episode_target_is_missed_by_one_failed_episode(tmp_path):
    """converged at_least 1: a t interval could reach past 1; one failure decides instead."""
    times = [[10.0, 11.0], [10.0, None], [12.0, 11.0]]
    documents = [_document(t, [20.0, 22.0], 60.0) for t in times]
    for doc in documents:
        for e in doc["results"]["policy"]["random-00"]["episodes"]:
            e["converged"] = e["convergence_time_s"] is not None
    target = Target("converged", "mean", 1.0, at_most=False)
    out = aggregate(_write(tmp_path, documents), "policy", [target], ())
    assert out["targets"][0]["per_seed"] == [1.0, 0.5, 1.0]
    assert out["targets"][0]["verdict"] == "missed"
    (tmp_path / "ok").mkdir()
    fine = aggregate(_write(tmp_path / "ok", [documents[0]] * 2), "policy", [target], ())
    assert fine["targets"][0]["verdict"] == "met"


def test_a_scenario_target_takes_only_that_scenarios_episodes(tmp_path):
    """Two scenarios (as the gait suite's commanded speeds): the slow one's target sees its
    own episodes only; a ratio divides by the baseline's statistic in the same scenario."""
    documents = []
    for offset in (0.0, 2.0):  # two seeds
        document = _document([10.0 + offset, 12.0 + offset], [20.0, 22.0], 60.0)
        fast = _document([30.0 + offset, 50.0 + offset], [40.0, 60.0], 60.0)
        document["scenarios"].append({"name": "fast", "seeds": [0, 1]})
        for name in ("policy", "los"):
            document["results"][name]["fast"] = fast["results"][name]["random-00"]
        documents.append(document)
    paths = _write(tmp_path, documents)
    slow = Target("convergence_time_s", "mean", 12.5, at_most=True, scenario="random-00")
    ratio = Target("convergence_time_s", "mean", 1.0, True, relative_to="los", scenario="fast")
    out = aggregate(paths, "policy", [slow, ratio], ("convergence_time_s",))
    assert out["targets"][0]["per_seed"] == [11.0, 13.0]  # the slow scenario's means
    assert out["targets"][1]["per_seed"] == pytest.approx([40.0 / 50.0, 42.0 / 50.0])
    assert out["metrics"]["mean convergence_time_s"]["per_seed"] == [25.5, 27.5]  # all four
    assert out["targets"][0]["target"] == "mean convergence_time_s at random-00 <= 12.5"
    missing = Target("convergence_time_s", "mean", 1.0, True, scenario="nowhere")
    with pytest.raises(EvaluationError, match="scenario 'nowhere' is not in the evaluation"):
        aggregate(paths, "policy", [missing], ())


@pytest.mark.parametrize(
    ("interval", "at_most", "expected"),
    [
        ([0.5, 0.7], True, "met"),
        ([0.8, 0.9], True, "missed"),
        ([0.7, 0.8], True, "not resolved"),
        ([0.8, 0.9], False, "met"),
        ([0.5, 0.7], False, "missed"),
    ],
)
def test_a_target_is_met_only_when_the_whole_interval_is_on_its_side(interval, at_most, expected):
    target = Target("convergence_time_s", "median", 0.75, at_most)
    assert verdict(interval, sum(interval) / 2, target) == expected


def test_evaluations_of_other_episodes_are_refused(tmp_path, capsys):
    first = _document([10.0], [20.0], 60.0)
    other = _document([10.0], [20.0], 60.0)
    other["scenarios"][0]["seeds"] = [7]
    assert main([str(p) for p in _write(tmp_path, [first, other])]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "other scenarios or episode seeds" in err[0]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("targets: [{metric: bogus, at_most: 1}]", "metric must be one of"),
        ("targets: [{metric: energy_per_m_j}]", "exactly one of at_most, at_least"),
        ("targets: [{metric: energy_per_m_j, at_most: x}]", "must be a number"),
        ("targets: [{metric: energy_per_m_j, statistic: mode, at_most: 1}]", "statistic"),
        ("nothing: 1", "needs a 'targets' list"),
        ("targets: [{metric: energy_per_m_j, scenario: [a], at_most: 1}]", "scenario must be"),
    ],
)
def test_bad_targets_files_fail_with_one_line(tmp_path, capsys, text, match):
    targets = tmp_path / "targets.yaml"
    targets.write_text(text)
    (folder,) = _write(tmp_path, [_document([10.0], [20.0], 60.0)])
    assert main(["--targets", str(targets), str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0]


def test_reads_real_evaluations_and_writes_the_report(tmp_path, capsys):
    """Two evaluate.py runs of LOS (beside ILOS) on the same held-out episodes; LOS against
    itself in the target, so the ratio is exactly 1 on each 'seed'."""
    folders = []
    for k in range(2):
        out = tmp_path / f"eval-{k}"
        args = ["--controller", "los", "--baseline", "ilos", "--suite", "randomized"]
        assert evaluate.main([*args, "--max-seconds", "10", "--out", str(out)]) == 0
        folders.append(out)
    targets = tmp_path / "targets.yaml"
    targets.write_text(
        "subject: los\ntargets:\n"
        "  - {metric: energy_per_m_j, statistic: mean, relative_to: ilos, at_most: 1.05}\n"
    )
    capsys.readouterr()
    code = main(["--targets", str(targets), "--out", str(tmp_path / "seeds"), *map(str, folders)])
    assert code == 0
    document = json.loads((tmp_path / "seeds" / "seeds.json").read_text())
    assert document["seeds"] == 2 and document["episodes_per_seed"] == 10
    ratio = document["targets"][0]
    assert ratio["per_seed"][0] == ratio["per_seed"][1]  # the same episodes, deterministic
    assert (
        "| mean energy_per_m_j / ilos's <= 1.05 |" in (tmp_path / "seeds" / "seeds.md").read_text()
    )
