"""Training survives signals and kills: SIGINT, SIGTERM and SIGHUP stop it cleanly even when
SIGINT is inherited as ignored (a background job), a second signal stops it at once, and a
SIGKILL in the middle of writing checkpoints leaves a run that resumes and evaluates."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from training_helpers import set_args

from agents.checkpoints import latest_checkpoint, read_state, run_model_folder
from tests.trainer_process import ROOT, trainer, wait_for

SMOKE = str(ROOT / "configs" / "smoke.yaml")
ROLLOUT = 8 * 128  # smoke.yaml: n_envs x n_steps env steps per PPO rollout
ENDLESS = ["--set", "train.total_timesteps=100000000", "--set", "train.checkpoint_interval=1024"]


def _has_checkpoint(run_dir: Path):
    return lambda: latest_checkpoint(run_dir / "checkpoints") is not None


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_signal_stops_training_cleanly_with_a_checkpoint(signum, tmp_path):
    """SIGINT is ignored by the launcher, as in a background job: the trainer's own handler
    still stops at the next step, saves a checkpoint of the last PPO update and exits with
    128 + signum; final/ is not written, summary.json and sessions.json say why."""
    run_dir = tmp_path / "run"
    with trainer(["--config", SMOKE, "--run-dir", str(run_dir), *ENDLESS], tmp_path) as proc:
        wait_for(_has_checkpoint(run_dir), proc, timeout=120)
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=60)
    name = signal.Signals(signum).name
    assert proc.returncode == 128 + signum, err
    assert "Traceback" not in err and f"stopped by {name}" in out
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["stopped_by"] == name and not summary["finished"]
    steps = summary["num_timesteps"]
    assert steps >= ROLLOUT and steps % ROLLOUT == 0  # the last update, not mid-rollout
    last = latest_checkpoint(run_dir / "checkpoints")
    assert read_state(last)["num_timesteps"] == steps
    assert not (run_dir / "final").exists()
    session = json.loads((run_dir / "sessions.json").read_text())[-1]
    assert session["stopped_by"] == name and session["to_steps"] == steps


def test_second_signal_stops_at_once(tmp_path):
    """Two signals before the clean stop is done: the second ends the process at once with its
    own exit code. Both are delivered while the trainer is SIGSTOPped; Python usually runs the
    handlers in signal-number order (SIGINT first), but on a loaded machine another thread may
    take one of them first, so the order is read from the trainer's messages."""
    run_dir = tmp_path / "run"
    with trainer(["--config", SMOKE, "--run-dir", str(run_dir), *ENDLESS], tmp_path) as proc:
        wait_for(_has_checkpoint(run_dir), proc, timeout=120)
        proc.send_signal(signal.SIGSTOP)
        proc.send_signal(signal.SIGINT)
        proc.send_signal(signal.SIGTERM)
        sent = time.monotonic()
        proc.send_signal(signal.SIGCONT)
        _, err = proc.communicate(timeout=30)
        elapsed = time.monotonic() - sent
    first, second = (
        (signal.SIGINT, signal.SIGTERM)
        if "SIGINT: stopping at the next step" in err
        else (signal.SIGTERM, signal.SIGINT)
    )
    assert proc.returncode == 128 + second, err
    assert (
        f"{first.name}: stopping at the next step" in err
        and f"{second.name}: a second stop signal, stopping at once" in err
    ), err
    assert elapsed < 5, f"took {elapsed:.1f} s to stop"
    assert not (run_dir / "summary.json").exists()  # no clean stop: ended at once


def test_signal_during_the_final_evaluation_writes_the_summary(tmp_path):
    """Training is done (final/ written), the post-training evaluation runs: SIGTERM ends it
    between episodes, no traceback, summary.json flagged."""
    run_dir = tmp_path / "run"
    args = ["--config", SMOKE, "--run-dir", str(run_dir), "--set", "train.total_timesteps=1024"]
    args += ["--set", "train.eval_interval=100000000", "--set", "train.eval_episodes=50"]
    with trainer(args, tmp_path) as proc:
        wait_for(lambda: read_state(run_dir / "final") is not None, proc, timeout=120)
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "Traceback" not in err
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["stopped_by"] == "SIGTERM" and summary["finished"]
    assert summary["num_timesteps"] == 1024 and summary["eval"] == {}


