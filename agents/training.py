"""One training run, top to bottom: envs, model, callbacks, checkpoints, summary.

``train.py`` is its command line. A run folder holds ``config.yaml`` (resolved; after a resume,
what the latest session used), ``sessions.json`` (one entry per training session: its step
range, the config keys it changed and how it ended), ``git.txt`` (the project's commit),
``tb/`` (TensorBoard), ``checkpoints/<steps>/`` (model + optimizer, VecNormalize statistics,
SAC replay buffer, step count), ``final/`` (only once ``train.total_timesteps`` is reached) and
``summary.json``. A config with an ``evolution`` section then searches the actor's last layer
(agents/evolution.py): ``final/`` holds the searched policy, ``evolution.json`` the search, and
the checkpoint at ``train.total_timesteps`` the PPO policy it started from. Model folders are
written atomically (``agents/checkpoints.py``); SIGINT, SIGTERM and SIGHUP end a session
cleanly (``agents/stopping.py``).
"""

from __future__ import annotations

import functools
import json
import signal
import subprocess
import time
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numba
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    EveryNTimesteps,
    ProgressBarCallback,
)
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import (
    DummyVecEnv,
    SubprocVecEnv,
    VecEnv,
    VecMonitor,
    VecNormalize,
)

import envs  # noqa: F401  (registers the env ids)
from agents.callbacks import (
    CheckpointCallback,
    EvaluationCallback,
    RunInfoCallback,
    StopOnRequest,
    TaskMetricsCallback,
)
from agents.checkpoints import (
    MODEL_FILE,
    NORMALIZER_FILE,
    REPLAY_BUFFER_FILE,
    checkpoint_folder,
    latest_checkpoint,
    read_state,
    remove_model_folder,
    write_json_atomic,
    write_model_folder,
)
from agents.config import Config, ConfigError, dump_config
from agents.registry import ENV_SPECS
from agents.run_folder import point_latest, reserve_run_dir
from agents.stopping import STOP_SIGNALS, StopRequest
from agents.symmetric import MirroredRunningMeanStd, MirrorSymmetricPolicy

ALGORITHMS = {"ppo": PPO, "sac": SAC}
EVOLUTION_SEED_OFFSET = 20_000  # the search's seed: experiment.seed + this (evaluation: + 10_000)
TB_RUN_NAME = "run"


def _make_worker_env(env_id: str, kwargs: dict) -> gym.Env:
    """A SubprocVecEnv worker's env. The worker ignores stop signals (a Ctrl-C reaches the
    whole process group): the main process stops cleanly and then closes its workers."""
    for signum in STOP_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    return gym.make(env_id, **kwargs)


def make_vec_env(config: Config, seed: int) -> VecEnv:
    """The training envs (native batched, or gymnasium envs in a Dummy/SubprocVecEnv), with
    SB3's VecMonitor for the episode statistics (``rollout/ep_rew_mean``, ``ep_len_mean``:
    raw returns, it sits below VecNormalize) and VecNormalize if the config asks for it."""
    env_cfg = config.env
    spec = ENV_SPECS[env_cfg.id]
    kwargs = env_cfg.training_kwargs
    if env_cfg.vectorization == "native":
        venv = spec.native_vec_env(env_cfg.n_envs, **kwargs)
    elif env_cfg.vectorization == "dummy":
        venv = DummyVecEnv([lambda: gym.make(env_cfg.id, **kwargs)] * env_cfg.n_envs)
    else:
        factory = functools.partial(_make_worker_env, env_cfg.id, kwargs)
        venv = SubprocVecEnv([factory] * env_cfg.n_envs)
    venv.seed(seed)
    venv = VecMonitor(venv)
    residual = env_cfg.residual_base()
    if residual is not None:  # below VecNormalize: the base controller reads raw observations
        venv = residual.wrap(venv, env_cfg.id, kwargs)
    norm = env_cfg.normalize
    if norm.observation or norm.reward:
        venv = VecNormalize(
            venv,
            norm_obs=norm.observation,
            norm_reward=norm.reward,
            clip_obs=norm.clip_observation,
            clip_reward=norm.clip_reward,
            gamma=config.algo.hyperparameters["gamma"],
        )
        if config.algo.mirror_symmetric and norm.observation:
            venv.obs_rms = MirroredRunningMeanStd(np.asarray(config.env.mirror_signs()[0]))
    return venv


def build_model(config: Config, venv: VecEnv):
    algo = ALGORITHMS[config.algo.name]
    hyper = config.algo.hyperparameters
    policy_kwargs = {"net_arch": list(config.algo.net_arch)}
    if config.algo.name == "sac":
        hyper["train_freq"] = (hyper["train_freq"], "step")
    else:  # a policy argument, not one of PPO's
        policy_kwargs["log_std_init"] = hyper.pop("log_std_init")
    policy = "MlpPolicy"
    if config.algo.mirror_symmetric:
        policy = MirrorSymmetricPolicy
        observation, action = config.env.mirror_signs()
        policy_kwargs.update(observation_signs=observation, action_signs=action)
    return algo(
        policy,
        venv,
        policy_kwargs=policy_kwargs,
        seed=config.experiment.seed,
        device=config.train.device,
        verbose=0,
        **hyper,
    )


