"""Smoke training: every shipped config trains a few thousand steps end to end; run folders,
TensorBoard tags, resume, determinism and config errors (exit code 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import train
from agents.callbacks import latest_checkpoint
from agents.config import load_config
from agents.registry import ENV_SPECS

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))

# Tiny settings: ~2,048 steps, frequent evaluation and checkpoints, short episodes.
TINY = [
    "train.total_timesteps=2048",
    "train.eval_interval=1024",
    "train.checkpoint_interval=1024",
    "env.n_envs=4",
    "env.kwargs.max_episode_seconds=5.0",
    "algo.net_arch=[16,16]",
    "algo.ppo.n_steps=128",
    "algo.ppo.batch_size=128",
    "algo.ppo.n_epochs=2",
    "algo.sac.learning_starts=256",
    "algo.sac.batch_size=64",
    "algo.sac.gradient_steps=1",
    "algo.sac.buffer_size=10000",
]


def tiny_overrides(config: Path) -> list[str]:
    """TINY, and evaluation on the env's first named scenario only."""
    first_scenario = ENV_SPECS[load_config(config).env.id].scenarios[0]
    extra = [f"train.eval_scenarios=[{first_scenario}]"]
    return [arg for item in TINY + extra for arg in ("--set", item)]


def run_train(args: list[str]) -> int:
    return train.main([*args, "--no-progress"])


def scalar_tags(run_dir: Path) -> dict[str, list[tuple[int, float]]]:
    events = EventAccumulator(str(next((run_dir / "tb").iterdir())))
    events.Reload()
    return {
        tag: [(e.step, e.value) for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]
    }


@pytest.mark.slow
@pytest.mark.parametrize("config", CONFIGS, ids=[c.stem for c in CONFIGS])
def test_shipped_config_trains_and_logs_every_metric_family(config, tmp_path):
    run_dir = tmp_path / "run"
    assert (
        run_train(["--config", str(config), "--run-dir", str(run_dir), *tiny_overrides(config)])
        == 0
    )
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["num_timesteps"] >= 2048 and not summary["interrupted"]
    assert summary["eval"]["mean_return"] == pytest.approx(summary["eval"]["mean_return"])  # finite
    for name in ("config.yaml", "git.txt", "final/model.zip"):
        assert (run_dir / name).exists(), name
    tags = scalar_tags(run_dir)
    for family in ("task/", "eval/", "baseline/"):
        assert any(t.startswith(family) for t in tags), f"no {family} tags in {sorted(tags)}"
    assert "task/mean_abs_cross_track_m" in tags and "baseline/mean_abs_cross_track_m" in tags
    assert latest_checkpoint(run_dir / "checkpoints") is not None


def test_resume_continues_steps_replay_buffer_and_tensorboard_run(tmp_path):
    config = ROOT / "configs" / "snake_sac.yaml"
    run_dir = tmp_path / "run"
    args = tiny_overrides(config)
    assert (
        run_train(
            [
                "--config",
                str(config),
                "--run-dir",
                str(run_dir),
                *args[:2],
                "--set",
                "train.total_timesteps=1024",
                *args[2:],
            ]
        )
        == 0
    )
    first = latest_checkpoint(run_dir / "checkpoints")
    assert json.loads((first / "state.json").read_text())["num_timesteps"] == 1024
    assert run_train(["--resume", str(run_dir), "--set", "train.total_timesteps=2048"]) == 0
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["num_timesteps"] == 2048 and summary["steps_this_session"] == 1024
    from stable_baselines3 import SAC

    model = SAC.load(latest_checkpoint(run_dir / "checkpoints") / "model.zip")
    model.load_replay_buffer(latest_checkpoint(run_dir / "checkpoints") / "replay_buffer.pkl")
    assert model.replay_buffer.size() * model.replay_buffer.n_envs == 2048  # both sessions' samples
    assert len(list((run_dir / "tb").iterdir())) == 1  # one TensorBoard run, continued
    steps = [s for s, _ in scalar_tags(run_dir)["eval/mean_return"]]
    assert steps == sorted(steps) and steps[-1] >= 2048


