"""PPO training throughput on our envs against Gymnasium's MuJoCo ``Swimmer-v5``.

    python benchmarks/bench_train.py [--json] [--quick] [--repeats N] [--rollouts N] [--n-envs N]

Question answered: is the simulator what limits training? Each env is trained with the SAME
PPO settings (``SETTINGS`` below: 8 envs x 256 steps = 2,048 samples per rollout, minibatch
512, 10 epochs, MLP [64, 64] for policy and value, device cpu, VecNormalize on observations
and rewards as in ``configs/snake_ppo.yaml``, env default kwargs):

* ``SnakePathFollowing-v0`` in its native vector env (``SnakePathFollowingVecEnv``: all robots
  in one batched call), as ``agents/training.py`` builds it for ``vectorization: native``;
* ``Swimmer-v5`` (MuJoCo) in a ``DummyVecEnv`` of ``gymnasium.make`` envs (on this 2-core
  machine a SubprocVecEnv is slower than a DummyVecEnv);
* ``BatoidWaypoint-v0`` in its native vector env (``BatoidWaypointVecEnv``).

Figure: ``steps/s`` = total env steps / wall time of ``model.learn(total)``, with
``total = --rollouts x 2,048`` (3 rollouts, 1 with ``--quick``), i.e. rollouts AND updates.
Split of that wall time (from a callback timing ``_on_rollout_start`` .. ``_on_rollout_end``,
a timer on ``model.train`` and one on the vector env's ``step_wait``):

* ``rollout_s``: collecting the rollouts; ``rollout_steps_per_s`` = steps / rollout_s;
  of it, ``env_step_s`` inside the vector env's ``step_wait`` (the simulator and its
  wrappers) and ``policy_other_s`` (policy inference, VecNormalize, rollout buffer, GAE);
* ``update_s``: ``model.train`` (the PPO epochs); ``other_s``: the rest (``learn`` set-up,
  env reset, logging).

Every configuration (env x torch threads) is set up once and warmed up (numba compilation,
torch initialization, first rollout + update), then timed ``--repeats`` times (default 5, 3
with ``--quick``), interleaved (all configurations once, then all again), so that machine noise
hits them alike and the ratios are meaningful; each figure is the BEST repeat (medians in the
JSON). Repeats after the first are dropped when they would overrun ``--max-seconds`` (default
150, 35 with ``--quick``; a loaded machine can slow multi-threaded torch ten-fold).

Torch threads: every figure is measured with ``torch.set_num_threads(1)`` and with torch's
default (one per CPU); the headline figures (top-level keys) use whichever is faster in total,
``torch_threads`` says which. Numba keeps its default: the snake kernel is serial below 16
robots, so at 8 envs it does not compete with torch; with ``--n-envs 16`` (as in
``configs/snake_ppo.yaml``) its parallel kernel runs on all CPUs too.

Target (informational; the script exits 0 either way): our envs' PPO steps/s >= 70 % of
Swimmer-v5's, i.e. the simulator is not what limits training.

``--json`` prints exactly one JSON object on stdout; progress lines always go to stderr.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
if str(REPO_ROOT) not in sys.path:  # run from a checkout without installing it
    sys.path.insert(0, str(REPO_ROOT))

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import stable_baselines3  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize  # noqa: E402

import envs  # noqa: E402, F401  (registers our env ids)
from agents.registry import ENV_SPECS  # noqa: E402
from benchmarks.common import LoadMeter, log, machine_meta, print_footer  # noqa: E402

SNAKE_ID = "SnakePathFollowing-v0"
SWIMMER_ID = "Swimmer-v5"
BATOID_ID = "BatoidWaypoint-v0"
SETTINGS = {
    "n_envs": 8,
    "n_steps": 256,
    "batch_size": 512,
    "n_epochs": 10,
    "net_arch": [64, 64],
    "device": "cpu",
    "learning_rate": 3.0e-4,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "vec_normalize": {"norm_obs": True, "norm_reward": True},
    "seed": 0,
}
TARGET_RATIO = 0.70


# ---- timers ----------------------------------------------------------------------------------
@dataclass
class Timers:
    rollout_s: float = 0.0
    env_step_s: float = 0.0
    update_s: float = 0.0
    rollouts: int = 0

    def clear(self) -> None:
        self.rollout_s = self.env_step_s = self.update_s = 0.0
        self.rollouts = 0


class RolloutTimer(BaseCallback):
    """Wall time between ``_on_rollout_start`` and ``_on_rollout_end`` (collect_rollouts)."""

    def __init__(self, timers: Timers) -> None:
        super().__init__(verbose=0)
        self.timers = timers
        self._start = 0.0

    def _on_rollout_start(self) -> None:
        self._start = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.timers.rollout_s += time.perf_counter() - self._start
        self.timers.rollouts += 1

    def _on_step(self) -> bool:
        return True


def _timed(function: Callable, timers: Timers, attribute: str) -> Callable:
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            setattr(timers, attribute, getattr(timers, attribute) + time.perf_counter() - start)

    return wrapper


# ---- one configuration: an env, its vector env and a PPO model -------------------------------
@dataclass
class TrainBench:
    key: str  # "snake", "swimmer", "batoid"
    env_id: str
    vectorization: str  # "native" or "dummy"
    make_venv: Callable[[int], VecEnv]
    timers: Timers = field(default_factory=Timers)

    def setup(self) -> None:
        s = SETTINGS
        inner = self.make_venv(s["n_envs"])
        inner.seed(s["seed"])
        # The simulator's share: the innermost VecEnv's step_wait (instance attribute shadows
        # the method; VecNormalize.step_wait calls it).
        inner.step_wait = _timed(inner.step_wait, self.timers, "env_step_s")
        self.inner = inner
        self.venv = VecNormalize(inner, gamma=s["gamma"], **s["vec_normalize"])
        self.model = PPO(
            "MlpPolicy",
            self.venv,
            n_steps=s["n_steps"],
            batch_size=s["batch_size"],
            n_epochs=s["n_epochs"],
            learning_rate=s["learning_rate"],
            gamma=s["gamma"],
            gae_lambda=s["gae_lambda"],
            clip_range=s["clip_range"],
            policy_kwargs={"net_arch": list(s["net_arch"])},
            device=s["device"],
            seed=s["seed"],
            verbose=0,
        )
        self.model.train = _timed(self.model.train, self.timers, "update_s")
        self.callback = RolloutTimer(self.timers)
        self.obs_dim = int(np.prod(self.venv.observation_space.shape))
        self.act_dim = int(np.prod(self.venv.action_space.shape))

    def run(self, rollouts: int, threads: int) -> dict:
        """``model.learn`` for ``rollouts`` full rollouts (and as many updates), timed."""
        steps = rollouts * SETTINGS["n_envs"] * SETTINGS["n_steps"]
        default = torch.get_num_threads()
        torch.set_num_threads(threads)
        self.timers.clear()
        try:
            with LoadMeter() as meter:
                start = time.perf_counter()
                self.model.learn(steps, callback=self.callback, reset_num_timesteps=True)
                wall = time.perf_counter() - start
        finally:
            torch.set_num_threads(default)
        t = self.timers
        if self.model.num_timesteps != steps or t.rollouts != rollouts:
            raise RuntimeError(
                f"{self.key}: learn ran {self.model.num_timesteps} steps in {t.rollouts} "
                f"rollouts, expected {steps} in {rollouts}"
            )
        return {
            "steps_per_s": steps / wall,
            "steps": steps,
            "wall_s": wall,
            "rollout_s": t.rollout_s,
            "rollout_steps_per_s": steps / t.rollout_s if t.rollout_s > 0 else None,
            "env_step_s": t.env_step_s,
            "policy_other_s": t.rollout_s - t.env_step_s,
            "update_s": t.update_s,
            "other_s": wall - t.rollout_s - t.update_s,
            "rollout_fraction": t.rollout_s / wall,
            "env_step_fraction": t.env_step_s / wall,
            "other_cpus": meter.other_cpus,
        }

    def close(self) -> None:
        self.venv.close()


# ---- driver ----------------------------------------------------------------------------------
def measure(rollouts: int, repeats: int, max_seconds: float) -> dict:
    t_start = time.perf_counter()
    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    default_threads = torch.get_num_threads()
    thread_options = sorted({1, default_threads}, reverse=True)  # default first
    notes: dict[str, str] = {}

    benches = [
        TrainBench("snake", SNAKE_ID, "native", ENV_SPECS[SNAKE_ID].native_vec_env),
        TrainBench(
            "swimmer",
            SWIMMER_ID,
            "dummy",
            lambda n: DummyVecEnv([lambda: gym.make(SWIMMER_ID)] * n),
        ),
        TrainBench("batoid", BATOID_ID, "native", ENV_SPECS[BATOID_ID].native_vec_env),
    ]

    log(
        f"warm-up (env construction, numba, torch, one rollout + update per torch thread "
        f"count {thread_options}) ..."
    )
    ready: list[TrainBench] = []
    for bench in benches:
        t0 = time.perf_counter()
        bench.setup()
        for threads in thread_options:
            bench.run(1, threads)
        ready.append(bench)
        log(f"  {bench.key}: ready in {time.perf_counter() - t0:.1f} s")
    log(f"warm-up done in {time.perf_counter() - t_start:.1f} s")

    samples: dict[tuple[str, int], list[dict]] = {
        (b.key, th): [] for b in ready for th in thread_options
    }
    done_repeats, elapsed_repeat = 0, 0.0
    for r in range(repeats):  # interleaved: machine noise hits every configuration alike
        elapsed = time.perf_counter() - t_start
        if r >= 1 and elapsed + elapsed_repeat > max_seconds:
            notes["repeats"] = (
                f"stopped after {r} of {repeats} repeats: another would overrun "
                f"--max-seconds {max_seconds:g} (a repeat took {elapsed_repeat:.0f} s)"
            )
            log(notes["repeats"])
            break
        t_repeat = time.perf_counter()
        for threads in thread_options:
            for bench in ready:
                s = bench.run(rollouts, threads)
                samples[(bench.key, threads)].append(s)
                load = "" if s["other_cpus"] is None else f", others {s['other_cpus']:.2f} CPUs"
                log(
                    f"repeat {r + 1}/{repeats} torch {threads} thr {bench.key:<8}"
                    f"{s['steps_per_s']:>8.0f} steps/s  (rollout {s['rollout_s']:.2f} s, "
                    f"env {s['env_step_s']:.2f} s, update {s['update_s']:.2f} s{load})"
                )
        elapsed_repeat = time.perf_counter() - t_repeat
        done_repeats = r + 1
    for bench in ready:
        bench.close()

    def best(runs: list[dict]) -> dict:
        return max(runs, key=lambda s: s["steps_per_s"])

    def split(s: dict) -> dict:
        return {k: v for k, v in s.items() if k not in ("steps", "other_cpus")}

    keys = [b.key for b in ready]
    by_threads: dict[str, dict] = {}
    for threads in thread_options:
        per_env = {}
        for key in keys:
            runs = samples[(key, threads)]
            per_env[key] = {
                "steps_per_s": best(runs)["steps_per_s"],
                "median_steps_per_s": statistics.median(s["steps_per_s"] for s in runs),
                "split": split(best(runs)),
            }
        swim = per_env["swimmer"]["steps_per_s"]
        per_env["ratios_vs_swimmer"] = {
            key: per_env[key]["steps_per_s"] / swim for key in keys if key != "swimmer"
        }
        by_threads[str(threads)] = per_env

    def total_time(threads: int) -> float:  # best-repeat seconds per env, summed
        return sum(
            best(samples[(key, threads)])["wall_s"] / best(samples[(key, threads)])["steps"]
            for key in keys
        )

    headline_threads = min(thread_options, key=total_time)
    head = by_threads[str(headline_threads)]
    t1, tdef = by_threads.get("1"), by_threads.get(str(default_threads))

    def value(key: str, source: dict | None = head) -> float | None:
        return source[key]["steps_per_s"] if source and key in source else None

    def ratio(key: str, source: dict | None = head) -> float | None:
        return source["ratios_vs_swimmer"].get(key) if source else None

    result = {
        "snake_ppo_steps_per_s": value("snake"),
        "swimmer_ppo_steps_per_s": value("swimmer"),
        "batoid_ppo_steps_per_s": value("batoid"),
        "ratio_snake_vs_swimmer": ratio("snake"),
        "ratio_batoid_vs_swimmer": ratio("batoid"),
        "torch_threads": headline_threads,
        "torch_threads_default": default_threads,
        # Rollout collection vs PPO update, per env, at torch_threads (best repeat).
        "split": {key: head[key]["split"] for key in keys},
        "threads": {
            "faster": headline_threads,
            # speed-up of 1 thread over the default, per env (> 1: single-threaded is faster)
            "speedup_1_vs_default": (
                {key: value(key, t1) / value(key, tdef) for key in keys}
                if t1 is not None and tdef is not None and default_threads != 1
                else None
            ),
            "update_speedup_1_vs_default": (
                {key: tdef[key]["split"]["update_s"] / t1[key]["split"]["update_s"] for key in keys}
                if t1 is not None and tdef is not None and default_threads != 1
                else None
            ),
            "rollout_speedup_1_vs_default": (
                {
                    key: tdef[key]["split"]["rollout_s"] / t1[key]["split"]["rollout_s"]
                    for key in keys
                }
                if t1 is not None and tdef is not None and default_threads != 1
                else None
            ),
        },
        "by_torch_threads": by_threads,
        "targets": {
            "ratio_min": TARGET_RATIO,
            "pass": {
                "snake_ge_70pct_swimmer": ratio("snake") >= TARGET_RATIO,
                "batoid_ge_70pct_swimmer": (
                    None if ratio("batoid") is None else ratio("batoid") >= TARGET_RATIO
                ),
            },
        },
        "notes": notes,
        "samples": {
            f"{key}_threads{th}": [s["steps_per_s"] for s in runs]
            for (key, th), runs in samples.items()
        },
        "other_cpu_load": {
            f"{key}_threads{th}": [s["other_cpus"] for s in runs]
            for (key, th), runs in samples.items()
        },
        "settings": {
            **SETTINGS,
            "rollout_size": SETTINGS["n_envs"] * SETTINGS["n_steps"],
            "rollouts_per_timed_learn": rollouts,
            "steps_per_timed_learn": rollouts * SETTINGS["n_envs"] * SETTINGS["n_steps"],
            "vectorization": {b.key: b.vectorization for b in ready},
            "env_ids": {b.key: b.env_id for b in ready},
            "obs_dim": {b.key: b.obs_dim for b in ready},
            "act_dim": {b.key: b.act_dim for b in ready},
            "env_kwargs": "env defaults",
        },
        "meta": {
            "timestamp": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "statistic": f"best of {done_repeats} interleaved repeats "
            "(medians in by_torch_threads)",
            "repeats": done_repeats,
            "max_seconds": max_seconds,
            "torch_thread_options": thread_options,
            **machine_meta([x for runs in samples.values() for x in runs], load_before),
            "torch": torch.__version__,
            "stable_baselines3": stable_baselines3.__version__,
            "total_run_s": round(time.perf_counter() - t_start, 1),
        },
    }
    return result


def print_table(r: dict) -> None:
    m, s = r["meta"], r["settings"]
    print(f"{m['statistic']}; {m['timestamp']}")
    print(
        f"torch {m['torch']}, SB3 {m['stable_baselines3']}, gymnasium {m['gymnasium']}, "
        f"mujoco {m['mujoco']}, numba {m['numba']} ({m['numba_threads']} threads), "
        f"{m['cpu_count']} CPUs, git {m['git']}"
    )
    print(
        f"PPO: {s['n_envs']} envs x {s['n_steps']} steps = {s['rollout_size']} per rollout, "
        f"batch {s['batch_size']}, {s['n_epochs']} epochs, net {s['net_arch']}, "
        f"{s['device']}, VecNormalize(obs, reward); timed learn = "
        f"{s['rollouts_per_timed_learn']} rollouts = {s['steps_per_timed_learn']} steps"
    )
    print(
        "vectorization: "
        + ", ".join(f"{k} {v} ({s['env_ids'][k]})" for k, v in s["vectorization"].items())
    )
    print()
    for threads, per_env in r["by_torch_threads"].items():
        mark = "  <- faster, headline" if int(threads) == r["torch_threads"] else ""
        print(f"torch threads = {threads}{mark}")
        print(
            f"  {'env':<9}{'PPO steps/s':>12}{'median':>9}{'rollout/s':>11}"
            f"{'rollout s':>11}{'env s':>8}{'policy s':>10}{'update s':>10}{'other s':>9}"
            f"{'rollout %':>11}"
        )
        for key, v in per_env.items():
            if key == "ratios_vs_swimmer":
                continue
            sp = v["split"]
            print(
                f"  {key:<9}{v['steps_per_s']:>12,.0f}{v['median_steps_per_s']:>9,.0f}"
                f"{sp['rollout_steps_per_s']:>11,.0f}{sp['rollout_s']:>11.2f}"
                f"{sp['env_step_s']:>8.2f}{sp['policy_other_s']:>10.2f}{sp['update_s']:>10.2f}"
                f"{sp['other_s']:>9.2f}{100 * sp['rollout_fraction']:>10.0f}%"
            )
        ratios = ", ".join(f"{k} {v:.2f}" for k, v in per_env["ratios_vs_swimmer"].items())
        print(f"  ratio vs Swimmer-v5: {ratios}")
        print()
    th = r["threads"]
    if th["speedup_1_vs_default"] is not None:
        print(f"torch 1 thread vs default ({r['torch_threads_default']}): speed-up (>1: 1 faster)")
        for label, k in (
            ("whole learn", "speedup_1_vs_default"),
            ("update only", "update_speedup_1_vs_default"),
            ("rollout only", "rollout_speedup_1_vs_default"),
        ):
            print(f"  {label:<13}" + ", ".join(f"{e} {x:.2f}x" for e, x in th[k].items()))
        print(f"  faster: torch.set_num_threads({th['faster']})")
        print()
    print(f"targets (informational, at torch threads = {r['torch_threads']})")
    passes = r["targets"]["pass"]
    pct = f"{100 * r['targets']['ratio_min']:.0f} %"
    for key, name in (("snake", "SnakePathFollowing-v0"), ("batoid", "BatoidWaypoint-v0")):
        ok = passes[f"{key}_ge_70pct_swimmer"]
        ratio = r[f"ratio_{key}_vs_swimmer"]
        label = f"{name} PPO steps/s >= {pct} of Swimmer-v5"
        print(f"  {'PASS' if ok else 'FAIL'}  {label:<52} {100 * ratio:.0f} %")
    for key, note in r["notes"].items():
        print(f"note ({key}): {note}")
    print_footer(m, "absolute figures are noisy, the same-run ratios less so")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument(
        "--quick", action="store_true", help="1 rollout per timed run, 3 repeats (<~40 s)"
    )
    parser.add_argument("--rollouts", type=int, help="rollouts per timed learn (default 3)")
    parser.add_argument("--repeats", type=int, help="timed runs per config (default 5, quick 3)")
    parser.add_argument(
        "--n-envs", type=int, help=f"envs per vector env (default {SETTINGS['n_envs']})"
    )
    parser.add_argument(
        "--max-seconds",
        type=float,
        help="drop repeats (after the first) that would overrun this (default 150, quick 35)",
    )
    args = parser.parse_args(argv)
    if args.n_envs is not None:
        if args.n_envs < 1:
            parser.error("--n-envs must be >= 1")
        SETTINGS["n_envs"] = args.n_envs
    rollouts = args.rollouts if args.rollouts is not None else (1 if args.quick else 3)
    repeats = args.repeats if args.repeats is not None else (3 if args.quick else 5)
    if rollouts < 1 or repeats < 1:
        parser.error("--rollouts and --repeats must be >= 1")
    max_seconds = args.max_seconds or (35.0 if args.quick else 150.0)
    result = measure(rollouts, repeats, max_seconds)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print_table(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