def load_checkpoint(config: Config, checkpoint: Path, venv: VecEnv):
    """Model, VecNormalize statistics and replay buffer from a local checkpoint folder; the
    config's device and learning rate apply to the loaded model (the keys a resume may
    change, ``agents.config.RESUME_APPLIES``)."""
    if (checkpoint / NORMALIZER_FILE).exists():
        inner = venv.venv if isinstance(venv, VecNormalize) else venv
        venv = VecNormalize.load(str(checkpoint / NORMALIZER_FILE), inner)
    model = ALGORITHMS[config.algo.name].load(
        checkpoint / MODEL_FILE,
        env=venv,
        device=config.train.device,
        learning_rate=config.algo.hyperparameters["learning_rate"],
    )
    if (checkpoint / REPLAY_BUFFER_FILE).exists():
        model.load_replay_buffer(checkpoint / REPLAY_BUFFER_FILE)
    return model


@contextmanager
def simulator_threads(threads: int) -> Iterator[None]:
    """Run the compiled simulators' parallel loops on at most ``threads`` threads (numba's
    limit is the number of cores), restoring the previous count afterwards."""
    previous = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


def git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parent,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parent,
        ).stdout.strip()
        return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"


@dataclass
class RunResult:
    run_dir: Path
    summary: dict
    stopped_by: str | None  # the signal that stopped the session ("SIGTERM"), None if none
    already_finished: bool = False  # a resume found the run finished and changed nothing

    @property
    def interrupted(self) -> bool:
        """A stop signal ended the session (training or its final evaluation)."""
        return self.stopped_by is not None


def _read_json(path: Path, default):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return default


def _start_session(
    config: Config, run_dir: Path, steps: int, resume: bool, changes: dict
) -> list[dict]:
    """Write what this session runs with (``config.yaml``, ``git.txt``, a new entry in
    ``sessions.json``); a resumed run is no longer finished (``final/`` goes)."""
    dump_config(config, run_dir / "config.yaml")
    if resume:
        remove_model_folder(run_dir / "final")
    else:
        (run_dir / "git.txt").write_text(git_commit() + "\n")
    sessions = _read_json(run_dir / "sessions.json", []) if resume else []
    sessions.append(
        {
            "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "from_steps": steps,
            "changed": changes,
            "git": git_commit(),
        }
    )
    write_json_atomic(sessions, run_dir / "sessions.json")
    return sessions


def _latest_evaluation(evaluation: EvaluationCallback, previous: dict) -> dict:
    """The newest evaluation of agent and baseline: this session's, else the one the summary
    of an earlier session holds (``eval_steps``: the step count it was made at)."""
    if evaluation.latest:
        return {"eval_steps": evaluation.latest_steps, **evaluation.latest}
    return {
        "eval_steps": previous.get("eval_steps"),
        "eval": previous.get("eval", {}),
        "baseline": previous.get("baseline", {}),
    }


def _search(config: Config, model, run_dir: Path, stop: StopRequest) -> tuple[float, bool]:
    """The config's evolution strategies on the trained model's read-out (in place), logged
    to ``evolution.json``, stdout and TensorBoard (``evolution/*`` over env steps, after
    PPO's); its wall time and whether it ran all its generations."""
    from agents.evolution import EVOLUTION_FILE, print_generation, search_readout, write_history

    settings = config.evolution
    seed = config.experiment.seed + EVOLUTION_SEED_OFFSET
    steps = int(model.num_timesteps)

    def report(row: dict, generations: int) -> None:
        nonlocal steps
        steps += row["env_steps"]
        for key in ("return_of_theta", "return_of_candidates", "best_candidate"):
            model.logger.record(f"evolution/{key}", row[key])
        model.logger.dump(steps)
        print_generation(row, generations)

    print(
        f"PPO done ({steps} steps); evolution strategies on the actor's last layer, "
        f"{settings.generations} generations",
        flush=True,
    )
    start = time.perf_counter()
    history = search_readout(model, config.env, settings, seed, stop, report)
    write_history(run_dir / EVOLUTION_FILE, None, settings, seed, history)
    return time.perf_counter() - start, len(history) == settings.generations


def train(
    config: Config,
    run_dir: Path | None = None,
    resume: bool = False,
    changes: dict | None = None,
    progress: bool = True,
    stop: StopRequest | None = None,
    extra_callbacks: Sequence[BaseCallback] = (),
) -> RunResult:
    """Train, or continue training (``resume``) the run in ``run_dir``; write the run folder.

    ``run_dir`` None: a new ``runs/<name>/<timestamp>/`` (and ``runs/<name>/latest``) once
    the envs and the model are built, so a failure before that leaves no files. ``changes``:
    the config keys this resume changed (``agents.config.load_resumed_config``), for
    ``sessions.json``. ``stop``: the stop request to obey; None installs one for the duration.
    ``extra_callbacks``: SB3 callbacks run after the built-in ones (e.g. a sweep's pruning
    callback; one returning False ends training early, and the run is saved as after a stop,
    without ``final/``).
    """
    with ExitStack() as stack:
        if stop is None:
            stop = stack.enter_context(StopRequest())
        if config.train.simulator_threads is not None:
            stack.enter_context(simulator_threads(config.train.simulator_threads))
        return _train(config, run_dir, resume, changes or {}, progress, stop, extra_callbacks)