@pytest.mark.slow
def test_signal_during_the_search_leaves_the_ppo_checkpoint_and_resume_searches_again(tmp_path):
    """A config with an ``evolution`` section, stopped by SIGTERM while it searches: exit 143,
    no final/ (the run is not finished), the PPO checkpoint at total_timesteps kept and the
    generations run so far in evolution.json; ``--resume`` runs the whole search again from
    that checkpoint and finishes the run."""
    run_dir = tmp_path / "run"
    search = ["evolution.generations=200", "evolution.population=2", "evolution.episodes=1"]
    search += ["evolution.env={max_episode_seconds: 3.0}"]  # ~0.03 s per generation
    args = ["--config", SMOKE, "--run-dir", str(run_dir), "--set", "train.total_timesteps=1024"]
    args += ["--set", "train.eval_interval=100000000"]
    args += set_args(search)
    with trainer(args, tmp_path) as proc:
        for line in proc.stdout:  # the search reports each generation as it ends
            if line.startswith("generation 1/200"):
                break
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "Traceback" not in err and not (run_dir / "final").exists()
    assert read_state(latest_checkpoint(run_dir / "checkpoints"))["num_timesteps"] == 1024
    done = len(json.loads((run_dir / "evolution.json").read_text())["history"])
    assert 0 < done < 200
    assert not json.loads((run_dir / "summary.json").read_text())["finished"]
    resumed = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--resume", str(run_dir), "--no-progress"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=600,
    )
    assert resumed.returncode == 0, resumed.stderr
    assert read_state(run_dir / "final") is not None
    assert len(json.loads((run_dir / "evolution.json").read_text())["history"]) == 200
    assert json.loads((run_dir / "summary.json").read_text())["finished"]


def _writing(run_dir: Path) -> bool:
    """A checkpoint or final folder is being written (its hidden temporary folder exists)."""
    hidden = [*run_dir.glob(".*"), *run_dir.glob("checkpoints/.*")]
    return any(".tmp-" in p.name and p.is_dir() for p in hidden)


@pytest.mark.slow
def test_sigkill_while_writing_checkpoints_leaves_a_run_that_resumes_and_evaluates(tmp_path):
    """SAC with a large replay buffer (slow to write) and a checkpoint every 256 steps, killed
    with SIGKILL four times while a checkpoint is being written, resumed after each kill:
    the newest complete checkpoint is always loadable, resume finishes the run, evaluate.py
    --run works; a broken final/ falls back to the checkpoint."""
    run_dir = tmp_path / "run"
    config = ROOT / "configs" / "snake_sac.yaml"
    settings = [
        "train.total_timesteps=100000000",
        "train.checkpoint_interval=256",
        "train.eval_interval=100000000",
        "env.n_envs=4",
        "algo.net_arch=[16,16]",
        "algo.sac.buffer_size=100000",
        "algo.sac.learning_starts=100000000",  # no updates: the test is about the files
    ]
    sets = [a for s in settings for a in ("--set", s)]
    killed_mid_write = 0
    for attempt in range(4):
        args = ["--config", str(config), "--run-dir", str(run_dir), *sets]
        if attempt:
            args = ["--resume", str(run_dir)]
        before = latest_checkpoint(run_dir / "checkpoints")

        def new_checkpoint(before=before) -> bool:
            return latest_checkpoint(run_dir / "checkpoints") != before

        with trainer(args, tmp_path) as proc:
            wait_for(new_checkpoint, proc, timeout=120)
            wait_for(lambda: _writing(run_dir), proc, timeout=60, poll=0.002)
            proc.send_signal(signal.SIGKILL)
            proc.wait(timeout=30)
        killed_mid_write += _writing(run_dir)  # the temporary folder was left behind
        newest = latest_checkpoint(run_dir / "checkpoints")
        assert newest is not None and newest != before
        from stable_baselines3 import SAC

        model = SAC.load(newest / "model.zip", device="cpu")
        assert model.num_timesteps == read_state(newest)["num_timesteps"]
    assert killed_mid_write == 4
    steps = read_state(latest_checkpoint(run_dir / "checkpoints"))["num_timesteps"]
    finish = ["--resume", str(run_dir), "--set", f"train.total_timesteps={steps + 512}"]
    with trainer(finish, tmp_path) as proc:
        out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["finished"] and summary["num_timesteps"] == steps + 512
    assert not _writing(run_dir)  # leftovers of the kills were cleaned up
    assert run_model_folder(run_dir) == run_dir / "final"
    # A kill while final/ is written leaves it incomplete: evaluation falls back.
    model_zip = run_dir / "final" / "model.zip"
    model_zip.write_bytes(model_zip.read_bytes()[:100])
    assert run_model_folder(run_dir) == latest_checkpoint(run_dir / "checkpoints")
    report = tmp_path / "report"
    evaluate = [sys.executable, str(ROOT / "evaluate.py"), "--run", str(run_dir)]
    evaluate += ["--max-seconds", "1", "--out", str(report)]
    result = subprocess.run(evaluate, capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    metrics = json.loads((report / "metrics.json").read_text())
    assert "checkpoints" in json.dumps(metrics["controllers"])  # the checkpoint's model
