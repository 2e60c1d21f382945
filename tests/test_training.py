"""Smoke training: every shipped config trains a few thousand steps end to end; run folders,
TensorBoard tags, resume, determinism and config errors (exit code 2, one line).

Signals and kills: tests/test_training_signals.py."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from training_helpers import set_args

import train
from agents.checkpoints import latest_checkpoint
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
    "train.torch_threads=1",  # xdist runs two workers on the two cores
]


TINY_EVOLUTION = ["evolution.generations=1", "evolution.population=2", "evolution.episodes=1"]


def tiny_overrides(config: Path) -> list[str]:
    """TINY (and TINY_EVOLUTION if the config searches), and evaluation on the env's first
    named scenario only."""
    loaded = load_config(config)
    first_scenario = ENV_SPECS[loaded.env.id].scenarios[0]
    extra = [f"train.eval_scenarios=[{first_scenario}]"]
    if loaded.evolution is not None:
        extra += TINY_EVOLUTION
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
    assert summary["num_timesteps"] >= 2048 and summary["finished"] and not summary["stopped_by"]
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


def test_train_kwargs_reach_the_training_robots_and_no_evaluation(tmp_path):
    """``env.train_kwargs`` are over ``env.kwargs`` in the training envs; the trained run is
    evaluated, beside its baselines, on kwargs (its policy with its eval_kwargs over them)."""
    from agents.training import make_vec_env
    from evaluation.learned import load_run

    config = ROOT / "configs" / "batoid_sensing_residual_ppo.yaml"
    train_set = ["--set", "env.train_kwargs={estimate_margin_sigmas_range: [1.0, 2.0]}"]
    overrides = [*tiny_overrides(config), *train_set]
    venv = make_vec_env(load_config(config, overrides[1::2]), seed=0)
    robots = venv
    while hasattr(robots, "venv"):
        robots = robots.venv
    assert robots.task.config.estimate_margin_sigmas_range == [1.0, 2.0]
    venv.close()
    run_dir = tmp_path / "run"
    assert run_train(["--config", str(config), "--run-dir", str(run_dir), *overrides]) == 0
    learned = load_run(run_dir)
    assert "estimate_margin_sigmas_range" not in learned.env_kwargs
    assert learned.controller.env_overrides == load_config(config).env.eval_kwargs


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
    ("unknown env key", ["--set", "env.kwargs.flipper=1"], "--set env.kwargs.flipper"),
    ("unknown deep key", ["--set", "algo.ppo.n_step=64"], "--set algo.ppo.n_step"),
    ("unknown top key", ["--set", "trainer.steps=1"], "--set trainer.steps"),
    ("wrong type", ["--set", "train.total_timesteps=lots"], "--set train.total_timesteps"),
    ("out of range", ["--set", "env.n_envs=0"], "--set env.n_envs"),
    (
        "env arg out of range",
        ["--set", "env.kwargs.control_period=-1"],
        "env.kwargs.control_period",
    ),
    (
        "env args as a mapping",
        ["--set", "env.kwargs={control_period: -1}"],
        "env.kwargs.control_period",
    ),
    ("unknown env id", ["--set", "env.id=Kraken-v0"], "env.id"),
    ("unknown algorithm", ["--set", "algo.name=dqn"], "algo.name"),
    ("unknown scenario", ["--set", "train.eval_scenarios=[nowhere]"], "train.eval_scenarios"),
    ("bad override syntax", ["--set", "train.total_timesteps"], "--set"),
    ("batch larger than rollout", ["--set", "algo.ppo.batch_size=99999"], "algo.ppo.batch_size"),
    ("sac ent_coef word", ["--set", "algo.sac.ent_coef=bogus"], "algo.sac.ent_coef"),
    ("sac ent_coef nan", ["--set", "algo.sac.ent_coef=.nan"], "algo.sac.ent_coef"),
    ("sac ent_coef auto_nan", ["--set", "algo.sac.ent_coef=auto_nan"], "algo.sac.ent_coef"),
    ("learning rate inf", ["--set", "algo.ppo.learning_rate=.inf"], "algo.ppo.learning_rate"),
    ("gamma nan", ["--set", "algo.ppo.gamma=.nan"], "algo.ppo.gamma"),
    ("clip inf", ["--set", "env.normalize.clip_observation=.inf"], "clip_observation"),
    ("name with a path", ["--set", "experiment.name=a/b"], "experiment.name"),
    ("name going up", ["--set", "experiment.name=../.."], "experiment.name"),
    ("absolute name", ["--set", "experiment.name=/tmp/x"], "experiment.name"),
    ("run dir is a file", ["--run-dir", "configs/smoke.yaml"], "--run-dir"),
    ("odd ES population", ["--set", "evolution.population=5"], "evolution.population"),
    ("ES sigma zero", ["--set", "evolution.sigma=0"], "evolution.sigma"),
    ("ES env unknown", ["--set", "evolution.env={no_such: 1}"], "evolution.env.no_such"),
    ("ES env bad", ["--set", "evolution.env={dt: -1}"], "evolution.env.dt"),
    ("eval env unknown", ["--set", "env.eval_kwargs={no_such: 1}"], "env.eval_kwargs.no_such"),
    ("eval env bad", ["--set", "env.eval_kwargs={dt: -1}"], "env.eval_kwargs.dt"),
    ("train env unknown", ["--set", "env.train_kwargs={no_such: 1}"], "env.train_kwargs.no_such"),
    ("train env bad", ["--set", "env.train_kwargs.dt=-1"], "env.train_kwargs.dt"),
    (
        "ES on SAC",
        ["--set", "algo.name=sac", "--set", "evolution.generations=1"],
        "evolution: only for PPO",
    ),
    # Checked by the env's argument dataclasses (envs/*/task.py), reported with the key path.
    ("env float nan", ["--set", "env.kwargs.alpha_deg=.nan"], "env.kwargs.alpha_deg"),
    ("env dt negative", ["--set", "env.kwargs.dt=-1"], "env.kwargs.dt"),
    (
        "env path angle nan",
        ["--set", "env.kwargs.path_angle_deg=.nan"],
        "env.kwargs.path_angle_deg",
    ),
    ("env params too few links", ["--set", "env.kwargs.params={n: 1}"], "env.kwargs.params"),
    ("env params unknown", ["--set", "env.kwargs.params={bogus: 1}"], "env.kwargs.params"),
]
if not torch.cuda.is_available():
    BAD_INPUTS.append(("cuda without cuda", ["--set", "train.device=cuda"], "train.device"))
BATOID_BAD_INPUTS = [
    ("start offset nan", "env.kwargs.start_offset_range=[.nan, 1]", "start_offset_range"),
    ("episode inf", "env.kwargs.max_episode_seconds=.inf", "env.kwargs.max_episode_seconds"),
]
BAD_INPUTS += [
    (label, ["--config", str(ROOT / "configs" / "batoid_ppo.yaml"), "--set", item], names)
    for label, item, names in BATOID_BAD_INPUTS
]


@pytest.mark.parametrize(("label", "args", "names"), BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
def test_bad_input_exits_2_with_one_line_before_writing_anything(
    label, args, names, capsys, tmp_path, monkeypatch
):
    """One line naming the key (blamed on the --set that wrote it), exit 2, and no file
    written: no run folder, no runs/ tree, no latest pointer."""
    if args[0] != "--config":
        args = ["--config", str(ROOT / "configs" / "smoke.yaml"), *args]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "configs").mkdir()
    (tmp_path / "configs" / "smoke.yaml").write_text((ROOT / "configs" / "smoke.yaml").read_text())
    assert run_train(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["configs"]


def test_a_set_typo_is_blamed_on_the_set_argument(capsys):
    config = str(ROOT / "configs" / "smoke.yaml")
    assert run_train(["--config", config, "--set", "algo.ppo.n_step=64"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "train.py: error: --set algo.ppo.n_step: unknown key"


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
    """Every leaf key of a config schema, optional sections (``X | None``) included."""
    import typing

    from pydantic import BaseModel

    keys = []
    for name, field in model.model_fields.items():
        section = [
            t
            for t in (field.annotation, *typing.get_args(field.annotation))
            if isinstance(t, type) and issubclass(t, BaseModel)
        ]
        if section:
            keys += _config_keys(section[0], f"{prefix}{name}.")
        else:
            keys.append(f"{prefix}{name}")
    return keys


def test_readme_config_reference_documents_every_key():
    from agents.config import Config

    readme = (ROOT / "README.md").read_text()
    reference = readme[readme.index("## Config reference") :]
    missing = [key for key in _config_keys(Config) if f"`{key}`" not in reference]
    assert not missing, f"keys missing from the README's config reference: {missing}"


SMOKE = ROOT / "configs" / "smoke.yaml"
QUIET = ["--set", "train.eval_interval=100000000"]  # evaluation only at the end


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory) -> Path:
    """smoke.yaml trained to 2048 steps (two PPO rollouts of 1024), finished."""
    run_dir = tmp_path_factory.mktemp("finished") / "run"
    args = ["--config", str(SMOKE), "--run-dir", str(run_dir), *QUIET]
    assert run_train([*args, "--set", "train.total_timesteps=2048"]) == 0
    return run_dir


def _files(run_dir: Path) -> dict[str, bytes]:
    return {str(p.relative_to(run_dir)): p.read_bytes() for p in run_dir.rglob("*") if p.is_file()}


def test_ppo_checkpoint_holds_the_weights_of_its_step_count(finished_run, tmp_path):
    """The periodic checkpoint at 2048 steps of a 4096-step run is the model after its second
    update: identical to the final model of the same seed trained for 2048 steps."""
    from stable_baselines3 import PPO

    longer = tmp_path / "longer"
    args = ["--config", str(SMOKE), "--run-dir", str(longer), *QUIET]
    assert run_train([*args, "--set", "train.checkpoint_interval=2048"]) == 0
    mid = longer / "checkpoints" / f"{2048:012d}"
    assert json.loads((mid / "state.json").read_text())["num_timesteps"] == 2048
    ours = PPO.load(mid / "model.zip", device="cpu").policy.state_dict()
    reference = PPO.load(finished_run / "final" / "model.zip", device="cpu").policy.state_dict()
    assert all(torch.equal(ours[k], reference[k]) for k in reference)


def test_evolution_section_searches_after_ppo_and_keeps_the_ppo_policy(finished_run, tmp_path):
    """With an ``evolution`` section the run ends with the searched read-out in final/ (what
    the summary evaluates), the PPO policy in the checkpoint at total_timesteps (the same
    weights as the plain run's), the search in evolution.json and TensorBoard."""
    from stable_baselines3 import PPO

    run_dir = tmp_path / "searched"
    search = [
        "evolution.generations=2",
        "evolution.population=4",
        "evolution.episodes=2",
        "evolution.sigma=0.05",
        "evolution.env={max_episode_seconds: 3.0}",
    ]
    args = ["--config", str(SMOKE), "--run-dir", str(run_dir), *QUIET]
    assert run_train([*args, "--set", "train.total_timesteps=2048", *set_args(search)]) == 0

    def weights(folder: Path) -> dict:
        return PPO.load(folder / "model.zip", device="cpu").policy.state_dict()

    plain, ppo, searched = (
        weights(finished_run / "final"),
        weights(run_dir / "checkpoints" / f"{2048:012d}"),
        weights(run_dir / "final"),
    )
    assert all(torch.equal(ppo[k], plain[k]) for k in plain)
    changed = [k for k in plain if not torch.equal(searched[k], plain[k])]
    assert changed == ["action_net.weight", "action_net.bias"]
    history = json.loads((run_dir / "evolution.json").read_text())
    assert history["settings"]["seed"] == 20_000 and len(history["history"]) == 2
    assert history["history"][0]["env_steps"] == 5 * 2 * 30  # 5 robots x 2 seeds x 3 s at 0.1 s
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["evolution_wall_time_s"] > 0 and summary["finished"]
    assert (
        summary["eval"]["mean_return"]
        != json.loads((finished_run / "summary.json").read_text())["eval"]["mean_return"]
    )
    steps = [step for step, _ in scalar_tags(run_dir)["evolution/return_of_theta"]]
    assert steps == [2048 + 300, 2048 + 600]


def test_resuming_a_finished_run_changes_nothing(finished_run, capsys):
    before = _files(finished_run)
    assert run_train(["--resume", str(finished_run)]) == 0
    assert "already finished" in capsys.readouterr().out
    assert _files(finished_run) == before  # summary.json metrics kept, nothing rewritten


REFUSED_ON_RESUME = [
    "algo.name=sac",
    "env.id=BatoidWaypoint-v0",
    "env.kwargs.action_mode=joint",
    "algo.net_arch=[8]",
    "env.normalize.observation=false",
    "env.n_envs=4",
    "algo.ppo.n_epochs=1",
    "experiment.seed=3",
]


@pytest.mark.parametrize("item", REFUSED_ON_RESUME)
def test_resume_refuses_keys_it_cannot_apply(item, finished_run, capsys):
    before = _files(finished_run)
    args = ["--resume", str(finished_run), "--set", item, "--set", "train.total_timesteps=4096"]
    assert run_train(args) == 2
    err = capsys.readouterr().err.strip()
    key = item.split("=")[0]
    assert len(err.splitlines()) == 1 and f"--set {key}: cannot be changed" in err, err
    assert _files(finished_run) == before


def test_resume_applies_total_steps_and_learning_rate_and_records_them(finished_run, tmp_path):
    import shutil

    import yaml

    run_dir = tmp_path / "run"
    shutil.copytree(finished_run, run_dir)
    args = ["--resume", str(run_dir), "--set", "train.total_timesteps=3072"]
    assert run_train([*args, "--set", "algo.ppo.learning_rate=1e-5"]) == 0
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert config["train"]["total_timesteps"] == 3072
    assert config["algo"]["ppo"]["learning_rate"] == 1e-5
    sessions = json.loads((run_dir / "sessions.json").read_text())
    assert [(s["from_steps"], s["to_steps"]) for s in sessions] == [(0, 2048), (2048, 3072)]
    assert sessions[1]["changed"] == {
        "algo.ppo.learning_rate": [3e-4, 1e-5],
        "train.total_timesteps": [2048, 3072],
    }
    rates = scalar_tags(run_dir)["train/learning_rate"]  # logged by the update at each step
    assert rates[0][1] == pytest.approx(3e-4) and rates[-1] == (3072, pytest.approx(1e-5))
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["num_timesteps"] == 3072 and summary["finished"]
    assert json.loads((run_dir / "final" / "state.json").read_text())["num_timesteps"] == 3072


def _tensorboard_summaries(run_dir: Path) -> dict[str, list[bytes]]:
    """Non-scalar summaries of a run by plugin name: the bytes of their tensors."""
    from tensorboard.backend.event_processing.event_file_loader import EventFileLoader

    found: dict[str, list[bytes]] = {}
    for events in (run_dir / "tb").rglob("events.out.tfevents.*"):
        for event in EventFileLoader(str(events)).Load():
            for value in event.summary.value:
                plugin = value.metadata.plugin_data
                data = [plugin.content, *value.tensor.string_val]
                found.setdefault(plugin.plugin_name, []).extend(data)
    return found


def test_tensorboard_lists_each_run_once_with_episode_stats_hparams_config_and_layout(
    tmp_path, monkeypatch
):
    from tensorboard.backend.event_processing.plugin_event_multiplexer import EventMultiplexer

    from agents.run_folder import resolve_run_dir

    monkeypatch.chdir(tmp_path)
    assert run_train(["--config", str(SMOKE), "--set", "train.total_timesteps=2048"]) == 0
    latest = tmp_path / "runs" / "smoke" / "latest"
    assert latest.is_file() and not latest.is_symlink()
    run_dir = resolve_run_dir(latest)
    from evaluation.learned import load_run

    assert load_run(latest).label == "smoke"  # evaluate.py --run runs/smoke/latest
    multiplexer = EventMultiplexer().AddRunsFromDirectory(str(tmp_path / "runs"))
    assert list(multiplexer.Runs()) == [f"smoke/{run_dir.name}/tb/run_1"]
    tags = scalar_tags(run_dir)
    assert {"rollout/ep_rew_mean", "rollout/ep_len_mean"} <= tags.keys()
    summaries = _tensorboard_summaries(run_dir)
    assert any(b"algo.ppo.learning_rate" in c for c in summaries["hparams"])
    assert any(b"total_timesteps: 2048" in c for c in summaries["text"])
    from tensorboard.plugins.custom_scalar import layout_pb2

    layout = layout_pb2.Layout()
    layout.ParseFromString(summaries["custom_scalars"][-1])
    charts = {c.title: list(c.multiline.tag) for cat in layout.category for c in cat.chart}
    assert charts["mean_return"] == ["eval/mean_return", "baseline/mean_return"]


def test_runs_started_in_the_same_second_get_their_own_folders(tmp_path):
    from agents.run_folder import point_latest, reserve_run_dir, resolve_run_dir

    first, second = (reserve_run_dir("x", tmp_path) for _ in range(2))
    assert first != second and first.is_dir() and second.is_dir()
    point_latest(first)
    point_latest(second)
    assert resolve_run_dir(tmp_path / "x" / "latest") == second


def test_ppo_log_std_init_sets_the_initial_policy_std():
    """``algo.ppo.log_std_init`` reaches SB3's policy: the initial action std is exp(it)."""
    from agents.config import Config
    from agents.training import build_model, make_vec_env

    raw = load_config(ROOT / "configs" / "smoke.yaml").model_dump()
    raw["algo"]["ppo"]["log_std_init"] = -1.0
    config = Config.model_validate(raw)
    venv = make_vec_env(config, seed=0)
    model = build_model(config, venv)
    std = torch.exp(model.policy.log_std).detach().numpy()
    venv.close()
    assert std == pytest.approx([math.exp(-1.0)] * len(std))


def test_simulator_threads_hold_during_training_and_are_restored(tmp_path):
    """``train.simulator_threads`` caps numba's threads while the run trains (a callback
    reads the count mid-run) and gives the previous count back afterwards."""
    import numba
    from stable_baselines3.common.callbacks import BaseCallback
    from training_helpers import TINY_RUN

    from agents.training import train as train_run

    class ReadThreads(BaseCallback):
        seen: set[int] = set()

        def _on_step(self) -> bool:
            self.seen.add(numba.get_num_threads())
            return True

    if numba.get_num_threads() < 2:
        pytest.skip("numba runs one thread here: there is nothing to cap")
    config = load_config(ROOT / "configs" / "smoke.yaml", [*TINY_RUN, "train.simulator_threads=1"])
    before = numba.get_num_threads()
    reader = ReadThreads()
    train_run(config, run_dir=tmp_path / "run", progress=False, extra_callbacks=[reader])
    assert reader.seen == {1}
    assert numba.get_num_threads() == before