def _train(
    config: Config,
    run_dir: Path | None,
    resume: bool,
    changes: dict,
    progress: bool,
    stop: StopRequest,
    extra_callbacks: Sequence[BaseCallback],
) -> RunResult:
    seed = config.experiment.seed
    spec = ENV_SPECS[config.env.id]
    total = config.train.total_timesteps
    if resume:
        checkpoint = latest_checkpoint(run_dir / "checkpoints")
        if checkpoint is None:
            raise ConfigError(f"{run_dir}: no complete checkpoint to resume from")
        final = read_state(run_dir / "final")
        if final is not None and final["num_timesteps"] >= total:
            summary = _read_json(run_dir / "summary.json", {})
            return RunResult(run_dir, summary, None, already_finished=True)
    torch.set_num_threads(config.train.torch_threads)
    set_random_seed(seed)
    venv = make_vec_env(config, seed)
    model = load_checkpoint(config, checkpoint, venv) if resume else build_model(config, venv)
    if run_dir is None:
        run_dir = reserve_run_dir(config.experiment.name)
        point_latest(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    model.tensorboard_log = str(run_dir / "tb")
    checkpoints = run_dir / "checkpoints"
    sessions = _start_session(config, run_dir, int(model.num_timesteps), resume, changes)

    scenarios = list(config.train.eval_scenarios or spec.scenarios)
    kwargs = config.env.kwargs

    def make_eval_env(scenario: str):
        return gym.make(config.env.id, **{**kwargs, **spec.scenario_kwargs(scenario)})

    task_metrics = TaskMetricsCallback()
    evaluation = EvaluationCallback(
        make_eval_env,
        scenarios,
        config.train.eval_episodes,
        spec.baseline,
        seed + 10_000,
        stop,
        config.env.residual_base(),
    )
    periodic_evaluation = EveryNTimesteps(config.train.eval_interval, evaluation)
    periodic_evaluation.last_time_trigger = model.num_timesteps  # counts from a resume too
    checkpointer = CheckpointCallback(checkpoints, config.train.checkpoint_interval)
    resolved = config.model_dump(mode="json")
    callbacks = [
        RunInfoCallback(resolved, yaml.safe_dump(resolved, sort_keys=False)),
        task_metrics,
        periodic_evaluation,
        checkpointer,
        StopOnRequest(stop),
        *extra_callbacks,
    ]
    if progress:
        callbacks.append(ProgressBarCallback())
    start_steps, start = model.num_timesteps, time.perf_counter()
    model.learn(
        max(total - model.num_timesteps, 0),
        callback=CallbackList(callbacks),
        tb_log_name=TB_RUN_NAME,
        reset_num_timesteps=not resume,
        log_interval=config.train.log_interval,
    )
    wall = time.perf_counter() - start
    if model.num_timesteps < total:  # cut short: keep the steps the weights learned from
        model.num_timesteps = checkpointer.learned_steps()
    write_model_folder(model, checkpoint_folder(checkpoints, model.num_timesteps))
    finished = model.num_timesteps >= total
    search_wall = None
    if finished and config.evolution is not None and not stop.requested:
        search_wall, finished = _search(config, model, run_dir, stop)
    if finished:
        write_model_folder(model, run_dir / "final")
        if evaluation.latest_steps != model.num_timesteps:  # the summary evaluates the final model
            evaluation.init_callback(model)
            evaluation.on_step()
    previous = _read_json(run_dir / "summary.json", {}) if resume else {}
    summary = {
        "name": config.experiment.name,
        "env_id": config.env.id,
        "algo": config.algo.name,
        "seed": seed,
        "num_timesteps": int(model.num_timesteps),
        "steps_this_session": int(model.num_timesteps - start_steps),
        "wall_time_s": wall,
        "steps_per_s": (model.num_timesteps - start_steps) / wall if wall > 0 else None,
        **({"evolution_wall_time_s": search_wall} if search_wall is not None else {}),
        "finished": finished,
        "stopped_by": stop.name,
        "interrupted": stop.requested,
        "task": task_metrics.latest or previous.get("task", {}),
        **_latest_evaluation(evaluation, previous),
        "baseline_name": spec.baseline_name,
    }
    write_json_atomic(summary, run_dir / "summary.json")
    sessions[-1].update(to_steps=int(model.num_timesteps), stopped_by=stop.name, finished=finished)
    write_json_atomic(sessions, run_dir / "sessions.json")
    venv.close()
    return RunResult(run_dir, summary, stop.name)