def test_same_config_and_seed_give_identical_metrics(tmp_path):
    config = ROOT / "configs" / "smoke.yaml"
    summaries, losses = [], []
    for k in range(2):
        run_dir = tmp_path / f"run{k}"
        args = [
            "--config",
            str(config),
            "--run-dir",
            str(run_dir),
            "--set",
            "train.total_timesteps=2048",
        ]
        assert run_train(args) == 0
        summary = json.loads((run_dir / "summary.json").read_text())
        summaries.append({k: summary[k] for k in ("task", "eval", "baseline", "num_timesteps")})
        losses.append(scalar_tags(run_dir)["train/value_loss"])
    assert summaries[0] == summaries[1]
    assert losses[0] == losses[1]


BAD_INPUTS = [
    ("missing file", ["--config", "no/such.yaml"], "no/such.yaml"),
    ("directory as file", ["--config", "configs"], "configs"),
    ("unknown env key", ["--set", "env.kwargs.flipper=1"], "env.kwargs.flipper"),
    ("unknown deep key", ["--set", "algo.ppo.n_step=64"], "algo.ppo.n_step"),
    ("unknown top key", ["--set", "trainer.steps=1"], "trainer"),
    ("wrong type", ["--set", "train.total_timesteps=lots"], "train.total_timesteps"),
    ("out of range", ["--set", "env.n_envs=0"], "env.n_envs"),
    ("env arg out of range", ["--set", "env.kwargs.control_period=-1"], "env.kwargs"),
    ("unknown env id", ["--set", "env.id=Kraken-v0"], "env.id"),
    ("unknown algorithm", ["--set", "algo.name=dqn"], "algo.name"),
    ("unknown scenario", ["--set", "train.eval_scenarios=[nowhere]"], "train.eval_scenarios"),
    ("bad override syntax", ["--set", "train.total_timesteps"], "--set"),
]


@pytest.mark.parametrize(("label", "args", "names"), BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
def test_bad_input_exits_2_with_one_line(label, args, names, capsys, tmp_path):
    if args[0] != "--config":
        args = ["--config", str(ROOT / "configs" / "smoke.yaml"), *args]
    assert run_train([*args, "--run-dir", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err, err
    assert not (tmp_path / "run").exists()


def test_yaml_syntax_error_names_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment:\n  name: x\n  seed: [0\n")
    result = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--config", str(bad)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert str(bad) in result.stderr and "line" in result.stderr


def test_help_documents_every_option():
    result = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--help"], capture_output=True, text=True
    )
    assert result.returncode == 0
    for option in ("--config", "--set", "--run-dir", "--resume", "Config reference"):
        assert option in result.stdout


def _config_keys(model, prefix: str = "") -> list[str]:
    from pydantic import BaseModel

    keys = []
    for name, field in model.model_fields.items():
        if isinstance(field.annotation, type) and issubclass(field.annotation, BaseModel):
            keys += _config_keys(field.annotation, f"{prefix}{name}.")
        else:
            keys.append(f"{prefix}{name}")
    return keys


def test_readme_config_reference_documents_every_key():
    from agents.config import Config

    readme = (ROOT / "README.md").read_text()
    reference = readme[readme.index("## Config reference") :]
    missing = [key for key in _config_keys(Config) if f"`{key}`" not in reference]
    assert not missing, f"keys missing from the README's config reference: {missing}"


def test_ctrl_c_saves_a_checkpoint_and_exits_cleanly(tmp_path):
    """SIGINT during learning: exit code 0, a checkpoint with the step count, summary flagged."""
    import signal
    import time

    run_dir = tmp_path / "run"
    args = [
        sys.executable,
        str(ROOT / "train.py"),
        "--config",
        str(ROOT / "configs" / "smoke.yaml"),
        "--run-dir",
        str(run_dir),
        "--set",
        "train.total_timesteps=10000000",
        "--no-progress",
    ]
    proc = subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path
    )
    deadline = time.monotonic() + 120
    while not list((run_dir / "checkpoints").glob("*/state.json")) and time.monotonic() < deadline:
        time.sleep(0.5)  # wait for the first periodic checkpoint: training is under way
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "interrupted" in out
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["interrupted"] and summary["num_timesteps"] >= 2048
    last = latest_checkpoint(run_dir / "checkpoints")
    assert (
        json.loads((last / "state.json").read_text())["num_timesteps"] == summary["num_timesteps"]
    )
