"""evaluate.py: suites x controllers -> metrics.json, report.md, plots and GIFs; bad input."""

from __future__ import annotations

import dataclasses
import io
import json
import shutil
import signal
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from matplotlib.image import imread
from PIL import Image
from training_helpers import TINY_RUN, set_args

import envs  # noqa: F401  (registers the env ids)
import evaluate
import train
from agents.config import dump_config, load_config
from agents.rollout import rollout
from agents.stopping import StopSignal, raising_stop_signals
from baselines.lqr import LQRPolicy
from envs.batoid.courses import NAMED_COURSES
from envs.snake.scenarios import PAPER_SCENARIOS
from evaluation import EvaluationError
from evaluation.controllers import NoisyPolicy, paper_controller
from evaluation.learned import load_run
from evaluation.plots import scenario_figure
from evaluation.report import metrics_document
from evaluation.runner import run_suite
from evaluation.suites import get_suite
from robots import robot_for_env

ROOT = Path(__file__).resolve().parents[1]
BATOID = "BatoidWaypoint-v0"

EPISODE_KEYS = {  # metrics.json: results[controller][scenario]["episodes"][j]
    "seed": int,
    "convergence_time_s": (float, type(None)),
    "converged": bool,
    "steady_state_mean_abs_cross_track_m": float,
    "steady_state_rms_cross_track_m": float,
    "mean_abs_cross_track_m": float,
    "max_abs_cross_track_m": float,
    "forward_velocity_m_s": float,
    "along_path_speed_m_s": float,
    "energy_j": (float, type(None)),
    "energy_per_m_j": (float, type(None)),
    "diverged": bool,
    "episode_return": float,
    "duration_s": float,
}
TOP_KEYS = {
    "schema_version": int,
    "created": str,
    "command": list,
    "env_id": str,
    "suite": str,
    "skipped_scenarios": list,
    "episodes_per_scenario": int,
    "seed": int,
    "max_seconds": (float, type(None)),
    "env_kwargs": dict,
    "subject": str,
    "baseline": (str, type(None)),
    "controllers": dict,
    "settings": dict,
    "metric_definitions": dict,
    "scenarios": list,
    "results": dict,
    "aggregates": dict,
    "comparison": (dict, type(None)),
    "files": dict,
}


def run_cli(argv: list[str], capsys) -> tuple[int, str]:
    """Exit code and stderr of ``evaluate.py argv`` (in-process)."""
    try:
        code = evaluate.main(argv)
    except SystemExit as exc:  # argparse errors
        code = exc.code
    return code, capsys.readouterr().err


def load_metrics(out: Path) -> dict:
    return json.loads((out / "metrics.json").read_text())


@pytest.fixture(scope="module")
def los_paper(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("los_paper")
    assert evaluate.main(["--controller", "los", "--suite", "paper", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    """A PPO run of the smoke config, 1024 steps."""
    run_dir = tmp_path_factory.mktemp("tiny") / "run"
    args = ["--config", str(ROOT / "configs/smoke.yaml"), "--run-dir", str(run_dir)]
    assert train.main([*args, *set_args(TINY_RUN), "--no-progress"]) == 0
    return run_dir


def test_los_converges_in_every_paper_scenario(los_paper):
    """RAM's trials (docs/snake.md#path-following-trials): LOS converges in all six (within
    60 s; steady mean abs(p_y) < 0.05 m)."""
    results = load_metrics(los_paper)["results"]["los"]
    assert sorted(results) == sorted(PAPER_SCENARIOS)
    for name, scenario in results.items():
        (m,) = scenario["episodes"]
        assert m["converged"] and not m["diverged"], name
        assert m["convergence_time_s"] <= 60.0, name
        assert m["steady_state_mean_abs_cross_track_m"] < 0.05, name
        assert m["steady_state_rms_cross_track_m"] >= m["steady_state_mean_abs_cross_track_m"]
        assert 0.05 < m["forward_velocity_m_s"] < 0.3, name
        assert m["energy_j"] > 0 and m["energy_per_m_j"] > 0, name


def test_metrics_json_schema(los_paper):
    doc = load_metrics(los_paper)
    for key, kind in TOP_KEYS.items():
        assert isinstance(doc[key], kind), key
    assert doc["subject"] == "los" and doc["baseline"] is None and doc["comparison"] is None
    assert [s["name"] for s in doc["scenarios"]] == list(doc["results"]["los"])
    for scenario in doc["scenarios"]:
        assert {"overrides", "env_kwargs", "seeds"} <= set(scenario)
        assert all(isinstance(s, int) for s in scenario["seeds"])
    for scenario in doc["scenarios"]:
        assert scenario["convergence_band_m"] == 0.1  # the snake task's band
    for result in doc["results"]["los"].values():
        assert set(result) == {"metrics", "episodes"}
        (episode,) = result["episodes"]
        assert set(episode) == set(EPISODE_KEYS)
        for key, kind in EPISODE_KEYS.items():
            assert isinstance(episode[key], kind), key
        for key, summary in result["metrics"].items():  # one episode: its own values
            assert set(summary) == {"mean", "std", "n"}
            assert summary["mean"] == (None if episode[key] is None else float(episode[key]))
    for key, agg in doc["aggregates"]["los"].items():
        assert set(agg) == {"mean", "std", "n", "ci95"} and isinstance(agg["n"], int)
        if agg["n"] >= 2:
            low, high = agg["ci95"]
            assert low <= agg["mean"] <= high, key
    assert doc["aggregates"]["los"]["converged"]["mean"] == 1.0
    assert set(doc["metric_definitions"]) >= set(EPISODE_KEYS) - {"seed"}


def test_every_plot_exists_and_is_not_blank(los_paper):
    plots = load_metrics(los_paper)["files"]["plots"]
    assert sorted(plots) == sorted(PAPER_SCENARIOS)
    report = (los_paper / "report.md").read_text()
    for path in plots.values():
        image = imread(los_paper / path)
        assert image.shape[0] > 300 and image[..., :3].std() > 0.05, path
        assert f"]({path})" in report


@pytest.mark.slow
def test_policy_vs_baseline_end_to_end(tiny_run, tmp_path, capsys):
    """The tiny run was trained on lateral undulation: the paper suite's eel-like trials are
    skipped (one line, in the report too) for the policy and the baseline alike, and kept with
    --all-gaits."""
    out = tmp_path / "report"
    argv = ["--run", str(tiny_run), "--suite", "paper", "--episodes", "1", "--max-seconds", "10"]
    code, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == 0, err
    lateral = [n for n, s in PAPER_SCENARIOS.items() if s.gait == "lateral"]
    assert err.count("[") >= len(lateral) == 3  # one progress line per scenario
    (skip,) = [line for line in err.splitlines() if line.startswith("skipped")]
    assert skip.startswith("skipped 3 eel-like scenarios: the policy was trained on lateral")
    doc = load_metrics(out)
    assert doc["skipped_scenarios"] == [skip]
    assert f"- {skip}." in (out / "report.md").read_text()
    assert doc["subject"] == "policy" and doc["baseline"] == "los"
    assert set(doc["results"]) == {"policy", "los"}
    for name in lateral:  # the same scenarios with the same seeds
        assert set(doc["results"]["los"]) == set(doc["results"]["policy"]) == set(lateral)
        runs = [doc["results"][c][name]["episodes"] for c in ("policy", "los")]
        assert [e["seed"] for e in runs[0]] == [e["seed"] for e in runs[1]]
    comparison = doc["comparison"]["steady_state_mean_abs_cross_track_m"]
    assert comparison["n"] == 3 and 0.0 <= comparison["probability_of_improvement"] <= 1.0
    assert comparison["verdict"] in ("better", "worse", "no significant difference")
    low, high = comparison["difference_ci95"]
    assert low <= comparison["mean_difference"] <= high
    report = (out / "report.md").read_text()
    summary = report.split("## Summary")[1].split("## Scenarios")[0]
    header = next(line for line in summary.splitlines() if line.startswith("| metric"))
    assert "| policy | los |" in header and "verdict" in header and "rel. diff." in header
    assert "| `steady_state_mean_abs_cross_track_m` |" in summary
    assert "Lower is better" in summary and "higher is better" in summary
    for path in doc["files"]["plots"].values():
        assert imread(out / path)[..., :3].std() > 0.05
    alone = tmp_path / "alone"
    code, err = run_cli([*argv, "--max-seconds", "2", "--no-baseline", "--out", str(alone)], capsys)
    assert code == 0, err
    doc = load_metrics(alone)
    assert set(doc["results"]) == {"policy"} and doc["baseline"] is None
    every = tmp_path / "all-gaits"
    code, err = run_cli([*argv, "--max-seconds", "2", "--all-gaits", "--out", str(every)], capsys)
    assert code == 0, err
    doc = load_metrics(every)
    assert doc["skipped_scenarios"] == [] and "skipped" not in err
    assert set(doc["results"]["policy"]) == set(doc["results"]["los"]) == set(PAPER_SCENARIOS)


@pytest.mark.slow
def test_model_zip_inside_and_outside_a_run_folder(tiny_run, tmp_path, capsys):
    inside = tiny_run / "final" / "model.zip"
    outside = tmp_path / "loose" / "model.zip"
    outside.parent.mkdir()
    shutil.copy(inside, outside)  # no config.yaml: default env arguments, PPO detected
    for model, label in ((inside, "normalization"), (outside, "PPO model")):
        out = tmp_path / model.parent.name
        args = ["--model", str(model), "--max-seconds", "2", "--out", str(out)]
        code, err = run_cli(args, capsys)
        assert code == 0, err
        assert label in load_metrics(out)["controllers"]["policy"]["description"]


def test_video_writes_an_animated_gif(tmp_path, capsys):
    out = tmp_path / "video"
    args = ["--controller", "los", "--max-seconds", "5", "--video", "--out", str(out)]
    code, err = run_cli(args, capsys)
    assert code == 0, err
    (path,) = load_metrics(out)["files"]["videos"].values()
    with Image.open(out / path) as gif:
        assert gif.n_frames == 11  # reset + every 5th of 50 steps
        assert np.asarray(gif.convert("RGB")).std() > 5
    assert f"]({path})" in (out / "report.md").read_text()


def test_lqr_completes_every_course(tmp_path, capsys):
    out = tmp_path / "lqr"
    code, err = run_cli(["--controller", "lqr", "--suite", "courses", "--out", str(out)], capsys)
    assert code == 0, err
    results = load_metrics(out)["results"]["lqr"]
    assert sorted(results) == ["line", "square", "zigzag"]
    for name, scenario in results.items():
        (m,) = scenario["episodes"]
        assert m["completed"] and m["time_to_finish_s"] > 0 and not m["diverged"], name


@pytest.fixture()
def config_only_run(tmp_path) -> Path:
    run = tmp_path / "empty-run"
    run.mkdir()
    dump_config(load_config(ROOT / "configs/smoke.yaml"), run / "config.yaml")
    return run


BAD_INPUTS = {
    "missing run folder": ["--run", "/nonexistent/run"],
    "run without a model": ["--run", "{config_only_run}"],
    "missing model": ["--model", "/nonexistent/model.zip"],
    "unknown suite": ["--controller", "los", "--suite", "courses"],
    "baseline of the other robot": ["--controller", "los", "--baseline", "lqr"],
    "env of the other robot": ["--controller", "ilos", "--env", BATOID],
    "same baseline": ["--controller", "los", "--baseline", "los"],
    "zero episodes": ["--controller", "los", "--episodes", "0"],
    "negative seed": ["--controller", "los", "--seed", "-1"],
    "no subject": ["--suite", "paper"],
    "two subjects": ["--controller", "los", "--model", "x.zip"],
    "all gaits for a paper controller": ["--controller", "los", "--all-gaits"],
    "no baseline and a baseline": ["--controller", "los", "--baseline", "ilos", "--no-baseline"],
    "unknown env of a model": ["--model", "{model_zip}", "--env", "Pond-v9"],
}


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_exits_2_with_one_line(case, config_only_run, tmp_path, capsys):
    model_zip = tmp_path / "loose-model.zip"  # outside any run folder
    model_zip.write_bytes(b"")
    argv = [
        a.format(config_only_run=config_only_run, model_zip=model_zip) for a in BAD_INPUTS[case]
    ]
    code, err = run_cli([*argv, "--out", str(tmp_path / "out")], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert "error" in err and "Traceback" not in err


def test_batoid_episode_metrics_fin_plot_and_reference_path(tmp_path):
    """A real LQR episode on the square: completion metrics, the course as reference path,
    the fin-command panel."""
    env = gym.make(BATOID, course="square")
    episode = rollout(env, LQRPolicy(env), seed=0)
    m = episode.metrics
    assert m["completed"] is True and m["time_to_finish_s"] == pytest.approx(m["duration_s"])
    assert m["energy_j"] > 0 and m["energy_per_m_j"] > 0
    assert episode.series["fin_amplitudes"].shape == (len(episode.series["time"]), 2)
    robot = robot_for_env(BATOID)
    reference = robot.reference_path(env, episode.series["position"])
    np.testing.assert_array_equal(reference, NAMED_COURSES["square"])
    path = scenario_figure(
        "square", {"lqr": episode}, reference, tmp_path / "square.png", 0.25, robot.command_panel
    )
    assert imread(path)[..., :3].std() > 0.05


def test_a_stop_signal_python_drops_is_raised_at_the_next_check(monkeypatch):
    """A signal whose raise lands where Python ignores exceptions (here a finalizer; in an
    evaluation, numba compiling through ctypes callbacks) still stops the run between
    episodes, without an "Exception ignored" report."""
    ignored = []
    monkeypatch.setattr(sys, "unraisablehook", ignored.append)

    class Finalized:
        def __del__(self):
            signal.raise_signal(signal.SIGTERM)

    with raising_stop_signals() as stop:
        Finalized()  # collected at once: the handler's raise is dropped
        assert stop.requested
        with pytest.raises(StopSignal):
            stop.raise_if_requested()
    assert ignored == []


def test_noisy_policy_adds_seeded_clipped_gaussian_noise():
    class Constant:
        resets = 0

        def reset(self):
            self.resets += 1

        def act(self, observation):
            return np.array([0.0, 0.9, -0.2, 0.5])

    low, high = -np.ones(4), np.ones(4)
    noisy = NoisyPolicy(Constant(), 0.3, low, high)
    episodes = []
    for _ in range(2):
        noisy.reset()
        episodes.append(np.array([noisy.act(None) for _ in range(4000)]))
    assert noisy.policy.resets == 2
    first = episodes[0]
    assert first.min() >= -1 and first.max() <= 1
    assert (first[:, 1] == 1).mean() > 0.3  # 0.9 + N(0, 0.3^2) clipped: P(> 1) = 0.37
    np.testing.assert_allclose(first[:, 0].std(), 0.3, rtol=0.05)
    np.testing.assert_allclose(first[:, 0].mean(), 0.0, atol=0.02)
    assert not np.array_equal(first, episodes[1])  # each episode its own stream ...
    again = NoisyPolicy(Constant(), 0.3, low, high)
    again.reset()
    np.testing.assert_array_equal(first[:10], [again.act(None) for _ in range(10)])  # ... seeded


def test_action_noise_evaluates_the_dithered_controller_beside_the_clean_one(tmp_path, capsys):
    def run(out):
        argv = ["--controller", "lqr", "--baseline", "lqr", "--action-noise", "0.5"]
        argv += ["--suite", "courses", "--max-seconds", "30", "--out", str(out)]
        code, err = run_cli(argv, capsys)
        assert code == 0, err
        return load_metrics(out)["results"]

    results = run(tmp_path / "a")
    assert sorted(results) == ["lqr", "lqr+noise0.5"]
    for scenario in ("line", "square", "zigzag"):
        (clean,) = results["lqr"][scenario]["episodes"]
        (noisy,) = results["lqr+noise0.5"][scenario]["episodes"]
        assert noisy["energy_j"] != clean["energy_j"], scenario
    assert run(tmp_path / "b") == results  # the same noise on every run


def test_a_controllers_env_overrides_are_its_own(tmp_path):
    """``run_suite`` runs each controller on the suite's env arguments with its own
    ``env_overrides`` over them (a run's ``env.eval_kwargs``): the same LQR on the line course,
    once with a 20 s episode limit, stops at 20 s unfinished; the other finishes. The metrics
    document records which controller ran with what."""
    lqr = paper_controller("lqr", BATOID)
    capped = dataclasses.replace(lqr, name="lqr-20s", env_overrides={"max_episode_seconds": 20.0})
    _, scenarios = get_suite(BATOID, "courses")
    line = tuple(s for s in scenarios if s.name == "line")
    (result,) = run_suite(BATOID, {}, [lqr, capped], line, 1, 0, log=io.StringIO())
    full, short = (result.runs[name].episodes[0] for name in ("lqr", "lqr-20s"))
    assert full["completed"] and full["duration_s"] > 20.0
    assert not short["completed"] and short["duration_s"] == pytest.approx(20.0)
    document = metrics_document(
        env_id=BATOID,
        suite="courses",
        controllers=[lqr, capped],
        baseline="lqr",
        env_kwargs={},
        episodes=1,
        seed=0,
        max_seconds=None,
        results=[result],
        plots={},
        videos={},
        command=[],
        created="",
    )
    assert document["controllers"]["lqr"]["env_overrides"] == {}
    assert document["controllers"]["lqr-20s"]["env_overrides"] == {"max_episode_seconds": 20.0}


def test_eval_kwargs_that_change_the_policys_spaces_are_refused(tmp_path):
    """A run whose ``env.eval_kwargs`` would change its env's observation (the batoid's
    ``fin_error_estimate`` adds four entries) does not load: one line names them."""
    run = tmp_path / "run"
    shutil.copytree(ROOT / "pretrained/batoid_sensing_residual_ppo", run)
    config = load_config(run / "config.yaml")
    config.env.eval_kwargs = {"fin_error_estimate": True}
    dump_config(config, run / "config.yaml")
    with pytest.raises(EvaluationError, match="env.eval_kwargs .*fin_error_estimate.* change"):
        load_run(run)
